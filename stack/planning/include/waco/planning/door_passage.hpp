#pragma once
// Doors of the building model, and why a plan cannot pass one.
//
// When the planner finds no path, ExplainNoPath asks whether the doors are
// the reason: on a copy of the obstacle grid with every door's passage cleared
// (the door's rectangle, widened to the footprint's width plus margin and
// spanning its wall), a breadth-first search of the cells where the
// footprint's inscribed disk fits (the planner's reachability condition) looks
// for a way from start to goal. If there is one, the doors it crosses are the
// reason, each with why: narrower than the footprint plus margin (both
// widths); closed (less than half its width free in the map along its centre
// line: its leaf or something else stands in it); or narrowed (the free width
// between its jambs in the map, e.g. with scan noise on them, against the
// robot's). Otherwise no door explains it and the answer is empty.
//
// Frames: building (m). Pure functions; any thread.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/planning/footprint.hpp"
#include "waco/planning/motion.hpp"
#include "waco/planning/obstacle_grid.hpp"

namespace waco::planning {

struct Door {
  std::string label;                         // "name (GlobalId)"
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d along = Eigen::Vector2d::UnitX();   // unit, along the wall
  double width_m = 0.0;                      // clear width: the product's, else the leaf's extent
  double depth_m = 0.0;                      // across the wall: the host wall's thickness, else the leaf's
};

// Doors (ComponentKind::kDoor) of a model; axis-aligned walls are assumed for
// the direction (the longer horizontal side of the door's bounding box).
std::vector<Door> DoorsOf(const common::BuildingModel& model);

// Empty when no door explains the missing path; otherwise one sentence per
// door on the way, e.g. "door 'Tür Küche' (1Haus...) is closed: its opening is
// occupied in the map".
std::string ExplainNoPath(const ObstacleGrid& grid, const FootprintParams& footprint, const Pose2& start,
                          const Eigen::Vector2d& goal_m, double goal_tolerance_m, const std::vector<Door>& doors);

}  // namespace waco::planning
