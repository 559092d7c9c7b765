#include "waco/runner/recorder.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "waco/common/io.hpp"
#include "waco/common/profile.hpp"
#include "stack_recorder.hpp"
#include "waco/foxglove/hal_messages.hpp"
#include "waco/replay/run_info.hpp"

namespace waco::runner {

namespace {
std::ofstream OpenCsv(const std::string& path, const std::string& header) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) throw std::runtime_error(path + ": cannot open log file for writing");
  f << header << "\n";
  return f;
}

// Fixed formatting: logs of identical runs are byte-identical.
std::string F(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}
}  // namespace

// The /hal/* channels on the run's bus (docs/logs.md, "The hal topics").
struct RecordingRobot::HalTopics {
  explicit HalTopics(mcap::Bus& b)
      : bus(b),
        imu(Channel(foxglove::kHalImuTopic, foxglove::ImuSampleSchema())),
        encoders(Channel(foxglove::kHalWheelEncodersTopic, foxglove::WheelEncoderSampleSchema())),
        lidar(Channel(foxglove::kHalLidarTopic, foxglove::LidarScanSchema())),
        arm(Channel(foxglove::kHalArmStateTopic, foxglove::ArmJointStateSchema())),
        laser(Channel(foxglove::kHalLaserDistanceTopic, foxglove::LaserDistanceReadingSchema())),
        commands(Channel(foxglove::kHalCommandsTopic, foxglove::CommandRecordSchema())),
        trigger(Channel(foxglove::kHalLaserTriggerTopic, foxglove::LaserTriggerRecordSchema())),
        health(Channel(foxglove::kHalDeviceHealthTopic, foxglove::DeviceHealthRecordSchema())),
        read(Channel(foxglove::kHalReadTopic, foxglove::ReadRecordSchema())),
        info(Channel(replay::kHardwareInfoTopic, {replay::kHardwareInfoSchemaName, replay::HardwareInfoSchema()})) {}

  // The channel of `topic`: the bus's own when it has one, else a new one.
  std::uint16_t Channel(const char* topic, const foxglove::SchemaDoc& schema) {
    for (const mcap::Channel& c : bus.channels())
      if (c.topic == topic) return c.id;
    std::uint16_t schema_id = 0;
    for (const mcap::Schema& sc : bus.schemas())
      if (sc.name == schema.name && sc.data == schema.text) schema_id = sc.id;
    if (schema_id == 0) schema_id = bus.AddSchema(schema.name, foxglove::kSchemaEncoding, schema.text);
    return bus.AddChannel(schema_id, topic, foxglove::kMessageEncoding);
  }

  mcap::Bus& bus;
  const std::uint16_t imu, encoders, lidar, arm, laser, commands, trigger, health, read, info;
  bool health_written = false;
  bool info_written = false;   // /hal/info: once, at the first Read (after Configure)
  hal::DeviceStatuses last_health{};
};

namespace {
// A reading's log time: its own time, or the Read's when it has none that
// MCAP can hold (NaN, which mcap::ToNanoseconds refuses).
std::uint64_t LogTimeNs(double t_s, std::uint64_t read_ns) {
  return std::isnan(t_s) ? read_ns : mcap::ToNanoseconds(t_s);
}

bool SameHealth(const hal::DeviceStatuses& a, const hal::DeviceStatuses& b) {
  for (int i = 0; i < hal::kNumDevices; ++i)
    if (a[i].health != b[i].health || a[i].detail != b[i].detail) return false;
  return true;
}

// Runs `fn`, adds its wall time to `seconds`; an exception goes to `failed`
// (recording must never take the robot down).
template <class Fn, class Failed>
void Timed(double& seconds, Fn&& fn, Failed&& failed) noexcept {
  const auto t0 = std::chrono::steady_clock::now();
  try {
    fn();
  } catch (const std::exception& e) {
    failed(e);
  } catch (...) {
    failed(std::runtime_error("unknown error"));
  }
  seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

nlohmann::json CostJson(const RecordingCost& c) {
  nlohmann::json j = {{"mcap_wall_time_s", c.mcap_wall_s}, {"csv_wall_time_s", c.csv_wall_s}, {"mcap_errors", c.mcap_errors}};
  if (c.mcap_errors > 0) j["first_mcap_error"] = c.first_mcap_error;
  return j;
}

RecordingRobot::RecordingRobot(hal::RobotInterface& inner, const RecordParams& params, const std::string& log_dir,
                               mcap::Bus* bus)
    : inner_(inner), params_(params), dir_(log_dir), flush_(params.flush_every_s) {
  common::MakeDirectories(dir_);
  if (bus) topics_ = std::make_unique<HalTopics>(*bus);
  if (!params_.csv) return;
  if (params_.imu) imu_ = OpenCsv(dir_ + "/imu.csv", "t_s,wx_radps,wy_radps,wz_radps,fx_mps2,fy_mps2,fz_mps2");
  if (params_.wheel_encoders)
    enc_ = OpenCsv(dir_ + "/wheel_encoders.csv", "t_s,front_left,front_right,rear_left,rear_right");
  if (params_.arm_state) {
    std::string h = "t_s";
    for (const char* k : {"q", "dq", "tau"})
      for (int j = 1; j <= 6; ++j) h += std::string(",") + k + std::to_string(j);
    arm_ = OpenCsv(dir_ + "/arm_state.csv", h + ",position_mode");
  }
  if (params_.laser_distance) lds_ = OpenCsv(dir_ + "/laser_distance.csv", "t_s,trigger_id,lds_0_m,lds_1_m,lds_2_m");
  scans_ = OpenCsv(dir_ + "/lidar_scans.csv", "sequence,t_start_s,t_end_s,points,ply");
  cmd_ = OpenCsv(dir_ + "/commands.csv",
                 "t_s,wheel_fl,wheel_fr,wheel_rl,wheel_rr,arm_mode,a1,a2,a3,a4,a5,a6,trigger,status");
  if (params_.lidar_every_n_scans > 0) common::MakeDirectories(dir_ + "/lidar");
}

RecordingRobot::~RecordingRobot() { Flush(); }

void RecordingRobot::Flush() {
  for (std::ofstream* f : {&imu_, &enc_, &arm_, &lds_, &scans_, &cmd_})
    if (f->is_open()) f->flush();
}

void RecordingRobot::McapFailed(const std::exception& e) {
  if (cost_.mcap_errors++ == 0) cost_.first_mcap_error = e.what();
}

namespace {
// Posts `value` (copied into the encoder) for encoding on the bus's recording
// thread; `held_bytes`: what the copy holds beyond its own size.
template <class T>
void PostCopy(mcap::Bus& bus, std::uint16_t channel, std::uint64_t log_ns, std::uint64_t publish_ns, T value,
              std::string (*encode)(const T&), std::size_t held_bytes = 0) {
  bus.Post(channel, log_ns, publish_ns, [value = std::move(value), encode] { return encode(value); },
           sizeof(T) + held_bytes);
}
}  // namespace

void RecordingRobot::TeeRead(const hal::Readings& out, hal::Status st) {
  HalTopics& t = *topics_;
  mcap::Bus& bus = t.bus;
  const std::uint64_t read_ns = LogTimeNs(out.t_s, 0);
  if (!t.info_written) {
    PostCopy(bus, t.info, read_ns, read_ns, inner_.Info(), &replay::EncodeHardwareInfo);
    t.info_written = true;
  }
  for (const auto& s : out.imu) PostCopy(bus, t.imu, LogTimeNs(s.t_s, read_ns), read_ns, s, &foxglove::EncodeImuSample);
  for (const auto& s : out.wheel_encoders)
    PostCopy(bus, t.encoders, LogTimeNs(s.t_s, read_ns), read_ns, s, &foxglove::EncodeWheelEncoderSample);
  for (const auto& scan : out.lidar_scans)
    PostCopy(bus, t.lidar, LogTimeNs(scan.t_start_s, read_ns), read_ns, scan, &foxglove::EncodeLidarScan,
             scan.points.size() * sizeof(hal::LidarPoint));
  for (const auto& r : out.laser_distances)
    PostCopy(bus, t.laser, LogTimeNs(r.t_s, read_ns), read_ns, r, &foxglove::EncodeLaserDistanceReading);
  if (out.arm) PostCopy(bus, t.arm, LogTimeNs(out.arm->t_s, read_ns), read_ns, *out.arm, &foxglove::EncodeArmJointState);
  if (!t.health_written || !SameHealth(t.last_health, out.devices)) {
    PostCopy(bus, t.health, read_ns, read_ns, foxglove::DeviceHealthRecord{out.t_s, out.devices},
             &foxglove::EncodeDeviceHealthRecord);
    t.last_health = out.devices;
    t.health_written = true;
  }
  foxglove::ReadRecord r;
  r.t_s = out.t_s;
  r.status = st;
  r.imu = static_cast<std::uint32_t>(out.imu.size());
  r.wheel_encoders = static_cast<std::uint32_t>(out.wheel_encoders.size());
  r.lidar_scans = static_cast<std::uint32_t>(out.lidar_scans.size());
  r.laser_distances = static_cast<std::uint32_t>(out.laser_distances.size());
  r.arm = out.arm.has_value();
  PostCopy(bus, t.read, read_ns, read_ns, r, &foxglove::EncodeReadRecord);
}

void RecordingRobot::TeeCommand(const hal::Commands& c, hal::Status st) {
  const double now = inner_.Now();
  const std::uint64_t ns = LogTimeNs(now, 0);
  PostCopy(topics_->bus, topics_->commands, ns, ns, foxglove::CommandRecord{now, c, st}, &foxglove::EncodeCommandRecord);
}

void RecordingRobot::TeeTrigger(std::uint32_t id, hal::Status st) {
  const double now = inner_.Now();
  const std::uint64_t ns = LogTimeNs(now, 0);
  PostCopy(topics_->bus, topics_->trigger, ns, ns, foxglove::LaserTriggerRecord{now, id, st},
           &foxglove::EncodeLaserTriggerRecord);
}

void RecordingRobot::WriteCsv(const hal::Readings& out) {
  for (const auto& s : out.imu)
    if (imu_.is_open())
      imu_ << F(s.t_s) << "," << F(s.angular_velocity_radps[0]) << "," << F(s.angular_velocity_radps[1]) << ","
           << F(s.angular_velocity_radps[2]) << "," << F(s.specific_force_mps2[0]) << ","
           << F(s.specific_force_mps2[1]) << "," << F(s.specific_force_mps2[2]) << "\n";
  for (const auto& s : out.wheel_encoders)
    if (enc_.is_open())
      enc_ << F(s.t_s) << "," << s.ticks[0] << "," << s.ticks[1] << "," << s.ticks[2] << "," << s.ticks[3] << "\n";
  if (out.arm && arm_.is_open()) {
    arm_ << F(out.arm->t_s);
    for (double v : out.arm->position_rad) arm_ << "," << F(v);
    for (double v : out.arm->velocity_radps) arm_ << "," << F(v);
    for (double v : out.arm->torque_Nm) arm_ << "," << F(v);
    arm_ << "," << (out.arm->position_mode ? 1 : 0) << "\n";
  }
  for (const auto& r : out.laser_distances) {
    if (!lds_.is_open()) break;
    lds_ << F(r.t_s) << "," << r.trigger_id;
    for (const auto& v : r.range_m) lds_ << "," << (v ? F(*v) : "");
    lds_ << "\n";
  }
  for (const auto& scan : out.lidar_scans) {
    if (!scans_.is_open()) break;
    std::string ply;
    if (params_.lidar_every_n_scans > 0 && scan.sequence % static_cast<std::uint32_t>(params_.lidar_every_n_scans) == 0) {
      WriteScanPly(scan);
      char name[64];
      std::snprintf(name, sizeof(name), "lidar/scan_%06u.ply", scan.sequence);
      ply = name;
    }
    scans_ << scan.sequence << "," << F(scan.t_start_s) << "," << F(scan.t_end_s) << "," << scan.points.size() << ","
           << ply << "\n";
  }
  if (flush_.Due(inner_.Now())) Flush();
}

hal::Status RecordingRobot::Read(hal::Readings& out) noexcept {
  const hal::Status st = inner_.Read(out);
  // The freshest proprioceptive sample so far: what a command written next is based on.
  for (const auto& s : out.imu) newest_arrival_s_ = std::max(newest_arrival_s_, s.t_arrival_s);
  for (const auto& s : out.wheel_encoders) newest_arrival_s_ = std::max(newest_arrival_s_, s.t_arrival_s);
  if (out.arm) newest_arrival_s_ = std::max(newest_arrival_s_, out.arm->t_arrival_s);
  counts_.imu += out.imu.size();
  counts_.wheel_encoders += out.wheel_encoders.size();
  if (out.arm) ++counts_.arm_states;
  counts_.laser_readings += out.laser_distances.size();
  for (const auto& r : out.laser_distances)
    for (const auto& v : r.range_m)
      if (!v) ++counts_.laser_no_returns;
  counts_.lidar_scans += out.lidar_scans.size();
  for (const auto& scan : out.lidar_scans) counts_.lidar_points += scan.points.size();
  // A failed bus write shows in cost(), a failed CSV write in the files.
  const auto mcap_failed = [this](const std::exception& e) { McapFailed(e); };
  if (topics_) {
    static const common::profile::Section kTee("record.hal_tee");
    common::profile::Scope tee(kTee);
    Timed(cost_.mcap_wall_s, [&] { TeeRead(out, st); }, mcap_failed);
  }
  if (params_.csv) Timed(cost_.csv_wall_s, [&] { WriteCsv(out); }, [](const std::exception&) {});
  return st;
}

hal::Status RecordingRobot::Write(const hal::Commands& c) noexcept {
  const hal::Status st = inner_.Write(c);
  ++counts_.commands;
  if (newest_arrival_s_ > -std::numeric_limits<double>::infinity() && (c.wheels || c.arm)) {
    try {
      sensor_to_command_ms_.push_back(1e3 * (inner_.Now() - newest_arrival_s_));
    } catch (...) {
    }
  }
  if (st == hal::Status::kInvalidCommand) ++counts_.rejected_commands;
  if (topics_) Timed(cost_.mcap_wall_s, [&] { TeeCommand(c, st); }, [this](const std::exception& e) { McapFailed(e); });
  if (cmd_.is_open()) Timed(cost_.csv_wall_s, [&] { WriteCommandCsv(c, st); }, [](const std::exception&) {});
  return st;
}

void RecordingRobot::WriteCommandCsv(const hal::Commands& c, hal::Status st) {
  cmd_ << F(inner_.Now());
  for (int i = 0; i < hal::kNumWheels; ++i) cmd_ << "," << (c.wheels ? F(c.wheels->velocity_radps[i]) : "");
  if (c.arm) {
    const bool pos = c.arm->mode == hal::ArmMode::kJointPosition;
    cmd_ << "," << (pos ? "position" : "torque");
    for (int j = 0; j < hal::kNumArmJoints; ++j) cmd_ << "," << F(pos ? c.arm->position_rad[j] : c.arm->torque_Nm[j]);
  } else {
    cmd_ << ",,,,,,,";
  }
  cmd_ << ",0," << hal::ToString(st) << "\n";
}

hal::Status RecordingRobot::TriggerLaserDistance(std::uint32_t& id) noexcept {
  const hal::Status st = inner_.TriggerLaserDistance(id);
  ++counts_.commands;
  if (topics_)
    Timed(cost_.mcap_wall_s, [&] { TeeTrigger(st == hal::Status::kOk ? id : 0, st); },
          [this](const std::exception& e) { McapFailed(e); });
  if (!cmd_.is_open()) return st;
  try {
    // A trigger row: no wheel or arm command, the trigger id in its column.
    cmd_ << F(inner_.Now()) << ",,,,,,,,,,,," << (st == hal::Status::kOk ? id : 0) << "," << hal::ToString(st) << "\n";
  } catch (...) {
  }
  return st;
}

void RecordingRobot::WriteScanPly(const hal::LidarScan& scan) {
  char name[64];
  std::snprintf(name, sizeof(name), "/lidar/scan_%06u.ply", scan.sequence);
  std::string out;
  out += "ply\nformat binary_little_endian 1.0\n";
  out += "comment waco-twin VLP-16 sweep in the lidar frame; t_start_s " + F(scan.t_start_s) + "\n";
  out += "element vertex " + std::to_string(scan.points.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\nproperty float intensity\n";
  out += "property float t_offset_s\nproperty uchar ring\nend_header\n";
  for (const auto& p : scan.points) {
    const float f[5] = {p.x_m, p.y_m, p.z_m, p.intensity, p.t_offset_s};
    out.append(reinterpret_cast<const char*>(f), sizeof(f));
    out.push_back(static_cast<char>(p.ring));
  }
  common::WriteFileAtomic(dir_ + name, out);
}

GroundTruthRecorder::GroundTruthRecorder(const TruthView& sim, const std::string& log_dir, double flush_every_s,
                                         TruthTopics* topics)
    : sim_(sim), topics_(topics), flush_(flush_every_s) {
  common::MakeDirectories(log_dir);
  std::string h = "t_s,x_m,y_m,z_m,qw,qx,qy,qz,vx_mps,vy_mps,vz_mps,wz_radps,ee_x_m,ee_y_m,ee_z_m";
  for (int j = 1; j <= 6; ++j) h += ",q" + std::to_string(j);
  h += ",marker_compression_m";
  out_ = OpenCsv(log_dir + "/ground_truth.csv", h);
}

void GroundTruthRecorder::Tick(double) {
  const sim::GroundTruth g = sim_.Truth();
  const Eigen::Vector3d p = g.T_building_base.translation();
  if (have_last_) distance_m_ += (p - last_p_).head<2>().norm();
  last_p_ = p;
  have_last_ = true;
  const Eigen::Quaterniond q(g.T_building_base.linear());
  const Eigen::Vector3d ee = g.T_building_ee.translation();
  out_ << F(g.t_s) << "," << F(p.x()) << "," << F(p.y()) << "," << F(p.z()) << "," << F(q.w()) << "," << F(q.x()) << ","
       << F(q.y()) << "," << F(q.z()) << "," << F(g.v_building_base_mps.x()) << "," << F(g.v_building_base_mps.y())
       << "," << F(g.v_building_base_mps.z()) << "," << F(g.omega_building_base_radps.z()) << "," << F(ee.x()) << ","
       << F(ee.y()) << "," << F(ee.z());
  for (double v : g.arm_q_rad) out_ << "," << F(v);
  out_ << "," << F(g.marker_compression_m) << "\n";
  if (flush_.Due(g.t_s)) out_.flush();
  if (topics_) topics_->Write(g, sim_.dots());
}

}  // namespace waco::runner
