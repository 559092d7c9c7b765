#pragma once
// File output that never leaves a half-written file behind: write to a temporary
// file in the same directory, flush, then rename over the target.

#include <string>

namespace waco::common {

// Throws std::runtime_error naming the path on failure; the target is untouched then.
void WriteFileAtomic(const std::string& path, const std::string& content);
// Creates a directory and its parents; throws naming the path on failure.
void MakeDirectories(const std::string& path);
// Resolves `relative` against the directory of `base_file` (absolute paths pass).
std::string ResolvePath(const std::string& base_file, const std::string& relative);

}  // namespace waco::common
