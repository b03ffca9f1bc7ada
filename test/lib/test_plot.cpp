// Plot scripts run from files, their PNGs appear only when gnuplot succeeded.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "lib/io.h"
#include "lib/plot.h"

namespace gaitlab {
namespace {

namespace fs = std::filesystem;

bool HaveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

struct PlotDirs {
  fs::path scripts, work;
  PlotDirs() {
    const fs::path root = fs::temp_directory_path() / ("gaitlab_plot_test." + std::to_string(::getpid()));
    scripts = root / "scripts";
    work = root / "work";
    fs::create_directories(scripts);
    fs::create_directories(work);
    setenv("GAITLAB_PLOTS", scripts.c_str(), 1);
  }
  ~PlotDirs() {
    unsetenv("GAITLAB_PLOTS");
    fs::remove_all(scripts.parent_path());
  }
  void Script(const std::string& name, const std::string& text) const { std::ofstream(scripts / name) << text; }
  bool NoTemporaries() const {
    for (const auto& e : fs::directory_iterator(work))
      if (e.path().filename().string().rfind(".plot.tmp", 0) == 0) return false;
    return true;
  }
};

std::string Contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(RunPlotScript, AShippedScriptReadsTheDataItsVariablesAndWritesItsPng) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  PlotDirs d;
  std::ofstream(d.work / "data.csv") << "x,y\n0,0\n1,1\n2,4\n";
  d.Script("square.gp",
           "set datafile separator ','\nset terminal pngcairo size 200,100\n"
           "set output outdir.'/square.png'\nset title title_text\nplot 'data.csv' every ::1 using 1:($2*k)\n");
  EXPECT_EQ(RunPlotScript("square.gp", d.work.string(), {{"k", "2"}, {"title_text", "'t'"}}), "ok");
  const std::string png = Contents(d.work / "square.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_TRUE(d.NoTemporaries());
}

TEST(RunPlotScript, AFailingScriptLeavesThePreviousPngAndNoTemporaries) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  PlotDirs d;
  std::ofstream(d.work / "old.png") << "previous";
  // Writes a partial output, then fails on a missing data file.
  d.Script("broken.gp", "set terminal pngcairo size 200,100\nset output outdir.'/old.png'\nplot 'missing.csv'\n");
  EXPECT_NE(RunPlotScript("broken.gp", d.work.string()), "ok");
  EXPECT_EQ(Contents(d.work / "old.png"), "previous");
  EXPECT_TRUE(d.NoTemporaries());
}

}  // namespace
}  // namespace gaitlab
