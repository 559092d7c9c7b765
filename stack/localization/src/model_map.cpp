#include "waco/localization/model_map.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "waco/common/config.hpp"
#include "waco/common/random.hpp"

namespace waco::localization {

void ModelMapParams::Validate() const {
  common::RequireInRange(density_per_m2, 1.0, 1e5, "density_per_m2");
  common::RequireInRange(junction_radius_m, 0.0, 1.0, "junction_radius_m");
  common::RequireInRange(lookup_cell_m, 0.0, 5.0, "lookup_cell_m");
  common::RequireInRange(lookup_max_cells, 1.0, 1e9, "lookup_max_cells");
}

struct ModelMap::Tree {
  struct Adaptor {
    const std::vector<Eigen::Vector3f>* pts;
    std::size_t kdtree_get_point_count() const { return pts->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, 3>;
  Adaptor adaptor;
  Index index;
  explicit Tree(const std::vector<Eigen::Vector3f>* pts)
      : adaptor{pts}, index(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    index.buildIndex();
  }
};

ModelMap::ModelMap(const common::BuildingModel& model, const ModelMapParams& params) {
  params.Validate();
  common::Rng rng(params.seed, "localization.map");
  std::vector<bool> excluded(model.components().size(), false);
  for (const auto& name : params.exclude_components) excluded[model.ComponentIndex(name)] = true;
  for (std::size_t t = 0; t < model.triangles().size(); ++t) {
    if (excluded[model.triangle_component()[t]]) continue;
    const double area = model.TriangleArea(static_cast<int>(t));
    if (area <= 0) continue;
    // Stochastic rounding keeps the expected density exact on small triangles.
    const double expected = area * params.density_per_m2;
    const int n = static_cast<int>(std::floor(expected + rng.Uniform()));
    const auto& tri = model.triangles()[t];
    const Eigen::Vector3d& a = model.vertices()[tri[0]];
    const Eigen::Vector3d& b = model.vertices()[tri[1]];
    const Eigen::Vector3d& c = model.vertices()[tri[2]];
    const Eigen::Vector3f normal = model.TriangleNormal(static_cast<int>(t)).cast<float>();
    for (int k = 0; k < n; ++k) {
      // Uniform on the triangle: sqrt-warped barycentrics.
      const double r1 = std::sqrt(rng.Uniform()), r2 = rng.Uniform();
      const Eigen::Vector3d p = (1 - r1) * a + r1 * (1 - r2) * b + r1 * r2 * c;
      points_.push_back(p.cast<float>());
      normals_.push_back(normal);
    }
  }
  BuildGrid(params);
  tree_ = std::make_unique<Tree>(&points_);
  // Planes of other surfaces near each sample. Parallel planes count as other
  // when offset by more than a step (a slab edge); the same plane with its
  // normal flipped (the hidden underside of a wall on the floor) does not.
  constexpr float kSameNormal = 0.9848f;   // cos 10 deg
  constexpr float kSameOffset_m = 0.005f;
  plane_begin_.assign(points_.size() + 1, 0);
  if (params.junction_radius_m > 0.0) {
    const float r2 = static_cast<float>(params.junction_radius_m * params.junction_radius_m);
    std::vector<std::pair<std::uint32_t, float>> found;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      plane_begin_[i] = static_cast<std::uint32_t>(planes_.size());
      found.clear();
      tree_->index.radiusSearch(points_[i].data(), r2, found, nanoflann::SearchParams(10, 0.f, false));
      const Eigen::Vector3f& ni = normals_[i];
      for (const auto& hit : found) {
        const std::uint32_t j = hit.first;   // a plain variable: C++17 lambdas cannot capture a structured binding
        const Eigen::Vector3f& nj = normals_[j];
        auto same_plane = [&](const Eigen::Vector3f& n, const Eigen::Vector3f& p) {
          return std::abs(n.dot(nj)) > kSameNormal && std::abs(n.dot(points_[j] - p)) < kSameOffset_m;
        };
        if (same_plane(ni, points_[i])) continue;
        bool known = false;
        for (std::size_t k = plane_begin_[i]; k < planes_.size() && !known; ++k)
          known = same_plane(planes_[k].normal, planes_[k].point);
        if (!known) planes_.push_back({points_[j], nj});
      }
      junction_samples_ += planes_.size() > plane_begin_[i];
    }
  }
  plane_begin_[points_.size()] = static_cast<std::uint32_t>(planes_.size());
}

void ModelMap::BuildGrid(const ModelMapParams& params) {
  if (params.lookup_cell_m <= 0.0 || points_.empty()) return;
  Eigen::Vector3f lo = points_.front(), hi = points_.front();
  for (const auto& p : points_) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  double cell = params.lookup_cell_m;
  auto cells = [&](double c) {
    const Eigen::Vector3d n = ((hi - lo).cast<double>() / c).array().floor() + 1.0;
    return n.prod();
  };
  while (cells(cell) > params.lookup_max_cells) cell *= 1.25;
  cell_m_ = static_cast<float>(cell);
  inv_cell_ = static_cast<float>(1.0 / cell);
  grid_min_ = lo;
  nx_ = static_cast<int>(std::floor((hi.x() - lo.x()) * inv_cell_)) + 1;
  ny_ = static_cast<int>(std::floor((hi.y() - lo.y()) * inv_cell_)) + 1;
  nz_ = static_cast<int>(std::floor((hi.z() - lo.z()) * inv_cell_)) + 1;
  const std::size_t n_cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  auto cell_of = [&](const Eigen::Vector3f& p) {
    const int ix = std::min(nx_ - 1, static_cast<int>((p.x() - lo.x()) * inv_cell_));
    const int iy = std::min(ny_ - 1, static_cast<int>((p.y() - lo.y()) * inv_cell_));
    const int iz = std::min(nz_ - 1, static_cast<int>((p.z() - lo.z()) * inv_cell_));
    return (static_cast<std::size_t>(iz) * ny_ + iy) * nx_ + ix;
  };
  // Counting sort of the samples themselves by cell (x fastest): a query's
  // block is then nine contiguous runs of memory, and samples near each other
  // in space are near each other in memory for the tree and the planes too.
  cell_begin_.assign(n_cells + 1, 0);
  for (const auto& p : points_) ++cell_begin_[cell_of(p) + 1];
  for (std::size_t c = 0; c < n_cells; ++c) cell_begin_[c + 1] += cell_begin_[c];
  std::vector<std::uint32_t> fill(cell_begin_.begin(), cell_begin_.end() - 1);
  std::vector<Eigen::Vector3f> points(points_.size()), normals(normals_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::uint32_t k = fill[cell_of(points_[i])]++;
    points[k] = points_[i];
    normals[k] = normals_[i];
  }
  points_.swap(points);
  normals_.swap(normals);
}

ModelMap::Plane ModelMap::BestPlane(std::uint32_t i, const Eigen::Vector3f& q) const {
  Plane best{points_[i], normals_[i]};
  float best_r = std::abs(best.normal.dot(q - best.point));
  for (std::uint32_t k = plane_begin_[i]; k < plane_begin_[i + 1]; ++k) {
    const float r = std::abs(planes_[k].normal.dot(q - planes_[k].point));
    if (r < best_r) {
      best_r = r;
      best = planes_[k];
    }
  }
  return best;
}

ModelMap::~ModelMap() = default;

bool ModelMap::Nearest(const Eigen::Vector3f& q, std::uint32_t& index, float& dist2) const {
  if (points_.empty()) return false;
  if (cell_m_ > 0.f) {
    const Eigen::Vector3f u = (q - grid_min_) * inv_cell_;
    // Inside the grid, one cell of margin kept on each side.
    if (u.x() >= 0.f && u.y() >= 0.f && u.z() >= 0.f && u.x() < nx_ && u.y() < ny_ && u.z() < nz_) {
      const int ix = static_cast<int>(u.x()), iy = static_cast<int>(u.y()), iz = static_cast<int>(u.z());
      float best = std::numeric_limits<float>::infinity();
      std::uint32_t best_i = 0;
      for (int z = std::max(0, iz - 1); z <= std::min(nz_ - 1, iz + 1); ++z)
        for (int y = std::max(0, iy - 1); y <= std::min(ny_ - 1, iy + 1); ++y) {
          // Three cells of a row are one contiguous run of samples. (Skipping the
          // cells that cannot beat the best so far measured slower than this.)
          const std::size_t row = (static_cast<std::size_t>(z) * ny_ + y) * nx_;
          const std::uint32_t b = cell_begin_[row + std::max(0, ix - 1)];
          const std::uint32_t e = cell_begin_[row + std::min(nx_ - 1, ix + 1) + 1];
          for (std::uint32_t i = b; i < e; ++i) {
            const float d2 = (points_[i] - q).squaredNorm();
            if (d2 < best) {
              best = d2;
              best_i = i;
            }
          }
        }
      // Exact when nearer than a cell: any closer sample would be in the block
      // (a hair less than a cell, for the rounding of the cell indices).
      const float exact_m = 0.999f * cell_m_;
      if (best < exact_m * exact_m) {
        index = best_i;
        dist2 = best;
        return true;
      }
    }
  }
  return NearestByTree(q, index, dist2);
}

bool ModelMap::NearestByTree(const Eigen::Vector3f& q, std::uint32_t& index, float& dist2) const {
  if (points_.empty()) return false;
  nanoflann::KNNResultSet<float, std::uint32_t> result(1);
  result.init(&index, &dist2);
  tree_->index.findNeighbors(result, q.data(), nanoflann::SearchParams(10));
  return result.size() == 1;
}

}  // namespace waco::localization
