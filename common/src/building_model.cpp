#include "waco/common/building_model.hpp"

#include "waco/common/ifc_file.hpp"
#include "waco/common/io.hpp"

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <optional>
#include <regex>
#include <set>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace waco::common {

namespace {
constexpr std::pair<ComponentKind, const char*> kKindNames[] = {
    {ComponentKind::kFloor, "floor"},     {ComponentKind::kWall, "wall"},         {ComponentKind::kColumn, "column"},
    {ComponentKind::kOpening, "opening"}, {ComponentKind::kCeiling, "ceiling"},   {ComponentKind::kOther, "other"},
    {ComponentKind::kDoor, "door"},       {ComponentKind::kWindow, "window"},     {ComponentKind::kRoof, "roof"},
    {ComponentKind::kStair, "stair"},     {ComponentKind::kRailing, "railing"},   {ComponentKind::kFurniture, "furniture"},
    {ComponentKind::kCovering, "covering"}, {ComponentKind::kSpace, "space"},     {ComponentKind::kBeam, "beam"},
    {ComponentKind::kPlate, "plate"}};

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
}  // namespace

const char* ToString(ComponentKind kind) {
  for (const auto& [k, name] : kKindNames)
    if (k == kind) return name;
  return "other";
}

bool ParseComponentKind(const std::string& text, ComponentKind& kind) {
  for (const auto& [k, name] : kKindNames)
    if (text == name) {
      kind = k;
      return true;
    }
  return false;
}

ComponentKind GuessComponentKind(const std::string& name) {
  const std::string n = Lower(name);
  auto starts = [&](const char* s) { return n.rfind(s, 0) == 0; };
  if (starts("floor") || starts("slab")) return ComponentKind::kFloor;
  if (starts("ceiling")) return ComponentKind::kCeiling;
  if (starts("roof")) return ComponentKind::kRoof;
  if (starts("door")) return ComponentKind::kDoor;
  if (starts("window") || starts("glass")) return ComponentKind::kWindow;
  if (starts("opening")) return ComponentKind::kOpening;
  if (starts("column")) return ComponentKind::kColumn;
  if (starts("wall")) return ComponentKind::kWall;
  if (starts("stair")) return ComponentKind::kStair;
  if (starts("railing")) return ComponentKind::kRailing;
  return ComponentKind::kOther;
}

ComponentKind IfcComponentKind(const std::string& entity, const std::string& predefined_type) {
  const std::string e = Lower(entity), p = Lower(predefined_type);
  auto is = [&](const char* s) { return e == s; };
  if (is("ifcslab")) return p == "roof" ? ComponentKind::kRoof : ComponentKind::kFloor;   // FLOOR, BASESLAB, LANDING
  if (e.rfind("ifcwall", 0) == 0 || is("ifccurtainwall")) return ComponentKind::kWall;
  if (is("ifccolumn") || is("ifcfooting") || is("ifcpile")) return ComponentKind::kColumn;
  if (is("ifcdoor")) return ComponentKind::kDoor;
  if (is("ifcwindow")) return ComponentKind::kWindow;
  if (is("ifcopeningelement")) return ComponentKind::kOpening;
  if (is("ifcroof")) return ComponentKind::kRoof;
  if (is("ifcstair") || is("ifcstairflight") || is("ifcramp") || is("ifcrampflight")) return ComponentKind::kStair;
  if (is("ifcrailing")) return ComponentKind::kRailing;
  if (is("ifcfurnishingelement") || is("ifcfurniture") || is("ifcsystemfurnitureelement"))
    return ComponentKind::kFurniture;
  if (is("ifccovering")) {
    if (p == "ceiling") return ComponentKind::kCeiling;
    if (p == "roofing") return ComponentKind::kRoof;
    return ComponentKind::kCovering;   // FLOORING too: a finish on a slab, not the walking surface's owner
  }
  if (is("ifcspace")) return ComponentKind::kSpace;
  if (is("ifcbeam") || is("ifcmember")) return ComponentKind::kBeam;
  if (is("ifcplate")) return ComponentKind::kPlate;
  return ComponentKind::kOther;
}

std::string Label(const Component& c) { return c.global_id.empty() ? c.name : c.name + " (" + c.global_id + ")"; }

namespace {

Eigen::Matrix4d ToEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

// assimp names IFC element nodes "Ifc<Type>_<Name>_<GlobalId>" (22-character id).
struct IfcNodeName {
  std::string type, name, guid;
};
std::optional<IfcNodeName> ParseIfcNodeName(const std::string& node) {
  static const std::regex re("^(Ifc[A-Za-z]+)_(.*)_([0-9A-Za-z_$]{22})$");
  std::smatch m;
  if (!std::regex_match(node, m, re)) return std::nullopt;
  return IfcNodeName{m[1], m[2], m[3]};
}

}  // namespace

namespace {

// How one assimp mesh becomes (part of) a component.
struct NodeComponent {
  std::string name;
  ComponentKind kind = ComponentKind::kOther;
  const ifc::Product* product = nullptr;
};

// Loads the IFC metadata of `path`; the components take their names, kinds,
// storeys and hosts from it, keyed by the GlobalId in assimp's node names.
class IfcProducts {
 public:
  explicit IfcProducts(const std::string& path) : meta_(ifc::LoadMetadata(path)) {}
  const ifc::Metadata& meta() const { return meta_; }
  const ifc::Product* Find(const std::string& guid) const { return meta_.Find(guid); }
  // The component of a product: its Name (its GlobalId when unnamed; with the
  // GlobalId appended when another product has the same Name).
  NodeComponent Component(const ifc::Product& p) {
    NodeComponent c;
    c.product = &p;
    std::string name = p.name.empty() ? p.global_id : p.name;
    auto it = guid_of_name_.emplace(name, p.global_id).first;
    if (it->second != p.global_id) name += "#" + p.global_id;
    c.name = name;
    c.kind = IfcComponentKind(p.entity, p.predefined_type);
    if (const ifc::Product* parent = p.parent_global_id.empty() ? nullptr : meta_.Find(p.parent_global_id)) {
      const ComponentKind pk = IfcComponentKind(parent->entity, parent->predefined_type);
      if (pk == ComponentKind::kRoof || pk == ComponentKind::kStair) c.kind = pk;   // a roof's slabs, a stair's flights
    }
    return c;
  }
  // Where each storey's node was placed (building frame z, m), by GlobalId.
  std::map<std::string, double> storey_node_z;

 private:
  ifc::Metadata meta_;
  std::map<std::string, std::string> guid_of_name_;
};

// What assimp may open while it reads a model: the model file and files in its
// folder or below it (a glTF's buffers and images, an OBJ's mtllib), regular
// files within the size limit, read only. Anything else (`../../etc/passwd`, an
// absolute path, a symlink out, a FIFO) is refused and remembered, so that the
// load fails naming it instead of reading it.
class FolderIOSystem final : public Assimp::DefaultIOSystem {
 public:
  explicit FolderIOSystem(const std::string& model_path)
      : root_(std::filesystem::weakly_canonical(std::filesystem::absolute(model_path)).parent_path()) {}
  bool Exists(const char* file) const override { return Refusal(file, "rb").empty() && DefaultIOSystem::Exists(file); }
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override {
    std::string why = Refusal(file, mode);
    if (!why.empty()) why = std::string(file) + ": " + why;
    else try {
        CheckInputFile(file, kMaxModelFileBytes);
        return DefaultIOSystem::Open(file, mode);
      } catch (const std::exception& e) {
        why = e.what();   // names the file
      }
    if (refused_.empty()) refused_ = why;
    return nullptr;
  }
  const std::string& refused() const { return refused_; }   // the first refused open; empty: none

 private:
  // Why `file` may not be opened in `mode`; empty when it may.
  std::string Refusal(const char* file, const char* mode) const {
    namespace fs = std::filesystem;
    if (std::string(mode).find_first_of("wa+") != std::string::npos) return "may not be opened for writing";
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::absolute(file), ec);
    const auto end = std::mismatch(root_.begin(), root_.end(), p.begin(), p.end()).first;
    if (ec || end != root_.end()) return "outside the model's folder " + root_.string();
    return {};
  }
  std::filesystem::path root_;
  mutable std::string refused_;
};

bool IsIfcFile(const std::string& path) {
  return Lower(std::filesystem::path(path).extension().string()) == ".ifc";
}

// assimp's PLY reader (5.2) never returns on a header without its `end_header`
// line (tests/fuzz/corpus/mesh_ply/crash-header-without-end): refuse such a file
// before it gets there. The header is ASCII text in every PLY format.
void CheckPlyHeader(const std::string& path) {
  if (Lower(std::filesystem::path(path).extension().string()) != ".ply") return;
  constexpr std::size_t kMaxHeaderBytes = 64 * 1024;   // shipped headers: ~300 bytes
  std::ifstream in(path, std::ios::binary);
  std::string head(kMaxHeaderBytes, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  std::istringstream lines(head);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") return;
  }
  throw std::runtime_error(path + ": PLY header without an 'end_header' line in its first " +
                           std::to_string(kMaxHeaderBytes / 1024) + " KiB: not a PLY file");
}

}  // namespace

BuildingModel BuildingModel::Load(const std::string& path, UpAxis up) {
  CheckInputFile(path, kMaxModelFileBytes);  // a regular file of sane size before assimp opens it
  CheckPlyHeader(path);
  Assimp::Importer importer;
  auto* io = new FolderIOSystem(path);   // the importer owns it
  importer.SetIOHandler(io);
  // Our STEP reader first: a file it refuses never reaches assimp's IFC importer,
  // which crashes on some malformed files (tests/fuzz/corpus/mesh_ifc/crash-*).
  std::unique_ptr<IfcProducts> ifc;
  if (IsIfcFile(path)) {
    try {
      ifc = std::make_unique<IfcProducts>(path);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": cannot read the IFC elements' names and relations: " + e.what());
    }
  }
  // Keep one node per object; triangulate polygons; join identical vertices so
  // connectivity (convex pieces for collision) is recoverable. Validating the
  // imported data comes first: the other steps index vertices by face indices
  // that a malformed file may put out of range (a crash in assimp otherwise).
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                                     aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!io->refused().empty())
    throw std::runtime_error(path + ": the model refers to a file it may not read: " + io->refused());
  if (!scene || !scene->mRootNode)
    throw std::runtime_error(path + ": cannot read building model: " + importer.GetErrorString());
  BuildingModel model;
  model.source_ = path;
  std::set<std::string> used_names;
  const std::string stem = std::filesystem::path(path).stem().string();
  if (up == UpAxis::kAuto) {
    const std::string ext = Lower(std::filesystem::path(path).extension().string());
    up = (ext == ".ifc" || ext == ".gltf" || ext == ".glb") ? UpAxis::kY : UpAxis::kZ;
  }
  Eigen::Matrix4d to_z_up = Eigen::Matrix4d::Identity();
  if (up == UpAxis::kY) to_z_up.block<3, 3>(0, 0) << 1, 0, 0, 0, 0, -1, 0, 1, 0;   // (x, y, z) -> (x, -z, y)
  // The component of a node's meshes: an IFC product (the nearest node above
  // that names one: mapped items and aggregates belong to their product), or
  // the node's own name.
  auto component_of = [&](const std::string& name, const std::string& guid, const aiMesh* mesh) {
    NodeComponent c;
    if (ifc)
      if (const ifc::Product* p = ifc->Find(guid)) return ifc->Component(*p);
    c.name = ComponentNameOf(name);
    if (auto node = ParseIfcNodeName(name)) {   // an IFC node the metadata does not know
      c.name = node->name.empty() ? node->guid : node->name;
      c.kind = IfcComponentKind(node->type, "");
    }
    if (c.name.empty() || c.name == "defaultobject" || c.name == "RootNode" || c.name[0] == '<' || c.name[0] == '$' ||
        c.name == "IfcMappedItem")
      c.name = ComponentNameOf(mesh->mName.C_Str());
    if (c.name.empty()) c.name = used_names.empty() ? stem : stem + "_" + std::to_string(used_names.size());
    if (c.kind == ComponentKind::kOther) c.kind = GuessComponentKind(c.name);
    return c;
  };
  std::function<void(const aiNode*, const Eigen::Matrix4d&, const std::string&, const std::string&)> visit =
      [&](const aiNode* node, const Eigen::Matrix4d& parent, const std::string& inherited, const std::string& guid_in) {
        const Eigen::Matrix4d T = parent * ToEigen(node->mTransformation);
        const std::string name = node->mName.length ? node->mName.C_Str() : inherited;
        std::string guid = guid_in;
        if (auto n = ParseIfcNodeName(node->mName.C_Str())) {
          guid = n->guid;
          if (ifc && n->type == "IfcBuildingStorey") ifc->storey_node_z[guid] = T(2, 3);
        }
        for (unsigned mi = 0; mi < node->mNumMeshes; ++mi) {
          const aiMesh* mesh = scene->mMeshes[node->mMeshes[mi]];
          if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
          const NodeComponent c = component_of(name, guid, mesh);
          used_names.insert(c.name);
          std::vector<Eigen::Vector3d> v(mesh->mNumVertices);
          for (unsigned k = 0; k < mesh->mNumVertices; ++k) {
            const aiVector3D& p = mesh->mVertices[k];
            v[k] = (T * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>();
          }
          std::vector<Eigen::Vector3i> tris;
          tris.reserve(mesh->mNumFaces);
          for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices == 3) tris.emplace_back(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
          }
          const bool fresh = model.FindComponent(c.name) < 0;
          model.AddComponent(c.name, c.kind, v, tris);
          if (fresh && c.product) {
            Component& comp = model.components_.back();
            comp.global_id = c.product->global_id;
            comp.entity = c.product->entity;
            comp.predefined_type = c.product->predefined_type;
            comp.overall_width_m = c.product->overall_width_m;
          }
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T, name, guid);
      };
  visit(scene->mRootNode, to_z_up, "", "");
  model.Validate(path);
  if (ifc) model.AttachIfcStoreys(ifc->meta(), ifc->storey_node_z);
  else model.DeriveStoreys();
  return model;
}

void BuildingModel::AttachIfcStoreys(const ifc::Metadata& meta, const std::map<std::string, double>& node_z) {
  std::map<std::string, int> storey_of_guid;
  for (const ifc::Storey& s : meta.storeys) {
    auto z = node_z.find(s.global_id);
    storeys_.push_back(Storey{s.name.empty() ? s.global_id : s.name, s.global_id,
                              z == node_z.end() ? s.elevation_m : z->second});
  }
  std::stable_sort(storeys_.begin(), storeys_.end(),
                   [](const Storey& a, const Storey& b) { return a.elevation_m < b.elevation_m; });
  for (std::size_t i = 0; i < storeys_.size(); ++i) storey_of_guid[storeys_[i].global_id] = static_cast<int>(i);
  std::map<std::string, std::string> name_of_guid;
  for (const Component& c : components_) name_of_guid[c.global_id] = c.name;
  for (Component& c : components_) {
    const ifc::Product* p = meta.Find(c.global_id);
    if (!p) continue;
    auto s = storey_of_guid.find(p->storey_global_id);
    if (s != storey_of_guid.end()) c.storey = s->second;
    auto host = name_of_guid.find(p->host_global_id);
    if (!p->host_global_id.empty() && host != name_of_guid.end()) c.host_wall = host->second;
  }
  for (const ifc::Product& p : meta.products) {
    if (name_of_guid.count(p.global_id) || p.entity == "IfcOpeningElement" || p.entity == "IfcSpace") continue;
    bool has_parts = false;
    for (const ifc::Product& q : meta.products) has_parts = has_parts || (q.parent_global_id == p.global_id);
    if (!has_parts)
      warnings_.push_back(p.entity + " '" + p.name + "' (" + p.global_id + ") has no geometry assimp could read");
  }
  for (const Component& c : components_)
    if (!c.global_id.empty() && c.storey < 0)
      warnings_.push_back(Label(c) + " is in no storey (no IfcRelContainedInSpatialStructure names it)");
  AssignStoreysByHeight(/*only_unassigned=*/true);
}

// Meshes without storeys: one storey per level of floor tops (floor components'
// highest point, levels closer than kStoreyMergeM merged).
void BuildingModel::DeriveStoreys() {
  constexpr double kStoreyMergeM = 0.5;
  std::vector<double> tops;
  for (std::size_t c = 0; c < components_.size(); ++c)
    if (components_[c].kind == ComponentKind::kFloor) tops.push_back(ComponentBounds(static_cast<int>(c)).max().z());
  std::sort(tops.begin(), tops.end());
  storeys_.clear();
  for (double z : tops)
    if (storeys_.empty() || z - storeys_.back().elevation_m > kStoreyMergeM)
      storeys_.push_back(Storey{"level " + std::to_string(storeys_.size()), "", z});
  AssignStoreysByHeight(/*only_unassigned=*/false);
}

// A component is on the highest storey whose floor is at most kOnFloorM above
// its lowest point (walls and furniture stand on it, floors have their top there).
void BuildingModel::AssignStoreysByHeight(bool only_unassigned) {
  constexpr double kOnFloorM = 0.3;
  for (std::size_t c = 0; c < components_.size(); ++c) {
    Component& comp = components_[c];
    if (only_unassigned && comp.storey >= 0) continue;
    const Eigen::AlignedBox3d b = ComponentBounds(static_cast<int>(c));
    const double z = comp.kind == ComponentKind::kFloor ? b.max().z() : b.min().z();
    comp.storey = -1;
    for (std::size_t s = 0; s < storeys_.size(); ++s)
      if (storeys_[s].elevation_m <= z + kOnFloorM) comp.storey = static_cast<int>(s);
  }
}

int BuildingModel::StoreyIndex(const std::string& name) const {
  for (std::size_t i = 0; i < storeys_.size(); ++i)
    if (storeys_[i].name == name || (!storeys_[i].global_id.empty() && storeys_[i].global_id == name))
      return static_cast<int>(i);
  return -1;
}

std::vector<bool> BuildingModel::ComponentsInBand(double z_lo_m, double z_hi_m) const {
  std::vector<bool> keep(components_.size(), false);
  for (std::size_t c = 0; c < components_.size(); ++c) {
    const Eigen::AlignedBox3d b = ComponentBounds(static_cast<int>(c));
    keep[c] = b.max().z() >= z_lo_m && b.min().z() <= z_hi_m;
  }
  return keep;
}

void BuildingModel::AddComponent(const std::string& name, ComponentKind kind,
                                 const std::vector<Eigen::Vector3d>& vertices,
                                 const std::vector<Eigen::Vector3i>& triangles) {
  int ci = FindComponent(name);
  if (ci < 0) {
    ci = static_cast<int>(components_.size());
    Component c;
    c.name = name;
    c.kind = kind;
    components_.push_back(std::move(c));
  }
  const int base = static_cast<int>(vertices_.size());
  const int object = num_objects_++;
  vertices_.insert(vertices_.end(), vertices.begin(), vertices.end());
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= static_cast<int>(vertices.size()))
        throw std::runtime_error(source_ + ": component '" + name + "' has a triangle index " +
                                 std::to_string(t[k]) + " out of range (" + std::to_string(vertices.size()) +
                                 " vertices)");
    components_[ci].triangles.push_back(static_cast<int>(triangles_.size()));
    triangles_.push_back(t + Eigen::Vector3i::Constant(base));
    triangle_component_.push_back(ci);
    triangle_object_.push_back(object);
  }
}

int BuildingModel::FindComponent(const std::string& name) const {
  for (std::size_t i = 0; i < components_.size(); ++i)
    if (components_[i].name == name) return static_cast<int>(i);
  for (std::size_t i = 0; i < components_.size(); ++i)
    if (!components_[i].global_id.empty() && components_[i].global_id == name) return static_cast<int>(i);
  return -1;
}

int BuildingModel::ComponentIndex(const std::string& name) const {
  const int i = FindComponent(name);
  if (i >= 0) return i;
  std::ostringstream msg;
  msg << (source_.empty() ? "building model" : source_) << ": no component named '" << name << "'; components:";
  for (const auto& c : components_) msg << " " << c.name;
  throw std::out_of_range(msg.str());
}

Eigen::Vector3d BuildingModel::TriangleNormal(int t) const {
  const auto& tri = triangles_[t];
  const Eigen::Vector3d n = (vertices_[tri[1]] - vertices_[tri[0]]).cross(vertices_[tri[2]] - vertices_[tri[0]]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

double BuildingModel::TriangleArea(int t) const {
  const auto& tri = triangles_[t];
  return 0.5 * (vertices_[tri[1]] - vertices_[tri[0]]).cross(vertices_[tri[2]] - vertices_[tri[0]]).norm();
}

Eigen::AlignedBox3d BuildingModel::Bounds() const {
  Eigen::AlignedBox3d box;
  for (const auto& t : triangles_)
    for (int k = 0; k < 3; ++k) box.extend(vertices_[t[k]]);
  return box;
}

Eigen::AlignedBox3d BuildingModel::ComponentBounds(int c) const {
  Eigen::AlignedBox3d box;
  for (int t : components_.at(c).triangles)
    for (int k = 0; k < 3; ++k) box.extend(vertices_[triangles_[t][k]]);
  return box;
}

double BuildingModel::TotalArea() const {
  double a = 0.0;
  for (std::size_t t = 0; t < triangles_.size(); ++t) a += TriangleArea(static_cast<int>(t));
  return a;
}

Eigen::Vector3d BuildingModel::ComponentCentroid(int c) const {
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (int t : components_.at(c).triangles) {
    const auto& tri = triangles_[t];
    const double a = TriangleArea(t);
    acc += a * (vertices_[tri[0]] + vertices_[tri[1]] + vertices_[tri[2]]) / 3.0;
    area += a;
  }
  return area > 0 ? Eigen::Vector3d(acc / area) : acc;
}

void BuildingModel::TransformComponent(int c, const Eigen::Isometry3d& T) {
  std::map<int, int> remap;  // old vertex -> new private vertex
  for (int t : components_.at(c).triangles) {
    for (int k = 0; k < 3; ++k) {
      const int v = triangles_[t][k];
      auto it = remap.find(v);
      if (it == remap.end()) {
        vertices_.push_back(T * vertices_[v]);
        it = remap.emplace(v, static_cast<int>(vertices_.size()) - 1).first;
      }
      triangles_[t][k] = it->second;
    }
  }
}

std::vector<std::vector<int>> BuildingModel::ConnectedPieces(int c) const {
  const auto& tris = components_.at(c).triangles;
  // Union-find over triangles of one object that share a vertex index.
  std::vector<int> parent(tris.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); };
  std::map<std::pair<int, int>, int> owner;   // (object, vertex) -> first triangle
  for (std::size_t i = 0; i < tris.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const auto key = std::make_pair(triangle_object_[tris[i]], triangles_[tris[i]][k]);
      auto it = owner.find(key);
      if (it == owner.end()) owner.emplace(key, static_cast<int>(i));
      else parent[find(static_cast<int>(i))] = find(it->second);
    }
  }
  std::map<int, std::vector<int>> groups;
  for (std::size_t i = 0; i < tris.size(); ++i) groups[find(static_cast<int>(i))].push_back(tris[i]);
  std::vector<std::vector<int>> out;
  for (auto& g : groups) out.push_back(std::move(g.second));
  return out;
}

BuildingModel BuildingModel::Subset(const std::vector<bool>& keep) const {
  BuildingModel out;
  out.source_ = source_;
  for (std::size_t c = 0; c < components_.size(); ++c) {
    if (!keep.at(c)) continue;
    for (const auto& piece : ConnectedPieces(static_cast<int>(c))) {
      std::map<int, int> remap;
      std::vector<Eigen::Vector3d> v;
      std::vector<Eigen::Vector3i> f;
      for (int t : piece) {
        Eigen::Vector3i tri;
        for (int k = 0; k < 3; ++k) {
          auto it = remap.emplace(triangles_[t][k], static_cast<int>(v.size()));
          if (it.second) v.push_back(vertices_[triangles_[t][k]]);
          tri[k] = it.first->second;
        }
        f.push_back(tri);
      }
      out.AddComponent(components_[c].name, components_[c].kind, v, f);
    }
    const int oc = out.FindComponent(components_[c].name);
    if (oc < 0) continue;
    Component with_metadata = components_[c];   // GlobalId, storey, host...
    with_metadata.triangles = std::move(out.components_[oc].triangles);
    out.components_[oc] = std::move(with_metadata);
  }
  out.storeys_ = storeys_;
  out.warnings_ = warnings_;
  return out;
}

std::string BuildingModel::ComponentNameOf(const std::string& node_name) {
  const auto dot = node_name.rfind('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == node_name.size()) return node_name;
  for (std::size_t i = dot + 1; i < node_name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(node_name[i]))) return node_name;
  return node_name.substr(0, dot);
}

void BuildingModel::Validate(const std::string& what) const {
  if (triangles_.empty()) throw std::runtime_error(what + ": building model has no triangles");
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    if (!vertices_[i].allFinite()) {
      std::ostringstream m;
      m << what << ": vertex " << i << " is not finite (" << vertices_[i].transpose() << ")";
      throw std::runtime_error(m.str());
    }
  std::size_t degenerate = 0;
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for (int k = 0; k < 3; ++k)
      if (triangles_[t][k] < 0 || triangles_[t][k] >= static_cast<int>(vertices_.size()))
        throw std::runtime_error(what + ": triangle " + std::to_string(t) + " has vertex index " +
                                 std::to_string(triangles_[t][k]) + " out of range");
    if (TriangleArea(static_cast<int>(t)) < 1e-12) ++degenerate;
  }
  if (degenerate == triangles_.size())
    throw std::runtime_error(what + ": all " + std::to_string(degenerate) + " triangles are degenerate (zero area)");
  const Eigen::AlignedBox3d b = Bounds();
  if ((b.max() - b.min()).maxCoeff() > 10000.0)
    throw std::runtime_error(what + ": model spans more than 10 km; is it in millimetres instead of metres?");
}

}  // namespace waco::common
