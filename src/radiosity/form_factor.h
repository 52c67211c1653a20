// Analytic form factors (Lambert / Hottel): the exact unoccluded vector form factor of a planar
// polygon seen from a point. Used for near links, and as the independent reference in tests.
#pragma once
#include <array>

#include "scene/math.h"

namespace facerad {

// Vector form factor Φ of the polygon (vertices in order) seen from the point x (Lambert 1760):
//   Φ = −(1 / 2π) Σ_i θ_i · (u_i × u_{i+1}) / |u_i × u_{i+1}|,  u_i = (v_i − x)/|v_i − x|,  θ_i = angle(u_i, u_{i+1}).
// Sign convention (checked in tests): when the polygon's front (counter-clockwise) side faces x,
// Φ points from x toward the polygon, so a receiver at x with unit normal n has the unoccluded
// point-to-polygon form factor F = n·Φ (valid when the polygon lies wholly above x's tangent
// plane; clip it otherwise). A unit square one unit above x, centred: |Φ| = 0.239456.
Vec3d polygon_vector_form_factor(const Vec3d& x, const Vec3d* vertices, int count);

// Point-to-polygon form factor for receiver normal n (may be negative if the polygon is behind).
inline double point_polygon_form_factor(const Vec3d& x, const Vec3d& n, const Vec3d* vertices, int count) {
  return n.dot(polygon_vector_form_factor(x, vertices, count));
}

// The mean over a receiver triangle of the vector form factor Φ of a convex planar polygon, whose
// front faces `polygon_normal`; receiver points within `in_plane` of the polygon's plane or behind
// it see nothing of it (a one-sided source). Callers clip the polygon to the receiver's front
// half-space first (see make_link). A ×|A_r| this is the exact receiver-to-polygon vector form
// factor, so A_r·(n_r·mean) = A_s·F(s → r) (reciprocity) and, over receivers that tile a plane,
// their sum never exceeds A_s: the energy bound a near link must keep.
//
// Why adaptive: 1 mm from a source, Φ(x) is a step (F ≈ 1 above the source, ≈ 0 a few mm past its
// edge), and a fixed 3-point rule over a receiver triangle of a few cm straddling the edge gets
// its mean badly wrong, in either direction (a lamp 1 mm under a ceiling: see
// test_fcr_near_contact.cpp). Φ is analytic away from the polygon, and its derivatives at x scale
// as 1/dist(x, ∂polygon)^k (or 1/dist(x, polygon) where the receiver crosses the polygon's
// plane, across which a one-sided source's Φ jumps). So a sub-triangle T of diameter D whose
// distance δ from that set satisfies D ≤ κ·δ sees a smooth integrand over its own scale, where
// the 3-point rule (exact for quadratics) errs by O((D/δ)³) of the local value; T is split into
// its 4 midpoint children otherwise. Sub-triangles near the set have D ~ κ·dist, so the leaves
// form dyadic shells around it: about 2·L/(κ²·h) leaves for a receiver of size L a height h
// from a source edge (L = 5 cm, h = 1 mm, κ = 1: ~100 leaves, 300 evaluations; fewer at the default κ = 4), and a single one
// (the old rule) wherever the source is farther than the receiver's size. max_depth caps the
// recursion where δ → 0 (a receiver touching the source: a shared edge), at 4^depth leaves at most.
struct AdaptiveQuadrature {
  // The defaults are make_link's near-link rule (measurements in vector_transfer.cpp).
  double refine_ratio = 4.0;  // κ: a sub-triangle is a leaf once its diameter ≤ κ × its distance δ
  int max_depth = 4;
};

Vec3d triangle_mean_vector_form_factor(const std::array<Vec3d, 3>& receiver, const Vec3d* polygon, int count,
                                       const Vec3d& polygon_normal, double in_plane,
                                       const AdaptiveQuadrature& quadrature = {}, int* evaluations = nullptr);

}  // namespace facerad
