#include "stack_recorder.hpp"

#include <cmath>
#include <stdexcept>

#include "waco/common/geometry.hpp"
#include "waco/foxglove/frames.hpp"
#include "waco/foxglove/scene.hpp"
#include "waco/foxglove/truth_messages.hpp"
#include "waco/mpc/model.hpp"

namespace waco::runner {

namespace fx = foxglove;

namespace {

// The topics (docs/logs.md, "Topics").
constexpr const char* kTfStatic = "/tf_static";
constexpr const char* kTf = "/tf";
constexpr const char* kTfArm = "/tf_arm";
constexpr const char* kEstimate = "/stack/estimate";
constexpr const char* kEstimatePose = "/stack/estimate/pose";
constexpr const char* kIcp = "/stack/icp";
constexpr const char* kMap = "/stack/map";
constexpr const char* kPlan = "/stack/plan";
constexpr const char* kMpcBase = "/stack/mpc/base_plan";
constexpr const char* kMpcEe = "/stack/mpc/ee_plan";
constexpr const char* kHal = "/stack/hal";
constexpr const char* kTasks = "/stack/tasks";
constexpr const char* kLog = "/log";
constexpr const char* kScenePlanned = "/scene/as_planned";
constexpr const char* kSceneAsBuilt = "/truth/scene/as_built";
constexpr const char* kAsBuilt = "/truth/as_built";
constexpr const char* kTruth = "/truth/ground_truth";
constexpr const char* kTruthBase = "/truth/base_pose";
constexpr const char* kTruthEe = "/truth/ee_pose";
constexpr const char* kTruthTf = "/truth/tf";
constexpr const char* kTruthDots = "/truth/dots";

// Schema names with their documents.
struct Kind {
  const char* name;
  std::string (*schema)();
};
constexpr Kind kFrameTransform{"foxglove.FrameTransform", fx::FrameTransformSchema};
constexpr Kind kFrameTransforms{"foxglove.FrameTransforms", fx::FrameTransformsSchema};
constexpr Kind kPoseInFrame{"foxglove.PoseInFrame", fx::PoseInFrameSchema};
constexpr Kind kPosesInFrame{"foxglove.PosesInFrame", fx::PosesInFrameSchema};
constexpr Kind kSceneUpdate{"foxglove.SceneUpdate", fx::SceneUpdateSchema};
constexpr Kind kLogKind{"foxglove.Log", fx::LogSchema};

std::uint16_t Add(LogChannels& log, const char* topic, const Kind& k) { return log.Add(topic, k.name, k.schema); }

// The dots as the 3D panel shows them (m).
constexpr double kDotDiameterM = 0.01;

bool Due(double t_s, double& next_s, double rate_hz) {
  if (t_s + 1e-9 < next_s) return false;
  next_s = t_s + 1.0 / rate_hz;
  return true;
}

std::vector<fx::AsBuiltDeviation> Deviations(const sim::AsBuiltSpec& spec) {
  std::vector<fx::AsBuiltDeviation> out;
  for (const auto& c : spec.components)
    out.push_back({c.component, c.offset_m, c.rotation_rad, c.pivot_m, c.material, c.removed, c.feather_m});
  return out;
}

std::vector<std::string> Objects(const sim::AsBuiltSpec& spec) {
  std::vector<std::string> out;
  for (const auto& o : spec.objects) out.push_back(o.name);
  for (const auto& o : spec.dynamic_obstacles) out.push_back(o.name);
  return out;
}

}  // namespace

void StackRecordParams::Validate() const {
  for (const auto& [name, v] : {std::pair<const char*, double>{"estimate_rate_hz", estimate_rate_hz},
                                {"arm_frames_rate_hz", arm_frames_rate_hz}, {"mpc_rate_hz", mpc_rate_hz}})
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("StackRecordParams.") + name + " = " + std::to_string(v) +
                                  ": must be a positive rate (Hz)");
  if (!(map_period_s > 0.0) || !std::isfinite(map_period_s))
    throw std::invalid_argument("StackRecordParams.map_period_s = " + std::to_string(map_period_s) +
                                ": must be a positive period (s)");
  map.Validate();
}

void RecordFixedContent(LogChannels& log, const Scenario& s, const World& world, bool with_truth) {
  if (!log.Enabled()) return;
  const LogChannels::Timer timer(log);
  constexpr double t0 = 0.0;
  const fx::BuildingSceneParams scene;
  log.Write(Add(log, kScenePlanned, kSceneUpdate), t0, fx::EncodeBuilding(t0, s.stack_model, scene));
  const std::uint16_t tf = Add(log, kTfStatic, kFrameTransform);
  for (const auto& f : fx::FixedFrames(world.robot, t0)) log.Write(tf, t0, fx::EncodeFrameTransform(f));
  if (!with_truth || !world.as_built) return;
  log.Write(Add(log, kSceneAsBuilt, kSceneUpdate), t0, fx::EncodeBuilding(t0, world.as_built->mesh(), scene));
  log.Write(log.Add(kAsBuilt, "waco.AsBuiltDeviations", fx::AsBuiltDeviationsSchema), t0,
            fx::EncodeAsBuiltDeviations(t0, Deviations(s.as_built), Objects(s.as_built)));
}

StackRecorder::StackRecorder(LogChannels& log, const manager::Manager* mgr, manager::EstimateSource estimate,
                             estimation::EstimatorNode* estimator, const common::RobotModel& robot,
                             const StackRecordParams& params)
    : log_(log), mgr_(mgr), estimate_(std::move(estimate)), estimator_(estimator), robot_(robot), params_(params) {
  params_.Validate();
  if (!log_.Enabled()) return;
  arm_joints_ = robot_.Chain("arm_base", "ee").joint_names();   // copied while the chain lives
  id_.tf = Add(log_, kTf, kFrameTransform);
  id_.estimate = log_.Add(kEstimate, "waco.Estimate", fx::EstimateSchema);
  id_.estimate_pose = Add(log_, kEstimatePose, kPoseInFrame);
  id_.log = Add(log_, kLog, kLogKind);
  if (mgr_) {   // a mission: the manager's topics
    id_.tf_arm = Add(log_, kTfArm, kFrameTransforms);
    id_.map = Add(log_, kMap, kSceneUpdate);
    id_.plan = Add(log_, kPlan, kPosesInFrame);
    id_.mpc_base = Add(log_, kMpcBase, kPosesInFrame);
    id_.mpc_ee = Add(log_, kMpcEe, kPosesInFrame);
    id_.hal = log_.Add(kHal, "waco.HalResult", fx::HalResultSchema);
    id_.tasks = log_.Add(kTasks, "waco.TaskEvent", fx::TaskEventSchema);
  }
  if (estimator) {
    id_.icp = log_.Add(kIcp, "waco.IcpResult", fx::IcpResultSchema);
    estimator->SetIcpObserver(
        [this](const estimation::IcpReport& r) {
          const LogChannels::Timer timer(log_);
          log_.Post(id_.icp, r.t_s, [r] { return fx::EncodeIcpResult(r); }, sizeof(r));
        });
  }
}

StackRecorder::~StackRecorder() {
  if (estimator_) estimator_->SetIcpObserver({});
}

void StackRecorder::Tick(double t_s) {
  if (!log_.Enabled()) return;
  const LogChannels::Timer timer(log_);
  try {
    RecordEstimate(t_s);
    RecordEvents(t_s);
    if (!mgr_) return;
    RecordArmFrames(t_s);
    RecordTasks(t_s);
    RecordPlan(t_s);
    RecordMpc(t_s);
    RecordMap(t_s);
  } catch (const std::exception& e) {
    log_.Failed(e);   // the mission goes on; results.json's recording.stack counts it
  }
}

void StackRecorder::RecordEstimate(double t_s) {
  if (!Due(t_s, next_estimate_s_, params_.estimate_rate_hz)) return;
  const auto e = estimate_(t_s);
  if (!e) return;
  // Encoded on the bus's recording thread, from copies (recording.mcap.wall_time_s).
  const estimation::BaseEstimate est = *e;
  const common::Rigidd T = e->T_building_base;
  log_.Post(id_.estimate, t_s, [est] { return fx::EncodeEstimate(est); }, sizeof(est));
  log_.Post(id_.estimate_pose, t_s, [t_s, T] { return fx::EncodePoseInFrame(t_s, fx::kMapFrame, T); });
  log_.Post(id_.tf, t_s, [t_s, T] { return fx::EncodeFrameTransform({t_s, fx::kMapFrame, "base_link", T}); });
}

void StackRecorder::RecordArmFrames(double t_s) {
  const auto& arm = mgr_->arm_state();
  if (!arm || !Due(t_s, next_arm_s_, params_.arm_frames_rate_hz)) return;
  const std::vector<double> q(arm->position_rad.begin(), arm->position_rad.end());
  if (q.size() != arm_joints_.size()) return;   // a model whose arm is not the hal's six joints
  auto frames = fx::JointFrames(robot_, arm_joints_, q, t_s);   // here: the model is the run's
  const std::size_t bytes = frames.size() * sizeof(frames.front());
  log_.Post(id_.tf_arm, t_s, [f = std::move(frames)] { return fx::EncodeFrameTransforms(f); }, bytes);
}

void StackRecorder::WriteTaskEvent(const fx::TaskEvent& e) {
  log_.Write(id_.tasks, e.t_s, fx::EncodeTaskEvent(e));
  log_.Write(id_.log, e.t_s, fx::EncodeTaskEventLog(e));
}

void StackRecorder::RecordTasks(double t_s) {
  const auto& tasks = mgr_->tasks();
  task_states_.resize(tasks.size(), task_interface::TaskState::kPending);
  hal_seen_.resize(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const manager::ManagedTask& t = tasks[i];
    if (t.status != task_states_[i]) {
      task_states_[i] = t.status;
      WriteTaskEvent({t_s, t.id, manager::ToString(t.type), task_interface::ToString(t.status), t.reason, t.location,
                      t.group});
    }
    // A HAL result is new when its corrected position is (HAL may run again).
    if (t.hal_result && (!hal_seen_[i] || *hal_seen_[i] != t.hal_result->T_building_base.p)) {
      hal_seen_[i] = t.hal_result->T_building_base.p;
      log_.Write(id_.hal, t_s, fx::EncodeHalResult(t_s, t.id, *t.hal_result));
    }
  }
}

void StackRecorder::RecordEvents(double) {
  for (; mgr_ && events_seen_ < mgr_->events().size(); ++events_seen_) {
    const auto& e = mgr_->events()[events_seen_];
    WriteTaskEvent({e.t_s, "", "", "event", e.what, "", ""});
  }
  if (!estimator_) return;
  const auto& faults = estimator_->faults();
  for (; faults_seen_ < faults.size(); ++faults_seen_) {
    const auto& f = faults[faults_seen_];
    log_.Write(id_.log, f.t_s,
               fx::EncodeLog(f.t_s, fx::LogLevel::kWarning, "estimator", f.kind + ": " + f.detail));
  }
}

void StackRecorder::RecordPlan(double t_s) {
  const planning::Navigator& nav = mgr_->navigator();
  if (nav.trajectory_id() == plan_id_) return;
  plan_id_ = nav.trajectory_id();
  // An emptied plan (goal cleared) is recorded too: the panel then shows none.
  log_.Write(id_.plan, t_s, fx::EncodePlanarPath(t_s, nav.trajectory().waypoints()));
}

void StackRecorder::RecordMpc(double t_s) {
  const manager::WholeBodyMotion& motion = mgr_->motion();
  if (motion.solve_ms().size() == mpc_solves_seen_ || !motion.mpc().has_solution()) return;
  if (!Due(t_s, next_mpc_s_, params_.mpc_rate_hz)) return;
  mpc_solves_seen_ = motion.solve_ms().size();
  const auto e = estimate_(t_s);
  if (!e) return;
  // The base's height and attitude, which the planar plan does not carry, from the estimate now.
  common::Rigidd T_planar_base;
  mpc::PlanarStateFromPose(e->T_building_base, mpc::JointVector::Zero(), &T_planar_base);
  const mpc::Trajectory& traj = motion.mpc().solution();
  std::vector<common::Rigidd> base, ee;
  for (const mpc::StateVector& x : traj.x) {
    common::Rigidd planar;
    planar.R = common::RotZ(x[mpc::kItheta]);
    planar.p << x[mpc::kIx], x[mpc::kIy], 0.0;
    base.push_back(planar * T_planar_base);
    const mpc::Pose p = motion.mpc().model().EePose(x, T_planar_base);
    ee.push_back({p.q.toRotationMatrix(), p.p});
  }
  const std::size_t bytes = base.size() * sizeof(common::Rigidd);
  log_.Post(id_.mpc_base, t_s, [t_s, b = std::move(base)] { return fx::EncodePosesInFrame(t_s, fx::kMapFrame, b); },
            bytes);
  log_.Post(id_.mpc_ee, t_s, [t_s, e = std::move(ee)] { return fx::EncodePosesInFrame(t_s, fx::kMapFrame, e); },
            bytes);
}

void StackRecorder::RecordMap(double t_s) {
  if (t_s + 1e-9 < next_map_s_) return;
  next_map_s_ = t_s + params_.map_period_s;
  const planning::OccupancyMap& map = mgr_->navigator().map();
  if (map_recorded_ && map.version() == map_version_) return;
  map_recorded_ = true;
  map_version_ = map.version();
  log_.Write(id_.map, t_s, fx::EncodeObstacleGrid(t_s, *map.Grid(), params_.map));
}

TruthTopics::TruthTopics(LogChannels& log)
    : log_(log),
      truth_(log.Add(kTruth, "waco.GroundTruth", fx::GroundTruthSchema)),
      base_pose_(Add(log, kTruthBase, kPoseInFrame)),
      ee_pose_(Add(log, kTruthEe, kPoseInFrame)),
      tf_(Add(log, kTruthTf, kFrameTransform)),
      dots_(Add(log, kTruthDots, kSceneUpdate)) {}

void TruthTopics::Write(const sim::GroundTruth& g, const std::vector<sim::DotEvent>& dots) {
  if (!log_.Enabled()) return;
  const LogChannels::Timer timer(log_);
  const double t = g.t_s;
  fx::TruthSample s;
  s.t_s = t;
  s.T_building_base = common::FromIsometry(g.T_building_base);
  s.T_building_ee = common::FromIsometry(g.T_building_ee);
  s.v_building_base_mps = g.v_building_base_mps;
  s.omega_building_base_radps = g.omega_building_base_radps;
  s.arm_q_rad.assign(g.arm_q_rad.begin(), g.arm_q_rad.end());
  s.marker_compression_m = g.marker_compression_m;
  // Encoded on the bus's recording thread, from copies.
  const common::Rigidd T_base = s.T_building_base, T_ee = s.T_building_ee;
  log_.Post(truth_, t, [s] { return fx::EncodeGroundTruth(s); }, sizeof(s));
  log_.Post(base_pose_, t, [t, T_base] { return fx::EncodePoseInFrame(t, fx::kMapFrame, T_base); });
  log_.Post(ee_pose_, t, [t, T_ee] { return fx::EncodePoseInFrame(t, fx::kMapFrame, T_ee); });
  log_.Post(tf_, t, [t, T_base] {
    return fx::EncodeFrameTransform({t, fx::kMapFrame, std::string(fx::kTruthPrefix) + "base_link", T_base});
  });
  log_.Post(tf_, t, [t, T_ee] {
    return fx::EncodeFrameTransform({t, fx::kMapFrame, std::string(fx::kTruthPrefix) + "ee", T_ee});
  });
  if (dots.size() == dots_seen_) return;
  dots_seen_ = dots.size();
  std::vector<Eigen::Vector3d> p;
  for (const auto& d : dots) p.push_back(d.p_building_m);
  log_.Write(dots_, t, fx::EncodeDots(t, p, kDotDiameterM));
}

StationTopics::StationTopics(LogChannels& log, const Scenario& s, const World& world)
    : log_(log), truth_(log), hal_(log.Add(kHal, "waco.HalResult", fx::HalResultSchema)) {
  RecordFixedContent(log, s, world, true);
}

void StationTopics::HalResults(double t_s, const std::string& station,
                               const std::vector<fine_localization::HalResult>& results) {
  if (!log_.Enabled()) return;
  const LogChannels::Timer timer(log_);
  for (const auto& h : results) log_.Write(hal_, t_s, fx::EncodeHalResult(t_s, station, h));
}

}  // namespace waco::runner
