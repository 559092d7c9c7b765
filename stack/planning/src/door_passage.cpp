#include "waco/planning/door_passage.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <memory>
#include <sstream>

namespace waco::planning {

namespace {

// A door whose free width in the map is below this fraction of its own width
// is closed (its leaf, or something, stands in it); above, it is narrowed.
constexpr double kClosedBelowFraction = 0.5;

// The door's rectangle (centre, along, half extents along and across).
bool InRect(const Door& d, const Eigen::Vector2d& p, double half_along, double half_across) {
  const Eigen::Vector2d q = p - d.centre_m;
  const Eigen::Vector2d across(-d.along.y(), d.along.x());
  return std::abs(q.dot(d.along)) <= half_along && std::abs(q.dot(across)) <= half_across;
}

Eigen::Vector2d CellCentre(const ObstacleGrid& g, int ix, int iy) {
  return g.origin_m() + Eigen::Vector2d((ix + 0.5) * g.resolution_m(), (iy + 0.5) * g.resolution_m());
}

// The cells of a way from start to goal where the inscribed disk fits; empty if none.
std::vector<Eigen::Vector2d> DiskPath(const ObstacleGrid& g, const FootprintParams& fp, const Eigen::Vector2d& s,
                                      const Eigen::Vector2d& goal, double goal_radius) {
  const double pass = fp.InscribedRadius() - 0.5 * std::sqrt(2.0) * g.resolution_m();
  auto passable = [&](int ix, int iy) {
    const Eigen::Vector2d p = CellCentre(g, ix, iy);
    return g.DistanceToObstacle(p.x(), p.y()) > pass - 1e-9;
  };
  const int sx = g.CellX(s.x()), sy = g.CellY(s.y());
  if (sx < 0 || sy < 0 || sx >= g.nx() || sy >= g.ny() || !passable(sx, sy)) return {};
  std::vector<int> parent(static_cast<std::size_t>(g.nx()) * g.ny(), -1);
  const int start = sy * g.nx() + sx;
  parent[start] = start;
  std::deque<int> queue{start};
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    const int ix = i % g.nx(), iy = i / g.nx();
    if ((CellCentre(g, ix, iy) - goal).norm() <= goal_radius) {
      std::vector<Eigen::Vector2d> path;
      for (int k = i; k != start; k = parent[k]) path.push_back(CellCentre(g, k % g.nx(), k / g.nx()));
      return path;
    }
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}, {-1, 1}, {-1, -1}}) {
      const int nx = ix + dx, ny = iy + dy;
      if (nx < 0 || ny < 0 || nx >= g.nx() || ny >= g.ny()) continue;
      const int j = ny * g.nx() + nx;
      if (parent[j] >= 0 || !passable(nx, ny)) continue;
      parent[j] = i;
      queue.push_back(j);
    }
  }
  return {};
}

// The free width of a door's opening in the map: from its centre line outward
// along the wall, up to the first column with an occupied cell within the
// wall's depth.
double ClearWidth(const ObstacleGrid& g, const Door& d) {
  const double res = g.resolution_m();
  const Eigen::Vector2d across(-d.along.y(), d.along.x());
  auto blocked = [&](double s) {
    for (double t = -0.5 * d.depth_m; t <= 0.5 * d.depth_m + 1e-9; t += 0.5 * res) {
      const Eigen::Vector2d p = d.centre_m + s * d.along + t * across;
      if (g.OccupiedAt(p.x(), p.y())) return true;
    }
    return false;
  };
  if (blocked(0.0)) return 0.0;
  double lo = 0.0, hi = 0.0;
  const double limit = d.width_m;   // a door without jambs in the map: as wide as it is
  while (lo < limit && !blocked(-(lo + 0.5 * res))) lo += 0.5 * res;
  while (hi < limit && !blocked(hi + 0.5 * res)) hi += 0.5 * res;
  return lo + hi;
}

}  // namespace

std::vector<Door> DoorsOf(const common::BuildingModel& model) {
  constexpr double kDefaultDepthM = 0.3;   // a door whose wall the model does not name
  std::vector<Door> doors;
  for (std::size_t c = 0; c < model.components().size(); ++c) {
    const common::Component& comp = model.components()[c];
    if (comp.kind != common::ComponentKind::kDoor) continue;
    const Eigen::AlignedBox3d b = model.ComponentBounds(static_cast<int>(c));
    const Eigen::Vector3d e = b.sizes();
    Door d;
    d.label = common::Label(comp);
    d.centre_m = b.center().head<2>();
    d.along = e.x() >= e.y() ? Eigen::Vector2d::UnitX() : Eigen::Vector2d::UnitY();
    d.width_m = std::isfinite(comp.overall_width_m) && comp.overall_width_m > 0 ? comp.overall_width_m : e.head<2>().maxCoeff();
    d.depth_m = std::max(e.head<2>().minCoeff(), kDefaultDepthM);
    const int host = comp.host_wall.empty() ? -1 : model.FindComponent(comp.host_wall);
    if (host >= 0) d.depth_m = std::max(d.depth_m, model.ComponentBounds(host).sizes().head<2>().minCoeff());
    doors.push_back(d);
  }
  return doors;
}

std::string ExplainNoPath(const ObstacleGrid& grid, const FootprintParams& fp, const Pose2& start,
                          const Eigen::Vector2d& goal_m, double goal_tolerance_m, const std::vector<Door>& doors) {
  if (doors.empty() || grid.nx() == 0 || grid.ny() == 0) return "";
  const double res = grid.resolution_m();
  const double need_m = 2.0 * fp.HalfWidth();
  // The relaxed grid: every door's passage free, as wide as the robot needs.
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(grid.nx()) * grid.ny());
  for (int iy = 0; iy < grid.ny(); ++iy)
    for (int ix = 0; ix < grid.nx(); ++ix) {
      const Eigen::Vector2d p = CellCentre(grid, ix, iy);
      bool in_passage = false;
      for (const Door& d : doors)
        in_passage = in_passage || InRect(d, p, 0.5 * std::max(d.width_m, need_m) + res, 0.5 * d.depth_m + res);
      cells[static_cast<std::size_t>(iy) * grid.nx() + ix] = in_passage ? 0 : grid.Occupied(ix, iy);
    }
  const ObstacleGrid relaxed(res, grid.origin_m(), grid.nx(), grid.ny(), std::move(cells));
  const Eigen::Vector2d s = Eigen::Vector2d(start.x_m, start.y_m) + Eigen::Rotation2Dd(start.yaw_rad) * fp.Centre();
  const std::vector<Eigen::Vector2d> path = DiskPath(relaxed, fp, s, goal_m, goal_tolerance_m + fp.Centre().norm() + res);
  std::ostringstream out;
  out.precision(3);
  for (const Door& d : doors) {
    bool crossed = false;
    for (const auto& p : path) crossed = crossed || InRect(d, p, 0.5 * std::max(d.width_m, need_m) + res, 0.5 * d.depth_m + res);
    if (!crossed) continue;
    if (out.tellp() > 0) out << "; ";
    const double clear_m = ClearWidth(grid, d);
    if (d.width_m < need_m)
      out << "door " << d.label << " is " << d.width_m << " m wide, narrower than the robot's footprint plus margin ("
          << need_m << " m)";
    else if (clear_m < kClosedBelowFraction * d.width_m)
      out << "door " << d.label << " is closed: its opening is occupied in the map";
    else
      out << "door " << d.label << " shows " << clear_m << " m clear between its jambs in the map, the robot needs "
          << need_m << " m";
  }
  return out.str();
}

}  // namespace waco::planning
