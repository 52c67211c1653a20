// Vector irradiance transfer along a link (see link.h for the two kinds and their formulas).
#pragma once
#include <algorithm>
#include <array>
#include <cmath>

#include "radiosity/element_hierarchy.h"
#include "radiosity/link.h"

namespace facerad {

// The near-field transfer of a point link, from the link's own visibility sample pairs (x_i on
// the source, drawn by power; y_i on the receiver, by area; N of them). The point law puts the
// whole source at its centroid: light leaves along the centroid direction d̂ with intensity
// max(0, P⃗·d̂) + remainder and arrives along d̂ with gain V/(π r² + A_s). Where the clusters are
// near (distance comparable to their radii) both halves are off, systematically: two convex
// clusters facing each other (tube passes of a knot, a ring's inner faces) are much closer at
// their faces than at their centroids, which lie behind the faces, so 1/r² comes out low, and the
// faces that do see each other do so along directions far from d̂, to which the centroid cosines
// are blind (two unit spheres' clusters 0.2 apart: point law 0.53 × the exact form factor; two
// parallel unit squares one apart: 1.21 ×; test_near_field_point_link.cpp). Over the pairs, with
// the kernel K_i = cosθ_x,i⁺ cosθ_y,i⁺ V_i / (π |x_i−y_i|² + A_s/N²), the link instead takes
//   • direction ω̄ = Σ K_i ω_i / |Σ K_i ω_i| (ω_i = unit x_i → y_i): the way its light travels;
//   • the form factor F̂ = A_r · (1/N) Σ K_i (the Monte Carlo estimate of (1/A_s) ∫∫ cos cos V/πd²),
//     at most min(1, A_r/A_s) (F_rs ≤ 1 by reciprocity). When every traced pair is open, the
//     mean is taken over all N² pairs (x_i, y_j) instead (kernels only, no rays; ω̄ likewise).
//     Why: the kernel is heavy-tailed (1/d² of the pairs that happen to land close), and 16 pairs
//     gave the links into the corridor's pillar a per-link relative SE (one draw, 64 redraws) of
//     0.60-0.65 at the 90% flux quantile, their sum an SE of 2.2-3.0% (ε 2e-4..3e-4); over N²
//     pairs 0.34-0.36 and 1.3-1.8%. The untraced pairs count as open, so a link of visibility
//     V < 1 whose n traced pairs all came out open gains ≤ Vⁿ(1 − V) of its light (≤ 2.2% at
//     n = 16), as a kept probe does (face_cluster_radiosity.cpp, kMinKeptProbePairs).
//   • gain = F̂ A_s / (T_s(ω̄) · R̂_r(ω̄)), so that the solver's own transfer, gain × the source
//     term × the receiver's projected area, delivers B̄_s A_s F̂ to the receiver's faces. T_s(ω̄) =
//     max(0, N_s·ω̄) + (A_s − |N_s|)/4 is exactly what cluster_intensity_pi gives per unit radiosity
//     of a uniform source; R̂_r(ω̄) = A_r (1/N) Σ_j max(0, −n_y,j·ω̄) is the receiver faces'
//     projected area toward ω̄, estimated at the same points as F̂ (their ratio cancels much of
//     the noise of which receiver faces were drawn).
// (Two earlier forms failed: a gain ratio along d̂ blew up where the faces that see each other
// are edge-on to d̂, gains up to 4400 × the point law's; the source term taken from the sampled
// cosines instead of T_s left the museum 30k's solve in a 1000-sweep limit cycle.)
// The regularising A_s/N² is the on-axis disc form factor of a disc of A_s/N², which bounds a
// pair's kernel by N²/A_s where faces touch (adjacent clusters, a box on the floor) and biases the
// kernel by at most A_s/(π N² d²) elsewhere. A_s/N (the area one sample stands for) was measured
// too coarse: the spheres 0.2 apart came out −38% (A_s/N²: −18% ± 9%; means of 400 links of 16
// pairs), the squares −1.9% (−0.4%), the knot in a furnace −2.6% (−2.1%).
constexpr int kMaxPointLinkPairs = 64;

// The cosines' numerators of a pair x → y (d = y − x, unit normals n_x, n_y): c_x = n_x·d = |d|
// cosθ_x, c_y = −n_y·d = |d| cosθ_y. The faces face each other (each in front of the other's
// plane) iff both are positive: only such pairs can carry light.
struct PairCosines {
  float x, y;
  bool facing() const { return x > 0.0f && y > 0.0f; }
};
inline PairCosines pair_cosines(const Vec3f& nx, const Vec3f& ny, const Vec3f& d) {
  return PairCosines{nx.dot(d), -ny.dot(d)};
}

// The kernel K = cosθ_x⁺ cosθ_y⁺ / (π r² + a) of one pair x → y (d = y − x, unit normals n_x,
// n_y, a the regularising area below), without its V; 0 unless the faces face each other. The
// near-field transfer's sums and the kernel-weighted V of FcrSolver::visibility weigh the pairs by
// this one function, so V and F̂ weigh a pair alike. facing_pair_kernel is its value for a pair
// whose cosines (pair_cosines) a caller has already found facing.
inline double facing_pair_kernel(const PairCosines& c, const Vec3f& d, float sample_area) {
  const double d2 = double(d.squaredNorm());
  return double(c.x) * double(c.y) / (d2 * (kPiD * d2 + double(sample_area)));
}
inline double pair_kernel(const Vec3f& nx, const Vec3f& ny, const Vec3f& d, float sample_area) {
  const PairCosines c = pair_cosines(nx, ny, d);
  return c.facing() ? facing_pair_kernel(c, d, sample_area) : 0.0;
}

struct PointLinkPairs {
  std::array<Vec3f, kMaxPointLinkPairs> source_normal, receiver_normal;
  std::array<Vec3f, kMaxPointLinkPairs> source_point, receiver_point;  // for the N² mean
  Vec3d kernel_direction = Vec3d::Zero();  // Σ_i K_i ω_i
  double kernel = 0;                        // Σ_i K_i
  int count = 0;                            // N pairs (at most kMaxPointLinkPairs)
  double unoccluded_kernel = 0;             // Σ_i K⁰_i (every pair's V = 1)
  float pair_area = 0;                      // the regularising area the kernels used
  // The kernel's regularising area for a source of area A_s sampled by N pairs (see above).
  static float regularization_area(float source_area, int pairs) {
    const float n = float(std::max(1, pairs));
    return source_area / (n * n);
  }
  // Adds pair (x, n_x) → (y, n_y); `visible` is its ray's answer (ignored when the faces do not
  // face each other), sample_area regularization_area(A_s, N).
  void add(const Vec3f& x, const Vec3f& nx, const Vec3f& y, const Vec3f& ny, bool visible, float sample_area) {
    const Vec3f d = y - x;
    const double k = pair_kernel(nx, ny, d, sample_area);
    add(x, nx, y, ny, visible ? k : 0.0, k, sample_area);
  }
  // The same from the pair's kernel times its V (pair_kernel, 0 when blocked) and its kernel K⁰, for
  // a caller that has computed them already (FcrSolver::visibility).
  void add(const Vec3f& x, const Vec3f& nx, const Vec3f& y, const Vec3f& ny, double visible_kernel,
           double open_kernel, float sample_area) {
    if (count >= kMaxPointLinkPairs) return;
    const Vec3f d = y - x;
    source_normal[count] = nx;
    receiver_normal[count] = ny;
    source_point[count] = x;
    receiver_point[count] = y;
    ++count;
    pair_area = sample_area;
    unoccluded_kernel += open_kernel;
    if (!(visible_kernel > 0)) return;
    const Vec3f omega = d / std::sqrt(d.squaredNorm());
    kernel += visible_kernel;
    kernel_direction += visible_kernel * omega.cast<double>();
  }
  // The direction ω̄ and gain above, from the source's vector area N_s and the areas A_s, A_r;
  // false when they are undefined (no visible pair, or no sampled receiver face faces along ω̄):
  // the caller keeps the point law.
  bool transfer(Vec3f& direction, float& gain, const Vec3f& vector_area, float source_area, float receiver_area) const {
    if (!(kernel > 0) || count == 0 || !(source_area > 0)) return false;
    const double n = double(count);
    double mean_kernel = kernel / n;
    Vec3d sum_direction = kernel_direction;
    if (kernel == unoccluded_kernel) {
      // Every traced pair open: every source point with every receiver point (see above).
      Vec3d cross_direction = Vec3d::Zero();
      double cross = 0;
      for (int i = 0; i < count; ++i)
        for (int j = 0; j < count; ++j) {
          const Vec3f d = receiver_point[j] - source_point[i];
          const double k = pair_kernel(source_normal[i], receiver_normal[j], d, pair_area);
          if (!(k > 0)) continue;
          cross += k;
          cross_direction += k * (d / std::sqrt(d.squaredNorm())).cast<double>();
        }
      if (cross > 0 && cross_direction.dot(kernel_direction) > 0) {
        mean_kernel = cross / (n * n);
        sum_direction = cross_direction;
      }
    }
    const double length = sum_direction.norm();
    if (!(length > 0)) return false;
    const Vec3f w = (sum_direction / length).cast<float>();
    double receiver_cosine = 0;
    for (int i = 0; i < count; ++i) receiver_cosine += std::max(0.0f, -receiver_normal[i].dot(w));
    const double source_term =
        std::max(0.0f, vector_area.dot(w)) + 0.25 * std::max(0.0f, source_area - vector_area.norm());
    const double geometry = source_term * receiver_cosine / double(count);
    if (!(geometry > 0)) return false;
    // F̂_sr = A_r · mean K, at most 1 and at most A_r/A_s (F_rs ≤ 1 by reciprocity).
    const double form_factor = std::min({double(receiver_area) * mean_kernel, 1.0,
                                         double(receiver_area) / double(source_area)});
    direction = w;
    gain = float(form_factor * double(source_area) / (double(receiver_area) * geometry));
    // No face can receive more than the source's radiosity from it (E ≤ π L): the solver gives a
    // face gain · B T_s(ω̄) cosθ, so gain ≤ 1/T_s. Where ω̄ grazes both ends (adjacent clusters of
    // a curved surface) the sampled R̂_r is a few small cosines and the gain ran to 9000 × the
    // point law's, clamping the faces that face ω̄ a little more (FcrCurvedReceiver's ring: faces
    // at +50%, the clamp, for two seeds in five).
    gain = std::min(gain, float(1.0 / source_term));
    return true;
  }
};

// The area a in the point law's gain V/(π r² + a) of a cluster source s seen along ω from
// distance r: the on-axis disc form factor a/(π r² + a) of a disc of area a, which bounds the
// transfer where r → 0. For a face cluster (nearly flat, facing its receivers) a is its area A_s.
// A volume node bags whole objects, with faces of every orientation: seen from outside its
// bounding sphere (r ≥ R_s), the disc that radiates its intensity toward ω is its projected area
// A_p = max(0, N_s·ω) + (A_s − |N_s|)/4 (the vector model's geometry, T_s of
// PointLinkPairs::transfer), about A_s/4. A_s there took a share A_s/(π r² + A_s) off every link
// out of a volume node of large area: a cloud of 64 random quads (A_s 4.0, R_s 1.4, 1.7 m from a
// 0.5 m floor) delivered 0.71 of its exact form factor, A_p 0.93, the same cloud with quads of
// 1/19 the area 0.99 either way (test_volume_node_transfer.cpp). Inside it (r < R_s) the receiver
// is among the node's faces, which hide one another from it while the vector model counts them
// all: there a goes over to A_s at r = 0, (A_s − A_p)(1 − r²/R_s²) more, the area that kept
// links between overlapping volume nodes of a book's pages at ≈ B/4 each (with A_p alone, ≈ B:
// test_fcr_link_cap.cpp's book reflected 1.21 × its physical bound).
inline float point_law_area(const ElementHierarchy& h, uint32_t source, const Vec3f& omega, float distance_squared) {
  const ElementMoments& m = h.moments[source];
  if (h.kind[source] != ElementKind::kVolume) return m.area_m2;
  const Vec3f& n = m.vector_area;
  const float projected = std::max(0.0f, n.dot(omega)) + 0.25f * std::max(0.0f, m.area_m2 - n.norm());
  const float radius2 = h.bounding_radius[source] * h.bounding_radius[source];
  const float inside = radius2 > 0.0f ? std::max(0.0f, 1.0f - distance_squared / radius2) : 0.0f;
  return projected + std::max(0.0f, m.area_m2 - projected) * inside;
}

// The most a source cluster sends toward w per unit of its brightest face's radiosity, whatever
// its faces' radiosities (a near-field gain's cap, make_link; vector_transfer.cpp).
double folded_source_term(const ElementHierarchy& h, uint32_t source, const Vec3f& w);

// Precomputes the transfer of an accepted link s → r with visibility V. A link that can carry
// nothing (receiver wholly behind a planar source, or a planar receiver facing away from a
// cluster source) gets a zero vector; callers may drop it. `pairs` (optional, point links only):
// the link's visibility pairs, for the near-field gain above.
Link make_link(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float visibility,
               const PointLinkPairs* pairs = nullptr);

// True when the link can carry no light at all.
// Exactly zero, not Eigen's isZero(): that compares every component with an ABSOLUTE 1e-5 (float's
// dummy precision), and a polygon link's vector is the source's form factor, which is that small
// for any small source at a few metres (a 1 cm² piece 3 m away: |F| ≈ 4e-6). Such links were
// filed as dormant and their light lost wherever the near-contact splits cut sources finely: a
// two-sided lamp in a black housing (the classroom's, one in a closed room; source reach 1, near-
// contact minimum area 1e-7) lit the room 1.9-8.9% too dark, within 0.9% with the exact test
// (test_fcr_near_contact.cpp, TinySourcesKeepTheirLight).
inline bool is_null_link(const Link& link) {
  return link.vector == Vec3f::Zero() || (link.kind == LinkKind::kPoint && link.gain <= 0);
}

// π × the radiant intensity of a cluster toward the unit direction ω, per channel: the vector
// model's max(0, P⃗·ω), P⃗ = Σ B_f A_f n_f, plus the source-side isotropic remainder
// `remainder` = (S − |P⃗|)/4 (S = Σ B_f A_f; FcrResult::source_remainder). The vector part alone
// radiates |P⃗| in total (∫ max(0, P⃗·ω)/π dω = |P⃗|), which is all of S for a flat cluster but
// nothing for a closed one of uniform radiosity (P⃗ = 0); the remainder radiates the missing
// S − |P⃗| uniformly (∫ (S − |P⃗|)/(4π) dω), so a folded source conserves its power. It is small
// where it could leak: a closed box lit on one side has S = |P⃗| (the dark faces add nothing to
// either), so nothing shines from its dark side. Solver and final gather both call this.
inline float cluster_intensity_pi(const Vec3f& power, const Vec3f& omega, float remainder) {
  return std::max(0.0f, power.dot(omega)) + remainder;
}

// The source-side remainder (S − |P⃗|)/4 of one channel (see above); 0 for a planar source.
inline float source_remainder(float scalar_power_w, const Vec3f& power) {
  return 0.25f * std::max(0.0f, scalar_power_w - power.norm());
}

// Ẽ_r += transfer(P⃗_s), per channel. P⃗_s is the source's power vector, A_s and n_s its area
// and (planar) normal, `remainder` its source-side isotropic remainder (point links only).
inline void gather_link(const Link& link, const ChannelVectors& source_power, float source_area_m2,
                        const Vec3f& source_normal, const Rgb& remainder, ChannelVectors& irradiance) {
  if (link.kind == LinkKind::kPolygon) {
    const float inv_area = source_area_m2 > 0 ? 1.0f / source_area_m2 : 0.0f;
    for (int c = 0; c < 3; ++c) {
      const float radiosity = std::max(0.0f, source_normal.dot(source_power[c])) * inv_area;
      irradiance[c] += radiosity * link.vector;
    }
  } else {
    for (int c = 0; c < 3; ++c) {
      const float toward = cluster_intensity_pi(source_power[c], link.vector, remainder[c]);
      irradiance[c] -= (link.gain * toward) * link.vector;
    }
  }
}

// The same for a point link from an isotropic (volume) cluster (ClusterTransfer::kIsotropic):
// π × intensity S/4 in every direction, S = Σ B_f A_f the cluster's power per channel.
inline void gather_isotropic_link(const Link& link, const Rgb& source_scalar_power, ChannelVectors& irradiance) {
  for (int c = 0; c < 3; ++c) irradiance[c] -= (link.gain * 0.25f * source_scalar_power[c]) * link.vector;
}

// Sutherland–Hodgman clip of a convex polygon to the half-space n·(y − p) ≥ 0. Returns the new
// vertex count (at most count + 1); out must hold count + 1 vertices.
int clip_polygon_to_halfspace(const Vec3d* in, int count, const Vec3d& n, const Vec3d& p, Vec3d* out);

}  // namespace facerad
