// Embree acceleration structure over a TriangleMesh: the one ray-casting service for the
// radiosity visibility, the path tracer and every display mode. Primitive id = triangle index.
#pragma once
#include <embree3/rtcore.h>

#include <span>

#include "scene/triangle_mesh.h"

namespace facerad {

struct RayHit {
  float t = 0.0f;
  uint32_t triangle = kInvalidIndex;
  float u = 0.0f, v = 0.0f;  // barycentrics of corners 1 and 2
  Vec3f geometric_normal = Vec3f::Zero();  // unnormalised, front side (CCW) as in the mesh
  bool front_facing = false;               // ray arrived on the front side
};

class RayScene {
 public:
  // The mesh must outlive the RayScene (normals are read from it).
  explicit RayScene(const TriangleMesh& mesh);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // Closest hit in (t_near, t_far). Direction need not be normalised (t is in its units).
  bool intersect(const Vec3f& origin, const Vec3f& direction, float t_near, float t_far, RayHit& hit) const;
  // Is anything hit in (t_near, t_far)? ignore_a / ignore_b are triangles that never occlude
  // (the source and receiver faces of a visibility ray); pass kInvalidIndex for none.
  bool occluded(const Vec3f& origin, const Vec3f& direction, float t_near, float t_far,
                uint32_t ignore_a = kInvalidIndex, uint32_t ignore_b = kInvalidIndex) const;

  // Packets: the same queries for many rays, traced 16 at a time by Embree's packet kernels
  // (rtcIntersect16 / rtcOccluded16, coherent-ray context), for rays that travel together: a
  // pixel tile's camera rays, the visibility rays of one link over a tile's pixels. Results are
  // those of the single-ray calls.
  struct OcclusionRay {
    Vec3f origin = Vec3f::Zero(), direction = Vec3f::Zero();
    float t_near = 0.0f, t_far = 0.0f;
    uint32_t ignore_a = kInvalidIndex, ignore_b = kInvalidIndex;  // as occluded()
  };
  // hits[i] for origin + t·directions[i]; a miss leaves hits[i].triangle = kInvalidIndex.
  void intersect_packet(const Vec3f& origin, std::span<const Vec3f> directions, float t_near, float t_far,
                        std::span<RayHit> hits) const;
  // occluded[i] = 1 when something blocks rays[i], else 0.
  void occluded_packet(std::span<const OcclusionRay> rays, std::span<uint8_t> occluded) const;

  // A distance that is small against the scene but large against float round-off at its scale,
  // for offsetting ray origins off surfaces.
  float epsilon() const { return epsilon_; }
  const Aabb& bounds() const { return bounds_; }
  RTCScene handle() const { return scene_; }

 private:
  // The RayHit of an Embree hit on primitive `triangle` of a ray along `direction`.
  RayHit make_hit(float t, uint32_t triangle, float u, float v, const Vec3f& direction) const;

  const TriangleMesh* mesh_ = nullptr;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  Aabb bounds_;
  float epsilon_ = 1e-4f;
};

}  // namespace facerad
