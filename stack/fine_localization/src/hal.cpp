#include "waco/fine_localization/hal.hpp"

#include "solve.hpp"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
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
  common::RequirePositive(wall_tolerance_m, "wall_tolerance_m");
  common::RequirePositive(slab_tolerance_m, "slab_tolerance_m");
  common::RequirePositive(prior_min_sigma_m, "prior_min_sigma_m");
  common::RequirePositive(prior_gate_chi2, "prior_gate_chi2");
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

// The same beam against its plane moved by `offset` along the normal: the
// plane's as-built deviation, a parameter of its own.
struct BeamOffsetCost {
  BeamCost beam;
  double inv_dn;   // 1 / (d . n)
  template <class T>
  bool operator()(const T* p, const T* offset, T* r) const {
    beam(p, r);
    r[0] -= offset[0] * T(inv_dn);
    return true;
  }
};

// Whitening of a covariance with its eigenvalues floored at min_sigma^2:
// W^T W = (floored covariance)^-1.
Eigen::Matrix3d FlooredWhitening(const Eigen::Matrix3d& covariance, double min_sigma) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (covariance + covariance.transpose()));
  Eigen::Vector3d inv_sigma;
  for (int k = 0; k < 3; ++k) inv_sigma[k] = 1.0 / std::sqrt(std::max(eig.eigenvalues()[k], min_sigma * min_sigma));
  return inv_sigma.asDiagonal() * eig.eigenvectors().transpose();
}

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

HalResult HighAccuracyLocalizer::Localize(const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams,
                                          const std::optional<PositionPrior>& prior) const {
  HalResult alone = Solve(T0, beams, std::nullopt);
  if (!prior || alone.status != HalStatus::kConverged) return alone;
  if (!prior->p_building_base.allFinite() || !prior->covariance.allFinite())
    throw std::invalid_argument("HAL prior: non-finite position or covariance");
  // Is the prior consistent with the beams, given how far the surfaces may be
  // off? Each surface moves the beams-only solution along its normal by its
  // offset (exactly so for square-on beams and orthogonal surfaces).
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (const auto& sf : alone.surfaces) S += sf.tolerance_m * sf.tolerance_m * sf.normal * sf.normal.transpose();
  const Eigen::Matrix3d W = FlooredWhitening(prior->covariance, params_.prior_min_sigma_m);
  S += (W.transpose() * W).inverse() + alone.covariance;
  const Eigen::Vector3d d = alone.T_building_base.p - prior->p_building_base;
  const double chi2 = d.dot(S.ldlt().solve(d));
  if (!(chi2 <= params_.prior_gate_chi2)) {
    std::ostringstream m;
    m << "prior rejected: " << 1000 * d.norm() << " mm from the beams' solution (chi2 " << chi2 << " > "
      << params_.prior_gate_chi2 << "); the beams alone";
    alone.message = m.str();
    alone.prior_rejected = true;
    return alone;
  }
  HalResult fused = Solve(alone.T_building_base, beams, prior);
  fused.correction_m = fused.T_building_base.p - T0.p;
  if (fused.status != HalStatus::kConverged) {
    alone.message = std::string("the solve with the prior ended ") + ToString(fused.status) + " (" + fused.message +
                    "); the beams alone";
    return alone;
  }
  return fused;
}

HalResult HighAccuracyLocalizer::Solve(const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams,
                                       const std::optional<PositionPrior>& prior) const {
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
  // With a prior, every beam residual is in units of the beam noise, so the
  // priors are scaled by it: cost = 1/2 sum (e / sigma_b)^2 times sigma_b^2.
  const double sb = params_.noise_sigma_m;
  Eigen::Matrix3d W_prior = Eigen::Matrix3d::Zero();
  if (prior) {
    W_prior = sb * FlooredWhitening(prior->covariance, params_.prior_min_sigma_m);
  }
  // Distinct surfaces of a plane assignment, and each beam's surface.
  std::vector<Plane> surfaces;
  std::vector<int> surface_of(n, -1);
  std::vector<double> offsets;
  auto group = [&]() {
    surfaces.clear();
    std::fill(surface_of.begin(), surface_of.end(), -1);
    for (std::size_t i = 0; i < n; ++i) {
      if (!planes[i]) continue;
      std::size_t k = 0;
      while (k < surfaces.size() && !surfaces[k].SameAs(*planes[i])) ++k;
      if (k == surfaces.size()) surfaces.push_back(*planes[i]);
      surface_of[i] = static_cast<int>(k);
    }
    offsets.assign(surfaces.size(), 0.0);
  };
  auto tolerance = [&](const Plane& pl) {
    // A slab faces up or down; anything steeper counts as a wall.
    return std::abs(pl.normal.z()) > std::sqrt(0.5) ? params_.slab_tolerance_m : params_.wall_tolerance_m;
  };
  bool settled = false;
  for (int it = 0; it < params_.max_plane_iterations && !settled; ++it) {
    res.plane_iterations = it + 1;
    group();
    int used = 0;
    ceres::Problem problem;
    for (std::size_t i = 0; i < n; ++i) {
      if (!planes[i]) continue;
      ++used;
      const BeamCost beam{R, beams[i].T_base_lds, *beams[i].range_m, planes[i]->point, planes[i]->normal};
      if (prior) {
        const double dn = (R * beams[i].T_base_lds.R.col(2)).dot(planes[i]->normal);
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<BeamOffsetCost, 1, 3, 1>(new BeamOffsetCost{beam, 1.0 / dn}),
            new ceres::CauchyLoss(params_.cauchy_scale_m), p, &offsets[surface_of[i]]);
      } else {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BeamCost, 1, 3>(new BeamCost(beam)),
                                 new ceres::CauchyLoss(params_.cauchy_scale_m), p);
      }
    }
    if (used < params_.min_beams) {
      res.status = HalStatus::kTooFewBeams;
      std::ostringstream m;
      m << used << " usable beams of " << n << " (need " << params_.min_beams << ")";
      res.message = m.str();
      return res;
    }
    if (prior) {
      problem.AddResidualBlock(new ceres::NormalPrior(W_prior, prior->p_building_base), nullptr, p);
      for (std::size_t k = 0; k < surfaces.size(); ++k) {
        ceres::Matrix A(1, 1);
        A(0, 0) = sb / tolerance(surfaces[k]);
        problem.AddResidualBlock(new ceres::NormalPrior(A, ceres::Vector::Zero(1)), nullptr, &offsets[k]);
      }
    }
    const ceres::Solver::Summary summary = detail::SolveSmallDense(problem, params_.max_solver_iterations);
    std::vector<std::optional<Plane>> again(n);
    trace(again);
    settled = true;
    for (std::size_t i = 0; i < n; ++i) {
      const bool a = planes[i].has_value(), b = again[i].has_value();
      if (a != b || (a && !planes[i]->SameAs(*again[i]))) settled = false;
    }
    if (!settled) planes = again;   // else keep the assignment the offsets belong to
  }
  // Final residuals, weights, information.
  if (!settled) group();   // the last re-trace changed the assignment: offsets of the old one do not apply
  const Eigen::Vector3d pos(p[0], p[1], p[2]);
  const int m_off = prior ? static_cast<int>(surfaces.size()) : 0;
  // H: geometry of the beams alone (for the refusal test); Hw: the weighted
  // information of the solution, position first, then the surface offsets.
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::MatrixXd Hw = Eigen::MatrixXd::Zero(3 + m_off, 3 + m_off);
  const double c2 = params_.cauchy_scale_m * params_.cauchy_scale_m;
  res.beams.resize(n);
  res.surfaces.resize(surfaces.size());
  for (std::size_t k = 0; k < surfaces.size(); ++k) {
    res.surfaces[k].component = model_.components()[surfaces[k].component].name;
    res.surfaces[k].normal = surfaces[k].normal;
    res.surfaces[k].tolerance_m = tolerance(surfaces[k]);
    res.surfaces[k].offset_m = prior ? offsets[k] : 0.0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    BeamResult& b = res.beams[i];
    b.sensor = beams[i].sensor;
    b.pose_index = beams[i].pose_index;
    if (!planes[i]) continue;
    b.used = true;
    b.component = model_.components()[planes[i]->component].name;
    b.plane_normal = planes[i]->normal;
    // d residual / d p = n^T / (d . n); d residual / d offset = -1 / (d . n).
    const Eigen::Vector3d d = R * beams[i].T_base_lds.R.col(2);
    const double dn = d.dot(planes[i]->normal);
    const int k = surface_of[i];
    ++res.surfaces[k].beams;
    b.residual_m = Residual(p, R, beams[i].T_base_lds, *beams[i].range_m, planes[i]->point, planes[i]->normal) -
                   res.surfaces[k].offset_m / dn;
    b.weight = 1.0 / (1.0 + b.residual_m * b.residual_m / c2);
    b.outlier = std::abs(b.residual_m) > params_.outlier_threshold_m;
    const Eigen::Vector3d J = planes[i]->normal / dn;
    const double unit = J.norm();   // >= 1; a square-on beam counts as one
    H += (J / unit) * (J / unit).transpose() * (b.outlier ? 0.0 : 1.0);
    Eigen::VectorXd Jf = Eigen::VectorXd::Zero(3 + m_off);
    Jf.head<3>() = J;
    if (prior) Jf[3 + k] = -1.0 / dn;
    Hw += b.weight * Jf * Jf.transpose();
  }
  if (prior) {
    res.used_prior = true;
    Hw.topLeftCorner<3, 3>() += W_prior.transpose() * W_prior;
    for (int k = 0; k < m_off; ++k) Hw(3 + k, 3 + k) += std::pow(sb / res.surfaces[k].tolerance_m, 2);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(H);
  res.min_information = eig.eigenvalues()[0];
  res.weakest_direction = eig.eigenvectors().col(0);
  res.T_building_base.p = pos;
  res.correction_m = pos - T0.p;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(Hw);
  res.covariance = lu.isInvertible() && Hw.topLeftCorner<3, 3>().determinant() > 1e-12
                       ? Eigen::Matrix3d(sb * sb * lu.inverse().topLeftCorner<3, 3>())
                       : Eigen::Matrix3d::Identity();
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
