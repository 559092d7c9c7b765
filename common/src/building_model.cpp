#include "waco/common/building_model.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <filesystem>
#include <numeric>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace waco::common {

const char* ToString(ComponentKind kind) {
  switch (kind) {
    case ComponentKind::kFloor: return "floor";
    case ComponentKind::kWall: return "wall";
    case ComponentKind::kColumn: return "column";
    case ComponentKind::kOpening: return "opening";
    case ComponentKind::kCeiling: return "ceiling";
    case ComponentKind::kOther: return "other";
  }
  return "other";
}

ComponentKind GuessComponentKind(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  auto has = [&](const char* s) { return n.find(s) != std::string::npos; };
  auto starts = [&](const char* s) { return n.rfind(s, 0) == 0; };
  if (starts("floor") || starts("slab") || has("ifcslab")) return ComponentKind::kFloor;
  if (starts("ceiling") || starts("roof") || has("ifcroof")) return ComponentKind::kCeiling;
  if (starts("window") || starts("door") || starts("opening") || starts("glass") || has("ifcwindow") ||
      has("ifcdoor"))
    return ComponentKind::kOpening;
  if (starts("column") || has("ifccolumn")) return ComponentKind::kColumn;
  if (starts("wall") || has("ifcwall")) return ComponentKind::kWall;
  return ComponentKind::kOther;
}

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

BuildingModel BuildingModel::Load(const std::string& path, UpAxis up) {
  Assimp::Importer importer;
  // Keep one node per object; triangulate polygons; join identical vertices so
  // connectivity (convex pieces for collision) is recoverable.
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene || !scene->mRootNode)
    throw std::runtime_error(path + ": cannot read building model: " + importer.GetErrorString());

  BuildingModel model;
  model.source_ = path;
  std::map<std::string, int> by_name;
  std::map<std::string, std::string> ifc_guid_of_name;   // IFC: element name -> its GlobalId
  const std::string stem = std::filesystem::path(path).stem().string();
  if (up == UpAxis::kAuto) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    up = (ext == ".ifc" || ext == ".gltf" || ext == ".glb") ? UpAxis::kY : UpAxis::kZ;
  }
  Eigen::Matrix4d to_z_up = Eigen::Matrix4d::Identity();
  if (up == UpAxis::kY) to_z_up.block<3, 3>(0, 0) << 1, 0, 0, 0, 0, -1, 0, 1, 0;   // (x, y, z) -> (x, -z, y)
  std::function<void(const aiNode*, const Eigen::Matrix4d&, const std::string&)> visit =
      [&](const aiNode* node, const Eigen::Matrix4d& parent, const std::string& inherited) {
        const Eigen::Matrix4d T = parent * ToEigen(node->mTransformation);
        std::string name = node->mName.length ? node->mName.C_Str() : inherited;
        for (unsigned mi = 0; mi < node->mNumMeshes; ++mi) {
          const aiMesh* mesh = scene->mMeshes[node->mMeshes[mi]];
          if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
          std::string cname = ComponentNameOf(name);
          ComponentKind kind = GuessComponentKind(cname);
          if (auto ifc = ParseIfcNodeName(name)) {
            // IFC elements: named after the element, typed after its entity; two
            // elements with one name stay apart by their GlobalId.
            cname = ifc->name.empty() ? ifc->guid : ifc->name;
            auto it = ifc_guid_of_name.emplace(cname, ifc->guid).first;
            if (it->second != ifc->guid) cname += "#" + ifc->guid;
            kind = GuessComponentKind(ifc->type);
          }
          if (cname.empty() || cname == "defaultobject" || cname == "RootNode" || cname[0] == '<')
            cname = ComponentNameOf(mesh->mName.C_Str());
          if (cname.empty()) cname = by_name.empty() ? stem : stem + "_" + std::to_string(by_name.size());
          by_name.emplace(cname, 0);
          std::vector<Eigen::Vector3d> v(mesh->mNumVertices);
          for (unsigned k = 0; k < mesh->mNumVertices; ++k) {
            const aiVector3D& p = mesh->mVertices[k];
            Eigen::Vector4d h = T * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
            v[k] = h.head<3>();
          }
          std::vector<Eigen::Vector3i> tris;
          tris.reserve(mesh->mNumFaces);
          for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;
            tris.emplace_back(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
          }
          if (kind == ComponentKind::kOther) kind = GuessComponentKind(cname);
          model.AddComponent(cname, kind, v, tris);
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T, name);
      };
  visit(scene->mRootNode, to_z_up, "");
  model.Validate(path);
  return model;
}

void BuildingModel::AddComponent(const std::string& name, ComponentKind kind,
                                 const std::vector<Eigen::Vector3d>& vertices,
                                 const std::vector<Eigen::Vector3i>& triangles) {
  int ci = FindComponent(name);
  if (ci < 0) {
    ci = static_cast<int>(components_.size());
    components_.push_back(Component{name, kind, {}});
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
  }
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
