#pragma once
// The as-built world: the as-planned building model with the deviations that only
// the simulator knows (moved or tilted components, other materials, unmodelled
// objects, glass, people and boxes moving on scripted paths). The simulator senses
// and collides with this world; the stack never sees it.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"
#include "waco/common/ray_caster.hpp"
#include "waco/sim/collision_pieces.hpp"
#include "waco/sim/site.hpp"

namespace waco::sim {

// A per-component deviation: rigid offset and rotation (roll, pitch, yaw about
// `pivot_m`, default the component's centroid), a different material, or removal.
//
// Feathering (`feather_m` > 0) is for a slab that was poured inclined or sagging
// but meets the floor around it: of the rigid deviation only the vertical
// displacement of the top face is kept, faded out (smoothstep) from full at
// `feather_m` inside the footprint's edges to zero at the edges, so there is no
// step where the robot drives on or off (a rigidly tilted slab has one that can
// stall a wheel: docs/scenes.md). The surface is built from tilted boxes
// (physics collides boxes, and rays see the same boxes), split until each fits
// the faded surface within
// `feather_tolerance_m`. `feather_edges` names the edges that fade (x_min,
// x_max, y_min, y_max; default all): an edge under a wall need not, and one
// through the pivot has nothing to fade, so a slab tilted about the edge it
// meets the floor along keeps its full tilt there. Only for a component that is
// one axis-aligned box; offset_m x/y and yaw are rejected (a fade of a
// horizontal shift means nothing).
struct ComponentDeviation {
  std::string component;             // name in the as-planned model
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();       // translation (m, building frame)
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero();   // roll, pitch, yaw about pivot_m (rad)
  std::vector<double> pivot_m;       // [x, y, z] (m, building frame); empty: centroid of the component
  std::string material;              // material name; empty: as planned
  bool removed = false;              // not built at all
  double feather_m = 0.0;            // fade width inside the edges (m); 0: rigid (steps at the edges)
  double feather_tolerance_m = 1e-3; // largest gap between a tile and the faded surface (m)
  std::vector<std::string> feather_edges{"x_min", "x_max", "y_min", "y_max"};   // edges that fade
  template <class V>
  void VisitFields(V& v) {
    v("component", component);
    v("offset_m", offset_m);
    v("rotation_rad", rotation_rad);
    v("pivot_m", pivot_m);
    v("material", material);
    v("removed", removed);
    v("feather_m", feather_m);
    v("feather_tolerance_m", feather_tolerance_m);
    v("feather_edges", feather_edges);
  }
  void Validate() const;
};

// An object the building model does not know (pipe, clutter box, pallet).
struct StaticObject {
  std::string name;
  std::string shape = "box";                     // box | cylinder
  Eigen::Vector3d size_m{0.5, 0.5, 0.5};         // box: full edge lengths
  double radius_m = 0.05;                        // cylinder
  double length_m = 1.0;                         // cylinder, along its local z
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();   // centre (building frame)
  Eigen::Vector3d rotation_rad = Eigen::Vector3d::Zero(); // roll, pitch, yaw
  std::string material = "cardboard";                     // material name (built-in or the site's)
  template <class V>
  void VisitFields(V& v) {
    v("name", name);
    v("shape", shape);
    v("size_m", size_m);
    v("radius_m", radius_m);
    v("length_m", length_m);
    v("position_m", position_m);
    v("rotation_rad", rotation_rad);
    v("material", material);
  }
  void Validate() const;
};

// A pose of a dynamic obstacle's box centre on the floor (building frame) at
// robot time t_s.
struct Waypoint {
  double t_s = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  template <class V>
  void VisitFields(V& v) {
    v("t_s", t_s);
    v("x_m", x_m);
    v("y_m", y_m);
    v("yaw_rad", yaw_rad);
  }
};

// A box (a person, a cart) moving on a piecewise-linear path on the floor.
struct DynamicObstacle {
  std::string name;
  Eigen::Vector3d size_m{0.5, 0.4, 1.8};   // box edge lengths (m), standing on z = 0
  std::vector<Waypoint> path;              // in time order
  bool loop = false;                       // after the last waypoint, start over
  std::string material = "fabric";
  template <class V>
  void VisitFields(V& v) {
    v("name", name);
    v("size_m", size_m);
    v("path", path);
    v("loop", loop);
    v("material", material);
  }
  void Validate() const;
  // Planar pose (x, y, yaw) at time t: before the first waypoint at the first,
  // after the last at the last (or wrapped when looping).
  Eigen::Vector3d PoseAt(double t_s) const;
};

struct AsBuiltSpec {
  std::vector<ComponentDeviation> components;
  std::vector<StaticObject> objects;
  std::vector<DynamicObstacle> dynamic_obstacles;
  template <class V>
  void VisitFields(V& v) {
    v("components", components);
    v("objects", objects);
    v("dynamic_obstacles", dynamic_obstacles);
  }
};

// What a laser sees along a ray.
struct SensedHit {
  bool hit = false;              // false: nothing within range
  double range_m = 0.0;          // to the real (rough) surface
  double planar_range_m = 0.0;   // to the modelled face of the as-built geometry
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();   // facing the ray origin
  int material = 0;
  int component = -1;            // as-built component index; -1 for dynamic obstacles
  int dynamic_obstacle = -1;
};

class AsBuiltWorld {
 public:
  // Throws common::ConfigError/std::runtime_error naming the bad deviation, and
  // std::runtime_error naming the component (common::Label) whose collision
  // geometry cannot be built (sim/collision_pieces.hpp).
  AsBuiltWorld(const Site& site, const AsBuiltSpec& spec, std::uint64_t surface_seed,
               const CollisionParams& collision = {});

  const common::BuildingModel& mesh() const { return mesh_; }
  const std::vector<std::string>& material_names() const { return material_names_; }
  const Material& material(int i) const { return materials_[i]; }
  int ComponentMaterial(int component) const { return component_material_[component]; }
  const std::vector<CollisionPiece>& pieces() const { return pieces_; }
  // How each part of each component was collided (rule, piece count, and for
  // thin, sensed-only and unsplit parts a detail worth a warning), in component order.
  const std::vector<PieceRule>& piece_rules() const { return piece_rules_; }
  const std::vector<DynamicObstacle>& dynamic_obstacles() const { return dynamic_; }
  const common::RayCaster& static_caster() const { return *caster_; }

  // First surface along origin + t dir (dir unit) at time t_s, including dynamic
  // obstacles. Transparent surfaces are returned too (the sensor decides).
  // Roughness is applied when asked (millimetre sensors); a centimetre-noise
  // LiDAR skips it, which saves most of the cost of a hit.
  std::optional<SensedHit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_s,
                                double t_min, double t_max, bool with_roughness = true) const;
  // What a centimetre-class scanner needs of a hit: no roughness, float range.
  struct ScanHit {
    float range_m = 0.f;
    float cos_incidence = 0.f;
    int material = -1;   // -1: no hit
  };
  // A packet of up to 16 rays (the first `count`), each with its own origin and
  // time (a LiDAR laser over 16 consecutive firings).
  void CastScan16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& dirs,
                  const std::array<double, 16>& t_s, int count, double t_min, double t_max,
                  std::array<ScanHit, 16>& out) const;

  // Height of the as-built floor under (x, y): the highest floor-kind surface
  // below z = from_z_m (1 m: the ground floor; a storey's floor + 1 m for
  // another); nullopt off the floor.
  std::optional<double> FloorHeight(double x_m, double y_m, double from_z_m = 1.0) const;

 private:
  SensedHit Finish(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, const common::RayHit& hit, double t_s,
                   double t_max, bool with_roughness) const;
  void BuildPieces(const CollisionParams& collision);
  common::BuildingModel mesh_;
  // Where a dynamic obstacle's box stands at one instant: centre and yaw's cos/sin.
  struct Placement {
    Eigen::Vector3d centre_m;
    double c = 1.0, s = 0.0;
  };
  Placement PlacementAt(std::size_t i, double t_s) const;
  // Intersects one dynamic obstacle's box, placed; range and unit normal.
  bool HitDynamic(std::size_t i, const Placement& at, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  double t_max, double& range_m, Eigen::Vector3d& normal) const;
  std::vector<int> component_material_;
  std::vector<int> triangle_material_;
  std::vector<std::string> material_names_;
  std::vector<Material> materials_;
  std::vector<CollisionPiece> pieces_;
  std::vector<PieceRule> piece_rules_;
  std::vector<DynamicObstacle> dynamic_;
  std::vector<int> dynamic_material_;
  std::unique_ptr<common::RayCaster> caster_;
  std::uint64_t surface_seed_;
};

}  // namespace waco::sim
