#include "waco/planning/footprint.hpp"

#include <cmath>
#include <stdexcept>

#include "waco/common/config.hpp"

namespace waco::planning {

void FootprintParams::Validate() const {
  if (!(x_max_m > x_min_m)) throw std::invalid_argument("x_max_m must exceed x_min_m");
  if (!(y_max_m > y_min_m)) throw std::invalid_argument("y_max_m must exceed y_min_m");
  common::RequireInRange(x_max_m - x_min_m, 0.05, 20.0, "x_max_m - x_min_m");
  common::RequireInRange(y_max_m - y_min_m, 0.05, 20.0, "y_max_m - y_min_m");
  common::RequireInRange(margin_m, 0.0, 2.0, "margin_m");
}

FootprintParams FootprintParams::Bare(double overlap_m) const {
  FootprintParams f = *this;
  f.margin_m = 0.0;
  f.x_min_m += overlap_m;
  f.x_max_m -= overlap_m;
  f.y_min_m += overlap_m;
  f.y_max_m -= overlap_m;
  return f;
}

std::array<Eigen::Vector2d, 4> FootprintParams::Corners() const {
  const double x0 = x_min_m - margin_m, x1 = x_max_m + margin_m;
  const double y0 = y_min_m - margin_m, y1 = y_max_m + margin_m;
  return {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x1, y1), Eigen::Vector2d(x0, y1)};
}

namespace {

// Half extents along the axes of the parent frame of a shape rotated by R.
Eigen::Vector3d HalfExtents(const common::Shape& s, const Eigen::Matrix3d& R) {
  using T = common::Shape::Type;
  switch (s.type) {
    case T::kBox:
      return R.cwiseAbs() * (0.5 * s.box_size_m);
    case T::kSphere:
      return Eigen::Vector3d::Constant(s.radius_m);
    case T::kCylinder: {
      // Along each axis: half the length times the axis component plus the
      // radius times the disc's extent, sqrt(1 - a_i^2).
      const Eigen::Vector3d a = R.col(2);
      Eigen::Vector3d e;
      for (int i = 0; i < 3; ++i)
        e[i] = 0.5 * s.length_m * std::abs(a[i]) + s.radius_m * std::sqrt(std::max(0.0, 1.0 - a[i] * a[i]));
      return e;
    }
    case T::kMesh:
      break;
  }
  return Eigen::Vector3d::Constant(-1.0);
}

}  // namespace

RobotBox RobotBoxFromModel(const common::RobotModel& robot, const std::vector<double>& joint_positions) {
  const std::vector<common::Rigidd> poses = robot.LinkPoses(joint_positions);
  RobotBox box;
  box.min_m = Eigen::Vector3d::Constant(1e9);
  box.max_m = Eigen::Vector3d::Constant(-1e9);
  bool any = false;
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const auto& link = robot.links()[l];
    for (const auto* shapes : {&link.visuals, &link.collisions}) {
      for (const auto& s : *shapes) {
        const common::Rigidd T = poses[l] * s.T_link_shape;
        const Eigen::Vector3d e = HalfExtents(s, T.R);
        if (e.x() < 0) continue;   // mesh
        box.min_m = box.min_m.cwiseMin(T.p - e);
        box.max_m = box.max_m.cwiseMax(T.p + e);
        any = true;
      }
    }
  }
  if (!any) throw std::runtime_error(robot.source() + ": no box, cylinder or sphere shapes to measure a footprint");
  return box;
}

FootprintParams FootprintFromModel(const common::RobotModel& robot, const std::vector<double>& joint_positions,
                                   double margin_m) {
  const RobotBox b = RobotBoxFromModel(robot, joint_positions);
  FootprintParams f;
  f.x_min_m = b.min_m.x();
  f.x_max_m = b.max_m.x();
  f.y_min_m = b.min_m.y();
  f.y_max_m = b.max_m.y();
  f.margin_m = margin_m;
  f.Validate();
  return f;
}

}  // namespace waco::planning
