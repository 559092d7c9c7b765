#pragma once
// Recording: a RobotInterface decorator that tees every reading and command
// passing between the stack (or scripted driver) and the robot into the log, so
// the same recorder works on simulated and real hardware; plus ground truth
// sampled from the simulator. Logs are the run's message bus (DIR/run.mcap:
// the /hal/* topics, waco/foxglove/hal_messages.hpp) and, with record.csv, CSV
// (one file per stream) and binary PLY point clouds in DIR/log/. See
// docs/logs.md for the topics, their timing convention and the columns.
//
// Timing on the bus (the replay relies on it): a reading's log time is its
// measurement time t_s (a sweep's: t_start_s), its publish time the
// Readings::t_s of the Read() that delivered it; each Read() ends with a
// /hal/read message (its time, status and counts), also when it delivered
// nothing; /hal/device_health is written when the health changes, with that
// Read's time; commands and laser triggers at the robot clock of the call.
// Messages are posted in call order (encoded on the bus's recording thread,
// mcap::Bus::Post), so file order is call order.

#include <fstream>
#include <nlohmann/json.hpp>
#include <limits>
#include <vector>
#include <memory>
#include <string>

#include "waco/hal_iface/robot_interface.hpp"
#include "waco/mcap/sink.hpp"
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

// What recording cost on the run's thread (wall time) and what failed.
struct RecordingCost {
  double mcap_wall_s = 0.0;      // copying the /hal/* readings into encoders posted to the bus (waits included)
  double csv_wall_s = 0.0;       // formatting and writing DIR/log/*.csv, *.ply
  std::uint64_t mcap_errors = 0; // bus writes that threw (e.g. the disk is full); the robot ran on
  std::string first_mcap_error;
};

// results.json's recording.hal: {mcap_wall_time_s, csv_wall_time_s, mcap_errors[, first_mcap_error]}.
nlohmann::json CostJson(const RecordingCost& cost);

class RecordingRobot final : public hal::RobotInterface {
 public:
  // Writes CSV into `log_dir` (created) when params.csv; tees onto `bus` (not
  // owned; may be null) when given, registering the /hal/* channels unless
  // the bus has them already (stations: one recorder per station, one set of
  // channels). `inner` and `bus` must outlive this object.
  RecordingRobot(hal::RobotInterface& inner, const RecordParams& params, const std::string& log_dir,
                 mcap::Bus* bus = nullptr);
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
  const RecordingCost& cost() const { return cost_; }
  void Flush();

 private:
  struct HalTopics;
  void WriteScanPly(const hal::LidarScan& scan);
  void WriteCsv(const hal::Readings& out);
  void WriteCommandCsv(const hal::Commands& c, hal::Status st);
  void TeeRead(const hal::Readings& out, hal::Status st);
  void TeeCommand(const hal::Commands& c, hal::Status st);
  void TeeTrigger(std::uint32_t id, hal::Status st);
  void McapFailed(const std::exception& e);
  hal::RobotInterface& inner_;
  RecordParams params_;
  std::string dir_;
  std::ofstream imu_, enc_, arm_, lds_, scans_, cmd_;
  StreamCounts counts_;
  double newest_arrival_s_ = -std::numeric_limits<double>::infinity();
  std::vector<double> sensor_to_command_ms_;
  FlushClock flush_;
  std::unique_ptr<HalTopics> topics_;   // null without a bus
  RecordingCost cost_;
};

// Samples simulator ground truth at a fixed rate into ground_truth.csv.
class TruthTopics;   // the /truth/* topics (src/stack_recorder.hpp)

class GroundTruthRecorder final : public Component {
 public:
  // `topics` (may be null; not owned) gets every sample too, for the run's bus.
  GroundTruthRecorder(const TruthView& sim, const std::string& log_dir, double flush_every_s,
                      TruthTopics* topics = nullptr);
  void Tick(double t_s) override;
  double distance_travelled_m() const { return distance_m_; }

 private:
  const TruthView& sim_;
  TruthTopics* topics_;
  std::ofstream out_;
  FlushClock flush_;
  bool have_last_ = false;
  Eigen::Vector3d last_p_ = Eigen::Vector3d::Zero();
  double distance_m_ = 0.0;
};

}  // namespace waco::runner
