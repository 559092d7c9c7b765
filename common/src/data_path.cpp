#include "waco/common/data_path.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace waco::common {

namespace {

namespace fs = std::filesystem;

constexpr const char* kMarker = "robot_models/waco/waco.urdf";

bool HoldsData(const fs::path& root) {
  std::error_code ec;
  return !root.empty() && fs::is_regular_file(root / kMarker, ec);
}

fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::string FindDataRoot() {
  std::vector<fs::path> tried;
  if (const char* env = std::getenv("WACO_DATA_DIR"); env != nullptr && *env != '\0') {
    // An explicit setting is never silently replaced by another root.
    if (HoldsData(env)) return fs::path(env).lexically_normal().string();
    throw std::runtime_error(std::string("WACO_DATA_DIR = '") + env + "' holds no " + kMarker);
  }
  if (const fs::path dir = ExecutableDir(); !dir.empty()) {
    tried.push_back((dir / ".." / "share" / "waco-twin").lexically_normal());
    if (HoldsData(tried.back())) return tried.back().string();
  }
  tried.emplace_back(WACO_SOURCE_DIR);
  if (HoldsData(tried.back())) return tried.back().string();
  std::string msg = "waco-twin's data (robot model, configs, scenes) was not found; looked in";
  for (const auto& t : tried) msg += " '" + t.string() + "'";
  throw std::runtime_error(msg + "; set WACO_DATA_DIR to the folder that holds " + kMarker);
}

}  // namespace

const std::string& DataRoot() {
  static const std::string root = FindDataRoot();
  return root;
}

std::string DataPath(const std::string& relative) {
  if (!relative.empty() && relative.front() == '/')
    throw std::invalid_argument("DataPath('" + relative + "'): the path must be relative to the data root");
  return DataRoot() + "/" + relative;
}

}  // namespace waco::common
