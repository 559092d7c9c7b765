// RecordingRobot on the run's bus (docs/logs.md, "Timing: what the replay
// relies on"): every reading and command on its /hal topic with the timing
// convention, a /hal/read closing each Read's batch (empty ones too), device
// health on change; and a run's run.mcap read back with the MCAP reader.

#include <gtest/gtest.h>

#include <tuple>

#include <filesystem>
#include <map>

#include "support/fixtures.hpp"
#include "waco/foxglove/hal_messages.hpp"
#include "waco/hal_iface/mock_robot.hpp"
#include "waco/mcap/reader.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/run.hpp"

namespace waco::runner {
namespace {

struct Captured {
  std::string topic;
  std::uint64_t log_ns, publish_ns;
  std::string data;
};

// Keeps every message the bus hands out, in order.
class CaptureSink final : public mcap::MessageSink {
 public:
  void AddSchema(const mcap::Schema& s) override { schemas.push_back(s); }
  void AddChannel(const mcap::Channel& c) override { topics[c.id] = c.topic; }
  void Write(std::uint16_t channel, std::uint32_t, std::uint64_t log_ns, std::uint64_t publish_ns,
             std::string_view data) override {
    messages.push_back({topics.at(channel), log_ns, publish_ns, std::string(data)});
  }
  std::vector<mcap::Schema> schemas;
  std::map<std::uint16_t, std::string> topics;
  std::vector<Captured> messages;
};

RecordParams NoCsv() {
  RecordParams p;
  p.csv = false;
  return p;
}

std::vector<std::string> Topics(const std::vector<Captured>& m, std::size_t from) {
  std::vector<std::string> t;
  for (std::size_t i = from; i < m.size(); ++i) t.push_back(m[i].topic);
  return t;
}

TEST(HalRecording, EveryReadingAndCommandWithTheTimingConvention) {
  const std::string dir = testing::TempDir() + "/hal_rec_unit";
  std::filesystem::remove_all(dir);
  hal::MockRobot mock;
  mcap::Bus bus;
  CaptureSink sink;
  bus.Attach(&sink);
  RecordingRobot rec(mock, NoCsv(), dir, &bus);
  ASSERT_EQ(rec.Configure(), hal::Status::kOk);
  ASSERT_EQ(rec.Activate(), hal::Status::kOk);
  mock.Advance(0.02);   // IMU at 250 Hz, encoders and arm at 100 Hz

  hal::Readings r;
  ASSERT_EQ(rec.Read(r), hal::Status::kOk);
  ASSERT_FALSE(r.imu.empty());
  const std::uint64_t read_ns = mcap::ToNanoseconds(r.t_s);
  std::size_t i = 0;
  EXPECT_EQ(sink.messages.at(i++).topic, "/hal/info") << "the robot's HardwareInfo, once, before the first batch";
  for (const auto& s : r.imu) {
    const Captured& m = sink.messages.at(i++);
    EXPECT_EQ(m.topic, "/hal/imu");
    EXPECT_EQ(m.log_ns, mcap::ToNanoseconds(s.t_s));
    EXPECT_EQ(m.publish_ns, read_ns);
    EXPECT_EQ(foxglove::DecodeImuSample(m.data).t_s, s.t_s);
  }
  for (std::size_t k = 0; k < r.wheel_encoders.size(); ++k, ++i) {
    EXPECT_EQ(sink.messages.at(i).topic, "/hal/wheel_encoders");
    EXPECT_EQ(foxglove::DecodeWheelEncoderSample(sink.messages[i].data).ticks, r.wheel_encoders[k].ticks);
  }
  ASSERT_TRUE(r.arm);
  EXPECT_EQ(sink.messages.at(i++).topic, "/hal/arm_state");
  EXPECT_EQ(sink.messages.at(i++).topic, "/hal/device_health") << "the first Read writes the health";
  const Captured& read = sink.messages.at(i++);
  EXPECT_EQ(read.topic, "/hal/read");
  EXPECT_EQ(read.log_ns, read_ns);
  const foxglove::ReadRecord rr = foxglove::DecodeReadRecord(read.data);
  EXPECT_EQ(rr.imu, r.imu.size());
  EXPECT_EQ(rr.wheel_encoders, r.wheel_encoders.size());
  EXPECT_TRUE(rr.arm);
  EXPECT_EQ(i, sink.messages.size());

  // A command, a trigger, an empty Read (same time), a health change.
  hal::Commands c;
  c.wheels = hal::WheelVelocityCommand{{1.0, 1.0, 1.0, 1.0}};
  ASSERT_EQ(rec.Write(c), hal::Status::kOk);
  std::uint32_t id = 0;
  ASSERT_EQ(rec.TriggerLaserDistance(id), hal::Status::kOk);
  const std::size_t before_empty = sink.messages.size();
  ASSERT_EQ(rec.Read(r), hal::Status::kOk);   // the laser reading (answered at once), nothing else
  EXPECT_EQ(Topics(sink.messages, before_empty - 2),
            (std::vector<std::string>{"/hal/commands", "/hal/laser_trigger", "/hal/laser_distance", "/hal/read"}));
  EXPECT_EQ(foxglove::DecodeLaserTriggerRecord(sink.messages[before_empty - 1].data).trigger_id, id);
  const foxglove::CommandRecord cr = foxglove::DecodeCommandRecord(sink.messages[before_empty - 2].data);
  ASSERT_TRUE(cr.commands.wheels);
  EXPECT_EQ(cr.commands.wheels->velocity_radps[0], 1.0);
  EXPECT_FALSE(cr.commands.arm);
  const std::size_t before_nothing = sink.messages.size();
  ASSERT_EQ(rec.Read(r), hal::Status::kOk);
  EXPECT_EQ(Topics(sink.messages, before_nothing), std::vector<std::string>{"/hal/read"}) << "an empty Read is recorded";
  mock.SetHealth(hal::Device::kLidar, {hal::DeviceHealth::kStale, "no sweep"});
  const std::size_t before_health = sink.messages.size();
  ASSERT_EQ(rec.Read(r), hal::Status::kOk);
  EXPECT_EQ(Topics(sink.messages, before_health), (std::vector<std::string>{"/hal/device_health", "/hal/read"}));
  const foxglove::DeviceHealthRecord h = foxglove::DecodeDeviceHealthRecord(sink.messages[before_health].data);
  EXPECT_EQ(h.devices[static_cast<int>(hal::Device::kLidar)].detail, "no sweep");
  EXPECT_TRUE(std::filesystem::is_empty(dir)) << "record.csv: false writes no CSV";

  // A second recorder on the same bus (the next station) reuses the channels.
  const std::size_t channels = bus.channels().size();
  hal::MockRobot mock2;
  RecordingRobot rec2(mock2, NoCsv(), dir, &bus);
  EXPECT_EQ(bus.channels().size(), channels);
  EXPECT_EQ(channels, 10u);
}

// A short scripted run: its run.mcap holds every /hal stream, read back
// through the MCAP reader, decoded, and equal in number to what the run counted.
TEST(HalRecording, RunMcapHoldsEveryHalStream) {
  Scenario s = LoadScenario(test::SourcePath("scenarios/smoke.yaml"));
  s.duration_s = 2.0;
  s.render.enabled = false;
  RunOptions opt;
  opt.progress = false;
  opt.out_dir = testing::TempDir() + "/hal_rec_run";
  const nlohmann::json r = RunScenario(s, opt);
  const nlohmann::json& rec = r.at("recording").at("mcap");
  mcap::Reader reader(opt.out_dir + "/run.mcap");
  std::map<std::string, std::uint64_t> per_topic;
  std::uint64_t imu_in_batches = 0, imu_pending = 0, reads = 0;
  std::uint64_t pending_publish_ns = 0;
  const mcap::ScanResult scan = reader.ForEachMessage([&](const mcap::MessageView& m) {
    ++per_topic[m.channel.topic];
    const std::string& t = m.channel.topic;
    if (t == "/hal/imu") {
      const hal::ImuSample i = foxglove::DecodeImuSample(m.data);
      EXPECT_EQ(m.log_time_ns, mcap::ToNanoseconds(i.t_s));
      if (imu_pending == 0) pending_publish_ns = m.publish_time_ns;
      EXPECT_EQ(m.publish_time_ns, pending_publish_ns) << "one batch, one Read time";
      ++imu_pending;
    } else if (t == "/hal/read") {
      const foxglove::ReadRecord rr = foxglove::DecodeReadRecord(m.data);
      EXPECT_EQ(rr.imu, imu_pending) << "the Read closes the batch before it";
      if (imu_pending > 0) EXPECT_EQ(m.publish_time_ns, pending_publish_ns);
      imu_in_batches += imu_pending;
      imu_pending = 0;
      ++reads;
    } else if (t == "/hal/lidar") {
      EXPECT_GT(foxglove::DecodeLidarScan(m.data).points.size(), 0u);
    } else if (t == "/hal/commands") {
      foxglove::DecodeCommandRecord(m.data);
    }
  });
  EXPECT_FALSE(scan.truncated);
  EXPECT_TRUE(scan.data_crc_checked);
  EXPECT_EQ(imu_in_batches, r["sensors"]["imu_samples"].get<std::uint64_t>());
  EXPECT_EQ(per_topic["/hal/wheel_encoders"], r["sensors"]["wheel_encoder_samples"].get<std::uint64_t>());
  EXPECT_EQ(per_topic["/hal/arm_state"], r["sensors"]["arm_states"].get<std::uint64_t>());
  EXPECT_EQ(per_topic["/hal/lidar"], r["sensors"]["lidar_scans"].get<std::uint64_t>());
  EXPECT_GT(reads, 0u);
  for (const auto& [topic, n] : per_topic) EXPECT_EQ(rec["messages_per_topic"][topic].get<std::uint64_t>(), n) << topic;
  EXPECT_EQ(rec["bytes"].get<std::uint64_t>(), std::filesystem::file_size(opt.out_dir + "/run.mcap"));
  EXPECT_EQ(r["recording"]["hal"]["mcap_errors"], 0);
}

// record.mcap_compression and mcap_zstd_level reach the file: every chunk
// names the compression asked for, and each file reads back whole.
TEST(HalRecording, TheScenarioChoosesTheCompression) {
  std::map<std::string, std::uint64_t> bytes;
  for (const auto& [compression, name, level] :
       {std::tuple{mcap::Compression::kLz4, "lz4", 1}, std::tuple{mcap::Compression::kNone, "", 1},
        std::tuple{mcap::Compression::kZstd, "zstd", -3}, std::tuple{mcap::Compression::kZstd, "zstd", 1}}) {
    Scenario s = LoadScenario(test::SourcePath("scenarios/smoke.yaml"));
    s.duration_s = 0.5;
    s.render.enabled = false;
    s.record.mcap_compression = compression;
    s.record.mcap_zstd_level = level;
    RunOptions opt;
    opt.progress = false;
    opt.out_dir = testing::TempDir() + "/hal_rec_compression";
    RunScenario(s, opt);
    mcap::Reader reader(opt.out_dir + "/run.mcap");
    ASSERT_FALSE(reader.chunk_indexes().empty());
    for (const mcap::ChunkIndex& c : reader.chunk_indexes()) EXPECT_EQ(c.compression, name);
    const mcap::ScanResult scan = reader.ForEachMessage([](const mcap::MessageView&) {});
    EXPECT_TRUE(scan.data_crc_checked);
    bytes[std::string(name) + std::to_string(level)] = reader.file_size();
  }
  EXPECT_GT(bytes[std::string("") + "1"], bytes["lz41"]);
  EXPECT_GT(bytes["zstd-3"], bytes["zstd1"]);
}

TEST(HalRecording, McapOffWritesNoFile) {
  Scenario s = LoadScenario(test::SourcePath("scenarios/smoke.yaml"));
  s.duration_s = 0.5;
  s.render.enabled = false;
  s.record.mcap = false;
  RunOptions opt;
  opt.progress = false;
  opt.out_dir = testing::TempDir() + "/hal_rec_off";
  const nlohmann::json r = RunScenario(s, opt);
  EXPECT_FALSE(std::filesystem::exists(opt.out_dir + "/run.mcap"));
  EXPECT_FALSE(r.contains("recording") && r["recording"].contains("mcap"));
  EXPECT_FALSE(std::filesystem::exists(opt.out_dir + "/log/imu.csv")) << "record.csv is off by default";
}

}  // namespace
}  // namespace waco::runner
