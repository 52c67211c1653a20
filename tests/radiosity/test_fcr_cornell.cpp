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

  // 200 000 points per surface (a few seconds), as the progressive test: every compared mean's
  // standard error is asserted under 0.5% (measured ≤ 0.35%, the ceiling's), so the reference's own
  // 2σ error is ≤ 1% of the 3% tolerance below. (With 40 000 points the ceiling's reference was
  // 1.4% high by chance, which alone ate half of the budget.)
  PathTracedMeans reference = object_mean_radiance_path_traced(scene, rays, 200000, 7);

  // Mean |relative error| over all surfaces and channels, for a sequence of decreasing ε.
  const double errors[] = {2e-3, 5e-4, 1.25e-4};
  std::vector<double> mean_error;
  for (double error : errors) {
    FcrOptions options;
    options.error = error;
    Timer timer;
    RadiositySolution solution = solve_face_cluster_radiosity(scene, tree, rays, options);
    const double seconds = timer.seconds();
    std::vector<Rgb> got = object_mean_radiance(scene, solution);
    double sum = 0;
    int count = 0;
    for (size_t o = 0; o < scene.objects.size(); ++o) {
      for (int c = 0; c < 3; ++c) {
        const double ref = reference.mean[o][c], se = reference.standard_error[o][c], value = got[o][c];
        ASSERT_GT(ref, 0.0);
        EXPECT_LT(se, 0.005 * ref) << scene.objects[o].name << " channel " << c << ": reference too noisy";
        sum += std::abs(value / ref - 1.0);
        ++count;
        if (error == errors[2]) {
          std::printf("%-12s ch%d  path traced %9.4f ± %.4f  fcr %9.4f  (%+.2f%%)\n", scene.objects[o].name.c_str(), c,
                      ref, se, value, 100.0 * (value / ref - 1.0));
          // The 3%. Measured at this ε: worst −2.7% (ceiling, lit only indirectly), every
          // surface below the reference (fcr is 1–2% below progressive radiosity on every
          // surface, at any ε down to 1e-5: an open question, see the issue 4 note).
          EXPECT_NEAR(value, ref, 0.03 * ref) << scene.objects[o].name << " channel " << c;
        }
      }
    }
    mean_error.push_back(sum / count);
    std::printf("error %.2e: mean |relative error| %.3f%%, %zu links, %zu elements, %zu rays, %.3f s\n", error,
                100.0 * mean_error.back(), solution.stats.links, solution.stats.elements, solution.stats.rays, seconds);
  }
  // Converging: the finest ε is clearly better than the coarsest. (Not strictly monotone step by
  // step: the reference's own noise, ~0.2% per mean, is of the order of the finer steps' gains.)
  EXPECT_LT(mean_error.back(), mean_error.front());
}

}  // namespace
}  // namespace facerad::test
