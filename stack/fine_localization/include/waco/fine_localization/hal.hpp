#pragma once
// High-accuracy localization with the laser distance sensors (the paper's HAL,
// Sec. III-B, Algorithm 1). The base stands still; the sensor head is moved
// through several poses (6 by default) and at each the three sensors measure.
// From the current estimate of the base pose every beam is ray-traced into the
// as-planned building mesh (Embree) to find the plane it hits (support point t_p,
// normal r_p); the residual of a beam is its measured range minus the distance
// along the beam to that plane:
//
//   e = z - ((t_p - o) . r_p) / (d . r_p),   o, d: beam origin and direction
//
// A Cauchy loss down-weights beams that hit what the model lacks (clutter, pipes,
// glass, deviations). Ceres optimizes the base *position* only, the orientation
// staying at the LiDAR estimate, as the paper found best; the planes are
// re-traced until their assignment stops changing. When the beams do not
// constrain all three axes (no lateral reference in reach, say) it refuses with a
// status instead of returning a guess.
//
// With a prior (the state estimator's position and covariance), HAL no longer
// takes the model's surfaces as exact. Each surface the beams reference gets an
// unknown offset along its normal, its as-built deviation, with a zero-mean
// prior of the surface's tolerance (walls `wall_tolerance_m`, slabs - floors,
// ceilings - the looser `slab_tolerance_m`). The beams then fix the base *plus*
// the surface offsets, and the prior splits that sum: a surface built off the
// model moves HAL's base estimate by only part of its deviation, weighted by how
// much the estimator is trusted versus the surface (docs/hal.md). Without a
// prior the offsets are unobservable and the result is the plain
// Algorithm 1. It is solved first; the prior is fused only if it agrees with
// that solution within the tolerances (a chi^2 gate): an estimator that is off
// by more than they explain is ignored, not averaged in.
//
// Frames: building (the mesh), base (the robot), sensor frames lds_i with the
// beam along +z. The relative sensor poses come from the joint encoders and the
// URDF, via the caller.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/geometry.hpp"
#include "waco/common/ray_caster.hpp"

namespace waco::fine_localization {

// One beam: where the sensor was relative to the base when it measured, and what
// it read (nullopt: no return).
struct LaserMeasurement {
  common::Rigidd T_base_lds;
  std::optional<double> range_m;
  int sensor = 0;
  int pose_index = 0;
};

struct HalParams {
  double cauchy_scale_m = 0.002;       // scale of the Cauchy loss (m): ~ sensor noise (+-1 mm) plus masonry roughness
  double noise_sigma_m = 0.0005;       // range noise (m), for the covariance
  int max_plane_iterations = 10;       // re-ray-trace rounds
  int min_beams = 6;                   // usable beams below this: kTooFewBeams
  double min_information = 1.5;        // weakest direction: at least ~1.5 beams facing it squarely
  double outlier_threshold_m = 0.01;   // |residual| beyond this: flagged as an outlier
  double max_correction_m = 0.2;       // more than this from the initial guess: diverged
  double max_incidence_rad = 1.2;      // beams meeting their plane more obliquely are not used
  int max_solver_iterations = 50;      // Ceres iterations per plane assignment
  // As-built tolerances (m, 1 sigma along the surface normal) used with a
  // prior: DIN 18202's flatness limits at 1 m read as 3 sigma (docs/hal.md).
  double wall_tolerance_m = 0.003;     // walls
  double slab_tolerance_m = 0.005;     // slabs: floors, ceilings
  // The estimator's covariance is floored at this sigma (m) before it is used
  // as a prior: like ICP's own, it ignores the model's errors and shrinks while
  // the base stands still.
  double prior_min_sigma_m = 0.003;
  // The prior is used only if it agrees with the beams-only solution within the
  // surfaces' tolerances and its own sigma: chi^2 (3 dof) at most this (99.7 %);
  // otherwise HAL keeps the beams alone, as the paper does.
  double prior_gate_chi2 = 14.16;
  template <class V>
  void VisitFields(V& v) {
    v("cauchy_scale_m", cauchy_scale_m);
    v("noise_sigma_m", noise_sigma_m);
    v("max_plane_iterations", max_plane_iterations);
    v("min_beams", min_beams);
    v("min_information", min_information);
    v("outlier_threshold_m", outlier_threshold_m);
    v("max_correction_m", max_correction_m);
    v("max_incidence_rad", max_incidence_rad);
    v("max_solver_iterations", max_solver_iterations);
    v("wall_tolerance_m", wall_tolerance_m);
    v("slab_tolerance_m", slab_tolerance_m);
    v("prior_min_sigma_m", prior_min_sigma_m);
    v("prior_gate_chi2", prior_gate_chi2);
  }
  void Validate() const;
};

enum class HalStatus { kConverged, kUnconstrained, kTooFewBeams, kNoConvergence, kDiverged };
const char* ToString(HalStatus s);

struct BeamResult {
  int sensor = 0, pose_index = 0;
  bool used = false;         // returned, traced to a plane, not too oblique
  bool outlier = false;      // used, but its residual exceeds the outlier threshold
  std::string component;     // the plane's component in the as-planned model
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();
  double residual_m = 0.0;   // at the solution
  double weight = 0.0;       // Cauchy weight at the solution (1 = full)
};

// Where the base was believed to be before HAL, and how well (the estimator's
// position and its 3x3 position covariance, m^2, building frame).
struct PositionPrior {
  Eigen::Vector3d p_building_base = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// A modelled surface the beams referenced, and how far the solution puts the
// as-built surface from it along its normal (positive: toward the sensor side
// the normal points to). Zero without a prior.
struct SurfaceOffset {
  std::string component;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double offset_m = 0.0;
  double tolerance_m = 0.0;   // the prior's sigma for this surface
  int beams = 0;
};

struct HalResult {
  HalStatus status = HalStatus::kTooFewBeams;
  common::Rigidd T_building_base;               // corrected (position only)
  Eigen::Vector3d correction_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();   // of the position (m^2)
  double min_information = 0.0;                 // weakest direction, in beams facing it squarely
  Eigen::Vector3d weakest_direction = Eigen::Vector3d::Zero();
  std::vector<BeamResult> beams;
  std::vector<SurfaceOffset> surfaces;          // the referenced surfaces (offsets only with a prior)
  bool used_prior = false;       // the result fuses the prior
  bool prior_rejected = false;   // a prior was given but disagreed with the beams (see HalParams)
  int plane_iterations = 0;
  std::string message;
};

class HighAccuracyLocalizer {
 public:
  HighAccuracyLocalizer(const common::BuildingModel& as_planned, const HalParams& params);
  // T_building_base_initial: the starting guess (its orientation is kept).
  // prior: see the header comment; nullopt gives the paper's Algorithm 1.
  HalResult Localize(const common::Rigidd& T_building_base_initial, const std::vector<LaserMeasurement>& beams,
                     const std::optional<PositionPrior>& prior = std::nullopt) const;
  // The residual of one beam for a base position (orientation R_building_base),
  // given the plane it hits; templated for the Jacobian tests.
  template <class T>
  static T Residual(const T* p_building_base, const Eigen::Matrix3d& R_building_base, const common::Rigidd& T_base_lds,
                    double range_m, const Eigen::Vector3d& plane_point, const Eigen::Vector3d& plane_normal) {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const V3 p(p_building_base[0], p_building_base[1], p_building_base[2]);
    const V3 o = p + (R_building_base * T_base_lds.p).cast<T>();
    const Eigen::Vector3d d = R_building_base * T_base_lds.R.col(2);
    return T(range_m) - (plane_point.cast<T>() - o).dot(plane_normal.cast<T>()) / T(d.dot(plane_normal));
  }
  const common::BuildingModel& model() const { return model_; }
  // Whether a beam from T_building_lds (beam along +z) is expected to be used:
  // it meets a modelled surface within max_range_m, at an incidence at least
  // margin_rad below max_incidence_rad (a grazing beam may not return at all).
  bool ExpectUsable(const common::Rigidd& T_building_lds, double max_range_m, double margin_rad) const;
  // The same for all three beams of the head at T_building_flange.
  bool ExpectHeadUsable(const common::Rigidd& T_building_flange, const std::array<common::Rigidd, 3>& T_flange_lds,
                        double max_range_m, double margin_rad) const;

 private:
  HalResult Solve(const common::Rigidd& T0, const std::vector<LaserMeasurement>& beams,
                  const std::optional<PositionPrior>& prior) const;
  const common::BuildingModel& model_;
  common::RayCaster caster_;
  HalParams params_;
};

}  // namespace waco::fine_localization
