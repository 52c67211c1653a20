#include "radiosity/vector_transfer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "radiosity/form_factor.h"
#include "radiosity/refinement_oracle.h"

namespace facerad {

void triangle_quadrature_points(const std::array<Vec3f, 3>& t, Vec3d points[3]) {
  const Vec3d a = t[0].cast<double>(), b = t[1].cast<double>(), c = t[2].cast<double>();
  constexpr double kMajor = 2.0 / 3.0, kMinor = 1.0 / 6.0;
  points[0] = kMajor * a + kMinor * b + kMinor * c;
  points[1] = kMinor * a + kMajor * b + kMinor * c;
  points[2] = kMinor * a + kMinor * b + kMajor * c;
}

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

Link make_link(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float visibility) {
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
    Vec3d polygon[4], clipped[4];
    for (int k = 0; k < 3; ++k) polygon[k] = h.corners[source][k].cast<double>();
    int count = 3;
    const Vec3d* poly = polygon;
    Vec3d points[3];
    int point_count = 1;
    if (receiver_planar) {
      triangle_quadrature_points(h.corners[receiver], points);
      point_count = 3;
      // Only the part of the source above the receiver's plane lights its front side.
      count = clip_polygon_to_halfspace(polygon, 3, receiver_normal.cast<double>(),
                                        h.corners[receiver][0].cast<double>(), clipped);
      poly = clipped;
    } else {
      points[0] = h.centroid[receiver].cast<double>();
    }
    if (count < 3) return link;  // zero vector: nothing of the source is in front of the receiver
    const Vec3d sn = h.face_normal[h.node[source]].cast<double>();
    const Vec3d s0 = polygon[0];
    // A point in the source's own plane sees none of it, but rounding of the float corners can
    // put it a hair in front, where the form factor of a polygon through the point is garbage
    // (a twin sheet coincident with its original got +35%): within a few float ulps of the
    // coordinates' magnitude counts as in the plane.
    const double in_plane = 8.0 * double(std::numeric_limits<float>::epsilon()) *
                            std::max({s0.cwiseAbs().maxCoeff(), points[0].cwiseAbs().maxCoeff(), 1e-30});
    Vec3d sum = Vec3d::Zero();
    for (int i = 0; i < point_count; ++i) {
      // A one-sided source lights only the points in front of it.
      if (sn.dot(points[i] - s0) <= in_plane) continue;
      sum += polygon_vector_form_factor(points[i], poly, count);
    }
    Vec3d mean = sum / double(point_count);
    if (receiver_planar && mean.dot(receiver_normal.cast<double>()) <= 0) return link;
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
  link.gain = visibility / (kPi * r2 + h.moments[source].area_m2);
  return link;
}

}  // namespace facerad
