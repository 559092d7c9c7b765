#include "waco/fine_localization/calibration.hpp"

#include "solve.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>
#include <optional>
#include <sstream>

#include "waco/common/geometry.hpp"
#include "waco/common/io.hpp"

namespace waco::fine_localization {

common::Rigidd SensorCalibration::Transform() const {
  common::Rigidd T;
  T.R = common::RotationFromRpy(rotation_rad.x(), rotation_rad.y(), rotation_rad.z());
  T.p = offset_m;
  return T;
}

void SensorCalibration::Validate() const {
  for (int i = 0; i < 3; ++i) {
    const std::string axis = "[" + std::to_string(i) + "]";
    common::RequireInRange(rotation_rad[i], -kMaxRotationRad, kMaxRotationRad, ("rotation_rad" + axis).c_str());
    common::RequireInRange(offset_m[i], -kMaxOffsetM, kMaxOffsetM, ("offset_m" + axis).c_str());
    common::RequireNonNegative(rotation_sigma_rad[i], ("rotation_sigma_rad" + axis).c_str());
    common::RequireNonNegative(offset_sigma_m[i], ("offset_sigma_m" + axis).c_str());
  }
}

void CalibrationParams::Validate() const {
  common::RequirePositive(rotation_prior_sigma_rad, "rotation_prior_sigma_rad");
  common::RequirePositive(offset_prior_sigma_m, "offset_prior_sigma_m");
  common::RequirePositive(base_position_prior_sigma_m, "base_position_prior_sigma_m");
  common::RequirePositive(base_yaw_prior_sigma_rad, "base_yaw_prior_sigma_rad");
  common::RequirePositive(cauchy_scale_m, "cauchy_scale_m");
  common::RequirePositive(noise_sigma_m, "noise_sigma_m");
  if (max_plane_iterations < 1) throw std::invalid_argument("max_plane_iterations must be >= 1");
  if (max_solver_iterations < 1) throw std::invalid_argument("max_solver_iterations must be >= 1");
  if (min_beams < 10) throw std::invalid_argument("min_beams must be >= 10 (13 parameters are estimated)");
}

void SaveHeadCalibration(const HeadCalibration& c, const std::string& path) {
  YAML::Emitter e;
  e << YAML::Comment("waco-twin laser head calibration: T_nominal_true per sensor (lds_0..2)");
  e << common::ParamsToYaml(c);
  common::WriteFileAtomic(path, std::string(e.c_str()) + "\n");
}

HeadCalibration LoadHeadCalibration(const std::string& path) {
  HeadCalibration c;
  common::LoadParams(common::LoadYamlFile(path), common::ConfigContext{path, ""}, c);
  return c;
}

namespace {

struct Plane {
  int component = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  bool SameAs(const Plane& o) const {
    return component == o.component && normal.dot(o.normal) > 1.0 - 1e-9 && std::abs(normal.dot(point - o.point)) < 1e-6;
  }
};

// A beam's residual in units of the range noise, so that it weighs right
// against the priors (which are in units of their sigmas).
struct BeamCost {
  Eigen::Matrix3d R0;
  common::Rigidd T_base_lds;
  double range;
  Eigen::Vector3d point, normal;
  double sigma;
  template <class T>
  bool operator()(const T* p, const T* yaw, const T* c, T* r) const {
    r[0] = HeadCalibrator::Residual(p, yaw, c, R0, T_base_lds, range, point, normal) / T(sigma);
    return true;
  }
};

struct PriorCost {
  std::vector<double> sigma;
  template <class T>
  bool operator()(const T* x, T* r) const {
    for (std::size_t i = 0; i < sigma.size(); ++i) r[i] = x[i] / T(sigma[i]);
    return true;
  }
};

struct BasePrior {
  double p0[3];
  double sigma_p, sigma_yaw;
  template <class T>
  bool operator()(const T* p, const T* yaw, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p[k] - T(p0[k])) / T(sigma_p);
    r[3] = yaw[0] / T(sigma_yaw);
    return true;
  }
};

}  // namespace

HeadCalibrator::HeadCalibrator(const common::BuildingModel& model, const CalibrationParams& params)
    : model_(model), caster_(model), params_(params) {
  params_.Validate();
}

bool HeadCalibrator::UsefulPose(const common::Rigidd& T_building_flange, const std::array<common::Rigidd, 3>& T_flange_lds,
                                double max_range_m) const {
  for (const auto& T : T_flange_lds) {
    const common::Rigidd S = T_building_flange * T;
    const Eigen::Vector3d d = S.R.col(2);
    const auto hit = caster_.Cast(S.p, d, 0.06, max_range_m);
    if (!hit || std::abs(hit->normal.dot(d)) < std::cos(params_.max_incidence_rad)) return false;
  }
  return true;
}

std::vector<std::size_t> HeadCalibrator::SelectInformativePoses(const common::Rigidd& T_bb,
                                                                const std::vector<common::Rigidd>& candidates,
                                                                const std::array<common::Rigidd, 3>& T_flange_lds,
                                                                int count) const {
  using Mat19 = Eigen::Matrix<double, 19, 19>;
  using Row19 = Eigen::Matrix<double, 1, 19>;
  // Jacobian rows of every candidate's three beams at zero calibration error.
  std::vector<Eigen::Matrix<double, 3, 19>> rows(candidates.size());
  std::vector<bool> valid(candidates.size(), false);
  using J = ceres::Jet<double, 19>;
  J p[3], yaw[1], c[5];
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    bool ok = true;
    for (int sensor = 0; sensor < 3 && ok; ++sensor) {
      const common::Rigidd T_base_lds = T_bb.Inverse() * candidates[k] * T_flange_lds[sensor];
      const common::Rigidd S = T_bb * T_base_lds;
      const auto hit = caster_.Cast(S.p, S.R.col(2), 0.06, 12.0);
      if (!hit || std::abs(hit->normal.dot(S.R.col(2))) < std::cos(params_.max_incidence_rad)) {
        ok = false;
        break;
      }
      const Eigen::Vector3d point = model_.vertices()[model_.triangles()[hit->triangle][0]];
      for (int a = 0; a < 3; ++a) p[a] = J(T_bb.p[a], a);
      yaw[0] = J(0.0, 3);
      for (int a = 0; a < 5; ++a) c[a] = J(0.0, 4 + 5 * sensor + a);
      // Range implied by the plane (the residual at zero range is minus it).
      const J r = Residual(p, yaw, c, T_bb.R, T_base_lds, 0.0, point, hit->normal);
      rows[k].row(sensor) = -r.v.transpose() / params_.noise_sigma_m;
    }
    valid[k] = ok;
  }
  Mat19 H = Mat19::Zero();
  for (int a = 0; a < 3; ++a) H(a, a) = 1.0 / std::pow(params_.base_position_prior_sigma_m, 2);
  H(3, 3) = 1.0 / std::pow(params_.base_yaw_prior_sigma_rad, 2);
  for (int s = 0; s < 3; ++s)
    for (int a = 0; a < 5; ++a)
      H(4 + 5 * s + a, 4 + 5 * s + a) =
          1.0 / std::pow(a < 2 ? params_.rotation_prior_sigma_rad : params_.offset_prior_sigma_m, 2);
  std::vector<std::size_t> chosen;
  std::vector<bool> taken(candidates.size(), false);
  for (int pick = 0; pick < count; ++pick) {
    const Mat19 Hinv = H.inverse();
    double best = -1.0;
    std::size_t best_k = candidates.size();
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if (!valid[k] || taken[k]) continue;
      // det(H + J^T J) / det(H) = det(I + J H^-1 J^T): the information gain.
      const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() + rows[k] * Hinv * rows[k].transpose();
      const double gain = M.determinant();
      if (gain > best) {
        best = gain;
        best_k = k;
      }
    }
    if (best_k == candidates.size()) break;
    taken[best_k] = true;
    chosen.push_back(best_k);
    H += rows[best_k].transpose() * rows[best_k];
  }
  (void)sizeof(Row19);
  return chosen;
}

namespace {

// Per sensor: tilt about x and y (rad), then offset x, y, z (m); a ceres block each.
using SensorUnknowns = std::array<std::array<double, 5>, 3>;
// Per beam: the modelled plane it meets, or nullopt (no hit, or too oblique).
using BeamPlanes = std::vector<std::optional<Plane>>;

// Casts every beam from the current estimate (base position `p`, yaw
// correction `yaw` on top of T0.R, sensor unknowns `c`) into the model.
BeamPlanes TracePlanes(const common::RayCaster& caster, const common::BuildingModel& model, double max_incidence_rad,
                       const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams, const double* p,
                       const double* yaw, const SensorUnknowns& c) {
  const std::size_t n = beams.size();
  BeamPlanes out(n, std::nullopt);
  const Eigen::Matrix3d R = common::RotZ(yaw[0]) * T0.R;
  for (std::size_t i = 0; i < n; ++i) {
    if (!beams[i].range_m) continue;
    const auto& ci = c[beams[i].sensor];
    const Eigen::Matrix3d dR = common::AxisAngle<double>(Eigen::Vector3d::UnitX(), ci[0]) *
                               common::AxisAngle<double>(Eigen::Vector3d::UnitY(), ci[1]);
    const Eigen::Vector3d o = Eigen::Vector3d(p[0], p[1], p[2]) +
                              R * (beams[i].T_base_lds.R * Eigen::Vector3d(ci[2], ci[3], ci[4]) + beams[i].T_base_lds.p);
    const Eigen::Vector3d d = R * beams[i].T_base_lds.R * dR.col(2);
    const auto hit = caster.Cast(o, d, 1e-3, 100.0);
    if (!hit || std::abs(hit->normal.dot(d)) < std::cos(max_incidence_rad)) continue;
    Plane pl;
    pl.component = model.triangle_component()[hit->triangle];
    pl.normal = hit->normal;
    pl.point = model.vertices()[model.triangles()[hit->triangle][0]];
    out[i] = pl;
  }
  return out;
}

// The least-squares problem for fixed plane assignments: a robust residual per
// beam with a plane, then the priors. `used` is set to the number of such beams.
std::unique_ptr<ceres::Problem> BuildProblem(const CalibrationParams& params, const common::Rigidd& T0,
                                             const std::vector<LaserMeasurement>& beams, const BeamPlanes& planes,
                                             double* p, double* yaw, SensorUnknowns& c, int& used) {
  auto problem = std::make_unique<ceres::Problem>();
  used = 0;
  for (std::size_t i = 0; i < beams.size(); ++i) {
    if (!planes[i]) continue;
    ++used;
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<BeamCost, 1, 3, 1, 5>(new BeamCost{T0.R, beams[i].T_base_lds, *beams[i].range_m,
                                                                           planes[i]->point, planes[i]->normal,
                                                                           params.noise_sigma_m}),
        new ceres::CauchyLoss(params.cauchy_scale_m / params.noise_sigma_m), p, yaw, c[beams[i].sensor].data());
  }
  // Priors keep the problem well posed: the calibration near zero, the base
  // near the estimator's pose.
  for (auto& ci : c)
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<PriorCost, 5, 5>(new PriorCost{
            {params.rotation_prior_sigma_rad, params.rotation_prior_sigma_rad, params.offset_prior_sigma_m,
             params.offset_prior_sigma_m, params.offset_prior_sigma_m}}),
        nullptr, ci.data());
  problem->AddResidualBlock(new ceres::AutoDiffCostFunction<BasePrior, 4, 3, 1>(new BasePrior{
                                {T0.p.x(), T0.p.y(), T0.p.z()}, params.base_position_prior_sigma_m,
                                params.base_yaw_prior_sigma_rad}),
                            nullptr, p, yaw);
  return problem;
}

bool SamePlanes(const BeamPlanes& a, const BeamPlanes& b) {
  bool same = true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool ha = a[i].has_value(), hb = b[i].has_value();
    if (ha != hb || (ha && !a[i]->SameAs(*b[i]))) same = false;
  }
  return same;
}

// Rms of the beam residuals (m), ignoring outliers beyond 5 Cauchy scales.
double RmsResidual(const CalibrationParams& params, const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams,
                   const BeamPlanes& planes, const double* p, const double* yaw, const SensorUnknowns& c) {
  double s2 = 0;
  int m = 0;
  for (std::size_t i = 0; i < beams.size(); ++i) {
    if (!planes[i]) continue;
    const double r = HeadCalibrator::Residual(p, yaw, c[beams[i].sensor].data(), T0.R, beams[i].T_base_lds,
                                              *beams[i].range_m, planes[i]->point, planes[i]->normal);
    if (std::abs(r) < 5 * params.cauchy_scale_m) {
      s2 += r * r;
      ++m;
    }
  }
  return m ? std::sqrt(s2 / m) : 0.0;
}

// Copies the sensor unknowns into `cal.sensors` with their sigmas from the
// problem's covariance, rescaled from the assumed to the observed noise
// (cal.rms_residual_m must be set). Sigmas stay untouched if it is singular.
void FillSensors(ceres::Problem& problem, const SensorUnknowns& c, double noise_sigma_m, HeadCalibration& cal) {
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (auto& ci : c) blocks.emplace_back(ci.data(), ci.data());
  const bool have_cov = cov.Compute(blocks, &problem);
  const double scale = std::max(1e-12, std::pow(cal.rms_residual_m / noise_sigma_m, 2));
  for (int s = 0; s < 3; ++s) {
    SensorCalibration& sc = cal.sensors[s];
    sc.rotation_rad = Eigen::Vector3d(c[s][0], c[s][1], 0.0);
    sc.offset_m = Eigen::Vector3d(c[s][2], c[s][3], c[s][4]);
    if (have_cov) {
      Eigen::Matrix<double, 5, 5, Eigen::RowMajor> C;
      cov.GetCovarianceBlock(c[s].data(), c[s].data(), C.data());
      const Eigen::Matrix<double, 5, 1> sig = (C.diagonal() * scale).cwiseSqrt();
      sc.rotation_sigma_rad = Eigen::Vector3d(sig[0], sig[1], 0.0);
      sc.offset_sigma_m = sig.tail<3>();
    }
  }
}

}  // namespace

CalibrationResult HeadCalibrator::Calibrate(const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams) const {
  CalibrationResult res;
  double p[3] = {T0.p.x(), T0.p.y(), T0.p.z()};
  double yaw[1] = {0.0};
  SensorUnknowns c{};
  const double max_inc = params_.max_incidence_rad;
  BeamPlanes planes = TracePlanes(caster_, model_, max_inc, T0, beams, p, yaw, c);
  std::unique_ptr<ceres::Problem> problem;
  bool settled = false;
  for (int it = 0; it < params_.max_plane_iterations && !settled; ++it) {
    res.plane_iterations = it + 1;
    int used = 0;
    problem = BuildProblem(params_, T0, beams, planes, p, yaw, c, used);
    if (used < params_.min_beams) {
      res.message = "too few usable beams for a calibration: " + std::to_string(used) + " (need " +
                    std::to_string(params_.min_beams) + ")";
      return res;
    }
    const ceres::Solver::Summary summary = detail::SolveSmallDense(*problem, params_.max_solver_iterations);
    if (!summary.IsSolutionUsable()) {
      res.message = "calibration solve failed: " + summary.message;
      return res;
    }
    BeamPlanes again = TracePlanes(caster_, model_, max_inc, T0, beams, p, yaw, c);
    settled = SamePlanes(planes, again);
    planes = again;
    res.calibration.beams_used = used;
  }
  res.calibration.rms_residual_m = RmsResidual(params_, T0, beams, planes, p, yaw, c);
  FillSensors(*problem, c, params_.noise_sigma_m, res.calibration);
  res.T_building_base.R = common::RotZ(yaw[0]) * T0.R;
  res.T_building_base.p = Eigen::Vector3d(p[0], p[1], p[2]);
  res.ok = settled;
  std::ostringstream note;
  note << res.calibration.beams_used << " beams, rms " << res.calibration.rms_residual_m * 1000 << " mm"
       << (settled ? "" : ", plane assignment did not settle");
  res.calibration.note = note.str();
  res.message = note.str();
  return res;
}

}  // namespace waco::fine_localization
