// How fast the MCAP writer takes LiDAR-like data, and how well each chunk
// compression packs it: VLP-16-like sweeps (16 rings x 1662 azimuths = 26,595
// points after seeded dropouts, 21 bytes each: x, y, z, intensity, t_offset
// as float32, ring as uint8) of a 20 x 10 x 4 m room with range noise, at
// 10 Hz of log time. Not a ctest test (no timed assertions); prints JSON:
// write_call_cpu_MBps (the producer's cost: CPU time of its Write() calls,
// which append to the open chunk and hand full ones over), writer_thread_cpu_MBps
// (the rest of the process's CPU time: compression, CRCs, write(2)),
// end_to_end_MBps (wall time until Close() returns), the compression ratio,
// the CPU share of one core that recording a 10 Hz stream in real time takes,
// and read_MBps: Reader::ForEachMessage over the file (decompression and every CRC).
// With `base64` the sweeps are Base64 text inside a JSON object, as
// foxglove.PointCloud's `data` is in the run's JSON messages (docs/logs.md).
// Usage: mcap_write_bench [sweeps] [dir] [raw|base64]
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "waco/mcap/reader.hpp"
#include "waco/mcap/sink.hpp"
#include "waco/mcap/writer.hpp"

namespace {

constexpr int kRings = 16;
constexpr int kPointsPerSweep = 26'595;
constexpr int kAzimuths = 1'663;                // kRings * kAzimuths >= kPointsPerSweep
constexpr double kRingSpacingDeg = 2.0;         // VLP-16: -15..+15 deg
constexpr double kLowestRingDeg = -15.0;
constexpr double kSweepPeriodS = 0.1;           // 10 Hz
constexpr double kRangeNoiseM = 0.03;           // VLP-16 datasheet: +-3 cm
constexpr double kRoomHalfX = 10.0, kRoomHalfY = 5.0, kFloorZ = -0.5, kCeilingZ = 3.5;
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kPointBytes = 21;

double Cpu(clockid_t clock = CLOCK_PROCESS_CPUTIME_ID) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// Range to the room's walls, floor or ceiling along (dx, dy, dz) from the origin.
double RoomRange(double dx, double dy, double dz) {
  double r = 1e9;
  if (dx != 0) r = std::min(r, (dx > 0 ? kRoomHalfX : -kRoomHalfX) / dx);
  if (dy != 0) r = std::min(r, (dy > 0 ? kRoomHalfY : -kRoomHalfY) / dy);
  if (dz != 0) r = std::min(r, (dz > 0 ? kCeilingZ : kFloorZ) / dz);
  return r;
}

std::string Sweep(std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, kRangeNoiseM);
  std::uniform_real_distribution<double> intensity(5.0, 100.0);
  std::string out;
  out.reserve(kPointsPerSweep * kPointBytes);
  for (int a = 0; a < kAzimuths; ++a) {
    const double az = 2 * kPi * a / kAzimuths;
    for (int ring = 0; ring < kRings; ++ring) {
      if (out.size() >= kPointsPerSweep * kPointBytes) return out;
      const double el = (kLowestRingDeg + kRingSpacingDeg * ring) * kPi / 180;
      const double dx = std::cos(el) * std::cos(az), dy = std::cos(el) * std::sin(az), dz = std::sin(el);
      const double range = RoomRange(dx, dy, dz) + noise(rng);
      const float v[5] = {static_cast<float>(range * dx), static_cast<float>(range * dy),
                          static_cast<float>(range * dz), static_cast<float>(intensity(rng)),
                          static_cast<float>(kSweepPeriodS * a / kAzimuths)};
      out.append(reinterpret_cast<const char*>(v), sizeof v);
      out.push_back(static_cast<char>(ring));
    }
  }
  return out;
}

std::string Base64Json(const std::string& raw) {
  static const char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out = R"({"frame_id":"lidar","point_stride":21,"data":")";
  std::size_t i = 0;
  for (; i + 3 <= raw.size(); i += 3) {
    const std::uint32_t v = static_cast<std::uint8_t>(raw[i]) << 16 | static_cast<std::uint8_t>(raw[i + 1]) << 8 |
                            static_cast<std::uint8_t>(raw[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(v >> (6 * k)) & 0x3F]);
  }
  if (i < raw.size()) {  // 1 or 2 bytes left: padded
    std::uint32_t v = static_cast<std::uint8_t>(raw[i]) << 16;
    if (i + 1 < raw.size()) v |= static_cast<std::uint8_t>(raw[i + 1]) << 8;
    out.push_back(kAlphabet[(v >> 18) & 0x3F]);
    out.push_back(kAlphabet[(v >> 12) & 0x3F]);
    out.push_back(i + 1 < raw.size() ? kAlphabet[(v >> 6) & 0x3F] : '=');
    out.push_back('=');
  }
  return out + "\"}";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace waco::mcap;
  const int sweeps = argc > 1 ? std::atoi(argv[1]) : 300;
  const std::string dir = argc > 2 ? argv[2] : std::filesystem::temp_directory_path().string();
  const bool base64 = argc > 3 && std::string(argv[3]) == "base64";
  std::mt19937 rng(2021);
  std::vector<std::string> data;
  constexpr int kDistinctSweeps = 20;  // generated once, cycled
  for (int i = 0; i < kDistinctSweeps; ++i) data.push_back(base64 ? Base64Json(Sweep(rng)) : Sweep(rng));
  const double raw_mb = sweeps * data[0].size() / 1e6;
  std::printf("{\"payload\": \"%s\", \"sweep_bytes\": %zu, \"sweeps\": %d, \"raw_MB\": %.1f, \"results\": [\n",
              base64 ? "base64" : "raw", data[0].size(), sweeps, raw_mb);
  const struct {
    const char* name;
    Compression c;
  } modes[] = {{"zstd1", Compression::kZstd}, {"lz4", Compression::kLz4}, {"none", Compression::kNone}};
  for (std::size_t m = 0; m < 3; ++m) {
    const std::string path = dir + "/mcap_bench_" + modes[m].name + ".mcap";
    Writer::Params p;
    p.compression = modes[m].c;
    const double cpu0 = Cpu();
    const auto t0 = std::chrono::steady_clock::now();
    double write_cpu_s = 0;
    {
      Writer w(path, p);
      Bus bus;
      bus.Attach(&w);
      const std::uint16_t ch = bus.AddChannel(0, "/lidar/points", "x-waco-points");
      for (int i = 0; i < sweeps; ++i) {
        const double a = Cpu(CLOCK_THREAD_CPUTIME_ID);
        bus.Write(ch, ToNanoseconds(i * kSweepPeriodS), ToNanoseconds(i * kSweepPeriodS), data[i % kDistinctSweeps]);
        write_cpu_s += Cpu(CLOCK_THREAD_CPUTIME_ID) - a;
      }
      w.Close();
    }
    const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu_s = Cpu() - cpu0;
    const double file_mb = std::filesystem::file_size(path) / 1e6;
    const double sim_s = sweeps * kSweepPeriodS;
    const auto r0 = std::chrono::steady_clock::now();
    std::uint64_t read_bytes = 0;
    Reader reader(path);
    reader.ForEachMessage([&](const MessageView& v) { read_bytes += v.data.size(); });
    const double read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    if (read_bytes != static_cast<std::uint64_t>(raw_mb * 1e6 + 0.5)) {
      std::fprintf(stderr, "read back %llu bytes, wrote %.0f\n", static_cast<unsigned long long>(read_bytes),
                   raw_mb * 1e6);
      return 1;
    }
    std::printf("  {\"compression\": \"%s\", \"write_call_cpu_MBps\": %.0f, \"writer_thread_cpu_MBps\": %.0f, "
                "\"end_to_end_MBps\": %.0f, \"ratio\": %.3f, \"file_MB\": %.1f, "
                "\"cpu_share_of_one_core_at_10Hz_real_time\": %.4f, \"read_MBps\": %.0f}%s\n",
                modes[m].name, raw_mb / write_cpu_s, raw_mb / (cpu_s - write_cpu_s), raw_mb / total_s, raw_mb / file_mb,
                file_mb, cpu_s / sim_s, raw_mb / read_s, m + 1 < 3 ? "," : "");
    std::filesystem::remove(path);
  }
  std::printf("]}\n");
  return 0;
}
