// Fuzz target: the motor controller's serial stream as the base driver reads it:
// roboteq::LineSplitter (CR-terminated lines), then roboteq::ParseAnswer on each
// line and FaultNames on a fault answer. Pure functions: nothing may throw. An
// answer's value count must fit its array.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_support.hpp"
#include "waco/drivers/roboteq/roboteq_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  namespace rq = waco::drivers::roboteq;
  waco::fuzz::ForEachLine<rq::LineSplitter>(data, n, [](const std::string& line) {
    const rq::Answer a = rq::ParseAnswer(line);
    if (a.count < 0 || a.count > rq::kNumEncoderInputs) std::abort();
    if (a.kind == rq::Answer::Kind::kFaults) rq::FaultNames(a.fault_flags);
  });
  return 0;
}
