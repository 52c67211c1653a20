// Smooth display over the leaf elements (render/smooth_display.h), against what geometry and
// physics guarantee: a floor lit only by a small emitter has the analytic radiosity
// B(x) = ρ·π·Le·F(x → emitter), and the interpolant is continuous across every leaf edge,
// including where a leaf meets finer ones (T-junctions).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/form_factor.h"
#include "render/smooth_display.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/mesh_weld.h"

namespace facerad::test {
namespace {

// A 4 × 4 m floor (z = 0, ρ = 0.5, a 2 × 2 grid of quads so triangles of different sizes of
// subdivision meet) and a 0.2 m square emitter (Le = 1) 0.4 m above it over one quad, facing
// down. Nothing else: the floor's light is direct only and the emitter (ρ = 0) reflects nothing.
struct LitFloor {
  Scene scene;
  std::array<Vec3d, 4> light;
  static constexpr float kReflectance = 0.5f;
};
LitFloor lit_floor() {
  LitFloor s;
  const uint32_t floor = add_material(s.scene, "floor", Rgb::Constant(LitFloor::kReflectance), Rgb::Zero());
  const uint32_t light = add_material(s.scene, "light", Rgb::Zero(), Rgb::Constant(1.0f));
  const Vec3f up(0, 0, 1), down(0, 0, -1);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const float x0 = -2.0f + 2.0f * i, y0 = -2.0f + 2.0f * j;
      add_quad(s.scene, {x0, y0, 0}, {x0 + 2, y0, 0}, {x0 + 2, y0 + 2, 0}, {x0, y0 + 2, 0}, up, floor);
    }
  // Off the quads' diagonals, so no symmetry hides a jump across them.
  Square l = axis_square({-0.8f, -1.1f, 0.4f}, 2, 0.2f);
  add_quad(s.scene, l.a, l.b, l.c, l.d, down, light);
  s.light = quad_corners(l.a, l.b, l.c, l.d, down);
  finish_scene(s.scene, "lit floor");
  weld_vertices(s.scene.mesh);  // as every loader does: neighbouring triangles share vertex ids
  return s;
}

struct SolvedFloor {
  LitFloor floor = lit_floor();
  RayScene rays{floor.scene.mesh};
  ClusterTree tree = build_cluster_tree(floor.scene.mesh, build_topology(floor.scene.mesh));
  FcrResult result = solve_face_cluster_radiosity_detailed(floor.scene, tree, rays, FcrOptions{});
  SmoothLeaves leaves = smooth_leaves(floor.scene, result, 30.0f);
  // The same display per input triangle (ignoring the sub-triangles), for comparison.
  SmoothLeaves triangles = smooth_leaves(floor.scene, result.solution, 30.0f);

  // Smoothed B at floor point (x, y), found like a display finds it: a ray down from above.
  bool smooth_at(float x, float y, Rgb& b, bool per_triangle = false) const {
    RayHit hit;
    if (!rays.intersect(Vec3f(x, y, 0.1f), Vec3f(0, 0, -1), 0.0f, 1.0f, hit) || !hit.front_facing) return false;
    b = (per_triangle ? triangles : leaves).radiosity_at(hit.triangle, hit.u, hit.v);
    return true;
  }
  // The leaf's own constant B at (x, y): what the flat display shows.
  bool flat_at(float x, float y, Rgb& b) const {
    RayHit hit;
    if (!rays.intersect(Vec3f(x, y, 0.1f), Vec3f(0, 0, -1), 0.0f, 1.0f, hit) || !hit.front_facing) return false;
    std::array<float, 3> w;
    b = leaves.leaf_radiosity[leaves.leaf_at(hit.triangle, hit.u, hit.v, w)];
    return true;
  }
};

const SolvedFloor& solved_floor() {
  static const SolvedFloor floor;
  return floor;
}

// Every leaf's three corners in world space, walking the quadtree like the display does.
std::vector<std::array<Vec3f, 3>> leaf_corners(const Scene& scene, const SmoothLeaves& leaves) {
  std::vector<std::array<Vec3f, 3>> corners(leaves.leaf_count());
  auto walk = [&](auto&& self, uint32_t cell, const std::array<Vec3f, 3>& c) -> void {
    const uint32_t first = leaves.cell_first_child[cell];
    if (first == kInvalidIndex) {
      corners[leaves.cell_leaf[cell]] = c;
      return;
    }
    const Vec3f ab = 0.5f * (c[0] + c[1]), bc = 0.5f * (c[1] + c[2]), ca = 0.5f * (c[2] + c[0]);
    const std::array<std::array<Vec3f, 3>, 4> sub = {{{c[0], ab, ca}, {ab, c[1], bc}, {ca, bc, c[2]}, {ab, bc, ca}}};
    for (uint32_t i = 0; i < 4; ++i) self(self, first + i, sub[i]);
  };
  for (uint32_t t = 0; t < scene.mesh.triangle_count(); ++t)
    walk(walk, leaves.triangle_cell[t], {scene.mesh.corner(t, 0), scene.mesh.corner(t, 1), scene.mesh.corner(t, 2)});
  return corners;
}

TEST(Smooth, ContinuousAcrossEveryLeafEdgeIncludingTJunctions) {
  const SolvedFloor& s = solved_floor();
  const Scene& scene = s.floor.scene;
  // The test is only meaningful where the solver subdivided unevenly: leaves of different sizes
  // meeting along an edge.
  ASSERT_GT(s.leaves.leaf_count(), 4 * scene.mesh.triangle_count());
  ASSERT_GT(s.leaves.hanging_vertices, 0u);
  float b_max = 0.0f;
  for (const Rgb& b : s.leaves.leaf_radiosity) b_max = std::max(b_max, b[0]);
  const std::vector<std::array<Vec3f, 3>> corners = leaf_corners(scene, s.leaves);
  double worst_jump = 0.0;
  size_t checked = 0;
  for (size_t leaf = 0; leaf < corners.size(); ++leaf) {
    const uint32_t t = s.leaves.leaf_triangle[leaf];
    if (scene.mesh.material[t] != 0) continue;  // the floor only
    const std::array<Vec3f, 3>& c = corners[leaf];
    const Vec3f centroid = (c[0] + c[1] + c[2]) / 3.0f;
    for (int k = 0; k < 3; ++k) {
      const Vec3f p = c[k], q = c[(k + 1) % 3];
      const float length = (q - p).norm();
      // The in-plane unit normal of the edge, pointing out of the leaf.
      Vec3f out = (q - p).cross(Vec3f(0, 0, 1)).normalized();
      if (out.dot(p - centroid) < 0.0f) out = -out;
      // A jump of the interpolant shows however close to the edge one looks; a continuous
      // piecewise-linear one changes by at most gradient × 2ε there. With ε = 1e-4 of the edge
      // and a gradient below B_max per edge length (no leaf's corners differ by more than
      // B_max), that is ≤ 2e-4·B_max; the bound 1e-3·B_max adds margin for float barycentrics.
      const float epsilon = 1e-4f * length;
      for (float f : {0.125f, 0.25f, 0.375f, 0.5f, 0.625f, 0.75f, 0.875f}) {
        const Vec3f x = p + f * (q - p);
        Rgb inside, outside;
        const Vec3f a = x - epsilon * out, b = x + epsilon * out;
        if (!s.smooth_at(a.x(), a.y(), inside) || !s.smooth_at(b.x(), b.y(), outside)) continue;  // floor edge
        worst_jump = std::max(worst_jump, double(std::abs(inside[0] - outside[0])));
        ++checked;
      }
    }
  }
  std::printf("%zu leaves (%zu triangles), %zu hanging vertices; %zu edge points, worst jump %.3g of B_max %.3g\n",
              s.leaves.leaf_count(), scene.mesh.triangle_count(), s.leaves.hanging_vertices, checked, worst_jump,
              double(b_max));
  EXPECT_GT(checked, 100u);
  EXPECT_LE(worst_jump, 1e-3 * b_max);
}

TEST(Smooth, FollowsTheLeavesAndBeatsFlatAgainstTheAnalyticRadiosity) {
  const SolvedFloor& s = solved_floor();
  // Relative RMSE over a 64 × 64 grid of floor points against B = ρ·π·Le·F(x → emitter).
  double smooth_error = 0, flat_error = 0, triangle_error = 0, norm = 0;
  for (int i = 0; i < 64; ++i)
    for (int j = 0; j < 64; ++j) {
      const float x = -2.0f + 4.0f * (i + 0.5f) / 64, y = -2.0f + 4.0f * (j + 0.5f) / 64;
      const double f = point_polygon_form_factor(Vec3d(x, y, 0), Vec3d(0, 0, 1), s.floor.light.data(), 4);
      const double exact = LitFloor::kReflectance * kPi * 1.0 * f;
      Rgb smooth, flat, triangle;
      ASSERT_TRUE(s.smooth_at(x, y, smooth) && s.flat_at(x, y, flat) && s.smooth_at(x, y, triangle, true));
      triangle_error += (triangle[0] - exact) * (triangle[0] - exact);
      smooth_error += (smooth[0] - exact) * (smooth[0] - exact);
      flat_error += (flat[0] - exact) * (flat[0] - exact);
      norm += exact * exact;
    }
  const double smooth_rmse = std::sqrt(smooth_error / norm), flat_rmse = std::sqrt(flat_error / norm);
  const double triangle_rmse = std::sqrt(triangle_error / norm);
  std::printf("lit floor, relative RMSE against the analytic radiosity: smooth %.4f, flat %.4f, smooth per input "
              "triangle %.4f\n", smooth_rmse, flat_rmse, triangle_rmse);
  // Interpolating the leaves must beat showing them flat, and beat interpolating the input
  // triangles (which averages a big triangle's leaves into one value per corner).
  EXPECT_LT(smooth_rmse, flat_rmse);
  EXPECT_LT(smooth_rmse, triangle_rmse);
}

}  // namespace
}  // namespace facerad::test
