#pragma once
// Shared test fixtures: the shipped robot and site, loaded once per process.

#include <memory>
#include <string>

#include "support/paths.hpp"
#include "waco/sim/drives.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/sim/as_built.hpp"
#include "waco/sim/site.hpp"

namespace waco::test {

inline const common::RobotModel& Robot() {
  static const common::RobotModel robot = common::RobotModel::LoadUrdf(common::DefaultUrdfPath());
  return robot;
}

inline const sim::DriveParams& Drives() {
  static const sim::DriveParams drives = sim::LoadDriveParams(sim::DefaultDrivesPath());
  return drives;
}

inline const sim::Site& HallSite() {
  static const sim::Site site = sim::LoadSite(SourcePath("scenes/hall/site.yaml"));
  return site;
}

inline std::shared_ptr<const sim::AsBuiltWorld> HallWorld(const sim::AsBuiltSpec& spec = {}, std::uint64_t seed = 1) {
  return std::make_shared<const sim::AsBuiltWorld>(HallSite(), spec, seed);
}

}  // namespace waco::test

namespace waco::test {

// An axis-aligned box [lo, hi] as a closed triangle mesh component of `m`.
inline void AddBox(common::BuildingModel& m, const std::string& name, common::ComponentKind kind,
                   const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i)
    v.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Eigen::Vector3i> f;
  for (const auto& quad : q) {
    f.emplace_back(quad[0], quad[1], quad[2]);
    f.emplace_back(quad[0], quad[2], quad[3]);
  }
  m.AddComponent(name, kind, v, f);
}

// An analytic test room: the inside faces of an axis-aligned box [0, L] x [0, W] x
// [0, H], as six thin slabs named floor, ceiling, wall_xmin, wall_xmax, wall_ymin,
// wall_ymax (the last one optionally glass).
inline sim::Site BoxRoomSite(double L, double W, double H, bool glass_ymax = false) {
  sim::Site site;
  site.name = "box_room";
  site.yaml_path = "<box room>";
  site.materials = sim::BuiltinMaterials();
  auto slab = [&](const std::string& name, common::ComponentKind kind, Eigen::Vector3d lo, Eigen::Vector3d hi) {
    AddBox(site.model, name, kind, lo, hi);
  };
  const double t = 0.2;
  using K = common::ComponentKind;
  slab("floor", K::kFloor, {-t, -t, -t}, {L + t, W + t, 0});
  slab("ceiling", K::kCeiling, {-t, -t, H}, {L + t, W + t, H + t});
  slab("wall_xmin", K::kWall, {-t, 0, 0}, {0, W, H});
  slab("wall_xmax", K::kWall, {L, 0, 0}, {L + t, W, H});
  slab("wall_ymin", K::kWall, {0, -t, 0}, {L, 0, H});
  slab("wall_ymax", K::kWall, {0, W, 0}, {L, W + t, H});
  if (glass_ymax) site.component_materials["wall_ymax"] = "glass";
  return site;
}

// Exact distance from p along unit d to the inside of the box [0,L]x[0,W]x[0,H].
inline double BoxRoomRange(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double L, double W, double H) {
  double best = 1e300;
  const double hi[3] = {L, W, H};
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12) best = std::min(best, (hi[k] - p[k]) / d[k]);
    if (d[k] < -1e-12) best = std::min(best, (0.0 - p[k]) / d[k]);
  }
  return best;
}

}  // namespace waco::test
