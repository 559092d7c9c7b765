// Fuzz target: a head calibration file through fine_localization::
// LoadHeadCalibration (a scenario's `stack.station.calibration_file`).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "yaml_errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  const std::string path = waco::fuzz::WriteInput("head_calibration.yaml", data, n);
  waco::fuzz::ExpectYamlLoaderErrors([&] { waco::fine_localization::LoadHeadCalibration(path); });
  return 0;
}
