#include "waco/localization/deskew.hpp"

#include <algorithm>

namespace waco::localization {

std::vector<Eigen::Vector3f> RawPoints(const hal::LidarScan& scan) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(scan.points.size());
  for (const auto& p : scan.points) out.emplace_back(p.x_m, p.y_m, p.z_m);
  return out;
}

std::vector<Eigen::Vector3f> Deskew(const hal::LidarScan& scan, double t_ref, const LidarTrajectory& T_fixed_lidar,
                                    int knots) {
  knots = std::max(2, knots);
  const double t0 = scan.t_start_s, t1 = std::max(scan.t_end_s, scan.t_start_s + 1e-6);
  const common::Rigidd T_ref_inv = T_fixed_lidar(t_ref).Inverse();
  // Relative poses T_ref_lidar(t) at the knots.
  std::vector<Eigen::Quaterniond> q(static_cast<std::size_t>(knots));
  std::vector<Eigen::Vector3d> p(static_cast<std::size_t>(knots));
  for (int k = 0; k < knots; ++k) {
    const double t = t0 + (t1 - t0) * k / (knots - 1);
    const common::Rigidd T = T_ref_inv * T_fixed_lidar(t);
    q[k] = Eigen::Quaterniond(T.R);
    p[k] = T.p;
  }
  std::vector<Eigen::Vector3f> out;
  out.reserve(scan.points.size());
  // Points are in firing order: walk the knots along with them and re-evaluate
  // the interpolated transform only when the firing time changes.
  int seg = 0;
  double last_t = -1e300;
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f tr = Eigen::Vector3f::Zero();
  for (const auto& pt : scan.points) {
    const double t = t0 + pt.t_offset_s;
    if (t != last_t) {
      last_t = t;
      const double u = std::clamp((t - t0) / (t1 - t0) * (knots - 1), 0.0, static_cast<double>(knots - 1));
      seg = std::min(static_cast<int>(u), knots - 2);
      const double s = u - seg;
      R = q[seg].slerp(s, q[seg + 1]).toRotationMatrix().cast<float>();
      tr = ((1 - s) * p[seg] + s * p[seg + 1]).cast<float>();
    }
    out.push_back(R * Eigen::Vector3f(pt.x_m, pt.y_m, pt.z_m) + tr);
  }
  return out;
}

}  // namespace waco::localization
