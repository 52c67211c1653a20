// The face cluster hierarchy against what geometry guarantees.
#include <gtest/gtest.h>

#include <map>

#include "cluster/cluster_boxes.h"
#include "cluster/partition_quality.h"
#include "cluster_checks.h"
#include "test_meshes.h"

namespace facerad {
namespace {

using test::cluster;

TEST(ClusterTree, CubeSixClustersAreItsSides) {
  TriangleMesh cube = test::make_cube();
  ClusterTree tree = cluster(cube);
  test::expect_valid_forest(tree, cube);
  ASSERT_EQ(tree.roots.size(), 1u);
  std::vector<uint32_t> sides = tree.partition(6);
  ASSERT_EQ(sides.size(), 6u);
  std::vector<uint32_t> ids = tree.face_ids_of(sides);
  std::map<uint32_t, std::vector<uint32_t>> members;
  for (uint32_t t = 0; t < 12; ++t) members[ids[t]].push_back(t);
  for (auto& [id, faces] : members) {
    ASSERT_EQ(faces.size(), 2u);
    // Both triangles of one side (make_cube emits a side's two triangles consecutively).
    EXPECT_EQ(faces[0] / 2, faces[1] / 2);
    uint32_t node = sides[id];
    Vec3f outward = cube.normal(faces[0]);
    // Exact plane through exact corners: only float round-off separates them.
    EXPECT_GT(tree.plane_normal[node].vector().dot(outward), 1 - 1e-6f);
    EXPECT_LT(tree.fit_error[node], 1e-12f);
    // The plane passes through the side's corners.
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(tree.plane_normal[node].vector().dot(cube.corner(faces[0], c)) + tree.plane_d[node], 0.0f, 1e-6f);
    EXPECT_NEAR(tree.area[node], 1.0f, 1e-6f);
    EXPECT_NEAR(tree.perimeter[node], 4.0f, 1e-5f);  // the shared diagonal is interior
  }
  test::expect_enclosing_boxes(tree, cube);
}

TEST(ClusterTree, PartitionsAreValidAndEdgeConnected) {
  TriangleMesh sphere = test::make_sphere(3);  // 1280 triangles
  TriangleMesh two = test::make_paraboloid();
  test::append_mesh(two, test::make_cube());   // two components
  for (const TriangleMesh* mesh : {&sphere, &two}) {
    ClusterTree tree = cluster(*mesh);
    test::expect_valid_forest(tree, *mesh);
    for (size_t k : {size_t(1), size_t(2), size_t(3), size_t(7), size_t(50), size_t(333), mesh->triangle_count() - 1,
                     mesh->triangle_count(), mesh->triangle_count() + 5})
      test::expect_valid_partition(tree, *mesh, k);
  }
}

TEST(ClusterTree, BoxesContainVerticesAndChildren) {
  TriangleMesh sphere = test::make_sphere(4, 0.2f);  // 5120 triangles
  // A small exact limit forces conservative merged boxes over most of the tree.
  for (uint32_t exact : {1u, 16u, 256u}) {
    ClusterOptions options;
    options.exact_box_faces = exact;
    ClusterTree tree = cluster(sphere, options);
    test::expect_enclosing_boxes(tree, sphere);
    // The frame is the fit's: third axis = plane normal, orthonormal.
    for (uint32_t i = 0; i < tree.node_count(); ++i) {
      const Mat3f a = tree.obb[i].axes();
      ASSERT_LT((a.transpose() * a - Mat3f::Identity()).norm(), 1e-5f);
      ASSERT_GT(a.col(2).dot(tree.plane_normal[i].vector()), 1 - 1e-5f);
    }
    BoxTightness tight = measure_box_tightness(tree, sphere, options);
    EXPECT_LE(tight.mean_volume_ratio, 1.0 + 1e-6);  // exact extents never exceed an enclosing box
    EXPECT_GT(tight.min_extent_ratio, 0.0);
  }
}

TEST(ClusterTree, ScaleAndTranslationDoNotChangeTheHierarchy) {
  // Coordinates are multiples of 2^-14 below 2 in magnitude (15 significant bits), so ×1000 (10
  // bits) and + (37.5, −12.25, 3) are exact in float: any difference would be the algorithm's.
  TriangleMesh base = test::make_sphere(4, 0.15f, 14);
  TriangleMesh scaled = base, moved = base;
  for (Vec3f& p : scaled.positions) p *= 1000.0f;
  for (Vec3f& p : moved.positions) p += Vec3f(37.5f, -12.25f, 3.0f);
  for (size_t i = 0; i < base.positions.size(); ++i) {
    ASSERT_EQ((scaled.positions[i] / 1000.0f), base.positions[i]);
    ASSERT_EQ((moved.positions[i] - Vec3f(37.5f, -12.25f, 3.0f)), base.positions[i]);
  }
  ClusterTree a = cluster(base), b = cluster(scaled), c = cluster(moved);
  ASSERT_EQ(a.node_count(), b.node_count());
  ASSERT_EQ(a.node_count(), c.node_count());
  EXPECT_EQ(a.children, b.children);  // same merge order
  EXPECT_EQ(a.children, c.children);
  EXPECT_EQ(a.cost, b.cost);          // the cost is dimensionless
  EXPECT_EQ(a.cost, c.cost);
  for (uint32_t i = 0; i < a.node_count(); ++i) {
    EXPECT_NEAR(b.area[i], 1e6f * a.area[i], 1e-5f * b.area[i]);
    EXPECT_EQ(a.plane_normal[i], c.plane_normal[i]);
  }
}

TEST(ClusterTree, ShapeBiasLowersIrregularityOnACurvedMesh) {
  TriangleMesh sphere = test::make_sphere(5, 0.2f);  // 20480 triangles
  ClusterOptions no_shape;
  no_shape.shape_bias = 0;
  PartitionQuality with = measure_partition(cluster(sphere), cluster(sphere).partition(1000));
  ClusterTree flat = cluster(sphere, no_shape);
  PartitionQuality without = measure_partition(flat, flat.partition(1000));
  // The penalty targets γ directly; on a smooth surface, where Efit and Edir barely distinguish
  // neighbours, it should cut mean irregularity clearly (the paper's figure 5). 20% is far above
  // the run-to-run noise of zero (the algorithm is deterministic) and well below what we see.
  EXPECT_LT(with.mean_irregularity, 0.8 * without.mean_irregularity)
      << with.mean_irregularity << " vs " << without.mean_irregularity;
  EXPECT_LT(with.max_irregularity, without.max_irregularity);
}

TEST(ClusterTree, ParaboloidClustersFitTheSurface) {
  // z = x² + y²: over a patch of horizontal radius R around its centroid the surface leaves its
  // tangent plane by at most R² (the Hessian is 2I), and the orthogonal distance to the best
  // plane is at most the vertical distance to any plane, so every cluster's RMS plane distance
  // is bounded by R² whatever the algorithm did; a wrong normal or offset would break it.
  TriangleMesh mesh = test::make_paraboloid();
  ASSERT_EQ(mesh.triangle_count(), 1920u);
  ClusterTree tree = cluster(mesh);
  for (size_t k : {16u, 64u, 256u}) {
    std::vector<uint32_t> clusters = tree.partition(k);
    double worst_ratio = 0;
    for (uint32_t node : clusters) {
      Vec2f centroid = Vec2f::Zero();
      float weight = 0;
      for (uint32_t j = tree.first_face[node]; j < tree.first_face[node] + tree.face_total[node]; ++j) {
        uint32_t t = tree.face_order[j];
        centroid += mesh.area(t) * mesh.centroid(t).head<2>();
        weight += mesh.area(t);
      }
      centroid /= weight;
      float radius = 0;
      for (uint32_t j = tree.first_face[node]; j < tree.first_face[node] + tree.face_total[node]; ++j)
        for (int c = 0; c < 3; ++c)
          radius = std::max(radius, (mesh.corner(tree.face_order[j], c).head<2>() - centroid).norm());
      double rms = std::sqrt(tree.fit_error[node]);
      worst_ratio = std::max(worst_ratio, rms / (radius * radius));
      EXPECT_LE(rms, radius * radius * 1.0001 + 1e-6) << "K=" << k << " node " << node;
      EXPECT_GT(tree.plane_normal[node].vector().z(), 0.0f);  // fronts face +z
    }
    // Best planes do much better than the bound: a paraboloid patch's RMS deviation from its
    // best plane is a fraction (~0.3 for a disc: RMS of r² − mean about the mean) of R².
    EXPECT_LT(worst_ratio, 0.5) << "K=" << k;
  }
  // "Small Efit": with 64 clusters the surface stays within 1% of the model size of its planes.
  PartitionQuality q = measure_partition(tree, tree.partition(64));
  EXPECT_LT(q.rms_plane_distance, 0.01 * 2.0);
}

TEST(ClusterTree, DefaultCostGivesBalancedClusters) {
  // The literal paper cost lets one compact cluster swallow its neighbours (cluster_cost.h);
  // the default must not. On the paraboloid at K = 64 (30 faces per cluster on average) we ask
  // that no cluster hold more than 5x the mean, and we record that the literal cost fails that.
  TriangleMesh mesh = test::make_paraboloid();
  auto largest_share = [&](const ClusterOptions& options) {
    ClusterTree tree = cluster(mesh, options);
    uint32_t largest = 0;
    for (uint32_t node : tree.partition(64)) largest = std::max(largest, tree.face_total[node]);
    return double(largest) / (double(mesh.triangle_count()) / 64.0);
  };
  EXPECT_LT(largest_share({}), 5.0);
  ClusterOptions paper;
  paper.cost = ClusterOptions::Cost::kPaper;
  EXPECT_GT(largest_share(paper), 5.0);
}

TEST(ClusterTree, LazyAndIndexedHeapsBuildTheSameHierarchy) {
  TriangleMesh sphere = test::make_sphere(4);
  ClusterOptions indexed;
  indexed.heap = ClusterOptions::Heap::kIndexed;
  ClusterStats lazy_stats, indexed_stats;
  ClusterTree a = cluster(sphere, {}, &lazy_stats), b = cluster(sphere, indexed, &indexed_stats);
  EXPECT_EQ(a.children, b.children);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(lazy_stats.contractions, sphere.triangle_count() - 1);
  EXPECT_GT(lazy_stats.stale_pops, 0u);
  EXPECT_EQ(indexed_stats.stale_pops, 0u);
  // The lazy heap defers most re-evaluations under a lower bound (cluster_cost.h); the indexed
  // heap evaluates every cost at once. An invalid bound would pop an edge out of order and the
  // trees would differ.
  EXPECT_GT(lazy_stats.cost_bounds, 0u);
  EXPECT_LT(lazy_stats.cost_evaluations, indexed_stats.cost_evaluations);
  // The lazy discipline on LazyHeap instead of the (default) bucket queue: the same pop order.
  ClusterOptions on_heap;
  on_heap.bucket_queue = false;
  ClusterTree c = cluster(sphere, on_heap);
  EXPECT_EQ(a.children, c.children);
  EXPECT_EQ(a.cost, c.cost);
}

TEST(ClusterTree, DeferredCostsKeepTheGreedyOrderForEveryCostVariant) {
  // The bound must hold for every term mix: fit-dominated (no shape, no direction), direction
  // only, the paper's literal cost (negative shape terms), a bumpy mesh, a mesh with flat sides
  // (Efit exactly 0) and a hostile mix of components.
  TriangleMesh bumpy = test::make_sphere(3, 0.3f);
  TriangleMesh mixed = test::make_paraboloid();
  test::append_mesh(mixed, test::make_cube());
  std::vector<ClusterOptions> variants(5);
  variants[1].shape_bias = 0;
  variants[2].shape_bias = 0;
  variants[2].dir_bias = 0;
  variants[3].cost = ClusterOptions::Cost::kPaper;
  variants[4].dir_bias = 10;
  variants[4].shape_bias = 0.1;
  for (const TriangleMesh* mesh : {&bumpy, &mixed}) {
    for (size_t v = 0; v < variants.size(); ++v) {
      ClusterOptions indexed = variants[v];
      indexed.heap = ClusterOptions::Heap::kIndexed;
      ClusterTree a = cluster(*mesh, variants[v]), b = cluster(*mesh, indexed);
      EXPECT_EQ(a.children, b.children) << "variant " << v;
      EXPECT_EQ(a.cost, b.cost) << "variant " << v;
    }
  }
}

TEST(ClusterTree, PartitionFollowsTheGreedyOrder) {
  // partition(K) is the state after n − K contractions: going from K to K − 1 merges exactly
  // the two children of node face_count + (n − K).
  TriangleMesh mesh = test::make_sphere(2);
  ClusterTree tree = cluster(mesh);
  const size_t n = mesh.triangle_count();
  for (size_t k = n; k > 1; --k) {
    std::vector<uint32_t> before = tree.partition(k), after = tree.partition(k - 1);
    uint32_t formed = uint32_t(n + (n - k));
    ASSERT_EQ(after.size() + 1, before.size());
    EXPECT_TRUE(std::find(after.begin(), after.end(), formed) != after.end());
    EXPECT_TRUE(std::find(before.begin(), before.end(), tree.children[formed][0]) != before.end());
    EXPECT_TRUE(std::find(before.begin(), before.end(), tree.children[formed][1]) != before.end());
  }
}

}  // namespace
}  // namespace facerad
