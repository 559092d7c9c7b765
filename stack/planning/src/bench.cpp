#include "waco/planning/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "waco/common/random.hpp"
#include "waco/common/stats.hpp"

namespace waco::planning {

namespace {

using common::Median;

// 1. Planning between random free poses of the site, on the seeded map.
void BenchQueries(const common::BuildingModel& model, const BenchPlanningOptions& opt, nlohmann::json& out) {
  const OccupancyMap seeded(opt.map, &model);
  out["map_seed_ms"] = seeded.seed_ms();
  out["map_seeded_voxels"] = seeded.seeded_voxels();
  const auto grid = seeded.Grid();
  const FootprintChecker checker(grid, opt.planner.footprint);
  const Eigen::AlignedBox3d b = model.Bounds();
  common::Rng rng(opt.seed, "planning.bench");
  auto random_free = [&] {
    for (;;) {
      const Pose2 p{rng.Uniform(b.min().x(), b.max().x()), rng.Uniform(b.min().y(), b.max().y()), rng.Uniform(-M_PI, M_PI)};
      if (checker.IsValid(p)) return p;
    }
  };
  Planner planner(opt.planner);
  std::vector<double> first_ms, total_ms, first_iterations;
  int solved = 0;
  for (int q = 0; q < opt.queries; ++q) {
    const Pose2 s = random_free();
    Pose2 g = random_free();
    while (std::hypot(g.x_m - s.x_m, g.y_m - s.y_m) < opt.min_distance_m) g = random_free();
    GoalRegion goal;
    goal.pose = g;
    const PlanResult r = planner.Plan(grid, s, goal);
    const bool ok = r.status == PlanStatus::kSolved;
    solved += ok;
    first_ms.push_back(1000.0 * (ok ? r.first_solution_s : opt.planner.time_limit_s));
    total_ms.push_back(1000.0 * r.planning_s);
    if (ok && r.first_solution_iterations >= 0) first_iterations.push_back(r.first_solution_iterations);
  }
  out["queries"] = opt.queries;
  out["solved"] = solved;
  out["rrtstar_first_solution_ms_median"] = Median(first_ms);
  out["rrtstar_first_solution_ms_max"] = common::Max(first_ms);
  out["rrtstar_total_ms_median"] = Median(total_ms);
  out["rrtstar_first_solution_iterations_median"] = Median(first_iterations);
  out["rrtstar_first_solution_iterations_max"] = common::Max(first_iterations);
  out["planner_first_solution_iterations"] = opt.planner.first_solution_iterations;
  out["planner_time_limit_s"] = opt.planner.time_limit_s;
  out["planner_optimize_after_first_s"] = opt.planner.optimize_after_first_s;
  out["query_min_distance_m"] = opt.min_distance_m;
}

// 2. Map updates: the sweeps of a drive, into a freshly seeded map per policy.
void BenchMapUpdates(const common::BuildingModel& model, const std::vector<BenchSweep>& sweeps,
                     const BenchPlanningOptions& opt, nlohmann::json& out) {
  nlohmann::json per_policy = nlohmann::json::object();
  for (int every : opt.update_every_n) {
    OccupancyMap map(opt.map, &model);
    std::vector<double> ms, wall_ms, points, hits, rays, steps, tested, lookups;
    double sum = 0.0;
    for (std::size_t i = 0; i < sweeps.size(); ++i) {
      if (static_cast<int>(i) % std::max(1, every) != 0) continue;
      const ScanInsertStats st = map.InsertScan(sweeps[i].T_building_lidar, sweeps[i].points_lidar);
      ms.push_back(st.compute_ms);
      wall_ms.push_back(st.wall_ms);
      points.push_back(st.returns_used);
      hits.push_back(st.hit_voxels);
      rays.push_back(st.rays);
      steps.push_back(static_cast<double>(st.ray_steps));
      tested.push_back(static_cast<double>(st.ray_tested));
      lookups.push_back(st.ray_lookups);
      sum += st.compute_ms;
    }
    // The policy's cost per sweep of the drive, skipped sweeps included.
    per_policy[std::to_string(every)] = sweeps.empty() ? 0.0 : sum / sweeps.size();
    if (every == 1) {
      out["map_update_ms_mean"] = common::Mean(ms);
      out["map_update_ms_median"] = Median(ms);
      out["map_update_ms_max"] = common::Max(ms);
      out["map_update_wall_ms_mean"] = common::Mean(wall_ms);
      // What one sweep's insertion does, on average: the work the time buys.
      out["map_update_returns_mean"] = common::Mean(points);
      out["map_update_hit_voxels_mean"] = common::Mean(hits);
      out["map_update_rays_mean"] = common::Mean(rays);
      out["map_update_ray_steps_mean"] = common::Mean(steps);
      out["map_update_ray_tested_mean"] = common::Mean(tested);
      out["map_update_ray_lookups_mean"] = common::Mean(lookups);
    }
  }
  out["map_update_ms_per_sweep_every_n"] = per_policy;
}

// 3. Peer: OctoMap's insertPointCloud (every voxel along every ray updated)
//    from the same seeded tree, and the obstacle grids the two maps give.
void BenchPeer(const common::BuildingModel& model, const std::vector<BenchSweep>& sweeps,
               const BenchPlanningOptions& opt, nlohmann::json& out) {
  const int n_peer = std::min<int>(opt.peer_sweeps, static_cast<int>(sweeps.size()));
  if (n_peer <= 0) return;
  OccupancyMap ours(opt.map, &model);
  octomap::OcTree peer(ours.octree());
  std::vector<double> ours_ms, peer_ms;
  for (int i = 0; i < n_peer; ++i) {
    ours_ms.push_back(ours.InsertScan(sweeps[i].T_building_lidar, sweeps[i].points_lidar).wall_ms);
    octomap::Pointcloud cloud;
    for (const auto& p : sweeps[i].points_lidar) {
      const Eigen::Vector3d q = sweeps[i].T_building_lidar * p.cast<double>();
      if ((q - sweeps[i].T_building_lidar.p).norm() >= opt.map.min_range_m) cloud.push_back(q.x(), q.y(), q.z());
    }
    const Eigen::Vector3d& o = sweeps[i].T_building_lidar.p;
    const auto t0 = std::chrono::steady_clock::now();
    peer.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), opt.map.max_range_m, false, true);
    peer_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  // The peer's obstacle cells, with our band rule (voxel centre in
  // (floor + clearance, floor + height]); pruned leaves cover several cells.
  const auto grid = ours.Grid();
  std::vector<std::uint8_t> peer_cells(static_cast<std::size_t>(grid->nx()) * grid->ny(), 0);
  const double res = opt.map.resolution_m;
  for (auto it = peer.begin_leafs(), end = peer.end_leafs(); it != end; ++it) {
    if (!peer.isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const int n = std::max(1, static_cast<int>(std::lround(size / res)));
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < n; ++c) {
          const double x = it.getX() - 0.5 * size + (a + 0.5) * res, y = it.getY() - 0.5 * size + (b + 0.5) * res;
          const double z = it.getZ() - 0.5 * size + (c + 0.5) * res;
          const double f = ours.FloorHeight(x, y);
          if (z <= f + opt.map.ground_clearance_m || z > f + opt.map.robot_height_m) continue;
          const int ix = grid->CellX(x), iy = grid->CellY(y);
          if (ix >= 0 && iy >= 0 && ix < grid->nx() && iy < grid->ny()) peer_cells[static_cast<std::size_t>(iy) * grid->nx() + ix] = 1;
        }
  }
  std::size_t both = 0, either = 0, n_ours = 0, n_peer_cells = 0;
  for (int iy = 0; iy < grid->ny(); ++iy)
    for (int ix = 0; ix < grid->nx(); ++ix) {
      const bool a = grid->Occupied(ix, iy), b = peer_cells[static_cast<std::size_t>(iy) * grid->nx() + ix];
      both += a && b;
      either += a || b;
      n_ours += a;
      n_peer_cells += b;
    }
  out["peer_sweeps"] = n_peer;
  out["octomap_insert_point_cloud_ms_mean"] = common::Mean(peer_ms);
  out["peer_ours_wall_ms_mean"] = common::Mean(ours_ms);
  out["peer_speedup"] = common::Mean(peer_ms) / std::max(1e-9, common::Mean(ours_ms));
  out["peer_grid_agreement"] = either ? double(both) / double(either) : 1.0;
  out["peer_cells_ours"] = n_ours;
  out["peer_cells_octomap"] = n_peer_cells;
}

}  // namespace

nlohmann::json BenchPlanning(const common::BuildingModel& model, const std::vector<BenchSweep>& sweeps,
                             const BenchPlanningOptions& opt) {
  nlohmann::json out;
  BenchQueries(model, opt, out);
  BenchMapUpdates(model, sweeps, opt, out);
  BenchPeer(model, sweeps, opt, out);
  out["sweeps"] = sweeps.size();
  out["map_resolution_m"] = opt.map.resolution_m;
  out["map_max_range_m"] = opt.map.max_range_m;
  out["map_ray_voxel_m"] = opt.map.ray_voxel_m;
  return out;
}

}  // namespace waco::planning
