#include "radiosity/form_factor.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facerad {

Vec3d polygon_vector_form_factor(const Vec3d& x, const Vec3d* vertices, int count) {
  Vec3d sum = Vec3d::Zero();
  for (int i = 0; i < count; ++i) {
    Vec3d a = (vertices[i] - x).normalized();
    Vec3d b = (vertices[(i + 1) % count] - x).normalized();
    Vec3d c = a.cross(b);
    double s = c.norm();
    if (s < 1e-300) continue;
    double theta = std::atan2(s, a.dot(b));
    sum += theta * (c / s);
  }
  // For a polygon whose front faces x the loop runs clockwise as seen from x, so Σ points away
  // from the polygon; negate so that Φ points toward it (see the header).
  return -sum / (2.0 * kPiD);
}

}  // namespace facerad

namespace facerad {

namespace {

double point_segment_distance(const Vec3d& x, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((x - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (x - (a + t * ab)).norm();
}

// Distance from x to the boundary of the polygon, and (solid = true) to the polygon itself.
double point_polygon_distance(const Vec3d& x, const Vec3d* v, int count, const Vec3d& normal, bool solid) {
  double boundary = std::numeric_limits<double>::infinity();
  bool inside = solid;
  for (int i = 0; i < count; ++i) {
    const Vec3d& a = v[i];
    const Vec3d& b = v[(i + 1) % count];
    boundary = std::min(boundary, point_segment_distance(x, a, b));
    // Convex, counter-clockwise about `normal`: inside every edge's half-plane.
    if (inside && normal.dot((b - a).cross(x - a)) < 0) inside = false;
  }
  return inside ? std::min(boundary, std::abs(normal.dot(x - v[0]))) : boundary;
}

}  // namespace

Vec3d triangle_mean_vector_form_factor(const std::array<Vec3d, 3>& receiver, const Vec3d* polygon, int count,
                                       const Vec3d& polygon_normal, double in_plane,
                                       const AdaptiveQuadrature& quadrature, int* evaluations) {
  if (evaluations) *evaluations = 0;
  if (count < 3) return Vec3d::Zero();
  // Wholly on or behind the source's plane: nothing (and no recursion toward a coincident sheet).
  const Vec3d& s0 = polygon[0];
  double height_lo = std::numeric_limits<double>::infinity(), height_hi = -height_lo;
  for (const Vec3d& c : receiver) {
    const double height = polygon_normal.dot(c - s0);
    height_lo = std::min(height_lo, height);
    height_hi = std::max(height_hi, height);
  }
  if (height_hi <= in_plane) return Vec3d::Zero();
  // Where the receiver crosses the source's plane, Φ of the one-sided source jumps on the polygon
  // itself, not only at its boundary: measure the distance to the solid polygon there.
  const bool crosses_plane = height_lo < -in_plane;

  struct Node {
    Vec3d a, b, c;
    int depth;
  };
  // Depth-first: at most 3 siblings wait per level, so 3·max_depth + 1 entries suffice.
  constexpr int kMaxDepth = 12;
  const int max_depth = std::clamp(quadrature.max_depth, 0, kMaxDepth);
  Node stack[3 * kMaxDepth + 1];
  int top = 0;
  stack[top++] = {receiver[0], receiver[1], receiver[2], 0};
  Vec3d sum = Vec3d::Zero();
  const double total_area = 0.5 * (receiver[1] - receiver[0]).cross(receiver[2] - receiver[0]).norm();
  if (!(total_area > 0)) return Vec3d::Zero();
  int evaluated = 0;
  while (top > 0) {
    const Node t = stack[--top];
    const Vec3d g = (t.a + t.b + t.c) / 3.0;
    if (t.depth < max_depth) {
      const double diameter = std::max({(t.a - t.b).norm(), (t.b - t.c).norm(), (t.c - t.a).norm()});
      const double radius = std::max({(t.a - g).norm(), (t.b - g).norm(), (t.c - g).norm()});
      const double distance =
          point_polygon_distance(g, polygon, count, polygon_normal, crosses_plane) - radius;  // lower bound over T
      if (distance <= 0 || diameter > quadrature.refine_ratio * distance) {
        const Vec3d ab = 0.5 * (t.a + t.b), bc = 0.5 * (t.b + t.c), ca = 0.5 * (t.c + t.a);
        const int d = t.depth + 1;
        stack[top++] = {t.a, ab, ca, d};
        stack[top++] = {ab, t.b, bc, d};
        stack[top++] = {ca, bc, t.c, d};
        stack[top++] = {ab, bc, ca, d};
        continue;
      }
    }
    // A leaf: the interior 3-point rule (barycentrics (2/3, 1/6, 1/6) and permutations), weighted
    // by the leaf's share of the receiver's area (1/4 per level of midpoint subdivision).
    const double weight = std::ldexp(1.0 / 3.0, -2 * t.depth);
    constexpr double kMajor = 2.0 / 3.0, kMinor = 1.0 / 6.0;
    const Vec3d points[3] = {kMajor * t.a + kMinor * (t.b + t.c), kMajor * t.b + kMinor * (t.a + t.c),
                             kMajor * t.c + kMinor * (t.a + t.b)};
    for (const Vec3d& x : points) {
      if (polygon_normal.dot(x - s0) <= in_plane) continue;  // a one-sided source lights only its front
      sum += weight * polygon_vector_form_factor(x, polygon, count);
      ++evaluated;
    }
  }
  if (evaluations) *evaluations = evaluated;
  return sum;
}

}  // namespace facerad
