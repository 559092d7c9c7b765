#pragma once
// Where the shipped data lives (robot model, configs, scenes, scenarios), so that
// a built or installed binary finds it wherever it runs. Paths below the data root
// mirror the source tree: DataPath("robot_models/waco/waco.urdf").
//
// The root, first match wins:
//   1. the environment variable WACO_DATA_DIR;
//   2. <directory of the executable>/../share/waco-twin (what `cmake --install`
//      lays out: bin/waco beside share/waco-twin/);
//   3. the source tree the binary was built from (a build directory's binaries).
// A root counts only when it holds robot_models/waco/waco.urdf. Thread-safe.

#include <string>

namespace waco::common {

// Throws std::runtime_error naming every place it looked when none holds the data.
const std::string& DataRoot();
// DataRoot() + "/" + relative (relative must not start with '/').
std::string DataPath(const std::string& relative);

}  // namespace waco::common
