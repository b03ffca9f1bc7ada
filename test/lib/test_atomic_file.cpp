// AtomicFileWriter: the target appears whole at Commit() or not at all, and write errors throw
// naming the target.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "lib/atomic_file.h"
#include "test/expect_error.h"

namespace gaitlab {
namespace {

namespace fs = std::filesystem;
using test_util::ExpectErrorNaming;

fs::path TempDir() {
  const fs::path d = fs::temp_directory_path() / ("gaitlab_atomic_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int EntriesIn(const fs::path& d) {
  int n = 0;
  for (auto it = fs::directory_iterator(d); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

TEST(AtomicFileWriter, TargetAppearsOnlyAtCommitWithEverythingWritten) {
  const fs::path d = TempDir();
  const std::string path = (d / "out.csv").string();
  {
    AtomicFileWriter w(path);
    w.Stream() << "a,b\n1,2\n";
    EXPECT_FALSE(fs::exists(path));
    w.Commit();
  }
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "a,b\n1,2\n");
  EXPECT_EQ(EntriesIn(d), 1);  // no temporary left
  fs::remove_all(d);
}

TEST(AtomicFileWriter, AbandonedWriterLeavesNeitherTargetNorTemporary) {
  const fs::path d = TempDir();
  const std::string path = (d / "out.csv").string();
  {
    std::ofstream(path) << "old\n";
    AtomicFileWriter w(path);
    w.Stream() << "new, cut mid-li";
  }  // e.g. an exception in the writing loop
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old");  // the previous file is untouched
  EXPECT_EQ(EntriesIn(d), 1);
  fs::remove_all(d);
}

TEST(AtomicFileWriter, FullDeviceIsAnErrorNamingIt) {
  AtomicFileWriter w("/dev/full");
  w.Stream() << std::string(1 << 16, 'x');
  ExpectErrorNaming([&] { w.Commit(); }, {"/dev/full"}, true);
}

TEST(AtomicFileWriter, MissingFolderIsAnErrorNamingTheTarget) {
  ExpectErrorNaming([] { AtomicFileWriter w("/nonexistent-gaitlab-dir/out.csv"); }, {"/nonexistent-gaitlab-dir/out.csv"},
                    true);
}

}  // namespace
}  // namespace gaitlab
