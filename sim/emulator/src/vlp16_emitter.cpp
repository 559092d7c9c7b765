#include "waco/emulator/vlp16_emitter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "waco/common/config.hpp"

namespace waco::emulator {

namespace {

constexpr double kMicrosecondsPerSecond = 1e6;
constexpr std::int64_t kSecondsPerDay = 86400;
constexpr std::int64_t kSecondsPerHour = 3600;
constexpr std::int64_t kSecondsPerMinute = 60;
constexpr long kMaxDistance2mm = 0xFFFF;
constexpr long kMaxReflectivity = 0xFF;
constexpr double kMinRateHz = 5.0, kMaxRateHz = 20.0;   // the VLP-16's 300-1200 rpm

void Put16(Vlp16Packet& out, std::size_t offset, std::uint16_t v) {
  out[offset] = static_cast<std::uint8_t>(v & 0xFF);
  out[offset + 1] = static_cast<std::uint8_t>(v >> 8);
}

template <std::size_t N>
void Put32(std::array<std::uint8_t, N>& out, std::size_t offset, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) out[offset + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

// The firing-order laser id of a ring (ring = laser even ? laser / 2 : 8 + laser / 2).
int LaserOfRing(int ring) {
  const int half = hal::kNumLidarRings / 2;
  return ring < half ? 2 * ring : 2 * (ring - half) + 1;
}

// "$GPRMC,hhmmss,V,,,,,,,,,,N*CS\r\n": no fix (V), no position, no date, mode N.
std::string VoidRmcSentence(std::int64_t second_of_day) {
  char time_of_day[16];
  std::snprintf(time_of_day, sizeof(time_of_day), "%02d%02d%02d",
                static_cast<int>(second_of_day / kSecondsPerHour),
                static_cast<int>((second_of_day % kSecondsPerHour) / kSecondsPerMinute),
                static_cast<int>(second_of_day % kSecondsPerMinute));
  // Fields after the time: status, lat, N/S, lon, E/W, speed, course, date, magvar, E/W, mode.
  const std::string body = std::string("GPRMC,") + time_of_day + ",V,,,,,,,,,,N";
  unsigned checksum = 0;
  for (char c : body) checksum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof(tail), "*%02X\r\n", checksum);
  return "$" + body + tail;
}

}  // namespace

void Vlp16EmitterParams::Validate() const {
  common::RequireInRange(rate_hz, kMinRateHz, kMaxRateHz, "rate_hz");
  common::RequirePositive(firing_period_s, "firing_period_s");
  common::RequirePositive(laser_spacing_s, "laser_spacing_s");
  if (laser_spacing_s * hal::kNumLidarRings > firing_period_s)
    throw std::invalid_argument("laser_spacing_s = " + std::to_string(laser_spacing_s) +
                                ": 16 lasers must fit in firing_period_s = " + std::to_string(firing_period_s));
  common::RequireNonNegative(clock_offset_s, "clock_offset_s");
}

Vlp16Emitter::Vlp16Emitter(const Vlp16EmitterParams& params) : params_(params) { params_.Validate(); }

void Vlp16Emitter::Feed(const hal::LidarScan& sweep, int firings_per_revolution, double t_now_s,
                        std::vector<Vlp16Packet>& packets) {
  if (firings_per_revolution < 1)
    throw std::invalid_argument("firings_per_revolution = " + std::to_string(firings_per_revolution) +
                                ": must be >= 1");
  const auto per_rev = static_cast<std::uint64_t>(firings_per_revolution);
  if (started_ && per_rev != per_rev_)
    throw std::invalid_argument("firings_per_revolution = " + std::to_string(firings_per_revolution) +
                                ": changed from " + std::to_string(per_rev_));
  if (!started_ || sweep.sequence > sequence_) {
    per_rev_ = per_rev;
    StartSweep(sweep, static_cast<std::uint64_t>(sweep.sequence) * per_rev);
  }
  if (sweep.sequence == sequence_) Consume(sweep);
  EmitReady(t_now_s, packets);
}

void Vlp16Emitter::StartSweep(const hal::LidarScan& sweep, std::uint64_t first_firing) {
  const auto per_packet = static_cast<std::uint64_t>(kFiringsPerPacket);
  PruneFedSweeps();
  // No fed sweep reaches the packets before the one holding this sweep's first
  // firing (they lie in sweeps never fed): pass over them.
  if (fed_sweeps_.empty() && next_packet_ < first_firing / per_packet) {
    if (started_) packets_skipped_ += first_firing / per_packet - next_packet_;
    next_packet_ = first_firing / per_packet;
  }
  started_ = true;
  sequence_ = sweep.sequence;
  consumed_ = 0;
  fed_sweeps_.push_back({first_firing, first_firing + per_rev_});
}

void Vlp16Emitter::PruneFedSweeps() {
  while (!fed_sweeps_.empty() && fed_sweeps_.front().end <= next_packet_ * kFiringsPerPacket) fed_sweeps_.pop_front();
}

bool Vlp16Emitter::AnyFiringFed(std::uint64_t begin, std::uint64_t end) const {
  for (const FiringRange& r : fed_sweeps_)
    if (r.begin < end && begin < r.end) return true;
  return false;
}

void Vlp16Emitter::Consume(const hal::LidarScan& sweep) {
  const std::uint64_t first_firing = fed_sweeps_.back().begin;
  for (std::size_t i = consumed_; i < sweep.points.size(); ++i) {
    const hal::LidarPoint& p = sweep.points[i];
    if (p.ring >= hal::kNumLidarRings) {
      ++points_rejected_;
      continue;
    }
    const int laser = LaserOfRing(p.ring);
    const double firing_offset_s = static_cast<double>(p.t_offset_s) - laser * params_.laser_spacing_s;
    const double k_real = firing_offset_s / params_.firing_period_s;
    const double range_m = std::sqrt(static_cast<double>(p.x_m) * p.x_m + static_cast<double>(p.y_m) * p.y_m +
                                     static_cast<double>(p.z_m) * p.z_m);
    const double distance_2mm = std::nearbyint(range_m / kDistanceUnit_m);
    // Within the sweep (k = 0 .. per_rev - 1 once rounded), a representable range.
    const bool in_sweep = k_real > -0.5 && k_real < static_cast<double>(per_rev_) - 0.5;
    if (!in_sweep || !std::isfinite(distance_2mm) || distance_2mm > kMaxDistance2mm) {
      ++points_rejected_;
      continue;
    }
    const std::uint64_t g = first_firing + static_cast<std::uint64_t>(std::lround(k_real));
    if (g < next_packet_ * kFiringsPerPacket) {   // its packet already left
      ++points_rejected_;
      continue;
    }
    Record& r = FiringAt(g).records[static_cast<std::size_t>(laser)];
    r.distance_2mm = static_cast<std::uint16_t>(distance_2mm);
    const double intensity = std::isfinite(p.intensity) ? p.intensity : 0.0;
    r.reflectivity = static_cast<std::uint8_t>(std::clamp(std::lround(intensity), 0L, kMaxReflectivity));
  }
  consumed_ = std::max(consumed_, sweep.points.size());
}

Vlp16Emitter::Firing& Vlp16Emitter::FiringAt(std::uint64_t g) {
  const std::uint64_t index = g - next_packet_ * kFiringsPerPacket;
  if (index >= firings_.size()) firings_.resize(static_cast<std::size_t>(index) + 1);
  return firings_[static_cast<std::size_t>(index)];
}

void Vlp16Emitter::EmitReady(double t_now_s, std::vector<Vlp16Packet>& packets) {
  const auto per_packet = static_cast<std::uint64_t>(kFiringsPerPacket);
  for (;;) {
    const std::uint64_t first = next_packet_ * per_packet;
    const std::uint64_t last = first + per_packet - 1;
    // Fired as the simulator fires: every firing g with g * period < t_now.
    if (!(static_cast<double>(last) * params_.firing_period_s < t_now_s)) break;
    // Its later firings belong to a sweep not fed yet: wait for it.
    if (fed_sweeps_.empty() || last >= fed_sweeps_.back().end) break;
    if (AnyFiringFed(first, last + 1)) {
      packets.emplace_back();
      Encode(next_packet_, packets.back());
      ++packets_emitted_;
    } else {
      ++packets_skipped_;
    }
    const std::size_t drop = std::min<std::size_t>(firings_.size(), kFiringsPerPacket);
    firings_.erase(firings_.begin(), firings_.begin() + static_cast<std::ptrdiff_t>(drop));
    ++next_packet_;
  }
  PruneFedSweeps();
}

std::uint16_t Vlp16Emitter::AzimuthOf(std::uint64_t g) const {
  const double k = static_cast<double>(g % per_rev_);
  const long units = std::lround(k * params_.firing_period_s * params_.rate_hz * kAzimuthUnitsPerRevolution);
  const long per_rev_units = static_cast<long>(kAzimuthUnitsPerRevolution);
  return static_cast<std::uint16_t>(((units % per_rev_units) + per_rev_units) % per_rev_units);
}

std::uint32_t Vlp16Emitter::MicrosecondsPastHour(double t_s) const {
  const long long us = std::llround((t_s + params_.clock_offset_s) * kMicrosecondsPerSecond);
  const auto hour = static_cast<long long>(kMicrosecondsPerHour);
  return static_cast<std::uint32_t>(((us % hour) + hour) % hour);
}

void Vlp16Emitter::Encode(std::uint64_t packet, Vlp16Packet& out) const {
  out.fill(0);
  const std::uint64_t first = packet * kFiringsPerPacket;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    const std::size_t block = static_cast<std::size_t>(b) * kBlockBytes;
    out[block + kBlockFlagOffset] = kBlockFlag0;
    out[block + kBlockFlagOffset + 1] = kBlockFlag1;
    const std::uint64_t g0 = first + static_cast<std::uint64_t>(b) * kFiringsPerBlock;
    Put16(out, block + kBlockAzimuthOffset, AzimuthOf(g0));
    for (int f = 0; f < kFiringsPerBlock; ++f) {
      const std::size_t index = static_cast<std::size_t>(g0 + f - first);
      if (index >= firings_.size()) continue;   // no point buffered: no returns
      for (int l = 0; l < kLasers; ++l) {
        const Record& r = firings_[index].records[static_cast<std::size_t>(l)];
        const std::size_t at = block + kBlockRecordsOffset + kRecordBytes * static_cast<std::size_t>(f * kLasers + l);
        Put16(out, at, r.distance_2mm);
        out[at + 2] = r.reflectivity;
      }
    }
  }
  Put32(out, kTimestampOffset, MicrosecondsPastHour(static_cast<double>(first) * params_.firing_period_s));
  out[kReturnModeOffset] = kReturnModeStrongest;
  out[kProductIdOffset] = kProductIdVlp16;
}

Vlp16PositionPacket Vlp16Emitter::PositionPacket(double t_s) const {
  Vlp16PositionPacket out{};
  Put32(out, kPositionTimestampOffset, MicrosecondsPastHour(t_s));
  out[kPositionPpsOffset] = 0;   // PPS status: none
  const long long us = std::llround((t_s + params_.clock_offset_s) * kMicrosecondsPerSecond);
  const auto per_us = static_cast<long long>(kMicrosecondsPerSecond);
  const std::int64_t second_of_day = ((us / per_us) % kSecondsPerDay + kSecondsPerDay) % kSecondsPerDay;
  const std::string nmea = VoidRmcSentence(second_of_day);
  std::copy(nmea.begin(), nmea.end(), out.begin() + static_cast<std::ptrdiff_t>(kPositionNmeaOffset));
  return out;
}

}  // namespace waco::emulator
