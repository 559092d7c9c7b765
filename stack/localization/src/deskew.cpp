#include "waco/localization/deskew.hpp"

#include <algorithm>
#include <stdexcept>

namespace waco::localization {

std::vector<Eigen::Vector3f> RawPoints(const hal::LidarScan& scan) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(scan.points.size());
  for (const auto& p : scan.points) out.emplace_back(p.x_m, p.y_m, p.z_m);
  return out;
}

SweepMotion SampleSweepMotion(const hal::LidarScan& scan, double t_ref, const LidarTrajectory& T_fixed_lidar,
                              int knots) {
  knots = std::max(2, knots);
  SweepMotion m;
  m.t0_s = scan.t_start_s;
  m.t1_s = std::max(scan.t_end_s, scan.t_start_s + 1e-6);
  const common::Rigidd T_ref_inv = T_fixed_lidar(t_ref).Inverse();
  m.q_ref_lidar.resize(static_cast<std::size_t>(knots));
  m.p_ref_lidar_m.resize(static_cast<std::size_t>(knots));
  for (int k = 0; k < knots; ++k) {
    const double t = m.t0_s + (m.t1_s - m.t0_s) * k / (knots - 1);
    const common::Rigidd T = T_ref_inv * T_fixed_lidar(t);
    Eigen::Quaterniond& q = m.q_ref_lidar[k];
    q = Eigen::Quaterniond(T.R);
    if (k > 0 && q.dot(m.q_ref_lidar[k - 1]) < 0.0) q.coeffs() = -q.coeffs();   // the short way round
    m.p_ref_lidar_m[k] = T.p;
  }
  return m;
}

std::vector<Eigen::Vector3f> Deskew(const hal::LidarScan& scan, const SweepMotion& m) {
  const int knots = static_cast<int>(m.q_ref_lidar.size());
  if (knots < 2 || m.p_ref_lidar_m.size() != m.q_ref_lidar.size() || !(m.t1_s > m.t0_s))
    throw std::invalid_argument("Deskew: a sweep motion needs two or more knots over a sweep of positive duration");
  const auto& q = m.q_ref_lidar;
  const auto& p = m.p_ref_lidar_m;
  const double t0 = m.t0_s, t1 = m.t1_s;
  std::vector<Eigen::Vector3f> out;
  out.reserve(scan.points.size());
  // Points are in firing order: re-evaluate the interpolated transform only
  // when the firing time changes.
  double last_t = -1e300;
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f tr = Eigen::Vector3f::Zero();
  for (const auto& pt : scan.points) {
    const double t = scan.t_start_s + pt.t_offset_s;
    if (t != last_t) {
      last_t = t;
      const double u = std::clamp((t - t0) / (t1 - t0) * (knots - 1), 0.0, static_cast<double>(knots - 1));
      const int seg = std::min(static_cast<int>(u), knots - 2);
      const double s = u - seg;
      // Normalized linear interpolation: between knots a few milliradians apart
      // it differs from slerp by O(angle^3) (far below a nanoradian) and costs
      // no acos/sin per point, which made slerp a tenth of the whole twin's time.
      R = Eigen::Quaterniond(((1 - s) * q[seg].coeffs() + s * q[seg + 1].coeffs()).normalized())
              .toRotationMatrix()
              .cast<float>();
      tr = ((1 - s) * p[seg] + s * p[seg + 1]).cast<float>();
    }
    out.push_back(R * Eigen::Vector3f(pt.x_m, pt.y_m, pt.z_m) + tr);
  }
  return out;
}

std::vector<Eigen::Vector3f> Deskew(const hal::LidarScan& scan, double t_ref, const LidarTrajectory& T_fixed_lidar,
                                    int knots) {
  return Deskew(scan, SampleSweepMotion(scan, t_ref, T_fixed_lidar, knots));
}

}  // namespace waco::localization
