// Alone in its file: the generated git_rev.h changes with every commit, and
// only this translation unit should recompile then.
#include <mujoco/mujoco.h>

#include "waco/git_rev.h"
#include "waco/runner/run.hpp"

namespace waco::runner {

nlohmann::json BuildInfo() {
  return {{"git", WACO_GIT_REV}, {"compiler", __VERSION__}, {"mujoco", mj_versionString()}};
}

}  // namespace waco::runner
