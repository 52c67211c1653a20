// Two-sided surfaces as pairs of one-sided ones, for methods that only know one-sided faces
// (face cluster radiosity). A two-sided triangle reflects and emits on both sides; here it becomes
// itself (front) plus a twin: the same corners in reversed winding, so the twin's front is the
// original's back. The twin lies in the original's plane (to 4e-5 of the scene, see below) on its
// OWN duplicated vertices: the twins of one object form a separate sheet (a connected component of their own,
// mirroring the original's topology), so clustering never sees a non-manifold edge and smoothing
// never averages the two sides. Both triangles are one-sided with the same reflectance and
// emission, which is exactly what a two-sided Lambertian face is: two independent faces sharing a
// plane, each lit only from its own half-space.
//
// Why the twin sits a hair BEHIND its original instead of exactly in its plane: every visibility
// ray in facerad starts lifted RayScene::epsilon() off its face toward the half-space it travels
// into (radiosity/visibility.h). A ray toward a point behind the face (e.g. a sample of a cluster
// that straddles the face's plane) is lifted to the back side, and with a coplanar twin that
// start lies beyond the twin: the ray tunnels through the two-sided sheet and light leaks to the
// other side (measured: +62% on the dark side of a lit two-sided panel). With the twin offset by
// two_sided_offset() = 4ε behind, such a ray starts between the two and hits the twin, as it
// should; a ray leaving a face toward its own side still never meets the twin behind it, nor does
// a ray ending ε before a receiver (tests/app/test_two_sided.cpp checks both with Embree). The gap
// (4e-5 of the scene's diagonal) is far below anything a light or a pixel can resolve.
//
// Layout of the doubled mesh: the user's triangles keep their indices [0, n), the twins follow in
// the order of their originals; twin objects are appended as "<object> (back)". Solutions on the
// doubled scene fold back to the user's scene with fold_two_sided().
#pragma once
#include <span>
#include <vector>

#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

struct TwoSidedSplit {
  Scene scene;                  // the doubled scene: every material one-sided
  std::vector<uint32_t> twin;   // per doubled triangle: its coincident opposite triangle, or kInvalidIndex
  std::vector<uint32_t> original;  // per doubled triangle: the user's triangle it stands for
  size_t user_triangle_count = 0;
};

// Does any triangle of the scene have a two-sided material?
bool has_two_sided_triangles(const Scene& scene);
size_t two_sided_triangle_count(const Scene& scene);

// The doubled scene (see the file comment). A scene without two-sided triangles comes back
// unchanged (twin all kInvalidIndex).
// `offset` < 0: two_sided_offset(scene); 0: exactly coplanar twins.
TwoSidedSplit split_two_sided(const Scene& scene, float offset = -1.0f);
// The gap between a face and its twin: 4× the ray offset ε of RayScene.
float two_sided_offset(const Scene& scene);

// Per-triangle values of the doubled scene (e.g. radiosity B) back onto the user's triangles:
// front[f] = doubled[f], back[f] = doubled[twin[f]] for a two-sided f, zero otherwise.
void fold_two_sided(const TwoSidedSplit& split, std::span<const Rgb> doubled, std::vector<Rgb>& front,
                    std::vector<Rgb>& back);

// The side of a coincident pair a viewer sees: a ray that arrives at the BACK of a triangle with
// a twin is looking at the twin's front. Embree reports either triangle of the pair (same plane,
// same t), so every display calls this on its primary hit. The twin's corners are (c0, c2, c1),
// so the barycentrics of corners 1 and 2 swap. No-op for an empty map (no two-sided faces).
inline void face_the_viewer(std::span<const uint32_t> twin, RayHit& hit) {
  if (hit.front_facing || hit.triangle >= twin.size()) return;
  const uint32_t other = twin[hit.triangle];
  if (other == kInvalidIndex) return;
  hit.triangle = other;
  hit.front_facing = true;
  hit.geometric_normal = -hit.geometric_normal;
  const float u = hit.u;
  hit.u = hit.v;
  hit.v = u;
}

}  // namespace facerad
