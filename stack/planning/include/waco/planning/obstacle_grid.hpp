#pragma once
// ObstacleGrid: the 2-D projection of the occupancy map that the planner checks
// the footprint against. A cell (one voxel column of the octree, same size and
// alignment) is an obstacle when any occupied voxel of its column lies in the
// robot's height band above the floor (see OccupancyMap). Cells outside the grid
// are unknown, and unknown counts as free (the paper's optimistic planner).
//
// A grid is an immutable snapshot: the map hands out a new one after it changed,
// and a planner or checker keeps the one it started with, so every query is
// thread-safe. The distance field behind Clearance() is computed once, on first
// use.
//
// Frame: building; cell (ix, iy) covers [origin + i * res, origin + (i+1) * res).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "waco/planning/footprint.hpp"
#include "waco/planning/motion.hpp"

namespace waco::planning {

class ObstacleGrid {
 public:
  // `occupied` is row-major (ix fastest), nx * ny entries, 1 = obstacle.
  ObstacleGrid(double resolution_m, const Eigen::Vector2d& origin_m, int nx, int ny, std::vector<std::uint8_t> occupied);
  ObstacleGrid(const ObstacleGrid&) = delete;
  ObstacleGrid& operator=(const ObstacleGrid&) = delete;

  double resolution_m() const { return res_; }
  const Eigen::Vector2d& origin_m() const { return origin_; }   // lower corner of cell (0, 0)
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  Eigen::AlignedBox2d Bounds() const;
  std::size_t CountOccupied() const;

  // Cell index of a point (may lie outside the grid).
  int CellX(double x_m) const { return static_cast<int>(std::floor((x_m - origin_.x()) / res_)); }
  int CellY(double y_m) const { return static_cast<int>(std::floor((y_m - origin_.y()) / res_)); }
  bool Occupied(int ix, int iy) const {
    return ix >= 0 && iy >= 0 && ix < nx_ && iy < ny_ && cells_[static_cast<std::size_t>(iy) * nx_ + ix];
  }
  bool OccupiedAt(double x_m, double y_m) const { return Occupied(CellX(x_m), CellY(y_m)); }
  const std::uint8_t* row(int iy) const { return cells_.data() + static_cast<std::size_t>(iy) * nx_; }

  // Distance (m) from the centre of the point's cell to the centre of the nearest
  // obstacle cell (exact Euclidean distance transform); +inf without obstacles.
  // Points outside the grid get sqrt(d(q)^2 + |p - q|^2), q their projection
  // onto the grid: a lower bound, tight when the obstacle lies square to q.
  double DistanceToObstacle(double x_m, double y_m) const;

 private:
  void ComputeDistanceField() const;
  double res_;
  Eigen::Vector2d origin_;
  int nx_, ny_;
  std::vector<std::uint8_t> cells_;
  mutable std::once_flag distance_once_;
  mutable std::vector<float> distance_m_;
};

// The robot's footprint against one grid snapshot.
class FootprintChecker {
 public:
  FootprintChecker(std::shared_ptr<const ObstacleGrid> grid, const FootprintParams& footprint);

  // True when no obstacle cell overlaps the footprint rectangle (with margin) at
  // the pose. Exact on the grid: every cell whose square intersects the rotated
  // rectangle is looked at (row spans of the polygon); under 1 us a call
  // (docs/navigation.md).
  bool IsValid(const Pose2& T_building_base) const;

  // Distance (m) from the footprint (with margin) to the nearest obstacle cell
  // centre, accurate to about one cell; 0 when the pose is invalid; +inf
  // without obstacles.
  double Clearance(const Pose2& T_building_base) const;

  // Checks the turn-drive-turn motion a -> b at poses at most step_m apart
  // along the drive and step_m / (circumscribed radius) apart in the turns.
  bool MotionValid(const Pose2& a, const Pose2& b, bool allow_reverse, double step_m) const;

  const ObstacleGrid& grid() const { return *grid_; }
  const std::shared_ptr<const ObstacleGrid>& grid_ptr() const { return grid_; }
  const FootprintParams& footprint() const { return footprint_; }

 private:
  std::shared_ptr<const ObstacleGrid> grid_;
  FootprintParams footprint_;
  std::array<Eigen::Vector2d, 4> corners_;
};

}  // namespace waco::planning
