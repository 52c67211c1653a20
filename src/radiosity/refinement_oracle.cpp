#include "radiosity/refinement_oracle.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "radiosity/vector_transfer.h"

namespace facerad {

namespace {

// Flatness |N|/A below 1/2 (refinement_oracle.h: a folded cluster).
bool folded(const ElementHierarchy& h, uint32_t e) {
  const float a = h.moments[e].area_m2;
  return a > 0.0f && h.moments[e].vector_area.norm() < 0.5f * a;
}

float cone_half_angle(const NormalCone& c) { return std::acos(std::clamp(c.cos_half_angle, -1.0f, 1.0f)); }

// The directions from points of s to points of r lie within asin((R_s + R_r)/d) of the centroid
// direction while the bounding spheres are apart. Once they overlap (R_s + R_r ≥ d) a point of r
// can lie in any direction from a point of s: the spread is the whole sphere (π), not a
// hemisphere. (With π/2 a lamp facing up 2 cm under a ceiling got a zero projected-area bound
// toward the room's centroid below it: the lamp → room link was accepted as carrying nothing and
// never refined, and the room stayed black.)
float spread_of(const ElementHierarchy& h, uint32_t s, uint32_t r, float distance) {
  const float ratio = (h.bounding_radius[s] + h.bounding_radius[r]) / distance;
  return ratio >= 1.0f ? kPi : std::asin(ratio);
}

// Every face of e faces every direction within `spread` of w.
bool faces_all(const ElementHierarchy& h, uint32_t e, const Vec3f& w, float spread) {
  const float beta = std::acos(std::clamp(h.cone[e].axis.dot(w), -1.0f, 1.0f));
  return beta + cone_half_angle(h.cone[e]) + spread <= 0.5f * kPi;
}

// The link's centroid direction ω (source → receiver), squared distance, and the spread δ of the
// directions between its points; valid = false when the centroids coincide.
struct LinkGeometry {
  Vec3f omega = Vec3f::Zero();
  float distance_squared = 0, spread = 0;
  bool valid = false;
};

LinkGeometry link_geometry(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  LinkGeometry g;
  const Vec3f d = h.centroid[r] - h.centroid[s];
  g.distance_squared = d.squaredNorm();
  if (!(g.distance_squared > 0)) return g;
  const float distance = std::sqrt(g.distance_squared);
  g.omega = d / distance;
  g.spread = spread_of(h, s, r, distance);
  g.valid = true;
  return g;
}

}  // namespace

float projected_area_bound(const ElementHierarchy& h, uint32_t e, const Vec3f& omega, float spread) {
  const NormalCone& cone = h.cone[e];
  const float beta = std::acos(std::clamp(cone.axis.dot(omega), -1.0f, 1.0f));
  const float angle = std::max(0.0f, beta - cone_half_angle(cone) - spread);
  if (angle >= 0.5f * kPi) return 0.0f;
  return h.moments[e].area_m2 * std::cos(angle);
}

bool link_is_vector_exact(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  const LinkGeometry g = link_geometry(h, s, r);
  return g.valid && faces_all(h, s, g.omega, g.spread) && faces_all(h, r, -g.omega, g.spread);
}

bool receiver_faces_source(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  const LinkGeometry g = link_geometry(h, s, r);
  return g.valid && faces_all(h, r, -g.omega, g.spread);
}

bool receiver_turns_away(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  const LinkGeometry g = link_geometry(h, s, r);
  return g.valid && projected_area_bound(h, r, -g.omega, g.spread) <= 0.0f;
}

bool planar_pair_exchanges_nothing(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  if (!is_planar(h.kind[s]) || !is_planar(h.kind[r])) return false;
  const std::array<Vec3f, 3>& cs = h.corners[s];
  const std::array<Vec3f, 3>& cr = h.corners[r];
  double scale = 1e-30;
  for (int k = 0; k < 3; ++k) scale = std::max({scale, double(cs[k].cwiseAbs().maxCoeff()), double(cr[k].cwiseAbs().maxCoeff())});
  // make_link's tolerance for "in the source's plane" (vector_transfer.cpp).
  const double in_plane = 8.0 * double(std::numeric_limits<float>::epsilon()) * scale;
  // Every corner of `b` in or behind the plane of `a` (normal n through a's first corner).
  auto behind = [&](const std::array<Vec3f, 3>& a, const Vec3f& n, const std::array<Vec3f, 3>& b) {
    const Vec3d nd = n.cast<double>(), a0 = a[0].cast<double>();
    for (int k = 0; k < 3; ++k)
      if (nd.dot(b[k].cast<double>() - a0) > in_plane) return false;
    return true;
  };
  return behind(cs, h.face_normal[h.node[s]], cr) || behind(cr, h.face_normal[h.node[r]], cs);
}

float link_power_bound(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float source_radiosity,
                       float receiver_reflectance) {
  const LinkGeometry g = link_geometry(h, source, receiver);
  if (!g.valid) return std::numeric_limits<float>::infinity();
  const float a_source = projected_area_bound(h, source, g.omega, g.spread);
  const float a_receiver = projected_area_bound(h, receiver, -g.omega, g.spread);
  // The denominator is make_link's (point_law_area), so the bound sees the transfer the link makes.
  return receiver_reflectance * source_radiosity * a_source * a_receiver /
         (kPi * g.distance_squared + point_law_area(h, source, g.omega, g.distance_squared));
}

float self_link_power_bound(const ElementHierarchy& h, uint32_t e, float radiosity, float reflectance) {
  if (is_planar(h.kind[e]) || h.cone[e].cos_half_angle >= 1.0f) return 0.0f;
  // F_ee ≤ sin²(2α) for a normal cone of half-angle α ≤ 45° (see the header), 1 beyond.
  const float c = std::clamp(h.cone[e].cos_half_angle, -1.0f, 1.0f);
  const float cos_2alpha = 2.0f * c * c - 1.0f;
  const float form_factor_bound = c >= 0.70710678f ? 1.0f - cos_2alpha * cos_2alpha : 1.0f;
  return reflectance * radiosity * h.moments[e].area_m2 * form_factor_bound;
}

SplitChoice choose_split(const ElementHierarchy& h, uint32_t source, uint32_t receiver) {
  // A folded volume node (|N| < A/2) whose children are each flat: the two twin sheets of a
  // two-sided lamp (scene/two_sided.h) side by side in the BVH. Its P⃗ cancels, so a link from it
  // radiates only the isotropic remainder (S − |P⃗|)/4 (vector_transfer.h): S/(4π) in every
  // direction, where the lamp sends (S/2)/π · cosθ down, half of it straight below. That relative
  // error is the same for every receiver, so splitting the receivers only shrinks each link under
  // ε while each keeps it (the hospital's office, test_mgf_scenes.cpp: its floor −21%). One split
  // of the source removes the fold: split it first. (Only once its children exist: the test reads
  // their moments. A closed shell's fold lies inside each child, so its clusters keep the rule below.)
  if (h.kind[source] == ElementKind::kVolume && h.has_children(source) && h.can_split(source) &&
      folded(h, source)) {
    bool children_flat = true;
    for (uint32_t k = 0; k < h.child_count[source]; ++k) children_flat = children_flat && !folded(h, h.first_child[source] + k);
    if (children_flat) return SplitChoice::kSource;
  }
  const bool source_larger = h.bounding_radius[source] > h.bounding_radius[receiver];
  const SplitChoice first = source_larger ? SplitChoice::kSource : SplitChoice::kReceiver;
  const SplitChoice second = source_larger ? SplitChoice::kReceiver : SplitChoice::kSource;
  auto splittable = [&](SplitChoice c) { return h.can_split(c == SplitChoice::kSource ? source : receiver); };
  if (splittable(first)) return first;
  if (splittable(second)) return second;
  return SplitChoice::kNone;
}

}  // namespace facerad
