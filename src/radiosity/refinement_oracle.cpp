#include "radiosity/refinement_oracle.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facerad {

namespace {

float cone_half_angle(const NormalCone& c) { return std::acos(std::clamp(c.cos_half_angle, -1.0f, 1.0f)); }

float spread_of(const ElementHierarchy& h, uint32_t s, uint32_t r, float distance) {
  const float ratio = (h.bounding_radius[s] + h.bounding_radius[r]) / distance;
  return ratio >= 1.0f ? 0.5f * kPi : std::asin(ratio);
}

}  // namespace

float projected_area_bound(const ElementHierarchy& h, uint32_t e, const Vec3f& omega, float spread) {
  const NormalCone& cone = h.cone[e];
  const float beta = std::acos(std::clamp(cone.axis.dot(omega), -1.0f, 1.0f));
  const float angle = std::max(0.0f, beta - cone_half_angle(cone) - spread);
  if (angle >= 0.5f * kPi) return 0.0f;
  return h.moments[e].area_m2 * std::cos(angle);
}

namespace {

// Every face of e faces every direction within `spread` of w.
bool faces_all(const ElementHierarchy& h, uint32_t e, const Vec3f& w, float spread) {
  const float beta = std::acos(std::clamp(h.cone[e].axis.dot(w), -1.0f, 1.0f));
  return beta + cone_half_angle(h.cone[e]) + spread <= 0.5f * kPi;
}

}  // namespace

bool link_is_vector_exact(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  const Vec3f d = h.centroid[r] - h.centroid[s];
  const float distance = d.norm();
  if (!(distance > 0)) return false;
  const Vec3f omega = d / distance;
  const float spread = spread_of(h, s, r, distance);
  return faces_all(h, s, omega, spread) && faces_all(h, r, -omega, spread);
}

bool receiver_faces_source(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  const Vec3f d = h.centroid[r] - h.centroid[s];
  const float distance = d.norm();
  if (!(distance > 0)) return false;
  return faces_all(h, r, -d / distance, spread_of(h, s, r, distance));
}

bool receiver_turns_away(const ElementHierarchy& h, uint32_t s, uint32_t r) {
  const Vec3f d = h.centroid[r] - h.centroid[s];
  const float distance = d.norm();
  if (!(distance > 0)) return false;
  return projected_area_bound(h, r, -d / distance, spread_of(h, s, r, distance)) <= 0.0f;
}

float link_power_bound(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float source_radiosity,
                       float receiver_reflectance) {
  const Vec3f d = h.centroid[receiver] - h.centroid[source];
  const float d2 = d.squaredNorm();
  if (!(d2 > 0)) return std::numeric_limits<float>::infinity();
  const float distance = std::sqrt(d2);
  const Vec3f omega = d / distance;
  const float spread = spread_of(h, source, receiver, distance);
  const float a_source = projected_area_bound(h, source, omega, spread);
  const float a_receiver = projected_area_bound(h, receiver, -omega, spread);
  return receiver_reflectance * source_radiosity * a_source * a_receiver /
         (kPi * d2 + h.moments[source].area_m2);
}

SplitChoice choose_split(const ElementHierarchy& h, uint32_t source, uint32_t receiver) {
  const bool source_larger = h.bounding_radius[source] > h.bounding_radius[receiver];
  const SplitChoice first = source_larger ? SplitChoice::kSource : SplitChoice::kReceiver;
  const SplitChoice second = source_larger ? SplitChoice::kReceiver : SplitChoice::kSource;
  auto splittable = [&](SplitChoice c) { return h.can_split(c == SplitChoice::kSource ? source : receiver); };
  if (splittable(first)) return first;
  if (splittable(second)) return second;
  return SplitChoice::kNone;
}

}  // namespace facerad
