// The near-field transfer of a point link (vector_transfer.h, PointLinkPairs): a cluster → cluster
// link whose ends are near takes its direction and gain from its visibility pairs instead of the
// centroid point law. Each case builds the link the way the solver does (points by power on the
// source, by area on the receiver, the solver's ray test), lets a source of uniform radiosity
// B = 1 shine through it with the solver's own gather (gather_link: P⃗ = N_s, remainder
// (A_s − |N_s|)/4), and reads the form factor the receiver's faces get, Σ_f A_f max(0, n_f·Ẽ)/A_s,
// against an independent reference: Howell's closed form, or Lambert's exact polygon form factor
// summed over every pair of faces.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "cluster_form_factors.h"
#include "fcr_test_trees.h"
#include "radiosity/element_hierarchy.h"
#include "radiosity/form_factor.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

struct Estimate {
  double near_field = 0, point_law = 0, near_field_spread = 0;
};

// Mean over `links` independent streams of the delivered form factor with `pairs` pairs per link,
// both laws, and the standard deviation of one near-field link.
Estimate mean_delivered(const Scene& scene, uint32_t so, uint32_t ro, int links, int pairs) {
  const ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  const ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  const uint32_t s = object_root(scene, h, so), r = object_root(scene, h, ro);
  EXPECT_NE(s, kInvalidIndex);
  EXPECT_NE(r, kInvalidIndex);
  Estimate e;
  double square = 0;
  for (int k = 0; k < links; ++k) {
    const double f = delivered_form_factor(h, s, r, solver_link(h, rays, s, r, pairs, uint64_t(k), true));
    e.near_field += f / links;
    square += f * f / links;
  }
  e.point_law = delivered_form_factor(h, s, r, solver_link(h, rays, s, r, pairs, 0, false));
  e.near_field_spread = std::sqrt(std::max(0.0, square - e.near_field * e.near_field));
  return e;
}

TEST(NearFieldPointLink, ParallelSquareClustersOneApartGetHowellsFormFactor) {
  // Two unit squares one apart, each a flat cluster of 32 triangles: F = 0.199825 (Howell C-11).
  // The point law gives 1/(π + 1) = 0.2415 (+21%): the centroids are as near as the squares' size.
  const Scene scene = parallel_unit_squares(1.0f, 4);
  const Estimate e = mean_delivered(scene, 0, 1, 400, 16);  // 16: the solver's near-link ray count
  std::printf("parallel squares: near field %.5f (one link ±%.4f), point law %.5f, exact 0.199825\n", e.near_field,
              e.near_field_spread, e.point_law);
  // Measured 0.19910 (−0.36%), one link ±0.023. 1.5%: the mean of 400 links has a standard
  // error of 0.6% (the streams are fixed, so the figure is reproducible, but another seed set
  // could move it that much), and the kernel's regularisation 1/(π d² + A_s/256) lowers it by at
  // most 0.12% (d ≥ 1). The point law's +21% fails it 14-fold.
  EXPECT_NEAR(e.near_field / 0.199825, 1.0, 0.015);
  EXPECT_GT(e.point_law / 0.199825, 1.15);  // what the near-field law replaces
}

TEST(NearFieldPointLink, FacingSpheresGetTheExactFormFactorWhereThePointLawIsLow) {
  // Two closed spheres of radius 0.5, centres 1.2 apart (a 0.2 gap), as two clusters: the convex
  // case of a curved object's light from itself. The point law reads both from their centres,
  // 1.2 apart, where the facing faces are 0.2 apart.
  Scene scene;
  const uint32_t m = add_material(scene, "grey", Rgb::Constant(0.5f), Rgb::Zero());
  for (int k = 0; k < 2; ++k) {
    SurfaceMesh sphere = make_sphere(SphereShape{}, 6);
    for (Vec3f& p : sphere.positions) p.x() += 1.2f * float(k);
    add_surface_mesh(scene, k == 0 ? "a" : "b", sphere, m);
  }
  const ClusterTree tree = balanced_cluster_tree(scene);
  const ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  const double exact = exact_form_factor(h, object_root(scene, h, 0), object_root(scene, h, 1));
  // 64 pairs (the most a link takes) and 2000 links: only 6.6% of the pairs of two spheres face
  // each other (one in 16 pairs on average), so one 16-pair link is ±180% and 400 of them ±9%.
  const Estimate e = mean_delivered(scene, 0, 1, 2000, 64);
  std::printf("spheres 0.2 apart (%u faces each): near field %.5f (one link ±%.4f), point law %.5f, exact %.5f\n",
              scene.objects[0].triangle_count, e.near_field, e.near_field_spread, e.point_law, exact);
  // Measured 0.0452 against the exact 0.0479 (−5.7%, one link ±0.055), the point law 0.0255
  // (−47%). 10%: the mean of 2000 links has a standard error of 2.6% of it, and R̂_r, estimated at
  // the same receiver points as F̂ (vector_transfer.h), is correlated with it, which biases their
  // ratio low by a few percent at one facing pair in 16; 10% still fails the point law 4-fold.
  EXPECT_NEAR(e.near_field / exact, 1.0, 0.10);
  EXPECT_LT(e.point_law / exact, 0.6);  // what the near-field law replaces
}

}  // namespace
}  // namespace facerad::test
