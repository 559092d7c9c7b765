#pragma once
// RayCaster: ray-triangle intersection over a static triangle mesh with Embree 3.
// Used by the stack against the as-planned model (HAL plane retrieval) and by the
// simulator against the as-built world (LiDAR, laser distance sensors).
//
// Embree works in single precision; every hit's range is recomputed in double
// against the hit triangle's plane, so ranges are exact to ~1e-9 m relative.
// Thread-safe for concurrent queries after construction.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

namespace waco::common {

class BuildingModel;

struct RayHit {
  double range_m = std::numeric_limits<double>::infinity();  // along the unit direction
  int triangle = -1;                                          // index into the mesh triangles
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();           // unit, by triangle winding
  bool Hit() const { return triangle >= 0; }
};

class RayCaster {
 public:
  RayCaster(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& triangles);
  explicit RayCaster(const BuildingModel& model);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Closest hit in (t_min, t_max) along origin + t * dir (dir unit), or nullopt.
  std::optional<RayHit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min = 0.0,
                             double t_max = std::numeric_limits<double>::infinity()) const;

  // A packet of up to 16 rays (the first `count`), each with its own origin.
  // Coherent packets (neighbouring directions) are much cheaper per ray.
  // Misses have triangle == -1.
  void Cast16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& dirs, int count,
              double t_min, double t_max, std::array<RayHit, 16>& hits) const;

  // The same packet without the double-precision refinement: Embree's float range
  // and the triangle index (-1 on a miss). For centimetre sensors in hot loops.
  void Cast16Fast(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& dirs,
                  int count, double t_min, double t_max, std::array<float, 16>& range_m,
                  std::array<int, 16>& triangle) const;

  int NumTriangles() const { return static_cast<int>(triangles_.size()); }
  // Unit normal of a triangle (by winding).
  const Eigen::Vector3d& Normal(int triangle) const { return normals_[triangle]; }

 private:
  void Build();
  RayHit Refine(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, unsigned prim) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<Eigen::Vector3d> normals_;
};

}  // namespace waco::common
