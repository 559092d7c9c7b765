#pragma once
// ModelMap: the LiDAR localization map, a point cloud sampled area-uniformly from
// the as-planned building mesh, each point carrying its triangle's unit normal,
// with a k-d tree (nanoflann) for nearest-neighbour queries. Paper Sec. III-A.1.
//
// Frame: building. Sampling is seeded, so a map is reproducible.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "waco/common/building_model.hpp"

namespace waco::localization {

struct ModelMapParams {
  double density_per_m2 = 100.0;   // ~10 cm spacing, finer than the scan after voxel downsampling
  std::uint64_t seed = 1;
  std::vector<std::string> exclude_components;   // e.g. glazing the LiDAR sees through
  template <class V>
  void VisitFields(V& v) {
    v("density_per_m2", density_per_m2);
    v("seed", seed);
    v("exclude_components", exclude_components);
  }
  void Validate() const;
};

class ModelMap {
 public:
  ModelMap(const common::BuildingModel& model, const ModelMapParams& params);
  ~ModelMap();
  ModelMap(const ModelMap&) = delete;
  ModelMap& operator=(const ModelMap&) = delete;

  std::size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const std::vector<Eigen::Vector3f>& normals() const { return normals_; }

  // Nearest map point to q; false if the map is empty. dist2 in m^2.
  bool Nearest(const Eigen::Vector3f& q, std::uint32_t& index, float& dist2) const;

 private:
  struct Tree;
  std::vector<Eigen::Vector3f> points_, normals_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace waco::localization
