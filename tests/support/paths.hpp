#pragma once
// The source tree's files, for tests of modules below the simulator.

#include <string>

namespace waco::test {

inline std::string SourcePath(const std::string& rel) { return std::string(WACO_SOURCE_DIR) + "/" + rel; }

}  // namespace waco::test
