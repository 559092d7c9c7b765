#include "support/sim_sweeps.hpp"

#include <algorithm>
#include <cmath>

#include "waco/sim/drives.hpp"
#include "waco/common/robot_model.hpp"
#include "waco/localization/deskew.hpp"
#include "waco/sim/sensors/vlp16_model.hpp"

namespace waco::test {

common::Rigidd LidarPose(const planning::Pose2& base, double floor_z) {
  static const common::Rigidd T_base_lidar =
      common::RobotModel::LoadUrdf(common::DefaultUrdfPath()).FixedTransform("base_link", "lidar");
  common::Rigidd T_building_base = common::PlanarPose(base.x_m, base.y_m, base.yaw_rad);
  T_building_base.p.z() = floor_z;
  return T_building_base * T_base_lidar;
}

planning::BenchSweep Sweep(const sim::AsBuiltWorld& world, const planning::Pose2& base, common::Rng& rng) {
  static const sim::Vlp16Model lidar{sim::Vlp16Params{}};
  planning::BenchSweep s;
  s.T_building_lidar = LidarPose(base);
  s.points_lidar = localization::RawPoints(lidar.Revolution(0.0, common::ToIsometry(s.T_building_lidar), world, &rng));
  return s;
}

std::vector<planning::BenchSweep> DriveSweeps(const sim::AsBuiltWorld& world,
                                              const std::vector<planning::Pose2>& waypoints, double v_mps,
                                              std::uint64_t seed) {
  common::Rng rng(seed);
  std::vector<planning::BenchSweep> out;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const planning::Pose2 a = waypoints[i], b = waypoints[i + 1];
    const double d = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    const int n = std::max(1, static_cast<int>(d / (0.1 * v_mps)));
    const double yaw = std::atan2(b.y_m - a.y_m, b.x_m - a.x_m);
    for (int k = 0; k < n; ++k) {
      const double u = double(k) / n;
      out.push_back(Sweep(world, {a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m), yaw}, rng));
    }
  }
  return out;
}

std::vector<planning::BenchSweep> PlanningBenchSweeps(const sim::Site& site, double v_mps) {
  sim::AsBuiltSpec spec;
  for (int i = 0; i < 4; ++i) {
    sim::StaticObject box;
    box.name = "box_" + std::to_string(i);
    box.size_m = {0.8, 0.6, 0.9};
    box.position_m = {4.0 + 4.0 * i, 11.0 - 2.0 * (i % 2), 0.45};
    spec.objects.push_back(box);
  }
  sim::DynamicObstacle person;
  person.name = "person";
  person.path = {{0.0, 10.0, 13.0, 0.0}, {20.0, 10.0, 9.0, 0.0}};
  spec.dynamic_obstacles.push_back(person);
  const sim::AsBuiltWorld world(site, spec, 1);
  return DriveSweeps(world, {{2.0, 14.0, 0.0}, {15.0, 14.0, 0.0}, {15.0, 10.0, 0.0}, {22.0, 3.0, 0.0}}, v_mps, 31);
}

}  // namespace waco::test
