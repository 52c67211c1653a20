// Final gather of a face cluster radiosity solution (Willmott, Heckbert & Garland 1999, §5;
// Lischinski et al. 1993): at each pixel's primary hit x on leaf element f, every link arriving at
// f or at an ancestor of f is re-evaluated at the point x with f's normal and its own visibility
// rays from x to points on the link's source, then the emission is added:
//   L(x) = (Eᵉ(x) + ρ(x)·E(x)) / π,   E(x) = Σ_links transfer(source → x) · V(x, source).
// The links stored at ancestors are exactly the light that reaches x's part of the hierarchy, so
// shadow edges come from the per-pixel rays, not from the element boundaries, and light cannot
// leak across an element that straddles a wall: each ray from x sees the wall.
// Links that carry less than GatherOptions::traced_share of their receiver's irradiance are not
// re-evaluated but folded into one vector irradiance per element (see GatherContext), and each
// folded link is traced anyway with a probability proportional to its strength (Russian
// roulette with the solver's value as control variate: unbiased). The cost per pixel is then
// the few strong links plus a few roulette ones, not the ~170 links of the whole chain.
//
//  kPolygon links (planar source, uniform radiosity B_s = max(0, n_s·P⃗_s)/A_s): B_s · F(x) with
//    F(x) the exact point-to-polygon form factor (form_factor.h) of the source clipped to x's
//    front half-space.
//  kPoint links (cluster source, far field): π × intensity I(d̂) = cluster_intensity_pi(P⃗_s, d̂, R_s)
//    = max(0, P⃗_s·d̂) + R_s toward d̂ (source centroid → x, vector_transfer.h; R_s the source's
//    isotropic remainder FcrResult::source_remainder, as the solver radiates it), received as
//    I·max(0, −d̂·n)/(π r² + A_s), the solver's bounded point law.
//  near-field kPoint links (Link::near_field: the solver took their direction ω̄ and gain from
//    their own visibility pairs, vector_transfer.h, PointLinkPairs): the solver's transfer,
//    I(ω̄)·max(0, −ω̄·n)·gain/V, unoccluded (gain/V: the pairs' gain holds their visibility V),
//    then x's own rays. The centroid point law is what the pairs replace in the solver, since it
//    misjudges clusters whose distance is comparable to their size, and it did so here too: the
//    MGF corridor's pillar (rood) −10.0% through the gather, −1.6% flat, against the path tracer;
//    the point law gave its pixels 54% of the near cluster links' light (lamps and walls beside
//    it). GatherOptions::near_field_links = false keeps the point law (A/B).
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
  // A link is re-evaluated per pixel (transfer at x, own visibility rays) when it carries at
  // least this fraction of its receiver's irradiance in the solution; the weaker links are
  // folded into one vector irradiance per element (the solver's transfer and visibility, dotted
  // with the pixel's normal: no rays). 0 re-evaluates every link. See make_gather_context.
  float traced_share = 0.05f;
  // Re-evaluate the solver's near-field point links (Link::near_field) with their own transfer
  // instead of the centroid point law (see the header). false: the point law for every cluster
  // source, as before (A/B).
  bool near_field_links = true;
  // Russian roulette on the folded links (unbiased): a folded link of strength share σ is also
  // traced with probability σ / roulette_share, and then adds (traced − solver)/probability. The
  // folded light then converges to the per-pixel one with pixel samples, at ~(folded share /
  // roulette_share) extra rays per sample. 0: no roulette (folded links keep the solver's value).
  // The defaults (0.05, 0.2) were measured on the Cornell box (tests/render/test_gather.cpp,
  // bench_gather, 16 pixel samples × 4 rays, away from the emitter): 18.7 visibility rays per
  // pixel instead of 172 for the exact gather, relative RMSE against the path tracer 3.8%
  // instead of 3.35%; (0.02, 0.1): 35 rays, 3.6%; folding without roulette at 0.02: 25 rays, 4.9%.
  float roulette_share = 0.2f;
  int tile_size = 16;
  // Near-contact rims (render_gather): a pixel whose footprint holds the edge of a planar source
  // lying parallel to it, a gap g ≪ the footprint w away (a lamp hung 1 mm under a ceiling, its up
  // side lighting a band ~g wide around its outline), is sampled again with ~rim_hits · w / g
  // stratified samples (at most rim_max_samples) instead of pixel_samples, so that about
  // rim_hits of them land in the band. 0: off.
  // The cost is these samples (each a full gather), not the check on every sample (+1.6%).
  // Hospital 320 × 240 at ε 1e-3, 253 rim pixels, CPU-s: 8.60 off, 11.59 at a cap of 1024, 9.27
  // at 256. Most of its rim pixels ask for w/g > 64 (oblique footprints, thin gaps), so the cap,
  // not rim_hits, sets their count; 256 moved MgfCompare's hospital and office ceilings by at
  // most 0.2 points (two seeds), 128 by up to 2.5. rim_hits 16 keeps GatherNearContactRim's worst
  // rim pixel at 4-8% (8: 11-19%, 4: 15-33%; bound 15%); its pixels ask for ~210, under the cap.
  int rim_max_samples = 256;
  float rim_hits = 16.0f;
  // Trace a tile's camera rays, and its visibility rays sorted by link, as 16-ray packets
  // (RayScene::intersect_packet / occluded_packet) instead of one by one. Same image either way
  // up to float summation order. Off by default: measured slower (bench_gather --compare, CPU
  // seconds, median of 3 interleaved runs under load): Cornell 512² 1.61 s against 1.48 s single;
  // museum 1M at 1920×1080 20.1 s against 17.3 s; Embree's stream API (rtcOccluded1M, coherent
  // flag) 5.57 s against 5.25 s at 960×540. A tile's rays to one link's source start all over
  // the tile and end anywhere on the source: not coherent enough to pay for the queue and sort.
  bool packet_rays = false;
  // Build GatherContext::source_faces (what gather_irradiance samples cluster sources from). The
  // flat display and the AOVs, which only look up leaves, turn it off.
  bool source_tables = true;
  // Two-sided faces split by split_two_sided (scene/two_sided.h): per triangle its twin, or empty.
  std::span<const uint32_t> twin;
};

struct GatherStats {
  size_t primary_rays = 0;
  size_t rim_pixels = 0;  // pixels sampled again for a near-contact rim (GatherOptions::rim_max_samples)
  size_t visibility_rays = 0;
  double setup_seconds = 0;   // link lists, leaf lookup
  double render_seconds = 0;  // the pixel loop
  size_t traced_links = 0, folded_links = 0;  // the split of the solution's links
};

// Everything the per-pixel gather reads, precomputed once from an FcrResult: the re-evaluated
// ("traced") links grouped by receiver (CSR), the folded vector irradiance of all other links,
// each mesh triangle's deepest materialised element, and per-element source radiosity for planar
// sources.
//
// Why folding is accurate: a link's light is the solver's vector transfer (link.h) times its
// visibility V; a folded link keeps exactly that, so its pixels get what the flat solution gives
// them. Only where a link is strong can its variation inside the element (a shadow edge, a
// gradient of direct light) show; those links are traced. The split is by the link's share of
// its receiver's total irradiance Ẽ in the solution.
// One face of the hierarchy order (ElementHierarchy::face_order position i), with everything a
// visibility ray toward it reads: a point on a cluster source is drawn by searching the
// inclusive area prefix and then reading the same record. One cache line per face instead of
// the five scattered arrays (prefix, face_order, face_normal, indices, positions) whose misses
// were half of the 1M-triangle gather's own time.
struct alignas(64) SourceFace {
  double area_prefix_end = 0;  // ElementHierarchy::face_area_prefix[i + 1]
  Vec3f p0 = Vec3f::Zero(), p1 = Vec3f::Zero(), p2 = Vec3f::Zero();
  Vec3f normal = Vec3f::Zero();  // unit front normal
  uint32_t triangle = kInvalidIndex;
};

struct GatherContext {
  const Scene* scene = nullptr;
  const FcrResult* result = nullptr;
  // Per element + 1: the links of receiver e are link_order[link_begin[e] .. link_begin[e+1]),
  // first the traced ones, then from roulette_begin[e] on the folded roulette candidates.
  std::vector<uint32_t> link_begin;
  std::vector<uint32_t> roulette_begin;    // per element
  std::vector<uint32_t> link_order;        // indices into result->links, grouped by receiver
  std::vector<float> trace_probability;    // per entry of link_order: 1 traced, < 1 roulette (folded)
  // Per roulette entry: the cumulative hazard Σ −ln(1 − p) of its element's candidates up to and
  // including it, so a pixel draws WHICH candidates it traces by inversion (an exponential
  // variate per pick) instead of one random number per candidate: the same independent choices
  // (each with its own p), at O(picks · log n) instead of O(n) per element.
  std::vector<double> roulette_hazard;
  std::vector<uint32_t> triangle_element;  // per mesh triangle: its deepest materialised element
  std::vector<Rgb> planar_radiosity;       // per element (planar only): max(0, n·P⃗)/A per channel
  // Per element: the luminance it radiates per unit area (planar: that of planar_radiosity; a
  // cluster or volume node: (|P⃗| + 4·remainder)/A, its total power over its area), the weights by
  // which a source's visibility points are drawn through its materialised children, as the solver
  // draws them (sample_element_by_power).
  std::vector<float> source_luminance;
  // Per element: Σ of the folded links' vector irradiance at the element and all its ancestors
  // (the solver's push), over the links that face every face below their receiver (n·Ẽ ≥ 0 on
  // each), so a pixel reads one vector per channel: n·folded[leaf].
  std::vector<ChannelVectors> folded_irradiance;
  // Per mesh triangle t: Σ max(0, n_t·Ẽ_link) over the other folded links (at t's element and its
  // ancestors), clamped one by one (make_gather_context says why). E_folded = folded_at(t, leaf, n).
  std::vector<Rgb> nonfront_folded;
  std::vector<uint32_t> receiver_link_count;  // per element: all its links (traced + folded)
  std::vector<SourceFace> source_faces;       // per face_order position (GatherOptions::source_tables)
  size_t traced_links = 0, folded_links = 0;

  // The leaf element holding point p on mesh triangle t (descends into sub-triangles).
  uint32_t leaf_at(uint32_t t, const Vec3f& p) const;
  // The folded links' irradiance at a point of triangle t (normal n) in leaf: n·folded[leaf] +
  // nonfront_folded[t].
  Rgb folded_at(uint32_t t, uint32_t leaf, const Vec3f& n) const;
  // Links (traced and folded) arriving at element e and all its ancestors.
  size_t gathered_link_count(uint32_t leaf) const;
};

// Per mesh triangle: its deepest materialised element that is not a sub-triangle: its kTriangle
// element (whose sub-triangles, if any, are found by position), or the frontier cluster holding
// it; kInvalidIndex for a triangle no element covers. The leaves of the materialised hierarchy
// partition the faces (children cover their parent's face range).
std::vector<uint32_t> triangle_elements(const ElementHierarchy& h, size_t triangle_count);

// Splits the links by options.traced_share (see GatherContext).
GatherContext make_gather_context(const Scene& scene, const FcrResult& result, const GatherOptions& options = {});

// Irradiance E(x) (W/m² per channel) at point x on mesh triangle t (front side, unit normal n) in
// leaf element `leaf`: the traced links at the leaf and its ancestors re-evaluated at x, plus the
// folded ones. Counts visibility rays.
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
