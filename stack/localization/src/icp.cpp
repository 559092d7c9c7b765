#include "waco/localization/icp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "waco/localization/deskew.hpp"

namespace waco::localization {

using common::ConfigContext;

void FilterStage::Validate() const {
  switch (type) {
    case FilterType::kRange:
      common::RequireNonNegative(min_m, "min_m");
      if (!(max_m > min_m)) throw std::invalid_argument("max_m must exceed min_m");
      break;
    case FilterType::kVoxel:
      common::RequireInRange(size_m, 0.01, 5.0, "size_m");
      break;
    case FilterType::kBox:
      if (!(box_max_m.array() > box_min_m.array()).all()) throw std::invalid_argument("box_max_m must exceed box_min_m");
      break;
  }
}
void MatcherParams::Validate() const {
  common::RequirePositive(max_search_distance_m, "max_search_distance_m");
  common::RequireNonNegative(reuse_radius_m, "reuse_radius_m");
}
void OutlierRejectionParams::Validate() const {
  common::RequirePositive(initial_max_distance_m, "initial_max_distance_m");
  common::RequirePositive(final_max_distance_m, "final_max_distance_m");
  common::RequireInRange(shrink_per_iteration, 0.05, 1.0, "shrink_per_iteration");
}
void MinimizerParams::Validate() const {
  common::RequirePositive(robust_scale_m, "robust_scale_m");
}
void ConvergenceParams::Validate() const {
  if (max_iterations < 1 || max_iterations > 1000) throw std::invalid_argument("max_iterations must be in 1..1000");
  common::RequirePositive(translation_tolerance_m, "translation_tolerance_m");
  common::RequirePositive(rotation_tolerance_rad, "rotation_tolerance_rad");
}
void FailureParams::Validate() const {
  if (min_points < 6 || min_inliers < 6) throw std::invalid_argument("min_points and min_inliers must be at least 6");
  common::RequireInRange(min_inlier_fraction, 0.0, 1.0, "min_inlier_fraction");
  common::RequirePositive(max_rms_residual_m, "max_rms_residual_m");
  common::RequirePositive(max_correction_m, "max_correction_m");
  common::RequirePositive(max_correction_rad, "max_correction_rad");
  common::RequireNonNegative(min_translation_constraint, "min_translation_constraint");
}

std::vector<FilterStage> IcpParams::DefaultFilters() {
  FilterStage range;
  range.type = FilterType::kRange;
  range.min_m = 1.0;
  range.max_m = 40.0;
  FilterStage voxel;
  voxel.type = FilterType::kVoxel;
  voxel.size_m = 0.2;
  return {range, voxel};
}

void IcpParams::Validate() const {
  for (const auto& f : filters) f.Validate();
  matcher.Validate();
  outlier_rejection.Validate();
  minimizer.Validate();
  convergence.Validate();
  failure.Validate();
}

IcpParams LoadIcpParams(const YAML::Node& node, const ConfigContext& ctx) {
  IcpParams p;
  common::FieldReader top(node, ctx);
  const YAML::Node filters = node["filters"];
  // `filters` is read by hand: each stage admits only its own type's keys.
  top.Known("filters");
  top("matcher", p.matcher);
  top("outlier_rejection", p.outlier_rejection);
  top("minimizer", p.minimizer);
  top("convergence", p.convergence);
  top("failure", p.failure);
  if (filters) {
    if (!filters.IsSequence()) common::ThrowConfigError(ctx.Child("filters"), filters, "expected a list of stages");
    p.filters.clear();
    for (std::size_t i = 0; i < filters.size(); ++i) {
      const ConfigContext c = ctx.Child("filters").Index(i);
      FilterStage f;
      common::FieldReader r(filters[i], c);
      r("type", f.type);
      if (f.type == FilterType::kRange) {
        r("min_m", f.min_m);
        r("max_m", f.max_m);
      } else if (f.type == FilterType::kVoxel) {
        r("size_m", f.size_m);
      } else {
        r("box_min_m", f.box_min_m);
        r("box_max_m", f.box_max_m);
      }
      r.RejectUnknownKeys();
      common::ValidateAt(f, filters[i], c);
      p.filters.push_back(f);
    }
  }
  top.RejectUnknownKeys();
  common::ValidateAt(p, node, ctx);
  return p;
}

const char* ToString(IcpStatus s) {
  switch (s) {
    case IcpStatus::kConverged: return "converged";
    case IcpStatus::kMaxIterations: return "max_iterations";
    case IcpStatus::kTooFewPoints: return "too_few_points";
    case IcpStatus::kTooFewInliers: return "too_few_inliers";
    case IcpStatus::kDegenerate: return "degenerate";
    case IcpStatus::kDiverged: return "diverged";
  }
  return "unknown";
}

Icp::Icp(const ModelMap& map, const IcpParams& params) : map_(map), params_(params) { params_.Validate(); }

namespace {

// Open-addressing map from voxel key to slot (linear probing, power-of-two
// capacity at least twice the points): the voxel stage's std::unordered_map
// cost a sixth of the ICP job.
class VoxelSlots {
 public:
  explicit VoxelSlots(std::size_t n) {
    std::size_t cap = 16;
    int bits = 4;
    while (cap < 2 * n) {
      cap *= 2;
      ++bits;
    }
    mask_ = cap - 1;
    shift_ = 64 - bits;
    keys_.assign(cap, kEmpty);
    slots_.resize(cap);
  }
  // The slot of `key`, or `next` (then recorded) if the key is new.
  std::uint32_t Find(std::uint64_t key, std::uint32_t next, bool* inserted) {
    // Fibonacci hashing: the product's top bits depend on all of the key's.
    std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
    while (true) {
      if (keys_[h] == key) {
        *inserted = false;
        return slots_[h];
      }
      if (keys_[h] == kEmpty) {
        keys_[h] = key;
        slots_[h] = next;
        *inserted = true;
        return next;
      }
      h = (h + 1) & mask_;
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;   // keys use 63 bits
  std::size_t mask_ = 0;
  int shift_ = 60;
  std::vector<std::uint64_t> keys_;
  std::vector<std::uint32_t> slots_;
};

// Keeps the points whose range lies in [min_m, max_m].
void ApplyRangeStage(const FilterStage& f, const std::vector<hal::LidarPoint>& pts, std::vector<hal::LidarPoint>& out) {
  const float lo2 = static_cast<float>(f.min_m * f.min_m), hi2 = static_cast<float>(f.max_m * f.max_m);
  for (const auto& p : pts) {
    const float r2 = p.x_m * p.x_m + p.y_m * p.y_m + p.z_m * p.z_m;
    if (r2 >= lo2 && r2 <= hi2) out.push_back(p);
  }
}

// Drops the points inside the box [box_min_m, box_max_m].
void ApplyBoxStage(const FilterStage& f, const std::vector<hal::LidarPoint>& pts, std::vector<hal::LidarPoint>& out) {
  const Eigen::Vector3f lo = f.box_min_m.cast<float>(), hi = f.box_max_m.cast<float>();
  for (const auto& p : pts) {
    const bool inside = p.x_m >= lo.x() && p.y_m >= lo.y() && p.z_m >= lo.z() && p.x_m <= hi.x() &&
                        p.y_m <= hi.y() && p.z_m <= hi.z();
    if (!inside) out.push_back(p);
  }
}

// Voxel grid: the centroid of each occupied voxel, in order of first
// occurrence, at the mean firing time of its points. Points of one voxel
// are fired within a millisecond of each other except at the sweep's seam.
void ApplyVoxelStage(const FilterStage& f, const std::vector<hal::LidarPoint>& pts, std::vector<hal::LidarPoint>& out) {
  const float inv = static_cast<float>(1.0 / f.size_m);
  VoxelSlots slots(pts.size());
  struct Acc {
    float x = 0.f, y = 0.f, z = 0.f, intensity = 0.f, t = 0.f, n = 0.f;
    std::uint8_t ring = 0;
  };
  std::vector<Acc> acc;
  auto cell = [inv](float v) {   // floor(v * inv) without a libm call
    const float u = v * inv;
    auto i = static_cast<std::int64_t>(u);
    if (u < static_cast<float>(i)) --i;
    return i + (1 << 20);
  };
  // A beam's consecutive returns mostly fall in the voxel of its previous
  // one: remembering that per ring skips most hash-table probes.
  std::array<std::uint64_t, 256> ring_key;
  std::array<std::uint32_t, 256> ring_slot{};
  ring_key.fill(~0ull);
  for (const auto& p : pts) {
    const std::int64_t ix = cell(p.x_m), iy = cell(p.y_m), iz = cell(p.z_m);
    const std::uint64_t key = (static_cast<std::uint64_t>(ix) << 42) | (static_cast<std::uint64_t>(iy) << 21) |
                              static_cast<std::uint64_t>(iz);
    bool inserted = false;
    std::uint32_t slot = ring_slot[p.ring];
    if (ring_key[p.ring] != key) {
      slot = slots.Find(key, static_cast<std::uint32_t>(acc.size()), &inserted);
      ring_key[p.ring] = key;
      ring_slot[p.ring] = slot;
    }
    if (inserted) {
      acc.emplace_back();
      acc.back().ring = p.ring;
    }
    Acc& a = acc[slot];
    a.x += p.x_m;
    a.y += p.y_m;
    a.z += p.z_m;
    a.intensity += p.intensity;
    a.t += p.t_offset_s;
    a.n += 1.f;
  }
  for (const Acc& a : acc) {
    hal::LidarPoint c;
    c.x_m = a.x / a.n;
    c.y_m = a.y / a.n;
    c.z_m = a.z / a.n;
    c.intensity = a.intensity / a.n;
    c.t_offset_s = a.t / a.n;
    c.ring = a.ring;
    out.push_back(c);
  }
}

}  // namespace

hal::LidarScan Icp::FilterScan(const hal::LidarScan& scan) const {
  hal::LidarScan out_scan;
  out_scan.t_start_s = scan.t_start_s;
  out_scan.t_end_s = scan.t_end_s;
  out_scan.sequence = scan.sequence;
  std::vector<hal::LidarPoint> pts = scan.points;
  for (const FilterStage& f : params_.filters) {
    std::vector<hal::LidarPoint> out;
    out.reserve(pts.size());
    if (f.type == FilterType::kRange) {
      ApplyRangeStage(f, pts, out);
    } else if (f.type == FilterType::kBox) {
      ApplyBoxStage(f, pts, out);
    } else {
      ApplyVoxelStage(f, pts, out);
    }
    pts.swap(out);
  }
  out_scan.points = std::move(pts);
  return out_scan;
}

std::vector<Eigen::Vector3f> Icp::Filter(const std::vector<Eigen::Vector3f>& in) const {
  hal::LidarScan scan;
  scan.points.resize(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    scan.points[i].x_m = in[i].x();
    scan.points[i].y_m = in[i].y();
    scan.points[i].z_m = in[i].z();
  }
  return RawPoints(FilterScan(scan));
}

IcpResult Icp::Align(const std::vector<Eigen::Vector3f>& pts, const common::Rigidd& T_guess,
                     double guess_sigma_m) const {
  IcpResult res;
  res.T_building_lidar = T_guess;
  res.points = static_cast<int>(pts.size());
  const FailureParams& fail = params_.failure;
  if (res.points < fail.min_points) {
    res.status = IcpStatus::kTooFewPoints;
    return res;
  }
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  common::Rigidd T = T_guess;
  const auto& orj = params_.outlier_rejection;
  double gate = orj.initial_max_distance_m;
  if (guess_sigma_m >= 0.0)
    gate = std::clamp(orj.final_max_distance_m + 3.0 * guess_sigma_m, orj.final_max_distance_m, orj.initial_max_distance_m);
  struct Match {
    Eigen::Vector3f queried_at;
    std::uint32_t index = 0;
    float dist2 = -1.f;   // < 0: never queried
  };
  std::vector<Match> matches(pts.size());
  const float reuse2 = static_cast<float>(params_.matcher.reuse_radius_m * params_.matcher.reuse_radius_m);
  const double search2 = params_.matcher.max_search_distance_m * params_.matcher.max_search_distance_m;
  const double k = params_.minimizer.robust_scale_m;
  const bool huber = params_.minimizer.robust_loss == RobustLoss::kHuber,
             cauchy = params_.minimizer.robust_loss == RobustLoss::kCauchy;
  Mat6 H = Mat6::Zero();
  double sum_w_r2 = 0.0;
  bool converged = false;
  int it = 0;
  for (; it < params_.convergence.max_iterations; ++it) {
    H.setZero();
    Vec6 g = Vec6::Zero();
    sum_w_r2 = 0.0;
    int inliers = 0;
    const Eigen::Matrix3f Rf = T.R.cast<float>();
    const Eigen::Vector3f tf = T.p.cast<float>();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector3f q = Rf * pts[i] + tf;
      Match& m = matches[i];
      if (m.dist2 < 0.f || (q - m.queried_at).squaredNorm() > reuse2) {
        if (!map_.Nearest(q, m.index, m.dist2)) continue;
        m.queried_at = q;
        ++res.nearest_neighbour_queries;
      }
      const std::uint32_t idx = m.index;
      const float d2 = (q - map_.points()[idx]).squaredNorm();
      if (d2 > search2) continue;
      const ModelMap::Plane plane = map_.BestPlane(idx, q);   // near a junction: the surface q lies on
      const Eigen::Vector3d n = plane.normal.cast<double>();
      const Eigen::Vector3d qd = q.cast<double>();
      const double r = n.dot(qd - plane.point.cast<double>());
      if (std::abs(r) > gate || d2 > gate * gate * 4.0) continue;
      double w = 1.0;
      if (huber) w = std::abs(r) <= k ? 1.0 : k / std::abs(r);
      else if (cauchy) w = 1.0 / (1.0 + (r / k) * (r / k));
      Vec6 J;
      J.head<3>() = qd.cross(n);   // d r / d theta (left perturbation about the building origin)
      J.tail<3>() = n;
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * J * r;
      sum_w_r2 += w * r * r;
      ++inliers;
    }
    res.inliers = inliers;
    if (inliers < fail.min_inliers) {
      res.status = IcpStatus::kTooFewInliers;
      res.iterations = it + 1;
      return res;
    }
    const Vec6 delta = -H.ldlt().solve(g);
    const Eigen::Vector3d dth = delta.head<3>(), dt = delta.tail<3>();
    common::Rigidd D;
    D.R = common::ExpSO3<double>(dth);
    D.p = dt;
    T = D * T;
    gate = std::max(orj.final_max_distance_m, gate * orj.shrink_per_iteration);
    const bool gate_final = gate <= orj.final_max_distance_m + 1e-12;
    if (gate_final && dt.norm() < params_.convergence.translation_tolerance_m &&
        dth.norm() < params_.convergence.rotation_tolerance_rad) {
      converged = true;
      ++it;
      break;
    }
  }
  res.iterations = it;
  res.T_building_lidar = T;
  const double dof = std::max(1, res.inliers - 6);
  const double sigma2 = sum_w_r2 / dof;
  res.rms_residual_m = std::sqrt(sigma2);
  // Degeneracy: the translation block after eliminating rotation.
  const Eigen::Matrix3d Htt = H.bottomRightCorner<3, 3>() -
                              H.bottomLeftCorner<3, 3>() * H.topLeftCorner<3, 3>().ldlt().solve(H.topRightCorner<3, 3>());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Htt);
  res.min_translation_constraint = eig.eigenvalues().minCoeff() / std::max(1, res.inliers);
  res.covariance = sigma2 * H.inverse();
  // Correction of the sensor's own pose (not about the building origin).
  if ((T.p - T_guess.p).norm() > fail.max_correction_m ||
      Eigen::AngleAxisd(T.R * T_guess.R.transpose()).angle() > fail.max_correction_rad)
    res.status = IcpStatus::kDiverged;
  else if (res.inliers < fail.min_inlier_fraction * res.points || res.rms_residual_m > fail.max_rms_residual_m)
    res.status = IcpStatus::kTooFewInliers;
  else if (res.min_translation_constraint < fail.min_translation_constraint)
    res.status = IcpStatus::kDegenerate;
  else
    res.status = converged ? IcpStatus::kConverged : IcpStatus::kMaxIterations;
  return res;
}

}  // namespace waco::localization
