#pragma once
// ModelMap: the LiDAR localization map, a point cloud sampled area-uniformly from
// the as-planned building mesh, each point carrying its triangle's unit normal,
// with a k-d tree (nanoflann) for nearest-neighbour queries. Paper Sec. III-A.1.
//
// Junctions. Where two surfaces meet (floor and wall), a scan point's nearest
// sample is often on the other surface, and its residual is one-sided (wall
// points always lie above the floor). So every sample within
// `junction_radius_m` of a sample of another plane also carries that plane, and
// the matcher takes the plane the point fits best (`BestPlane`): a 1-NN query
// plus a few dot products (docs/localization.md).
//
// Nearest-neighbour queries go first to a uniform grid of `lookup_cell_m`
// cells over the samples: a sample closer than one cell to the query lies in
// the query's cell or a neighbouring one, so searching those 27 cells is exact
// for it; farther queries (rare in ICP's final iterations) fall back to the
// k-d tree. The samples are stored sorted by cell (x fastest), so the 27 cells
// are nine contiguous runs of memory (timings: docs/localization.md). Sample
// indices are therefore in cell order, not in the order of the mesh's
// triangles.
//
// Frame: building. Sampling is seeded, so a map is reproducible.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "waco/common/building_model.hpp"

namespace waco::localization {

struct ModelMapParams {
  double density_per_m2 = 100.0;   // samples per m^2 of mesh (~10 cm spacing, finer than the voxel-filtered scan)
  std::uint64_t seed = 1;          // of the sampling
  std::vector<std::string> exclude_components;   // not sampled, e.g. glazing the LiDAR sees through
  double junction_radius_m = 0.2;  // (m) ~2 sample spacings (see the header); 0: nearest sample's plane only
  // Cell edge of the lookup grid (m; see the header); 0: the k-d tree only.
  // Larger than the sample spacing, so most cells next to a surface hold a
  // sample. The grid is coarsened until it has at most `lookup_max_cells` cells.
  double lookup_cell_m = 0.15;
  double lookup_max_cells = 3.2e7;
  template <class V>
  void VisitFields(V& v) {
    v("density_per_m2", density_per_m2);
    v("seed", seed);
    v("exclude_components", exclude_components);
    v("junction_radius_m", junction_radius_m);
    v("lookup_cell_m", lookup_cell_m);
    v("lookup_max_cells", lookup_max_cells);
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
  // The same from the k-d tree alone (the reference the grid is tested against).
  bool NearestByTree(const Eigen::Vector3f& q, std::uint32_t& index, float& dist2) const;
  double lookup_cell_m() const { return cell_m_; }   // 0: no grid
  // Of sample i's own plane and the planes of other surfaces near it, the one q
  // is closest to: its point and unit normal, and q's signed distance from it.
  struct Plane {
    Eigen::Vector3f point, normal;
  };
  Plane BestPlane(std::uint32_t i, const Eigen::Vector3f& q) const;
  // Samples that carry other planes (near a junction), for tests.
  std::size_t junction_samples() const { return junction_samples_; }

 private:
  struct Tree;
  std::vector<Eigen::Vector3f> points_, normals_;
  std::unique_ptr<Tree> tree_;
  // Other planes near sample i: planes_[plane_begin_[i] .. plane_begin_[i + 1]).
  std::vector<std::uint32_t> plane_begin_;
  std::vector<Plane> planes_;
  std::size_t junction_samples_ = 0;
  // The lookup grid: samples of cell c are points_[cell_begin_[c] .. cell_begin_[c + 1])
  // (BuildGrid sorts the samples by cell).
  void BuildGrid(const ModelMapParams& params);
  float cell_m_ = 0.f, inv_cell_ = 0.f;
  Eigen::Vector3f grid_min_ = Eigen::Vector3f::Zero();
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::uint32_t> cell_begin_;
};

}  // namespace waco::localization
