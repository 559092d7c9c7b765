#pragma once
// The robot's collision footprint for base navigation: a rectangle in
// `base_link` (x forward, y left, metres) around the base, its wheels and the
// stowed arm, plus a safety margin on every side. The height band in which the
// map's voxels count as obstacles (see OccupancyMapParams) is the other half of
// the robot's bounding box.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "waco/common/robot_model.hpp"

namespace waco::planning {

struct FootprintParams {
  // Extent of the rectangle in base_link (m). Defaults: FootprintFromModel() of
  // robot_models/waco/waco.urdf at Kinova's home posture (the sim's start
  // posture), visual and collision shapes; tests/planning checks that they
  // enclose the URDF's box (derivation: docs/navigation.md).
  double x_min_m = -0.405;   // rear
  double x_max_m = 0.435;    // front (the stowed arm's wrist)
  double y_min_m = -0.455;   // right
  double y_max_m = 0.455;    // left
  // Added on every side (m): localization error (~1-2 cm), tracking error of
  // the follower, and the map's 5 cm quantization.
  double margin_m = 0.05;
  template <class V>
  void VisitFields(V& v) {
    v("x_min_m", x_min_m);
    v("x_max_m", x_max_m);
    v("y_min_m", y_min_m);
    v("y_max_m", y_max_m);
    v("margin_m", margin_m);
  }
  void Validate() const;

  // Half extents (with margin) and the centre of the rectangle in base_link.
  double HalfLength() const { return 0.5 * (x_max_m - x_min_m) + margin_m; }
  double HalfWidth() const { return 0.5 * (y_max_m - y_min_m) + margin_m; }
  Eigen::Vector2d Centre() const { return {0.5 * (x_max_m + x_min_m), 0.5 * (y_max_m + y_min_m)}; }
  // Radius of the largest disk inside / the smallest disk around the rectangle
  // (with margin), both about Centre().
  double InscribedRadius() const { return std::min(HalfLength(), HalfWidth()); }
  double CircumscribedRadius() const { return std::hypot(HalfLength(), HalfWidth()); }
  // Corners with margin in base_link, counter-clockwise.
  std::array<Eigen::Vector2d, 4> Corners() const;
  // Whether a point in base_link lies in the rectangle (margin included).
  bool ContainsLocal(const Eigen::Vector2d& p_base) const {
    return p_base.x() >= x_min_m - margin_m && p_base.x() <= x_max_m + margin_m && p_base.y() >= y_min_m - margin_m &&
           p_base.y() <= y_max_m + margin_m;
  }
  // The bare base (no margin), shrunk by `overlap_m` on every side: what may
  // touch obstacle cells by that much (an escape from a start beside a wall).
  FootprintParams Bare(double overlap_m = 0.0) const;
};

// Axis-aligned bounding box in base_link of every visual and collision shape of
// the robot (boxes, cylinders, spheres; meshes are skipped) at the given joint
// positions (indexed like RobotModel::joints()), as measured from the URDF.
struct RobotBox {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};
RobotBox RobotBoxFromModel(const common::RobotModel& robot, const std::vector<double>& joint_positions);

// The footprint of that box (margin as given).
FootprintParams FootprintFromModel(const common::RobotModel& robot, const std::vector<double>& joint_positions,
                                   double margin_m = 0.05);

}  // namespace waco::planning
