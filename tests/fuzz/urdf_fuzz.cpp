// Fuzz target: a URDF through the robot-model loader, in memory
// (common::RobotModel::ParseUrdf, what LoadUrdf calls after reading the file);
// it documents std::runtime_error naming the source.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "waco/common/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  try {
    waco::common::RobotModel::ParseUrdf(std::string(waco::fuzz::AsText(data, n)), "fuzz.urdf");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
