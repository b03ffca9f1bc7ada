#include "lib/io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "lib/cluster.h"
#include "lib/error.h"

namespace gaitlab {

void WriteFileAtomic(const std::string& path, const std::string& contents) {
  if (!IsLeadProcess()) return;  // an MPI worker rank writes nothing (lib/cluster.h)
  // Unique per process and call, so concurrent writers of one path never share a temporary.
  static std::atomic<unsigned long> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  Require(fd >= 0, "cannot write '" + tmp + "': " + std::strerror(errno));
  size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error("cannot write '" + tmp + "': " + why);
    }
    done += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error("cannot rename '" + tmp + "' to '" + path + "': " + why);
  }
}

std::string ReadFile(const std::string& path, const std::string& kind, std::size_t max_bytes) {
  const std::string what = (kind.empty() ? "" : kind + " ") + "'" + path + "'";
  std::error_code ec;
  Require(!std::filesystem::is_directory(path, ec), [&] { return "cannot read " + what + ": it is a directory"; });
  std::ifstream in(path, std::ios::binary);
  Require(in.good(), [&] { return "cannot open " + what; });
  std::string out;
  char buf[1 << 16];
  while (out.size() <= max_bytes) {
    const std::size_t want = std::min(sizeof buf, max_bytes + 1 - out.size());
    in.read(buf, static_cast<std::streamsize>(want));
    out.append(buf, static_cast<std::size_t>(in.gcount()));
    if (!in) break;
  }
  Require(!in.bad(), [&] { return "cannot read " + what; });
  Require(out.size() <= max_bytes, [&] {
    return what + " is larger than the limit of " + std::to_string(max_bytes) +
           " bytes; is it the right file?";
  });
  return out;
}

void MakeDirectories(const std::string& path) {
  if (!IsLeadProcess()) return;
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  Require(!ec, "cannot create directory '" + path + "': " + ec.message());
}

bool FileExists(const std::string& path) { return std::filesystem::exists(path); }

std::string InstalledShareDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const std::filesystem::path share = exe.parent_path().parent_path() / "share" / "gaitlab";
  return std::filesystem::is_directory(share, ec) ? share.string() : "";
}

}  // namespace gaitlab
