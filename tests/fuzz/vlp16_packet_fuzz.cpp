// Fuzz target: VLP-16 datagrams through the driver's pure codec and assembler.
// The whole input is decoded as one data packet (DecodeDataPacket, then
// PacketToPoints) and as one position packet (DecodePositionPacket); then it is
// cut into 1206-byte datagrams, arriving one packet period apart, that the
// driver's ScanAssembler turns into revolutions. Nothing may throw; every point
// must be finite.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "waco/drivers/vlp16/scan_assembler.hpp"
#include "waco/drivers/vlp16/vlp16_protocol.hpp"

namespace {

namespace v = waco::drivers::vlp16;

void CheckPoints(const std::vector<v::FiringPoint>& points) {
  for (const v::FiringPoint& p : points)
    if (!(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) && std::isfinite(p.t_offset_s)))
      std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  v::DataPacket packet;
  std::vector<v::FiringPoint> points;
  if (v::DecodeDataPacket(data, n, &packet) == v::DecodeStatus::kOk) {
    v::PacketToPoints(packet, points);
    CheckPoints(points);
  }
  v::PositionPacket position;
  v::DecodePositionPacket(data, n, &position);

  v::ScanAssembler assembler(v::ScanAssembler::Params{});
  std::vector<waco::hal::LidarScan> scans;
  for (std::size_t i = 0; i + v::kDataPacketBytes <= n; i += v::kDataPacketBytes) {
    if (v::DecodeDataPacket(data + i, v::kDataPacketBytes, &packet) != v::DecodeStatus::kOk) continue;
    const double t_arrival_s = static_cast<double>(i / v::kDataPacketBytes) * v::kPacketPeriod_s;
    assembler.Feed(packet, t_arrival_s, scans);
  }
  return 0;
}
