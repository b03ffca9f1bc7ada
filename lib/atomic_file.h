// A streamed output file that appears whole or not at all (e.g. a trajectory CSV written tick
// by tick): the text goes to a temporary beside the target and is renamed onto it by Commit(),
// so a kill or a full disk never leaves a file cut mid-line under the target's name. Targets
// that are not regular files (/dev/stdout, /dev/full, a pipe) cannot be renamed onto: they are
// written directly, and a write error still throws.
#pragma once

#include <fstream>
#include <string>

namespace gaitlab {

class AtomicFileWriter {
 public:
  /// Opens the temporary (or the target itself, when it exists and is not a regular file);
  /// throws Error naming `path` if it cannot.
  explicit AtomicFileWriter(const std::string& path);
  /// Removes the temporary unless Commit() succeeded.
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  std::ostream& Stream() { return out_; }
  /// Throws Error naming the target if a write has failed so far (cheap: reads the stream state).
  void Check() const;
  /// Flushes, closes and renames the temporary onto the target; throws Error naming the target
  /// on any failure (the temporary is then removed).
  void Commit();

 private:
  std::string path_, tmp_;  ///< tmp_ empty: writing the target directly
  std::ofstream out_;
  bool done_ = false;
};

}  // namespace gaitlab
