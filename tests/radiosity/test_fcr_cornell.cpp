// The Cornell box: face cluster radiosity's per-surface mean radiance against the path tracer's
// (both area means over each surface, no camera involved), and convergence as ε decreases.
#include <gtest/gtest.h>

#include <cstdio>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"
#include "scene/timer.h"

namespace facerad::test {
namespace {

TEST(FcrCornell, SurfaceMeansMatchThePathTracerAndConverge) {
  Scene scene = cornell_box();
  ASSERT_GE(scene.objects.size(), 6u);
  RayScene rays(scene.mesh);
  ClusterTree tree = balanced_cluster_tree(scene);

  // 200 000 points per surface (cornell_reference): with 40 000 the ceiling's reference was 1.4% high
  // by chance, which alone ate half of the 3% budget.
  const PathTracedMeans reference = cornell_reference(scene, rays);

  // Mean |relative error| over all surfaces and channels, for a sequence of decreasing ε.
  const double errors[] = {2e-3, 5e-4, 1.25e-4};
  std::vector<double> mean_error;
  for (double error : errors) {
    FcrOptions options;
    options.error = error;
    Timer timer;
    RadiositySolution solution = solve_face_cluster_radiosity(scene, tree, rays, options);
    const double seconds = timer.seconds();
    const std::vector<Rgb> got = object_mean_radiance(scene, solution);
    // The 3% at the finest ε. Measured: worst −2.7% (ceiling, lit only indirectly), every
    // surface below the reference (fcr is 1–2% below progressive radiosity on every surface, at
    // any ε down to 1e-5: an open question, see the issue 4 note).
    if (error == errors[2]) expect_surface_means_near(scene, reference, got, 0.03, "fcr");
    mean_error.push_back(mean_relative_error(reference, got));
    std::printf("error %.2e: mean |relative error| %.3f%%, %zu links, %zu elements, %zu rays, %.3f s\n", error,
                100.0 * mean_error.back(), solution.stats.links, solution.stats.elements, solution.stats.rays, seconds);
  }
  // Converging: the finest ε is clearly better than the coarsest. (Not strictly monotone step by
  // step: the reference's own noise, ~0.2% per mean, is of the order of the finer steps' gains.)
  EXPECT_LT(mean_error.back(), mean_error.front());
}

}  // namespace
}  // namespace facerad::test
