// RayWalk: the full walk is the face-connected chain of voxels the segment
// crosses (checked against dense sampling of the segment), ties step the lower
// axis first, and block skipping visits a subsequence of the full walk that
// keeps every voxel in a marked slab of its block.

#include "waco/planning/ray_walk.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "waco/common/random.hpp"

namespace waco::planning {
namespace {

constexpr double kRes = 0.05;
constexpr int kOffset = 32768;

using Key = std::array<int, 3>;

Key KeyOf(const Eigen::Vector3d& p) {
  Key k;
  for (int a = 0; a < 3; ++a) k[a] = static_cast<int>(std::floor(p[a] / kRes)) + kOffset;
  return k;
}

RaySegment Segment(const Eigen::Vector3d& o, const Eigen::Vector3d& e, bool visit_end = true) {
  RaySegment s;
  s.from = KeyOf(o);
  s.to = KeyOf(e);
  s.o_m = o;
  s.dir_m = e - o;
  s.resolution_m = kRes;
  s.key_offset = kOffset;
  s.visit_end = visit_end;
  return s;
}

std::vector<Key> Walk(const RaySegment& s, const ColumnBlocks* blocks, long* total = nullptr) {
  std::vector<Key> out;
  const long n = RayWalk(s).Walk(blocks, [&](int x, int y, int z) { out.push_back({x, y, z}); });
  if (total) *total = n;
  return out;
}

int L1(const Key& a, const Key& b) { return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]); }

Eigen::Vector3d RandomPoint(common::Rng& rng, double half_extent_m) {
  return {rng.Uniform(-half_extent_m, half_extent_m), rng.Uniform(-half_extent_m, half_extent_m),
          rng.Uniform(-1.0, 3.0)};
}

TEST(RayWalk, FullWalkIsTheFaceConnectedChainOfCrossedVoxels) {
  common::Rng rng(7, "ray_walk.full");
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d o = RandomPoint(rng, 4.0), e = RandomPoint(rng, 4.0);
    const RaySegment s = Segment(o, e);
    long total = 0;
    const std::vector<Key> w = Walk(s, nullptr, &total);
    ASSERT_EQ(static_cast<long>(w.size()), total);
    ASSERT_EQ(static_cast<int>(w.size()), L1(s.from, s.to) + 1) << "trial " << trial;
    EXPECT_EQ(w.front(), s.from);
    EXPECT_EQ(w.back(), s.to);
    for (std::size_t i = 1; i < w.size(); ++i) ASSERT_EQ(L1(w[i - 1], w[i]), 1) << "trial " << trial << " step " << i;
    // Every voxel a dense sampling of the segment falls in is on the walk
    // (samples within 1e-9 of a voxel face are left out: either side is right).
    const std::set<Key> on_walk(w.begin(), w.end());
    const int samples = 20000;
    for (int i = 0; i <= samples; ++i) {
      const Eigen::Vector3d p = o + (e - o) * (static_cast<double>(i) / samples);
      bool near_face = false;
      for (int a = 0; a < 3; ++a) {
        const double f = p[a] / kRes - std::floor(p[a] / kRes);
        near_face |= f < 1e-7 || f > 1 - 1e-7;
      }
      if (!near_face) {
        ASSERT_TRUE(on_walk.count(KeyOf(p))) << "trial " << trial << " sample " << i;
      }
    }
  }
}

TEST(RayWalk, EndVoxelIsLeftOutOnRequestAndTiesStepXFirst) {
  const Eigen::Vector3d o(0.025, 0.025, 0.025), e(0.525, 0.525, 0.025);   // through voxel corners
  const std::vector<Key> with_end = Walk(Segment(o, e, true), nullptr);
  const std::vector<Key> without = Walk(Segment(o, e, false), nullptr);
  ASSERT_EQ(with_end.size(), without.size() + 1);
  EXPECT_EQ(with_end.back(), KeyOf(e));
  for (std::size_t i = 0; i < without.size(); ++i) EXPECT_EQ(without[i], with_end[i]);
  ASSERT_GE(with_end.size(), 3u);
  EXPECT_EQ(with_end[1][0], with_end[0][0] + 1) << "x steps first at a tie";
  EXPECT_EQ(with_end[1][1], with_end[0][1]);
  EXPECT_EQ(with_end[2][1], with_end[0][1] + 1);
  // A segment inside one voxel is that voxel.
  EXPECT_EQ(Walk(Segment(o, o + Eigen::Vector3d(0.01, 0.0, 0.0)), nullptr).size(), 1u);
}

// Blocks of 4 x 4 columns over 64 x 64 columns around the origin, z slabs of
// 4 keys from 20 keys below the origin, each block marked at random.
struct RandomBlocks {
  ColumnBlocks g;
  std::vector<std::uint64_t> slabs;
  RandomBlocks(common::Rng& rng, double p_marked_slab) {
    g.kx0 = g.ky0 = kOffset - 32;
    g.nx = g.ny = 64;
    g.block_shift = 2;
    g.nbx = 16;
    g.z_base = kOffset - 20;
    g.slab_shift = 2;
    slabs.assign(16 * 16, 0);
    for (auto& m : slabs)
      for (int j = 0; j < 64; ++j)
        if (rng.Uniform(0.0, 1.0) < p_marked_slab) m |= 1ull << j;
    g.slabs = slabs.data();
  }
  bool Marked(const Key& k) const {
    const unsigned ix = static_cast<unsigned>(k[0] - g.kx0), iy = static_cast<unsigned>(k[1] - g.ky0);
    if (ix >= static_cast<unsigned>(g.nx) || iy >= static_cast<unsigned>(g.ny)) return true;   // outside: all visited
    return (slabs[(iy >> g.block_shift) * g.nbx + (ix >> g.block_shift)] >> g.Slab(k[2])) & 1u;
  }
};

TEST(RayWalk, SkippingVisitsASubsequenceWithEveryMarkedVoxel) {
  common::Rng rng(11, "ray_walk.skip");
  long full_voxels = 0, visited_voxels = 0;
  for (double p_marked : {0.0, 0.05, 0.3, 1.0}) {
    for (int trial = 0; trial < 300; ++trial) {
      const RandomBlocks blocks(rng, p_marked);
      // Rays from inside the grid (1.6 m) to anywhere, some beyond it.
      const Eigen::Vector3d o = RandomPoint(rng, 1.5), e = RandomPoint(rng, 2.5);
      const RaySegment s = Segment(o, e, trial % 2 == 0);
      long total_full = 0, total_skip = 0;
      const std::vector<Key> full = Walk(s, nullptr, &total_full);
      const std::vector<Key> skip = Walk(s, &blocks.g, &total_skip);
      ASSERT_EQ(total_full, total_skip);
      std::size_t j = 0;
      for (const Key& k : full) {
        if (j < skip.size() && skip[j] == k) {
          ++j;
        } else {
          ASSERT_FALSE(blocks.Marked(k)) << "p " << p_marked << " trial " << trial << ": a marked voxel was skipped";
        }
      }
      ASSERT_EQ(j, skip.size()) << "p " << p_marked << " trial " << trial << ": not a subsequence of the full walk";
      if (p_marked == 1.0) {
        ASSERT_EQ(skip, full);
      }
      full_voxels += static_cast<long>(full.size());
      visited_voxels += static_cast<long>(skip.size());
    }
  }
  EXPECT_LT(visited_voxels, full_voxels / 2) << "the blocks skip nothing";
}

}  // namespace
}  // namespace waco::planning
