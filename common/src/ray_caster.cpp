#include "waco/common/ray_caster.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "waco/common/building_model.hpp"

namespace waco::common {

namespace {

// One process-wide device. Single-threaded BVH builds keep runs reproducible and
// leave the second core to the rest of the lockstep loop.
RTCDevice SharedDevice() {
  static RTCDevice device = [] {
    RTCDevice d = rtcNewDevice("threads=1");
    if (!d) throw std::runtime_error("Embree: rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
    return d;
  }();
  return device;
}

}  // namespace

struct RayCaster::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
  }
};

RayCaster::RayCaster(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& triangles)
    : impl_(std::make_unique<Impl>()), vertices_(vertices), triangles_(triangles) {
  Build();
}

RayCaster::RayCaster(const BuildingModel& model)
    : RayCaster(model.vertices(), model.triangles()) {}

RayCaster::~RayCaster() = default;

void RayCaster::Build() {
  if (triangles_.empty()) throw std::invalid_argument("RayCaster: empty mesh");
  RTCDevice dev = SharedDevice();
  impl_->scene = rtcNewScene(dev);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices_.size()));
  for (std::size_t i = 0; i < vertices_.size(); ++i)
    for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(vertices_[i][k]);
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), triangles_.size()));
  normals_.resize(triangles_.size());
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    for (int k = 0; k < 3; ++k) idx[3 * t + k] = static_cast<unsigned>(triangles_[t][k]);
    const auto& tri = triangles_[t];
    Eigen::Vector3d n = (vertices_[tri[1]] - vertices_[tri[0]]).cross(vertices_[tri[2]] - vertices_[tri[0]]);
    normals_[t] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl_->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl_->scene);
  const RTCError err = rtcGetDeviceError(dev);
  if (err != RTC_ERROR_NONE) throw std::runtime_error("Embree: scene build failed (error " + std::to_string(err) + ")");
}

RayHit RayCaster::Refine(const Eigen::Vector3d& o, const Eigen::Vector3d& d, unsigned prim) const {
  RayHit h;
  h.triangle = static_cast<int>(prim);
  h.normal = normals_[prim];
  const double denom = h.normal.dot(d);
  const Eigen::Vector3d& v0 = vertices_[triangles_[prim][0]];
  // Plane intersection in double; Embree's float t is the fallback at grazing angles.
  h.range_m = std::abs(denom) > 1e-12 ? h.normal.dot(v0 - o) / denom : std::numeric_limits<double>::quiet_NaN();
  return h;
}

std::optional<RayHit> RayCaster::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                                      double t_max) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(o.x());
  rh.ray.org_y = static_cast<float>(o.y());
  rh.ray.org_z = static_cast<float>(o.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = std::isfinite(t_max) ? static_cast<float>(t_max) : std::numeric_limits<float>::infinity();
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.f;
  rh.ray.id = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  RayHit h = Refine(o, d, rh.hit.primID);
  if (!std::isfinite(h.range_m)) h.range_m = rh.ray.tfar;
  return h;
}

namespace {
void IntersectPacket(RTCScene scene, const std::array<Eigen::Vector3d, 16>& origins,
                     const std::array<Eigen::Vector3d, 16>& dirs, int count, double t_min, double t_max,
                     RTCRayHit16& rh) {
  alignas(64) int valid[16];
  const float tfar = std::isfinite(t_max) ? static_cast<float>(t_max) : std::numeric_limits<float>::infinity();
  for (int i = 0; i < 16; ++i) {
    const bool use = i < count;
    valid[i] = use ? -1 : 0;
    const Eigen::Vector3d& o = origins[use ? i : 0];
    const Eigen::Vector3d& d = dirs[use ? i : 0];
    rh.ray.org_x[i] = static_cast<float>(o.x());
    rh.ray.org_y[i] = static_cast<float>(o.y());
    rh.ray.org_z[i] = static_cast<float>(o.z());
    rh.ray.dir_x[i] = static_cast<float>(d.x());
    rh.ray.dir_y[i] = static_cast<float>(d.y());
    rh.ray.dir_z[i] = static_cast<float>(d.z());
    rh.ray.tnear[i] = static_cast<float>(t_min);
    rh.ray.tfar[i] = tfar;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.flags[i] = 0;
    rh.ray.time[i] = 0.f;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect16(valid, scene, &ctx, &rh);
}
}  // namespace

void RayCaster::Cast16(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& dirs,
                       int count, double t_min, double t_max, std::array<RayHit, 16>& hits) const {
  alignas(64) RTCRayHit16 rh;
  IntersectPacket(impl_->scene, origins, dirs, count, t_min, t_max, rh);
  for (int i = 0; i < 16; ++i) {
    if (i >= count || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      hits[i] = RayHit{};
      continue;
    }
    hits[i] = Refine(origins[i], dirs[i], rh.hit.primID[i]);
    if (!std::isfinite(hits[i].range_m)) hits[i].range_m = rh.ray.tfar[i];
  }
}

void RayCaster::Cast16Fast(const std::array<Eigen::Vector3d, 16>& origins, const std::array<Eigen::Vector3d, 16>& dirs,
                           int count, double t_min, double t_max, std::array<float, 16>& range_m,
                           std::array<int, 16>& triangle) const {
  alignas(64) RTCRayHit16 rh;
  IntersectPacket(impl_->scene, origins, dirs, count, t_min, t_max, rh);
  for (int i = 0; i < 16; ++i) {
    const bool hit = i < count && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    triangle[i] = hit ? static_cast<int>(rh.hit.primID[i]) : -1;
    range_m[i] = rh.ray.tfar[i];
  }
}

}  // namespace waco::common
