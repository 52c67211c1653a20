// The vector formulation: a coplanar cluster is exactly the sum of its faces; a closed curved
// cluster (P⃗ = 0 at uniform radiosity) is refined by the oracle, never linked as one.
#include <gtest/gtest.h>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/refinement_oracle.h"
#include "radiosity_test_scenes.h"
#include "scene/procedural_mesh.h"

namespace facerad::test {
namespace {

TEST(FcrVectorModel, CoplanarClusterIsExactlyTheSumOfItsFaces) {
  // An emitting 4×4-grid square (32 coplanar triangles, one cluster root): its Pᵉ, vector area
  // and reflectance moment are the faces' sums, and for any irradiance vector the cluster's pull
  // P⃗ = Pᵉ + M·Ẽ equals Σ_f (Eᵉ + ρ n·Ẽ) A_f n_f, the faces' own one-sided radiosities (n·Ẽ > 0).
  Scene scene = parallel_unit_squares(1.0f, 4);
  for (Material& m : scene.materials) m.reflectance = Rgb(0.3f, 0.5f, 0.7f);
  ClusterTree tree = balanced_cluster_tree(scene);
  ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  // Element 0 is the volume node over the two squares; its children are the two roots.
  ASSERT_TRUE(h.has_children(0));
  const uint32_t lower = h.first_child[0] + (h.first_face[h.first_child[0]] == 0 &&
                                                     scene.mesh.object[h.face_order[h.first_face[h.first_child[0]]]] == 0
                                                 ? 0
                                                 : 1);
  ASSERT_EQ(scene.mesh.object[h.face_order[h.first_face[lower]]], 0u);
  ASSERT_EQ(h.face_total[lower], scene.objects[0].triangle_count);
  const Vec3f irradiance(0.2f, -0.1f, 1.3f);
  const ElementMoments& m = h.moments[lower];
  for (int c = 0; c < 3; ++c) {
    Vec3d expected = Vec3d::Zero();
    for (uint32_t t = 0; t < scene.objects[0].triangle_count; ++t) {
      const Vec3f n = scene.mesh.normal(t);
      const Material& mat = scene.material_of(t);
      const double b = mat.emitted_radiosity()[c] + mat.reflectance[c] * std::max(0.0f, n.dot(irradiance));
      expected += (b * scene.mesh.area(t)) * n.cast<double>();
    }
    const Vec3f got = m.emitted_power_vector[c] + m.reflectance_moment[c] * irradiance;
    // Float sums of 32 terms: relative round-off ~1e-6.
    EXPECT_NEAR(got.x(), expected.x(), 1e-5);
    EXPECT_NEAR(got.y(), expected.y(), 1e-5);
    EXPECT_NEAR(got.z(), expected.z(), 1e-5 * std::abs(expected.z()));
  }
  EXPECT_NEAR(m.vector_area.norm(), m.area_m2, 1e-5 * m.area_m2);  // flatness |N|/A = 1
  EXPECT_GT(h.cone[lower].cos_half_angle, 0.9999f);
}

TEST(FcrVectorModel, ClosedSphereClusterIsRefinedNeverLinkedAsOne) {
  // A closed geodesic sphere (320 triangles) under a square light, above a floor. Its root
  // cluster has P⃗ ≈ 0 for any uniform radiosity, so a link to or from it as a whole would lose
  // nearly all its light: the oracle must see the full normal cone and refine.
  Scene scene;
  const uint32_t light = add_material(scene, "light", Rgb::Zero(), Rgb::Constant(1.0f));
  const uint32_t grey = add_material(scene, "grey", Rgb::Constant(0.6f), Rgb::Zero());
  add_quad(scene, "light", {-1, -1, 3}, {-1, 1, 3}, {1, 1, 3}, {1, -1, 3}, light, 1);
  add_quad(scene, "floor", {-2, -2, 0}, {2, -2, 0}, {2, 2, 0}, {-2, 2, 0}, grey, 2);
  SphereShape shape;
  shape.radius_m = 0.5f;
  SurfaceMesh sphere = make_sphere(shape, 4);
  scale_and_translate(sphere, Vec3f::Ones(), Vec3f(0, 0, 1.2f));
  SceneObject o{"sphere", "generated", uint32_t(scene.mesh.triangle_count()), uint32_t(sphere.triangle_count())};
  const uint32_t base = uint32_t(scene.mesh.positions.size());
  scene.mesh.positions.insert(scene.mesh.positions.end(), sphere.positions.begin(), sphere.positions.end());
  for (size_t t = 0; t < sphere.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) scene.mesh.indices.push_back(base + sphere.indices[3 * t + k]);
    scene.mesh.material.push_back(grey);
    scene.mesh.object.push_back(uint32_t(scene.objects.size()));
    scene.mesh.source_face.push_back(uint32_t(t));
  }
  scene.objects.push_back(o);
  ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = 1e-3;
  FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const ElementHierarchy& h = r.hierarchy;
  size_t sphere_links = 0;
  for (const Link& link : r.links) {
    for (uint32_t e : {link.source, link.receiver}) {
      if (h.face_total[e] == 0) continue;
      const bool on_sphere = scene.mesh.object[h.face_order[h.first_face[e]]] == 2;
      if (!on_sphere) continue;
      ++sphere_links;
      // The oracle may link the whole sphere only where the link's error cannot show: into a
      // receiver that reflects nothing (the light, ρ = 0: link_power_bound is 0 there). Any link
      // the sphere gathers light through, or that lights a reflecting surface, must be refined.
      if (h.face_total[e] == o.triangle_count) {
        const uint32_t other = e == link.source ? link.receiver : link.source;
        const bool into_black = e == link.source && h.moments[other].reflectance_area.isZero();
        EXPECT_TRUE(into_black) << "a link " << link.source << " -> " << link.receiver
                                << " uses the whole sphere as one element";
      }
      // Every element of the sphere that carries light has its faces within a cone narrower
      // than a hemisphere or the link is negligible; the whole sphere's cone is the full sphere.
    }
  }
  EXPECT_GT(sphere_links, 0u);
  // And the sphere is lit: its top faces see the light.
  double top = 0;
  for (uint32_t t = o.first_triangle; t < o.first_triangle + o.triangle_count; ++t)
    if (scene.mesh.normal(t).z() > 0.9f) top = std::max(top, double(r.solution.radiosity[t][0]));
  EXPECT_GT(top, 0.1);
}

}  // namespace
}  // namespace facerad::test
