#pragma once
// RayWalk: the voxels a segment crosses, in order, by the 3-D DDA of Amanatides
// and Woo in OctoMap key space, with whole blocks of voxel columns skipped when
// nothing in them can matter to the caller.
//
// The walk starts in the voxel `from` (which contains the segment's start o) and
// steps one face at a time towards the voxel `to` (which contains its end). At a
// tie between axes the lower axis steps first (x, then y, then z). An axis whose
// direction component is below 1e-12 m never steps. The crossing times are
// computed as t_first + n * t_delta (never accumulated), so a walk can jump
// over many voxels in O(1) and land exactly where stepping would have.
//
// Skipping. The caller's columns (x, y keys) are grouped in square blocks of
// 2^block_shift columns a side, and each block carries a 64-bit mask of the
// z slabs (2^slab_shift keys each, from z_base; keys below and above clamp to
// the first and last slab) that hold anything of interest in any of its
// columns. While the walk is in a block, it checks whether the z keys it will
// visit there before it leaves the block fall in a marked slab; if not, it
// jumps to the first voxel outside the block without visiting those in
// between. Visited voxels are therefore a subset of the full walk, in the same
// order, that contains every voxel in a marked slab of its block; the caller
// applies its exact per-column test to them. Outside the blocks' grid every
// voxel is visited.
//
// Pure: no state beyond the walk; any thread.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <utility>

namespace waco::planning {

// A grid of column blocks over the columns [kx0, kx0 + nx) x [ky0, ky0 + ny).
struct ColumnBlocks {
  int kx0 = 0, ky0 = 0;        // key of the first column
  int nx = 0, ny = 0;          // columns
  int block_shift = 3;         // blocks of 8 x 8 columns
  int nbx = 0;                 // blocks per row: (nx + 2^shift - 1) >> shift
  int z_base = 0;              // z key of the first slab's lowest voxel
  int slab_shift = 2;          // slabs of 4 z keys
  const std::uint64_t* slabs = nullptr;   // per block, row-major: bit j = slab j marked

  int Slab(int kz) const {
    const int j = (kz - z_base) >> slab_shift;   // arithmetic shift: floor
    return j < 0 ? 0 : (j > 63 ? 63 : j);
  }
  // The slabs of the z keys between z0 and z1 (either order).
  std::uint64_t SlabMask(int z0, int z1) const {
    int a = Slab(z0), b = Slab(z1);
    if (a > b) std::swap(a, b);
    return (~0ull >> (63 - b)) & (~0ull << a);
  }
};

struct RaySegment {
  std::array<int, 3> from{}, to{};   // voxel keys of the start and the end
  Eigen::Vector3d o_m = Eigen::Vector3d::Zero();     // start point (m)
  Eigen::Vector3d dir_m = Eigen::Vector3d::Zero();   // end point less start point (m)
  double resolution_m = 0.05;
  int key_offset = 32768;   // key of the voxel whose lower corner is the origin
  bool visit_end = true;    // whether the end voxel is visited
};

class RayWalk {
 public:
  explicit RayWalk(const RaySegment& s) {
    for (int a = 0; a < 3; ++a) {
      k_[a] = s.from[a];
      const int dk = s.to[a] - s.from[a];
      step_[a] = dk > 0 ? 1 : -1;
      taken_[a] = 0;
      left_[a] = dk < 0 ? -dk : dk;
      if (dk == 0 || (s.dir_m[a] < 1e-12 && s.dir_m[a] > -1e-12)) {
        left_[a] = 0;
        t_first_[a] = t_delta_[a] = kInf;
      } else {
        t_first_[a] = ((s.from[a] - s.key_offset + (step_[a] > 0 ? 1 : 0)) * s.resolution_m - s.o_m[a]) / s.dir_m[a];
        t_delta_[a] = s.resolution_m / (s.dir_m[a] < 0 ? -s.dir_m[a] : s.dir_m[a]);
      }
      next_[a] = left_[a] > 0 ? t_first_[a] : kInf;
    }
    visits_left_ = left_[0] + left_[1] + left_[2] + (s.visit_end ? 1 : 0);
  }

  // Calls visit(kx, ky, kz) for the voxels of the walk, skipping blocks as
  // described above (blocks: nullptr visits every voxel). Returns the number
  // of voxels the full walk has (visited or skipped).
  template <class Visit>
  long Walk(const ColumnBlocks* blocks, Visit&& visit) {
    const long total = visits_left_;
    long until_check = 0;   // steps until the walk leaves the block last checked
    while (visits_left_ > 0) {
      if (blocks && until_check == 0) {
        const long b = BlockOf(*blocks);
        if (b < 0) {
          until_check = 1;   // outside the grid: look again after the next step
        } else {
          const Plan p = Check(*blocks, b);
          if (p.kind == Jump::kRayDone) break;
          if (p.kind == Jump::kJumped) continue;   // into another block, or onto the unvisited end
          until_check = p.steps;
        }
      }
      visit(k_[0], k_[1], k_[2]);
      --visits_left_;
      const int a = NextAxis();
      if (a < 0) break;
      StepAxis(a, 1);
      --until_check;
    }
    return total;
  }

 private:
  enum class Jump { kStay, kJumped, kRayDone };
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  double Crossing(int a, int n) const { return t_first_[a] + static_cast<double>(n) * t_delta_[a]; }
  // The axis of the next step (ties: x, then y, then z); -1 when none is left.
  // Exhausted axes have next_ = inf.
  int NextAxis() const {
    const double tx = next_[0], ty = next_[1], tz = next_[2];
    if (left_[0] > 0 && tx <= ty && tx <= tz) return 0;
    if (left_[1] > 0 && ty <= tz) return 1;
    if (left_[2] > 0) return 2;
    if (left_[0] > 0) return 0;
    return left_[1] > 0 ? 1 : -1;
  }
  void StepAxis(int a, int n) {
    k_[a] += step_[a] * n;
    left_[a] -= n;
    taken_[a] += n;
    next_[a] = left_[a] > 0 ? Crossing(a, taken_[a]) : kInf;
  }
  // Steps of axis a still to come whose crossing is before t (at t too when
  // `inclusive`): the division's guess corrected against the exact products.
  int StepsBefore(int a, double t, bool inclusive) const {
    auto before = [&](int n) { return inclusive ? Crossing(a, n) <= t : Crossing(a, n) < t; };
    if (left_[a] == 0 || !before(taken_[a])) return 0;   // the common case: none
    const double guess = (t - t_first_[a]) / t_delta_[a];
    const int end = taken_[a] + left_[a];
    int n = taken_[a];
    if (guess > n) n = guess < end ? static_cast<int>(guess) : end;
    while (n > taken_[a] && !before(n - 1)) --n;
    while (n < end && before(n)) ++n;
    return n - taken_[a];
  }
  long BlockOf(const ColumnBlocks& g) const {
    const unsigned ix = static_cast<unsigned>(k_[0] - g.kx0), iy = static_cast<unsigned>(k_[1] - g.ky0);
    if (ix >= static_cast<unsigned>(g.nx) || iy >= static_cast<unsigned>(g.ny)) return -1;
    return static_cast<long>(iy >> g.block_shift) * g.nbx + static_cast<long>(ix >> g.block_shift);
  }
  // Steps, on axis a (x or y), from the current voxel to the first one past
  // the block's (or the grid's) edge.
  int StepsToLeave(const ColumnBlocks& g, int a) const {
    const int k0 = a == 0 ? g.kx0 : g.ky0, n = a == 0 ? g.nx : g.ny;
    const int i = k_[a] - k0, b = i >> g.block_shift;
    if (step_[a] > 0) return std::min((b + 1) << g.block_shift, n) - i;
    return i - (b << g.block_shift) + 1;
  }
  struct Plan {
    Jump kind;
    long steps;   // kStay: steps to the first voxel past the block (end in it: more than any walk has)
  };
  // Whether the walk may skip what is left of it in block b, and skips it.
  Plan Check(const ColumnBlocks& g, long b) {
    const std::uint64_t marked = g.slabs[b];
    const int dx = StepsToLeave(g, 0), dy = StepsToLeave(g, 1);
    const double tex = dx <= left_[0] ? Crossing(0, taken_[0] + dx - 1) : kInf;
    const double tey = dy <= left_[1] ? Crossing(1, taken_[1] + dy - 1) : kInf;
    if (tex == kInf && tey == kInf) {   // the walk ends in this block
      if (marked & g.SlabMask(k_[2], k_[2] + step_[2] * left_[2])) return {Jump::kStay, visits_left_ + 1};
      return {Jump::kRayDone, 0};
    }
    const int e = tex <= tey ? 0 : 1, other = 1 - e;
    const double te = e == 0 ? tex : tey;
    const int n_z = StepsBefore(2, te, false);
    const int n_other = StepsBefore(other, te, /*inclusive=*/other < e);
    const int n_e = e == 0 ? dx : dy;
    if (marked & g.SlabMask(k_[2], k_[2] + step_[2] * n_z)) return {Jump::kStay, n_e + n_other + n_z};
    StepAxis(e, n_e);
    StepAxis(other, n_other);
    StepAxis(2, n_z);
    visits_left_ -= n_e + n_other + n_z;
    return {Jump::kJumped, 0};
  }

  int k_[3], step_[3], left_[3], taken_[3];
  double t_first_[3], t_delta_[3], next_[3];
  long visits_left_ = 0;
};

}  // namespace waco::planning
