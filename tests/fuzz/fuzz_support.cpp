#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace waco::fuzz {

namespace fs = std::filesystem;

namespace {

// The first of the candidate parents that is a writable folder.
fs::path ScratchParent() {
  const char* tmpdir = std::getenv("TMPDIR");
  for (const char* candidate : {"/dev/shm", tmpdir, "/tmp"}) {
    if (candidate != nullptr && access(candidate, W_OK | X_OK) == 0) return candidate;
  }
  throw std::runtime_error("fuzz_support: no writable scratch folder (/dev/shm, $TMPDIR, /tmp)");
}

void RemoveScratch() {
  std::error_code ec;
  fs::remove_all(ScratchDir(), ec);
}

fs::path SourcePath(const std::string& relative) { return fs::path(WACO_SOURCE_DIR) / relative; }

}  // namespace

const std::string& ScratchDir() {
  static const std::string dir = [] {
    const fs::path d = ScratchParent() / ("waco_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  // Registered after `dir` is constructed, so it runs before `dir` is destroyed.
  static const int cleanup = std::atexit(RemoveScratch);
  (void)cleanup;
  return dir;
}

std::string WriteInput(const std::string& relative, const std::uint8_t* data, std::size_t n) {
  const fs::path path = fs::path(ScratchDir()) / relative;
  fs::create_directories(path.parent_path());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error("fuzz_support: cannot write " + path.string());
  const std::size_t written = n == 0 ? 0 : std::fwrite(data, 1, n, f);
  std::fclose(f);
  if (written != n) throw std::runtime_error("fuzz_support: short write to " + path.string());
  return path.string();
}

void LinkSource(const std::string& source_relative, const std::string& scratch_relative) {
  const fs::path link = fs::path(ScratchDir()) / scratch_relative;
  if (fs::is_symlink(link)) return;
  fs::create_directories(link.parent_path());
  fs::create_symlink(SourcePath(source_relative), link);
}

void MirrorSourceDir(const std::string& source_relative, const std::string& scratch_relative,
                     const std::string& except) {
  const fs::path dir = fs::path(ScratchDir()) / scratch_relative;
  fs::create_directories(dir);
  for (const fs::directory_entry& e : fs::directory_iterator(SourcePath(source_relative))) {
    const std::string name = e.path().filename().string();
    if (name == except || fs::is_symlink(dir / name)) continue;
    fs::create_symlink(e.path(), dir / name);
  }
}

}  // namespace waco::fuzz
