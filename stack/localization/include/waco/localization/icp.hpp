#pragma once
// Point-to-plane ICP of a LiDAR sweep against the building model's point cloud
// (paper Sec. III-A.1), configured as a pipeline of stages like libpointmatcher:
//
//   filters            ordered list: range, box (self mask), voxel
//   matcher            nearest map point (k-d tree) within a search radius; near
//                      a junction the plane of the surface the point fits best
//   outlier_rejection  distance gate that shrinks over the iterations, so clutter,
//                      pipes and people that the model lacks do not pull
//   minimizer          Gauss-Newton on SE(3) with a Huber or Cauchy weight
//   convergence        increment thresholds and an iteration cap
//   failure            too few points or inliers, degenerate geometry (a corridor
//                      leaves one translation unconstrained), divergence from the
//                      initial guess: reported as a status, never as a pose
//
// Frames: points in the lidar frame; poses T_building_lidar. The covariance is
// sigma^2 H^-1 of the final Gauss-Newton Hessian, over [d_theta, d_t] of a left
// perturbation in the building frame (rad, m).

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"
#include "waco/hal_iface/types.hpp"
#include "waco/localization/model_map.hpp"

namespace waco::localization {

// A filter stage: keep points within a range (kRange), remove points inside a box
// (kBox, e.g. the robot itself), or replace them by voxel centroids (kVoxel).
enum class FilterType { kRange, kBox, kVoxel };
constexpr std::array<std::pair<FilterType, const char*>, 3> EnumValues(FilterType) {
  return {{{FilterType::kRange, "range"}, {FilterType::kBox, "box"}, {FilterType::kVoxel, "voxel"}}};
}

// The robust weight of a point-to-plane residual r at scale k: Huber (1 within
// k, k/|r| beyond), Cauchy (1 / (1 + (r/k)^2)) or none (1).
enum class RobustLoss { kHuber, kCauchy, kNone };
constexpr std::array<std::pair<RobustLoss, const char*>, 3> EnumValues(RobustLoss) {
  return {{{RobustLoss::kHuber, "huber"}, {RobustLoss::kCauchy, "cauchy"}, {RobustLoss::kNone, "none"}}};
}

struct FilterStage {
  FilterType type = FilterType::kRange;
  double min_m = 1.0, max_m = 40.0;                   // range: kept within [min_m, max_m] of the sensor (m)
  double size_m = 0.2;                                // voxel: cell edge (m)
  Eigen::Vector3d box_min_m = Eigen::Vector3d::Zero();  // box (lidar frame): points inside are removed
  Eigen::Vector3d box_max_m = Eigen::Vector3d::Zero();
  void Validate() const;
};

struct MatcherParams {
  double max_search_distance_m = 1.5;   // no match with a map point farther than this (m)
  // A point that moved less than this (m) since its last k-d tree query keeps its
  // match: on a plane any nearby sample gives the same point-to-plane residual,
  // and after the first iterations the pose moves by millimetres.
  double reuse_radius_m = 0.02;
  template <class V>
  void VisitFields(V& v) {
    v("max_search_distance_m", max_search_distance_m);
    v("reuse_radius_m", reuse_radius_m);
  }
  void Validate() const;
};

// Gate on |point-to-plane residual| (m): starts at initial_max_distance_m,
// times shrink_per_iteration after every iteration, down to final_max_distance_m.
struct OutlierRejectionParams {
  double initial_max_distance_m = 1.0;
  double final_max_distance_m = 0.2;
  double shrink_per_iteration = 0.7;
  template <class V>
  void VisitFields(V& v) {
    v("initial_max_distance_m", initial_max_distance_m);
    v("final_max_distance_m", final_max_distance_m);
    v("shrink_per_iteration", shrink_per_iteration);
  }
  void Validate() const;
};

struct MinimizerParams {
  RobustLoss robust_loss = RobustLoss::kHuber;
  double robust_scale_m = 0.05;   // k of the robust weight (m)
  template <class V>
  void VisitFields(V& v) {
    v("robust_loss", robust_loss);
    v("robust_scale_m", robust_scale_m);
  }
  void Validate() const;
};

struct ConvergenceParams {
  int max_iterations = 20;                  // Gauss-Newton iterations; then kMaxIterations
  // Converged once the gate is final and an increment is below both.
  double translation_tolerance_m = 1e-4;
  double rotation_tolerance_rad = 1e-5;
  template <class V>
  void VisitFields(V& v) {
    v("max_iterations", max_iterations);
    v("translation_tolerance_m", translation_tolerance_m);
    v("rotation_tolerance_rad", rotation_tolerance_rad);
  }
  void Validate() const;
};

// Checks that turn a result into a failure status (values: docs/localization.md).
struct FailureParams {
  int min_points = 200;                 // after filtering, else kTooFewPoints
  int min_inliers = 150;                // in every iteration, else kTooFewInliers
  // At the end, inliers below this fraction of the points or an rms residual
  // above max_rms_residual_m (m): kTooFewInliers (a wrong local minimum).
  double min_inlier_fraction = 0.5;
  double max_rms_residual_m = 0.04;
  double max_correction_m = 1.0;        // from the initial guess (m), else kDiverged
  double max_correction_rad = 0.25;     // (rad), else kDiverged
  // Degeneracy (kDegenerate): the weakest translation direction must be
  // constrained like at least this fraction of the inliers facing it squarely.
  double min_translation_constraint = 0.003;
  template <class V>
  void VisitFields(V& v) {
    v("min_points", min_points);
    v("min_inliers", min_inliers);
    v("min_inlier_fraction", min_inlier_fraction);
    v("max_rms_residual_m", max_rms_residual_m);
    v("max_correction_m", max_correction_m);
    v("max_correction_rad", max_correction_rad);
    v("min_translation_constraint", min_translation_constraint);
  }
  void Validate() const;
};

struct IcpParams {
  std::vector<FilterStage> filters = DefaultFilters();
  MatcherParams matcher;
  OutlierRejectionParams outlier_rejection;
  MinimizerParams minimizer;
  ConvergenceParams convergence;
  FailureParams failure;
  static std::vector<FilterStage> DefaultFilters();
  void Validate() const;
};

// Loads an `icp:` mapping: filters (list of {type, ...}), matcher,
// outlier_rejection, minimizer, convergence, failure. Unknown keys (also keys of
// another filter type) are errors.
IcpParams LoadIcpParams(const YAML::Node& node, const common::ConfigContext& ctx);

enum class IcpStatus { kConverged, kMaxIterations, kTooFewPoints, kTooFewInliers, kDegenerate, kDiverged };
const char* ToString(IcpStatus s);
inline bool Usable(IcpStatus s) { return s == IcpStatus::kConverged || s == IcpStatus::kMaxIterations; }

struct IcpResult {
  IcpStatus status = IcpStatus::kTooFewPoints;
  common::Rigidd T_building_lidar;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  int iterations = 0;
  int points = 0;       // after filtering
  int inliers = 0;
  int nearest_neighbour_queries = 0;
  double rms_residual_m = 0.0;
  double min_translation_constraint = 0.0;   // see FailureParams
};

class Icp {
 public:
  Icp(const ModelMap& map, const IcpParams& params);
  // Applies the filter stages to a raw sweep, before de-skewing: the range and
  // self-box stages belong to the sensor's own frame at each firing, and
  // de-skewing then moves the voxel centroids instead of every return. A voxel
  // centroid carries the mean firing time of its points (exact for motion at
  // constant velocity; the error at the sweep's seam: docs/localization.md).
  hal::LidarScan FilterScan(const hal::LidarScan& scan) const;
  // The same stages on points already in one lidar frame (no firing times).
  std::vector<Eigen::Vector3f> Filter(const std::vector<Eigen::Vector3f>& points_lidar) const;
  // Aligns already-filtered points, starting from T_guess. When the guess is
  // known to be good to `guess_sigma_m` (the estimator's prediction), the
  // outlier gate starts at 3 sigma above its final value instead of its
  // configured initial value, which saves iterations.
  IcpResult Align(const std::vector<Eigen::Vector3f>& filtered_lidar, const common::Rigidd& T_guess,
                  double guess_sigma_m = -1.0) const;
  const IcpParams& params() const { return params_; }

 private:
  const ModelMap& map_;
  IcpParams params_;
};

}  // namespace waco::localization
