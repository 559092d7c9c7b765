#pragma once
// File output that never leaves a half-written file behind: write to a temporary
// file in the same directory, flush, then rename over the target. File input that
// never blocks or runs away: an input file must be a regular file within a size limit.

#include <cstdint>
#include <string>

namespace waco::common {

// Throws std::runtime_error naming the path on failure; the target is untouched then.
void WriteFileAtomic(const std::string& path, const std::string& content);
// Creates a directory and its parents; throws naming the path on failure.
void MakeDirectories(const std::string& path);
// Puts the directory `staged` at `path` as a whole: when `path` exists, the two
// are exchanged in one step (renameat2 RENAME_EXCHANGE; where the file system
// lacks it, two renames) and the old content is removed; otherwise `staged` is
// renamed to `path`. Both must be on the same file system (siblings are).
// Throws std::runtime_error naming both paths; `path` is untouched then.
void ReplaceDirectory(const std::string& staged, const std::string& path);
// Resolves `relative` against the directory of `base_file` (absolute paths pass).
std::string ResolvePath(const std::string& base_file, const std::string& relative);

// Size limits for input files (far above any shipped file, far below memory).
inline constexpr std::uintmax_t kMaxConfigFileBytes = std::uintmax_t{64} << 20;  // YAML, URDF: 64 MiB
inline constexpr std::uintmax_t kMaxModelFileBytes = std::uintmax_t{1} << 30;    // meshes, IFC: 1 GiB

// Checks, before anything opens it, that `path` is a regular file (a FIFO would
// block the reader forever, a device such as /dev/zero never ends, a directory
// gives a raw library message) of at most `max_bytes`; returns its size. Throws
// std::runtime_error "<path>: cannot open: <reason>" otherwise.
std::uintmax_t CheckInputFile(const std::string& path, std::uintmax_t max_bytes);
// CheckInputFile, then the whole content (the read also stops at `max_bytes`, in
// case the file grows meanwhile). Throws std::runtime_error naming the path.
std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes);

}  // namespace waco::common
