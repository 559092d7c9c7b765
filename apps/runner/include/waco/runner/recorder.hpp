#pragma once
// Recording: a RobotInterface decorator that tees every reading and command
// passing between the stack (or scripted driver) and the robot into the log, so
// the same recorder works on simulated and real hardware; plus ground truth
// sampled from the simulator. Logs are CSV (one file per stream) and binary PLY
// point clouds, in DIR/log/. See docs/logs.md for the columns.

#include <fstream>
#include <limits>
#include <vector>
#include <memory>
#include <string>

#include "waco/hal_iface/robot_interface.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

// When a log's buffered lines are due on disk (robot clock): at least every
// `every_s`, so a crash or kill loses at most that much of the log.
class FlushClock {
 public:
  explicit FlushClock(double every_s) : every_s_(every_s) {}
  bool Due(double t_s) {
    if (t_s < next_t_s_) return false;
    next_t_s_ = t_s + every_s_;
    return true;
  }

 private:
  double every_s_;
  double next_t_s_ = 0.0;
};

struct StreamCounts {
  std::uint64_t imu = 0, wheel_encoders = 0, arm_states = 0, lidar_scans = 0, lidar_points = 0,
                laser_readings = 0, laser_no_returns = 0, commands = 0, rejected_commands = 0;
};

class RecordingRobot final : public hal::RobotInterface {
 public:
  // Writes into `log_dir` (created). `inner` must outlive this object.
  RecordingRobot(hal::RobotInterface& inner, const RecordParams& params, const std::string& log_dir);
  ~RecordingRobot() override;

  hal::Status Configure() override { return inner_.Configure(); }
  hal::Status Activate() override { return inner_.Activate(); }
  hal::Status Deactivate() override { return inner_.Deactivate(); }
  hal::Status Read(hal::Readings& out) noexcept override;
  hal::Status Write(const hal::Commands& commands) noexcept override;
  hal::Status TriggerLaserDistance(std::uint32_t& id) noexcept override;
  double Now() const noexcept override { return inner_.Now(); }
  hal::HardwareInfo Info() const override { return inner_.Info(); }
  hal::LifecycleState State() const noexcept override { return inner_.State(); }
  std::string LastError() const override { return inner_.LastError(); }

  const StreamCounts& counts() const { return counts_; }
  // Per wheel or arm command: its write time minus the arrival of the newest
  // IMU, encoder or arm sample read before it (robot clock, ms).
  const std::vector<double>& sensor_to_command_ms() const { return sensor_to_command_ms_; }
  void Flush();

 private:
  void WriteScanPly(const hal::LidarScan& scan);
  hal::RobotInterface& inner_;
  RecordParams params_;
  std::string dir_;
  std::ofstream imu_, enc_, arm_, lds_, scans_, cmd_;
  StreamCounts counts_;
  double newest_arrival_s_ = -std::numeric_limits<double>::infinity();
  std::vector<double> sensor_to_command_ms_;
  FlushClock flush_;
};

// Samples simulator ground truth at a fixed rate into ground_truth.csv.
class GroundTruthRecorder final : public Component {
 public:
  GroundTruthRecorder(const TruthView& sim, const std::string& log_dir, double flush_every_s);
  void Tick(double t_s) override;
  double distance_travelled_m() const { return distance_m_; }

 private:
  const TruthView& sim_;
  std::ofstream out_;
  FlushClock flush_;
  bool have_last_ = false;
  Eigen::Vector3d last_p_ = Eigen::Vector3d::Zero();
  double distance_m_ = 0.0;
};

}  // namespace waco::runner
