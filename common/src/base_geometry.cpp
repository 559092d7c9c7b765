#include "waco/common/base_geometry.hpp"

#include <cmath>
#include <stdexcept>

namespace waco::common {

std::array<double, 4> BaseGeometry::WheelVelocities(double v, double omega) const {
  const double left = (v - 0.5 * track_m * omega) / wheel_radius_m;
  const double right = (v + 0.5 * track_m * omega) / wheel_radius_m;
  return {left, right, left, right};
}

BaseGeometry BaseGeometryFromModel(const RobotModel& robot) {
  const char* names[4] = {"wheel_front_left", "wheel_front_right", "wheel_rear_left", "wheel_rear_right"};
  Eigen::Vector3d p[4];
  double radius = 0.0;
  for (int i = 0; i < 4; ++i) {
    const int j = robot.FindJoint(names[i]);
    if (j < 0) throw std::runtime_error(robot.source() + ": no joint '" + names[i] + "' (a skid-steer base needs four)");
    p[i] = robot.FixedTransform(robot.links()[robot.root_link()].name, robot.links()[robot.joints()[j].child_link].name).p;
    for (const auto& c : robot.links()[robot.joints()[j].child_link].collisions) {
      if (c.type == Shape::Type::kSphere || c.type == Shape::Type::kCylinder) radius = c.radius_m;
    }
  }
  if (!(radius > 0)) throw std::runtime_error(robot.source() + ": wheel links need a sphere or cylinder collision");
  BaseGeometry g;
  g.wheel_radius_m = radius;
  g.track_m = 0.5 * ((p[0].y() - p[1].y()) + (p[2].y() - p[3].y()));
  g.wheel_base_m = 0.5 * ((p[0].x() - p[2].x()) + (p[1].x() - p[3].x()));
  return g;
}

}  // namespace waco::common
