#include "lib/atomic_file.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "lib/cluster.h"
#include "lib/error.h"

namespace gaitlab {

AtomicFileWriter::AtomicFileWriter(const std::string& path) : path_(path) {
  struct stat st{};
  // An MPI worker rank writes nothing (lib/cluster.h): its text goes to /dev/null.
  const bool lead = IsLeadProcess();
  const bool special = !lead || (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode));
  if (!special) {
    // Unique per process and writer, so concurrent writers of one path never share a temporary.
    static std::atomic<unsigned long> counter{0};
    tmp_ = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  }
  const std::string open_path = !lead ? "/dev/null" : tmp_.empty() ? path_ : tmp_;
  out_.open(open_path, std::ios::out | std::ios::trunc);
  Require(out_.is_open(), "cannot write '" + path_ + "': " + std::strerror(errno));
}

AtomicFileWriter::~AtomicFileWriter() {
  if (done_) return;
  out_.close();
  if (!tmp_.empty()) std::remove(tmp_.c_str());
}

void AtomicFileWriter::Check() const {
  Require(!out_.fail(), "cannot write '" + path_ + "': write failed (disk full?)");
}

void AtomicFileWriter::Commit() {
  Require(!done_, "AtomicFileWriter::Commit called twice for '" + path_ + "'");
  out_.flush();
  Check();
  out_.close();
  Require(!out_.fail(), "cannot write '" + path_ + "': closing failed (disk full?)");
  done_ = true;
  if (tmp_.empty()) return;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp_.c_str());
    throw Error("cannot write '" + path_ + "': rename of its temporary failed: " + why);
  }
}

}  // namespace gaitlab
