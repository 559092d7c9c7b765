#include "waco/runner/mission.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <functional>
#include <memory>

#include "mission_faults.hpp"
#include "mission_stack.hpp"
#include "mission_results.hpp"
#include "mission_tasks.hpp"
#include "mission_trace.hpp"
#include "motion_metrics.hpp"
#include "stack_recorder.hpp"
#include "waco/common/profile.hpp"
#include "waco/common/stats.hpp"
#include "waco/runner/hil.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/realtime.hpp"
#include "waco/runner/operator_link.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

// The live operator endpoint, when the scenario has one.
std::unique_ptr<OperatorLink> MakeOperatorLink(const Scenario& s, manager::Manager& mgr,
                                               const task_interface::TaskInterface& ti,
                                               const manager::EstimateSource& source) {
  if (!s.operator_link) return nullptr;
  auto link = std::make_unique<OperatorLink>(*s.operator_link, mgr, ti, source, s.site.reference_points);
  spdlog::info("{}: operator endpoint (rosbridge v2) on ws://{}:{}", s.name, s.operator_link->server.host, link->port());
  return link;
}

}  // namespace

// What a mission runs on: the robot (recorded) and its clients, the ground
// truth it is scored against, the executor, and how the strict limit count
// sees every physics step.
struct MissionRig {
  hal::RobotInterface& robot;
  hal::Multiplexer& mux;
  TruthView& truth;
  Executor& exec;
  const sim::SimRobot* sim = nullptr;                        // in-process only
  std::function<void(MotionMetrics&)> attach_motion;         // every physics step's truth to the count
  std::function<std::string()> link_lost;                    // non-empty: the run must end (why)
};

namespace {

// After the emulator's ground-truth channel closed: how long the stack has to
// notice its devices are gone and stop before the run ends.
constexpr double kLinkLostGraceS = 1.0;
// After a stop that ends the mission (a device stop, an arm fault, the
// emergency stop, a stop signal): how long the run watches the robot stand
// before it ends.
constexpr double kDeviceStopDwellS = 1.5;

// What a resumed run took over from the run it resumes.
json ResumedJson(const Resume& resume, const sim::StartPose& start) {
  json ended = json::array();
  for (const JournalTask& t : resume.ended)
    ended.push_back({{"id", t.id}, {"status", t.status}, {"reason", t.reason}, {"t_s", t.t_s}});
  return {{"journal", resume.file},
          {"tasks_ended_before", ended},
          {"start", {{"x_m", start.x_m}, {"y_m", start.y_m}, {"yaw_rad", start.yaw_rad}}},
          {"start_source", resume.last_pose ? resume.last_pose_source : "scenario"}};
}

std::string MissionBody(const Scenario& s, const RunOptions& opt, const World& world, MissionRig& rig, json& r) {
  const std::string log_dir = opt.out_dir + "/log";
  MissionStack stack(s, world, rig.mux, rig.robot.Info(), rig.sim, opt.resume.get());
  manager::Manager& mgr = *stack.manager;
  const task_interface::TaskInterface& ti = stack.tasks;
  const json& rejected = stack.rejected;
  // The mission's progress on disk, after the manager's step in each cycle.
  TaskJournal journal(opt.out_dir + "/" + kTaskJournalFile, s, opt.resume.get(), mgr,
                      opt.robot == RobotKind::kHardware ? nullptr : &rig.truth, stack.source, s.record.flush_every_s);

  // The components; the live operator endpoint after the manager's step in
  // each cycle, so a command acts at the next one.
  // The run's log besides the hal streams (docs/logs.md): the building and the
  // robot's fixed frames at t = 0, ground truth at its rate, the stack's outputs.
  LogChannels log(opt.bus);
  RecordFixedContent(log, s, world, opt.robot != RobotKind::kHardware);
  TruthTopics truth_topics(log);
  GroundTruthRecorder gt(rig.truth, log_dir, s.record.flush_every_s, &truth_topics);
  const double joint_velocity_max_radps = common::Max(world.robot.Chain("arm_base", "ee").velocity_limit());
  MotionMetrics motion(rig.truth, world.robot, s.stack.mpc.limits.base_speed_max_mps,
                       LimitTolerance::FromIntegrator(rig.truth.timestep_s(), s.stack.control.arm.max_accel_radps2,
                                                      s.stack.manager.navigation.planner.limits.a_max_mps2,
                                                      joint_velocity_max_radps));
  ManagerComponent& mc = *stack.component;
  const std::unique_ptr<OperatorLink> link = MakeOperatorLink(s, mgr, ti, stack.source);
  std::unique_ptr<EstimatorMetrics> est_metrics;
  if (stack.estimator) {
    rig.exec.Add("estimator", stack.estimator.get(), kEstimatorPeriodS);
    est_metrics = std::make_unique<EstimatorMetrics>(rig.truth, stack.estimator->node(), s.metrics, log_dir,
                                                     s.record.flush_every_s);
    rig.exec.Add("estimator_metrics", est_metrics.get(), 0.02);
  }
  rig.exec.Add("manager", &mc, s.stack.manager.cycle_s);
  StackRecorder stack_recorder(log, &mgr, stack.source, stack.estimator ? &stack.estimator->mutable_node() : nullptr,
                               world.robot);
  rig.exec.Add("stack_recorder", &stack_recorder, s.stack.manager.cycle_s);
  rig.exec.Add("task_journal", &journal, s.stack.manager.cycle_s);
  if (link) rig.exec.Add("operator_link", link.get(), s.stack.manager.cycle_s);
  rig.attach_motion(motion);
  rig.exec.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);

  MissionTrace trace(s, opt, rig.truth, mgr, stack.source);
  FaultWatch faults(s, rig.truth, mgr, stack.source, motion);
  std::string status = "ok";
  rig.exec.RunUntil(s.duration_s, [&]() {
    trace.Tick();
    faults.Tick();
    if (rig.truth.mujoco_warnings() > 0) {
      status = "sim_error";
      return true;
    }
    if (StopRequested() && !mgr.mission_stop()) {
      // Stop the robot (base stopped, arm held), then watch it stand below.
      faults.SignalReceived(rig.robot.Now());
      mgr.Interrupt(rig.robot.Now());
    }
    if (const std::string why = rig.link_lost(); !why.empty()) {
      // The devices' links went with it: let the stack notice and stop (its
      // device policy), then end, however far the mission got.
      if (!r.contains("link_lost")) r["link_lost"] = {{"t_s", rig.robot.Now()}, {"reason", why}};
      if (rig.robot.Now() > r["link_lost"]["t_s"].get<double>() + kLinkLostGraceS) {
        status = "link_lost";
        return true;
      }
    }
    if (const auto& stop = mgr.mission_stop()) {
      // A stop that ends the mission: watch the robot come to rest for a while, then end.
      motion.WatchStopFrom(stop->t_s);
      return rig.robot.Now() > stop->t_s + kDeviceStopDwellS;
    }
    return s.mission.stop_when_done && mgr.Done();
  });
  if (status == "ok" && mgr.mission_stop()) status = mgr.mission_stop()->status;
  rig.robot.Deactivate();
  trace.RenderDotPatterns();
  trace.RenderEnd();

  trace.WriteTo(r);
  const TaskTally tally = WriteTaskResults(s, mgr, rig.truth, trace, rejected, r);
  WriteMotionResults(mgr, rig.truth, trace, gt, motion, tally, r);
  if (est_metrics) r["estimator"] = est_metrics->Summary();
  if (link) r["operator_link"] = link->Stats();
  r["recording"]["stack"] = log.Summary();
  r["task_journal"] = {{"file", kTaskJournalFile}, {"lines", journal.lines_written()}};
  if (!journal.error().empty()) r["task_journal"]["error"] = journal.error();
  if (opt.resume) r["resumed"] = ResumedJson(*opt.resume, s.start);
  if (!mgr.device_stop().empty()) {
    r["device_stop"] = {{"reason", mgr.device_stop()}, {"t_s", mgr.device_stop_t_s()}};
    r["device_stop"]["motion"] = motion.StopSummary();
  }
  const std::string overall = MissionStatus(status, rig.truth, mgr, tally, rejected);
  r["faults"] = faults.Summary(overall, trace);
  return overall;
}

std::string RunMissionSim(const Scenario& s, const RunOptions& opt, json& r) {
  static const common::profile::Section kLoadWorld("run.load_world");
  const World world = [&] {
    common::profile::Scope load(kLoadWorld);
    return LoadWorld(s);
  }();
  SimRig rig(world, s.sim, s.start, s.seed, s.record, opt.out_dir + "/log", opt.bus);
  SimTruth truth(rig.sim);
  LockstepExecutor exec(rig.sim);
  MissionRig m{rig.rec, rig.mux, truth, exec, &rig.sim, {}, {}};
  // Every physics step: a one-step overshoot counts.
  m.attach_motion = [&](MotionMetrics& motion) { exec.Add("motion_metrics", &motion, rig.sim.timestep_s()); };
  m.link_lost = [] { return std::string(); };
  const std::string status = MissionBody(s, opt, world, m, r);
  rig.rec.Flush();
  r["recording"]["hal"] = CostJson(rig.rec.cost());
  r["robot"] = "sim";
  return status;
}

// Drains the emulator's ground truth into the scoring every cycle.
class TruthPump final : public Component {
 public:
  explicit TruthPump(HilTruth& t) : t_(t) {}
  void Tick(double) override { t_.Pump(); }

 private:
  HilTruth& t_;
};

// hil (the emulator as a child) and hardware (the devices of `hardware:`).
std::string RunMissionWire(const Scenario& s, const RunOptions& opt, json& r) {
  const World world = LoadWorld(s);
  HilOptions ho;
  ho.rate = 1.0;
  ho.cuts = opt.hil_cuts;
  ho.crash_at_s = opt.hil_crash_at_s;
  std::unique_ptr<HilRig> rig_ptr = opt.robot == RobotKind::kHil
                                        ? std::make_unique<HilRig>(s, world, ho, opt.out_dir + "/log", opt.bus)
                                        : std::make_unique<HilRig>(s, world, opt.out_dir + "/log", opt.bus);
  HilRig& rig = *rig_ptr;
  RealtimeExecutor exec(*rig.rec);
  TruthPump pump(*rig.truth);
  exec.Add("truth", &pump, s.stack.manager.cycle_s);
  MissionRig m{*rig.rec, *rig.mux, *rig.truth, exec, nullptr, {}, {}};
  m.attach_motion = [&](MotionMetrics& motion) {
    rig.truth->AddObserver([&motion](const sim::GroundTruth& g) { motion.Observe(g); });
  };
  m.link_lost = [&]() -> std::string { return rig.truth->ended() ? rig.truth->end_reason() : std::string(); };
  const auto wall0 = std::chrono::steady_clock::now();
  RunOptions o = opt;
  o.render = false;   // the runner has no physics to render from; the emulator has
  const std::string status = MissionBody(s, o, world, m, r);
  r["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  rig.rec->Flush();
  r["recording"]["hal"] = CostJson(rig.rec->cost());
  r["robot"] = ToString(opt.robot);
  r["realtime"] = exec.Stats();
  r["realtime"]["deadline_miss_ratio"] = exec.MissRatio("manager");
  r["realtime"]["cycle_ms"] = r["realtime"]["components"]["manager"]["cycle_ms"];
  r["realtime"]["links"] = rig.robot->LinkStats();
  const auto& lat = rig.rec->sensor_to_command_ms();
  r["realtime"]["sensor_to_command_ms"] = {{"p50", common::Percentile(lat, 0.5)},
                                           {"p99", common::Percentile(lat, 0.99)},
                                           {"max", common::Max(lat)},
                                           {"commands", lat.size()}};
  r["realtime"]["truth_samples"] = rig.truth->samples();
  r["realtime"]["sim_to_robot_offset_s"] = rig.truth->offset_s();
  // The injected losses on the robot clock, and how long the stack took to stop.
  double first_loss_s = std::isfinite(ho.crash_at_s) ? ho.crash_at_s : std::numeric_limits<double>::infinity();
  json cuts = json::array();
  for (const auto& c : ho.cuts) {
    cuts.push_back({{"device", hal::ToString(c.device)}, {"t_sim_s", c.t_s}, {"t_s", c.t_s + rig.truth->offset_s()}});
    first_loss_s = std::min(first_loss_s, c.t_s);
  }
  if (std::isfinite(ho.crash_at_s))
    cuts.push_back({{"device", "emulator"}, {"t_sim_s", ho.crash_at_s}, {"t_s", ho.crash_at_s + rig.truth->offset_s()}});
  r["realtime"]["injected"] = cuts;
  if (r.contains("device_stop") && std::isfinite(first_loss_s))
    r["device_stop"]["after_loss_s"] = r["device_stop"]["t_s"].get<double>() - (first_loss_s + rig.truth->offset_s());
  r["emulator"] = rig.Finish();
  return status;
}

}  // namespace

std::string RunMission(const Scenario& s, const RunOptions& opt, json& r) {
  return opt.robot == RobotKind::kSim ? RunMissionSim(s, opt, r) : RunMissionWire(s, opt, r);
}

}  // namespace waco::runner
