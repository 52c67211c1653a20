// Face cluster radiosity with a surface floating inside a closed furnace: a panel made of two
// one-sided quads back to back (the shape the two-sided split produces). In a closed enclosure
// whose every front side has ρ = 0.5 and Eᵉ = 1 W/m², every front must come out at
// B = Eᵉ/(1 − ρ) = 2: it holds only if every receiver's form factors over the links sum to 1,
// panel sheets included, and the sheets neither shadow each other's view nor hide from the walls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

// furnace_cube plus a horizontal panel at height z, x, y ∈ [lo, hi]: a quad facing +z (object 6)
// and, `gap` below it, a quad facing −z (object 7), both of the walls' material. Light reaches the
// black backs only through the gap's open rim (0.0024 m² at gap 1e-3 against 6.7 m² of fronts), far
// below the tolerance. gap = 0 puts the sheets in one plane and closes the enclosure exactly.
Scene furnace_with_panel(float z, float lo, float hi, float gap, int wall_subdivisions, int panel_subdivisions) {
  Scene scene = furnace_cube(0.5f, 1.0f / kPi, wall_subdivisions);
  scene.path = "generated:furnace-with-panel";
  const uint32_t material = 0;  // the walls'
  add_quad(scene, "panel-up", {lo, lo, z}, {hi, lo, z}, {hi, hi, z}, {lo, hi, z}, material, panel_subdivisions);
  const float zb = z - gap;
  add_quad(scene, "panel-down", {lo, lo, zb}, {lo, hi, zb}, {hi, hi, zb}, {hi, lo, zb}, material, panel_subdivisions);
  return scene;
}

FcrResult solve(const Scene& scene, const ClusterTree& tree, double error) {
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = error;
  return solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
}

// Worst |B/2 − 1| over every triangle, and the per-object means printed for the report.
double worst_furnace_error(const Scene& scene, const RadiositySolution& s) {
  double worst = 0;
  for (const Rgb& b : s.radiosity) worst = std::max(worst, std::abs(double(b[0]) / 2.0 - 1.0));
  const std::vector<Rgb> mean = object_mean_radiance(scene, s);
  for (size_t o = 0; o < scene.objects.size(); ++o)
    std::printf("  %-10s mean B = %.4f\n", scene.objects[o].name.c_str(), double(mean[o][0]) * kPiD);
  std::printf("  worst |B/2 - 1| = %.5f (%zu links, %zu elements, %zu rays)\n", worst, s.stats.links,
              s.stats.elements, s.stats.rays);
  return worst;
}

TEST(FcrFloatingPanel, BackToBackSheetsInFurnaceGiveEmissionOverOneMinusReflectance) {
  // Regression: a floor cluster linked to the whole (flat, upward) panel cluster by a point link
  // added Ẽ pointing away from its faces; pushed down it cancelled the ceiling's links at the
  // triangles: the panel's form factors summed to 0.44 and its sheets came out at 1.41 and 1.92.
  const Scene scene = furnace_with_panel(0.5f, 0.2f, 0.8f, 1e-3f, 2, 2);
  const ClusterTree tree = balanced_cluster_tree(scene);
  const FcrResult r = solve(scene, tree, 1e-4);
  const double worst = worst_furnace_error(scene, r.solution);
  // 1%: the furnace bound the solver meets on the empty cube (test_fcr_physics.cpp).
  EXPECT_LT(worst, 0.01);
}

TEST(FcrFloatingPanel, CoincidentBackToBackSheetsInFurnaceGiveEmissionOverOneMinusReflectance) {
  // gap 0: the enclosure is exactly closed. Regression: the twin's polygon link to the sheet in
  // its own plane carried a form factor of 0.67 (rounding put the quadrature points in front).
  const Scene scene = furnace_with_panel(0.5f, 0.2f, 0.8f, 0.0f, 2, 2);
  const ClusterTree tree = balanced_cluster_tree(scene);
  const FcrResult r = solve(scene, tree, 1e-4);
  // 1%: as above.
  EXPECT_LT(worst_furnace_error(scene, r.solution), 0.01);
}

}  // namespace
}  // namespace facerad::test
