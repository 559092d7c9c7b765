#include "waco/runner/replay.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "waco/common/io.hpp"
#include "waco/foxglove/hal_messages.hpp"
#include "waco/foxglove/stack_messages.hpp"
#include "waco/hal_iface/multiplexer.hpp"
#include "waco/mcap/reader.hpp"
#include "waco/mcap/writer.hpp"
#include "waco/replay/replay_robot.hpp"
#include "waco/replay/run_info.hpp"
#include "waco/runner/run.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/world.hpp"

#include "mission_stack.hpp"

namespace waco::runner {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// The mission's recorded estimate (stack_recorder.cpp).
constexpr const char* kStackEstimateTopic = "/stack/estimate";

// A replayed stream against the recorded one, message by message, as text:
// equal text is equal values, bit for bit (json_schema.hpp's number format).
struct Comparison {
  std::uint64_t compared = 0, identical = 0, missing = 0;
  json first_difference;   // null while every one matched

  void Check(double t_s, const std::string& recorded, const std::string& replayed) {
    ++compared;
    if (recorded == replayed) {
      ++identical;
    } else if (first_difference.is_null()) {
      first_difference = {{"t_s", t_s}, {"recorded", json::parse(recorded)}, {"replayed", json::parse(replayed)}};
    }
  }
  void Missing(double t_s) {
    ++compared;
    ++missing;
    if (first_difference.is_null()) first_difference = {{"t_s", t_s}, {"replayed", nullptr}};
  }
  json ToJson() const {
    return {{"compared", compared}, {"identical", identical}, {"missing", missing},
            {"bit_identical", compared > 0 && identical == compared}, {"first_difference", first_difference}};
  }
};

// One replay: the log streamed in, the stack rebuilt from its /run/info, the
// clock stepped on the recorded run's schedule as the reads arrive.
class Replay {
 public:
  explicit Replay(const ReplayOptions& opt) : opt_(opt) {}

  void On(const mcap::MessageView& m);
  // After the last message: runs the clock to the last read.
  void Finish();
  json Results(const mcap::ScanResult& scan, double wall_s) const;

 private:
  void Build();
  void AddToBatch(const std::string& topic, std::string_view data);
  void EndBatch(std::uint64_t t_ns, std::string_view data);
  // Ticks every step of the schedule whose time is before `t_ns` (at or
  // before it when `inclusive`).
  void StepUntil(std::uint64_t t_ns, bool inclusive);
  // The components due at this step, in the run's order (estimator, manager).
  void Tick(double t_s, bool estimator_due, bool manager_due);
  void CompareEstimates(double t_s);
  void CompareCommands();
  double StepTime(std::uint64_t n) const { return static_cast<double>(n) * run_->timestep_s; }

  const ReplayOptions& opt_;
  std::optional<replay::RunInfo> run_;
  std::optional<hal::HardwareInfo> hw_;
  std::optional<Scenario> scenario_;
  std::optional<common::RobotModel> robot_model_;
  std::unique_ptr<replay::ReplayRobot> robot_;
  std::unique_ptr<hal::Multiplexer> mux_;
  std::unique_ptr<EstimatorComponent> estimator_;   // kEstimator
  std::optional<World> world_;                       // kFull: the mission's tasks need the as-built site
  std::unique_ptr<MissionStack> mission_;            // kFull
  EstimatorComponent* est_ = nullptr;                // the estimator either way
  std::uint64_t every_steps_ = 1;   // physics steps per estimator tick
  std::uint64_t manager_every_steps_ = 0;   // per manager tick (kFull)
  std::uint64_t step_ = 0;          // steps taken since Activate
  std::uint64_t last_read_ns_ = 0;
  bool lockstep_run_ = true;   // the log is of a lockstep run: the replay can reproduce it
  hal::Readings batch_;
  hal::DeviceStatuses devices_{};
  std::deque<std::pair<double, std::string>> expected_;   // recorded estimates: t_s, text
  std::deque<std::pair<double, std::string>> expected_commands_;   // recorded /hal/commands (kFull)
  std::size_t commands_seen_ = 0;   // of the replay robot's written commands
  Comparison cmp_, cmd_cmp_;
  std::uint64_t reads_ = 0, sweeps_ = 0, imu_ = 0, encoders_ = 0, ticks_ = 0;
  Clock::time_point wall0_ = Clock::now();
  double t_s_ = 0.0;
};

void Replay::On(const mcap::MessageView& m) {
  const std::string& topic = m.channel.topic;
  if (topic == replay::kRunInfoTopic) {
    if (!run_) run_ = replay::DecodeRunInfo(m.data);
  } else if (topic == replay::kHardwareInfoTopic) {
    if (!hw_) hw_ = replay::DecodeHardwareInfo(m.data);
  } else if (topic == foxglove::kHalReadTopic) {
    EndBatch(m.publish_time_ns, m.data);
  } else if (topic == foxglove::kHalLaserTriggerTopic) {
    if (robot_) {
      const foxglove::LaserTriggerRecord t = foxglove::DecodeLaserTriggerRecord(m.data);
      if (t.status == hal::Status::kOk) robot_->PushTriggerId(t.trigger_id);
    }
  } else if (topic == kStackEstimateTopic) {
    const json j = json::parse(m.data);
    expected_.emplace_back(j.at("t_s").get<double>(), std::string(m.data));
  } else if (topic == foxglove::kHalCommandsTopic) {
    if (opt_.stack == ReplayStack::kFull)
      expected_commands_.emplace_back(foxglove::DecodeCommandRecord(m.data).t_s, std::string(m.data));
  } else {
    AddToBatch(topic, m.data);
  }
}

void Replay::AddToBatch(const std::string& topic, std::string_view data) {
  if (topic == foxglove::kHalImuTopic) {
    batch_.imu.push_back(foxglove::DecodeImuSample(data));
    ++imu_;
  } else if (topic == foxglove::kHalWheelEncodersTopic) {
    batch_.wheel_encoders.push_back(foxglove::DecodeWheelEncoderSample(data));
    ++encoders_;
  } else if (topic == foxglove::kHalLidarTopic) {
    batch_.lidar_scans.push_back(foxglove::DecodeLidarScan(data));
    ++sweeps_;
  } else if (topic == foxglove::kHalLaserDistanceTopic) {
    batch_.laser_distances.push_back(foxglove::DecodeLaserDistanceReading(data));
  } else if (topic == foxglove::kHalArmStateTopic) {
    batch_.arm = foxglove::DecodeArmJointState(data);
  } else if (topic == foxglove::kHalDeviceHealthTopic) {
    devices_ = foxglove::DecodeDeviceHealthRecord(data).devices;
  }
  // Other topics (commands, the stack's other outputs, truth, the scene) are not inputs.
}

void Replay::EndBatch(std::uint64_t t_ns, std::string_view data) {
  if (!robot_) Build();
  const foxglove::ReadRecord r = foxglove::DecodeReadRecord(data);
  // The reads of this time come after every step before it: the stack ticks
  // at a time only with what the robot had delivered by then.
  StepUntil(t_ns, false);
  replay::RecordedRead read;
  read.t_ns = t_ns;
  read.readings = std::move(batch_);
  read.readings.t_s = r.t_s;
  read.readings.devices = devices_;
  robot_->Push(std::move(read));
  last_read_ns_ = t_ns;
  batch_ = hal::Readings{};
  ++reads_;
}

void Replay::Build() {
  if (!run_) throw std::runtime_error(opt_.mcap_path + ": no " + replay::kRunInfoTopic + " before the first read");
  if (!hw_) throw std::runtime_error(opt_.mcap_path + ": no " + replay::kHardwareInfoTopic + " before the first read");
  if (!(run_->estimator_period_s > 0.0))
    throw std::runtime_error(opt_.mcap_path + ": the run had no estimator (/run/info estimator_period_s is 0)");
  const std::string file = opt_.scenario_file.empty() ? run_->scenario_file : opt_.scenario_file;
  scenario_ = LoadScenario(file, run_->overrides);
  scenario_->seed = run_->seed;
  // A real-time run's components ticked at wall-clock times its log does not
  // hold: its readings are replayed on the scenario's lockstep schedule
  // instead, a faithful re-run on the same data but not a reproduction.
  lockstep_run_ = run_->robot == "sim" && run_->timestep_s > 0.0;
  if (!lockstep_run_) run_->timestep_s = scenario_->sim.physics.timestep_s;
  robot_model_ = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  every_steps_ = static_cast<std::uint64_t>(std::llround(run_->estimator_period_s / run_->timestep_s));
  robot_ = std::make_unique<replay::ReplayRobot>(*hw_);
  robot_->Configure();
  robot_->Activate();
  mux_ = std::make_unique<hal::Multiplexer>(*robot_);
  if (opt_.stack == ReplayStack::kFull) {
    if (!IsMission(*scenario_)) throw std::runtime_error(opt_.mcap_path + ": --stack full replays missions; " + file + " is not one");
    world_ = LoadWorld(*scenario_);
    mission_ = std::make_unique<MissionStack>(*scenario_, *world_, *mux_, *hw_, nullptr, nullptr);
    est_ = mission_->estimator.get();
    manager_every_steps_ =
        static_cast<std::uint64_t>(std::llround(scenario_->stack.manager.cycle_s / run_->timestep_s));
  } else {
    estimator_ = std::make_unique<EstimatorComponent>(
        mux_->NewClient("estimator"), MakeEstimatorNode(*scenario_, *robot_model_, hw_->wheel_encoder_ticks_per_rev));
    est_ = estimator_.get();
  }
  wall0_ = Clock::now();
}

void Replay::StepUntil(std::uint64_t t_ns, bool inclusive) {
  for (;;) {
    const double t = StepTime(step_ + 1);
    const std::uint64_t t_step_ns = mcap::ToNanoseconds(t);
    if (inclusive ? t_step_ns > t_ns : t_step_ns >= t_ns) return;
    ++step_;
    const bool estimator_due = step_ % every_steps_ == 0;
    const bool manager_due = manager_every_steps_ > 0 && step_ % manager_every_steps_ == 0;
    if (estimator_due || manager_due) Tick(t, estimator_due, manager_due);
  }
}

void Replay::Tick(double t_s, bool estimator_due, bool manager_due) {
  if (opt_.pace == ReplayPace::kWallClock)
    std::this_thread::sleep_until(wall0_ + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(t_s / opt_.rate)));
  robot_->AdvanceTo(t_s);
  if (estimator_due && est_) {
    est_->Tick(t_s);
    ++ticks_;
  }
  if (manager_due) {
    mission_->component->Tick(t_s);
    CompareCommands();
  }
  t_s_ = t_s;
  CompareEstimates(t_s);
}

void Replay::CompareEstimates(double t_s) {
  // The run recorded the estimate after the manager's step (stack_recorder.cpp);
  // the estimator's state is the same after its own tick at that time.
  while (!expected_.empty() && expected_.front().first <= t_s) {
    const auto [t_rec, text] = std::move(expected_.front());
    expected_.pop_front();
    const auto e = est_ ? est_->node().Estimate(t_rec) : std::nullopt;
    if (!e) cmp_.Missing(t_rec);
    else cmp_.Check(t_rec, text, foxglove::EncodeEstimate(*e));
  }
}

void Replay::CompareCommands() {
  const auto& written = robot_->commands();
  for (; commands_seen_ < written.size(); ++commands_seen_) {
    const replay::WrittenCommand& w = written[commands_seen_];
    const std::string mine = foxglove::EncodeCommandRecord({w.t_s, w.commands, w.status});
    if (expected_commands_.empty()) {
      cmd_cmp_.Check(w.t_s, "null", mine);   // the run wrote no more commands than this
      continue;
    }
    cmd_cmp_.Check(w.t_s, expected_commands_.front().second, mine);
    expected_commands_.pop_front();
  }
}

void Replay::Finish() {
  if (!robot_) throw std::runtime_error(opt_.mcap_path + ": the log holds no recorded read (" +
                                        foxglove::kHalReadTopic + ")");
  // Every step up to and including the last read's.
  StepUntil(last_read_ns_, true);
}

json Replay::Results(const mcap::ScanResult& scan, double wall_s) const {
  json r = {{"file", opt_.mcap_path},
          {"stack", opt_.stack == ReplayStack::kFull ? "full" : "estimator"},
          {"pace", opt_.pace == ReplayPace::kLockstep ? "lockstep" : "wall_clock"},
          {"scenario_file", scenario_ ? scenario_->file : ""},
          {"seed", run_ ? run_->seed : 0},
          {"recorded_robot", run_ ? run_->robot : ""},
          {"reproduces_run", lockstep_run_},
          {"messages_read", scan.messages},
          {"log_truncated", scan.truncated},
          {"reads", reads_},
          {"imu_samples", imu_},
          {"wheel_encoder_samples", encoders_},
          {"lidar_sweeps", sweeps_},
          {"estimator_ticks", ticks_},
          {"sim_time_s", t_s_},
          {"wall_time_s", wall_s},
          {"speed_sim_s_per_wall_s", wall_s > 0 ? t_s_ / wall_s : 0.0},
          {"estimate", cmp_.ToJson()}};
  if (opt_.stack == ReplayStack::kFull) {
    json c = cmd_cmp_.ToJson();
    c["recorded_not_replayed"] = expected_commands_.size();   // the run wrote these, the replay did not
    c["bit_identical"] = c["bit_identical"].get<bool>() && expected_commands_.empty();
    r["commands"] = c;
    r["tasks"] = json::array();
    for (const auto& t : mission_->manager->tasks())
      r["tasks"].push_back({{"id", t.id}, {"status", task_interface::ToString(t.status)}, {"reason", t.reason}});
  }
  return r;
}

}  // namespace

json RunReplay(const ReplayOptions& opt) {
  if (opt.pace == ReplayPace::kWallClock && !(opt.rate > 0.0))
    throw std::invalid_argument("waco replay: --rate " + std::to_string(opt.rate) + " must be > 0");
  const auto wall0 = Clock::now();
  mcap::Reader reader(opt.mcap_path);
  Replay replay(opt);
  const mcap::ScanResult scan = reader.ForEachMessage([&](const mcap::MessageView& m) { replay.On(m); });
  replay.Finish();
  const double wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  json r = {{"replay", replay.Results(scan, wall_s)}, {"build", BuildInfo()}};
  common::MakeDirectories(opt.out_dir);
  common::WriteFileAtomic(opt.out_dir + "/results.json", r.dump(2) + "\n");
  return r;
}

}  // namespace waco::runner
