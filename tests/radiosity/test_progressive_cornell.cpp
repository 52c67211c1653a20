// The Cornell box: progressive radiosity's per-surface mean radiance against the path tracer's,
// both as area means over each surface (no camera involved).
#include <gtest/gtest.h>

#include <cstdio>

#include "radiosity/progressive_radiosity.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

TEST(ProgressiveCornell, SurfaceMeansMatchThePathTracer) {
  Scene scene = cornell_box();
  ASSERT_GE(scene.objects.size(), 6u);
  RayScene rays(scene.mesh);

  ProgressiveOptions options;
  // The box's front is open, so Cohen's closed-scene ambient term would add light that escapes;
  // off, and converged to 0.1% unshot instead.
  options.ambient = false;
  options.threshold = 1e-3f;
  // Patches of at most 80 × 80 mm (scene units are mm): 776 patches. Measured against 100k-point
  // references: 80 mm patches with 4 shooter samples are within 1.1% on every surface, 160 mm
  // patches are off by up to 4% (too coarse), 40 mm ones are no better than 80 mm but 20× slower.
  // With the adaptive elements (element_split_power 1e-5, visibility-aware) the worst surface is
  // the short block, -1.46% (green), every other within 0.8%.
  options.max_patch_area = 6400.0f;
  options.shooter_samples = 4;
  RadiositySolution solution = solve_progressive_radiosity(scene, rays, options);
  std::vector<Rgb> radiosity_mean = object_mean_radiance(scene, solution);

  // cornell_reference: 200 000 points per surface, standard error ≤ 0.35%, so the reference's own
  // 3σ is about a third of the 3% budget.
  expect_surface_means_near(scene, cornell_reference(scene, rays), radiosity_mean, 0.03, "progressive");
}

}  // namespace
}  // namespace facerad::test
