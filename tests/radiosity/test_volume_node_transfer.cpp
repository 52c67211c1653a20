// The transfer of a point link out of a VOLUME node (element_hierarchy.h: a BVH node over cluster
// roots, a bag of objects) with V = 1, through the solver's own make_link and gather_link, against
// the exact unoccluded form factor: Lambert's polygon formula summed over every pair of faces.
// The scene: a cloud of small quads of random orientation, each its own object (so the BVH over
// them is all volume nodes), above a floor.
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
#include "radiosity_test_scenes.h"
#include "radiosity/visibility.h"

namespace facerad::test {
namespace {

struct Cloud {
  Scene scene;
  uint32_t floor = 0;
};

// k quads of side q, centres uniform in a cube of side l centred at height z, random normals;
// under them a floor of side f (128 triangles, one cluster).
Cloud quad_cloud(int k, float q, float l, float z, float f, uint64_t seed) {
  Cloud c;
  const uint32_t m = add_material(c.scene, "grey", Rgb::Constant(0.5f), Rgb::Zero());
  Pcg32 rng(seed, 3);
  for (int i = 0; i < k; ++i) {
    const Vec3f p(l * (rng.next_float() - 0.5f), l * (rng.next_float() - 0.5f), z + l * (rng.next_float() - 0.5f));
    const Vec3f n = Vec3f(rng.next_float() * 2 - 1, rng.next_float() * 2 - 1, rng.next_float() * 2 - 1).normalized();
    const Vec3f u = 0.5f * q * n.cross(std::abs(n.x()) < 0.9f ? Vec3f(1, 0, 0) : Vec3f(0, 1, 0)).normalized();
    const Vec3f v = n.cross(u);
    add_quad(c.scene, "quad", p - u - v, p + u - v, p + u + v, p - u + v, m, 1);
  }
  c.floor = add_quad(c.scene, "floor", Vec3f(-f / 2, -f / 2, 0), Vec3f(f / 2, -f / 2, 0), Vec3f(f / 2, f / 2, 0),
                     Vec3f(-f / 2, f / 2, 0), m, 8);
  return c;
}

// delivered / exact for the link from the largest volume node of quads alone (the BVH puts the
// floor's cluster in with half of them) to the floor.
double cloud_ratio(float q, float z, float* source_area = nullptr, float* distance_over_radius = nullptr) {
  const Cloud c = quad_cloud(64, q, 1.0f, z, 0.5f, 1);
  const ClusterTree tree = balanced_cluster_tree(c.scene);
  const ElementHierarchy h = build_element_hierarchy(c.scene, tree, {});
  uint32_t s = kInvalidIndex, r = kInvalidIndex;
  for (uint32_t e = 0; e < h.element_count(); ++e) {
    if (h.kind[e] == ElementKind::kCluster && h.face_total[e] == c.scene.objects[c.floor].triangle_count &&
        c.scene.mesh.object[h.face_order[h.first_face[e]]] == c.floor)
      r = e;
    if (h.kind[e] == ElementKind::kVolume && (s == kInvalidIndex || h.face_total[e] > h.face_total[s])) {
      bool quads = true;
      for (uint32_t i = h.first_face[e]; i < h.first_face[e] + h.face_total[e]; ++i)
        quads &= c.scene.mesh.object[h.face_order[i]] != c.floor;
      if (quads) s = e;
    }
  }
  EXPECT_NE(s, kInvalidIndex);
  EXPECT_NE(r, kInvalidIndex);
  if (s == kInvalidIndex || r == kInvalidIndex) return 0.0;
  if (source_area) *source_area = h.moments[s].area_m2;
  if (distance_over_radius) *distance_over_radius = (h.centroid[s] - h.centroid[r]).norm() / h.bounding_radius[s];
  return delivered_form_factor(h, s, r, make_link(h, s, r, 1.0f, nullptr)) / exact_form_factor(h, s, r, 3);
}

TEST(VolumeNodeTransfer, ACloudOfQuadsDeliversItsExactFormFactorWhateverItsArea) {
  // The node's 33 quads (66 faces; the cloud's 64 fill a 1 m cube 1.5 or 3 m above a 0.5 m floor) lie outside its
  // bounding sphere (r/R_s 1.25, 2.3). Quads of side 0.08 (A_s 0.21) and 0.35 (A_s 4.0): the exact
  // form factor per unit area barely depends on the quads' size, and the link's should not either.
  // Measured (delivered / exact): side 0.08: 1.010 / 0.945; side 0.35: 0.926 / 0.921, where the
  // point law's old regularising A_s (instead of the projected area, vector_transfer.h
  // point_law_area) gave 0.710 / 0.843. 10%: the vector model's own error for this cloud's
  // orientations is −5.5% at 3 m (small quads, where the regularising area is immaterial), and
  // the disc term A_p/(π r² + A_p) of the projected area A_p ≈ 1.0 m² is −3..−10% at these
  // distances; the old law fails it at both.
  for (const float z : {1.5f, 3.0f}) {
    float area = 0, reach = 0;
    const double small = cloud_ratio(0.08f, z), large = cloud_ratio(0.35f, z, &area, &reach);
    std::printf("cloud %.1f m up (r/R_s %.2f): delivered / exact: quads 0.08: %.3f, quads 0.35 (A_s %.2f): %.3f\n", z,
                reach, small, area, large);
    EXPECT_GT(reach, 1.0f) << "the receiver must lie outside the node's bounding sphere";
    EXPECT_NEAR(small, 1.0, 0.10);
    EXPECT_NEAR(large, 1.0, 0.10);
  }
}

}  // namespace
}  // namespace facerad::test
