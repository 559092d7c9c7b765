#include "waco/runner/recorder.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "waco/common/io.hpp"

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

RecordingRobot::RecordingRobot(hal::RobotInterface& inner, const RecordParams& params, const std::string& log_dir)
    : inner_(inner), params_(params), dir_(log_dir), flush_(params.flush_every_s) {
  common::MakeDirectories(dir_);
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

hal::Status RecordingRobot::Read(hal::Readings& out) noexcept {
  const hal::Status st = inner_.Read(out);
  // The freshest proprioceptive sample so far: what a command written next is based on.
  for (const auto& s : out.imu) newest_arrival_s_ = std::max(newest_arrival_s_, s.t_arrival_s);
  for (const auto& s : out.wheel_encoders) newest_arrival_s_ = std::max(newest_arrival_s_, s.t_arrival_s);
  if (out.arm) newest_arrival_s_ = std::max(newest_arrival_s_, out.arm->t_arrival_s);
  try {
    for (const auto& s : out.imu) {
      ++counts_.imu;
      if (imu_.is_open())
        imu_ << F(s.t_s) << "," << F(s.angular_velocity_radps[0]) << "," << F(s.angular_velocity_radps[1]) << ","
             << F(s.angular_velocity_radps[2]) << "," << F(s.specific_force_mps2[0]) << ","
             << F(s.specific_force_mps2[1]) << "," << F(s.specific_force_mps2[2]) << "\n";
    }
    for (const auto& s : out.wheel_encoders) {
      ++counts_.wheel_encoders;
      if (enc_.is_open())
        enc_ << F(s.t_s) << "," << s.ticks[0] << "," << s.ticks[1] << "," << s.ticks[2] << "," << s.ticks[3] << "\n";
    }
    if (out.arm) {
      ++counts_.arm_states;
      if (arm_.is_open()) {
        arm_ << F(out.arm->t_s);
        for (double v : out.arm->position_rad) arm_ << "," << F(v);
        for (double v : out.arm->velocity_radps) arm_ << "," << F(v);
        for (double v : out.arm->torque_Nm) arm_ << "," << F(v);
        arm_ << "," << (out.arm->position_mode ? 1 : 0) << "\n";
      }
    }
    for (const auto& r : out.laser_distances) {
      ++counts_.laser_readings;
      if (lds_.is_open()) lds_ << F(r.t_s) << "," << r.trigger_id;
      for (const auto& v : r.range_m) {
        if (!v) ++counts_.laser_no_returns;
        if (lds_.is_open()) lds_ << "," << (v ? F(*v) : "");
      }
      if (lds_.is_open()) lds_ << "\n";
    }
    for (const auto& scan : out.lidar_scans) {
      ++counts_.lidar_scans;
      counts_.lidar_points += scan.points.size();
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
  } catch (...) {
    // Logging must never take the robot down; a failed write shows in the counts.
  }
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
  try {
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
  } catch (...) {
  }
  return st;
}

hal::Status RecordingRobot::TriggerLaserDistance(std::uint32_t& id) noexcept {
  const hal::Status st = inner_.TriggerLaserDistance(id);
  ++counts_.commands;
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

GroundTruthRecorder::GroundTruthRecorder(const TruthView& sim, const std::string& log_dir, double flush_every_s)
    : sim_(sim), flush_(flush_every_s) {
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
}

}  // namespace waco::runner
