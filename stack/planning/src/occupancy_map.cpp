#include "waco/planning/occupancy_map.hpp"

#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/planning/ray_walk.hpp"

namespace waco::planning {

void OccupancyMapParams::Validate() const {
  common::RequireInRange(resolution_m, 0.01, 1.0, "resolution_m");
  common::RequireInRange(prob_hit, 0.5 + 1e-6, 1.0 - 1e-6, "prob_hit");
  common::RequireInRange(prob_miss, 1e-6, 0.5 - 1e-6, "prob_miss");
  common::RequireInRange(clamp_min, 1e-6, 0.5 - 1e-6, "clamp_min");
  common::RequireInRange(clamp_max, 0.5 + 1e-6, 1.0 - 1e-6, "clamp_max");
  common::RequireInRange(seed_probability, 0.5 + 1e-6, 1.0 - 1e-6, "seed_probability");
  common::RequireInRange(ground_clearance_m, 0.0, 1.0, "ground_clearance_m");
  common::RequireInRange(robot_height_m, 0.1, 10.0, "robot_height_m");
  if (!(robot_height_m > ground_clearance_m + resolution_m))
    throw std::invalid_argument("robot_height_m must exceed ground_clearance_m by at least one voxel");
  if (!std::isfinite(floor_z_m)) throw std::invalid_argument("floor_z_m must be finite");
  common::RequireNonNegative(min_range_m, "min_range_m");
  if (!(max_range_m > min_range_m) || max_range_m > 200.0)
    throw std::invalid_argument("max_range_m = " + std::to_string(max_range_m) + ": must exceed min_range_m, at most 200");
  common::RequireInRange(ray_voxel_m, resolution_m, 5.0, "ray_voxel_m");
  common::RequireInRange(grid_margin_m, 0.0, 100.0, "grid_margin_m");
}

const char* ToString(ScanInsertStatus s) {
  switch (s) {
    case ScanInsertStatus::kInserted: return "inserted";
    case ScanInsertStatus::kNoPoints: return "no_points";
    case ScanInsertStatus::kOriginOutOfMap: return "origin_out_of_map";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;

// CPU time of the calling thread (ms).
double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

constexpr int kKeyOffset = 32768;   // octomap's tree_max_val at depth 16
// Ray skipping (RayWalk): blocks of 2^kBlockShift columns a side, z slabs of
// 2^kSlabShift voxels (docs/performance.md has the measured choice).
constexpr int kBlockShift = 5, kSlabShift = 2;

std::uint64_t Pack(const octomap::OcTreeKey& k) {
  return static_cast<std::uint64_t>(k[0]) | (static_cast<std::uint64_t>(k[1]) << 16) |
         (static_cast<std::uint64_t>(k[2]) << 32);
}
octomap::OcTreeKey Unpack(std::uint64_t p) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p & 0xFFFF), static_cast<octomap::key_type>((p >> 16) & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 32) & 0xFFFF));
}

// OctoMap's coordToKeyChecked for one point, inline (the library's is an
// out-of-line call per point): the same arithmetic, so the same keys.
// inv_res = 1 / resolution, as the tree computes it.
bool PackedKey(const Eigen::Vector3d& p, double inv_res, std::uint64_t* packed) {
  std::uint64_t out = 0;
  for (int a = 0; a < 3; ++a) {
    const int k = static_cast<int>(std::floor(inv_res * p[a])) + kKeyOffset;
    if (k < 0 || k >= 2 * kKeyOffset) return false;
    out |= static_cast<std::uint64_t>(k) << (16 * a);
  }
  *packed = out;
  return true;
}

// An open-addressing set of 64-bit keys for the per-sweep deduplication (the
// std::unordered_set of OctoMap's KeySet costs several ms per sweep here).
class KeySet64 {
 public:
  void Reset(std::size_t expected) {
    std::size_t cap = 1024;
    while (cap < 2 * expected) cap <<= 1;
    if (table_.size() != cap) {
      table_.assign(cap, kEmpty);
    } else {
      std::fill(table_.begin(), table_.end(), kEmpty);
    }
    mask_ = cap - 1;
    keys_.clear();
  }
  bool Insert(std::uint64_t k) {
    if (2 * (keys_.size() + 1) > table_.size()) Grow();
    std::size_t i = Find(k);
    if (table_[i] == k) return false;
    table_[i] = k;
    keys_.push_back(k);
    return true;
  }
  bool Contains(std::uint64_t k) const { return !table_.empty() && table_[Find(k)] == k; }
  const std::vector<std::uint64_t>& keys() const { return keys_; }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;
  std::size_t Find(std::uint64_t k) const {
    std::size_t i = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
    while (table_[i] != kEmpty && table_[i] != k) i = (i + 1) & mask_;
    return i;
  }
  void Grow() {
    std::vector<std::uint64_t> keys = keys_;
    table_.assign(std::max<std::size_t>(1024, table_.size() * 2), kEmpty);
    mask_ = table_.size() - 1;
    keys_.clear();
    for (std::uint64_t k : keys) Insert(k);
  }
  std::vector<std::uint64_t> table_;
  std::vector<std::uint64_t> keys_;
  std::size_t mask_ = 0;
};

// Per-cell choice of one ray end: key -> (point index, priority); the entry with
// the highest priority wins. Priorities are a hash of the point index and the
// sweep: every return of a cell gets its turn over successive sweeps (keeping
// the first in firing order would cast the same rays every sweep: the VLP-16
// starts each revolution at the same azimuth).
class KeyPick {
 public:
  void Reset(std::size_t expected) {
    std::size_t cap = 1024;
    while (cap < 2 * expected) cap <<= 1;
    keys_.assign(cap, kEmpty);
    value_.resize(cap);
    mask_ = cap - 1;
    order_.clear();
  }
  void Offer(std::uint64_t k, std::uint32_t index, std::uint64_t priority) {
    if (2 * (order_.size() + 1) > keys_.size()) Grow();
    std::size_t i = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
    while (keys_[i] != kEmpty && keys_[i] != k) i = (i + 1) & mask_;
    if (keys_[i] == kEmpty) {
      keys_[i] = k;
      value_[i] = {index, priority};
      order_.push_back(i);
    } else if (priority > value_[i].second) {
      value_[i] = {index, priority};
    }
  }
  // Chosen point indices, in the order their cells first appeared.
  template <class F>
  void ForEachChosen(F&& f) const {
    for (std::size_t slot : order_) f(value_[slot].first);
  }
  std::size_t size() const { return order_.size(); }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;
  void Grow() {
    std::vector<std::uint64_t> keys;
    std::vector<std::pair<std::uint32_t, std::uint64_t>> values;
    for (std::size_t slot : order_) {
      keys.push_back(keys_[slot]);
      values.push_back(value_[slot]);
    }
    Reset(keys_.size());
    for (std::size_t i = 0; i < keys.size(); ++i) Offer(keys[i], values[i].first, values[i].second);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<std::pair<std::uint32_t, std::uint64_t>> value_;
  std::vector<std::size_t> order_;
  std::size_t mask_ = 0;
};

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Key -> leaf of the octree, for the voxels the scans have touched: one probe
// instead of a 16-level descent. Exact because the tree is never pruned (see
// the header): a leaf, once created, stays where it is for the map's life.
class NodeIndex {
 public:
  NodeIndex() { Reserve(1 << 15); }
  // Room for n leaves without growing (a growth rehashes every entry: tens of
  // milliseconds at a million).
  void Reserve(std::size_t n) {
    std::size_t cap = 1 << 16;
    while (cap < 2 * n) cap <<= 1;
    if (cap > keys_.size()) Rehash(cap);
  }
  // The leaf of key k, looked up in the tree (and remembered) on a first use;
  // nullptr for a voxel the tree does not have.
  octomap::OcTreeNode* Find(std::uint64_t k, const octomap::OcTree& tree) {
    std::size_t i = Slot(k);
    if (keys_[i] == k) return nodes_[i];
    octomap::OcTreeNode* node = tree.search(Unpack(k));
    if (node) Insert(k, node);
    return node;
  }
  void Insert(std::uint64_t k, octomap::OcTreeNode* node) {
    if (2 * (size_ + 1) > keys_.size()) Grow();
    const std::size_t i = Slot(k);
    if (keys_[i] != k) ++size_;
    keys_[i] = k;
    nodes_[i] = node;
  }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;
  std::size_t Slot(std::uint64_t k) const {
    std::size_t i = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
    while (keys_[i] != kEmpty && keys_[i] != k) i = (i + 1) & mask_;
    return i;
  }
  void Grow() { Rehash(2 * keys_.size()); }
  void Rehash(std::size_t cap) {
    std::vector<std::uint64_t> old_keys;
    std::vector<octomap::OcTreeNode*> old_nodes;
    old_keys.swap(keys_);
    old_nodes.swap(nodes_);
    keys_.assign(cap, kEmpty);
    nodes_.assign(cap, nullptr);
    mask_ = keys_.size() - 1;
    size_ = 0;
    for (std::size_t i = 0; i < old_keys.size(); ++i)
      if (old_keys[i] != kEmpty) Insert(old_keys[i], old_nodes[i]);
  }
  std::vector<std::uint64_t> keys_;
  std::vector<octomap::OcTreeNode*> nodes_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace

// Per-sweep scratch (kept to avoid reallocation) and the index of touched leaves.
struct OccupancyMap::Scratch {
  KeySet64 hits, lookups;
  std::array<std::uint64_t, 256> recent_hits;   // see InsertScan
  KeyPick ray_cells;
  std::vector<Eigen::Vector3d> candidates, ray_ends;
  std::vector<char> candidate_hit;
  std::vector<char> ray_end_hit;
  // The leaves the scans have touched (most hits of a static scene land on
  // the same voxels every sweep).
  NodeIndex nodes;
};

OccupancyMap::OccupancyMap(const OccupancyMapParams& params, const common::BuildingModel* model)
    : params_(params), tree_(params.resolution_m), scratch_(std::make_unique<Scratch>()) {
  params_.Validate();
  tree_.setProbHit(params_.prob_hit);
  tree_.setProbMiss(params_.prob_miss);
  tree_.setClampingThresMin(params_.clamp_min);
  tree_.setClampingThresMax(params_.clamp_max);
  tree_.setOccupancyThres(0.5);
  if (!model) return;
  std::vector<bool> excluded(model->components().size(), false);
  for (const auto& name : params_.exclude_components) {
    const int c = model->FindComponent(name);
    if (c < 0) throw std::invalid_argument("exclude_components: no component '" + name + "' in " + model->source());
    excluded[c] = true;
  }
  for (std::size_t c = 0; c < model->components().size(); ++c)
    if (!params_.seed_doors && model->components()[c].kind == common::ComponentKind::kDoor) excluded[c] = true;
  const auto t0 = Clock::now();
  const Eigen::AlignedBox3d b = model->Bounds();
  const double m = params_.grid_margin_m;
  const int kx0 = static_cast<int>(tree_.coordToKey(b.min().x() - m));
  const int ky0 = static_cast<int>(tree_.coordToKey(b.min().y() - m));
  const int kx1 = static_cast<int>(tree_.coordToKey(b.max().x() + m));
  const int ky1 = static_cast<int>(tree_.coordToKey(b.max().y() + m));
  InitColumns(kx0, ky0, kx1 - kx0 + 1, ky1 - ky0 + 1);
  RasterizeFloor(*model, excluded);
  RebuildBlocks();   // the slabs start at the lowest band
  Seed(*model, excluded);
  seed_ms_ = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

OccupancyMap::~OccupancyMap() = default;

void OccupancyMap::SetBand(Column& c, double floor_z) const {
  const double res = params_.resolution_m;
  c.floor_z_m = static_cast<float>(floor_z);
  // Voxel centres: (k - offset + 0.5) * res.
  const double lo = std::floor((floor_z + params_.ground_clearance_m) / res - 0.5) + 1 + kKeyOffset;
  const double hi = std::floor((floor_z + params_.robot_height_m) / res - 0.5) + kKeyOffset;
  c.band_lo = static_cast<std::uint16_t>(std::clamp(lo, 0.0, 65535.0));
  c.band_hi = static_cast<std::uint16_t>(std::clamp(hi, 0.0, 65535.0));
}

void OccupancyMap::InitColumns(int kx0, int ky0, int nx, int ny) {
  kx0_ = kx0;
  ky0_ = ky0;
  nx_ = nx;
  ny_ = ny;
  columns_.assign(static_cast<std::size_t>(nx) * ny, Column{});
  occupied_range_.assign(columns_.size(), kNoOccupied);
  for (auto& c : columns_) SetBand(c, params_.floor_z_m);
  RebuildBlocks();
}

ColumnBlocks OccupancyMap::Blocks() const {
  ColumnBlocks g;
  g.kx0 = kx0_;
  g.ky0 = ky0_;
  g.nx = nx_;
  g.ny = ny_;
  g.block_shift = kBlockShift;
  g.nbx = nbx_;
  g.z_base = z_base_;
  g.slab_shift = kSlabShift;
  g.slabs = block_slabs_.data();
  return g;
}

void OccupancyMap::MarkBlock(std::size_t column, int kz_lo, int kz_hi) {
  const std::size_t ix = column % static_cast<std::size_t>(nx_), iy = column / static_cast<std::size_t>(nx_);
  block_slabs_[(iy >> kBlockShift) * static_cast<std::size_t>(nbx_) + (ix >> kBlockShift)] |=
      Blocks().SlabMask(kz_lo, kz_hi);
}

void OccupancyMap::RebuildBlocks() {
  const int side = 1 << kBlockShift;
  nbx_ = (nx_ + side - 1) >> kBlockShift;
  const int nby = (ny_ + side - 1) >> kBlockShift;
  // The slabs start at the lowest band: nothing below it is ever cleared.
  z_base_ = 0xFFFF;
  for (const Column& c : columns_) z_base_ = std::min<int>(z_base_, c.band_lo);
  block_slabs_.assign(static_cast<std::size_t>(nbx_) * nby, 0);
  for (std::size_t ci = 0; ci < occupied_range_.size(); ++ci) {
    const std::uint32_t r = occupied_range_[ci];
    if ((r & 0xFFFF) <= (r >> 16)) MarkBlock(ci, static_cast<int>(r & 0xFFFF), static_cast<int>(r >> 16));
  }
}

long OccupancyMap::ColumnIndex(int kx, int ky) const {
  const int ix = kx - kx0_, iy = ky - ky0_;
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return -1;
  return static_cast<long>(iy) * nx_ + ix;
}

std::size_t OccupancyMap::EnsureColumn(int kx, int ky) {
  const long existing = ColumnIndex(kx, ky);
  if (existing >= 0) return static_cast<std::size_t>(existing);
  // Grow by the margin beyond the requested column (at least 1 m), keeping the
  // old columns; new ones have the default floor.
  const int step = std::max(20, static_cast<int>(std::ceil(params_.grid_margin_m / params_.resolution_m)));
  int x0 = nx_ ? std::min(kx0_, kx - step) : kx - step, y0 = ny_ ? std::min(ky0_, ky - step) : ky - step;
  int x1 = nx_ ? std::max(kx0_ + nx_ - 1, kx + step) : kx + step;
  int y1 = ny_ ? std::max(ky0_ + ny_ - 1, ky + step) : ky + step;
  std::vector<Column> old;
  std::vector<std::uint32_t> old_range;
  old.swap(columns_);
  old_range.swap(occupied_range_);
  const int okx0 = kx0_, oky0 = ky0_, onx = nx_, ony = ny_;
  InitColumns(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  for (int iy = 0; iy < ony; ++iy)
    for (int ix = 0; ix < onx; ++ix) {
      const std::size_t to = static_cast<std::size_t>(ColumnIndex(okx0 + ix, oky0 + iy));
      columns_[to] = old[static_cast<std::size_t>(iy) * onx + ix];
      occupied_range_[to] = old_range[static_cast<std::size_t>(iy) * onx + ix];
    }
  RebuildBlocks();
  ++version_;   // the snapshot's extent changes
  return static_cast<std::size_t>(ColumnIndex(kx, ky));
}

void OccupancyMap::RasterizeFloor(const common::BuildingModel& model, const std::vector<bool>& excluded) {
  const double res = params_.resolution_m;
  std::vector<float> floor(columns_.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t t = 0; t < model.triangles().size(); ++t) {
    const int comp = model.triangle_component()[t];
    if (excluded[comp] || model.components()[comp].kind != common::ComponentKind::kFloor) continue;
    // Walking surfaces: near-horizontal faces; the top one wins below.
    if (std::abs(model.TriangleNormal(static_cast<int>(t)).z()) < 0.5) continue;
    const auto& tri = model.triangles()[t];
    const Eigen::Vector3d a = model.vertices()[tri[0]], b = model.vertices()[tri[1]], c = model.vertices()[tri[2]];
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-12) continue;
    const int kxa = tree_.coordToKey(std::min({a.x(), b.x(), c.x()})), kxb = tree_.coordToKey(std::max({a.x(), b.x(), c.x()}));
    const int kya = tree_.coordToKey(std::min({a.y(), b.y(), c.y()})), kyb = tree_.coordToKey(std::max({a.y(), b.y(), c.y()}));
    for (int ky = kya; ky <= kyb; ++ky) {
      for (int kx = kxa; kx <= kxb; ++kx) {
        const int ix = kx - kx0_, iy = ky - ky0_;
        if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) continue;
        const double px = (kx - kKeyOffset + 0.5) * res, py = (ky - kKeyOffset + 0.5) * res;
        const double u = ((px - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (py - a.y())) / det;
        const double v = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
        if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9) continue;
        const float z = static_cast<float>(a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()));
        float& f = floor[static_cast<std::size_t>(iy) * nx_ + ix];
        if (std::isnan(f) || z > f) f = z;
      }
    }
  }
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (!std::isnan(floor[i])) SetBand(columns_[i], floor[i]);
}

void OccupancyMap::Seed(const common::BuildingModel& model, const std::vector<bool>& excluded) {
  const double spacing = 0.5 * params_.resolution_m;
  KeySet64 keys;
  keys.Reset(1 << 20);
  for (std::size_t t = 0; t < model.triangles().size(); ++t) {
    if (excluded[model.triangle_component()[t]]) continue;
    const auto& tri = model.triangles()[t];
    Eigen::Vector3d v[3] = {model.vertices()[tri[0]], model.vertices()[tri[1]], model.vertices()[tri[2]]};
    // Lattice on the two shorter edges from the vertex between them:
    // a + i/ni (b - a) + j/nj (c - a) with i/ni + j/nj <= 1. Lattice neighbours
    // are at most `spacing` apart along both edges, so every point of the
    // triangle is within `spacing` (half a voxel) of a sample and no voxel the
    // surface crosses squarely is missed.
    int apex = 0;
    double longest = -1;
    for (int e = 0; e < 3; ++e) {
      const double len = (v[(e + 1) % 3] - v[(e + 2) % 3]).norm();   // edge opposite vertex e
      if (len > longest) {
        longest = len;
        apex = e;
      }
    }
    const Eigen::Vector3d a = v[apex], b = v[(apex + 1) % 3], c = v[(apex + 2) % 3];
    const int ni = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    const int nj = std::max(1, static_cast<int>(std::ceil((c - a).norm() / spacing)));
    std::uint64_t last = ~0ull;   // neighbours share a voxel about every other sample
    for (int i = 0; i <= ni; ++i) {
      const int jmax = static_cast<int>(std::floor(nj * (1.0 - double(i) / ni) + 1e-9));
      for (int j = 0; j <= jmax; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / ni) + (c - a) * (double(j) / nj);
        octomap::OcTreeKey k;
        if (!tree_.coordToKeyChecked(p.x(), p.y(), p.z(), k)) continue;
        const std::uint64_t pk = Pack(k);
        if (pk != last) keys.Insert(pk);
        last = pk;
      }
    }
  }
  // Keys come triangle by triangle, spatially coherent: octree insertion is
  // fastest in this order (a random order costs twice as much).
  const float logodds = octomap::logodds(params_.seed_probability);
  for (std::uint64_t p : keys.keys()) {
    const octomap::OcTreeKey k = Unpack(p);
    tree_.setNodeValue(k, logodds, /*lazy_eval=*/true);
    const std::size_t ci = EnsureColumn(k[0], k[1]);
    ExtendOccupiedRange(ci, k[2]);
    Column& c = columns_[ci];
    if (k[2] >= c.band_lo && k[2] <= c.band_hi) ++c.in_band;
  }
  // Never pruned (see the octree's invariant in the header): inner nodes only.
  tree_.updateInnerOccupancy();
  seeded_voxels_ = keys.keys().size();
  // Room for as many touched leaves as seeded ones: a drive touches fewer.
  scratch_->nodes.Reserve(seeded_voxels_);
  ++version_;
}

void OccupancyMap::OnFlip(const octomap::OcTreeKey& key, bool now_occupied, ScanInsertStats* stats) {
  const std::size_t ci = EnsureColumn(key[0], key[1]);
  Column& c = columns_[ci];
  if (now_occupied) {
    ExtendOccupiedRange(ci, key[2]);
    if (stats) ++stats->newly_occupied;
  } else if (stats) {
    ++stats->cleared;
  }
  if (key[2] < c.band_lo || key[2] > c.band_hi) return;
  const bool was = c.in_band > 0;
  c.in_band += now_occupied ? 1 : -1;
  if (c.in_band < 0) c.in_band = 0;   // cannot happen; keeps a bug from inverting the grid
  if (was != (c.in_band > 0)) {
    ++version_;
    if (stats) ++stats->grid_cells_changed;
  }
}

ScanInsertStats OccupancyMap::InsertScan(const common::Rigidd& T_building_sensor,
                                         const std::vector<Eigen::Vector3f>& points_sensor) {
  std::vector<Eigen::Vector3f> pts(points_sensor.size());
  const Eigen::Matrix3f R = T_building_sensor.R.cast<float>();
  const Eigen::Vector3f p = T_building_sensor.p.cast<float>();
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = R * points_sensor[i] + p;
  return InsertScan(T_building_sensor.p, pts);
}

// Longer than the project's 80 lines on purpose: one pass over a sweep's
// returns, rays and updates (the hot path, about 3 ms a sweep) whose per-sweep
// state lives in locals; split, it would go through members or long argument
// lists. The steps are marked by the comments inside.
ScanInsertStats OccupancyMap::InsertScan(const Eigen::Vector3d& o, const std::vector<Eigen::Vector3f>& points) {
  const auto t0 = Clock::now();
  const double cpu0 = ThreadCpuMs();
  ScanInsertStats st;
  st.points = static_cast<int>(points.size());
  octomap::OcTreeKey ko;
  if (!tree_.coordToKeyChecked(o.x(), o.y(), o.z(), ko)) {
    st.status = ScanInsertStatus::kOriginOutOfMap;
    return st;
  }
  Scratch& s = *scratch_;
  s.hits.Reset(points.size());
  s.ray_cells.Reset(points.size() / 4 + 16);
  s.candidates.clear();
  s.candidate_hit.clear();
  s.ray_ends.clear();
  s.ray_end_hit.clear();
  const double rmin = params_.min_range_m, rmax = params_.max_range_m, rv = params_.ray_voxel_m;
  const double inv_res = 1.0 / tree_.getResolution();
  s.recent_hits.fill(~0ull);
  // The ray cell grid moves by a low-discrepancy offset each sweep.
  const double j = static_cast<double>(scans_);
  const Eigen::Vector3d jitter(std::fmod(j * 0.6180339887, 1.0) * rv, std::fmod(j * 0.7548776662, 1.0) * rv,
                               std::fmod(j * 0.5698402910, 1.0) * rv);
  const std::uint64_t sweep_salt = SplitMix64(static_cast<std::uint64_t>(scans_) + 1);
  for (const Eigen::Vector3f& pf : points) {
    const Eigen::Vector3d pt = pf.cast<double>();
    const Eigen::Vector3d d = pt - o;
    const double r = d.norm();
    if (!(r >= rmin)) continue;   // also NaN
    const bool hit = r <= rmax;
    const Eigen::Vector3d e = hit ? pt : Eigen::Vector3d(o + d * (rmax / r));
    std::uint64_t pk;
    if (!PackedKey(e, inv_res, &pk)) continue;
    ++st.returns_used;
    // Neighbouring returns share voxels: a small direct-mapped filter of
    // recent keys spares most repeats the probe of the sweep's hit set.
    std::uint64_t& recent = s.recent_hits[(pk * 0x9E3779B97F4A7C15ull) >> 56];
    if (hit && recent != pk) {
      recent = pk;
      s.hits.Insert(pk);
    }
    const Eigen::Vector3d cell = ((e + jitter) / rv).array().floor();
    const std::uint64_t ck = (static_cast<std::uint64_t>(static_cast<std::int64_t>(cell.x()) & 0x1FFFFF)) |
                             (static_cast<std::uint64_t>(static_cast<std::int64_t>(cell.y()) & 0x1FFFFF) << 21) |
                             (static_cast<std::uint64_t>(static_cast<std::int64_t>(cell.z()) & 0x1FFFFF) << 42);
    const auto index = static_cast<std::uint32_t>(s.candidates.size());
    s.candidates.push_back(e);
    s.candidate_hit.push_back(hit);
    s.ray_cells.Offer(ck, index, SplitMix64(index ^ sweep_salt));
  }
  s.ray_cells.ForEachChosen([&](std::uint32_t i) {
    s.ray_ends.push_back(s.candidates[i]);
    s.ray_end_hit.push_back(s.candidate_hit[i]);
  });
  if (st.returns_used == 0) {
    st.compute_ms = ThreadCpuMs() - cpu0;
    st.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return st;
  }
  st.status = ScanInsertStatus::kInserted;
  st.hit_voxels = static_cast<int>(s.hits.keys().size());

  // Free space: the voxels each ray crosses (RayWalk), tested against their
  // column's range of clearable heights (4 bytes per column); only voxels in
  // that range are looked up in the octree. The walk jumps over blocks of
  // columns whose union range the ray misses, so free space costs little.
  s.lookups.Reset(4096);
  const std::uint32_t* range = occupied_range_.data();
  const unsigned unx = static_cast<unsigned>(nx_), uny = static_cast<unsigned>(ny_);
  const ColumnBlocks blocks = Blocks();
  RaySegment seg;
  seg.from = {ko[0], ko[1], ko[2]};
  seg.o_m = o;
  seg.resolution_m = params_.resolution_m;
  seg.key_offset = kKeyOffset;
  auto test = [&](int kx, int ky, int kz) {
    ++st.ray_tested;
    const unsigned ix = static_cast<unsigned>(kx - kx0_), iy = static_cast<unsigned>(ky - ky0_);
    if (ix >= unx || iy >= uny) return;
    const std::uint32_t rg = range[static_cast<std::size_t>(iy) * unx + ix];
    if (kz < static_cast<int>(rg & 0xFFFF) || kz > static_cast<int>(rg >> 16)) return;
    const std::uint64_t pk = static_cast<std::uint64_t>(kx) | (static_cast<std::uint64_t>(ky) << 16) |
                             (static_cast<std::uint64_t>(kz) << 32);
    if (!s.hits.Contains(pk)) s.lookups.Insert(pk);
  };
  for (std::size_t r = 0; r < s.ray_ends.size(); ++r) {
    const Eigen::Vector3d& e = s.ray_ends[r];
    std::uint64_t pe = 0;
    PackedKey(e, inv_res, &pe);   // in range: checked when the end was taken
    const octomap::OcTreeKey ke = Unpack(pe);
    seg.to = {ke[0], ke[1], ke[2]};
    seg.dir_m = e - o;
    // The end voxel is cleared only when the ray ends without a return.
    seg.visit_end = !s.ray_end_hit[r];
    ++st.rays;
    st.ray_steps += RayWalk(seg).Walk(&blocks, test);
  }
  st.ray_lookups = static_cast<int>(s.lookups.keys().size());
  // Updates in place on the leaves found (the tree is never pruned, so a found
  // node is a full-depth leaf); inner nodes are refreshed when octree() is read.
  const float miss = tree_.getProbMissLog(), hit = tree_.getProbHitLog();
  const float clamp_max = tree_.getClampingThresMaxLog();
  for (std::uint64_t pk : s.lookups.keys()) {
    octomap::OcTreeNode* node = s.nodes.Find(pk, tree_);
    if (!node || !tree_.isNodeOccupied(node)) continue;
    tree_.updateNodeLogOdds(node, miss);
    if (!tree_.isNodeOccupied(node)) OnFlip(Unpack(pk), false, &st);
  }
  // Endpoints last, so that a voxel both crossed and hit in this sweep is hit.
  for (std::uint64_t pk : s.hits.keys()) {
    octomap::OcTreeNode* node = s.nodes.Find(pk, tree_);
    if (node && node->getLogOdds() >= clamp_max) continue;   // at the clamp: a hit changes nothing
    const octomap::OcTreeKey k = Unpack(pk);
    const bool before = node && tree_.isNodeOccupied(node);
    if (node) {
      tree_.updateNodeLogOdds(node, hit);
    } else {
      node = tree_.updateNode(k, hit, /*lazy_eval=*/true);
      s.nodes.Insert(pk, node);
    }
    if (!before && tree_.isNodeOccupied(node)) OnFlip(k, true, &st);
  }
  inner_stale_ = true;
  ++scans_;
  st.compute_ms = ThreadCpuMs() - cpu0;
  st.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return st;
}

void OccupancyMap::SetBox(const Eigen::AlignedBox3d& box, bool occupied) {
  const double res = params_.resolution_m;
  octomap::OcTreeKey lo, hi;
  // Voxels whose centres lie inside: shrink by half a voxel before keying.
  const Eigen::Vector3d a = box.min().array() + 0.5 * res, b = box.max().array() - 0.5 * res;
  if (!(a.array() <= b.array() + 1e-9).all()) return;
  if (!tree_.coordToKeyChecked(a.x(), a.y(), a.z(), lo) || !tree_.coordToKeyChecked(b.x(), b.y(), b.z(), hi))
    throw std::invalid_argument("SetBox: box outside the octree's range");
  const float value = occupied ? tree_.getClampingThresMaxLog() : tree_.getClampingThresMinLog();
  for (int kz = lo[2]; kz <= hi[2]; ++kz)
    for (int ky = lo[1]; ky <= hi[1]; ++ky)
      for (int kx = lo[0]; kx <= hi[0]; ++kx) {
        const octomap::OcTreeKey k(static_cast<octomap::key_type>(kx), static_cast<octomap::key_type>(ky),
                                   static_cast<octomap::key_type>(kz));
        const octomap::OcTreeNode* node = tree_.search(k);
        const bool before = node && tree_.isNodeOccupied(node);
        if (!occupied && !node) continue;   // unknown is free already
        tree_.setNodeValue(k, value, /*lazy_eval=*/true);
        if (before != occupied) OnFlip(k, occupied, nullptr);
      }
  inner_stale_ = true;
}

int OccupancyMap::ClearFootprint(const Pose2& pose, const FootprintParams& fp) {
  const Eigen::Rotation2Dd R(pose.yaw_rad);
  const Eigen::Vector2d p(pose.x_m, pose.y_m);
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& c : fp.Corners()) box.extend(p + R * c);
  const float free_value = tree_.getClampingThresMinLog();
  int cleared = 0;
  const int kx_lo = tree_.coordToKey(box.min().x()), kx_hi = tree_.coordToKey(box.max().x());
  const int ky_lo = tree_.coordToKey(box.min().y()), ky_hi = tree_.coordToKey(box.max().y());
  for (int ky = ky_lo; ky <= ky_hi; ++ky)
    for (int kx = kx_lo; kx <= kx_hi; ++kx) {
      const long ci = ColumnIndex(kx, ky);
      if (ci < 0) continue;
      const std::uint32_t range = occupied_range_[static_cast<std::size_t>(ci)];
      if (range == kNoOccupied) continue;
      const Eigen::Vector2d centre(tree_.keyToCoord(static_cast<octomap::key_type>(kx)),
                                   tree_.keyToCoord(static_cast<octomap::key_type>(ky)));
      if (!fp.ContainsLocal(R.inverse() * (centre - p))) continue;
      const Column& col = columns_[static_cast<std::size_t>(ci)];
      const int lo = std::max<int>(range & 0xFFFF, col.band_lo), hi = std::min<int>(range >> 16, col.band_hi);
      for (int kz = lo; kz <= hi; ++kz) {
        const octomap::OcTreeKey k(static_cast<octomap::key_type>(kx), static_cast<octomap::key_type>(ky),
                                   static_cast<octomap::key_type>(kz));
        const octomap::OcTreeNode* node = tree_.search(k);
        if (!node || !tree_.isNodeOccupied(node)) continue;
        tree_.setNodeValue(k, free_value, /*lazy_eval=*/true);
        OnFlip(k, false, nullptr);
        ++cleared;
      }
    }
  if (cleared > 0) inner_stale_ = true;
  return cleared;
}

const octomap::OcTree& OccupancyMap::octree() const {
  if (inner_stale_) {
    tree_.updateInnerOccupancy();
    inner_stale_ = false;
  }
  return tree_;
}

bool OccupancyMap::VoxelOccupied(const Eigen::Vector3d& p) const {
  octomap::OcTreeKey k;
  if (!tree_.coordToKeyChecked(p.x(), p.y(), p.z(), k)) return false;
  const octomap::OcTreeNode* node = tree_.search(k);
  return node && tree_.isNodeOccupied(node);
}

double OccupancyMap::FloorHeight(double x_m, double y_m) const {
  const int kx = tree_.coordToKey(x_m), ky = tree_.coordToKey(y_m);
  const int ix = kx - kx0_, iy = ky - ky0_;
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return params_.floor_z_m;
  return columns_[static_cast<std::size_t>(iy) * nx_ + ix].floor_z_m;
}

std::shared_ptr<const ObstacleGrid> OccupancyMap::Grid() const {
  if (grid_ && grid_version_ == version_) return grid_;
  std::vector<std::uint8_t> cells(columns_.size());
  for (std::size_t i = 0; i < columns_.size(); ++i) cells[i] = columns_[i].in_band > 0 ? 1 : 0;
  const double res = params_.resolution_m;
  // An empty map (no model, nothing seen) has no extent: its origin is moot.
  const Eigen::Vector2d origin = nx_ > 0 ? Eigen::Vector2d((kx0_ - kKeyOffset) * res, (ky0_ - kKeyOffset) * res)
                                         : Eigen::Vector2d::Zero();
  grid_ = std::make_shared<const ObstacleGrid>(res, origin, nx_, ny_, std::move(cells));
  grid_version_ = version_;
  return grid_;
}

}  // namespace waco::planning
