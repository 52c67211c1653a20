// Volume clusters (radiosity/volume_clustering.h): the tree's invariants, then the face cluster
// solver run on it against physics (furnace) and the path tracer (Cornell box surface means).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/volume_clustering.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

TEST(VolumeClustering, TreeCoversEveryFaceWithNestedRangesAndBoxes) {
  Scene scene = cornell_box();
  const TriangleMesh& mesh = scene.mesh;
  VolumeClusterStats stats;
  const ClusterTree tree = build_volume_cluster_tree(mesh, &stats);
  const uint32_t nf = uint32_t(mesh.triangle_count());
  ASSERT_EQ(tree.face_count, nf);
  ASSERT_EQ(tree.node_count(), 2 * size_t(nf) - 1);  // binary, single-face leaves
  ASSERT_EQ(tree.roots.size(), 1u);
  EXPECT_EQ(tree.face_total[tree.roots[0]], nf);
  // Median splits: depth is ceil(log2 n).
  EXPECT_EQ(stats.depth, uint32_t(std::ceil(std::log2(double(nf)))));
  std::vector<int> seen(nf, 0);
  for (uint32_t f : tree.face_order) seen[f]++;
  for (uint32_t f = 0; f < nf; ++f) ASSERT_EQ(seen[f], 1) << "face " << f;
  double total_area = 0;
  for (uint32_t f = 0; f < nf; ++f) {
    ASSERT_EQ(tree.face_order[tree.first_face[f]], f);
    total_area += tree.area[f];
  }
  EXPECT_NEAR(tree.area[tree.roots[0]], total_area, 1e-4 * total_area);  // float sums of ~70 terms
  for (uint32_t i = nf; i < tree.node_count(); ++i) {
    const auto [l, r] = tree.children[i];
    ASSERT_LT(l, i);  // post-order: the element hierarchy accumulates moments in node order
    ASSERT_LT(r, i);
    EXPECT_EQ(tree.parent[l], i);
    EXPECT_EQ(tree.parent[r], i);
    EXPECT_EQ(tree.first_face[l], tree.first_face[i]);
    EXPECT_EQ(tree.first_face[r], tree.first_face[l] + tree.face_total[l]);
    EXPECT_EQ(tree.face_total[i], tree.face_total[l] + tree.face_total[r]);
    EXPECT_TRUE(std::isinf(tree.fit_error[i])) << "volume clusters must be marked non-planar";
    for (uint32_t k = 0; k < tree.face_total[i]; ++k) {
      const uint32_t f = tree.face_order[tree.first_face[i] + k];
      for (int c = 0; c < 3; ++c) {
        EXPECT_TRUE(tree.obb[i].contains(mesh.corner(f, c), 1e-5f));
        EXPECT_TRUE((mesh.corner(f, c).array() >= tree.aabb[i].lower.array()).all());
        EXPECT_TRUE((mesh.corner(f, c).array() <= tree.aabb[i].upper.array()).all());
      }
    }
  }
}

TEST(VolumeClustering, FurnaceEveryLeafIsEmissionOverOneMinusReflectance) {
  // Closed cube, ρ = 0.5, Eᵉ = 1 W/m²: B = 2 everywhere, which holds only if every receiver's
  // form factors through the volume hierarchy's links sum to 1.
  Scene scene = furnace_cube(0.5f, 1.0f / kPi, 2);
  const ClusterTree tree = build_volume_cluster_tree(scene.mesh);
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = 1e-4;
  const RadiositySolution s = solve_face_cluster_radiosity(scene, tree, rays, options);
  ASSERT_EQ(s.radiosity.size(), scene.mesh.triangle_count());
  double worst = 0.0;
  for (const Rgb& b : s.radiosity)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(double(b[c]) / 2.0 - 1.0));
  std::printf("volume furnace: worst |B/2 - 1| = %.5f (%zu links, %zu elements)\n", worst, s.stats.links,
              s.stats.elements);
  EXPECT_LT(worst, 0.01);  // 1%: the bound for the furnace
  EXPECT_GT(s.stats.links, 0u);
}

// Volume clustering with the isotropic cluster transfer (ClusterTransfer::kIsotropic) on the
// centroid BVH: the baseline of the paper's figure 7, checked like fcr against the path tracer.
TEST(VolumeClustering, CornellSurfaceMeansMatchThePathTracer) {
  Scene scene = cornell_box();
  RayScene rays(scene.mesh);
  const ClusterTree tree = build_volume_cluster_tree(scene.mesh);
  FcrOptions options;
  options.error = 2.5e-4;
  options.cluster_transfer = ClusterTransfer::kIsotropic;
  const RadiositySolution solution = solve_face_cluster_radiosity(scene, tree, rays, options);
  const std::vector<Rgb> got = object_mean_radiance(scene, solution);
  // Measured worst −4.1% (ceiling; fcr −2.7% at a finer ε): the isotropic transfer ignores the
  // orientation of the faces in a cluster, so a volume cluster of the ceiling and a wall radiates
  // as much toward the floor as away from it. The issue asks no bound for the baseline; 5% keeps
  // it honest (the vector transfer on these clusters gave −7.1%).
  expect_surface_means_near(scene, cornell_reference(scene, rays), got, 0.05, "volume");
  std::printf("volume Cornell: %zu links, %zu elements, %zu rays\n", solution.stats.links, solution.stats.elements,
              solution.stats.rays);
}

}  // namespace
}  // namespace facerad::test
