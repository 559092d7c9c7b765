#include "waco/manager/station_executor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "waco/common/config.hpp"

namespace waco::manager {

using fine_localization::LaserMeasurement;
using fine_localization::TaskGeometry;

namespace {
arm_motion::IkParams TrackingIk(arm_motion::IkParams p) {
  p.restarts = 0;
  p.max_iterations *= 4;   // a seed a tick away converges in a few; this is the margin
  return p;
}
}  // namespace

void StationParams::Validate() const {
  hal.Validate();
  hal_poses.Validate();
  calibration.Validate();
  ik.Validate();
  common::RequireNonNegative(settle_s, "settle_s");
  common::RequirePositive(measure_timeout_s, "measure_timeout_s");
  common::RequireInRange(mark_pre_pose_standoff_m, 0.01, 0.3, "mark_pre_pose_standoff_m");
  common::RequireInRange(press_depth_m, 0.0, 0.014, "press_depth_m");   // inside the spring's 15 mm
  common::RequireInRange(press_surface_max_angle_rad, 0.0, 0.5, "press_surface_max_angle_rad");
  common::RequireNonNegative(press_dwell_s, "press_dwell_s");
  common::RequireInRange(approach_speed_mps, 0.001, 0.2, "approach_speed_mps");
  common::RequireInRange(joint_speed_fraction, 0.05, 1.0, "joint_speed_fraction");
  if (calibration_poses < 10) throw std::invalid_argument("calibration_poses must be at least 10");
  common::RequireInRange(calibration_tilt_rad, 0.0, 1.4, "calibration_tilt_rad");
  if (!stow_rad.empty() && stow_rad.size() != 6) throw std::invalid_argument("stow_rad needs 6 joint angles");
  common::RequireInRange(wall_clearance_m, 0.0, mark_pre_pose_standoff_m, "wall_clearance_m");   // the pre-pose must pass
  common::RequireInRange(wall_standoff_m, mark_pre_pose_standoff_m, 0.5, "wall_standoff_m");
  common::RequireInRange(cartesian_speed_mps, 0.001, 0.5, "cartesian_speed_mps");
  common::RequirePositive(max_ik_step_rad, "max_ik_step_rad");
  if (max_retreats < 0 || max_retreats > 10) throw std::invalid_argument("max_retreats must be in [0, 10]");
  common::RequireInRange(cartesian_joint_speed_fraction, 0.05, 1.0, "cartesian_joint_speed_fraction");
  if (max_step_halvings < 0 || max_step_halvings > 10)
    throw std::invalid_argument("max_step_halvings must be in [0, 10]");
  if (pre_pose_candidates < 0 || pre_pose_candidates > 200)
    throw std::invalid_argument("pre_pose_candidates must be in [0, 200]");
}

const char* ToString(StationState s) {
  switch (s) {
    case StationState::kIdle: return "idle";
    case StationState::kBusy: return "busy";
    case StationState::kDone: return "done";
    case StationState::kFailed: return "failed";
  }
  return "unknown";
}

StationExecutor::StationExecutor(hal::RobotInterface& robot, const common::RobotModel& model,
                                 const common::BuildingModel& as_planned, const StationParams& params,
                                 std::optional<fine_localization::HeadCalibration> calibration)
    : robot_(robot),
      model_(model),
      params_(params),
      calibration_(std::move(calibration)),
      hal_(as_planned, params.hal),
      calibrator_(as_planned, params.calibration),
      chain_ee_(model.Chain("arm_base", "ee")),
      chain_flange_(model.Chain("arm_base", "flange")),
      ik_ee_(chain_ee_, params.ik),
      ik_flange_(chain_flange_, params.ik),
      track_ee_(chain_ee_, TrackingIk(params.ik)),
      track_flange_(chain_flange_, TrackingIk(params.ik)),
      rng_(params.seed, "station") {
  params_.Validate();
  const std::string root = model.links()[model.root_link()].name;
  for (int i = 0; i < 3; ++i) {
    chain_lds_[i] = model.Chain(root, "lds_" + std::to_string(i));
    T_flange_lds_[i] = model.FixedTransform("flange", "lds_" + std::to_string(i));
    R_flange_lds_[i] = T_flange_lds_[i].R;
  }
  T_base_armbase_ = model.FixedTransform(root, "arm_base");
  vel_limit_ = chain_ee_.velocity_limit();
}

void StationExecutor::Fail(double t, const std::string& why) {
  failure_ = why;
  state_ = StationState::kFailed;
  steps_.clear();
  step_started_ = false;
  Log(t, "failed: " + why);
}

common::Rigidd StationExecutor::SensorPose(int sensor, const std::vector<double>& q) const {
  common::Rigidd T = chain_lds_[sensor].Pose(q.data());
  if (calibration_) T = T * calibration_->sensors[sensor].Transform();
  return T;
}

std::optional<std::vector<double>> StationExecutor::SolveIk(const common::Rigidd& T_building_tool,
                                                            const std::string& tool,
                                                            const std::vector<double>& seed, bool track) const {
  const common::Rigidd T_armbase_tool = (T_building_base_ * T_base_armbase_).Inverse() * T_building_tool;
  const auto& ik = tool == "flange" ? (track ? track_flange_ : ik_flange_) : (track ? track_ee_ : ik_ee_);
  // Tracking stays on the seed's branch; a joint-move target is the solution the
  // move reaches soonest (the first restart that converges is often another
  // branch: the arm swung 3 rad through the elbow between HAL poses).
  const auto r = track ? ik.Solve(T_armbase_tool, seed) : ik.SolveNearest(T_armbase_tool, seed);
  if (r.status != arm_motion::IkStatus::kConverged) return std::nullopt;
  return r.q;
}

common::Rigidd StationExecutor::ToolPose(const TaskGeometry& g, const Eigen::Vector3d& tip) const {
  common::Rigidd T;
  T.R = fine_localization::HeadOrientation(g, R_flange_lds_);   // ee shares the flange's orientation
  T.p = tip;
  return T;
}

void StationExecutor::CommandJoints(const std::vector<double>& q, const std::vector<double>& dq) {
  hal::Commands c;
  hal::ArmCommand arm;
  arm.mode = hal::ArmMode::kJointPosition;
  for (int j = 0; j < hal::kNumArmJoints; ++j) {
    arm.position_rad[j] = q[j];
    arm.velocity_radps[j] = dq[j];
  }
  c.arm = arm;
  c.wheels = hal::WheelVelocityCommand{};   // the base holds still
  robot_.Write(c);
  q_cmd_ = q;
}

common::Rigidd StationExecutor::ToolPoseAt(const std::vector<double>& q) const {
  return T_building_base_ * T_base_armbase_ * chain_ee_.Pose(q.data());
}

double StationExecutor::WallClearance(const Plane& wall, const std::vector<double>& q0,
                                      const std::vector<double>& q1) const {
  // 2 deg of the largest joint change per sample: at the arm's 1 m reach, 3.5 cm.
  double span = 0.0;
  for (int j = 0; j < 6; ++j) span = std::max(span, std::abs(q1[j] - q0[j]));
  const int n = std::max(2, static_cast<int>(std::ceil(span / (2.0 * M_PI / 180.0))));
  const common::Rigidd T_building_armbase = T_building_base_ * T_base_armbase_;
  double clearance = std::numeric_limits<double>::infinity();
  std::vector<double> q(6);
  for (int i = 0; i <= n; ++i) {
    const double u = static_cast<double>(i) / n;
    for (int j = 0; j < 6; ++j) q[j] = q0[j] + u * (q1[j] - q0[j]);
    auto in_front = [&](const Eigen::Vector3d& p) { clearance = std::min(clearance, wall.normal.dot(p - wall.point_m)); };
    in_front((T_building_armbase * chain_ee_.Pose(q.data())).p);
    in_front((T_building_armbase * chain_flange_.Pose(q.data())).p);
    for (int k = 0; k < 3; ++k) in_front((T_building_base_ * chain_lds_[k].Pose(q.data())).p);
  }
  return clearance;
}

void StationExecutor::CartesianTrack::Start(const common::Rigidd& a, const common::Rigidd& b, double speed_mps,
                                            double t) {
  const double T = std::max(0.2, (b.p - a.p).norm() / speed_mps * 15.0 / 8.0);   // 15/8: the quintic's peak rate
  path = std::make_unique<arm_motion::PoseInterpolation>(a, b, T);
  t_prev = t;
  s = 0.0;
  lost.clear();
}

StationExecutor::Track StationExecutor::TrackCartesian(CartesianTrack& c, double t, const std::string& tool,
                                                       const std::string& name) {
  const double duration = c.path->duration_s();
  const double dt = std::max(1e-3, t - c.t_prev);
  double advance = std::max(0.0, t - c.t_prev), jump = 0.0;
  std::optional<std::vector<double>> q;
  for (int k = 0; k <= params_.max_step_halvings; ++k, advance *= 0.5) {
    q = SolveIk(c.path->At(std::min(duration, c.s + advance)), tool, q_cmd_, /*track=*/true);
    if (!q) {
      c.lost = name + ": no inverse-kinematics solution on the straight path (from the last command)";
      return Track::kLost;
    }
    jump = 0.0;
    double speed_ratio = 0.0;   // of the fastest joint to its allowed speed
    for (int j = 0; j < 6; ++j) {
      const double step = std::abs((*q)[j] - q_cmd_[j]);
      jump = std::max(jump, step);
      speed_ratio = std::max(speed_ratio, step / (dt * params_.cartesian_joint_speed_fraction * vel_limit_[j]));
    }
    if (jump <= params_.max_ik_step_rad && speed_ratio <= 1.0) break;
  }
  if (jump > params_.max_ik_step_rad) {
    std::ostringstream m;
    m << name << ": the inverse kinematics jumped " << jump << " rad in one tick at 1/"
      << (1 << params_.max_step_halvings) << " of the path's pace (another branch)";
    c.lost = m.str();
    return Track::kLost;
  }
  c.s = std::min(duration, c.s + advance);
  std::vector<double> dq(6);
  for (int j = 0; j < 6; ++j) dq[j] = ((*q)[j] - q_cmd_[j]) / dt;
  c.t_prev = t;
  CommandJoints(*q, dq);
  return c.s >= duration ? Track::kArrived : Track::kMoving;
}

// One joint move (AddJointMove): the joint segment under way and, when the
// joint line passes the wall, the Cartesian retreat or replacement path.
struct StationExecutor::JointMove {
  std::string name;
  std::function<std::optional<std::vector<double>>()> target;
  std::optional<Plane> wall;
  std::vector<double> q0, q1;
  double t0 = 0, T = 1;
  CartesianTrack cartesian;   // the replacement move, when the joint line is in the way
  bool cartesian_active = false;
  bool joint_after = false;   // the joint move follows the Cartesian retreat
  int retreats = 0;           // further retreats after the first
  std::optional<std::vector<double>> q_final;   // set while moving to a via point
};

void StationExecutor::AddJointMove(const std::string& name, std::function<std::optional<std::vector<double>>()> target,
                                   std::optional<Plane> wall) {
  auto m = std::make_shared<JointMove>();
  m->name = name;
  m->target = std::move(target);
  m->wall = wall;
  steps_.push_back({name, [this, m](double t) { StartJointMove(*m, t); },
                    [this, m](double t) { return UpdateJointMove(*m, t); }});
}

void StationExecutor::StartJointSegment(JointMove& m, double t) {
  m.q0 = q_cmd_;
  m.t0 = t;
  double T = 0.3;
  for (int j = 0; j < 6; ++j)
    T = std::max(T, 15.0 / 8.0 * std::abs(m.q1[j] - m.q0[j]) / (params_.joint_speed_fraction * vel_limit_[j]));
  m.T = T;
}

void StationExecutor::StartCartesianSegment(JointMove& m, double t, const common::Rigidd& to) {
  m.cartesian.Start(ToolPoseAt(q_cmd_), to, params_.cartesian_speed_mps, t);
  m.cartesian_active = true;
}

void StationExecutor::StartJointMove(JointMove& m, double t) {
  auto q = m.target();
  if (!q) {
    Fail(t, m.name + ": no inverse-kinematics solution (target out of reach)");
    return;
  }
  m.q1 = *q;
  m.cartesian_active = m.joint_after = false;
  m.retreats = 0;
  m.q_final.reset();
  if (m.wall && WallClearance(*m.wall, q_cmd_, m.q1) < params_.wall_clearance_m) {
    StartWallDetour(m, t);
    return;
  }
  StartJointSegment(m, t);
}

void StationExecutor::StartWallDetour(JointMove& m, double t) {
  const Plane& wall = *m.wall;
  // Via the standoff in front of the target, on the target's own branch: two
  // joint moves, each in front of the wall.
  common::Rigidd via = ToolPoseAt(m.q1);
  via.p += std::max(0.0, params_.wall_standoff_m - wall.normal.dot(via.p - wall.point_m)) * wall.normal;
  const auto q_via = SolveIk(via, "ee", m.q1, /*track=*/true);
  if (q_via && WallClearance(wall, q_cmd_, *q_via) >= params_.wall_clearance_m &&
      WallClearance(wall, *q_via, m.q1) >= params_.wall_clearance_m) {
    m.q_final = m.q1;
    m.q1 = *q_via;
    Log(t, m.name + ": the joint path passes the wall, via the standoff in front of the target");
    StartJointSegment(m, t);
    return;
  }
  // Out along the wall's normal first (then the joint move to exactly this
  // target: the IK solution chosen for it).
  common::Rigidd out = ToolPoseAt(q_cmd_);
  const double tip_now = wall.normal.dot(out.p - wall.point_m);
  out.p += std::max(0.0, params_.wall_standoff_m - tip_now) * wall.normal;
  StartCartesianSegment(m, t, out);
  m.joint_after = true;
  std::ostringstream msg;
  msg << m.name << ": the joint path passes the wall, retreat " << params_.wall_standoff_m << " m out first";
  Log(t, msg.str());
}

bool StationExecutor::UpdateJointMove(JointMove& m, double t) {
  if (m.cartesian_active) return UpdateCartesianSegment(m, t);
  const double u = std::min(1.0, (t - m.t0) / m.T);
  const double p = arm_motion::SmoothProfile(u), dp = arm_motion::SmoothProfileRate(u) / m.T;
  std::vector<double> q(6), dq(6);
  for (int j = 0; j < 6; ++j) {
    q[j] = m.q0[j] + p * (m.q1[j] - m.q0[j]);
    dq[j] = dp * (m.q1[j] - m.q0[j]);
  }
  CommandJoints(q, dq);
  if (u < 1.0) return false;
  if (m.q_final) {   // the via point: now the target
    m.q1 = *m.q_final;
    m.q_final.reset();
    StartJointSegment(m, t);
    return false;
  }
  return true;
}

bool StationExecutor::UpdateCartesianSegment(JointMove& m, double t) {
  const Track tr = TrackCartesian(m.cartesian, t, "ee", m.name);
  if (tr == Track::kMoving) return false;
  const bool clear = m.joint_after && WallClearance(*m.wall, q_cmd_, m.q1) >= params_.wall_clearance_m;
  if (tr == Track::kLost) {
    // A retreat can reach the edge of the arm's workspace for the tool's
    // orientation before it is out; from where it got the joint path may
    // already be clear of the wall.
    if (!clear) {
      Fail(t, m.cartesian.lost);
      return false;
    }
    const double out_m = m.wall->normal.dot(ToolPoseAt(q_cmd_).p - m.wall->point_m);
    std::ostringstream msg;
    msg << m.cartesian.lost << "; the joint path is clear of the wall from here (tool " << out_m << " m out)";
    Log(t, msg.str());
  }
  m.cartesian_active = false;
  if (!m.joint_after) return true;
  if (clear) {
    StartJointSegment(m, t);
    return false;
  }
  // Still in the way: out by another standoff, a few times.
  if (++m.retreats <= params_.max_retreats) {
    common::Rigidd out = ToolPoseAt(q_cmd_);
    out.p += params_.wall_standoff_m * m.wall->normal;
    StartCartesianSegment(m, t, out);
    return false;
  }
  // A target near the wall can still be reached along a straight tool path
  // (both ends in front of the wall), on the current branch.
  const common::Rigidd goal = ToolPoseAt(m.q1);
  if (m.wall->normal.dot(goal.p - m.wall->point_m) < params_.wall_standoff_m) {
    Log(t, m.name + ": no wall-safe joint path, straight tool path instead");
    StartCartesianSegment(m, t, goal);
    m.joint_after = false;
    return false;
  }
  Fail(t, m.name + ": no wall-safe path (the joint path passes the wall even " +
              std::to_string(params_.max_retreats + 1) + " standoffs out)");
  return false;
}

void StationExecutor::AddWait(double seconds) {
  auto t0 = std::make_shared<double>(0.0);
  steps_.push_back({"wait", [t0](double t) { *t0 = t; },
                    [this, t0, seconds](double t) {
                      CommandJoints(q_cmd_, std::vector<double>(6, 0.0));
                      return t >= *t0 + seconds - 1e-9;
                    }});
}

void StationExecutor::AddMeasure(std::vector<LaserMeasurement>* out, int pose_index) {
  struct Pending {
    double t0 = 0.0;
    std::uint32_t trigger_id = 0;
  };
  auto p = std::make_shared<Pending>();
  steps_.push_back({"measure",
                    [this, p](double t) {
                      p->t0 = t;
                      laser_.clear();
                      if (robot_.TriggerLaserDistance(p->trigger_id) != hal::Status::kOk)
                        Fail(t, "the laser head refused a trigger: " + robot_.LastError());
                    },
                    [this, p, out, pose_index](double t) {
                      // The reading that answers this trigger, whatever else arrived.
                      const auto r = std::find_if(laser_.begin(), laser_.end(), [&](const hal::LaserDistanceReading& x) {
                        return x.trigger_id == p->trigger_id;
                      });
                      if (r == laser_.end()) {
                        if (t > p->t0 + params_.measure_timeout_s) Fail(t, "the laser head did not answer a trigger");
                        return false;
                      }
                      std::vector<double> q(arm_->position_rad.begin(), arm_->position_rad.end());
                      for (int s = 0; s < 3; ++s) {
                        LaserMeasurement m;
                        // The calibration scan is taken with the nominal (URDF) head.
                        m.T_base_lds = out == &calibration_beams_ ? chain_lds_[s].Pose(q.data()) : SensorPose(s, q);
                        m.range_m = r->range_m[s];
                        m.sensor = s;
                        m.pose_index = pose_index;
                        out->push_back(m);
                      }
                      return true;
                    }});
}

void StationExecutor::AddCartesian(const std::string& name, std::function<common::Rigidd()> from,
                                   std::function<common::Rigidd()> to, double speed, const std::string& tool) {
  auto c = std::make_shared<CartesianTrack>();
  steps_.push_back({name,
                    [c, from, to, speed](double t) { c->Start(from(), to(), speed, t); },
                    [this, c, tool, name](double t) {
                      const Track tr = TrackCartesian(*c, t, tool, name);
                      if (tr == Track::kLost) Fail(t, c->lost);
                      return tr == Track::kArrived;
                    }});
}

void StationExecutor::SetBasePose(const common::Rigidd& T_building_base,
                                  const std::optional<Eigen::Matrix3d>& position_covariance) {
  T_building_base_ = T_building_base;
  base_prior_.reset();
  if (position_covariance) base_prior_ = fine_localization::PositionPrior{T_building_base.p, *position_covariance};
}

void StationExecutor::QueueHal(const TaskGeometry& task) {
  // Poses whose three beams the as-planned model expects back (the flange poses
  // are in the building frame: no base pose needed).
  const fine_localization::HalPoseParams& pp = params_.hal_poses;
  const auto checked = fine_localization::HalFlangePosesChecked(
      task, pp, R_flange_lds_, [this, &pp](const common::Rigidd& T_building_flange) {
        return hal_.ExpectHeadUsable(T_building_flange, T_flange_lds_, pp.max_beam_range_m, pp.incidence_margin_rad);
      });
  const auto& poses = checked.poses;
  if (checked.yaw_scale < 1.0 || !checked.all_usable) {
    std::ostringstream m;
    m << "HAL poses: yaw variation scaled to " << checked.yaw_scale
      << (checked.all_usable ? " so that every beam is expected back" : ", some beams still not expected back");
    steps_.push_back({"hal poses", [this, text = m.str()](double t) { Log(t, text); }, [](double) { return true; }});
  }
  last_wall_ = Plane{task.point_m, task.wall_normal.normalized()};
  steps_.push_back({"hal begin", [this](double) { hal_beams_.clear(); }, [](double) { return true; }});
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const common::Rigidd pose = poses[i];
    AddJointMove("hal pose " + std::to_string(i), [this, pose]() { return SolveIk(pose, "flange", q_cmd_); },
                 Plane{task.point_m, task.wall_normal.normalized()});
    AddWait(params_.settle_s);
    AddMeasure(&hal_beams_, static_cast<int>(i));
  }
  steps_.push_back({"hal solve",
                    [this](double t) {
                      const auto r = hal_.Localize(T_building_base_, hal_beams_,
                                                   params_.hal_uses_prior ? base_prior_ : std::nullopt);
                      hal_results_.push_back(r);
                      std::ostringstream m;
                      m << "HAL " << fine_localization::ToString(r.status) << ": correction "
                        << 1000 * r.correction_m.norm() << " mm, " << r.beams.size() << " beams";
                      if (r.used_prior) {
                        m << "; surfaces off the model:";
                        for (const auto& s : r.surfaces)
                          m << " " << s.component << " " << std::showpos << 1000 * s.offset_m << std::noshowpos << " mm";
                      }
                      Log(t, m.str());
                      if (r.status != fine_localization::HalStatus::kConverged) {
                        Fail(t, "HAL refused: " + std::string(fine_localization::ToString(r.status)) + ": " + r.message);
                        return;
                      }
                      T_building_base_ = r.T_building_base;
                    },
                    [](double) { return true; }});
}

void StationExecutor::QueueCalibration(const TaskGeometry& corner) {
  fine_localization::HalPoseParams pp = params_.hal_poses;
  pp.spread_m = 0.08;
  pp.yaw_offset_rad = 0.0;
  // Candidate orientations the arm reaches; of those, the set that determines
  // the calibration best (D-optimal, HeadCalibrator::SelectInformativePoses),
  // visited in nearest-neighbour order of joint travel.
  arm_motion::IkParams screen = params_.ik;
  screen.restarts = 1;
  const arm_motion::InverseKinematics ik_screen(chain_flange_, screen);
  std::vector<double> seed = params_.stow_rad.size() == 6 ? params_.stow_rad : std::vector<double>(6, M_PI);
  std::vector<common::Rigidd> reachable;
  std::vector<std::vector<double>> reachable_q;
  for (const auto& pose : fine_localization::CalibrationFlangePoses(corner, pp, 12 * params_.calibration_poses,
                                                                    params_.calibration_tilt_rad, R_flange_lds_, rng_)) {
    const common::Rigidd T_armbase_flange = (T_building_base_ * T_base_armbase_).Inverse() * pose;
    const auto r = ik_screen.Solve(T_armbase_flange, seed);
    if (r.status != arm_motion::IkStatus::kConverged) continue;
    reachable.push_back(pose);
    reachable_q.push_back(r.q);
  }
  const auto chosen = calibrator_.SelectInformativePoses(T_building_base_, reachable, T_flange_lds_, params_.calibration_poses);
  std::vector<std::size_t> order;
  std::vector<bool> used(chosen.size(), false);
  std::vector<double> at = seed;
  for (std::size_t n = 0; n < chosen.size(); ++n) {
    std::size_t best = 0;
    double best_d = 1e300;
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      if (used[i]) continue;
      double d = 0;
      for (int j = 0; j < 6; ++j) d = std::max(d, std::abs(reachable_q[chosen[i]][j] - at[j]) / vel_limit_[j]);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    used[best] = true;
    order.push_back(chosen[best]);
    at = reachable_q[chosen[best]];
  }
  std::vector<common::Rigidd> poses;
  for (std::size_t k : order) poses.push_back(reachable[k]);
  Log(0.0, "calibration scan: " + std::to_string(poses.size()) + " informative poses of " +
               std::to_string(reachable.size()) + " reachable");
  steps_.push_back({"calibration begin", [this](double) { calibration_beams_.clear(); }, [](double) { return true; }});
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const common::Rigidd pose = poses[i];
    AddJointMove("calibration pose " + std::to_string(i), [this, pose]() { return SolveIk(pose, "flange", q_cmd_); });
    AddWait(params_.settle_s);
    AddMeasure(&calibration_beams_, static_cast<int>(i));
  }
  steps_.push_back({"calibration solve",
                    [this](double t) {
                      calibration_result_ = calibrator_.Calibrate(T_building_base_, calibration_beams_);
                      Log(t, "calibration: " + calibration_result_->message);
                      if (!calibration_result_->ok) {
                        Fail(t, "calibration failed: " + calibration_result_->message);
                        return;
                      }
                      calibration_ = calibration_result_->calibration;
                    },
                    [](double) { return true; }});
}

bool StationExecutor::ApproachTrackable(const std::vector<double>& q_pre, const TaskGeometry& g,
                                        const Eigen::Vector3d& p, const Eigen::Vector3d& n, double approach,
                                        double depth) const {
  // The straight approach in steps of at most 5 mm, by the tracking IK from the
  // pre-pose solution: every step converges and none jumps.
  const int steps = std::max(2, static_cast<int>(std::ceil((approach + depth) / 0.005)));
  std::vector<double> q = q_pre;
  for (int i = 1; i <= steps; ++i) {
    const double d = approach - (approach + depth) * i / steps;
    const auto next = SolveIk(ToolPose(g, p + d * n), "ee", q, /*track=*/true);
    if (!next) return false;
    for (int j = 0; j < 6; ++j)
      if (std::abs((*next)[j] - q[j]) > params_.max_ik_step_rad) return false;
    q = *next;
  }
  return true;
}

std::optional<std::vector<double>> StationExecutor::PrePose(const TaskGeometry& g, const Eigen::Vector3d& p,
                                                           const Eigen::Vector3d& n, double approach, double depth) {
  const common::Rigidd target = ToolPose(g, p + approach * n);
  const Plane wall{p, n};
  // Best: the approach is trackable and the joint move there passes in front of the wall.
  auto good = [&](const std::vector<double>& q) {
    return ApproachTrackable(q, g, p, n, approach, depth) && WallClearance(wall, q_cmd_, q) >= params_.wall_clearance_m;
  };
  const auto first = SolveIk(target, "ee", q_cmd_);
  if (first && good(*first)) return first;
  std::optional<std::vector<double>> trackable;   // the move there needs a detour
  if (first && ApproachTrackable(*first, g, p, n, approach, depth)) trackable = first;
  // The nearest solution leads the approach into a joint limit or a branch
  // change: look for another one (seeded random starts, then the nearest
  // equivalent of the continuous joints).
  const common::Rigidd T_armbase_tool = (T_building_base_ * T_base_armbase_).Inverse() * target;
  for (int k = 0; k < params_.pre_pose_candidates; ++k) {
    std::vector<double> seed(6);
    for (int j = 0; j < 6; ++j) {
      const double lo = std::isfinite(chain_ee_.lower()[j]) ? chain_ee_.lower()[j] : q_cmd_[j] - M_PI;
      const double hi = std::isfinite(chain_ee_.upper()[j]) ? chain_ee_.upper()[j] : q_cmd_[j] + M_PI;
      seed[j] = rng_.Uniform(lo, hi);
    }
    const auto r = ik_ee_.Solve(T_armbase_tool, seed);
    if (r.status != arm_motion::IkStatus::kConverged) continue;
    std::vector<double> q = r.q;
    for (int j = 0; j < 6; ++j)
      if (!std::isfinite(chain_ee_.lower()[j])) q[j] = q_cmd_[j] + std::remainder(q[j] - q_cmd_[j], 2.0 * M_PI);
    if (good(q)) {
      Log(t_now_, "pre-pose: another IK solution (candidate " + std::to_string(k) + ") keeps the approach trackable");
      return q;
    }
    if (!trackable && ApproachTrackable(q, g, p, n, approach, depth)) trackable = q;
  }
  return trackable ? trackable : first;   // else the approach fails with its reason
}

std::optional<double> PressSurfaceOffset(const fine_localization::HalResult& hal, const Eigen::Vector3d& n,
                                         double max_angle_rad) {
  if (hal.status != fine_localization::HalStatus::kConverged || !hal.used_prior) return std::nullopt;
  const Eigen::Vector3d u = n.normalized();
  const double min_cos = std::cos(max_angle_rad);
  const fine_localization::SurfaceOffset* best = nullptr;
  for (const auto& s : hal.surfaces)
    if (s.normal.dot(u) >= min_cos && (!best || s.beams > best->beams)) best = &s;
  if (!best) return std::nullopt;
  return best->offset_m;
}

void StationExecutor::QueueMark(const MarkJob& job) {
  const Eigen::Vector3d n = job.geometry.wall_normal.normalized();
  const Plane wall{job.geometry.point_m, n};
  last_wall_ = wall;
  auto index = std::make_shared<std::size_t>(0);
  // The point pressed: the planned one, moved onto the wall HAL saw when the
  // mark begins (HAL runs before it).
  auto point = std::make_shared<Eigen::Vector3d>(job.geometry.point_m);
  steps_.push_back({"mark " + job.id,
                    [this, job, index, point, n](double t) {
                      MarkRecord m;
                      m.id = job.id;
                      m.t_start_s = t;
                      m.commanded_m = job.geometry.point_m;
                      *index = marks_.size();
                      marks_.push_back(m);
                      *point = job.geometry.point_m;
                      if (!params_.press_follows_hal_surface || hal_results_.empty()) return;
                      if (const auto off =
                              PressSurfaceOffset(hal_results_.back(), n, params_.press_surface_max_angle_rad)) {
                        *point += *off * n;
                        std::ostringstream msg;
                        msg << "press " << job.id << ": the wall is " << std::showpos << 1000 * *off << std::noshowpos
                            << " mm off the model along its normal (HAL); the press follows it";
                        Log(t, msg.str());
                      }
                    },
                    [](double) { return true; }});
  const TaskGeometry g = job.geometry;
  const double approach = params_.mark_pre_pose_standoff_m, depth = params_.press_depth_m;
  AddJointMove("pre-pose " + job.id,
               [this, g, point, n, approach, depth]() { return PrePose(g, *point, n, approach, depth); }, wall);
  AddWait(0.3);
  AddCartesian("approach " + job.id, [this, g, point, n, approach]() { return ToolPose(g, *point + approach * n); },
               [this, g, point, n, depth]() { return ToolPose(g, *point - depth * n); }, params_.approach_speed_mps,
               "ee");
  auto t0 = std::make_shared<double>(0.0);
  steps_.push_back({"press " + job.id,
                    [this, t0, index](double t) {
                      *t0 = t;
                      marks_[*index].t_press_start_s = t;
                    },
                    [this, t0, index](double t) {
                      CommandJoints(q_cmd_, std::vector<double>(6, 0.0));
                      if (t < *t0 + params_.press_dwell_s - 1e-9) return false;
                      marks_[*index].t_press_end_s = t;
                      marks_[*index].ok = true;
                      return true;
                    }});
  AddCartesian("retract " + job.id, [this, g, point, n, depth]() { return ToolPose(g, *point - depth * n); },
               [this, g, point, n, approach]() { return ToolPose(g, *point + approach * n); },
               2.0 * params_.approach_speed_mps, "ee");
}

void StationExecutor::QueueStow() {
  AddJointMove(
      "stow",
      [this]() -> std::optional<std::vector<double>> {
        if (params_.stow_rad.empty()) return q_start_;   // where the arm was when the station began
        // Continuous joints take the nearest equivalent of the stow angle.
        std::vector<double> q = params_.stow_rad;
        for (int j = 0; j < 6; ++j)
          if (!std::isfinite(chain_ee_.lower()[j])) q[j] = q_cmd_[j] + std::remainder(q[j] - q_cmd_[j], 2.0 * M_PI);
        return q;
      },
      last_wall_);
}

void StationExecutor::Tick(double t) {
  t_now_ = t;
  // Readings are taken whatever the status (a non-ok Read delivers nothing);
  // device health is the manager's business (docs/hal_iface.md).
  robot_.Read(readings_);
  if (readings_.arm) arm_ = readings_.arm;
  for (const auto& r : readings_.laser_distances) laser_.push_back(r);
  if (!arm_) return;
  if (q_cmd_.empty()) {
    q_cmd_.assign(arm_->position_rad.begin(), arm_->position_rad.end());
    q_start_ = q_cmd_;
  }
  if (state_ == StationState::kFailed) return;
  if (steps_.empty()) {
    if (state_ == StationState::kBusy) state_ = StationState::kDone;
    return;
  }
  state_ = StationState::kBusy;
  Step& s = steps_.front();
  if (!step_started_) {
    step_started_ = true;
    s.start(t);
    if (state_ == StationState::kFailed) return;
  }
  if (s.update(t)) {
    if (state_ == StationState::kFailed) return;
    steps_.pop_front();
    step_started_ = false;
  }
}

}  // namespace waco::manager
