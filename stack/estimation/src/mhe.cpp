#include "waco/estimation/mhe.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "waco/common/config.hpp"

namespace waco::estimation {

void OdometryNoise::Validate() const {
  for (double v : {moving_sigma_m, moving_yaw_sigma_rad, planar_sigma_m, planar_sigma_rad, standstill_sigma_m,
                   standstill_sigma_rad})
    common::RequirePositive(v, "odometry sigma");
  common::RequireNonNegative(moving_sigma_per_m, "moving_sigma_per_m");
  common::RequireNonNegative(lateral_sigma_per_rad, "lateral_sigma_per_rad");
  common::RequireNonNegative(moving_yaw_sigma_per_rad, "moving_yaw_sigma_per_rad");
}

void InitialUncertainty::Validate() const {
  for (double v : {position_m, yaw_rad, tilt_rad, velocity_mps, gyro_bias_radps, accel_bias_mps2})
    common::RequirePositive(v, "initial uncertainty");
}

void MheParams::Validate() const {
  common::RequireInRange(keyframe_period_s, 0.01, 1.0, "keyframe_period_s");
  if (window_size < 2 || window_size > 200) throw std::invalid_argument("window_size must be in 2..200");
  if (max_iterations < 1) throw std::invalid_argument("max_iterations must be >= 1");
  common::RequireInRange(gravity_mps2, 9.7, 9.9, "gravity_mps2");
  imu.Validate();
  odometry.Validate();
  initial.Validate();
  common::RequirePositive(pose_covariance_scale, "pose_covariance_scale");
  common::RequirePositive(pose_min_sigma_m, "pose_min_sigma_m");
  common::RequirePositive(pose_min_sigma_rad, "pose_min_sigma_rad");
  common::RequirePositive(pose_gate_sigmas, "pose_gate_sigmas");
  common::RequirePositive(pose_gate_min_m, "pose_gate_min_m");
  wheels.Validate();
}

const char* ToString(PoseUpdate u) {
  switch (u) {
    case PoseUpdate::kApplied: return "applied";
    case PoseUpdate::kRejectedGate: return "rejected_gate";
    case PoseUpdate::kNoKeyframe: return "no_keyframe";
  }
  return "unknown";
}

MovingHorizonEstimator::MovingHorizonEstimator(const MheParams& params, const Extrinsics& ex)
    : params_(params), ex_(ex), wheels_(params.wheels) {
  params_.Validate();
  T_imu_base_ = ex_.T_base_imu.Inverse();
  T_imu_lidar_ = T_imu_base_ * ex_.T_base_lidar;
  gravity_ = Eigen::Vector3d(0, 0, -params_.gravity_mps2);
  ceres::Problem::Options po;
  po.enable_fast_removal = true;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_ = std::make_unique<ceres::Problem>(po);
}

MovingHorizonEstimator::~MovingHorizonEstimator() = default;

void MovingHorizonEstimator::AddFactor(ceres::CostFunction* cost, std::vector<Keyframe*> states) {
  std::vector<double*> blocks;
  for (Keyframe* k : states) blocks.push_back(k->x.data());
  const ceres::ResidualBlockId id = problem_->AddResidualBlock(cost, nullptr, blocks);
  factors_.push_back({id, cost, std::move(states)});
}

void MovingHorizonEstimator::Initialize(double t, const common::Rigidd& T_building_base) {
  auto kf = std::make_unique<Keyframe>();
  kf->t_s = t;
  NavState s;
  const common::Rigidd T_bi = T_building_base * ex_.T_base_imu;
  s.p = T_bi.p;
  s.q = Eigen::Quaterniond(T_bi.R);
  s.ToArray(kf->x.data());
  kf->ticks = TicksAt(t);
  problem_->AddParameterBlock(kf->x.data(), kStateSize, &manifold_);
  const InitialUncertainty& u = params_.initial;
  Vec15 sigma;
  sigma << u.position_m, u.position_m, u.position_m, u.tilt_rad, u.tilt_rad, u.yaw_rad, u.velocity_mps,
      u.velocity_mps, u.velocity_mps, u.gyro_bias_radps, u.gyro_bias_radps, u.gyro_bias_radps, u.accel_bias_mps2,
      u.accel_bias_mps2, u.accel_bias_mps2;
  const Mat15 S = sigma.cwiseInverse().asDiagonal();
  Keyframe* k = kf.get();
  window_.push_back(std::move(kf));
  AddFactor(PriorFactor::Create(k->x.data(), S, Vec15::Zero()), {k});
  newest_cov_.setZero();
  newest_cov_.diagonal() << sigma.head<6>().cwiseAbs2();
  stats_.keyframes = 1;
}

void MovingHorizonEstimator::AddImu(const hal::ImuSample& s) {
  if (!imu_.empty() && s.t_s <= imu_.back().t_s) return;   // out of order or duplicate
  imu_.push_back(s);
}

void MovingHorizonEstimator::AddWheelEncoders(const hal::WheelEncoderSample& s) {
  if (!encoders_.empty() && s.t_s <= encoders_.back().t_s) return;
  encoders_.push_back(s);
}

template <class F>
void MovingHorizonEstimator::ForEachImuInterval(double t0, double t1, F&& f) const {
  if (imu_.empty() || !(t1 > t0)) return;
  auto value = [&](std::size_t i) {
    Eigen::Matrix<double, 6, 1> v;
    v << imu_[i].angular_velocity_radps[0], imu_[i].angular_velocity_radps[1], imu_[i].angular_velocity_radps[2],
        imu_[i].specific_force_mps2[0], imu_[i].specific_force_mps2[1], imu_[i].specific_force_mps2[2];
    return v;
  };
  auto at = [&](double t) {
    // Linear interpolation, constant outside the samples.
    if (t <= imu_.front().t_s) return value(0);
    if (t >= imu_.back().t_s) return value(imu_.size() - 1);
    auto it = std::upper_bound(imu_.begin(), imu_.end(), t, [](double tt, const hal::ImuSample& s) { return tt < s.t_s; });
    const std::size_t b = static_cast<std::size_t>(it - imu_.begin()), a = b - 1;
    const double u = (t - imu_[a].t_s) / (imu_[b].t_s - imu_[a].t_s);
    return Eigen::Matrix<double, 6, 1>((1 - u) * value(a) + u * value(b));
  };
  // Knots: t0, every sample strictly inside, t1.
  double ta = t0;
  auto va = at(t0);
  auto it = std::upper_bound(imu_.begin(), imu_.end(), t0, [](double tt, const hal::ImuSample& s) { return tt < s.t_s; });
  for (; it != imu_.end() && it->t_s < t1; ++it) {
    const auto vb = value(static_cast<std::size_t>(it - imu_.begin()));
    const Eigen::Matrix<double, 6, 1> m = 0.5 * (va + vb);
    f(it->t_s - ta, Eigen::Vector3d(m.head<3>()), Eigen::Vector3d(m.tail<3>()));
    ta = it->t_s;
    va = vb;
  }
  const auto vb = at(t1);
  const Eigen::Matrix<double, 6, 1> m = 0.5 * (va + vb);
  if (t1 - ta > 1e-12) f(t1 - ta, Eigen::Vector3d(m.head<3>()), Eigen::Vector3d(m.tail<3>()));
}

NavState MovingHorizonEstimator::Propagate(const NavState& s0, double t0, double t1) const {
  NavState s = s0;
  Eigen::Matrix3d R = s.q.toRotationMatrix();
  ForEachImuInterval(t0, t1, [&](double dt, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
    const Eigen::Vector3d acc = R * (a - s.ba) + gravity_;
    s.p += s.v * dt + 0.5 * acc * dt * dt;
    s.v += acc * dt;
    R = R * common::ExpSO3<double>(Eigen::Vector3d((w - s.bg) * dt));
  });
  s.q = Eigen::Quaterniond(R).normalized();
  return s;
}

std::optional<std::array<std::int64_t, hal::kNumWheels>> MovingHorizonEstimator::TicksAt(double t) const {
  for (auto it = encoders_.rbegin(); it != encoders_.rend(); ++it)
    if (std::abs(it->t_s - t) < 0.006) return it->ticks;
  return std::nullopt;
}

OdometryMeasurement MovingHorizonEstimator::Odometry(const std::array<std::int64_t, 4>& a,
                                                     const std::array<std::int64_t, 4>& b) {
  const OdometryNoise& n = params_.odometry;
  OdometryMeasurement m;
  std::array<double, 4> d{};
  for (int i = 0; i < 4; ++i)
    d[i] = static_cast<double>(b[i] - a[i]) / ex_.wheel_ticks_per_rev * 2.0 * M_PI * ex_.base.wheel_radius_m;
  // A stuck wheel stands while its partner turns: the side's travel is its partner's.
  const std::array<bool, 4> use = wheels_.Update(d);
  std::int64_t max_delta = 0;
  for (int i = 0; i < 4; ++i) {
    if (!use[i]) d[i] = d[WheelConsistency::Partner(i)];
    else max_delta = std::max<std::int64_t>(max_delta, std::llabs(b[i] - a[i]));
  }
  if (!(use[0] && use[1] && use[2] && use[3])) ++wheel_exclusions_;
  // A tick of jitter at standstill (0.25 mm of tyre) is not motion.
  if (max_delta <= 1) {
    m.sigma << n.standstill_sigma_m, n.standstill_sigma_m, n.standstill_sigma_m, n.standstill_sigma_rad,
        n.standstill_sigma_rad, n.standstill_sigma_rad;
    return m;
  }
  const double left = 0.5 * (d[0] + d[2]), right = 0.5 * (d[1] + d[3]);
  m.distance_m = 0.5 * (left + right);
  m.yaw_rad = (right - left) / ex_.base.track_m;
  const double s = std::abs(m.distance_m), y = std::abs(m.yaw_rad);
  m.sigma << n.moving_sigma_m + n.moving_sigma_per_m * s, n.moving_sigma_m + 0.5 * n.moving_sigma_per_m * s + n.lateral_sigma_per_rad * y,
      n.planar_sigma_m, n.planar_sigma_rad, n.planar_sigma_rad, n.moving_yaw_sigma_rad + n.moving_yaw_sigma_per_rad * y;
  return m;
}

int MovingHorizonEstimator::CreateDueKeyframes() {
  if (window_.empty() || imu_.empty()) return 0;
  int created = 0;
  for (;;) {
    Keyframe* prev = window_.back().get();
    const double t_next = prev->t_s + params_.keyframe_period_s;
    if (imu_.back().t_s < t_next - 1e-9) break;
    auto kf = std::make_unique<Keyframe>();
    kf->t_s = t_next;
    const NavState s_prev = NavState::FromArray(prev->x.data());
    Propagate(s_prev, prev->t_s, t_next).ToArray(kf->x.data());
    kf->ticks = TicksAt(t_next);
    problem_->AddParameterBlock(kf->x.data(), kStateSize, &manifold_);
    ImuPreintegration pre;
    pre.Reset(s_prev.bg, s_prev.ba);
    ForEachImuInterval(prev->t_s, t_next, [&](double dt, const Eigen::Vector3d& w, const Eigen::Vector3d& a) {
      pre.Integrate(dt, w, a, params_.imu);
    });
    Keyframe* k = kf.get();
    window_.push_back(std::move(kf));
    AddFactor(ImuFactor::Create(pre, gravity_, params_.imu), {prev, k});
    if (prev->ticks && k->ticks) AddFactor(OdometryFactor::Create(Odometry(*prev->ticks, *k->ticks), T_imu_base_), {prev, k});
    ++stats_.keyframes;
    ++created;
    if (static_cast<int>(window_.size()) > params_.window_size) Marginalize();
  }
  // Keep the samples the window still needs (propagation starts at its oldest keyframe).
  const double keep_from = window_.front()->t_s - 0.05;
  while (imu_.size() > 2 && imu_[1].t_s < keep_from) imu_.pop_front();
  while (encoders_.size() > 2 && encoders_[1].t_s < keep_from) encoders_.pop_front();
  return created;
}

PoseUpdate MovingHorizonEstimator::AddLidarPose(double t, const common::Rigidd& T_bl, const Mat6& cov_icp) {
  // The keyframe nearest to the scan; an off-grid scan time is carried over to
  // it with the estimated motion in between (second order in the estimate's error).
  Keyframe* k = nullptr;
  for (auto& kf : window_)
    if (!k || std::abs(kf->t_s - t) < std::abs(k->t_s - t)) k = kf.get();
  if (!k || std::abs(k->t_s - t) > 0.5 * params_.keyframe_period_s + 1e-9) return PoseUpdate::kNoKeyframe;
  common::Rigidd T_bl_k = T_bl;
  if (std::abs(k->t_s - t) > 1e-6) {
    const auto s_t = StateAt(t), s_k = StateAt(k->t_s);
    if (!s_t || !s_k) return PoseUpdate::kNoKeyframe;
    T_bl_k = T_bl * (LidarPose(*s_t).Inverse() * LidarPose(*s_k));
  }
  // ICP's covariance is of a left perturbation about the building origin:
  // [theta, t] with p' = p + theta x p + t. Re-express it over [theta, dp].
  Mat6 J = Mat6::Identity();
  J.block<3, 3>(3, 0) = -common::Skew<double>(T_bl_k.p);
  Mat6 cov = params_.pose_covariance_scale * (J * cov_icp * J.transpose());
  cov.topLeftCorner<3, 3>() += std::pow(params_.pose_min_sigma_rad, 2) * Eigen::Matrix3d::Identity();
  cov.bottomRightCorner<3, 3>() += std::pow(params_.pose_min_sigma_m, 2) * Eigen::Matrix3d::Identity();
  // Gate on the position innovation.
  const common::Rigidd T_pred = LidarPose(NavState::FromArray(k->x.data()));
  const double innovation = (T_pred.p - T_bl_k.p).norm();
  const double sigma = std::sqrt(newest_cov_.topLeftCorner<3, 3>().trace() + cov.bottomRightCorner<3, 3>().trace());
  if (innovation > std::max(params_.pose_gate_min_m, params_.pose_gate_sigmas * sigma)) {
    ++stats_.pose_rejected;
    return PoseUpdate::kRejectedGate;
  }
  AddFactor(PoseFactor::Create(T_bl_k, cov, T_imu_lidar_), {k});
  ++stats_.pose_updates;
  return PoseUpdate::kApplied;
}

bool MovingHorizonEstimator::Optimize() {
  if (window_.empty()) return false;
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = params_.max_iterations;
  opt.num_threads = 1;
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  // Warm-started and nearly linear: start as Gauss-Newton, stop when the cost
  // improves by less than 1e-4 of itself (sub-millimetre changes).
  opt.initial_trust_region_radius = 1e8;
  opt.function_tolerance = 1e-4;
  opt.parameter_tolerance = 1e-7;
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solve(opt, problem_.get(), &summary);
  const auto t1 = std::chrono::steady_clock::now();
  stats_.last_cost = summary.final_cost;
  stats_.last_iterations = static_cast<int>(summary.iterations.size());
  for (auto& kf : window_) {   // renormalize quaternions
    Eigen::Map<Eigen::Vector4d> q(kf->x.data() + 3);
    q.normalize();
  }
  UpdateCovariance();
  stats_.last_solve_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  stats_.last_covariance_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  return summary.IsSolutionUsable();
}

void MovingHorizonEstimator::UpdateCovariance() {
  // Marginal covariance of the newest state: the last block of (J^T J)^-1 over
  // the window, J in the tangent space. A dense LDLT of the window's 15n x 15n
  // information is ~20x cheaper than ceres::Covariance's SVD here.
  ceres::Problem::EvaluateOptions eo;
  std::vector<double*> blocks;
  for (auto& kf : window_) blocks.push_back(kf->x.data());
  eo.parameter_blocks = blocks;
  ceres::CRSMatrix crs;
  if (!problem_->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return;
  const int n = crs.num_cols;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int a = crs.rows[r]; a < crs.rows[r + 1]; ++a)
      for (int b = crs.rows[r]; b < crs.rows[r + 1]; ++b) H(crs.cols[a], crs.cols[b]) += crs.values[a] * crs.values[b];
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
  if (ldlt.info() != Eigen::Success) return;
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(n, 6);
  E.bottomRows(15).topRows(6).setIdentity();   // [position, rotation] of the newest state
  const Eigen::MatrixXd X = ldlt.solve(E);
  newest_cov_ = X.bottomRows(15).topRows(6);
  newest_cov_ = 0.5 * (newest_cov_ + newest_cov_.transpose()).eval();
}

void MovingHorizonEstimator::Marginalize() {
  Keyframe* k0 = window_[0].get();
  Keyframe* k1 = window_[1].get();
  std::vector<std::list<Factor>::iterator> touching;
  for (auto it = factors_.begin(); it != factors_.end(); ++it)
    if (std::find(it->states.begin(), it->states.end(), k0) != it->states.end()) touching.push_back(it);
  // Linearize every factor on k0 at the current estimate, in the tangent space.
  Eigen::Matrix<double, 30, 30> H = Eigen::Matrix<double, 30, 30>::Zero();
  Eigen::Matrix<double, 30, 1> b = Eigen::Matrix<double, 30, 1>::Zero();
  for (auto it : touching) {
    const int m = it->cost->num_residuals();
    std::vector<const double*> params;
    for (Keyframe* k : it->states) params.push_back(k->x.data());
    Eigen::VectorXd r(m);
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, kStateSize, Eigen::RowMajor>> Ja(it->states.size());
    std::vector<double*> jac_ptrs;
    for (auto& J : Ja) {
      J.resize(m, kStateSize);
      jac_ptrs.push_back(J.data());
    }
    it->cost->Evaluate(params.data(), r.data(), jac_ptrs.data());
    Eigen::MatrixXd Jt = Eigen::MatrixXd::Zero(m, 30);
    for (std::size_t s = 0; s < it->states.size(); ++s) {
      Eigen::Matrix<double, kStateSize, kTangentSize, Eigen::RowMajor> P;
      manifold_.PlusJacobian(it->states[s]->x.data(), P.data());
      const int col = it->states[s] == k0 ? 0 : 15;
      Jt.middleCols(col, 15) += Ja[s] * P;
    }
    H += Jt.transpose() * Jt;
    b += Jt.transpose() * r;
  }
  const Eigen::Matrix<double, 15, 15> H00 = H.topLeftCorner<15, 15>() + 1e-9 * Mat15::Identity();
  const Eigen::Matrix<double, 15, 15> H10 = H.bottomLeftCorner<15, 15>();
  const Eigen::LDLT<Mat15> ldlt(H00);
  const Mat15 Hp = H.bottomRightCorner<15, 15>() - H10 * ldlt.solve(H10.transpose());
  const Vec15 bp = b.tail<15>() - H10 * ldlt.solve(b.head<15>());
  const Eigen::SelfAdjointEigenSolver<Mat15> eig(0.5 * (Hp + Hp.transpose()));
  const double lmax = eig.eigenvalues().maxCoeff();
  Mat15 S = Mat15::Zero();
  Vec15 e = Vec15::Zero();
  for (int i = 0; i < 15; ++i) {
    const double l = eig.eigenvalues()[i];
    if (l <= 1e-12 * lmax || l <= 0) continue;
    S.row(i) = std::sqrt(l) * eig.eigenvectors().col(i).transpose();
    e[i] = eig.eigenvectors().col(i).dot(bp) / std::sqrt(l);
  }
  for (auto it : touching) {
    problem_->RemoveResidualBlock(it->id);
    factors_.erase(it);
  }
  problem_->RemoveParameterBlock(k0->x.data());
  window_.pop_front();
  AddFactor(PriorFactor::Create(k1->x.data(), S, e), {k1});
  ++stats_.marginalized;
}

std::optional<NavState> MovingHorizonEstimator::StateAt(double t) const {
  if (window_.empty()) return std::nullopt;
  const Keyframe* k = window_.front().get();
  for (const auto& kf : window_)
    if (kf->t_s <= t + 1e-9) k = kf.get();
  const NavState s = NavState::FromArray(k->x.data());
  if (t <= k->t_s) return s;
  return Propagate(s, k->t_s, t);
}

common::Rigidd MovingHorizonEstimator::BasePose(const NavState& s) const {
  common::Rigidd T;
  T.R = s.q.toRotationMatrix();
  T.p = s.p;
  return T * T_imu_base_;
}

common::Rigidd MovingHorizonEstimator::LidarPose(const NavState& s) const {
  common::Rigidd T;
  T.R = s.q.toRotationMatrix();
  T.p = s.p;
  return T * T_imu_lidar_;
}

double MovingHorizonEstimator::newest_keyframe_time() const { return window_.empty() ? 0.0 : window_.back()->t_s; }
double MovingHorizonEstimator::oldest_keyframe_time() const { return window_.empty() ? 0.0 : window_.front()->t_s; }

double MovingHorizonEstimator::TotalCost() const {
  double cost = 0.0;
  ceres::Problem::EvaluateOptions eo;
  problem_->Evaluate(eo, &cost, nullptr, nullptr, nullptr);
  return cost;
}

}  // namespace waco::estimation
