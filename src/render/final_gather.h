// Final gather of a face cluster radiosity solution (Willmott, Heckbert & Garland 1999, §5;
// Lischinski et al. 1993): at each pixel's primary hit x on leaf element f, every link arriving at
// f or at an ancestor of f is re-evaluated at the point x with f's normal and its own visibility
// rays from x to points on the link's source, then the emission is added:
//   L(x) = (Eᵉ(x) + ρ(x)·E(x)) / π,   E(x) = Σ_links transfer(source → x) · V(x, source).
// The links stored at ancestors are exactly the light that reaches x's part of the hierarchy, so
// shadow edges come from the per-pixel rays, not from the element boundaries, and light cannot
// leak across an element that straddles a wall: each ray from x sees the wall.
//
//  kPolygon links (planar source, uniform radiosity B_s = max(0, n_s·P⃗_s)/A_s): B_s · F(x) with
//    F(x) the exact point-to-polygon form factor (form_factor.h) of the source clipped to x's
//    front half-space.
//  kPoint links (cluster source, far field): intensity max(0, P⃗_s·d̂)/π toward d̂ (source centroid
//    → x), received as max(0, P⃗_s·d̂)·max(0, −d̂·n)/(π r² + A_s), the solver's bounded point law.
#pragma once
#include <cstddef>
#include <span>
#include <vector>

#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/visibility.h"
#include "render/image.h"
#include "scene/camera.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"
#include "scene/two_sided.h"

namespace facerad {

struct GatherOptions {
  int rays_per_link = 1;     // visibility rays from x to each link's source, per pixel sample
  int pixel_samples = 1;     // stratified sub-pixel samples (box filter)
  uint64_t seed = 0;
  // Links whose solver visibility is exactly 1 skip the per-pixel rays (their source is wholly
  // visible from the whole receiver element as far as the solver's rays could tell). Off by
  // default: exact per-pixel shadows for every link.
  bool trust_unoccluded_links = false;
  int tile_size = 16;
  // Two-sided faces split by split_two_sided (scene/two_sided.h): per triangle its twin, or empty.
  std::span<const uint32_t> twin;
};

struct GatherStats {
  size_t primary_rays = 0;
  size_t visibility_rays = 0;
  double setup_seconds = 0;   // link lists, leaf lookup
  double render_seconds = 0;  // the pixel loop
};

// Everything the per-pixel gather reads, precomputed once from an FcrResult: links grouped by
// receiver (CSR), each mesh triangle's deepest materialised element, and per-element source
// radiosity for planar sources.
struct GatherContext {
  const Scene* scene = nullptr;
  const FcrResult* result = nullptr;
  std::vector<uint32_t> link_begin;        // per element + 1: links of receiver e are [begin[e], begin[e+1])
  std::vector<uint32_t> link_order;        // indices into result->links, grouped by receiver
  std::vector<uint32_t> triangle_element;  // per mesh triangle: its deepest materialised element
  std::vector<Rgb> planar_radiosity;       // per element (planar only): max(0, n·P⃗)/A per channel

  // The leaf element holding point p on mesh triangle t (descends into sub-triangles).
  uint32_t leaf_at(uint32_t t, const Vec3f& p) const;
  // Links arriving at element e and all its ancestors.
  size_t gathered_link_count(uint32_t leaf) const;
};

GatherContext make_gather_context(const Scene& scene, const FcrResult& result);

// Irradiance E(x) (W/m² per channel) at point x on mesh triangle t (front side, unit normal n) in
// leaf element `leaf`, from every link at the leaf and its ancestors. Counts visibility rays.
Rgb gather_irradiance(const GatherContext& context, const RayScene& rays, uint32_t t, uint32_t leaf, const Vec3f& x,
                      const Vec3f& n, const GatherOptions& options, Pcg32& rng, size_t& visibility_rays);

// Outgoing radiance (W·sr⁻¹·m⁻²) of the front of triangle t at x: (Eᵉ + ρ·E(x))/π.
Rgb gather_radiance(const GatherContext& context, const RayScene& rays, uint32_t t, const Vec3f& x,
                    const GatherOptions& options, Pcg32& rng, size_t& visibility_rays);

// The gathered image: box-filtered pixels of options.pixel_samples stratified camera rays,
// parallel over tiles; deterministic for a seed.
Image render_gather(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                    const GatherOptions& options, GatherStats* stats = nullptr);

}  // namespace facerad
