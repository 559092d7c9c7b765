#include "waco/drivers/vlp16/scan_assembler.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "waco/common/config.hpp"

namespace waco::drivers::vlp16 {

namespace {

constexpr double kGapPeriods = 1.5;   // a step longer than this many packet periods is a gap
constexpr std::int64_t kHalfHour_us = kMicrosecondsPerHour / 2;
constexpr double kSecondsPerMicrosecond = 1e-6;

ClockMapper::Params MapperParams(const ScanAssembler::Params& p) {
  ClockMapper::Params m;
  m.wrap_period_s = kTimestampWrap_s;
  m.window_s = p.clock_window_s;
  return m;
}

// b - a in microseconds, wrapped into (-half an hour, +half an hour].
std::int64_t WrappedDelta_us(std::uint32_t a, std::uint32_t b) {
  std::int64_t d = static_cast<std::int64_t>(b) - static_cast<std::int64_t>(a);
  if (d <= -kHalfHour_us) d += kMicrosecondsPerHour;
  if (d > kHalfHour_us) d -= kMicrosecondsPerHour;
  return d;
}

// Time of the last firing of block k after the packet's timestamp.
double BlockLastFiringOffsetS(int k) { return FiringOffsetS(k * kSequencesPerBlock + 1, kLasers - 1); }

}  // namespace

void ScanAssembler::Params::Validate() const {
  common::RequirePositive(max_revolution_s, "max_revolution_s");
  common::RequireInRange(max_reorder_s, 0.0, 0.5 * kTimestampWrap_s, "max_reorder_s");
  common::RequirePositive(clock_window_s, "clock_window_s");
}

ScanAssembler::ScanAssembler(const Params& params) : params_(params), mapper_(MapperParams(params)) {
  params_.Validate();
  points_.reserve(kBlocksPerPacket * kRecordsPerBlock);
}

bool ScanAssembler::CheckTimestamp(std::uint32_t timestamp_us) {
  if (!have_previous_) return true;
  const std::int64_t d_us = WrappedDelta_us(previous_timestamp_us_, timestamp_us);
  if (d_us <= 0) {
    if (-d_us * kSecondsPerMicrosecond <= params_.max_reorder_s) {
      ++counters_.out_of_order;
      return false;
    }
    // The device clock went back: restart the mapping and the revolution.
    ++counters_.clock_restarts;
    if (in_revolution_) DropRevolution();
    mapper_ = ClockMapper(MapperParams(params_));
    previous_block_azimuth_centideg_ = -1;
    return true;
  }
  const double d_s = d_us * kSecondsPerMicrosecond;
  if (d_s > kGapPeriods * kPacketPeriod_s) {
    ++counters_.gap_events;
    counters_.missing_packets += static_cast<std::uint64_t>(std::llround(d_s / kPacketPeriod_s) - 1);
  }
  return true;
}

void ScanAssembler::StartRevolution(double t_robot_s, double t_device_s) {
  in_revolution_ = true;
  current_ = hal::LidarScan();
  current_.t_start_s = t_robot_s;
  current_.points.reserve(last_scan_points_ + last_scan_points_ / 8);
  start_device_s_ = t_device_s;
  last_firing_device_s_ = t_device_s;
}

void ScanAssembler::DropRevolution() {
  ++counters_.revolutions_dropped;
  in_revolution_ = false;
  current_.points.clear();
}

void ScanAssembler::FinishRevolution(double t_arrival_s, std::vector<hal::LidarScan>& out) {
  in_revolution_ = false;
  current_.t_end_s = current_.t_start_s + (last_firing_device_s_ - start_device_s_);
  current_.t_arrival_s = t_arrival_s;
  current_.sequence = next_sequence_++;
  last_scan_points_ = current_.points.size();
  ++counters_.scans;
  out.push_back(std::move(current_));
  current_ = hal::LidarScan();
}

int ScanAssembler::Feed(const DataPacket& packet, double t_arrival_s, std::vector<hal::LidarScan>& out) {
  if (!CheckTimestamp(packet.timestamp_us)) return 0;
  have_previous_ = true;
  previous_timestamp_us_ = packet.timestamp_us;
  ++counters_.packets;

  // Map the packet's last firing (when it left the sensor); back to its first.
  const double t_device_wrapped_s = packet.timestamp_us * kSecondsPerMicrosecond;
  const double t_robot_s = mapper_.ToRobot(t_device_wrapped_s + kLastFiringOffset_s, t_arrival_s) - kLastFiringOffset_s;
  const double t_device_s = mapper_.last_device_s() - kLastFiringOffset_s;

  points_.clear();
  PacketToPoints(packet, points_);
  std::size_t next_point = 0;
  int delivered = 0;
  for (int k = 0; k < kBlocksPerPacket; ++k) {
    const int azimuth = packet.blocks[k].azimuth_centideg;
    const double block_offset_s = FiringOffsetS(k * kSequencesPerBlock, 0);
    if (in_revolution_ && t_device_s + block_offset_s - start_device_s_ > params_.max_revolution_s) DropRevolution();
    const bool wrapped = previous_block_azimuth_centideg_ >= 0 && azimuth < previous_block_azimuth_centideg_;
    const bool first = previous_block_azimuth_centideg_ < 0;
    previous_block_azimuth_centideg_ = azimuth;
    if (wrapped && in_revolution_) {
      FinishRevolution(t_arrival_s, out);
      ++delivered;
    }
    if (wrapped || (first && params_.deliver_first_partial))
      StartRevolution(t_robot_s + block_offset_s, t_device_s + block_offset_s);

    const std::size_t begin = next_point;
    while (next_point < points_.size() && points_[next_point].block == k) ++next_point;
    if (!in_revolution_) continue;
    const double offset_in_scan_s = t_device_s - start_device_s_;
    for (std::size_t i = begin; i < next_point; ++i) {
      const FiringPoint& f = points_[i];
      hal::LidarPoint p;
      p.x_m = static_cast<float>(f.x_m);
      p.y_m = static_cast<float>(f.y_m);
      p.z_m = static_cast<float>(f.z_m);
      p.intensity = static_cast<float>(f.reflectivity);
      p.t_offset_s = static_cast<float>(offset_in_scan_s + f.t_offset_s);
      p.ring = static_cast<std::uint8_t>(f.ring);
      current_.points.push_back(p);
    }
    last_firing_device_s_ = t_device_s + BlockLastFiringOffsetS(k);
  }
  return delivered;
}

}  // namespace waco::drivers::vlp16
