// Structural checks every hierarchy must pass, shared by the cluster tests.
#pragma once
#include <gtest/gtest.h>

#include <numeric>

#include "cluster/dual_graph.h"
#include "cluster/face_clustering.h"
#include "scene/mesh_topology.h"

namespace facerad::test {

inline ClusterTree cluster(const TriangleMesh& mesh, const ClusterOptions& options = {},
                           ClusterStats* stats = nullptr) {
  return build_cluster_tree(mesh, build_topology(mesh), options, stats);
}

// Union-find components of the dual graph (the forest must have one tree per component).
inline size_t dual_components(const TriangleMesh& mesh) {
  DualGraph g = build_dual_graph(mesh, build_topology(mesh), ModelFrame::of(mesh));
  std::vector<uint32_t> parent(mesh.triangle_count());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  size_t components = mesh.triangle_count();
  for (auto [a, b] : g.faces) {
    uint32_t ra = find(a), rb = find(b);
    if (ra != rb) {
      parent[ra] = rb;
      --components;
    }
  }
  return components;
}

// A binary forest over the faces with consistent links, contiguous face ranges that nest, and
// finite geometry everywhere.
inline void expect_valid_forest(const ClusterTree& tree, const TriangleMesh& mesh) {
  const size_t n = mesh.triangle_count();
  ASSERT_EQ(tree.face_count, n);
  const size_t nodes = tree.node_count();
  ASSERT_EQ(nodes, 2 * n - tree.roots.size());
  EXPECT_EQ(tree.roots.size(), dual_components(mesh));
  for (auto* v : {&tree.first_face, &tree.face_total}) ASSERT_EQ(v->size(), nodes);
  ASSERT_EQ(tree.obb.size(), nodes);
  ASSERT_EQ(tree.aabb.size(), nodes);
  size_t roots = 0;
  for (uint32_t i = 0; i < nodes; ++i) {
    if (tree.parent[i] == kInvalidIndex) {
      ++roots;
    } else {
      ASSERT_GT(tree.parent[i], i);
      auto c = tree.children[tree.parent[i]];
      ASSERT_TRUE(c[0] == i || c[1] == i);
    }
    if (tree.is_leaf(i)) {
      EXPECT_EQ(tree.children[i][0], kInvalidIndex);
      EXPECT_EQ(tree.step(i), kInvalidIndex);
      EXPECT_EQ(tree.face_total[i], 1u);
      EXPECT_EQ(tree.face_order[tree.first_face[i]], i);
    } else {
      EXPECT_EQ(tree.step(i), i - n);
      auto [c0, c1] = tree.children[i];
      ASSERT_LT(c0, i);
      ASSERT_LT(c1, i);
      EXPECT_EQ(tree.parent[c0], i);
      EXPECT_EQ(tree.parent[c1], i);
      EXPECT_EQ(tree.face_total[i], tree.face_total[c0] + tree.face_total[c1]);
      EXPECT_EQ(tree.first_face[c0], tree.first_face[i]);
      EXPECT_EQ(tree.first_face[c1], tree.first_face[i] + tree.face_total[c0]);
      EXPECT_NEAR(tree.area[i], tree.area[c0] + tree.area[c1], 1e-5f * tree.area[i] + 1e-30f);
    }
    EXPECT_TRUE(tree.plane_normal[i].vector().allFinite());
    EXPECT_NEAR(tree.plane_normal[i].vector().norm(), 1.0f, 1e-5f);
    EXPECT_TRUE(std::isfinite(tree.plane_d[i]));
    EXPECT_TRUE(std::isfinite(tree.cost[i]));
    EXPECT_TRUE(tree.obb[i].center.allFinite() && tree.obb[i].half_extent.allFinite());
  }
  EXPECT_EQ(roots, tree.roots.size());
  std::vector<uint32_t> seen(n, 0);
  for (uint32_t f : tree.face_order) {
    ASSERT_LT(f, n);
    ++seen[f];
  }
  for (uint32_t s : seen) ASSERT_EQ(s, 1u);
}

// partition(K): a partition of all faces into K edge-connected clusters (K clamped to what the
// components allow).
inline void expect_valid_partition(const ClusterTree& tree, const TriangleMesh& mesh, size_t k) {
  std::vector<uint32_t> clusters = tree.partition(k);
  const size_t n = mesh.triangle_count();
  size_t expected = std::clamp(k, tree.roots.size(), n);
  ASSERT_EQ(clusters.size(), expected) << "K = " << k;
  std::vector<uint32_t> ids = tree.partition_face_ids(k);
  ASSERT_EQ(ids.size(), n);
  std::vector<size_t> count(clusters.size(), 0);
  for (uint32_t id : ids) {
    ASSERT_LT(id, clusters.size());
    ++count[id];
  }
  for (size_t c = 0; c < clusters.size(); ++c) EXPECT_EQ(count[c], tree.face_total[clusters[c]]);
  // Edge-connected: flood each cluster through dual edges between its own faces.
  DualGraph g = build_dual_graph(mesh, build_topology(mesh), ModelFrame::of(mesh));
  std::vector<std::vector<uint32_t>> adjacent(n);
  for (auto [a, b] : g.faces)
    if (ids[a] == ids[b]) {
      adjacent[a].push_back(b);
      adjacent[b].push_back(a);
    }
  std::vector<char> reached(n, 0);
  for (size_t c = 0; c < clusters.size(); ++c) {
    uint32_t start = tree.face_order[tree.first_face[clusters[c]]];
    std::vector<uint32_t> stack = {start};
    reached[start] = 1;
    size_t size = 0;
    while (!stack.empty()) {
      uint32_t f = stack.back();
      stack.pop_back();
      ++size;
      for (uint32_t g2 : adjacent[f])
        if (!reached[g2]) {
          reached[g2] = 1;
          stack.push_back(g2);
        }
    }
    EXPECT_EQ(size, count[c]) << "cluster " << c << " of K = " << k << " is not edge-connected";
  }
}

// Every node's boxes contain every vertex of its faces (no tolerance: the boxes are padded for
// float round-off by construction), and AABBs nest.
inline void expect_enclosing_boxes(const ClusterTree& tree, const TriangleMesh& mesh) {
  for (uint32_t i = 0; i < tree.node_count(); ++i) {
    for (uint32_t k = tree.first_face[i]; k < tree.first_face[i] + tree.face_total[i]; ++k) {
      uint32_t t = tree.face_order[k];
      for (int c = 0; c < 3; ++c) {
        const Vec3f& p = mesh.corner(t, c);
        ASSERT_TRUE(tree.obb[i].contains(p)) << "node " << i << " OBB misses a vertex of triangle " << t;
        ASSERT_TRUE(tree.aabb[i].contains(p)) << "node " << i << " AABB misses a vertex of triangle " << t;
      }
    }
    if (!tree.is_leaf(i))
      for (uint32_t child : tree.children[i]) {
        ASSERT_TRUE(tree.aabb[i].contains(tree.aabb[child].lower) && tree.aabb[i].contains(tree.aabb[child].upper));
      }
  }
}

}  // namespace facerad::test
