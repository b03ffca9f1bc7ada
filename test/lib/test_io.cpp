// File output: WriteFileAtomic writes, overwrites, leaves no temporary file behind, leaves the
// old file intact when it cannot finish, and keeps whole contents under concurrent writers;
// ReadFile, MakeDirectories and FileExists.
#include "lib/io.h"

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "lib/error.h"
#include "test/expect_error.h"

namespace gaitlab {
namespace {

namespace fs = std::filesystem;

// A fresh, empty directory per test.
class Io : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / ("gaitlab_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::set<std::string> Entries() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.insert(e.path().filename().string());
    return out;
  }
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  fs::path dir_;
};

TEST_F(Io, WriteFileAtomicWritesANewFile) {
  const std::string p = Path("new.txt");
  WriteFileAtomic(p, "hello\n");
  EXPECT_EQ(Slurp(p), "hello\n");
  EXPECT_EQ(Entries(), std::set<std::string>{"new.txt"});
}

TEST_F(Io, WriteFileAtomicOverwritesAnExistingFile) {
  const std::string p = Path("f.txt");
  WriteFileAtomic(p, std::string(10000, 'a'));
  WriteFileAtomic(p, "short");
  EXPECT_EQ(Slurp(p), "short");  // truncated to the new contents, nothing of the old left
  WriteFileAtomic(p, "");
  EXPECT_EQ(Slurp(p), "");
  EXPECT_TRUE(FileExists(p));
}

TEST_F(Io, WriteFileAtomicLeavesNoTemporaryFileBehind) {
  for (int i = 0; i < 20; ++i) WriteFileAtomic(Path("f.json"), "{\"i\": " + std::to_string(i) + "}");
  WriteFileAtomic(Path("g.json"), "{}");
  EXPECT_EQ(Entries(), (std::set<std::string>{"f.json", "g.json"}));
  EXPECT_EQ(Slurp(Path("f.json")), "{\"i\": 19}");
}

TEST_F(Io, WriteFileAtomicKeepsBinaryContentsExactly) {
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes.push_back(static_cast<char>(i));
  bytes += std::string(3, '\0') + std::string(1 << 20, 'z');  // NULs and a 1 MiB tail
  WriteFileAtomic(Path("b.bin"), bytes);
  EXPECT_EQ(Slurp(Path("b.bin")), bytes);
  EXPECT_EQ(ReadFile(Path("b.bin")), bytes);
}

TEST_F(Io, WriteFileAtomicIntoAMissingFolderIsAnErrorNamingThePathAndCreatesNothing) {
  const std::string p = Path("no/such/folder/f.txt");
  try {
    WriteFileAtomic(p, "x");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(Path("no/such/folder")), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Entries().empty());
}

TEST_F(Io, WriteFileAtomicThatCannotReplaceTheTargetLeavesItIntactAndNoTemporary) {
  // The target is a non-empty directory: the temporary is written, the rename fails.
  const std::string p = Path("target");
  fs::create_directories(p);
  std::ofstream(p + "/inside.txt") << "old";
  EXPECT_THROW(WriteFileAtomic(p, "new"), Error);
  EXPECT_EQ(Slurp(p + "/inside.txt"), "old");
  EXPECT_EQ(Entries(), std::set<std::string>{"target"});
}

TEST_F(Io, WriteFileAtomicInAReadOnlyFolderLeavesTheOldFileIntact) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  const std::string p = Path("keep.txt");
  WriteFileAtomic(p, "old contents");
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec, fs::perm_options::replace);
  EXPECT_THROW(WriteFileAtomic(p, "new contents"), Error);
  fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
  EXPECT_EQ(Slurp(p), "old contents");
  EXPECT_EQ(Entries(), std::set<std::string>{"keep.txt"});
}

// A write that fails half-way (here: the file-size limit, which holds for root as well).
TEST_F(Io, WriteFileAtomicThatFailsHalfWayLeavesTheOldFileIntactAndNoTemporary) {
  const std::string p = Path("keep.txt");
  WriteFileAtomic(p, "old contents");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  auto* previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    WriteFileAtomic(p, std::string(1 << 20, 'n'));
  } catch (const Error& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous);
  EXPECT_TRUE(threw);
  EXPECT_EQ(Slurp(p), "old contents");
  EXPECT_EQ(Entries(), std::set<std::string>{"keep.txt"});
}

// Readers never see a partial file, and concurrent writers of the same path (threads of one
// process, e.g. parallel rollouts saving a shared summary) each either land whole or not at all.
TEST_F(Io, ConcurrentWritersOfOnePathNeverFailAndLeaveOneWholeContents) {
  const std::string p = Path("shared.txt");
  WriteFileAtomic(p, std::string(4096, '-'));
  std::atomic<int> errors{0}, torn{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      const std::string mine(4096, static_cast<char>('a' + t));
      for (int i = 0; i < 100; ++i) {
        try {
          WriteFileAtomic(p, mine);
        } catch (const Error&) {
          ++errors;
        }
      }
    });
  std::thread reader([&] {
    while (!stop) {
      const std::string s = Slurp(p);
      if (s.size() != 4096 || s.find_first_not_of(s[0]) != std::string::npos) ++torn;
    }
  });
  for (auto& th : threads) th.join();
  stop = true;
  reader.join();
  EXPECT_EQ(errors.load(), 0) << "WriteFileAtomic threw under concurrent writers of one path";
  EXPECT_EQ(torn.load(), 0) << "a reader saw a partial or mixed file";
  const std::string final_contents = Slurp(p);
  ASSERT_EQ(final_contents.size(), 4096u);
  EXPECT_EQ(final_contents.find_first_not_of(final_contents[0]), std::string::npos) << "mixed contents";
  EXPECT_EQ(Entries(), std::set<std::string>{"shared.txt"});
}

TEST_F(Io, ReadFileOfAMissingFileIsAnErrorNamingIt) {
  const std::string p = Path("absent.txt");
  try {
    ReadFile(p);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

TEST_F(Io, MakeDirectoriesCreatesParentsAndAcceptsAnExistingFolder) {
  const std::string p = Path("a/b/c");
  MakeDirectories(p);
  EXPECT_TRUE(fs::is_directory(p));
  EXPECT_NO_THROW(MakeDirectories(p));
  EXPECT_TRUE(FileExists(p));
  EXPECT_FALSE(FileExists(Path("a/b/d")));
}

TEST_F(Io, MakeDirectoriesThroughAFileIsAnErrorNamingThePath) {
  WriteFileAtomic(Path("plain"), "x");
  const std::string p = Path("plain/sub");
  try {
    MakeDirectories(p);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gaitlab

namespace gaitlab {
namespace {

double SecondsOf(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(ReadFileBounds, AFileUpToTheLimitIsReadWhole) {
  const std::string p = ::testing::TempDir() + "/gaitlab_io_limit_" + std::to_string(::getpid());
  const std::string text(1000, 'x');
  std::ofstream(p) << text;
  EXPECT_EQ(ReadFile(p, "", 1000), text);
  std::remove(p.c_str());
}

TEST(ReadFileBounds, AFileOverTheLimitIsAnErrorNamingItAndTheLimit) {
  const std::string p = ::testing::TempDir() + "/gaitlab_io_over_" + std::to_string(::getpid());
  std::ofstream(p) << std::string(1001, 'x');
  test_util::ExpectErrorNaming([&] { ReadFile(p, "config file", 1000); }, {"config file", p, "1000 bytes"}, true);
  std::remove(p.c_str());
}

TEST(ReadFileBounds, AnEndlessDeviceStopsAtTheDefaultLimitWithinSeconds) {
  // /dev/zero never ends: without the bound this ran ~35 s into std::bad_alloc.
  const double s = SecondsOf([] {
    test_util::ExpectErrorNaming([] { ReadFile("/dev/zero", "URDF file"); },
                                 {"URDF file '/dev/zero'", std::to_string(kMaxInputBytes)}, true);
  });
  EXPECT_LT(s, 10.0);
}

TEST(ReadFileBounds, ADirectoryIsAnErrorNamingIt) {
  test_util::ExpectErrorNaming([] { ReadFile(::testing::TempDir()); }, {::testing::TempDir(), "directory"}, true);
}

}  // namespace
}  // namespace gaitlab
