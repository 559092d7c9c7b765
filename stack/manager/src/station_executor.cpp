#include "waco/manager/station_executor.hpp"

#include <cmath>
#include <sstream>

#include "waco/arm_motion/pose_interpolation.hpp"
#include "waco/common/config.hpp"

namespace waco::manager {

using fine_localization::LaserMeasurement;
using fine_localization::TaskGeometry;

void StationParams::Validate() const {
  hal.Validate();
  hal_poses.Validate();
  calibration.Validate();
  ik.Validate();
  common::RequireNonNegative(settle_s, "settle_s");
  common::RequirePositive(measure_timeout_s, "measure_timeout_s");
  common::RequireInRange(approach_distance_m, 0.01, 0.3, "approach_distance_m");
  common::RequireInRange(press_depth_m, 0.0, 0.014, "press_depth_m");   // inside the spring's 15 mm
  common::RequireNonNegative(press_dwell_s, "press_dwell_s");
  common::RequireInRange(approach_speed_mps, 0.001, 0.2, "approach_speed_mps");
  common::RequireInRange(joint_speed_fraction, 0.05, 1.0, "joint_speed_fraction");
  if (calibration_poses < 10) throw std::invalid_argument("calibration_poses must be at least 10");
  common::RequireInRange(calibration_tilt_rad, 0.0, 1.4, "calibration_tilt_rad");
  if (!stow_rad.empty() && stow_rad.size() != 6) throw std::invalid_argument("stow_rad needs 6 joint angles");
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
      rng_(params.seed, "station") {
  params_.Validate();
  const std::string root = model.links()[model.root_link()].name;
  for (int i = 0; i < 3; ++i) {
    chain_lds_[i] = model.Chain(root, "lds_" + std::to_string(i));
    R_flange_lds_[i] = model.FixedTransform("flange", "lds_" + std::to_string(i)).R;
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
                                                            const std::vector<double>& seed) const {
  const common::Rigidd T_armbase_tool = (T_building_base_ * T_base_armbase_).Inverse() * T_building_tool;
  const auto& ik = tool == "flange" ? ik_flange_ : ik_ee_;
  const auto r = ik.Solve(T_armbase_tool, seed);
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

void StationExecutor::AddJointMove(const std::string& name, std::function<std::optional<std::vector<double>>()> target) {
  struct S {
    std::vector<double> q0, q1;
    double t0 = 0, T = 1;
  };
  auto s = std::make_shared<S>();
  steps_.push_back({name,
                    [this, s, target, name](double t) {
                      auto q = target();
                      if (!q) {
                        Fail(t, name + ": no inverse-kinematics solution (target out of reach)");
                        return;
                      }
                      s->q0 = q_cmd_;
                      s->q1 = *q;
                      s->t0 = t;
                      double T = 0.3;
                      for (int j = 0; j < 6; ++j)
                        T = std::max(T, 15.0 / 8.0 * std::abs(s->q1[j] - s->q0[j]) /
                                            (params_.joint_speed_fraction * vel_limit_[j]));
                      s->T = T;
                    },
                    [this, s](double t) {
                      const double u = std::min(1.0, (t - s->t0) / s->T);
                      const double p = arm_motion::SmoothProfile(u), dp = arm_motion::SmoothProfileRate(u) / s->T;
                      std::vector<double> q(6), dq(6);
                      for (int j = 0; j < 6; ++j) {
                        q[j] = s->q0[j] + p * (s->q1[j] - s->q0[j]);
                        dq[j] = dp * (s->q1[j] - s->q0[j]);
                      }
                      CommandJoints(q, dq);
                      return u >= 1.0;
                    }});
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
  auto t0 = std::make_shared<double>(0.0);
  steps_.push_back({"measure",
                    [this, t0](double t) {
                      *t0 = t;
                      laser_.clear();
                      hal::Commands c;
                      c.trigger_laser_distance = true;
                      robot_.Write(c);
                    },
                    [this, t0, out, pose_index](double t) {
                      if (laser_.empty()) {
                        if (t > *t0 + params_.measure_timeout_s) Fail(t, "the laser head did not answer a trigger");
                        return false;
                      }
                      const hal::LaserDistanceReading& r = laser_.front();
                      std::vector<double> q(arm_->position_rad.begin(), arm_->position_rad.end());
                      for (int s = 0; s < 3; ++s) {
                        LaserMeasurement m;
                        // The calibration scan is taken with the nominal (URDF) head.
                        m.T_base_lds = out == &calibration_beams_ ? chain_lds_[s].Pose(q.data()) : SensorPose(s, q);
                        m.range_m = r.range_m[s];
                        m.sensor = s;
                        m.pose_index = pose_index;
                        out->push_back(m);
                      }
                      return true;
                    }});
}

void StationExecutor::AddCartesian(const std::string& name, std::function<common::Rigidd()> from,
                                   std::function<common::Rigidd()> to, double speed, const std::string& tool) {
  struct S {
    std::unique_ptr<arm_motion::PoseInterpolation> path;
    double t0 = 0, t_prev = 0;
  };
  auto s = std::make_shared<S>();
  steps_.push_back({name,
                    [s, from, to, speed](double t) {
                      const common::Rigidd a = from(), b = to();
                      const double T = std::max(0.2, (b.p - a.p).norm() / speed * 15.0 / 8.0);
                      s->path = std::make_unique<arm_motion::PoseInterpolation>(a, b, T);
                      s->t0 = s->t_prev = t;
                    },
                    [this, s, tool, name](double t) {
                      const double tau = t - s->t0;
                      const auto q = SolveIk(s->path->At(tau), tool, q_cmd_);
                      if (!q) {
                        Fail(t, name + ": no inverse-kinematics solution on the straight approach");
                        return false;
                      }
                      const double dt = std::max(1e-3, t - s->t_prev);
                      std::vector<double> dq(6);
                      for (int j = 0; j < 6; ++j) dq[j] = ((*q)[j] - q_cmd_[j]) / dt;
                      s->t_prev = t;
                      CommandJoints(*q, dq);
                      return tau >= s->path->duration_s();
                    }});
}

void StationExecutor::QueueHal(const TaskGeometry& task) {
  const auto poses = fine_localization::HalFlangePoses(task, params_.hal_poses, R_flange_lds_);
  steps_.push_back({"hal begin", [this](double) { hal_beams_.clear(); }, [](double) { return true; }});
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const common::Rigidd pose = poses[i];
    AddJointMove("hal pose " + std::to_string(i), [this, pose]() { return SolveIk(pose, "flange", q_cmd_); });
    AddWait(params_.settle_s);
    AddMeasure(&hal_beams_, static_cast<int>(i));
  }
  steps_.push_back({"hal solve",
                    [this](double t) {
                      const auto r = hal_.Localize(T_building_base_, hal_beams_);
                      hal_results_.push_back(r);
                      std::ostringstream m;
                      m << "HAL " << fine_localization::ToString(r.status) << ": correction "
                        << 1000 * r.correction_m.norm() << " mm, " << r.beams.size() << " beams";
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
  std::array<common::Rigidd, 3> T_flange_lds;
  for (int i = 0; i < 3; ++i) T_flange_lds[i] = model_.FixedTransform("flange", "lds_" + std::to_string(i));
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
  const auto chosen = calibrator_.SelectInformativePoses(T_building_base_, reachable, T_flange_lds, params_.calibration_poses);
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

void StationExecutor::QueueMark(const MarkJob& job) {
  const Eigen::Vector3d n = job.geometry.wall_normal.normalized();
  const Eigen::Vector3d p = job.geometry.point_m;
  auto index = std::make_shared<std::size_t>(0);
  steps_.push_back({"mark " + job.id,
                    [this, job, index](double t) {
                      MarkRecord m;
                      m.id = job.id;
                      m.t_start_s = t;
                      m.commanded_m = job.geometry.point_m;
                      *index = marks_.size();
                      marks_.push_back(m);
                    },
                    [](double) { return true; }});
  const TaskGeometry g = job.geometry;
  const double approach = params_.approach_distance_m, depth = params_.press_depth_m;
  AddJointMove("pre-pose " + job.id, [this, g, p, n, approach]() { return SolveIk(ToolPose(g, p + approach * n), "ee", q_cmd_); });
  AddWait(0.3);
  AddCartesian("approach " + job.id, [this, g, p, n, approach]() { return ToolPose(g, p + approach * n); },
               [this, g, p, n, depth]() { return ToolPose(g, p - depth * n); }, params_.approach_speed_mps, "ee");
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
  AddCartesian("retract " + job.id, [this, g, p, n, depth]() { return ToolPose(g, p - depth * n); },
               [this, g, p, n, approach]() { return ToolPose(g, p + approach * n); }, 2.0 * params_.approach_speed_mps, "ee");
}

void StationExecutor::QueueStow() {
  AddJointMove("stow", [this]() -> std::optional<std::vector<double>> {
    if (params_.stow_rad.empty()) return q_start_;   // where the arm was when the station began
    // Continuous joints take the nearest equivalent of the stow angle.
    std::vector<double> q = params_.stow_rad;
    for (int j = 0; j < 6; ++j)
      if (!std::isfinite(chain_ee_.lower()[j])) q[j] = q_cmd_[j] + std::remainder(q[j] - q_cmd_[j], 2.0 * M_PI);
    return q;
  });
}

void StationExecutor::Tick(double t) {
  if (robot_.Read(readings_) == hal::Status::kOk || !readings_.imu.empty()) {
    if (readings_.arm) arm_ = readings_.arm;
    for (const auto& r : readings_.laser_distances) laser_.push_back(r);
  }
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
