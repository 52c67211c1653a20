// The shared visibility service: exact answers where geometry makes them exact (fully open,
// fully blocked), a binomial bound where it is a fraction, and the samplers' stratification.
#include <gtest/gtest.h>

#include <array>
#include <numeric>

#include "cluster/face_clustering.h"
#include "radiosity/visibility.h"
#include "radiosity_test_scenes.h"
#include "scene/mesh_topology.h"

namespace facerad::test {
namespace {

// Samples by area over one object's triangles (the way a cluster element samples its faces).
std::vector<SurfaceSample> object_samples(const Scene& scene, uint32_t object, size_t count, uint64_t seed) {
  const SceneObject& o = scene.objects[object];
  std::vector<uint32_t> triangles(o.triangle_count);
  std::iota(triangles.begin(), triangles.end(), o.first_triangle);
  std::vector<double> cumulative(triangles.size());
  double sum = 0.0;
  for (size_t k = 0; k < triangles.size(); ++k) cumulative[k] = sum += scene.mesh.area(triangles[k]);
  std::vector<SurfaceSample> out(count);
  Pcg32 rng(link_seed(object, 0, seed), 0);
  sample_triangles_by_area(scene.mesh, triangles, cumulative, 0.0, rng, out);
  return out;
}

float squares_visibility(const Scene& scene, size_t pairs) {
  RayScene rays(scene.mesh);
  auto a = object_samples(scene, 0, pairs, 1);
  auto b = object_samples(scene, 1, pairs, 2);
  return unoccluded_fraction(rays, a, b);
}

TEST(Visibility, UnoccludedPairsAreFullyVisible) {
  // Nothing between the squares: every ray must pass, including the ones that start next to a
  // neighbouring triangle of the same square (the offsets and the ignored faces at work).
  EXPECT_EQ(squares_visibility(parallel_unit_squares(1.0f, 4), 256), 1.0f);
  // Sharing an edge, rays leave at grazing angles near that edge: still nothing may block.
  EXPECT_EQ(squares_visibility(perpendicular_unit_squares(4), 256), 1.0f);
}

TEST(Visibility, BlockerHalfwayBlocksEverything) {
  Scene scene = parallel_unit_squares(1.0f, 2);
  uint32_t m = add_material(scene, "blocker", Rgb::Constant(0.5f), Rgb::Zero());
  // Larger than both squares, so every segment between them crosses it (either side blocks).
  add_quad(scene, "blocker", {-1, -1, 0.5f}, {2, -1, 0.5f}, {2, 2, 0.5f}, {-1, 2, 0.5f}, m, 1);
  EXPECT_EQ(squares_visibility(scene, 256), 0.0f);
}

TEST(Visibility, HalfCoveringBlockerIsAboutHalf) {
  Scene scene = parallel_unit_squares(1.0f, 2);
  uint32_t m = add_material(scene, "blocker", Rgb::Constant(0.5f), Rgb::Zero());
  // Covers x < 0.5 at z = 0.5. A segment from x0 (z = 0) to x1 (z = 1) crosses z = 0.5 at
  // (x0 + x1)/2, which is < 0.5 with probability exactly 1/2 for independent uniform x0, x1.
  add_quad(scene, "blocker", {-1, -1, 0.5f}, {0.5f, -1, 0.5f}, {0.5f, 2, 0.5f}, {-1, 2, 0.5f}, m, 1);
  // 1024 pairs: binomial standard deviation 0.5/√1024 = 0.016 (stratification only lowers it);
  // 0.05 is > 3σ, while a sampler that correlated the two ends (x0 ≈ x1) or a one-sided blocker
  // test would be far off.
  EXPECT_NEAR(squares_visibility(scene, 1024), 0.5f, 0.05f);
}

TEST(Visibility, AreaSamplingIsStratifiedByArea) {
  // Three triangles of areas 1 : 2 : 5 laid out in the plane z = 0.
  TriangleMesh mesh;
  auto add = [&](Vec3f a, Vec3f b, Vec3f c) {
    uint32_t base = uint32_t(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), {a, b, c});
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
    mesh.material.push_back(0);
    mesh.object.push_back(0);
    mesh.source_face.push_back(uint32_t(mesh.source_face.size()));
  };
  add({0, 0, 0}, {2, 0, 0}, {0, 1, 0});
  add({3, 0, 0}, {5, 0, 0}, {3, 2, 0});
  add({6, 0, 0}, {11, 0, 0}, {6, 2, 0});
  std::vector<uint32_t> triangles = {0, 1, 2};
  // A prefix that starts at 7 (as a sub-span of a larger prefix would), to test area_before.
  std::vector<double> cumulative = {8, 10, 15};
  std::vector<SurfaceSample> out(80);
  Pcg32 rng(link_seed(3, 4), 0);
  sample_triangles_by_area(mesh, triangles, cumulative, 7.0, rng, out);
  int count[3] = {0, 0, 0};
  for (const SurfaceSample& s : out) {
    ASSERT_LT(s.triangle, 3u);
    ++count[s.triangle];
    // On its triangle: barycentric inside test in the xy plane (all triangles are right-angled
    // at their first corner, legs along +x and +y).
    Vec3f o = mesh.corner(s.triangle, 0);
    float lx = (mesh.corner(s.triangle, 1) - o).x(), ly = (mesh.corner(s.triangle, 2) - o).y();
    float u = (s.position.x() - o.x()) / lx, v = (s.position.y() - o.y()) / ly;
    EXPECT_GE(u, -1e-6f);
    EXPECT_GE(v, -1e-6f);
    EXPECT_LE(u + v, 1.0f + 1e-5f);
    EXPECT_FLOAT_EQ(s.normal.z(), 1.0f);
  }
  // Stratified over the area, each triangle gets its share of 80 (10, 20, 50) to within one
  // sample at each of its two stratum boundaries.
  EXPECT_NEAR(count[0], 10, 2);
  EXPECT_NEAR(count[1], 20, 2);
  EXPECT_NEAR(count[2], 50, 2);
}

TEST(Visibility, SamplesAreReproduciblePerLink) {
  Scene scene = parallel_unit_squares(1.0f, 2);
  auto a = object_samples(scene, 0, 32, 7);
  auto b = object_samples(scene, 0, 32, 7);
  auto c = object_samples(scene, 0, 32, 8);
  bool all_same = true, any_different = false;
  for (size_t i = 0; i < a.size(); ++i) {
    all_same = all_same && a[i].position == b[i].position;
    any_different = any_different || a[i].position != c[i].position;
  }
  EXPECT_TRUE(all_same);
  EXPECT_TRUE(any_different);
  EXPECT_NE(link_seed(1, 2), link_seed(2, 1));
}

// sample_element_by_power: a triangle split into four sub-triangles draws its points among them
// in proportion to radiosity × area (the children have equal areas), by area when every child is
// dark, and stratified, so the counts are exact to within one point of n·share.
TEST(Visibility, PowerSamplingFollowsTheChildrensPower) {
  const Scene scene = parallel_unit_squares(1.0f, 1);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  ElementHierarchyOptions options;
  options.min_element_area_m2 = 1e-3f;
  ElementHierarchy h = build_element_hierarchy(scene, tree, options);
  uint32_t triangle = kInvalidIndex;
  for (uint32_t e = 0; e < h.element_count() && triangle == kInvalidIndex; ++e) {
    if (h.kind[e] == ElementKind::kTriangle) {
      triangle = e;
    } else if (h.can_split(e)) {
      ASSERT_TRUE(h.materialize_children(e));
    }
  }
  ASSERT_NE(triangle, kInvalidIndex);
  ASSERT_TRUE(h.materialize_children(triangle));
  ASSERT_EQ(h.child_count[triangle], 4);
  const uint32_t first = h.first_child[triangle];
  // Which child holds p (barycentric coordinates within a small tolerance of the float corners).
  auto child_of = [&](const Vec3f& p) {
    for (uint32_t k = 0; k < 4; ++k) {
      const auto& t = h.corners[first + k];
      const Vec3f n = (t[1] - t[0]).cross(t[2] - t[0]);
      const float a = n.dot((t[1] - p).cross(t[2] - p)), b = n.dot((t[2] - p).cross(t[0] - p)),
                  c = n.dot((t[0] - p).cross(t[1] - p)), tol = -1e-6f * n.squaredNorm();
      if (a >= tol && b >= tol && c >= tol) return int(k);
    }
    return -1;
  };
  auto counts = [&](const std::vector<float>& radiosity, size_t n) {
    std::vector<SurfaceSample> out(n);
    Pcg32 rng(link_seed(triangle, 1), 0);
    sample_element_by_power(h, radiosity, triangle, rng, out);
    std::array<int, 4> count{};
    for (const SurfaceSample& s : out) {
      EXPECT_EQ(s.triangle, h.node[triangle]);
      const int k = child_of(s.position);
      EXPECT_GE(k, 0) << "a point off the triangle";
      if (k >= 0) ++count[size_t(k)];
    }
    return count;
  };
  std::vector<float> radiosity(h.element_count(), 0.0f);
  const size_t n = 64;
  // Every child dark: by area, 16 each.
  for (int c : counts(radiosity, n)) EXPECT_NEAR(c, 16, 1);
  // Children at 3 : 1 : 0 : 0: 48, 16, 0, 0.
  radiosity[first] = 3.0f, radiosity[first + 1] = 1.0f;
  const auto weighted = counts(radiosity, n);
  EXPECT_NEAR(weighted[0], 48, 1);
  EXPECT_NEAR(weighted[1], 16, 1);
  EXPECT_EQ(weighted[2], 0);
  EXPECT_EQ(weighted[3], 0);
}

}  // namespace
}  // namespace facerad::test
