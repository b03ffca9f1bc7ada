#include "lib/dir_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "lib/cluster.h"
#include "lib/error.h"
#include "lib/io.h"

namespace gaitlab {

namespace {

// The pid written in a lock file ("" if unreadable).
std::string LockOwner(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "unknown" : s;
}

}  // namespace

DirLock::DirLock(const std::string& dir) : path_(dir + "/.lock") {
  // Lock dir/.lock; retry if the file we locked was removed by its previous owner meanwhile.
  if (!IsLeadProcess()) return;  // the lead's lock stands for the whole MPI job (lib/cluster.h)
  MakeDirectories(dir);
  for (;;) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    Require(fd >= 0, "cannot create '" + path_ + "': " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      const std::string owner = LockOwner(fd);
      ::close(fd);
      Require(err != EWOULDBLOCK, dir + " is in use by another gaitlab run (pid " + owner + ")");
      throw Error("cannot lock '" + path_ + "': " + std::strerror(err));
    }
    struct stat locked {}, current {};
    if (::fstat(fd, &locked) == 0 && ::stat(path_.c_str(), &current) == 0 && locked.st_ino == current.st_ino &&
        locked.st_dev == current.st_dev) {
      fd_ = fd;
      break;
    }
    ::close(fd);  // unlinked by the previous owner after we opened it: take the new file
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The pid is only for the message of a competing run; the lock holds without it.
  }
}

DirLock::~DirLock() {
  // Remove the file while still holding the lock, then release it.
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);
}

}  // namespace gaitlab
