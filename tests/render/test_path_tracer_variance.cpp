// The path tracer's per-pixel variance (PathTraceOptions::variance, `render --aov variance`): the
// variance of each pixel's mean, estimated from that pixel's own samples. It is what the per-surface
// comparisons (tests/scene/test_mgf_scenes.cpp) use as the reference's Monte Carlo error, so it is
// checked against its definition: the spread of the same pixel's mean over independent seeds.
// Beside it, each pixel's largest sample / N (PathTraceResult::largest_sample), the heavy-tail
// check of those comparisons' error bar, against the same samples drawn one by one.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <cstdio>
#include <vector>

#include "render/camera_rays.h"
#include "render/path_tracer.h"
#include "render_test_scenes.h"

namespace facerad::test {
namespace {

PathTraceOptions variance_options(int spp, uint64_t seed) {
  PathTraceOptions o;
  o.samples_per_pixel = spp;
  o.seed = seed;
  o.progress = false;
  o.variance = true;
  o.standard_error = true;
  return o;
}

// Where every sample of a pixel is the same number, the estimate must be exactly 0, not round-off:
// a surface seen only through such pixels has no Monte Carlo error at all. A black emitter (no
// reflection: the path ends at it) filling the view gives Le in every sample; a camera looking
// at nothing gives 0 in every sample.
TEST(PathTracerVariance, AnEmitterFillingTheViewAndTheEmptyBackgroundGiveExactlyZero) {
  Scene scene;
  const Rgb le(1.0f, 2.5f, 0.3f);
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Zero(), le);
  add_quad(scene, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0, 0, 1}, lamp);
  finish_scene(scene, "lamp");
  RayScene rays(scene.mesh);
  Camera camera;
  camera.eye = Vec3f(0, 0, 2);
  camera.look_at = Vec3f(0, 0, 0);
  camera.fov_y_deg = 30.0f;  // sees |x|, |y| < 0.54 at z = 0: every sample of every pixel on the lamp
  camera.width = camera.height = 8;
  for (bool away : {false, true}) {
    if (away) camera.look_at = Vec3f(0, 0, 4);  // straight up: nothing in view
    const PathTraceResult r = path_trace(scene, rays, camera, variance_options(16, 3));
    ASSERT_EQ(r.variance.channels, 4);
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        for (int c = 0; c < 3; ++c) ASSERT_EQ(r.image.at(x, y)[c], away ? 0.0f : le[c]) << x << "," << y;
        for (int c = 0; c < 4; ++c) ASSERT_EQ(r.variance.at(x, y)[c], 0.0f) << (away ? "away " : "lamp ") << c;
        // Every sample is the grey Le (or 0), so the largest adds exactly that / 16 to the mean.
        ASSERT_FLOAT_EQ(*r.largest_sample.at(x, y), away ? 0.0f : float(le.cast<double>().mean() / 16.0));
      }
  }
}

// A render cancelled before it starts leaves every pixel black: their error is unknown (+inf),
// not 0, so that `render --partial --aov variance` never passes unrendered pixels off as exact.
TEST(PathTracerVariance, PixelsACancelLeftUnrenderedHaveAnUnknownNotAZeroError) {
  Scene scene = small_room_scene();
  RayScene rays(scene.mesh);
  std::atomic<bool> cancel{true};
  PathTraceOptions options = variance_options(4, 1);
  options.cancel = &cancel;
  const PathTraceResult r = path_trace(scene, rays, *scene.camera, options);
  ASSERT_EQ(r.stats.tiles_done, 0u);
  for (float v : r.variance.pixels) ASSERT_EQ(v, std::numeric_limits<float>::infinity());
  for (float v : r.standard_error.pixels) ASSERT_EQ(v, std::numeric_limits<float>::infinity());
  for (float v : r.largest_sample.pixels) ASSERT_EQ(v, std::numeric_limits<float>::infinity());
}

// The largest sample, by its definition: the same pixels' samples drawn one by one through
// PathTracer::radiance from each pixel's own stream (path_tracer.cpp: Rng(pixel index, seed), the
// camera ray first), their largest grey value (R + G + B)/3 divided by N. Exact up to the float
// the layer stores; a small room at 9 spp, where the pixels' largest samples differ.
TEST(PathTracerVariance, TheLargestSampleIsThePixelsLargestGreySampleOverN) {
  const Scene scene = small_room_scene();
  RayScene rays(scene.mesh);
  Camera camera = *scene.camera;
  camera.width = 12;
  camera.height = 9;
  constexpr int kSpp = 9;
  const PathTraceOptions options = variance_options(kSpp, 4);
  const PathTraceResult r = path_trace(scene, rays, camera, options);
  ASSERT_EQ(r.largest_sample.channels, 1);
  const PathTracer tracer(scene, rays, options);
  const CameraRays camera_rays(camera, kSpp);
  double smallest = std::numeric_limits<double>::infinity(), biggest = 0;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      Rng rng(uint64_t(y) * uint64_t(camera.width) + uint64_t(x), options.seed);
      RayCounts counts;
      double largest = 0;
      for (int s = 0; s < kSpp; ++s) {
        const Vec3f d = camera_rays.direction(x, y, s, rng);
        largest = std::max(largest, tracer.radiance(camera_rays.eye(), d, rng, counts).cast<double>().mean());
      }
      ASSERT_FLOAT_EQ(*r.largest_sample.at(x, y), float(largest / kSpp)) << x << "," << y;
      smallest = std::min(smallest, largest), biggest = std::max(biggest, largest);
    }
  EXPECT_GT(biggest, 2.0 * smallest);  // the check compared pixels that differ
}

struct SpreadCase {
  const char* name;
  bool narrow;  // a 2° view of one smooth patch of floor (else a wide view with edges in pixels)
  int spp;
};

// A two-tone floor (ρ 0.2 | 0.8 across x = 0) under a 1 m black square lamp 1 m up, nothing else:
// every path ends within two bounces and every estimate is bounded (next-event estimation of a lamp
// never seen at a grazing angle, MIS weights ≤ 1), so the samples have light tails and their
// fourth moment, which the test's own error bar needs, is estimated reliably from the seeds. (The
// furnace and the small room of render_test_scenes.h have heavy tails: with them K = 200 seeds
// misjudge their own error ~2×, and the test would fail on a correct variance now and then.)
Scene lamp_over_two_tone_floor() {
  Scene scene;
  const uint32_t dark = add_material(scene, "dark", Rgb(0.2f, 0.3f, 0.1f), Rgb::Zero());
  const uint32_t light = add_material(scene, "light", Rgb(0.8f, 0.7f, 0.6f), Rgb::Zero());
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Zero(), Rgb(5.0f, 4.0f, 3.0f));
  add_quad(scene, {-2, -2, 0}, {0, -2, 0}, {0, 2, 0}, {-2, 2, 0}, {0, 0, 1}, dark);
  add_quad(scene, {0, -2, 0}, {2, -2, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 1}, light);
  add_quad(scene, {-0.5f, -0.5f, 1}, {0.5f, -0.5f, 1}, {0.5f, 0.5f, 1}, {-0.5f, 0.5f, 1}, {0, 0, -1}, lamp);
  finish_scene(scene, "lamp over a two-tone floor");
  return scene;
}

class PathTracerVarianceSpread : public ::testing::TestWithParam<SpreadCase> {};

// K renders with seeds 1..K. Per pixel and channel (R, G, B, grey), the K means' sample variance
// estimates the true variance of the pixel mean without any help from the path tracer; the mean of
// the K reported variances must agree with it. Summed over pixels and channels, S (spread) against
// R (reported), with the statistical error of each sum estimated from the same data:
//   Var(s²) of K draws = μ4/K − σ⁴(K − 3)/(K(K − 1)) (μ4 the fourth central moment),
//   Var(mean of K reported values) = their sample variance / K,
// pixels independent (own RNG streams), so the variances add over pixels. S and R come from the
// same samples and are correlated, so their errors are added, not in quadrature (conservative).
// Pass: |S − R| ≤ 4 such errors, and the error ≤ 10% of R, so that the test can see the usual
// mistakes: the per-sample variance (N× too large), N instead of N − 1 (at N = 3, 1.5×), the
// standard error for the variance, or the grey channel as the mean of the channels' variances.
// The wide view at N = 3 has the floor's tone edge, the lamp's edges and the floor's end against
// the empty background inside pixels: below 4 samples nothing is stratified (camera_rays.h), so the
// reported variance is unbiased there too. The narrow view at N = 16 is stratified (4 × 4) on a
// patch whose radiance hardly varies across a pixel: stratification removes nothing measurable,
// and the reported variance must match there too (where it does vary, it is an upper bound).
TEST_P(PathTracerVarianceSpread, MatchesTheSpreadOfIndependentSeeds) {
  const SpreadCase& sc = GetParam();
  const Scene scene = lamp_over_two_tone_floor();
  RayScene rays(scene.mesh);
  Camera camera;
  camera.up = Vec3f(0, 0, 1);
  if (sc.narrow) {
    camera.eye = Vec3f(0.6f, -1.5f, 0.8f);
    camera.look_at = Vec3f(0.8f, 0.3f, 0.0f);
    camera.fov_y_deg = 2.0f;
  } else {
    camera.eye = Vec3f(0.3f, -3.5f, 2.0f);
    camera.look_at = Vec3f(0.0f, 0.0f, 0.4f);
    camera.fov_y_deg = 60.0f;
  }
  camera.width = 16;
  camera.height = 12;
  constexpr int K = 200;
  const size_t n = size_t(camera.width) * camera.height * 4;
  std::vector<std::vector<double>> means(n), reported(n);
  std::vector<double> image_means, image_reported;  // grey, over all pixels: the per-surface formula
  for (int k = 1; k <= K; ++k) {
    const PathTraceResult r = path_trace(scene, rays, camera, variance_options(sc.spp, uint64_t(k)));
    double grey_sum = 0, variance_sum = 0;
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const float* rgb = r.image.at(x, y);
        const float* v = r.variance.at(x, y);
        const size_t i = (size_t(y) * camera.width + x) * 4;
        for (int c = 0; c < 4; ++c) {
          // The image is float; the grey value from it as the tests compute it.
          means[i + c].push_back(c < 3 ? double(rgb[c]) : (double(rgb[0]) + rgb[1] + rgb[2]) / 3.0);
          reported[i + c].push_back(v[c]);
          if (c < 3) {
            ASSERT_NEAR(r.standard_error.at(x, y)[c], std::sqrt(v[c]), 1e-6f * std::sqrt(v[c]) + 1e-30f);
          }
        }
        grey_sum += means[i + 3].back();
        variance_sum += v[3];
      }
    const double pixels = double(camera.width) * camera.height;
    image_means.push_back(grey_sum / pixels);
    image_reported.push_back(variance_sum / (pixels * pixels));
  }
  double spread = 0, spread_var = 0, told = 0, told_var = 0;
  size_t noisy = 0;
  for (size_t i = 0; i < n; ++i) {
    double m = 0, r = 0;
    for (int k = 0; k < K; ++k) m += means[i][k], r += reported[i][k];
    m /= K, r /= K;
    double m2 = 0, m4 = 0, rv = 0;
    for (int k = 0; k < K; ++k) {
      const double d = means[i][k] - m, e = reported[i][k] - r;
      m2 += d * d, m4 += d * d * d * d, rv += e * e;
    }
    const double s2 = m2 / (K - 1), mu2 = m2 / K, mu4 = m4 / K;
    spread += s2;
    spread_var += std::max(0.0, mu4 / K - mu2 * mu2 * (K - 3) / (double(K) * (K - 1)));
    told += r;
    told_var += rv / (K - 1) / K;
    noisy += s2 > 0;
  }
  const double error = std::sqrt(spread_var) + std::sqrt(told_var);
  // The mean over all pixels (what the per-surface comparisons take): its variance over the seeds
  // against Σ reported / pixels², which holds only if pixels are independent (own RNG streams; a
  // correlation between neighbouring streams would make the spread larger). One number from K
  // draws: its error is √(Var(s²)) as above, ~√(2/K) = 10% of it.
  double image_mean = 0, image_told = 0;
  for (int k = 0; k < K; ++k) image_mean += image_means[k] / K, image_told += image_reported[k] / K;
  double image_m2 = 0, image_m4 = 0;
  for (int k = 0; k < K; ++k) {
    const double d = image_means[k] - image_mean;
    image_m2 += d * d, image_m4 += d * d * d * d;
  }
  const double image_spread = image_m2 / (K - 1), image_mu2 = image_m2 / K;
  const double image_error =
      std::sqrt(std::max(0.0, image_m4 / K / K - image_mu2 * image_mu2 * (K - 3) / (double(K) * (K - 1))));
  std::printf("  mean over the image: its spread over the seeds %.6g, sum of reported / pixels^2 %.6g (ratio %.3f, "
              "error %.1f%%)\n",
              image_spread, image_told, image_spread / image_told, 100.0 * image_error / image_told);
  EXPECT_NEAR(image_spread, image_told, 4.0 * image_error);
  std::printf("%s, %d spp, %d seeds, %zu pixel channels (%zu noisy): spread of the means %.6g, reported %.6g "
              "(ratio %.4f), error of the difference %.3g (%.1f%% of reported)\n",
              sc.name, sc.spp, K, n, noisy, spread, told, spread / told, error, 100.0 * error / told);
  ASSERT_GT(told, 0.0);
  EXPECT_GT(noisy, n / 3) << "the view must be noisy for the check to mean anything";  // wide: 392 of 768
  EXPECT_LT(error, 0.10 * told) << "too few seeds to tell a 1.5x error";
  EXPECT_NEAR(spread, told, 4.0 * error);
}

INSTANTIATE_TEST_SUITE_P(Scenes, PathTracerVarianceSpread,
                         ::testing::Values(SpreadCase{"wide view (edges in pixels)", false, 3},
                                           SpreadCase{"narrow view (stratified, smooth)", true, 16}),
                         [](const ::testing::TestParamInfo<SpreadCase>& info) {
                           return std::string(info.param.narrow ? "NarrowStratified16Spp" : "WideEdges3Spp");
                         });

}  // namespace
}  // namespace facerad::test
