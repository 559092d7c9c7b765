#include "waco/runner/mission.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <memory>

#include "mission_results.hpp"
#include "mission_tasks.hpp"
#include "mission_trace.hpp"
#include "motion_metrics.hpp"
#include "support/truth_estimate.hpp"
#include "waco/common/stats.hpp"
#include "waco/fine_localization/calibration.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/operator_link.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/stack_components.hpp"
#include "waco/runner/world.hpp"

namespace waco::runner {

using nlohmann::json;

namespace {

// The manager, with the scenario's scripted operator commands applied at the
// first tick at or after their time.
class ManagerComponent final : public Component {
 public:
  ManagerComponent(manager::Manager& m, std::vector<OperatorCommand> commands) : m_(m), commands_(std::move(commands)) {
    std::sort(commands_.begin(), commands_.end(),
              [](const OperatorCommand& a, const OperatorCommand& b) { return a.t_s < b.t_s; });
  }
  void Tick(double t) override {
    while (next_ < commands_.size() && commands_[next_].t_s <= t + 1e-9) {
      switch (*commands_[next_++].command) {   // validated: always set
        case OperatorCommandType::kPause: m_.Pause(t); break;
        case OperatorCommandType::kResume: m_.Resume(t); break;
        case OperatorCommandType::kSkip: m_.Skip(t); break;
        case OperatorCommandType::kAbort: m_.Abort(t); break;
      }
    }
    m_.Tick(t);
  }

 private:
  manager::Manager& m_;
  std::vector<OperatorCommand> commands_;
  std::size_t next_ = 0;
};

// The manager's base estimate: the estimator on the hal readings, or ground truth.
struct Localization {
  std::unique_ptr<EstimatorComponent> estimator;   // null with stack.localization: truth
  manager::EstimateSource source;
};

Localization MakeLocalization(const Scenario& s, const World& world, SimRig& rig) {
  Localization loc;
  if (s.stack.localization == LocalizationSource::kEstimator) {
    loc.estimator = std::make_unique<EstimatorComponent>(
        rig.mux.NewClient("estimator"), MakeEstimatorNode(s, world.robot, rig.sim.Info().wheel_encoder_ticks_per_rev));
    const estimation::EstimatorNode* n = &loc.estimator->node();
    loc.source = [n](double t) { return n->Estimate(t); };
  } else {
    loc.source = test::GroundTruthEstimate(rig.sim);
  }
  return loc;
}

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

std::string RunMission(const Scenario& s, const RunOptions& opt, json& r) {
  const std::string log_dir = opt.out_dir + "/log";
  const World world = LoadWorld(s);
  SimRig rig(world, s.sim, s.start, s.seed, s.record, log_dir);
  const Localization loc = MakeLocalization(s, world, rig);
  manager::Manager mgr(rig.mux.NewClient("manager"), rig.mux.NewClient("station"), world.robot, &s.site.model,
                       s.stack.mpc, s.stack.control, s.stack.manager, loc.source);
  if (!s.stack.calibration_file.empty())
    mgr.SetHeadCalibration(fine_localization::LoadHeadCalibration(s.stack.calibration_file));
  const task_interface::TaskInterface ti = MakeTaskInterface(s.site.model);
  const json rejected = AssembleMission(s, *world.as_built, ti, mgr);

  // The lockstep components; the live operator endpoint after the manager's
  // step in each cycle, so a command acts at the next one.
  GroundTruthRecorder gt(rig.sim, log_dir);
  const double joint_velocity_max_radps = common::Max(world.robot.Chain("arm_base", "ee").velocity_limit());
  MotionMetrics motion(rig.sim, world.robot, s.stack.mpc.limits.base_speed_max_mps,
                       LimitTolerance::FromIntegrator(rig.sim.timestep_s(), s.stack.control.arm.max_accel_radps2,
                                                      s.stack.manager.navigation.planner.limits.a_max_mps2,
                                                      joint_velocity_max_radps));
  ManagerComponent mc(mgr, s.mission.operator_commands);
  const std::unique_ptr<OperatorLink> link = MakeOperatorLink(s, mgr, ti, loc.source);
  LockstepExecutor exec(rig.sim);
  std::unique_ptr<EstimatorMetrics> est_metrics;
  if (loc.estimator) {
    exec.Add("estimator", loc.estimator.get(), 0.01);
    est_metrics = std::make_unique<EstimatorMetrics>(rig.sim, loc.estimator->node(), s.metrics, log_dir);
    exec.Add("estimator_metrics", est_metrics.get(), 0.02);
  }
  exec.Add("manager", &mc, s.stack.manager.cycle_s);
  if (link) exec.Add("operator_link", link.get(), s.stack.manager.cycle_s);
  exec.Add("motion_metrics", &motion, rig.sim.timestep_s());   // every physics step: a one-step overshoot counts
  exec.Add("ground_truth", &gt, 1.0 / s.record.ground_truth_rate_hz);

  MissionTrace trace(s, opt, rig.sim, mgr, loc.source);
  std::string status = "ok";
  exec.RunUntil(s.duration_s, [&]() {
    trace.Tick();
    if (rig.sim.mujoco_warnings() > 0) {
      status = "sim_error";
      return true;
    }
    return s.mission.stop_when_done && mgr.Done();
  });
  rig.rec.Flush();
  trace.RenderDotPatterns();

  trace.WriteTo(r);
  const TaskTally tally = WriteTaskResults(s, mgr, rig.sim, trace, rejected, r);
  WriteMotionResults(mgr, rig.sim, trace, gt, motion, tally, r);
  if (est_metrics) r["estimator"] = est_metrics->Summary();
  if (link) r["operator_link"] = link->Stats();
  return MissionStatus(status, rig.sim, mgr, tally, rejected);
}

}  // namespace waco::runner
