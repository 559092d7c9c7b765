#pragma once
// Collision geometry of a building model component: the convex pieces (boxes and
// point sets whose convex hull the physics collides) built from its triangles.
// Only the physics sees these; rays and rendering of the building mesh stay exact.
//
// A component is split into parts (BuildingModel::ConnectedPieces: per source
// object, connected through shared vertices), and each part gets exactly one rule,
// tried in this order:
//
//  1. kSensedOnly: the part is degenerate in two dimensions (its vertices span
//     less than `thin_part_m` along two of its principal axes: a point, a line,
//     a wire). No collision piece; rays still see its triangles when they have area.
//  2. kThin: its extent along its thinnest principal axis (PCA of its vertices)
//     is below `thin_part_m` (a pane, a plate, a shower panel as a flat mesh). It
//     is collided as a slab `thin_collision_thickness_m` thick centred on its
//     mid-plane: one box when the convex hull of its vertices, projected on that
//     plane, fills its minimum-area rectangle (to 0.1 %), else that projected hull
//     offset by +-half the thickness along the normal (a prism whose convex hull
//     the physics collides). Either closes openings in the part (a pane or a
//     plate has none).
//  3. kBox: a part of 12 triangles and 8 distinct vertices whose faces are three
//     orthogonal pairs (FitBox, which looks at the triangle count first); or a
//     closed part (every edge used as often in each direction: the divergence
//     theorem then gives its volume) whose volume is within 0.1 % of its box in
//     the oriented frame below (a box with finer tessellated faces).
//  4. kSplit: a part with openings. The part must be closed along its thin axis
//     (every line along it leaves the part as often as it enters: a closed part,
//     or one whose faces along the axis are missing or meet at T-junctions, as
//     assimp's IFC importer leaves the top and reveal faces of walls with
//     openings), concave (a closed part: an edge reflex by more than 0.1 mm or
//     shared by more than two triangles; a convex part's hull is exact and stays
//     rule 5), slab-like in its oriented frame (thinnest extent at most
//     `split_max_thickness_m`: walls and slabs), and its volume below
//     `split_fill_ratio` of the prism over the convex hull of its outline (the
//     outline projected along the thin axis, times the thinnest extent). The
//     volume is the divergence theorem's with the field w e_w (w along the thin
//     axis), which only faces facing along that axis enter. The oriented frame: one axis is the direction of the
//     largest total face area, the second that of the largest area of faces
//     perpendicular to it (else the vertices' principal axis in that plane),
//     the thin axis the one of the three with the smallest extent. In that
//     frame the distinct vertex coordinates along the two long axes (merged into
//     clusters no wider than `split_merge_m`) make a grid; a cell is solid where
//     the line along the thin axis through its centre passes through the part
//     (by the winding of the crossings), spanning from the first entry to the
//     last exit there. A cell whose centre, corners and edge midpoints (inset by
//     `split_merge_m`) disagree (a sloped gable edge or a varying thickness
//     crosses it) is divided into sub-cells no larger than `split_resolution_m`,
//     each classified by its centre: the boxes follow a sloped outline within
//     `split_resolution_m`. Cells (and the sub-cells of one divided cell) with
//     the same span are merged greedily into maximal rectangles (along rows or
//     columns, whichever gives fewer), and each rectangle becomes a box over its
//     span. If the grid cells and sub-cells would exceed `split_max_cells`, the
//     boxes `split_max_boxes`, or the boxes' volume differs from the part's by
//     more than 10 %, the part falls back to rule 5 and PieceRule::detail says
//     why (its hull closes the openings).
//  5. kHull: anything else: the part's vertices, whose convex hull the physics
//     collides (a part neither closed nor closed along its thin axis always). The hull must be three-dimensional:
//     an initial simplex (as qhull builds one) at least `thin_part_m` wide and
//     `thin_part_m` / 4 high, else std::runtime_error naming the component
//     (common::Label) and the part at AsBuiltWorld construction, never a qhull
//     failure when the physics starts.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "waco/common/building_model.hpp"

namespace waco::sim {

struct CollisionParams {
  // Thinner parts are collided as slabs (a pane, a plate): 1 mm, below any
  // built element and above the float round-off of IFC tessellations.
  double thin_part_m = 1e-3;
  // Thickness of the slab a thin part is collided as: 10 mm, about a glass
  // pane's, and thick enough for MuJoCo's contacts at a 2 ms step.
  double thin_collision_thickness_m = 0.01;
  // Thickest part that is split into boxes when it has openings: 0.6 m covers
  // walls and floor slabs, not furniture-sized solids.
  double split_max_thickness_m = 0.6;
  // A concave part is split when its volume is below this fraction of the prism
  // over its outline's convex hull.
  double split_fill_ratio = 0.97;
  // Largest sub-cell where the outline is not rectilinear (m): how closely the
  // boxes follow a sloped gable edge.
  double split_resolution_m = 0.1;
  // Vertex coordinates closer than this along an axis are one grid line (m).
  double split_merge_m = 1e-3;
  int split_max_cells = 250000;   // samples of the grid and its sub-cells
  int split_max_boxes = 256;      // boxes of one part
  template <class V>
  void VisitFields(V& v) {
    v("thin_part_m", thin_part_m);
    v("thin_collision_thickness_m", thin_collision_thickness_m);
    v("split_max_thickness_m", split_max_thickness_m);
    v("split_fill_ratio", split_fill_ratio);
    v("split_resolution_m", split_resolution_m);
    v("split_merge_m", split_merge_m);
    v("split_max_cells", split_max_cells);
    v("split_max_boxes", split_max_boxes);
  }
  void Validate() const;
};

// A convex piece for physics: a box when the piece is one, else its vertices (the
// physics engine collides their convex hull).
struct CollisionPiece {
  std::string component;
  common::ComponentKind kind = common::ComponentKind::kOther;
  int material = 0;
  bool is_box = false;
  bool is_cylinder = false;
  Eigen::Isometry3d T_world_piece = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_size_m = Eigen::Vector3d::Zero();   // box; cylinder: (r, r, half length)
  std::vector<Eigen::Vector3d> vertices;                  // in the piece frame (non-box)
  std::vector<Eigen::Vector3i> faces;                     // for rendering non-box pieces
};

// Which rule made the collision geometry of one part of a component.
struct PieceRule {
  enum class Rule { kBox, kHull, kThin, kSplit, kSensedOnly };
  std::string component;   // component name
  std::string label;       // common::Label of the component, for messages
  int part = 0;            // index into BuildingModel::ConnectedPieces(component)
  Rule rule = Rule::kHull;
  int pieces = 0;          // collision pieces made (0 for kSensedOnly)
  // Why, for what a user should know of: a thin part's thickness, a sensed-only
  // part's shape, why a part with openings kept its hull. Empty otherwise.
  std::string detail;
};
const char* ToString(PieceRule::Rule rule);

struct ComponentCollision {
  std::vector<CollisionPiece> pieces;   // material 0: the caller sets it
  std::vector<PieceRule> rules;         // one per part, in part order
};

// The collision pieces of one component of `model` by the rules above. Throws
// std::invalid_argument for bad params, std::runtime_error naming the component
// when a part's geometry cannot be built.
ComponentCollision BuildCollisionPieces(const common::BuildingModel& model, int component,
                                        const CollisionParams& params);

// Recognizes an (oriented) box from a closed part of 12 triangles and 8 distinct
// vertices (rule 3's first case); false otherwise, after looking at the
// triangle count only when it is not 12.
bool FitBox(const common::BuildingModel& model, const std::vector<int>& tris, CollisionPiece& piece);

// One part (triangle indices into model.triangles()) of component `component`.
ComponentCollision BuildPartPieces(const common::BuildingModel& model, int component, const std::vector<int>& tris,
                                   int part, const CollisionParams& params);

}  // namespace waco::sim
