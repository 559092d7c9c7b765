#include "waco/sim/collision_pieces.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "waco/common/config.hpp"

namespace waco::sim {

using common::BuildingModel;

void CollisionParams::Validate() const {
  common::RequireInRange(thin_part_m, 1e-6, 0.05, "thin_part_m");
  common::RequireInRange(thin_collision_thickness_m, 1e-3, 0.2, "thin_collision_thickness_m");
  if (thin_collision_thickness_m < thin_part_m)
    throw std::invalid_argument("thin_collision_thickness_m = " + std::to_string(thin_collision_thickness_m) +
                                ": must be at least thin_part_m (" + std::to_string(thin_part_m) + ")");
  common::RequireInRange(split_max_thickness_m, 0.0, 10.0, "split_max_thickness_m");
  common::RequireInRange(split_fill_ratio, 0.0, 1.0, "split_fill_ratio");
  common::RequireInRange(split_resolution_m, 1e-3, 10.0, "split_resolution_m");
  common::RequireInRange(split_merge_m, 1e-7, 0.05, "split_merge_m");
  if (split_max_cells < 1)
    throw std::invalid_argument("split_max_cells = " + std::to_string(split_max_cells) + ": must be >= 1");
  if (split_max_boxes < 1)
    throw std::invalid_argument("split_max_boxes = " + std::to_string(split_max_boxes) + ": must be >= 1");
}

const char* ToString(PieceRule::Rule rule) {
  switch (rule) {
    case PieceRule::Rule::kBox: return "box";
    case PieceRule::Rule::kHull: return "hull";
    case PieceRule::Rule::kThin: return "thin";
    case PieceRule::Rule::kSplit: return "split";
    case PieceRule::Rule::kSensedOnly: return "sensed_only";
  }
  return "hull";
}

bool FitBox(const BuildingModel& m, const std::vector<int>& tris, CollisionPiece& piece) {
  if (tris.size() != 12) return false;   // before anything else: a part of 300k triangles is no box
  std::vector<Eigen::Vector3d> pts;       // at most 36 points: the quadratic search is cheap
  for (int t : tris)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = m.vertices()[m.triangles()[t][k]];
      bool dup = false;
      for (const auto& q : pts) dup = dup || (q - p).squaredNorm() < 1e-14;   // 0.1 um
      if (!dup) pts.push_back(p);
    }
  if (pts.size() != 8) return false;
  std::vector<Eigen::Vector3d> axes;
  for (int t : tris) {
    Eigen::Vector3d n = m.TriangleNormal(t);
    bool known = false;
    for (const auto& a : axes) known = known || std::abs(std::abs(a.dot(n)) - 1.0) < 1e-6;
    if (!known) axes.push_back(n);
  }
  if (axes.size() != 3) return false;
  if (std::abs(axes[0].dot(axes[1])) > 1e-6 || std::abs(axes[0].dot(axes[2])) > 1e-6 ||
      std::abs(axes[1].dot(axes[2])) > 1e-6)
    return false;
  Eigen::Matrix3d R;
  R.col(0) = axes[0];
  R.col(1) = axes[1];
  R.col(2) = axes[0].cross(axes[1]);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = R.transpose() * p;
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  for (const auto& p : pts) {
    const Eigen::Vector3d q = R.transpose() * p;
    for (int k = 0; k < 3; ++k)
      if (std::abs(q[k] - lo[k]) > 1e-6 && std::abs(q[k] - hi[k]) > 1e-6) return false;
  }
  piece.is_box = true;
  piece.half_size_m = 0.5 * (hi - lo);
  piece.T_world_piece = Eigen::Isometry3d::Identity();
  piece.T_world_piece.linear() = R;
  piece.T_world_piece.translation() = R * (0.5 * (hi + lo));
  return true;
}

namespace {

std::string Mm(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f mm", 1e3 * m);
  return b;
}
std::string M(double m) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f m", m);
  return b;
}

double Cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Convex hull of 2-D points, counter-clockwise, collinear points dropped
// (Andrew's monotone chain, O(n log n)).
std::vector<Eigen::Vector2d> ConvexHull2d(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  double scale = 0.0;
  for (const auto& q : p) scale = std::max(scale, q.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * scale * scale;
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= eps) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross2(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= eps) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

double PolygonArea(const std::vector<Eigen::Vector2d>& h) {
  double a = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) a += Cross2(h[i], h[(i + 1) % h.size()]);
  return 0.5 * std::abs(a);
}

// The minimum-area rectangle around a convex polygon: one side is along a hull
// edge. Returns its unit direction; O(h^2) up to 2000 hull points, beyond that
// (a finely tessellated round pane) the x axis.
Eigen::Vector2d MinAreaRectDirection(const std::vector<Eigen::Vector2d>& h) {
  Eigen::Vector2d best(1.0, 0.0);
  if (h.size() < 3 || h.size() > 2000) return best;
  double best_area = 1e300;
  for (std::size_t i = 0; i < h.size(); ++i) {
    Eigen::Vector2d u = h[(i + 1) % h.size()] - h[i];
    if (u.norm() < 1e-15) continue;
    u.normalize();
    const Eigen::Vector2d v(-u.y(), u.x());
    double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
    for (const auto& q : h) {
      u0 = std::min(u0, u.dot(q));
      u1 = std::max(u1, u.dot(q));
      v0 = std::min(v0, v.dot(q));
      v1 = std::max(v1, v.dot(q));
    }
    if ((u1 - u0) * (v1 - v0) < best_area) {
      best_area = (u1 - u0) * (v1 - v0);
      best = u;
    }
  }
  return best;
}

// Orients each triangle of a convex polyhedron outward (away from an interior point).
void OrientOutward(const std::vector<Eigen::Vector3d>& v, const Eigen::Vector3d& inside,
                   std::vector<Eigen::Vector3i>& f) {
  for (auto& t : f) {
    const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
    if (n.dot((v[t[0]] + v[t[1]] + v[t[2]]) / 3.0 - inside) < 0) std::swap(t[1], t[2]);
  }
}

// Extents of points (relative to a centre) along the columns of R.
void Extents(const std::vector<Eigen::Vector3d>& p, const Eigen::Matrix3d& R, Eigen::Vector3d& lo,
             Eigen::Vector3d& hi) {
  lo = Eigen::Vector3d::Constant(1e300);
  hi = -lo;
  for (const auto& q : p) {
    const Eigen::Vector3d r = R.transpose() * q;
    lo = lo.cwiseMin(r);
    hi = hi.cwiseMax(r);
  }
}

CollisionPiece BoxPiece(const Eigen::Matrix3d& R, const Eigen::Vector3d& centre_world, const Eigen::Vector3d& half) {
  CollisionPiece p;
  p.is_box = true;
  p.half_size_m = half;
  p.T_world_piece.linear() = R;
  p.T_world_piece.translation() = centre_world;
  return p;
}

// A part's geometry, relative to its vertex centroid.
struct PartGeometry {
  const BuildingModel* model = nullptr;
  const std::vector<int>* tris = nullptr;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> p;            // distinct positions, relative to centre
  std::vector<Eigen::Vector3i> t;            // triangles over p (welded by exact position)
  std::vector<double> area;                  // per triangle
  std::vector<Eigen::Vector3d> normal;       // unit (zero if degenerate), by winding
};

PartGeometry Weld(const BuildingModel& m, const std::vector<int>& tris) {
  PartGeometry g;
  g.model = &m;
  g.tris = &tris;
  // Distinct vertex indices, then distinct positions: both by sorting.
  std::vector<int> ids;
  ids.reserve(3 * tris.size());
  for (int t : tris)
    for (int k = 0; k < 3; ++k) ids.push_back(m.triangles()[t][k]);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<int> order(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  auto less = [&](int a, int b) {
    const Eigen::Vector3d &pa = m.vertices()[ids[a]], &pb = m.vertices()[ids[b]];
    return std::lexicographical_compare(pa.data(), pa.data() + 3, pb.data(), pb.data() + 3);
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<int> weld(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || m.vertices()[ids[order[i]]] != m.vertices()[ids[order[i - 1]]])
      g.p.push_back(m.vertices()[ids[order[i]]]);
    weld[order[i]] = static_cast<int>(g.p.size()) - 1;
  }
  for (const auto& q : g.p) g.centre += q;
  g.centre /= static_cast<double>(g.p.size());
  for (auto& q : g.p) q -= g.centre;
  auto welded = [&](int vi) { return weld[std::lower_bound(ids.begin(), ids.end(), vi) - ids.begin()]; };
  g.t.reserve(tris.size());
  for (int t : tris) {
    const auto& tri = m.triangles()[t];
    g.t.emplace_back(welded(tri[0]), welded(tri[1]), welded(tri[2]));
    const Eigen::Vector3d n = (g.p[g.t.back()[1]] - g.p[g.t.back()[0]]).cross(g.p[g.t.back()[2]] - g.p[g.t.back()[0]]);
    const double a2 = n.norm();
    g.area.push_back(0.5 * a2);
    g.normal.push_back(a2 > 0 ? Eigen::Vector3d(n / a2) : Eigen::Vector3d::Zero());
  }
  return g;
}

// Closedness, volume and convexity of a part.
struct Solidity {
  bool closed = false;     // every edge used as often in each direction
  bool manifold = false;   // closed, and every edge in exactly two triangles
  double volume = 0.0;     // signed, by the divergence theorem (closed parts)
  bool concave = false;    // a reflex edge (or not manifold: unknown, taken as concave)
};

Solidity MeasureSolidity(const PartGeometry& g) {
  Solidity s;
  struct Edge {
    int lo, hi, dir, tri, third;
  };
  std::vector<Edge> e;
  e.reserve(3 * g.t.size());
  for (std::size_t i = 0; i < g.t.size(); ++i) {
    const auto& t = g.t[i];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      if (a == b) continue;
      e.push_back({std::min(a, b), std::max(a, b), a < b ? 1 : -1, static_cast<int>(i), c});
    }
    s.volume += g.p[t[0]].dot(g.p[t[1]].cross(g.p[t[2]])) / 6.0;
  }
  std::sort(e.begin(), e.end(), [](const Edge& a, const Edge& b) { return a.lo < b.lo || (a.lo == b.lo && a.hi < b.hi); });
  s.closed = !e.empty();
  s.manifold = true;
  std::vector<std::pair<int, int>> pairs;   // (edge index of a, of b) of manifold edges
  for (std::size_t i = 0; i < e.size();) {
    std::size_t j = i;
    int sum = 0;
    while (j < e.size() && e[j].lo == e[i].lo && e[j].hi == e[i].hi) sum += e[j++].dir;
    if (sum != 0) s.closed = false;
    if (j - i == 2 && sum == 0) pairs.emplace_back(static_cast<int>(i), static_cast<int>(i + 1));
    else s.manifold = false;
    i = j;
  }
  if (!s.closed) {   // its volume and convexity unknown
    s.manifold = false;
    s.concave = true;
    return s;
  }
  if (!s.manifold) {
    s.concave = true;
    return s;
  }
  // Reflex edges: the far vertex of one triangle in front of the other's plane
  // (outward normals: flipped when the part is wound inward).
  constexpr double kReflexM = 1e-4;
  const double sign = s.volume < 0 ? -1.0 : 1.0;
  for (const auto& [a, b] : pairs) {
    const Edge &ea = e[a], &eb = e[b];
    if (g.area[ea.tri] <= 0 || g.area[eb.tri] <= 0) {
      s.concave = true;
      return s;
    }
    if (sign * g.normal[ea.tri].dot(g.p[eb.third] - g.p[ea.lo]) > kReflexM ||
        sign * g.normal[eb.tri].dot(g.p[ea.third] - g.p[eb.lo]) > kReflexM) {
      s.concave = true;
      return s;
    }
  }
  return s;
}

// The oriented frame of a solid: column 0 the direction of the largest total face
// area, column 1 that of the largest area of faces perpendicular to it (else the
// principal axis of the vertices in that plane), column 2 their cross product.
Eigen::Matrix3d FaceFrame(const PartGeometry& g) {
  struct Bucket {
    double area = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  };
  auto canonical = [](Eigen::Vector3d n) {
    int k;
    n.cwiseAbs().maxCoeff(&k);
    return n[k] < 0 ? Eigen::Vector3d(-n) : n;
  };
  auto key = [](const Eigen::Vector3d& n) {
    const auto q = [](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::lround(x * 1e4)) + (1 << 20)); };
    return (q(n.x()) << 42) | (q(n.y()) << 21) | q(n.z());
  };
  std::unordered_map<std::uint64_t, Bucket> buckets;
  for (std::size_t i = 0; i < g.t.size(); ++i) {
    if (g.area[i] <= 0) continue;
    const Eigen::Vector3d n = canonical(g.normal[i]);
    Bucket& b = buckets[key(n)];
    b.area += g.area[i];
    b.sum += g.area[i] * n;
  }
  Eigen::Vector3d n1 = Eigen::Vector3d::UnitZ();
  double best = -1.0;
  for (const auto& [k, b] : buckets)
    if (b.area > best) {
      best = b.area;
      n1 = b.sum.normalized();
    }
  Eigen::Vector3d n2 = Eigen::Vector3d::Zero();
  best = -1.0;
  for (const auto& [k, b] : buckets) {
    const Eigen::Vector3d d = b.sum.normalized();
    if (std::abs(d.dot(n1)) < 1e-3 && b.area > best) {
      best = b.area;
      n2 = d;
    }
  }
  if (best < 0) {
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& q : g.p) {
      const Eigen::Vector3d r = q - n1 * n1.dot(q);
      C += r * r.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    n2 = es.eigenvectors().col(2);
  }
  n2 = (n2 - n1 * n1.dot(n2)).normalized();
  Eigen::Matrix3d R;
  R.col(0) = n1;
  R.col(1) = n2;
  R.col(2) = n1.cross(n2);
  return R;
}

// A sample's column along the thin axis: solid between w0 and w1 (first entry, last exit).
struct Span {
  bool solid = false;
  double w0 = 0.0, w1 = 0.0;
};
bool SameSpan(const Span& a, const Span& b, double tol) {
  if (a.solid != b.solid) return false;
  return !a.solid || (std::abs(a.w0 - b.w0) <= tol && std::abs(a.w1 - b.w1) <= tol);
}

// A rectangle of grid cells [i0, i1) x [j0, j1) with its span.
struct Rect {
  int i0, j0, i1, j1;
  Span span;
};

// Greedy maximal rectangles of equal span over an nx x ny grid (cell (i, j) at
// i + nx * j): along x first (rows) or along y first (columns).
std::vector<Rect> GreedyRects(const std::vector<Span>& cells, int nx, int ny, bool rows, double tol) {
  std::vector<char> used(cells.size(), 0);
  std::vector<Rect> out;
  auto at = [&](int i, int j) { return i + nx * j; };
  auto free_same = [&](int i, int j, const Span& s) {
    return !used[at(i, j)] && cells[at(i, j)].solid && SameSpan(cells[at(i, j)], s, tol);
  };
  const int na = rows ? ny : nx, nb = rows ? nx : ny;   // outer, inner
  for (int a = 0; a < na; ++a)
    for (int b = 0; b < nb; ++b) {
      const int i = rows ? b : a, j = rows ? a : b;
      if (used[at(i, j)] || !cells[at(i, j)].solid) continue;
      const Span seed = cells[at(i, j)];
      Rect r{i, j, i + 1, j + 1, seed};
      if (rows) {
        while (r.i1 < nx && free_same(r.i1, j, seed)) ++r.i1;
        for (bool ok = true; ok && r.j1 < ny;) {
          for (int x = r.i0; x < r.i1 && ok; ++x) ok = free_same(x, r.j1, seed);
          if (ok) ++r.j1;
        }
      } else {
        while (r.j1 < ny && free_same(i, r.j1, seed)) ++r.j1;
        for (bool ok = true; ok && r.i1 < nx;) {
          for (int y = r.j0; y < r.j1 && ok; ++y) ok = free_same(r.i1, y, seed);
          if (ok) ++r.i1;
        }
      }
      for (int x = r.i0; x < r.i1; ++x)
        for (int y = r.j0; y < r.j1; ++y) {
          used[at(x, y)] = 1;
          r.span.w0 = std::min(r.span.w0, cells[at(x, y)].w0);
          r.span.w1 = std::max(r.span.w1, cells[at(x, y)].w1);
        }
      out.push_back(r);
    }
  return out;
}

std::vector<Rect> FewestRects(const std::vector<Span>& cells, int nx, int ny, double tol) {
  std::vector<Rect> a = GreedyRects(cells, nx, ny, true, tol), b = GreedyRects(cells, nx, ny, false, tol);
  return b.size() < a.size() ? b : a;
}

// Distinct sorted values, merged into clusters no wider than tol (each the
// cluster's mean): dense values do not chain into one line.
std::vector<double> GridLines(std::vector<double> x, double tol) {
  std::sort(x.begin(), x.end());
  std::vector<double> out;
  for (std::size_t i = 0; i < x.size();) {
    std::size_t j = i + 1;
    double sum = x[i];
    while (j < x.size() && x[j] - x[i] < tol) sum += x[j++];
    out.push_back(sum / static_cast<double>(j - i));
    i = j;
  }
  return out;
}

// Rule 4: the boxes of a slab-like part with openings, closed along the thin
// axis (column 2 of R); `volume` its volume by the divergence theorem along that
// axis (its sign: the winding). Empty with `why` set when it falls back to the hull.
std::vector<CollisionPiece> SplitIntoBoxes(const PartGeometry& g, const Eigen::Matrix3d& R, double volume,
                                           const CollisionParams& params, std::string& why) {
  const int n = static_cast<int>(g.p.size());
  std::vector<Eigen::Vector3d> q(n);
  std::vector<double> us(n), vs(n);
  for (int i = 0; i < n; ++i) {
    q[i] = R.transpose() * g.p[i];
    us[i] = q[i].x();
    vs[i] = q[i].y();
  }
  const std::vector<double> U = GridLines(us, params.split_merge_m), V = GridLines(vs, params.split_merge_m);
  const std::int64_t nx = static_cast<std::int64_t>(U.size()) - 1, ny = static_cast<std::int64_t>(V.size()) - 1;
  if (nx < 1 || ny < 1) {
    why = "its outline has no area";
    return {};
  }
  if (nx * ny > params.split_max_cells) {
    why = "its grid of " + std::to_string(nx) + " x " + std::to_string(ny) + " cells exceeds split_max_cells (" +
          std::to_string(params.split_max_cells) + ")";
    return {};
  }
  // Triangles that face along the thin axis, binned by the grid cells their
  // bounding boxes overlap (compressed rows: count, then fill).
  struct Tri {
    std::array<int, 3> v;
    double sigma;    // +1 counter-clockwise in (u, v), -1 clockwise
    double enter;    // +1: the line along +w enters the solid here, -1 leaves it
    std::int64_t i0, i1, j0, j1;   // cells overlapped: [i0, i1) x [j0, j1)
  };
  const double orient = volume < 0 ? -1.0 : 1.0;
  std::vector<Tri> tris;
  auto cell_range = [](const std::vector<double>& L, double lo, double hi, std::int64_t& a, std::int64_t& b) {
    // Cells whose open interval (L[k], L[k+1]) meets [lo, hi].
    a = std::max<std::int64_t>(std::upper_bound(L.begin(), L.end(), lo) - L.begin() - 1, 0);
    b = std::min<std::int64_t>(std::lower_bound(L.begin(), L.end(), hi) - L.begin(), static_cast<std::int64_t>(L.size()) - 1);
    b = std::max(b, a);
  };
  std::int64_t entries = 0;
  for (std::size_t i = 0; i < g.t.size(); ++i) {
    const auto& t = g.t[i];
    const Eigen::Vector2d a = q[t[0]].head<2>(), b = q[t[1]].head<2>(), c = q[t[2]].head<2>();
    const double a2 = Cross2(b - a, c - a);
    if (a2 == 0.0) continue;   // edge-on: no line crosses it
    // Counter-clockwise in (u, v) is a normal along +w (R is right-handed); an
    // outward normal along -w is where the line along +w enters.
    const double sigma = a2 > 0 ? 1.0 : -1.0;
    Tri tr{{t[0], t[1], t[2]}, sigma, sigma * orient < 0 ? 1.0 : -1.0, 0, 0, 0, 0};
    cell_range(U, std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}), tr.i0, tr.i1);
    cell_range(V, std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}), tr.j0, tr.j1);
    entries += (tr.i1 - tr.i0) * (tr.j1 - tr.j0);
    if (entries > 16 * static_cast<std::int64_t>(params.split_max_cells)) {
      why = "its triangles overlap more than 16 x split_max_cells grid cells";
      return {};
    }
    tris.push_back(tr);
  }
  std::vector<std::int64_t> bin_start(static_cast<std::size_t>(nx * ny + 1), 0);
  for (const Tri& t : tris)
    for (std::int64_t j = t.j0; j < t.j1; ++j)
      for (std::int64_t i = t.i0; i < t.i1; ++i) ++bin_start[i + nx * j + 1];
  for (std::size_t k = 1; k < bin_start.size(); ++k) bin_start[k] += bin_start[k - 1];
  std::vector<int> bin(static_cast<std::size_t>(entries));
  {
    std::vector<std::int64_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::size_t id = 0; id < tris.size(); ++id)
      for (std::int64_t j = tris[id].j0; j < tris[id].j1; ++j)
        for (std::int64_t i = tris[id].i0; i < tris[id].i1; ++i) bin[fill[i + nx * j]++] = static_cast<int>(id);
  }
  // Point in triangle with ties on an edge given to exactly one of the two
  // triangles sharing it: each edge evaluated from its lower vertex index.
  auto inside = [&](const Tri& t, const Eigen::Vector2d& s) {
    for (int k = 0; k < 3; ++k) {
      const int ia = t.v[k], ib = t.v[(k + 1) % 3];
      const int lo = std::min(ia, ib), hi = std::max(ia, ib);
      const double f = ia < ib ? 1.0 : -1.0;
      const Eigen::Vector2d pl = q[lo].head<2>(), ph = q[hi].head<2>();
      const double o = f * Cross2(ph - pl, s - pl);
      if (!(t.sigma * o > 0 || (o == 0 && t.sigma * f > 0))) return false;
    }
    return true;
  };
  bool inconsistent = false;
  std::vector<std::pair<double, double>> cross;
  // The span along the thin axis at s, a point of cell `cell`.
  auto sample = [&](std::int64_t cell, const Eigen::Vector2d& s) {
    cross.clear();
    for (std::int64_t k = bin_start[cell]; k < bin_start[cell + 1]; ++k) {
      const Tri& t = tris[bin[k]];
      if (!inside(t, s)) continue;
      // w on the triangle's plane at s (barycentric).
      const Eigen::Vector2d a = q[t.v[0]].head<2>(), b = q[t.v[1]].head<2>(), c = q[t.v[2]].head<2>();
      const double d = Cross2(b - a, c - a);
      const double l1 = Cross2(s - a, c - a) / d, l2 = Cross2(b - a, s - a) / d;
      const double w = q[t.v[0]].z() + l1 * (q[t.v[1]].z() - q[t.v[0]].z()) + l2 * (q[t.v[2]].z() - q[t.v[0]].z());
      cross.emplace_back(w, t.enter);
    }
    std::sort(cross.begin(), cross.end());
    Span span;
    double depth = 0.0, start = 0.0;
    for (const auto& [w, e] : cross) {
      const double before = depth;
      depth += e;
      if (before <= 0 && depth > 0) start = w;
      if (before > 0 && depth <= 0 && w > start) {
        if (!span.solid) span.w0 = start;
        span.solid = true;
        span.w1 = w;
      }
    }
    if (std::abs(depth) > 0.5) inconsistent = true;
    return span;
  };
  const double tol = params.split_merge_m;
  std::int64_t samples = nx * ny;
  std::vector<Span> cells(static_cast<std::size_t>(nx * ny));
  std::vector<char> mixed(cells.size(), 0);
  for (std::int64_t j = 0; j < ny; ++j)
    for (std::int64_t i = 0; i < nx; ++i) {
      const double u0 = U[i], u1 = U[i + 1], v0 = V[j], v1 = V[j + 1];
      const Eigen::Vector2d mid(0.5 * (u0 + u1), 0.5 * (v0 + v1));
      const Span s = sample(i + nx * j, mid);
      cells[i + nx * j] = s;
      const double du = std::min(0.25 * (u1 - u0), tol), dv = std::min(0.25 * (v1 - v0), tol);
      for (double x : {u0 + du, mid.x(), u1 - du})
        for (double y : {v0 + dv, mid.y(), v1 - dv}) {
          if (x == mid.x() && y == mid.y()) continue;
          if (!SameSpan(sample(i + nx * j, {x, y}), s, tol)) mixed[i + nx * j] = 1;
        }
      if (mixed[i + nx * j]) {
        const std::int64_t ku = std::max<std::int64_t>(1, std::ceil((u1 - u0) / params.split_resolution_m));
        const std::int64_t kv = std::max<std::int64_t>(1, std::ceil((v1 - v0) / params.split_resolution_m));
        samples += ku * kv;
        if (samples > params.split_max_cells) {
          why = "dividing its sloped outline to split_resolution_m needs more than split_max_cells (" +
                std::to_string(params.split_max_cells) + ") samples";
          return {};
        }
      }
    }
  if (inconsistent) {
    why = "lines through it do not leave it as often as they enter (self-intersecting or wrongly wound)";
    return {};
  }
  // Boxes: merged whole cells, then each divided cell's sub-cells.
  std::vector<CollisionPiece> boxes;
  double box_volume = 0.0;
  auto add_box = [&](double u0, double u1, double v0, double v1, const Span& s) {
    const Eigen::Vector3d c(0.5 * (u0 + u1), 0.5 * (v0 + v1), 0.5 * (s.w0 + s.w1));
    const Eigen::Vector3d half(0.5 * (u1 - u0), 0.5 * (v1 - v0), 0.5 * (s.w1 - s.w0));
    boxes.push_back(BoxPiece(R, g.centre + R * c, half));
    box_volume += 8.0 * half.prod();
  };
  std::vector<Span> whole = cells;
  for (std::size_t k = 0; k < whole.size(); ++k)
    if (mixed[k]) whole[k].solid = false;
  for (const Rect& r : FewestRects(whole, static_cast<int>(nx), static_cast<int>(ny), tol))
    add_box(U[r.i0], U[r.i1], V[r.j0], V[r.j1], r.span);
  for (std::int64_t j = 0; j < ny; ++j)
    for (std::int64_t i = 0; i < nx; ++i) {
      if (!mixed[i + nx * j]) continue;
      const double u0 = U[i], u1 = U[i + 1], v0 = V[j], v1 = V[j + 1];
      const int ku = std::max(1, static_cast<int>(std::ceil((u1 - u0) / params.split_resolution_m)));
      const int kv = std::max(1, static_cast<int>(std::ceil((v1 - v0) / params.split_resolution_m)));
      const double su = (u1 - u0) / ku, sv = (v1 - v0) / kv;
      std::vector<Span> sub(static_cast<std::size_t>(ku) * kv);
      for (int b = 0; b < kv; ++b)
        for (int a = 0; a < ku; ++a) sub[a + ku * b] = sample(i + nx * j, {u0 + (a + 0.5) * su, v0 + (b + 0.5) * sv});
      for (const Rect& r : FewestRects(sub, ku, kv, tol))
        add_box(u0 + r.i0 * su, u0 + r.i1 * su, v0 + r.j0 * sv, v0 + r.j1 * sv, r.span);
      if (static_cast<int>(boxes.size()) > params.split_max_boxes) break;
    }
  if (inconsistent) {
    why = "lines through it do not leave it as often as they enter (self-intersecting or wrongly wound)";
    return {};
  }
  if (static_cast<int>(boxes.size()) > params.split_max_boxes) {
    why = "it would take more than split_max_boxes (" + std::to_string(params.split_max_boxes) + ") boxes";
    return {};
  }
  if (boxes.empty() || std::abs(box_volume - std::abs(volume)) > 0.1 * std::abs(volume)) {
    char b[160];
    std::snprintf(b, sizeof b, "its boxes' volume (%.4g m^3) is not its volume (%.4g m^3) within 10 %%", box_volume,
                  std::abs(volume));
    why = b;
    return {};
  }
  return boxes;
}

}  // namespace

ComponentCollision BuildPartPieces(const BuildingModel& m, int component, const std::vector<int>& tris, int part,
                                   const CollisionParams& params) {
  const common::Component& comp = m.components().at(component);
  ComponentCollision out;
  PieceRule rule;
  rule.component = comp.name;
  rule.label = common::Label(comp);
  rule.part = part;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("collision geometry of component " + rule.label + ", part " + std::to_string(part) +
                             ": " + what);
  };
  auto finish = [&](PieceRule::Rule r, std::vector<CollisionPiece> pieces, std::string detail = {}) {
    for (auto& p : pieces) {
      p.component = comp.name;
      p.kind = comp.kind;
    }
    rule.rule = r;
    rule.pieces = static_cast<int>(pieces.size());
    rule.detail = std::move(detail);
    out.pieces = std::move(pieces);
    out.rules.push_back(rule);
    return out;
  };
  if (tris.empty()) fail("no triangles");
  for (int t : tris)
    for (int k = 0; k < 3; ++k)
      if (!m.vertices()[m.triangles()[t][k]].allFinite()) fail("a vertex is not finite");

  const PartGeometry g = Weld(m, tris);
  // Principal axes and the extents along them.
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& q : g.p) C += q * q.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Matrix3d E = es.eigenvectors();   // columns by increasing variance
  Eigen::Vector3d lo, hi;
  Extents(g.p, E, lo, hi);
  const Eigen::Vector3d ext = hi - lo;
  int thin_axes = 0, thinnest = 0;
  for (int k = 0; k < 3; ++k) {
    if (ext[k] < params.thin_part_m) ++thin_axes;
    if (ext[k] < ext[thinnest]) thinnest = k;
  }

  // 1. Degenerate in two dimensions.
  if (thin_axes >= 2) {
    const double len = ext.maxCoeff();
    return finish(PieceRule::Rule::kSensedOnly, {},
                  len < params.thin_part_m ? "a point" : "a line " + M(len) + " long");
  }

  // 2. Thin: a slab centred on its mid-plane.
  if (thin_axes == 1) {
    const Eigen::Vector3d nrm = E.col(thinnest);
    const Eigen::Vector3d a1 = E.col((thinnest + 1) % 3), a2 = E.col((thinnest + 2) % 3);
    const double w_mid = 0.5 * (lo[thinnest] + hi[thinnest]);
    const double h = 0.5 * params.thin_collision_thickness_m;
    std::vector<Eigen::Vector2d> flat;
    flat.reserve(g.p.size());
    for (const auto& q : g.p) flat.emplace_back(a1.dot(q), a2.dot(q));
    const std::vector<Eigen::Vector2d> hull = ConvexHull2d(flat);
    const Eigen::Vector2d u2 = MinAreaRectDirection(hull);
    const Eigen::Vector3d U = (u2.x() * a1 + u2.y() * a2).normalized();
    Eigen::Matrix3d R;
    R.col(0) = U;
    R.col(1) = nrm.cross(U);
    R.col(2) = nrm;
    Eigen::Vector3d blo, bhi;
    Extents(g.p, R, blo, bhi);
    const double rect_area = (bhi.x() - blo.x()) * (bhi.y() - blo.y());
    const std::string detail = Mm(ext[thinnest]) + " thick: a " + Mm(params.thin_collision_thickness_m) + " slab";
    if (PolygonArea(hull) >= 0.999 * rect_area) {
      const Eigen::Vector3d c(0.5 * (blo.x() + bhi.x()), 0.5 * (blo.y() + bhi.y()), w_mid);
      return finish(PieceRule::Rule::kThin,
                    {BoxPiece(R, g.centre + R * c, Eigen::Vector3d(0.5 * (bhi.x() - blo.x()), 0.5 * (bhi.y() - blo.y()), h))},
                    detail + " (box)");
    }
    // A prism over the projected hull.
    CollisionPiece p;
    p.T_world_piece.translation() = g.centre + w_mid * nrm;
    const int nh = static_cast<int>(hull.size());
    for (const double side : {-h, h})
      for (const auto& q : hull) p.vertices.push_back(q.x() * a1 + q.y() * a2 + side * nrm);
    for (int i = 1; i + 1 < nh; ++i) {
      p.faces.emplace_back(0, i, i + 1);
      p.faces.emplace_back(nh, nh + i, nh + i + 1);
    }
    for (int i = 0; i < nh; ++i) {
      const int j = (i + 1) % nh;
      p.faces.emplace_back(i, j, nh + j);
      p.faces.emplace_back(i, nh + j, nh + i);
    }
    OrientOutward(p.vertices, Eigen::Vector3d::Zero(), p.faces);
    std::vector<CollisionPiece> v;
    v.push_back(std::move(p));
    return finish(PieceRule::Rule::kThin, std::move(v), detail + " (prism over its outline)");
  }

  // 3. A box of 12 triangles.
  {
    CollisionPiece box;
    if (FitBox(m, tris, box)) return finish(PieceRule::Rule::kBox, {box});
  }

  const Solidity sol = MeasureSolidity(g);
  std::string hull_detail = sol.closed ? "" : "not closed: collided as its convex hull";
  {
    const Eigen::Matrix3d F = FaceFrame(g);
    Eigen::Vector3d flo, fhi;
    Extents(g.p, F, flo, fhi);
    const Eigen::Vector3d fext = fhi - flo;
    // 3'. A closed part as large as its oriented box is that box (a box whose
    // faces are tessellated finer).
    if (sol.closed && std::abs(sol.volume) >= (1.0 - 1e-3) * fext.prod())
      return finish(PieceRule::Rule::kBox, {BoxPiece(F, g.centre + F * (0.5 * (flo + fhi)), 0.5 * fext)});
    // 4. Openings: split into boxes.
    int k_thin;
    const double t = fext.minCoeff(&k_thin);
    if (sol.concave && t <= params.split_max_thickness_m) {
      Eigen::Matrix3d R;   // long axes first, the thin axis last, right-handed
      R.col(0) = F.col((k_thin + 1) % 3);
      R.col(1) = F.col((k_thin + 2) % 3);
      R.col(2) = R.col(0).cross(R.col(1));
      // The volume by the divergence theorem with the field w e_w (w along the
      // thin axis): only faces facing along that axis count, so it is also the
      // volume of a part closed along it only, such as a wall whose top or
      // reveal faces assimp's IFC importer leaves open or split at T-junctions
      // (the split checks that every line along w leaves the part as often as
      // it enters). Equal to sol.volume for a closed part.
      double vw = 0.0;
      for (std::size_t i = 0; i < g.t.size(); ++i) {
        const Eigen::Vector3d c = (g.p[g.t[i][0]] + g.p[g.t[i][1]] + g.p[g.t[i][2]]) / 3.0;
        vw += g.area[i] * g.normal[i].dot(R.col(2)) * R.col(2).dot(c);
      }
      std::vector<Eigen::Vector2d> flat;
      flat.reserve(g.p.size());
      for (const auto& q : g.p) flat.emplace_back(R.col(0).dot(q), R.col(1).dot(q));
      const double prism = PolygonArea(ConvexHull2d(flat)) * t;
      if (std::abs(vw) > 1e-3 * prism && std::abs(vw) < params.split_fill_ratio * prism) {
        std::string why;
        std::vector<CollisionPiece> boxes = SplitIntoBoxes(g, R, vw, params, why);
        if (!boxes.empty())
          return finish(PieceRule::Rule::kSplit, std::move(boxes),
                        sol.closed ? "" : "not closed, but closed along its thin axis: split");
        hull_detail = sol.closed ? "has openings (volume " +
                                       std::to_string(static_cast<int>(100.0 * std::abs(vw) / prism)) +
                                       " % of its outline's prism) but was not split: " + why +
                                       "; its hull closes them"
                                 : "not closed: collided as its convex hull (not split: " + why + ")";
      }
    }
  }

  // 5. Convex hull of its vertices, which must span three dimensions.
  {
    // An initial simplex as qhull builds it: extreme points along the longest
    // axis, the farthest from their line, the farthest from their plane.
    const Eigen::Vector3d axis = E.col(2);
    int i0 = 0, i1 = 0;
    for (int i = 0; i < static_cast<int>(g.p.size()); ++i) {
      if (g.p[i].dot(axis) < g.p[i0].dot(axis)) i0 = i;
      if (g.p[i].dot(axis) > g.p[i1].dot(axis)) i1 = i;
    }
    const Eigen::Vector3d d = (g.p[i1] - g.p[i0]).normalized();
    double best = 0.0;
    int i2 = i0;
    for (int i = 0; i < static_cast<int>(g.p.size()); ++i) {
      const Eigen::Vector3d r = g.p[i] - g.p[i0];
      const double dist = (r - d * d.dot(r)).norm();
      if (dist > best) {
        best = dist;
        i2 = i;
      }
    }
    const Eigen::Vector3d nn = d.cross(g.p[i2] - g.p[i0]).normalized();
    double height = 0.0;
    for (const auto& q : g.p) height = std::max(height, std::abs(nn.dot(q - g.p[i0])));
    if (!(g.p.size() >= 4 && best >= params.thin_part_m && height >= 0.25 * params.thin_part_m))
      fail("its vertices span no volume (hull " + Mm(best) + " wide, " + Mm(height) +
           " high) though no principal extent is below thin_part_m; its triangles cannot be collided");
  }
  // Vertices relative to their centroid, faces over them (for rendering).
  CollisionPiece piece;
  std::map<int, int> remap;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> v;
  for (int t : tris)
    for (int k = 0; k < 3; ++k) {
      const int vi = m.triangles()[t][k];
      if (remap.emplace(vi, static_cast<int>(v.size())).second) v.push_back(m.vertices()[vi]);
    }
  for (const auto& p : v) c += p;
  c /= static_cast<double>(v.size());
  piece.T_world_piece.translation() = c;
  for (auto& p : v) p -= c;
  piece.vertices = std::move(v);
  for (int t : tris) {
    const auto& tri = m.triangles()[t];
    piece.faces.emplace_back(remap[tri[0]], remap[tri[1]], remap[tri[2]]);
  }
  std::vector<CollisionPiece> pieces;
  pieces.push_back(std::move(piece));
  return finish(PieceRule::Rule::kHull, std::move(pieces), hull_detail);
}

ComponentCollision BuildCollisionPieces(const BuildingModel& m, int component, const CollisionParams& params) {
  params.Validate();
  ComponentCollision out;
  const auto parts = m.ConnectedPieces(component);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    ComponentCollision p = BuildPartPieces(m, component, parts[i], static_cast<int>(i), params);
    for (auto& piece : p.pieces) out.pieces.push_back(std::move(piece));
    out.rules.push_back(std::move(p.rules.front()));
  }
  return out;
}

}  // namespace waco::sim
