#pragma once
// OccupancyMap: the navigation map of paper Sec. III-D.1, an OctoMap occupancy
// octree (5 cm voxels) seeded from the as-planned building model and updated by
// every de-skewed LiDAR sweep, plus its 2-D projection (ObstacleGrid) that the
// planner checks the footprint against.
//
// Seeding. The mesh is sampled on a regular lattice per triangle at half the
// voxel size, so every voxel the surface crosses gets a point, and those voxels
// are set occupied with the probability of one hit: three misses clear a voxel
// the model has but the site does not. Walls are shells: the robot cannot be
// inside a wall without overlapping its surface. Without a model the map
// starts empty and is built while driving.
//
// Updates. Each sweep marks its endpoints occupied, at full resolution, one
// hit per voxel per sweep (as OctoMap's insertPointCloud does), and casts
// free-space rays from the sensor that apply misses. Optimistic: unknown space
// counts as free, so a miss only matters on a voxel that is occupied; the rays
// therefore test each voxel they cross against a per-column range of occupied
// heights and look up and update only those (insertPointCloud updates every
// voxel it crosses), skipping blocks of columns with nothing occupied at the
// heights they cross (RayWalk). Rays are cast to one endpoint per `ray_voxel_m` cell,
// drawn afresh every sweep on a cell grid shifted every sweep, so that
// successive sweeps clear along different rays. A return beyond `max_range_m`
// clears up to the cap and marks nothing; returns closer than `min_range_m`
// (the robot) are dropped, and the caller removes any other self-hits. Voxels
// below the height band (the floor, what the tyres roll over) are never
// cleared: rays grazing the floor would erode its surface. A voxel clears
// after three sweeps whose rays cross it (nine once saturated). The caller may
// insert every Nth sweep (NavigatorParams::map_update_every_n_scans). Costs
// and clearing times: docs/navigation.md.
//
// Floor and height band. A voxel column blocks the base when an occupied voxel
// has its centre in (floor + ground_clearance_m, floor + robot_height_m]. The
// floor height of a column is the as-planned one: the top surface of the
// model's floor components (ComponentKind::kFloor) under the column's centre,
// else `floor_z_m`. So the floor never blocks, an as-planned ramp does not
// either, and an as-built floor that deviates from the plan by less than the
// clearance less one voxel does not. Objects lower than the clearance are not
// obstacles. The floor is not tracked from the LiDAR (a low box would become
// "floor"), so a ramp that the model lacks and that rises more than the
// clearance is an obstacle.
//
// Frames: building (z up, metres). Not thread-safe: one owner updates and
// queries; Grid() snapshots are immutable and may be shared across threads.

#include <octomap/OcTree.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/geometry.hpp"
#include "waco/planning/obstacle_grid.hpp"
#include "waco/planning/ray_walk.hpp"

namespace waco::planning {

struct OccupancyMapParams {
  double resolution_m = 0.05;   // voxel edge (m)
  // Sensor model in probabilities (OctoMap's defaults, Hornung et al. 2013).
  double prob_hit = 0.7;           // occupancy probability of an endpoint
  double prob_miss = 0.4;          // of a voxel a free-space ray crosses
  double clamp_min = 0.12;         // clamping bounds of a voxel's probability
  double clamp_max = 0.97;
  double seed_probability = 0.7;   // as-planned surfaces: one hit, three misses clear them
  // Height band above the floor in which occupied voxels block the base (m).
  double ground_clearance_m = 0.08;   // lower edge, below the chassis' 9 cm ground clearance
  double robot_height_m = 1.25;       // upper edge: URDF lidar top at 1.12 m, stowed arm lower; + margin
  double floor_z_m = 0.0;             // floor height where the model has no floor component (m)
  // Scan insertion (m).
  double min_range_m = 0.5;    // VLP-16 minimum range; closer returns are the robot
  double max_range_m = 8.0;    // cap: beyond it a return only clears
  double ray_voxel_m = 0.2;    // one free-space ray per endpoint cell of this size
  // Components of the model not seeded (e.g. doors planned open).
  std::vector<std::string> exclude_components;
  // Door leaves (ComponentKind::kDoor) are movable: unseeded, the map takes
  // their state from the LiDAR (an open door's opening is free from the start).
  bool seed_doors = false;
  // 2-D grid extent around the model (and growth step, m). It bounds the
  // planner, too: 0.5 m leaves no room to drive around the outside of the walls.
  double grid_margin_m = 0.5;
  template <class V>
  void VisitFields(V& v) {
    v("resolution_m", resolution_m);
    v("prob_hit", prob_hit);
    v("prob_miss", prob_miss);
    v("clamp_min", clamp_min);
    v("clamp_max", clamp_max);
    v("seed_probability", seed_probability);
    v("ground_clearance_m", ground_clearance_m);
    v("robot_height_m", robot_height_m);
    v("floor_z_m", floor_z_m);
    v("min_range_m", min_range_m);
    v("max_range_m", max_range_m);
    v("ray_voxel_m", ray_voxel_m);
    v("exclude_components", exclude_components);
    v("seed_doors", seed_doors);
    v("grid_margin_m", grid_margin_m);
  }
  void Validate() const;
};

enum class ScanInsertStatus { kInserted, kNoPoints, kOriginOutOfMap };
const char* ToString(ScanInsertStatus s);

// What one sweep did, and what it cost.
struct ScanInsertStats {
  ScanInsertStatus status = ScanInsertStatus::kNoPoints;
  int points = 0;             // given
  int returns_used = 0;       // within [min_range_m, max_range_m] (plus capped ones)
  int hit_voxels = 0;         // distinct voxels hit
  int rays = 0;               // free-space rays cast
  long ray_steps = 0;         // voxels the rays crossed
  long ray_tested = 0;        // of those, tested against their column (the others were in skipped blocks)
  int ray_lookups = 0;        // of those, looked up in the octree (in an occupied column range)
  int newly_occupied = 0;     // voxels that turned occupied
  int cleared = 0;            // voxels that turned free
  int grid_cells_changed = 0; // obstacle cells of the 2-D grid that appeared or vanished
  double compute_ms = 0.0;    // CPU time of the insertion (this thread): the compute, whatever else runs
  double wall_ms = 0.0;       // wall time of the insertion
};

class OccupancyMap {
 public:
  // Seeds the map from `model` when given (the model is not kept). Throws
  // std::invalid_argument for bad params or an unknown excluded component.
  explicit OccupancyMap(const OccupancyMapParams& params, const common::BuildingModel* model = nullptr);
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  // One de-skewed sweep: the sensor origin and the points, both in the building
  // frame.
  ScanInsertStats InsertScan(const Eigen::Vector3d& p_building_sensor,
                             const std::vector<Eigen::Vector3f>& points_building);
  // The same with points in the sensor frame (e.g. localization::Deskew output).
  ScanInsertStats InsertScan(const common::Rigidd& T_building_sensor, const std::vector<Eigen::Vector3f>& points_sensor);

  // Hand-made maps (tests, operator input): every voxel whose centre lies in the
  // box is set to the clamping bound of occupied or free.
  void SetBox(const Eigen::AlignedBox3d& box_building_m, bool occupied);

  // The robot's own volume is free: sets free every occupied voxel in the
  // height band whose centre lies inside the footprint rectangle (as given,
  // margin included; callers pass the bare base) at the pose. A sweep can leave
  // cells there that no later ray clears: self-hits of a swinging arm that the
  // self-filter missed, returns of a jolt, a person who walked away through
  // the robot's blind spot. Returns the number of voxels cleared.
  int ClearFootprint(const Pose2& T_building_base, const FootprintParams& footprint);

  // Occupancy of the voxel containing p (unknown: false).
  bool VoxelOccupied(const Eigen::Vector3d& p_building_m) const;
  // The floor height the band of the column under (x, y) is measured from.
  double FloorHeight(double x_m, double y_m) const;

  // The 2-D obstacle grid of the current map; a new snapshot after every change.
  std::shared_ptr<const ObstacleGrid> Grid() const;
  // Increments whenever an obstacle cell appears or vanishes.
  std::uint64_t version() const { return version_; }

  const OccupancyMapParams& params() const { return params_; }
  // The octree, inner nodes brought up to date (updates touch leaves only).
  const octomap::OcTree& octree() const;
  std::size_t seeded_voxels() const { return seeded_voxels_; }
  double seed_ms() const { return seed_ms_; }
  int scans_inserted() const { return scans_; }

 private:
  struct Column {
    std::int32_t in_band = 0;       // occupied voxels in the height band
    std::uint16_t band_lo = 1, band_hi = 0;   // z keys of the band (inclusive)
    float floor_z_m = 0.f;
  };
  // The z keys of a column that rays test and clear, lo | hi << 16 (kNoOccupied:
  // none): from the band's lower bound (nothing below it is cleared, see above)
  // to the highest voxel ever occupied. Kept apart from Column so that the
  // rays' inner loop reads 4 bytes per column.
  static constexpr std::uint32_t kNoOccupied = 0x0000FFFFu;
  // The rays skip blocks of columns whose marked z slabs they miss (RayWalk):
  // block_slabs_ holds, per block (row-major), the slabs of its columns'
  // occupied ranges.
  void ExtendOccupiedRange(std::size_t column, std::uint16_t kz) {
    if (kz < columns_[column].band_lo) return;
    std::uint32_t& r = occupied_range_[column];
    const std::uint16_t lo = std::min<std::uint16_t>(r & 0xFFFF, kz), hi = std::max<std::uint16_t>(r >> 16, kz);
    r = lo | (static_cast<std::uint32_t>(hi) << 16);
    MarkBlock(column, lo, hi);
  }
  void MarkBlock(std::size_t column, int kz_lo, int kz_hi);
  void RebuildBlocks();
  ColumnBlocks Blocks() const;
  void InitColumns(int kx0, int ky0, int nx, int ny);
  long ColumnIndex(int kx, int ky) const;           // -1 outside
  std::size_t EnsureColumn(int kx, int ky);         // grows the grid
  void SetBand(Column& c, double floor_z) const;
  void RasterizeFloor(const common::BuildingModel& model, const std::vector<bool>& excluded);
  void Seed(const common::BuildingModel& model, const std::vector<bool>& excluded);
  void OnFlip(const octomap::OcTreeKey& key, bool now_occupied, ScanInsertStats* stats);

  OccupancyMapParams params_;
  // Invariant: never pruned, so that search() returns full-depth leaves that
  // updates may change in place; inner nodes are stale until octree() is read.
  mutable octomap::OcTree tree_;
  mutable bool inner_stale_ = false;
  int kx0_ = 0, ky0_ = 0, nx_ = 0, ny_ = 0;   // column keys covered: [kx0, kx0 + nx)
  std::vector<Column> columns_;
  std::vector<std::uint32_t> occupied_range_;
  int nbx_ = 0, z_base_ = 0;
  std::vector<std::uint64_t> block_slabs_;
  std::uint64_t version_ = 0;
  mutable std::uint64_t grid_version_ = ~0ull;
  mutable std::shared_ptr<const ObstacleGrid> grid_;
  std::size_t seeded_voxels_ = 0;
  double seed_ms_ = 0.0;
  int scans_ = 0;
  // Scratch of InsertScan, kept to avoid reallocation.
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;
};

}  // namespace waco::planning
