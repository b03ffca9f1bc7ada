// File output that never leaves a half-written file behind.
#pragma once

#include <cstddef>
#include <string>

namespace gaitlab {

/// Writes `contents` to `path` atomically: a temporary file in the same folder, flushed and
/// fsync'd, then renamed over `path`. A crash leaves either the old file or the new one.
void WriteFileAtomic(const std::string& path, const std::string& contents);

/// Largest input ReadFile accepts by default: 64 MiB. Every file the project reads (URDF,
/// config, policy, model, checkpoint) is under a few MiB; the bound turns a wrong path such as
/// /dev/zero or a runaway file into an error within a fraction of a second instead of a
/// minute-long std::bad_alloc.
constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;

/// Reads a whole file of at most `max_bytes` (at most max_bytes + 1 bytes are ever read, so
/// endless devices and pipes end too). Throws Error naming the file, as "cannot open <kind>
/// 'path'" etc. (`kind` e.g. "URDF file"; empty: just the path), if it cannot be opened or
/// read, is a directory, or is larger than `max_bytes`.
std::string ReadFile(const std::string& path, const std::string& kind = "",
                     std::size_t max_bytes = kMaxInputBytes);

/// Creates a directory and its parents (no error if it exists).
void MakeDirectories(const std::string& path);

bool FileExists(const std::string& path);

/// PREFIX/share/gaitlab when the running program is an installed one (PREFIX/bin/gaitlab beside
/// it, as `cmake --install` lays it out), else "": where an installed CLI finds the robots and
/// plot scripts instead of the source tree it was built from.
std::string InstalledShareDir();

}  // namespace gaitlab
