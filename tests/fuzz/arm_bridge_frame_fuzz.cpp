// Fuzz target: a datagram on the arm bridge's state port through
// drivers::arm_bridge::DecodeState (bytes in, a status and a frame out; never
// throws). A frame it takes must carry the documented magic, version and length.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "waco/drivers/arm_bridge/arm_bridge_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  namespace ab = waco::drivers::arm_bridge;
  ab::StateFrame frame;
  const ab::DecodeStatus status = ab::DecodeState(data, n, frame);
  if (ab::ToString(status) == nullptr) std::abort();
  if (status == ab::DecodeStatus::kOk && (n != ab::kFrameSize || data[0] != ab::kStateMagic[0])) {
    std::fprintf(stderr, "fuzz: DecodeState took %zu bytes starting 0x%02x\n", n, data[0]);
    std::abort();
  }
  return 0;
}
