#include "lib/plot.h"

#include "lib/cluster.h"
#include "lib/io.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace gaitlab {

namespace {
// Single-quotes a string for /bin/sh.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Double-quotes a string for gnuplot ("..." with \" and \\ escaped).
std::string GnuplotString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

bool HaveGnuplot(const std::string& what) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) return true;
  std::fprintf(stderr, "gaitlab: warning: gnuplot not found: no PNGs (the data for %s are written)\n", what.c_str());
  return false;
}
}  // namespace

std::string PlotScriptDir() {
  if (const char* d = std::getenv("GAITLAB_PLOTS")) return d;
  const std::string installed = InstalledShareDir();
  return installed.empty() ? GAITLAB_PLOT_DIR : installed + "/plots";
}

std::string RunPlotScript(const std::string& script, const std::string& dir,
                          const std::map<std::string, std::string>& vars) {
  namespace fs = std::filesystem;
  const std::string script_path = PlotScriptDir() + "/" + script;
  const std::string log = dir + "/" + script + ".log";
  if (!IsLeadProcess()) return "not drawn on an MPI worker rank";  // only the lead writes (lib/cluster.h)
  if (!HaveGnuplot(script)) return "gnuplot not found";
  const std::string tmp_name = ".plot.tmp." + std::to_string(::getpid());
  const fs::path tmp = fs::path(dir) / tmp_name;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  if (ec) {
    std::fprintf(stderr, "gaitlab: warning: cannot create %s: no PNGs\n", tmp.c_str());
    return "gnuplot failed (cannot create " + tmp.string() + ")";
  }
  std::string defs = "outdir=" + GnuplotString(tmp_name) + ";";
  for (const auto& [name, value] : vars) defs += name + "=" + value + ";";
  const std::string cmd = "cd " + ShellQuote(dir) + " && gnuplot -e " + ShellQuote(defs) + " " +
                          ShellQuote(script_path) + " >" + ShellQuote(script + ".log") + " 2>&1";
  bool ok = std::system(cmd.c_str()) == 0;
  if (ok) {
    for (const auto& entry : fs::directory_iterator(tmp, ec)) {
      fs::rename(entry.path(), fs::path(dir) / entry.path().filename(), ec);
      if (ec) ok = false;
    }
  }
  fs::remove_all(tmp, ec);
  // gnuplot's output is kept only when it said something (a failure, or warnings worth reading).
  if (ok && fs::is_regular_file(log, ec) && fs::file_size(log, ec) == 0) fs::remove(log, ec);
  if (!ok) {
    std::fprintf(stderr, "gaitlab: warning: gnuplot failed on %s (see %s)\n", script_path.c_str(), log.c_str());
    return "gnuplot failed (see " + log + ")";
  }
  return "ok";
}

}  // namespace gaitlab
