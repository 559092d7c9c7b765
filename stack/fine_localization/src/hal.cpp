#include "waco/fine_localization/hal.hpp"

#include "solve.hpp"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "waco/common/config.hpp"

namespace waco::fine_localization {

void HalParams::Validate() const {
  common::RequirePositive(cauchy_scale_m, "cauchy_scale_m");
  common::RequirePositive(noise_sigma_m, "noise_sigma_m");
  if (max_plane_iterations < 1) throw std::invalid_argument("max_plane_iterations must be >= 1");
  if (max_solver_iterations < 1) throw std::invalid_argument("max_solver_iterations must be >= 1");
  if (min_beams < 3) throw std::invalid_argument("min_beams must be >= 3");
  common::RequirePositive(min_information, "min_information");
  common::RequirePositive(outlier_threshold_m, "outlier_threshold_m");
  common::RequirePositive(max_correction_m, "max_correction_m");
  common::RequireInRange(max_incidence_rad, 0.1, M_PI / 2, "max_incidence_rad");
}

const char* ToString(HalStatus s) {
  switch (s) {
    case HalStatus::kConverged: return "converged";
    case HalStatus::kUnconstrained: return "unconstrained";
    case HalStatus::kTooFewBeams: return "too_few_beams";
    case HalStatus::kNoConvergence: return "no_convergence";
    case HalStatus::kDiverged: return "diverged";
  }
  return "unknown";
}

namespace {

struct Plane {
  int triangle = -1;
  int component = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  // The same face, whichever of its triangles was hit.
  bool SameAs(const Plane& o) const {
    return component == o.component && normal.dot(o.normal) > 1.0 - 1e-9 &&
           std::abs(normal.dot(point - o.point)) < 1e-6;
  }
};

struct BeamCost {
  Eigen::Matrix3d R;
  common::Rigidd T_base_lds;
  double range;
  Eigen::Vector3d point, normal;
  template <class T>
  bool operator()(const T* p, T* r) const {
    r[0] = HighAccuracyLocalizer::Residual(p, R, T_base_lds, range, point, normal);
    return true;
  }
};

}  // namespace

HighAccuracyLocalizer::HighAccuracyLocalizer(const common::BuildingModel& model, const HalParams& params)
    : model_(model), caster_(model), params_(params) {
  params_.Validate();
}

bool HighAccuracyLocalizer::ExpectUsable(const common::Rigidd& T_building_lds, double max_range_m,
                                         double margin_rad) const {
  const Eigen::Vector3d d = T_building_lds.R.col(2);
  const auto hit = caster_.Cast(T_building_lds.p, d, 1e-3, max_range_m);
  return hit && std::abs(hit->normal.dot(d)) >= std::cos(std::max(0.0, params_.max_incidence_rad - margin_rad));
}

bool HighAccuracyLocalizer::ExpectHeadUsable(const common::Rigidd& T_building_flange,
                                             const std::array<common::Rigidd, 3>& T_flange_lds, double max_range_m,
                                             double margin_rad) const {
  return std::all_of(T_flange_lds.begin(), T_flange_lds.end(), [&](const common::Rigidd& T) {
    return ExpectUsable(T_building_flange * T, max_range_m, margin_rad);
  });
}

HalResult HighAccuracyLocalizer::Localize(const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams) const {
  HalResult res;
  res.T_building_base = T0;
  const Eigen::Matrix3d R = T0.R;
  double p[3] = {T0.p.x(), T0.p.y(), T0.p.z()};
  const std::size_t n = beams.size();
  std::vector<std::optional<Plane>> planes(n);
  auto trace = [&](std::vector<std::optional<Plane>>& out) {
    const Eigen::Vector3d pos(p[0], p[1], p[2]);
    for (std::size_t i = 0; i < n; ++i) {
      out[i].reset();
      if (!beams[i].range_m) continue;
      const Eigen::Vector3d o = pos + R * beams[i].T_base_lds.p;
      const Eigen::Vector3d d = R * beams[i].T_base_lds.R.col(2);
      const auto hit = caster_.Cast(o, d, 1e-3, 100.0);
      if (!hit) continue;
      if (std::abs(hit->normal.dot(d)) < std::cos(params_.max_incidence_rad)) continue;
      Plane pl;
      pl.triangle = hit->triangle;
      pl.component = model_.triangle_component()[hit->triangle];
      pl.normal = hit->normal;
      pl.point = model_.vertices()[model_.triangles()[hit->triangle][0]];
      out[i] = pl;
    }
  };
  trace(planes);
  bool settled = false;
  for (int it = 0; it < params_.max_plane_iterations && !settled; ++it) {
    res.plane_iterations = it + 1;
    int used = 0;
    ceres::Problem problem;
    for (std::size_t i = 0; i < n; ++i) {
      if (!planes[i]) continue;
      ++used;
      auto* cost = new ceres::AutoDiffCostFunction<BeamCost, 1, 3>(
          new BeamCost{R, beams[i].T_base_lds, *beams[i].range_m, planes[i]->point, planes[i]->normal});
      problem.AddResidualBlock(cost, new ceres::CauchyLoss(params_.cauchy_scale_m), p);
    }
    if (used < params_.min_beams) {
      res.status = HalStatus::kTooFewBeams;
      std::ostringstream m;
      m << used << " usable beams of " << n << " (need " << params_.min_beams << ")";
      res.message = m.str();
      return res;
    }
    const ceres::Solver::Summary summary = detail::SolveSmallDense(problem, params_.max_solver_iterations);
    std::vector<std::optional<Plane>> again(n);
    trace(again);
    settled = true;
    for (std::size_t i = 0; i < n; ++i) {
      const bool a = planes[i].has_value(), b = again[i].has_value();
      if (a != b || (a && !planes[i]->SameAs(*again[i]))) settled = false;
    }
    planes = again;
  }
  // Final residuals, weights, information.
  const Eigen::Vector3d pos(p[0], p[1], p[2]);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero(), Hw = Eigen::Matrix3d::Zero();
  const double c2 = params_.cauchy_scale_m * params_.cauchy_scale_m;
  res.beams.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    BeamResult& b = res.beams[i];
    b.sensor = beams[i].sensor;
    b.pose_index = beams[i].pose_index;
    if (!planes[i]) continue;
    b.used = true;
    b.component = model_.components()[planes[i]->component].name;
    b.plane_normal = planes[i]->normal;
    b.residual_m = Residual(p, R, beams[i].T_base_lds, *beams[i].range_m, planes[i]->point, planes[i]->normal);
    b.weight = 1.0 / (1.0 + b.residual_m * b.residual_m / c2);
    b.outlier = std::abs(b.residual_m) > params_.outlier_threshold_m;
    // d residual / d p = n^T / (d . n).
    const Eigen::Vector3d d = R * beams[i].T_base_lds.R.col(2);
    const Eigen::Vector3d J = planes[i]->normal / d.dot(planes[i]->normal);
    const double unit = J.norm();   // >= 1; a square-on beam counts as one
    H += (J / unit) * (J / unit).transpose() * (b.outlier ? 0.0 : 1.0);
    Hw += b.weight * J * J.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
  res.min_information = eig.eigenvalues()[0];
  res.weakest_direction = eig.eigenvectors().col(0);
  res.T_building_base.p = pos;
  res.correction_m = pos - T0.p;
  const double s2 = params_.noise_sigma_m * params_.noise_sigma_m;
  res.covariance = Hw.determinant() > 1e-12 ? Eigen::Matrix3d(s2 * Hw.inverse()) : Eigen::Matrix3d::Identity();
  if (res.min_information < params_.min_information) {
    res.status = HalStatus::kUnconstrained;
    std::ostringstream m;
    m << "the beams constrain direction (" << res.weakest_direction.transpose() << ") with only "
      << res.min_information << " beams' worth (need " << params_.min_information << ")";
    res.message = m.str();
    res.T_building_base = T0;   // no guess: the caller keeps its estimate
    res.correction_m.setZero();
  } else if (res.correction_m.norm() > params_.max_correction_m) {
    res.status = HalStatus::kDiverged;
    res.message = "correction larger than max_correction_m";
    res.T_building_base = T0;
  } else if (!settled) {
    res.status = HalStatus::kNoConvergence;
    res.message = "the plane assignment kept changing";
  } else {
    res.status = HalStatus::kConverged;
  }
  return res;
}

}  // namespace waco::fine_localization
