#include "scene/ray_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace facerad {

namespace {

// Embree 3 passes our context through to filter functions: extend it with the faces to ignore.
// A packet query passes its rays instead (per_ray, indexed by each ray's id).
struct IgnoreContext {
  RTCIntersectContext base;
  uint32_t ignore_a;
  uint32_t ignore_b;
  const RayScene::OcclusionRay* per_ray = nullptr;
};

void ignore_filter(const RTCFilterFunctionNArguments* args) {
  const auto* ctx = reinterpret_cast<const IgnoreContext*>(args->context);
  RTCHitN* hits = args->hit;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    unsigned prim = RTCHitN_primID(hits, args->N, i);
    uint32_t a = ctx->ignore_a, b = ctx->ignore_b;
    if (ctx->per_ray) {
      const RayScene::OcclusionRay& ray = ctx->per_ray[RTCRayN_id(args->ray, args->N, i)];
      a = ray.ignore_a, b = ray.ignore_b;
    }
    if (prim == a || prim == b) args->valid[i] = 0;
  }
}

constexpr unsigned kPacket = 16;

void device_error(void*, RTCError code, const char* message) {
  throw std::runtime_error(std::string("Embree error ") + std::to_string(int(code)) + ": " + (message ? message : ""));
}

void fill_ray(RTCRay& ray, const Vec3f& o, const Vec3f& d, float t_near, float t_far) {
  ray.org_x = o.x(); ray.org_y = o.y(); ray.org_z = o.z();
  ray.dir_x = d.x(); ray.dir_y = d.y(); ray.dir_z = d.z();
  ray.tnear = t_near; ray.tfar = t_far;
  ray.time = 0.0f; ray.mask = 0xFFFFFFFFu; ray.id = 0; ray.flags = 0;
}

}  // namespace

RayScene::RayScene(const TriangleMesh& mesh) : mesh_(&mesh) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("cannot create the Embree device");
  rtcSetDeviceErrorFunction(device_, device_error, nullptr);
  scene_ = rtcNewScene(device_);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);

  const size_t nt = mesh.triangle_count();
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    std::memcpy(vertices + 3 * i, mesh.positions[i].data(), 3 * sizeof(float));
    bounds_.extend(mesh.positions[i]);
  }
  auto* index = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt));
  if (nt > 0) std::memcpy(index, mesh.indices.data(), 3 * nt * sizeof(uint32_t));
  rtcSetGeometryOccludedFilterFunction(geom, ignore_filter);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene_, geom, 0);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene_);

  // Float spacing at the scene's largest coordinate is ~6e-8 of it; 1e-5 of the scale (plus an
  // absolute floor from the largest coordinate) clears round-off without skipping thin features.
  if (!bounds_.empty()) {
    float scale = bounds_.diagonal();
    float magnitude = std::max(bounds_.lower.cwiseAbs().maxCoeff(), bounds_.upper.cwiseAbs().maxCoeff());
    epsilon_ = std::max(1e-5f * scale, 4e-7f * magnitude);
    if (!(epsilon_ > 0.0f) || !std::isfinite(epsilon_)) epsilon_ = 1e-4f;
  }
}

RayScene::~RayScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

RayHit RayScene::make_hit(float t, uint32_t triangle, float u, float v, const Vec3f& direction) const {
  RayHit hit;
  hit.t = t;
  hit.triangle = triangle;
  hit.u = u;
  hit.v = v;
  // Our own CCW normal rather than Embree's Ng, so "front" means exactly what the mesh says.
  hit.geometric_normal = mesh_->double_area_normal(triangle);
  hit.front_facing = hit.geometric_normal.dot(direction) < 0.0f;
  return hit;
}

bool RayScene::intersect(const Vec3f& origin, const Vec3f& direction, float t_near, float t_far,
                         RayHit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  fill_ray(rh.ray, origin, direction, t_near, t_far);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene_, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit = make_hit(rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v, direction);
  return true;
}

bool RayScene::occluded(const Vec3f& origin, const Vec3f& direction, float t_near, float t_far,
                        uint32_t ignore_a, uint32_t ignore_b) const {
  IgnoreContext context;
  rtcInitIntersectContext(&context.base);
  context.ignore_a = ignore_a;
  context.ignore_b = ignore_b;
  RTCRay ray;
  fill_ray(ray, origin, direction, t_near, t_far);
  rtcOccluded1(scene_, &context.base, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar = -inf on a hit
}

void RayScene::intersect_packet(const Vec3f& origin, std::span<const Vec3f> directions, float t_near, float t_far,
                                std::span<RayHit> hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const size_t n = std::min(directions.size(), hits.size());
  for (size_t first = 0; first < n; first += kPacket) {
    const unsigned count = unsigned(std::min<size_t>(kPacket, n - first));
    alignas(64) int valid[kPacket];
    RTCRayHit16 rh;
    for (unsigned i = 0; i < kPacket; ++i) {
      // Unused lanes repeat the first ray (finite data) and are masked off.
      const Vec3f& d = directions[first + (i < count ? i : 0)];
      valid[i] = i < count ? -1 : 0;
      rh.ray.org_x[i] = origin.x(), rh.ray.org_y[i] = origin.y(), rh.ray.org_z[i] = origin.z();
      rh.ray.dir_x[i] = d.x(), rh.ray.dir_y[i] = d.y(), rh.ray.dir_z[i] = d.z();
      rh.ray.tnear[i] = t_near, rh.ray.tfar[i] = t_far;
      rh.ray.time[i] = 0.0f, rh.ray.mask[i] = 0xFFFFFFFFu, rh.ray.id[i] = i, rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID, rh.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, scene_, &context, &rh);
    for (unsigned i = 0; i < count; ++i) {
      hits[first + i] = rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID
                            ? RayHit{}
                            : make_hit(rh.ray.tfar[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], directions[first + i]);
    }
  }
}

void RayScene::occluded_packet(std::span<const OcclusionRay> rays, std::span<uint8_t> occluded) const {
  const size_t n = std::min(rays.size(), occluded.size());
  for (size_t first = 0; first < n; first += kPacket) {
    const unsigned count = unsigned(std::min<size_t>(kPacket, n - first));
    IgnoreContext context;
    rtcInitIntersectContext(&context.base);
    context.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    context.ignore_a = context.ignore_b = kInvalidIndex;
    context.per_ray = rays.data() + first;
    alignas(64) int valid[kPacket];
    RTCRay16 ray;
    for (unsigned i = 0; i < kPacket; ++i) {
      const OcclusionRay& r = rays[first + (i < count ? i : 0)];
      valid[i] = i < count ? -1 : 0;
      ray.org_x[i] = r.origin.x(), ray.org_y[i] = r.origin.y(), ray.org_z[i] = r.origin.z();
      ray.dir_x[i] = r.direction.x(), ray.dir_y[i] = r.direction.y(), ray.dir_z[i] = r.direction.z();
      ray.tnear[i] = r.t_near, ray.tfar[i] = r.t_far;
      ray.time[i] = 0.0f, ray.mask[i] = 0xFFFFFFFFu, ray.id[i] = i < count ? i : 0, ray.flags[i] = 0;
    }
    rtcOccluded16(valid, scene_, &context.base, &ray);
    for (unsigned i = 0; i < count; ++i) occluded[first + i] = ray.tfar[i] < 0.0f ? 1 : 0;  // -inf on a hit
  }
}

}  // namespace facerad
