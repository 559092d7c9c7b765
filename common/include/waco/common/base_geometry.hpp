#pragma once
// Geometry of the skid-steer base read off the URDF: wheel radius (of the wheel
// collision shape), track (left-right wheel distance) and wheel base (front-rear).

#include "waco/common/robot_model.hpp"

namespace waco::common {

struct BaseGeometry {
  double wheel_radius_m = 0.0;
  double track_m = 0.0;
  double wheel_base_m = 0.0;
  // Wheel angular velocities (rad/s; front_left, front_right, rear_left,
  // rear_right) of a two-wheel differential drive with the same track.
  std::array<double, 4> WheelVelocities(double v_mps, double omega_radps) const;
};

// Throws std::runtime_error when the model lacks the four wheel joints
// wheel_{front,rear}_{left,right}.
BaseGeometry BaseGeometryFromModel(const RobotModel& robot);

}  // namespace waco::common
