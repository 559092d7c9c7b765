// Fuzz target: the laser head's serial stream as its driver reads it:
// laser_head::LineSplitter (CR LF lines), then laser_head::ParseAnswer on each
// line and ErrorName on an error answer. Pure functions: nothing may throw. A
// parsed answer must name a one-digit device and, for a distance, a finite
// non-negative range.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_support.hpp"
#include "waco/drivers/laser_head/laser_head_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  namespace lh = waco::drivers::laser_head;
  waco::fuzz::ForEachLine<lh::LineSplitter>(data, n, [](const std::string& line) {
    const lh::Answer a = lh::ParseAnswer(line);
    if (a.kind == lh::Answer::Kind::kMalformed) return;
    if (a.device_id < 0 || a.device_id > lh::kMaxDeviceId) std::abort();
    if (a.kind == lh::Answer::Kind::kDistance && !(std::isfinite(a.distance_m) && a.distance_m >= 0.0)) std::abort();
    if (a.kind == lh::Answer::Kind::kError) lh::ErrorName(a.error_code);
  });
  return 0;
}
