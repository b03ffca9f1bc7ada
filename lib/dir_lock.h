// An exclusive lock on an output folder, so that two gaitlab runs never write into the same one.
//
//     DirLock lock(out_dir);   // throws Error "OUT is in use by another gaitlab run (pid N)"
//     ... write into out_dir ...
//                              // released when `lock` goes out of scope or the process ends
//
// The lock is flock(2) on OUT/.lock, which holds the owner's pid for the message.  The kernel
// releases it when the process dies (kill -9 included), so a crashed run never leaves the folder
// locked; the file itself is removed on release.  flock locks belong to an open file, so a second
// DirLock on the same folder fails within one process as well.
#pragma once

#include <string>

namespace gaitlab {

class DirLock {
 public:
  /// Creates `dir` if needed and locks it; throws Error if another run holds it.
  explicit DirLock(const std::string& dir);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  std::string path_;  // dir/.lock
  int fd_ = -1;
};

}  // namespace gaitlab
