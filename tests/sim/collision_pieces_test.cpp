// Collision pieces of building components (sim/collision_pieces.hpp): boxes stay
// one box, flat parts become slabs, lines are sensed only, walls with a door or a
// window are split into boxes that leave the opening free, a gable follows its
// slope within the stated resolution, and huge parts finish.

#include "waco/sim/collision_pieces.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "support/fixtures.hpp"
#include "waco/sim/mjcf_builder.hpp"
#include "waco/sim/physics.hpp"

namespace waco::sim {
namespace {

using common::BuildingModel;
using common::ComponentKind;
using Rule = PieceRule::Rule;

ComponentCollision Pieces(const BuildingModel& m, const CollisionParams& params = {}) {
  return BuildCollisionPieces(m, 0, params);
}

bool InsideBox(const CollisionPiece& p, const Eigen::Vector3d& x, double eps = 1e-9) {
  const Eigen::Vector3d l = p.T_world_piece.inverse() * x;
  return (l.cwiseAbs() - p.half_size_m).maxCoeff() <= eps;
}

int BoxesContaining(const ComponentCollision& c, const Eigen::Vector3d& x) {
  int n = 0;
  for (const auto& p : c.pieces) {
    EXPECT_TRUE(p.is_box);
    n += InsideBox(p, x) ? 1 : 0;
  }
  return n;
}

// A wall in the x-z plane, y in [0, t]: the union of convex polygons (counter-
// clockwise in (x, z), sharing vertices where they meet: no T-junctions),
// extruded along y as one closed, outward-wound mesh.
void AddExtrudedWall(BuildingModel& m, const std::string& name, const std::vector<Eigen::Vector2d>& xz,
                     const std::vector<std::vector<int>>& polys, double t) {
  const int n = static_cast<int>(xz.size());
  std::vector<Eigen::Vector3d> v;
  for (double y : {0.0, t})
    for (const auto& p : xz) v.emplace_back(p.x(), y, p.y());
  std::vector<Eigen::Vector3i> f;
  std::map<std::pair<int, int>, int> edges;   // directed edge -> uses
  for (const auto& poly : polys) {
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      f.emplace_back(poly[0], poly[k], poly[k + 1]);                     // front (y = 0): normal -y
      f.emplace_back(n + poly[0], n + poly[k + 1], n + poly[k]);         // back: normal +y
    }
    for (std::size_t k = 0; k < poly.size(); ++k) ++edges[{poly[k], poly[(k + 1) % poly.size()]}];
  }
  for (const auto& [e, uses] : edges) {
    if (edges.count({e.second, e.first})) continue;   // interior edge
    const int a = e.first, b = e.second;
    // Outward is to the right of a -> b in (x, z).
    f.emplace_back(a, n + a, n + b);
    f.emplace_back(a, n + b, b);
    const Eigen::Vector3d nrm = (v[f.back()[1]] - v[f.back()[0]]).cross(v[f.back()[2]] - v[f.back()[0]]);
    const Eigen::Vector2d d = xz[b] - xz[a];
    if (nrm.dot(Eigen::Vector3d(d.y(), 0.0, -d.x())) < 0) {
      std::swap(f[f.size() - 1][1], f[f.size() - 1][2]);
      std::swap(f[f.size() - 2][1], f[f.size() - 2][2]);
    }
  }
  m.AddComponent(name, ComponentKind::kWall, v, f);
}

// A rectilinear wall on the grid xs x zs (cells (i, k) solid unless listed as holes).
void AddGridWall(BuildingModel& m, const std::vector<double>& xs, const std::vector<double>& zs,
                 const std::vector<std::pair<int, int>>& holes, double t) {
  std::vector<Eigen::Vector2d> xz;
  const int nx = static_cast<int>(xs.size());
  for (double z : zs)
    for (double x : xs) xz.emplace_back(x, z);
  std::vector<std::vector<int>> polys;
  for (std::size_t k = 0; k + 1 < zs.size(); ++k)
    for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
      if (std::find(holes.begin(), holes.end(), std::make_pair(static_cast<int>(i), static_cast<int>(k))) !=
          holes.end())
        continue;
      const int a = static_cast<int>(i + nx * k);
      polys.push_back({a, a + 1, a + 1 + nx, a + nx});
    }
  AddExtrudedWall(m, "wall", xz, polys, t);
}

TEST(CollisionPieces, ABoxIsOneBox) {
  BuildingModel m;
  test::AddBox(m, "wall", ComponentKind::kWall, {0, 0, 0}, {4, 0.2, 3});
  const auto c = Pieces(m);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_TRUE(c.pieces[0].is_box);
  std::vector<double> half{c.pieces[0].half_size_m.x(), c.pieces[0].half_size_m.y(), c.pieces[0].half_size_m.z()};
  std::sort(half.begin(), half.end());
  EXPECT_NEAR(half[0], 0.1, 1e-12);
  EXPECT_NEAR(half[1], 1.5, 1e-12);
  EXPECT_NEAR(half[2], 2.0, 1e-12);
  EXPECT_TRUE(c.pieces[0].T_world_piece.translation().isApprox(Eigen::Vector3d(2, 0.1, 1.5), 1e-12));
  ASSERT_EQ(c.rules.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kBox);
  EXPECT_EQ(c.rules[0].pieces, 1);
}

TEST(CollisionPieces, AZeroThicknessQuadIsAThinSlab) {
  // A 1.2 m x 2 m pane in the plane x = 3, tilted 10 deg about z.
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d o(3, 1, 0.5);
  std::vector<Eigen::Vector3d> v{o + Rz * Eigen::Vector3d(0, 0, 0), o + Rz * Eigen::Vector3d(0, 1.2, 0),
                                 o + Rz * Eigen::Vector3d(0, 1.2, 2), o + Rz * Eigen::Vector3d(0, 0, 2)};
  BuildingModel m;
  m.AddComponent("window_pane", ComponentKind::kWindow, v, {{0, 1, 2}, {0, 2, 3}});
  const auto c = Pieces(m);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kThin);
  EXPECT_NE(c.rules[0].detail.find("10.0 mm slab"), std::string::npos) << c.rules[0].detail;
  const CollisionPiece& p = c.pieces[0];
  ASSERT_TRUE(p.is_box);
  std::vector<double> half{p.half_size_m.x(), p.half_size_m.y(), p.half_size_m.z()};
  std::sort(half.begin(), half.end());
  EXPECT_NEAR(half[0], 0.005, 1e-9);
  EXPECT_NEAR(half[1], 0.6, 1e-9);
  EXPECT_NEAR(half[2], 1.0, 1e-9);
  EXPECT_TRUE(p.T_world_piece.translation().isApprox(o + Rz * Eigen::Vector3d(0, 0.6, 1.0), 1e-9));
  // The thin axis is the pane's normal.
  const Eigen::Vector3d normal = Rz * Eigen::Vector3d::UnitX();
  int thin = 0;
  p.half_size_m.minCoeff(&thin);
  EXPECT_NEAR(std::abs(p.T_world_piece.linear().col(thin).dot(normal)), 1.0, 1e-9);
  EXPECT_TRUE(InsideBox(p, o + Rz * Eigen::Vector3d(0.0049, 0.1, 0.1)));
  EXPECT_FALSE(InsideBox(p, o + Rz * Eigen::Vector3d(0.0051, 0.1, 0.1)));
}

TEST(CollisionPieces, AThinTriangleIsAPrismOverItsOutline) {
  BuildingModel m;
  m.AddComponent("plate", ComponentKind::kPlate, {{0, 0, 1}, {2, 0, 1}, {0, 1, 1}}, {{0, 1, 2}});
  const auto c = Pieces(m);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kThin);
  const CollisionPiece& p = c.pieces[0];
  EXPECT_FALSE(p.is_box);
  ASSERT_EQ(p.vertices.size(), 6u);   // the triangle at z = 1 +- 5 mm
  for (const auto& v : p.vertices) EXPECT_NEAR(std::abs((p.T_world_piece * v).z() - 1.0), 0.005, 1e-12);
  // A closed, outward-wound prism: volume = area x thickness.
  double vol = 0;
  for (const auto& f : p.faces) vol += p.vertices[f[0]].dot(p.vertices[f[1]].cross(p.vertices[f[2]])) / 6.0;
  EXPECT_NEAR(vol, 1.0 * 0.01, 1e-12);
}

TEST(CollisionPieces, ALineIsSensedOnly) {
  BuildingModel m;
  m.AddComponent("cable", ComponentKind::kOther, {{0, 0, 1}, {1, 1, 1}, {3, 3, 1}}, {{0, 1, 2}});
  const auto c = Pieces(m);
  EXPECT_TRUE(c.pieces.empty());
  ASSERT_EQ(c.rules.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kSensedOnly);
  EXPECT_EQ(c.rules[0].pieces, 0);
  EXPECT_NE(c.rules[0].detail.find("line"), std::string::npos) << c.rules[0].detail;
}

// 4 m x 3 m x 0.2 m, a 1 m x 2.1 m door from the floor at x 1.5..2.5.
TEST(CollisionPieces, AWallWithADoorLeavesTheDoorwayFree) {
  BuildingModel m;
  AddGridWall(m, {0, 1.5, 2.5, 4}, {0, 2.1, 3}, {{1, 0}}, 0.2);
  ASSERT_EQ(m.ConnectedPieces(0).size(), 1u) << "the wall is one connected mesh";
  const auto c = Pieces(m);
  EXPECT_EQ(c.rules[0].rule, Rule::kSplit) << c.rules[0].detail;
  EXPECT_EQ(c.pieces.size(), 3u);   // two jambs and the lintel
  double vol = 0;
  for (const auto& p : c.pieces) vol += 8 * p.half_size_m.prod();
  EXPECT_NEAR(std::abs(vol), (12.0 - 2.1) * 0.2, 1e-9);
  // Every point of the doorway is free; every point of the wall is in a box.
  for (double x = 0.005; x < 4; x += 0.05)
    for (double z = 0.005; z < 3; z += 0.05)
      for (double y : {0.001, 0.1, 0.199}) {
        const bool door = x > 1.5 && x < 2.5 && z < 2.1;
        EXPECT_EQ(BoxesContaining(c, {x, y, z}) > 0, !door) << x << " " << y << " " << z;
      }
  EXPECT_EQ(BoxesContaining(c, {2.0, -0.001, 1.0}), 0);
  EXPECT_EQ(BoxesContaining(c, {1.0, 0.201, 1.0}), 0);
  EXPECT_EQ(BoxesContaining(c, {1.0, 0.1, 3.001}), 0);
}

// The same wall turned 30 deg about z, 120 m from the origin (as IFC coordinates
// are), and wound inward: the same three boxes.
TEST(CollisionPieces, ATurnedInwardWoundWallWithADoorIsThreeBoxes) {
  BuildingModel plain;
  AddGridWall(plain, {0, 1.5, 2.5, 4}, {0, 2.1, 3}, {{1, 0}}, 0.2);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(120.0, -80.0, 12.0));
  T.rotate(Eigen::AngleAxisd(30 * M_PI / 180, Eigen::Vector3d::UnitZ()));
  std::vector<Eigen::Vector3d> v;
  for (const auto& p : plain.vertices()) v.push_back(T * p);
  std::vector<Eigen::Vector3i> f;
  for (const auto& t : plain.triangles()) f.emplace_back(t[0], t[2], t[1]);
  BuildingModel m;
  m.AddComponent("wall", ComponentKind::kWall, v, f);
  const auto c = Pieces(m);
  EXPECT_EQ(c.rules[0].rule, Rule::kSplit) << c.rules[0].detail;
  EXPECT_EQ(c.pieces.size(), 3u);
  for (double x = 0.005; x < 4; x += 0.05)
    for (double z = 0.005; z < 3; z += 0.05) {
      const bool door = x > 1.5 && x < 2.5 && z < 2.1;
      EXPECT_EQ(BoxesContaining(c, T * Eigen::Vector3d(x, 0.1, z)) > 0, !door) << x << " " << z;
    }
}

// assimp's IFC importer leaves walls with openings open: top and reveal faces
// missing in part or meeting the front faces at T-junctions. Closed along the
// wall's normal is enough: here only the front and back faces are left.
TEST(CollisionPieces, AWallWithADoorAndOnlyItsFrontAndBackFacesIsThreeBoxes) {
  BuildingModel full;
  AddGridWall(full, {0, 1.5, 2.5, 4}, {0, 2.1, 3}, {{1, 0}}, 0.2);
  std::vector<Eigen::Vector3i> f;
  for (int t = 0; t < static_cast<int>(full.triangles().size()); ++t)
    if (std::abs(full.TriangleNormal(t).y()) > 0.5) f.push_back(full.triangles()[t]);
  BuildingModel m;
  m.AddComponent("wall", ComponentKind::kWall, full.vertices(), f);
  ASSERT_EQ(m.ConnectedPieces(0).size(), 2u) << "front and back";
  // Joined into one part by a single reveal face (the door's west jamb).
  std::vector<Eigen::Vector3i> g = f;
  for (int t = 0; t < static_cast<int>(full.triangles().size()); ++t) {
    const Eigen::Vector3d c = (full.vertices()[full.triangles()[t][0]] + full.vertices()[full.triangles()[t][1]] +
                               full.vertices()[full.triangles()[t][2]]) / 3.0;
    if (std::abs(full.TriangleNormal(t).x()) > 0.5 && std::abs(c.x() - 1.5) < 1e-9) g.push_back(full.triangles()[t]);
  }
  BuildingModel joined;
  joined.AddComponent("wall", ComponentKind::kWall, full.vertices(), g);
  ASSERT_EQ(joined.ConnectedPieces(0).size(), 1u);
  const auto c = Pieces(joined);
  EXPECT_EQ(c.rules[0].rule, Rule::kSplit) << c.rules[0].detail;
  EXPECT_NE(c.rules[0].detail.find("not closed"), std::string::npos) << c.rules[0].detail;
  EXPECT_EQ(c.pieces.size(), 3u);
  for (double x = 0.005; x < 4; x += 0.05)
    for (double z = 0.005; z < 3; z += 0.05) {
      const bool door = x > 1.5 && x < 2.5 && z < 2.1;
      EXPECT_EQ(BoxesContaining(c, {x, 0.1, z}) > 0, !door) << x << " " << z;
    }
  // Each face alone is a flat part: a thin slab.
  const auto sheets = Pieces(m);
  ASSERT_EQ(sheets.rules.size(), 2u);
  EXPECT_EQ(sheets.rules[0].rule, Rule::kThin);
}

TEST(CollisionPieces, AWallWithAWindowIsFourBoxes) {
  BuildingModel m;
  AddGridWall(m, {0, 1.2, 2.8, 4}, {0, 0.9, 2.1, 3}, {{1, 1}}, 0.25);
  const auto c = Pieces(m);
  EXPECT_EQ(c.rules[0].rule, Rule::kSplit) << c.rules[0].detail;
  EXPECT_EQ(c.pieces.size(), 4u);
  for (double x = 0.01; x < 4; x += 0.1)
    for (double z = 0.01; z < 3; z += 0.1) {
      const bool window = x > 1.2 && x < 2.8 && z > 0.9 && z < 2.1;
      EXPECT_EQ(BoxesContaining(c, {x, 0.125, z}) > 0, !window) << x << " " << z;
    }
}

// A gable wall 8 m wide: eaves at 3 m, ridge at 5 m (x = 4).
double GableTop(double x) { return 3.0 + 2.0 * (1.0 - std::abs(x - 4.0) / 4.0); }

void AddGable(BuildingModel& m, bool door) {
  const std::vector<double> xs{0, 1.5, 2.5, 4, 8};
  std::vector<Eigen::Vector2d> xz;
  auto id = [&](double x, double z) {
    for (std::size_t i = 0; i < xz.size(); ++i)
      if ((xz[i] - Eigen::Vector2d(x, z)).norm() < 1e-12) return static_cast<int>(i);
    xz.emplace_back(x, z);
    return static_cast<int>(xz.size()) - 1;
  };
  std::vector<std::vector<int>> polys;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double x0 = xs[i], x1 = xs[i + 1];
    if (!door || i != 1) polys.push_back({id(x0, 0), id(x1, 0), id(x1, 2.1), id(x0, 2.1)});
    polys.push_back({id(x0, 2.1), id(x1, 2.1), id(x1, 3), id(x0, 3)});
    std::vector<int> top{id(x0, 3), id(x1, 3)};
    if (GableTop(x1) > 3) top.push_back(id(x1, GableTop(x1)));
    if (GableTop(x0) > 3) top.push_back(id(x0, GableTop(x0)));
    polys.push_back(top);
  }
  AddExtrudedWall(m, "gable", xz, polys, 0.3);
}

TEST(CollisionPieces, AGableWithADoorFollowsItsSlopeWithinTheResolution) {
  BuildingModel m;
  AddGable(m, true);
  const CollisionParams params;
  const auto c = Pieces(m, params);
  EXPECT_EQ(c.rules[0].rule, Rule::kSplit) << c.rules[0].detail;
  EXPECT_LT(c.pieces.size(), 80u);
  std::printf("gable with a door: %zu boxes\n", c.pieces.size());
  const double r = params.split_resolution_m;
  int checked = 0;
  for (double x = 0.013; x < 8; x += 0.05)
    for (double z = 0.013; z < 5; z += 0.05) {
      const bool door = x > 1.5 && x < 2.5 && z < 2.1;
      const double top = GableTop(x);
      // Within r (measured vertically, slope 1:2) of the slope either answer is right.
      if (std::abs(z - top) < r) continue;
      const bool solid = !door && z < top;
      EXPECT_EQ(BoxesContaining(c, {x, 0.15, z}) > 0, solid) << x << " " << z;
      ++checked;
    }
  EXPECT_GT(checked, 10000);
}

TEST(CollisionPieces, AGableWithoutOpeningsKeepsItsExactHull) {
  BuildingModel m;
  AddGable(m, false);
  const auto c = Pieces(m);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kHull) << "convex: its hull is exact";
  EXPECT_FALSE(c.pieces[0].is_box);
}

// A torus (ring radius 1 m, tube 0.1 m) of 200k triangles: closed, concave and
// slab-like, but far too fine to split: its hull, quickly.
TEST(CollisionPieces, A200kTrianglePartFinishes) {
  constexpr int kU = 500, kV = 200;   // 2 x 500 x 200 triangles
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < kU; ++i)
    for (int j = 0; j < kV; ++j) {
      const double a = 2 * M_PI * i / kU, b = 2 * M_PI * j / kV;
      v.emplace_back((1 + 0.1 * std::cos(b)) * std::cos(a), (1 + 0.1 * std::cos(b)) * std::sin(a), 0.1 * std::sin(b));
    }
  for (int i = 0; i < kU; ++i)
    for (int j = 0; j < kV; ++j) {
      const int p = i * kV + j, q = ((i + 1) % kU) * kV + j, r = ((i + 1) % kU) * kV + (j + 1) % kV,
                s = i * kV + (j + 1) % kV;
      f.emplace_back(p, q, r);
      f.emplace_back(p, r, s);
    }
  BuildingModel m;
  m.AddComponent("ring", ComponentKind::kFurniture, v, f);
  const auto t0 = std::chrono::steady_clock::now();
  const auto c = Pieces(m);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("200k-triangle torus: %.3f s\n", s);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kHull);
  EXPECT_NE(c.rules[0].detail.find("split_max_cells"), std::string::npos) << c.rules[0].detail;
  EXPECT_EQ(c.pieces[0].vertices.size(), v.size());
}

// A wall with a door whose faces are tessellated on a 4 cm grid (26k
// triangles): still the three boxes.
TEST(CollisionPieces, AFinelyTessellatedWallWithADoorIsThreeBoxes) {
  std::vector<double> xs, zs;
  for (int i = 0; i <= 100; ++i) xs.push_back(0.04 * i);
  for (int k = 0; k <= 75; ++k) zs.push_back(0.04 * k);
  std::vector<std::pair<int, int>> holes;
  for (int i = 0; i < 100; ++i)
    for (int k = 0; k < 75; ++k) {
      const double x = 0.04 * (i + 0.5), z = 0.04 * (k + 0.5);
      if (x > 1.52 && x < 2.52 && z < 2.12) holes.emplace_back(i, k);
    }
  BuildingModel m;
  AddGridWall(m, xs, zs, holes, 0.2);
  const auto t0 = std::chrono::steady_clock::now();
  const auto c = Pieces(m);
  std::printf("%zu-triangle wall with a door: %.3f s\n", m.triangles().size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  EXPECT_EQ(c.rules[0].rule, Rule::kSplit) << c.rules[0].detail;
  EXPECT_EQ(c.pieces.size(), 3u);
  EXPECT_EQ(BoxesContaining(c, {2.0, 0.1, 1.0}), 0);
  EXPECT_EQ(BoxesContaining(c, {1.0, 0.1, 1.0}), 1);
}

TEST(CollisionPieces, AFinelyTessellatedBoxIsOneBox) {
  // Each face of a 2 x 1 x 0.5 box as 4 triangles around its centre.
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  const Eigen::Vector3d half(1, 0.5, 0.25);
  for (int axis = 0; axis < 3; ++axis)
    for (double sgn : {-1.0, 1.0}) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      auto corner = [&](double sa, double sb) {
        Eigen::Vector3d p;
        p[axis] = sgn * half[axis];
        p[a] = sa * half[a];
        p[b] = sb * half[b];
        return p;
      };
      auto id = [&](const Eigen::Vector3d& p) {
        for (std::size_t i = 0; i < v.size(); ++i)
          if ((v[i] - p).norm() < 1e-12) return static_cast<int>(i);
        v.push_back(p);
        return static_cast<int>(v.size()) - 1;
      };
      const int c = id(corner(0, 0));
      const int q[4] = {id(corner(-1, -1)), id(corner(1, -1)), id(corner(1, 1)), id(corner(-1, 1))};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3i t(c, q[k], q[(k + 1) % 4]);
        const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
        if (n[axis] * sgn < 0) std::swap(t[1], t[2]);
        f.push_back(t);
      }
    }
  BuildingModel m;
  m.AddComponent("slab", ComponentKind::kFloor, v, f);
  const auto c = Pieces(m);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kBox);
  EXPECT_NEAR(8 * c.pieces[0].half_size_m.prod(), 1.0, 1e-12);
}

TEST(CollisionPieces, AnOpenPartIsItsHull) {
  BuildingModel m;
  // A box without its top: not closed.
  test::AddBox(m, "tray", ComponentKind::kOther, {0, 0, 0}, {1, 1, 0.3});
  BuildingModel open;
  std::vector<Eigen::Vector3i> f(m.triangles().begin(), m.triangles().end());
  f.erase(f.begin() + 2, f.begin() + 4);   // quad {4, 5, 7, 6}: z = hi
  open.AddComponent("tray", ComponentKind::kOther, m.vertices(), f);
  const auto c = Pieces(open);
  ASSERT_EQ(c.pieces.size(), 1u);
  EXPECT_EQ(c.rules[0].rule, Rule::kHull);
  EXPECT_EQ(c.pieces[0].vertices.size(), 8u);
}

TEST(CollisionPieces, ErrorsNameTheComponent) {
  CollisionParams bad;
  bad.thin_collision_thickness_m = 0.0;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  try {
    std::vector<int> tris{0};
    BuildingModel nan;
    nan.AddComponent("bad", ComponentKind::kOther, {{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}}, {{0, 1, 2}});
    nan.mutable_components()[0].global_id = "2O2Fr$t4X7Zf8NOew3FLOH";
    BuildPartPieces(nan, 0, tris, 0, CollisionParams{});
    FAIL() << "a NaN vertex was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad (2O2Fr$t4X7Zf8NOew3FLOH)"), std::string::npos) << e.what();
  }
}

// AsBuiltWorld collides by these rules and lists them per part.
TEST(CollisionPieces, TheAsBuiltWorldListsTheRulePerPart) {
  sim::Site site = test::BoxRoomSite(6, 5, 3);
  AddGridWall(site.model, {0, 1.5, 2.5, 4}, {0, 2.1, 3}, {{1, 0}}, 0.2);   // named "wall"
  site.model.AddComponent("pane", ComponentKind::kWindow, {{5, 1, 1}, {5, 2, 1}, {5, 2, 2}, {5, 1, 2}},
                          {{0, 1, 2}, {0, 2, 3}});
  site.model.AddComponent("cable", ComponentKind::kOther, {{1, 4, 2.5}, {2, 4, 2.5}, {3, 4, 2.5}}, {{0, 1, 2}});
  const AsBuiltWorld w(site, AsBuiltSpec{}, 1);
  std::map<std::string, std::pair<Rule, int>> by_name;
  for (const auto& r : w.piece_rules()) by_name[r.component] = {r.rule, r.pieces};
  EXPECT_EQ(by_name["floor"], std::make_pair(Rule::kBox, 1));
  EXPECT_EQ(by_name["wall"], std::make_pair(Rule::kSplit, 3));
  EXPECT_EQ(by_name["pane"], std::make_pair(Rule::kThin, 1));
  EXPECT_EQ(by_name["cable"], std::make_pair(Rule::kSensedOnly, 0));
  EXPECT_EQ(w.pieces().size(), 6u + 3u + 1u);
  int total = 0;
  for (const auto& r : w.piece_rules()) total += r.pieces;
  EXPECT_EQ(total, static_cast<int>(w.pieces().size()));
  // Rays see the pane itself, not its slab.
  const auto hit = w.Cast({4.0, 1.5, 1.5}, {1, 0, 0}, 0.0, 0.0, 10.0, false);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->planar_range_m, 1.0, 1e-9);
  CollisionParams bad;
  bad.split_fill_ratio = 1.5;
  EXPECT_THROW(AsBuiltWorld(site, AsBuiltSpec{}, 1, bad), std::invalid_argument);
}

// What MuJoCo failed on (a flat pane's hull) now compiles: a thin box, a thin
// prism, a hull and split boxes in one model, stepped without a warning.
TEST(CollisionPieces, MujocoCompilesEveryRule) {
  sim::Site site = test::BoxRoomSite(8, 6, 3);
  AddGridWall(site.model, {0, 1.5, 2.5, 4}, {0, 2.1, 3}, {{1, 0}}, 0.2);
  site.model.AddComponent("pane", ComponentKind::kWindow, {{7, 1, 1}, {7, 2, 1}, {7, 2, 2}, {7, 1, 2}},
                          {{0, 1, 2}, {0, 2, 3}});
  site.model.AddComponent("plate", ComponentKind::kPlate, {{5, 4, 1}, {6, 4, 1}, {5, 5, 1}}, {{0, 1, 2}});
  // A pyramid without its base: open, collided as its hull.
  site.model.AddComponent("hood", ComponentKind::kOther, {{5, 1, 0}, {6, 1, 0}, {6, 2, 0}, {5, 2, 0}, {5.5, 1.5, 0.5}},
                          {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
  const AsBuiltWorld w(site, AsBuiltSpec{}, 1);
  std::map<Rule, int> rules;
  for (const auto& r : w.piece_rules()) ++rules[r.rule];
  EXPECT_EQ(rules[Rule::kThin], 2);
  EXPECT_EQ(rules[Rule::kHull], 1);
  EXPECT_EQ(rules[Rule::kSplit], 1);
  const int warnings = MujocoWarningCount();
  Physics physics(BuildMjcf(test::Robot(), test::Drives(), w, PhysicsParams{}).xml);
  physics.ResetBase(6.0, 3.0, 0.3, 0.0, StartPose{}.arm_q_rad);
  for (int i = 0; i < 50; ++i) physics.Step();
  EXPECT_EQ(MujocoWarningCount(), warnings) << LastMujocoWarning();
}

// The shipped hall is boxes only, one per object, as before the rules existed.
TEST(CollisionPieces, TheHallIsBoxes) {
  const auto w = test::HallWorld();
  int boxes = 0;
  for (const auto& p : w->pieces()) boxes += p.is_box ? 1 : 0;
  EXPECT_EQ(boxes, static_cast<int>(w->pieces().size()));
  EXPECT_EQ(w->pieces().size(), 24u);
  for (const auto& r : w->piece_rules()) EXPECT_EQ(r.rule, Rule::kBox) << r.component << ": " << r.detail;
}

}  // namespace
}  // namespace waco::sim
