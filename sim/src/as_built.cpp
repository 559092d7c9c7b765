#include "waco/sim/as_built.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "waco/common/config.hpp"
#include "waco/common/geometry.hpp"

namespace waco::sim {

using common::BuildingModel;
using common::ComponentKind;

void ComponentDeviation::Validate() const {
  if (component.empty()) throw std::invalid_argument("component must be named");
  if (!pivot_m.empty() && pivot_m.size() != 3) throw std::invalid_argument("pivot_m must have 3 numbers");
  if (rotation_rad.cwiseAbs().maxCoeff() > 0.5)
    throw std::invalid_argument("rotation_rad larger than 0.5 rad (28 deg): as-built deviations are small");
  common::RequireNonNegative(feather_m, "feather_m");
  common::RequirePositive(feather_tolerance_m, "feather_tolerance_m");
  if (feather_m > 0.0) {
    if (offset_m.x() != 0.0 || offset_m.y() != 0.0 || rotation_rad.z() != 0.0)
      throw std::invalid_argument("feather_m > 0 fades the vertical displacement only: offset_m x/y and the yaw "
                                  "of rotation must be 0");
    if (removed) throw std::invalid_argument("feather_m > 0 on a removed component");
  }
  for (const std::string& e : feather_edges)
    if (e != "x_min" && e != "x_max" && e != "y_min" && e != "y_max")
      throw std::invalid_argument("feather_edges: '" + e + "' is not one of x_min, x_max, y_min, y_max");
}

void StaticObject::Validate() const {
  if (name.empty()) throw std::invalid_argument("name must be set");
  if (shape != "box" && shape != "cylinder")
    throw std::invalid_argument("shape = '" + shape + "': must be 'box' or 'cylinder'");
  if (shape == "box" && !(size_m.minCoeff() > 0)) throw std::invalid_argument("size_m must be positive");
  if (shape == "cylinder") {
    common::RequirePositive(radius_m, "radius_m");
    common::RequirePositive(length_m, "length_m");
  }
}

void DynamicObstacle::Validate() const {
  if (name.empty()) throw std::invalid_argument("name must be set");
  if (!(size_m.minCoeff() > 0)) throw std::invalid_argument("size_m must be positive");
  if (path.empty()) throw std::invalid_argument("path needs at least one waypoint");
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!(path[i].t_s > path[i - 1].t_s))
      throw std::invalid_argument("path[" + std::to_string(i) + "].t_s = " + std::to_string(path[i].t_s) +
                                  ": waypoint times must increase");
  if (loop && path.size() < 2) throw std::invalid_argument("a looping path needs two waypoints");
}

Eigen::Vector3d DynamicObstacle::PoseAt(double t) const {
  const Waypoint& first = path.front();
  const Waypoint& last = path.back();
  if (loop && t > last.t_s) {
    const double period = last.t_s - first.t_s;
    t = first.t_s + std::fmod(t - first.t_s, period);
  }
  if (t <= first.t_s) return {first.x_m, first.y_m, first.yaw_rad};
  if (t >= last.t_s) return {last.x_m, last.y_m, last.yaw_rad};
  auto it = std::upper_bound(path.begin(), path.end(), t, [](double tt, const Waypoint& w) { return tt < w.t_s; });
  const Waypoint& b = *it;
  const Waypoint& a = *(it - 1);
  const double s = (t - a.t_s) / (b.t_s - a.t_s);
  return {a.x_m + s * (b.x_m - a.x_m), a.y_m + s * (b.y_m - a.y_m),
          a.yaw_rad + s * common::WrapAngle(b.yaw_rad - a.yaw_rad)};
}

namespace {

void AppendBox(const Eigen::Isometry3d& T, const Eigen::Vector3d& half, std::vector<Eigen::Vector3d>& v,
               std::vector<Eigen::Vector3i>& f) {
  const int b = static_cast<int>(v.size());
  for (int i = 0; i < 8; ++i) {
    Eigen::Vector3d c((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
    v.push_back(T * c);
  }
  // Outward winding: corners indexed by bits (x, y, z).
  const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& quad : q) {
    f.emplace_back(b + quad[0], b + quad[1], b + quad[2]);
    f.emplace_back(b + quad[0], b + quad[2], b + quad[3]);
  }
}

void AppendCylinder(const Eigen::Isometry3d& T, double r, double half_len, int n, std::vector<Eigen::Vector3d>& v,
                    std::vector<Eigen::Vector3i>& f) {
  const int b = static_cast<int>(v.size());
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    v.push_back(T * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -half_len));
    v.push_back(T * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), half_len));
  }
  const int cb = static_cast<int>(v.size());
  v.push_back(T * Eigen::Vector3d(0, 0, -half_len));
  v.push_back(T * Eigen::Vector3d(0, 0, half_len));
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const int b0 = b + 2 * i, t0 = b0 + 1, b1 = b + 2 * j, t1 = b1 + 1;
    f.emplace_back(b0, b1, t1);
    f.emplace_back(b0, t1, t0);
    f.emplace_back(cb, b1, b0);
    f.emplace_back(cb + 1, t0, t1);
  }
}

Eigen::Isometry3d PoseFrom(const Eigen::Vector3d& p, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = common::RotationFromRpy(rpy.x(), rpy.y(), rpy.z());
  T.translation() = p;
  return T;
}

// A tile of a feathered surface: the plane z = z_m + slope_x (x - xc) + slope_y
// (y - yc) over [x0, x1] x [y0, y1], xc and yc its centre.
struct SurfaceTile {
  double x0, y0, x1, y1;
  double z_m, slope_x, slope_y;
  double residual_m;   // largest distance of the surface from the plane on the tile
};

// Least-squares plane of h on a regular sample grid of the tile (closed form: the
// grid is symmetric about the centre).
SurfaceTile FitTile(const std::function<double(double, double)>& h, double x0, double y0, double x1, double y1) {
  constexpr int kSamples = 7;   // per axis, corners and edges included
  const double xc = 0.5 * (x0 + x1), yc = 0.5 * (y0 + y1);
  double dx[kSamples], dy[kSamples];   // sample offsets from the centre
  for (int i = 0; i < kSamples; ++i) {
    dx[i] = (x1 - x0) * (static_cast<double>(i) / (kSamples - 1) - 0.5);
    dy[i] = (y1 - y0) * (static_cast<double>(i) / (kSamples - 1) - 0.5);
  }
  double z[kSamples][kSamples], sum = 0, sxz = 0, syz = 0, sxx = 0, syy = 0;
  for (int i = 0; i < kSamples; ++i)
    for (int j = 0; j < kSamples; ++j) {
      z[i][j] = h(xc + dx[i], yc + dy[j]);
      sum += z[i][j];
      sxz += dx[i] * z[i][j];
      syz += dy[j] * z[i][j];
      sxx += dx[i] * dx[i];
      syy += dy[j] * dy[j];
    }
  SurfaceTile t{x0, y0, x1, y1, sum / (kSamples * kSamples), sxz / sxx, syz / syy, 0.0};
  for (int i = 0; i < kSamples; ++i)
    for (int j = 0; j < kSamples; ++j)
      t.residual_m = std::max(t.residual_m, std::abs(z[i][j] - (t.z_m + t.slope_x * dx[i] + t.slope_y * dy[j])));
  return t;
}

// Splits the rectangle until every tile fits h within tol (or reaches min_size),
// each split along the axis whose halves fit better, so that tiles stay long
// along an edge the surface only bends across. No tile is longer than max_size.
void TileSurface(const std::function<double(double, double)>& h, const SurfaceTile& t, double tol, double min_size,
                 double max_size, std::vector<SurfaceTile>& out) {
  const double wx = t.x1 - t.x0, wy = t.y1 - t.y0;
  const bool too_long = std::max(wx, wy) > max_size;
  const bool split_x_ok = wx >= 2.0 * min_size, split_y_ok = wy >= 2.0 * min_size;
  if (!too_long && (t.residual_m <= tol || (!split_x_ok && !split_y_ok))) {
    out.push_back(t);
    return;
  }
  const double xm = 0.5 * (t.x0 + t.x1), ym = 0.5 * (t.y0 + t.y1);
  const SurfaceTile l = FitTile(h, t.x0, t.y0, xm, t.y1), r = FitTile(h, xm, t.y0, t.x1, t.y1);
  const SurfaceTile b = FitTile(h, t.x0, t.y0, t.x1, ym), u = FitTile(h, t.x0, ym, t.x1, t.y1);
  bool split_x;
  if (too_long) split_x = wx >= wy;
  else if (!split_y_ok) split_x = true;
  else if (!split_x_ok) split_x = false;
  else split_x = std::max(l.residual_m, r.residual_m) <= std::max(b.residual_m, u.residual_m);
  TileSurface(h, split_x ? l : b, tol, min_size, max_size, out);
  TileSurface(h, split_x ? r : u, tol, min_size, max_size, out);
}

// A closed triangle mesh: vertices and faces.
using TriangleMesh = std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3i>>;

// The feathered surface of a deviation of an axis-aligned box component as closed
// tilted boxes (one mesh per tile), each as thick as the slab.
std::vector<TriangleMesh> FeatheredTiles(
    const Eigen::AlignedBox3d& box, const Eigen::Isometry3d& T, const ComponentDeviation& d) {
  // Tiles overlap by this much so that no ray passes between two of them; the
  // overlap is far below the tolerance.
  constexpr double kOverlapM = 5e-4;
  // Smaller tiles would only follow the fade more closely than a wheel can feel.
  constexpr double kMinTileM = 0.02;
  constexpr double kMaxTileM = 4.0;   // the physics tiles long boxes at this length anyway
  const double z_top = box.max().z();
  const double thickness = box.sizes().z();
  const Eigen::Vector2d lo = box.min().head<2>(), hi = box.max().head<2>();
  // The fade is a product of one fade per axis: smooth everywhere (a fade by the
  // distance to the nearest edge creases along the corners' diagonals, and a
  // crease needs the smallest tiles all along it).
  auto fades = [&](const char* edge) {
    return std::find(d.feather_edges.begin(), d.feather_edges.end(), edge) != d.feather_edges.end();
  };
  const bool fade_x0 = fades("x_min"), fade_x1 = fades("x_max"), fade_y0 = fades("y_min"), fade_y1 = fades("y_max");
  auto fade = [&](double edge_m) {
    const double s = std::clamp(edge_m / d.feather_m, 0.0, 1.0);
    return s * s * (3.0 - 2.0 * s);
  };
  auto h = [&](double x, double y) {
    const double wx = (fade_x0 ? fade(x - lo.x()) : 1.0) * (fade_x1 ? fade(hi.x() - x) : 1.0);
    const double wy = (fade_y0 ? fade(y - lo.y()) : 1.0) * (fade_y1 ? fade(hi.y() - y) : 1.0);
    return z_top + wx * wy * ((T * Eigen::Vector3d(x, y, z_top)).z() - z_top);
  };
  // Cut first where the fades end: the middle is then the rigid plane (one tile
  // per 4 m), and within a fade band bisection finds the axis the surface bends along.
  auto cuts = [&](double a, double b, bool fade_a, bool fade_b) {
    std::vector<double> c{a};
    if (fade_a && a + d.feather_m < b) c.push_back(a + d.feather_m);
    if (fade_b && b - d.feather_m > c.back()) c.push_back(b - d.feather_m);
    c.push_back(b);
    return c;
  };
  const std::vector<double> xs = cuts(lo.x(), hi.x(), fade_x0, fade_x1), ys = cuts(lo.y(), hi.y(), fade_y0, fade_y1);
  std::vector<SurfaceTile> tiles;
  for (std::size_t i = 0; i + 1 < xs.size(); ++i)
    for (std::size_t j = 0; j + 1 < ys.size(); ++j)
      TileSurface(h, FitTile(h, xs[i], ys[j], xs[i + 1], ys[j + 1]), d.feather_tolerance_m, kMinTileM, kMaxTileM,
                  tiles);
  std::vector<TriangleMesh> out;
  for (const SurfaceTile& t : tiles) {
    const Eigen::Vector3d ex = Eigen::Vector3d(1.0, 0.0, t.slope_x).normalized();
    const Eigen::Vector3d n = Eigen::Vector3d(-t.slope_x, -t.slope_y, 1.0).normalized();
    Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
    P.linear().col(0) = ex;
    P.linear().col(1) = n.cross(ex).normalized();
    P.linear().col(2) = n;
    const Eigen::Vector3d half(0.5 * (t.x1 - t.x0) * std::sqrt(1.0 + t.slope_x * t.slope_x) + kOverlapM,
                               0.5 * (t.y1 - t.y0) * std::sqrt(1.0 + t.slope_y * t.slope_y) + kOverlapM,
                               0.5 * thickness);
    P.translation() = Eigen::Vector3d(0.5 * (t.x0 + t.x1), 0.5 * (t.y0 + t.y1), t.z_m) - half.z() * n;
    out.emplace_back();
    AppendBox(P, half, out.back().first, out.back().second);
  }
  return out;
}

}  // namespace

AsBuiltWorld::AsBuiltWorld(const Site& site, const AsBuiltSpec& spec, std::uint64_t surface_seed,
                           const CollisionParams& collision)
    : mesh_(site.model), surface_seed_(surface_seed) {
  collision.Validate();
  std::map<std::string, int> mat_index;
  for (const auto& [name, m] : site.materials) {
    mat_index[name] = static_cast<int>(materials_.size());
    material_names_.push_back(name);
    materials_.push_back(m);
  }
  auto material_id = [&](const std::string& name, const std::string& where) {
    auto it = mat_index.find(name);
    if (it == mat_index.end()) {
      std::string known;
      for (const auto& n : material_names_) known += " " + n;
      throw common::ConfigError(where + ": unknown material '" + name + "'; known:" + known);
    }
    return it->second;
  };
  for (const auto& c : mesh_.components())
    component_material_.push_back(material_id(site.MaterialOf(c.name), site.yaml_path));

  std::set<int> removed;
  struct Feathered {
    std::string name;
    ComponentKind kind;
    int material;
    std::vector<TriangleMesh> tiles;
  };
  std::vector<Feathered> feathered;   // replace their components once the others are in place
  for (std::size_t i = 0; i < spec.components.size(); ++i) {
    const ComponentDeviation& d = spec.components[i];
    const std::string where = "as_built.components[" + std::to_string(i) + "]";
    const int ci = mesh_.FindComponent(d.component);
    if (ci < 0) {
      std::string known;
      for (const auto& c : mesh_.components()) known += " " + c.name;
      throw common::ConfigError(where + ".component: no component '" + d.component + "' in " + site.mesh_path +
                                "; components:" + known);
    }
    if (!d.material.empty()) component_material_[ci] = material_id(d.material, where + ".material");
    if (d.removed) removed.insert(ci);
    const Eigen::Vector3d pivot =
        d.pivot_m.empty() ? mesh_.ComponentCentroid(ci) : Eigen::Vector3d(d.pivot_m[0], d.pivot_m[1], d.pivot_m[2]);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translate(pivot + d.offset_m);
    T.rotate(common::RotationFromRpy(d.rotation_rad.x(), d.rotation_rad.y(), d.rotation_rad.z()));
    T.translate(-pivot);
    if (d.feather_m > 0.0) {
      const auto pieces = mesh_.ConnectedPieces(ci);
      CollisionPiece box;
      const bool axis_aligned = pieces.size() == 1 && FitBox(mesh_, pieces[0], box) &&
                                (box.T_world_piece.linear().cwiseAbs().colwise().maxCoeff().array() > 1.0 - 1e-9).all();
      if (!axis_aligned)
        throw common::ConfigError(where + ".feather_m: component '" + d.component +
                                  "' is not one axis-aligned box (feathering builds the surface of such a slab)");
      feathered.push_back({d.component, mesh_.components()[ci].kind, component_material_[ci],
                           FeatheredTiles(mesh_.ComponentBounds(ci), T, d)});
      removed.insert(ci);
      continue;
    }
    if (!T.isApprox(Eigen::Isometry3d::Identity())) mesh_.TransformComponent(ci, T);
  }
  if (!removed.empty()) {
    std::vector<bool> keep(mesh_.components().size(), true);
    std::vector<int> kept_material;
    for (std::size_t ci = 0; ci < keep.size(); ++ci) {
      keep[ci] = !removed.count(static_cast<int>(ci));
      if (keep[ci]) kept_material.push_back(component_material_[ci]);
    }
    mesh_ = mesh_.Subset(keep);
    component_material_ = kept_material;
  }
  for (const Feathered& f : feathered) {
    for (const auto& [v, tri] : f.tiles) mesh_.AddComponent(f.name, f.kind, v, tri);
    component_material_.push_back(f.material);
  }
  for (std::size_t i = 0; i < spec.objects.size(); ++i) {
    const StaticObject& o = spec.objects[i];
    if (mesh_.FindComponent(o.name) >= 0)
      throw common::ConfigError("as_built.objects[" + std::to_string(i) + "].name: '" + o.name +
                                "' is already a component of the building model");
    std::vector<Eigen::Vector3d> v;
    std::vector<Eigen::Vector3i> f;
    const Eigen::Isometry3d T = PoseFrom(o.position_m, o.rotation_rad);
    if (o.shape == "box") AppendBox(T, 0.5 * o.size_m, v, f);
    else AppendCylinder(T, o.radius_m, 0.5 * o.length_m, 24, v, f);
    mesh_.AddComponent(o.name, ComponentKind::kOther, v, f);
    component_material_.push_back(material_id(o.material, "as_built.objects[" + std::to_string(i) + "].material"));
  }
  for (std::size_t i = 0; i < spec.dynamic_obstacles.size(); ++i) {
    dynamic_.push_back(spec.dynamic_obstacles[i]);
    dynamic_material_.push_back(
        material_id(spec.dynamic_obstacles[i].material, "as_built.dynamic_obstacles[" + std::to_string(i) + "].material"));
  }
  mesh_.Validate("as-built world of " + site.yaml_path);
  caster_ = std::make_unique<common::RayCaster>(mesh_);
  triangle_material_.resize(mesh_.triangles().size());
  for (std::size_t t = 0; t < triangle_material_.size(); ++t)
    triangle_material_[t] = component_material_[mesh_.triangle_component()[t]];
  BuildPieces(collision);
  // Cylindrical objects keep their exact primitive for physics.
  for (const StaticObject& o : spec.objects) {
    if (o.shape != "cylinder") continue;
    for (auto& p : pieces_) {
      if (p.component != o.name) continue;
      p.is_box = false;
      p.is_cylinder = true;
      p.T_world_piece = PoseFrom(o.position_m, o.rotation_rad);
      p.half_size_m = {o.radius_m, o.radius_m, 0.5 * o.length_m};
    }
    for (auto& r : piece_rules_)
      if (r.component == o.name) r.detail = "a static object: its cylinder primitive";
  }
}

void AsBuiltWorld::BuildPieces(const CollisionParams& collision) {
  pieces_.clear();
  piece_rules_.clear();
  for (std::size_t ci = 0; ci < mesh_.components().size(); ++ci) {
    ComponentCollision c = BuildCollisionPieces(mesh_, static_cast<int>(ci), collision);
    for (CollisionPiece& piece : c.pieces) {
      piece.material = component_material_[ci];
      pieces_.push_back(std::move(piece));
    }
    for (PieceRule& r : c.rules) piece_rules_.push_back(std::move(r));
  }
}

SensedHit AsBuiltWorld::Finish(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const common::RayHit& hit,
                               double t_s, double t_max, bool with_roughness) const {
  SensedHit best;
  bool& have = best.hit;
  if (hit.Hit()) {
    best.planar_range_m = hit.range_m;
    best.normal = hit.normal.dot(d) > 0 ? Eigen::Vector3d(-hit.normal) : hit.normal;
    best.component = mesh_.triangle_component()[hit.triangle];
    best.material = component_material_[best.component];
    have = true;
  }
  // Dynamic obstacles: in front of the static hit, the nearest wins.
  for (std::size_t i = 0; i < dynamic_.size(); ++i) {
    double r;
    Eigen::Vector3d n;
    if (!HitDynamic(i, PlacementAt(i, t_s), o, d, have ? best.planar_range_m : t_max, r, n)) continue;
    best.planar_range_m = r;
    best.normal = n;
    best.component = -1;
    best.dynamic_obstacle = static_cast<int>(i);
    best.material = dynamic_material_[i];
    have = true;
  }
  if (!have) return best;
  const Material& m = materials_[best.material];
  best.range_m = best.planar_range_m;
  if (with_roughness && !m.transparent && (m.roughness_rms_m > 0 || m.unit_length_m > 0)) {
    const Eigen::Vector3d p = o + best.planar_range_m * d;
    const double disp = SurfaceDisplacement(m, p, best.normal, surface_seed_);
    const double cos_inc = std::max(0.2, std::abs(best.normal.dot(d)));
    best.range_m = best.planar_range_m - disp / cos_inc;
  }
  return best;
}

std::optional<SensedHit> AsBuiltWorld::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_s,
                                            double t_min, double t_max, bool with_roughness) const {
  auto hit = caster_->Cast(o, d, t_min, t_max);
  SensedHit h = Finish(o, d, hit ? *hit : common::RayHit{}, t_s, t_max, with_roughness);
  if (!h.hit) return std::nullopt;
  return h;
}

AsBuiltWorld::Placement AsBuiltWorld::PlacementAt(std::size_t i, double t_s) const {
  const Eigen::Vector3d pose = dynamic_[i].PoseAt(t_s);
  return {Eigen::Vector3d(pose.x(), pose.y(), 0.5 * dynamic_[i].size_m.z()), std::cos(pose.z()), std::sin(pose.z())};
}

bool AsBuiltWorld::HitDynamic(std::size_t i, const Placement& at, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                              double t_max, double& range_m, Eigen::Vector3d& normal) const {
  // Slab test in the box's frame.
  const Eigen::Vector3d half = 0.5 * dynamic_[i].size_m;
  const double c = at.c, s = at.s;
  const Eigen::Vector3d rel = o - at.centre_m;
  const Eigen::Vector3d lo(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y(), rel.z());
  const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  double t0 = 0.0, t1 = t_max;
  int axis = -1;
  double sign = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(ld[k]) < 1e-12) {
      if (std::abs(lo[k]) > half[k]) return false;
      continue;
    }
    double ta = (-half[k] - lo[k]) / ld[k], tb = (half[k] - lo[k]) / ld[k];
    double sg = -1.0;
    if (ta > tb) {
      std::swap(ta, tb);
      sg = 1.0;
    }
    if (ta > t0) {
      t0 = ta;
      axis = k;
      sign = sg;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;   // origin inside the box
  Eigen::Vector3d n_local = Eigen::Vector3d::Zero();
  n_local[axis] = sign;
  range_m = t0;
  normal = Eigen::Vector3d(c * n_local.x() - s * n_local.y(), s * n_local.x() + c * n_local.y(), n_local.z());
  return true;
}

void AsBuiltWorld::CastScan16(const std::array<Eigen::Vector3d, 16>& origins,
                              const std::array<Eigen::Vector3d, 16>& dirs, const std::array<double, 16>& t_s,
                              int count, double t_min, double t_max, std::array<ScanHit, 16>& out) const {
  std::array<float, 16> range;
  std::array<int, 16> tri;
  caster_->Cast16Fast(origins, dirs, count, t_min, t_max, range, tri);
  for (int i = 0; i < count; ++i) {
    ScanHit& h = out[i];
    h.material = -1;
    if (tri[i] >= 0) {
      h.range_m = range[i];
      h.cos_incidence = static_cast<float>(std::abs(caster_->Normal(tri[i]).dot(dirs[i])));
      h.material = triangle_material_[tri[i]];
    }
  }
  if (count == 0) return;
  // Each obstacle placed once per packet, at its middle: 16 firings of a VLP-16
  // span 0.9 ms, in which a person walking at 1.5 m/s moves 1.3 mm, against the
  // scanner's 3 cm of range noise. Placing them per ray cost more than the rays.
  const double t_mid = 0.5 * (t_s[0] + t_s[count - 1]);
  for (std::size_t k = 0; k < dynamic_.size(); ++k) {
    const Placement at = PlacementAt(k, t_mid);
    for (int i = 0; i < count; ++i) {
      ScanHit& h = out[i];
      double r;
      Eigen::Vector3d n;
      if (!HitDynamic(k, at, origins[i], dirs[i], h.material >= 0 ? h.range_m : t_max, r, n)) continue;
      h.range_m = static_cast<float>(r);
      h.cos_incidence = static_cast<float>(std::abs(n.dot(dirs[i])));
      h.material = dynamic_material_[k];
    }
  }
}

std::optional<double> AsBuiltWorld::FloorHeight(double x, double y, double from_z_m) const {
  // Cast down from from_z_m; walls/objects hit first are skipped by continuing below them.
  Eigen::Vector3d o(x, y, from_z_m);
  const Eigen::Vector3d d(0, 0, -1);
  double t = 0.0;
  for (int guard = 0; guard < 16; ++guard) {
    auto hit = caster_->Cast(o, d, t + 1e-6, 5.0);
    if (!hit) return std::nullopt;
    const int comp = mesh_.triangle_component()[hit->triangle];
    if (mesh_.components()[comp].kind == ComponentKind::kFloor && hit->normal.z() > 0.5)
      return o.z() - hit->range_m;
    t = hit->range_m;
  }
  return std::nullopt;
}

}  // namespace waco::sim
