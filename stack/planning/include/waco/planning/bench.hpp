#pragma once
// Benchmark of base navigation (`waco bench planning`): planning time of
// site-scale queries and the cost of map updates from LiDAR sweeps, measured on
// this machine on one thread.
//
// Stack code only: the caller supplies the building model and the sweeps
// (simulated with sim::Vlp16Model against the as-built world in tests and in
// apps; recorded on the robot). Sweeps should follow a drive (consecutive
// poses 10 Hz apart), as the map sees them in operation.

#include <nlohmann/json.hpp>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/planning/occupancy_map.hpp"
#include "waco/planning/planner.hpp"

namespace waco::planning {

struct BenchSweep {
  common::Rigidd T_building_lidar;          // at the sweep's reference time
  std::vector<Eigen::Vector3f> points_lidar;   // de-skewed, in the lidar frame
};

struct BenchPlanningOptions {
  int queries = 20;                // random start/goal pairs
  double min_distance_m = 6.0;     // between start and goal (m)
  std::uint64_t seed = 7;          // of the random start/goal pairs
  OccupancyMapParams map;
  PlannerParams planner;
  std::vector<int> update_every_n = {1, 2, 3};   // map update policies to time
  int peer_sweeps = 3;             // sweeps also inserted with OctoMap's insertPointCloud (~1-3 s each)
};

// Keys: rrtstar_first_solution_ms_median / _max (wall time from the call to
// the first exact solution; unsolved queries count as the time limit),
// rrtstar_total_ms_median (whole call: improvement and shortcutting included),
// queries, solved, map_seed_ms, map_update_ms_mean / _median / _max (CPU time
// of one insertion, every sweep inserted), map_update_wall_ms_mean,
// map_update_ms_per_sweep_every_n (CPU time per sweep averaged over all sweeps,
// skipped ones costing nothing, per policy), sweeps, and the settings used.
// Peer, in the same run: octomap_insert_point_cloud_ms_mean (OctoMap's own
// insertPointCloud, discretized, same range cap, from the same seeded tree, on
// the first peer_sweeps sweeps), peer_speedup (its time over ours), and
// peer_grid_agreement (obstacle cells of the 2-D grid after those sweeps, same
// height band: |ours and OctoMap's| / |ours or OctoMap's|), peer_cells_*.
nlohmann::json BenchPlanning(const common::BuildingModel& model, const std::vector<BenchSweep>& sweeps,
                             const BenchPlanningOptions& options);

}  // namespace waco::planning
