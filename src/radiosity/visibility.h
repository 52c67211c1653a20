// Shared visibility service of every radiosity method: sample points on surfaces, a deterministic
// per-link random stream, and the unoccluded fraction V of rays between paired sample points.
//
// V estimates the fraction of the (area × area) point pairs of two elements that see each other,
// the visibility factor of a link (Hanrahan et al. 1991; Willmott et al. 1999 §4). It is computed
// with Embree (RayScene::occluded), never counting the source or receiver face of a ray as a
// blocker. Nothing here allocates: callers own the sample arrays (a small stack array per link).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "radiosity/element_hierarchy.h"
#include "scene/math.h"
#include "scene/ray_scene.h"
#include "scene/triangle_mesh.h"

namespace facerad {

// A point on a face: world position, the face's unit front normal (zero for a point with no
// surface, e.g. a volume sample: then no offset is applied), and the mesh triangle it lies on.
struct SurfaceSample {
  Vec3f position = Vec3f::Zero();
  Vec3f normal = Vec3f::Zero();
  uint32_t triangle = kInvalidIndex;
};

// PCG32 (O'Neill 2014, pcg32_random_r): small, fast, statistically sound, and reproducible
// across platforms, so a solution depends only on the scene and the options.
struct Pcg32 {
  uint64_t state = 0x853c49e6748fea9bULL;
  uint64_t increment = 0xda3e39cb94b95bdbULL;  // must be odd

  Pcg32() = default;
  // Stream `sequence` of seed `seed` (different sequences are independent streams).
  Pcg32(uint64_t seed, uint64_t sequence) {
    state = 0;
    increment = (sequence << 1u) | 1u;
    next_u32();
    state += seed;
    next_u32();
  }
  uint32_t next_u32() {
    uint64_t old = state;
    state = old * 6364136223846793005ULL + increment;
    uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }
  // Uniform in [0, 1): the top 24 bits, so the float is exact and never rounds up to 1.
  float next_float() { return float(next_u32() >> 8) * 0x1p-24f; }
  // Uniform integer in [0, bound), bound > 0 (Lemire's multiply-shift; the bias ≤ bound/2^32 is
  // irrelevant for sample-pattern choices).
  uint32_t next_below(uint32_t bound) { return uint32_t((uint64_t(next_u32()) * bound) >> 32); }
};

// A well-mixed 64-bit seed for the link (a, b) and a caller-chosen salt (round, pass, side...):
// SplitMix64 finaliser over the packed pair. Order matters: link_seed(a, b) != link_seed(b, a).
uint64_t link_seed(uint64_t a, uint64_t b, uint64_t salt = 0);

// Uniform point of triangle (p0, p1, p2) for (u1, u2) uniform in the unit square. The map
// (Shirley's square-root parameterisation) preserves area, so strata of the square stay strata of
// the triangle.
inline Vec3f triangle_point(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, float u1, float u2) {
  float s = std::sqrt(u1);
  float b1 = s * (1.0f - u2);
  float b2 = s * u2;
  return (1.0f - b1 - b2) * p0 + b1 * p1 + b2 * p2;
}

// Fills `out` with out.size() stratified points on mesh triangle t: one point per stratum of a
// randomly rotated and permuted 2-D pattern (stratum i in u1, a Kronecker (golden-ratio) lattice
// in u2, both jittered), so the points cover the triangle evenly for any count, and the order of
// the points is scrambled (pairing out[i] with another element's sample i is then uncorrelated).
void sample_triangle(const TriangleMesh& mesh, uint32_t t, Pcg32& rng, std::span<SurfaceSample> out);
// The same on any triangle (p0, p1, p2), e.g. a sub-triangle of a subdivided face: the samples get
// `normal` (unit, or zero) and `triangle` (the mesh face it lies on, ignored as an occluder).
void sample_triangle(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& normal, uint32_t triangle,
                     Pcg32& rng, std::span<SurfaceSample> out);

// Stratified points on a set of triangles, distributed by area: sample i falls in stratum σ(i) of
// the total area (triangles laid end to end in the given order), so every triangle receives a
// share proportional to its area (to within one sample).
//   triangles        the faces (e.g. a cluster's span of ClusterTree::face_order)
//   cumulative_area  inclusive prefix sums of their areas, same length: cumulative_area[k] =
//                    area_before + Σ_{j≤k} area(triangles[j]). A prefix over a whole permutation
//                    may be passed as a sub-span together with the value preceding the sub-span.
//   area_before      the prefix value before triangles[0] (0 for a stand-alone span)
void sample_triangles_by_area(const TriangleMesh& mesh, std::span<const uint32_t> triangles,
                              std::span<const double> cumulative_area, double area_before, Pcg32& rng,
                              std::span<SurfaceSample> out);

// Stratified points on element e of the hierarchy distributed by POWER where the hierarchy knows
// it, by area below that: each point descends from e through the materialised children, picking
// child c with probability radiosity[c]·A_c / Σ radiosity·A (area when that sum is 0 or the span
// is too short), and is then uniform by area on the first element without children (a
// (sub-)triangle, or a cluster's faces by area).
// Why (the visibility of a link from a source of non-uniform radiosity): the link carries
//     Φ = ∫_s ∫_r B(x) G(x,y) v(x,y) dy dx  ≈  B̄_s · A_s · Ḡ · V,   V = ∫∫ B v / ∫∫ B,
// the POWER-weighted visible fraction. Area-uniform points estimate ∫∫ v / ∫∫ 1 instead, which is
// the same only while B and v are uncorrelated over s. Near contact they are not: a ceiling
// element 2 cm above a lamp is bright exactly where the lamp hides it from the room, so with
// area-uniform points its light escaped past the lamp (test_fcr_near_contact at ε = 1e-3: floor
// 7.7×, walls 5.2× the path tracer; +23%, +18% with these points, within 5% once the
// sub-triangles resolve the spot's edge). Costs no extra rays: the same count, drawn elsewhere. Only the end that RADIATES is weighted; the receiving end stays
// area-uniform (the link stands for the receiver's mean irradiance).
void sample_element_by_power(const ElementHierarchy& h, std::span<const float> radiosity, uint32_t e, Pcg32& rng,
                             std::span<SurfaceSample> out);

// Is the segment a → b free of occluders? The two triangles of a and b never occlude. Each end is
// lifted off its surface by RayScene::epsilon() along its normal, on the side facing the other end
// (so rays that leave a face do not hit a neighbour sharing its edge at t ≈ 0).
bool segment_unoccluded(const RayScene& rays, const SurfaceSample& a, const SurfaceSample& b);

// The occlusion query segment_unoccluded casts for a → b (both ends lifted as above, t in (0, 1)
// spanning exactly the lifted segment, a's and b's triangles ignored), for callers that cast it
// later (RayScene::occluded_packet). False when the lifted ends coincide: nothing lies between.
bool segment_ray(const RayScene& rays, const SurfaceSample& a, const SurfaceSample& b, RayScene::OcclusionRay& ray);

// Is the segment a → b blocked within `near_m` of its end b (the last near_m metres of the lifted
// segment, or all of it when shorter)? A blocked pair whose blocker lies this close to the receiver
// point b has its occluder in near contact with the receiver: the shadow it casts on the receiver is
// sharp and the same for every source on that side (the ceiling patch right above a lamp hung 1 mm
// under it is hidden from the whole room), so the link's mean V misplaces light systematically, not
// by chance (refinement_oracle.h, near-contact occlusion). One short ray.
bool blocked_near_end(const RayScene& rays, const SurfaceSample& a, const SurfaceSample& b, float near_m);

// Fraction in [0, 1] of the pairs (from[i], to[i]) with an unoccluded segment; the two spans must
// have the same length. Returns 1 for no pairs (nothing is known to block). Cast rays: from.size().
float unoccluded_fraction(const RayScene& rays, std::span<const SurfaceSample> from,
                          std::span<const SurfaceSample> to);

}  // namespace facerad
