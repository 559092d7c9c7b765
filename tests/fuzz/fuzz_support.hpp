#pragma once
// What the libFuzzer targets (tests/fuzz/*_fuzz.cpp) share: loaders that take a
// path get the fuzz input as a file in a per-process scratch folder, and files a
// loaded input names relative to itself (a scenario's site, a site's mesh)
// resolve there to the source tree's real files through symbolic links.
//
// The scratch folder is /dev/shm/waco_fuzz_<pid> (memory, no disk I/O per
// input), else $TMPDIR/waco_fuzz_<pid>, else /tmp/waco_fuzz_<pid>; it is removed
// at exit (std::filesystem::remove_all removes the links, never what they name).
// Nothing is ever written into the source tree.
//
// Threads: libFuzzer calls a target from one thread; so do these functions.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace waco::fuzz {

// The scratch folder of this process (created on first use).
const std::string& ScratchDir();

// Writes data[0, n) to ScratchDir()/relative (its folders created, the file
// replaced) and returns the file's path.
std::string WriteInput(const std::string& relative, const std::uint8_t* data, std::size_t n);

// ScratchDir()/scratch_relative becomes a link to WACO_SOURCE_DIR/source_relative
// (once; a later call for the same name does nothing).
void LinkSource(const std::string& source_relative, const std::string& scratch_relative);

// ScratchDir()/scratch_relative becomes a real folder holding one link per entry
// of WACO_SOURCE_DIR/source_relative, except the entry named `except` (where an
// input is written instead), so an input there sees the folder's other files.
void MirrorSourceDir(const std::string& source_relative, const std::string& scratch_relative,
                     const std::string& except);

// The input as text (libFuzzer's bytes are not NUL-terminated).
inline std::string_view AsText(const std::uint8_t* data, std::size_t n) {
  return {reinterpret_cast<const char*>(data), n};
}

// The complete lines of the input as a driver's line splitter (`Splitter`,
// default-constructed: the driver's maximum line length) cuts them, one call of
// on_line(const std::string&) each.
template <class Splitter, class OnLine>
void ForEachLine(const std::uint8_t* data, std::size_t n, OnLine&& on_line) {
  Splitter splitter;
  std::vector<std::string> lines;
  splitter.Feed(reinterpret_cast<const char*>(data), n, lines);
  for (const std::string& line : lines) on_line(line);
}

}  // namespace waco::fuzz
