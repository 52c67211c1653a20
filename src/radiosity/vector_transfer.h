// Vector irradiance transfer along a link (see link.h for the two kinds and their formulas).
#pragma once
#include "radiosity/element_hierarchy.h"
#include "radiosity/link.h"

namespace facerad {

// Precomputes the transfer of an accepted link s → r with visibility V. A link that can carry
// nothing (receiver wholly behind a planar source, or a planar receiver facing away from a
// cluster source) gets a zero vector; callers may drop it.
Link make_link(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float visibility);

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
