// File output that never leaves a half-written file behind.
#pragma once

#include <string>

namespace gaitlab {

/// Writes `contents` to `path` atomically: a temporary file in the same folder, flushed and
/// fsync'd, then renamed over `path`. A crash leaves either the old file or the new one.
void WriteFileAtomic(const std::string& path, const std::string& contents);

/// Reads a whole file; throws Error naming the file if it cannot be read.
std::string ReadFile(const std::string& path);

/// Creates a directory and its parents (no error if it exists).
void MakeDirectories(const std::string& path);

bool FileExists(const std::string& path);

}  // namespace gaitlab
