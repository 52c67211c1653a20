#include "radiosity/vector_transfer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "radiosity/form_factor.h"
#include "radiosity/refinement_oracle.h"

namespace facerad {

namespace {

// The near-link receiver quadrature (form_factor.h, triangle_mean_vector_form_factor): leaves
// once a sub-triangle's diameter is at most 4× its distance from the source's edges, at most 4
// levels deep (≤ 256 leaves). Measured on 5 cm triangles 1 mm apart (test_form_factor_near.cpp),
// against a 1M-point brute force: κ 4, depth 4: ≤ 0.16% error, 70-590 evaluations; depth 5:
// 8e-5, up to 1600; κ 2, depth 6: 1e-6, up to 4200; the fixed 3-point rule: +23% right above,
// +98% half overlapping. The cost is the depth: receivers touching the source's edge (every
// shared edge of a room's corners) always go to the maximum depth. Cornell box (bench_fcr
// --scene, ε 2e-4), CPU seconds against the 3-point rule in the same session: depth 6 (κ 2)
// +60..80%, depth 5 (κ 4) +40..50%, depth 4 (κ 4) +18..26%, so depth 4. Far links (distance
// ≥ the receiver's size / 4) stay a single leaf: the old 3-point rule.
//
// NOT ACTIVE YET: depth 0 (one leaf: exactly the old 3-point rule). With depth 4 the furnace with a
// lamp 1 mm under its ceiling loses most of its excess (test_fcr_near_contact.cpp) but the MGF
// classroom's walls go from −1.7% to −7.6% against the path tracer (wit; tafelbladwit +1.8% →
// −4.8%, lichtgrijsgroenbruin +4.3% → +0.3%) and MgfCompare.Classroom fails (−9.0% with the
// near-contact occlusion rule). Where the loss is (per material and normal on the two-sided split
// classroom, fcr flat against the path tracer at 40k surface points per group, ε 1e-3, measured
// before the near-contact occlusion rule of refinement_oracle.h): it is in
// the lamp housings themselves. A housing (lampbakgrijs, ρ 0.8) is a trough 7.6 cm wide whose top
// is 1.8 cm above the lamp strip (4 cm wide, two-sided); its faces are 1.4 m × 7.6 cm slivers that
// the default minimum element area (1e-5 of the scene, 0.008 m²) splits once, so the strip of
// light right above the lamp is averaged over the sliver's width, and the lamp's up sheet, which
// sees mostly that strip, gets too little back. Per triangle of one housing, 3-point → depth 4:
// inner top +6.8% → −3.5%, the lamp's up sheet −1.8% → −4.7% (its reflected part −9% → −22%),
// sloped sides −5..+8% → −5..−14%; all housings' fronts +4.0% → −6.3% (±1.5%); the room follows
// (wit −1.2% → −5.7%, tafelbladwit −3.4% → −7.5%, ±2.7%). The quadrature itself is right
// (lamp → inner-top form factor 0.4357 against a brute-force 0.4361; 3-point 0.4251 per
// triangle but +13% per sub-triangle): the 3-point rule's excess made up for the elements' lack of
// resolution. With elements down to 1e-6 of the scene, depth 4: inner top −1.4%, lamp up −3%
// (3-point: +3.8%, 0%). Also off in both: the housings' end caps −55..−95%, and the inner faces of
// closed furniture boxes get light (+500% over the path tracer's ≈ 0: a sink). Switch to
// AdaptiveQuadrature{} (κ 4, depth 4) once near-contact receivers are resolved finer than the
// default element size.
constexpr AdaptiveQuadrature kNearLinkQuadrature{4.0, 0};
// An EMITTING source's links do take it: a lamp's light is mostly its own emission (no solution
// error to make up for), and its up side 2 cm under a ceiling lights the ceiling outside its imprinted outline in a
// band a few cm wide along the edge, which the 3-point rule misses (those pieces got −11.6% of
// their Lambert share, test_fcr_lamp_light_on_the_ceiling.cpp; the MGF corridor's floor and walls
// −3.4 / −3.7% against 8192 spp, +0.1 / −0.6% with it). Cost: Cornell unchanged, the classroom
// +17% CPU. (It first made the MGF hospital's solve diverge, through near-field links from
// folded wall clusters, not through the lamps: see folded_source_term.)
constexpr AdaptiveQuadrature kNearEmitterQuadrature{4.0, 4};

}  // namespace

int clip_polygon_to_halfspace(const Vec3d* in, int count, const Vec3d& n, const Vec3d& p, Vec3d* out) {
  int m = 0;
  for (int i = 0; i < count; ++i) {
    const Vec3d& a = in[i];
    const Vec3d& b = in[(i + 1) % count];
    const double da = n.dot(a - p), db = n.dot(b - p);
    if (da >= 0) out[m++] = a;
    if ((da >= 0) != (db >= 0)) {
      const double t = da / (da - db);
      out[m++] = a + t * (b - a);
    }
  }
  return m;
}

// The most a source cluster s can send toward ω per unit of its brightest face's radiosity B_max,
// whatever its faces' radiosities 0 ≤ B_f ≤ B_max: a bound of the solver's intensity
// f = max(0, P⃗·ω) + (S − |P⃗|)/4 (cluster_intensity_pi), c_f = n_f·ω. Two bounds hold, and the
// smaller is taken: (1) P⃗·ω ≤ B_max Σ a_f max(0, c_f) and S − |P⃗| ≤ B_max (A − |N|) (write B_f =
// B_max − D_f: S = B_max A − Σ D_f a_f, |P⃗| ≥ B_max |N| − Σ D_f a_f), exact for a flat cluster
// (= T_s, PointLinkPairs::transfer); (2) |P⃗| ≥ |P⃗·ω| gives f ≤ Σ B_f a_f (¾ c_f + ¼) where
// P⃗·ω ≥ 0 and f ≤ Σ B_f a_f (1 + c_f)/4 where it is not, so f ≤ B_max max(Σ a_f max(0, ¾ c_f + ¼),
// (A + N·ω)/4): A/3 for a closed sphere (T_s = A/4; its hemisphere toward ω lit alone sends
// 5A/16), a for a slab whose face a toward ω is lit (T_s = (A − |N|)/4, a/2 for two sides of equal area).
double folded_source_term(const ElementHierarchy& h, uint32_t s, const Vec3f& w) {
  const ElementMoments& m = h.moments[s];
  double projected = 0, lifted = 0;
  const uint32_t lo = h.first_face[s];
  for (uint32_t k = 0; k < h.face_total[s]; ++k) {
    const double area = h.face_area_prefix[lo + k + 1] - h.face_area_prefix[lo + k];
    const double c = double(h.face_normal[h.face_order[lo + k]].dot(w));
    projected += area * std::max(0.0, c);
    lifted += area * std::max(0.0, 0.75 * c + 0.25);
  }
  const double area = double(m.area_m2), along = double(m.vector_area.dot(w));
  const double first = projected + 0.25 * std::max(0.0, area - double(m.vector_area.norm()));
  const double second = std::max(lifted, 0.25 * (area + along));
  return std::min(first, second);
}

// An upper bound of folded_source_term from s's moments alone: its first bound with Σ a_f
// max(0, c_f) ≤ min(A, (A + N·ω)/2) (|c_f| ≤ 1), and a relative 1e-4 for rounding. If the gain
// times this is at most 1, the cap 1/folded_source_term cannot bind.
static double folded_source_term_bound(const ElementMoments& m, const Vec3f& w) {
  const double area = double(m.area_m2), along = double(m.vector_area.dot(w));
  const double projected = std::min(area, 0.5 * (area + along));
  return (1.0 + 1e-4) * (projected + 0.25 * std::max(0.0, area - double(m.vector_area.norm()))) + 1e-12;
}

Link make_link(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float visibility,
               const PointLinkPairs* pairs) {
  Link link;
  link.source = source;
  link.receiver = receiver;
  link.visibility = visibility;
  const bool receiver_planar = is_planar(h.kind[receiver]);
  const Vec3f receiver_normal = receiver_planar ? h.face_normal[h.node[receiver]] : Vec3f::Zero();
  // A cluster receiver whose faces all turn away from the source gets nothing, but its vector
  // sum would still add Ẽ pointing away from its faces: pushed down, that cancels the light its
  // faces receive through other links (a floor cluster linked to a panel cluster floating above
  // it, facing up, took 0.56 off the form-factor sum of every panel face that the ceiling links
  // give it at lower levels). Planar receivers are checked exactly below.
  if (!receiver_planar && receiver_turns_away(h, source, receiver)) return link;

  if (is_planar(h.kind[source])) {
    // Exact: mean over the receiver of the vector form factor of the (clipped) source polygon.
    link.kind = LinkKind::kPolygon;
    Vec3d polygon[3], clipped[4];
    for (int k = 0; k < 3; ++k) polygon[k] = h.corners[source][k].cast<double>();
    const Vec3d sn = h.face_normal[h.node[source]].cast<double>();
    const Vec3d s0 = polygon[0];
    const Vec3d receiver_point = receiver_planar ? h.corners[receiver][0].cast<double>() : h.centroid[receiver].cast<double>();
    // A point in the source's own plane sees none of it, but rounding of the float corners can
    // put it a hair in front, where the form factor of a polygon through the point is garbage
    // (a twin sheet coincident with its original got +35%): within a few float ulps of the
    // coordinates' magnitude counts as in the plane.
    const double in_plane = 8.0 * double(std::numeric_limits<float>::epsilon()) *
                            std::max({s0.cwiseAbs().maxCoeff(), receiver_point.cwiseAbs().maxCoeff(), 1e-30});
    Vec3d mean = Vec3d::Zero();
    if (receiver_planar) {
      // Only the part of the source above the receiver's plane lights its front side.
      const int count = clip_polygon_to_halfspace(polygon, 3, receiver_normal.cast<double>(), receiver_point, clipped);
      if (count < 3) return link;  // zero vector: nothing of the source is in front of the receiver
      // The receiver's mean, adaptively where the source is near (form_factor.h): a fixed 3-point
      // rule creates light between sheets in near contact (test_fcr_near_contact.cpp; see
      // kNearLinkQuadrature for why it is still the rule in use).
      const std::array<Vec3d, 3> corners = {h.corners[receiver][0].cast<double>(), h.corners[receiver][1].cast<double>(),
                                            h.corners[receiver][2].cast<double>()};
      const bool emitter = h.face_emitted_radiosity[h.node[source]].maxCoeff() > 0.0f;  // see above
      mean = triangle_mean_vector_form_factor(corners, clipped, count, sn, in_plane,
                                              emitter ? kNearEmitterQuadrature : kNearLinkQuadrature);
      if (mean.dot(receiver_normal.cast<double>()) <= 0) return link;
    } else if (sn.dot(receiver_point - s0) > in_plane) {
      // A cluster receiver: Φ at its centroid (a one-sided source lights only points in front).
      mean = polygon_vector_form_factor(receiver_point, polygon, 3);
    }
    link.vector = (double(visibility) * mean).cast<float>();
    return link;
  }

  link.kind = LinkKind::kPoint;
  const Vec3f d = h.centroid[receiver] - h.centroid[source];
  const float r2 = d.squaredNorm();
  if (!(r2 > 0)) return link;
  const Vec3f dir = d / std::sqrt(r2);
  if (receiver_planar && receiver_normal.dot(-dir) <= 0) return link;  // receiver faces away
  link.vector = dir;
  link.gain = visibility / (kPi * r2 + point_law_area(h, source, dir, r2));
  if (pairs) {
    // The near-field transfer (vector_transfer.h, PointLinkPairs); the point law where it is
    // undefined.
    Vec3f w;
    float gain;
    if (pairs->count > 0 && !(pairs->kernel > 0)) {
      // No pair carries light: the sampled transfer is 0 (the link stays dormant and is looked at
      // again next round). The point law with the V = 1 that visibility() reports when no pair is
      // informative lit the inward twins of a closed box from a cupboard (FcrClosedBox).
      link.gain = 0;
    } else if (pairs->transfer(w, gain, h.moments[source].vector_area, h.moments[source].area_m2,
                               h.moments[receiver].area_m2) &&
               !(receiver_planar && receiver_normal.dot(-w) <= 0)) {
      link.vector = w;
      // transfer() caps the gain at 1/T_s, for a source of uniform radiosity; the solver
      // multiplies it by the source's actual intensity toward w, which for a folded cluster
      // whose faces toward w are the bright ones is many times B̄ T_s(w). Capped at
      // 1/folded_source_term, no face gets more than the source's brightest radiosity from the
      // link (E ≤ π L_max) whatever the source's radiosities. Without it the MGF hospital's
      // round 2 at ε 2e-4 ran 1000 sweeps to 1.6e17 W reflected of 150 W emitted: a wall cluster
      // of a 10 cm hollow wall (10.1 m², |N| 7.6 m², T_s(ω̄) 0.64 m²) lit its cavity's far side
      // with gain 1.57 (24 × the point law), 12 × B once the cavity's faces were the bright ones
      // (test_near_field_folded_source.cpp). Cost, where the bound is loose (a folded cluster lit
      // evenly gets less than its estimate): the classroom's chair backs −6.3 → −10.5% against the
      // path tracer; Cornell box, NearFieldPointLink's squares and spheres unchanged.
      // folded_source_term sums over the source's faces (a million on a big mesh's root): first
      // a bound of it from the moments, which settles most links without the sum.
      if (double(gain) * folded_source_term_bound(h.moments[source], w) > 1.0)
        link.gain = std::min(gain, float(1.0 / folded_source_term(h, source, w)));
      else
        link.gain = gain;
      link.near_field = true;
    }
  }
  return link;
}

}  // namespace facerad
