// Fuzz target: the MTi's serial byte stream as its driver reads it: an
// XbusParser fed in reads of a size picked by byte 0 (1..64 bytes), every
// message it yields decoded as each answer the driver understands (Error,
// DeviceID, SetOutputConfiguration acknowledge, Configuration, MTData2) and a
// status word described. Nothing may throw; a yielded message's data must fit
// the parser's maximum.

#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "waco/drivers/xsens/xbus_protocol.hpp"

namespace {

namespace x = waco::drivers::xsens;
constexpr std::size_t kReadSizeChoices = 64;

void DecodeAll(const x::Message& m) {
  x::MidName(m.mid);
  if (const auto code = x::DecodeError(m)) x::ErrorCodeName(*code);
  x::DecodeDeviceId(m);
  x::DecodeOutputConfiguration(m);
  x::DecodeConfiguration(m);
  if (const auto d = x::DecodeMtData2(m); d && d->status_word) x::DescribeStatusFault(*d->status_word);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  if (n < 1) return 0;
  const std::size_t read_size = 1 + data[0] % kReadSizeChoices;
  x::XbusParser parser;
  x::Message m;
  for (std::size_t i = 1; i < n; i += read_size) {
    parser.Feed(data + i, std::min(read_size, n - i));
    while (parser.Next(m)) {
      if (m.data.size() > x::kDefaultMaxDataLength) std::abort();
      DecodeAll(m);
    }
  }
  return 0;
}
