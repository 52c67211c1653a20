// Input the paper does not consider: non-manifold edges, flipped faces, several components,
// degenerate faces. The result must be a valid forest with enclosing boxes, and the dual graph
// must do what dual_graph.h documents.
#include <gtest/gtest.h>

#include "cluster/partition_quality.h"
#include "cluster_checks.h"
#include "test_meshes.h"

namespace facerad {
namespace {

using test::cluster;

struct MessyMesh {
  TriangleMesh mesh;
  uint32_t flipped = 0, fin = 0, duplicate = 0, lonely = 0;
};

// A 6x6-quad grid on z = 0 with: one interior face flipped; a fin standing on an interior edge
// (that edge then has three faces); a collinear and a repeated-vertex degenerate face on the
// grid's border; a duplicate of a border face; plus a cube and a lone triangle as other components.
MessyMesh make_messy_mesh() {
  MessyMesh m;
  m.mesh = test::make_height_field(6, 6, 0, 6, 0, 6, [](float, float) { return 0.0f; });
  TriangleMesh& mesh = m.mesh;
  auto v = [](int i, int j) { return uint32_t(j * 7 + i); };
  m.flipped = 2 * (3 * 6 + 3);  // quad (3,3), first triangle
  std::swap(mesh.indices[3 * m.flipped + 1], mesh.indices[3 * m.flipped + 2]);
  auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
    mesh.indices.insert(mesh.indices.end(), {a, b, c});
    mesh.material.push_back(0);
    mesh.object.push_back(0);
    mesh.source_face.push_back(uint32_t(mesh.source_face.size()));
    return uint32_t(mesh.material.size() - 1);
  };
  // Fin on the interior edge (1,1)-(2,2) (the diagonal of quad (1,1)), apex above it.
  mesh.positions.emplace_back(1.5f, 1.5f, 2.0f);
  m.fin = add(v(1, 1), v(2, 2), uint32_t(mesh.positions.size() - 1));
  add(v(2, 0), v(1, 0), v(0, 0));  // collinear, along the bottom border (wound against the grid's border faces)
  add(v(4, 6), v(4, 6), v(5, 6));  // repeated vertex on the top border
  // Duplicate of quad (5,0)'s second triangle.
  uint32_t t = 2 * 5 + 1;
  m.duplicate = add(mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]);
  TriangleMesh cube = test::make_cube();
  for (Vec3f& p : cube.positions) p += Vec3f(10, 0, 0);
  test::append_mesh(mesh, cube);
  TriangleMesh lone = test::make_mesh({Vec3f(0, 10, 0), Vec3f(1, 10, 0), Vec3f(0, 11, 0)}, {0, 1, 2});
  test::append_mesh(mesh, lone);
  m.lonely = uint32_t(mesh.triangle_count() - 1);
  return m;
}

TEST(ClusterRobustness, MessyInputGivesAValidForest) {
  MessyMesh m = make_messy_mesh();
  for (double shape : {1.0, 0.0}) {
    ClusterOptions options;
    options.shape_bias = shape;
    ClusterStats stats;
    ClusterTree tree = cluster(m.mesh, options, &stats);
    test::expect_valid_forest(tree, m.mesh);
    test::expect_enclosing_boxes(tree, m.mesh);
    for (size_t k : {1u, 3u, 5u, 10u, 40u, 100u}) test::expect_valid_partition(tree, m.mesh, k);
    // The fin's only shared edge is non-manifold and its other two edges are open: it is a
    // tree of its own, as is the lone triangle.
    EXPECT_EQ(tree.parent[m.fin], kInvalidIndex);
    EXPECT_EQ(tree.parent[m.lonely], kInvalidIndex);
    EXPECT_GE(stats.non_manifold_edges_skipped, 1u);
    // The flipped face keeps its three dual edges (orientation conflicts, still neighbours).
    EXPECT_EQ(stats.orientation_conflict_edges, 3u);
    EXPECT_NE(tree.parent[m.flipped], kInvalidIndex);
    PartitionQuality q = measure_partition(tree, tree.partition(10));
    EXPECT_TRUE(std::isfinite(q.mean_irregularity) && std::isfinite(q.rms_plane_distance));
  }
}

TEST(ClusterRobustness, FlippedFaceJoinsItsNeighboursLate) {
  // On a flat grid every merge has Efit = 0; a flipped face brings Edir up to (1 − (−1))²·w/W,
  // so with the shape term off it is merged only after all the consistently oriented faces.
  MessyMesh m = make_messy_mesh();
  TriangleMesh grid = test::make_height_field(6, 6, 0, 6, 0, 6, [](float, float) { return 0.0f; });
  std::swap(grid.indices[3 * m.flipped + 1], grid.indices[3 * m.flipped + 2]);
  ClusterOptions options;
  options.shape_bias = 0;
  ClusterTree tree = cluster(grid, options);
  ASSERT_EQ(tree.roots.size(), 1u);
  EXPECT_EQ(tree.parent[m.flipped], tree.roots[0]);
  EXPECT_GT(tree.plane_normal[tree.roots[0]].vector().z(), 0.99f);  // the majority orientation wins
}

TEST(ClusterRobustness, EmptyAndSingleTriangleMeshes) {
  TriangleMesh empty = test::make_mesh({}, {});
  ClusterTree none = cluster(empty);
  EXPECT_EQ(none.node_count(), 0u);
  EXPECT_TRUE(none.partition(5).empty());
  TriangleMesh one = test::make_mesh({Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0)}, {0, 1, 2});
  ClusterTree single = cluster(one);
  test::expect_valid_forest(single, one);
  EXPECT_EQ(single.partition(3), std::vector<uint32_t>{0});
}

TEST(ClusterRobustness, OnlyDegenerateFaces) {
  TriangleMesh mesh = test::make_mesh({Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(2, 0, 0), Vec3f(3, 0, 0)},
                                      {0, 1, 2, 1, 3, 2, 0, 0, 3});
  ClusterTree tree = cluster(mesh);
  test::expect_valid_forest(tree, mesh);
  test::expect_enclosing_boxes(tree, mesh);
}

}  // namespace
}  // namespace facerad
