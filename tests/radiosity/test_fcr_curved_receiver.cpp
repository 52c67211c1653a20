// Face cluster radiosity with a curved statue floating in a furnace room (the museum's problem in
// miniature, issue 4): every front has ρ = 0.5 and Eᵉ = 1 W/m², so the exact answer is
// B = Eᵉ/(1 − ρ) = 2 on every face of the room and of the statue. The statue is lit from every
// direction at once, which is where the vector formulation is weakest: the links' irradiance
// vectors sum before any face clamps max(0, n·Ẽ), so light from opposite sides cancels at a
// curved receiver cluster unless the receiver is split (cancellation_loss in the solver).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"
#include "scene/timer.h"

namespace facerad::test {
namespace {

TEST(FcrCurvedReceiver, KnotInFurnaceRoomIsNotDark) {
  // Regression: the receiver-cancellation split compared each curved cluster's cancelled power
  // with the whole ε, so hundreds of knot clusters each just under ε kept their cancelled Ẽ:
  // the knot came out at B/B* − 1 = −43% (museum 10k furnace: statues −21% to −49%).
  const Scene scene = furnace_room_with_knot(0.5f, 1.0f / kPi, 2, 600);
  const ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = 1e-3;
  Timer timer;
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const std::vector<Rgb> mean = object_mean_radiance(scene, r.solution);
  std::printf("%zu links, %zu elements, %.2f s\n", r.solution.stats.links, r.solution.stats.elements, timer.seconds());
  ASSERT_EQ(scene.objects.back().name, "statue");
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const double deviation = double(mean[o][0]) * kPiD / 2.0 - 1.0;
    std::printf("  %-8s mean B/B* - 1 = %+.3f%%\n", scene.objects[o].name.c_str(), 100.0 * deviation);
    if (o + 1 < scene.objects.size()) {
      // Walls: 2%, twice the empty furnace cube's 1% (test_fcr_physics.cpp), since the knot's own
      // light reaches them through the knot's approximations too. Measured −0.2% to +0.2% with
      // the point law, +0.1% to +0.4% with the near-field links (below).
      EXPECT_NEAR(deviation, 0.0, 0.02) << scene.objects[o].name;
    } else {
      // Knot: 5%. Measured −8.4% with cancellation_split_divisor 64 (−43% with 1, the old
      // rule); −5.7% at 6a713cf; −6.2% since the push keeps the links that face every face apart
      // and the remainder takes each cluster's own normals. What remained was the knot's light
      // from itself: its point links between its own curved clusters delivered 1.02 W of the
      // 1.44 W they stand for (link by link against polygon form factors), and dormant self-links
      // (self_link_power_bound) 0 of 0.11 W. Near cluster → cluster links now take their transfer
      // from their visibility pairs (vector_transfer.h, PointLinkPairs): −6.1% → −2.1%, the walls
      // −0.2..+0.2% → +0.1..+0.4%. The rest is the dormant self-links and the pairs' noise (the
      // figure moved between −2.1% and −2.7% with the kernel's regularisation and with other
      // engineers' refinement changes in the tree). 5% is twice that and fails the point law's
      // −6.1%.
      EXPECT_NEAR(deviation, 0.0, 0.05) << "statue";
    }
  }
}

// The museum's ring alone in the furnace room: every face's exact B is 2. Links into a curved
// cluster that do not face all of its faces arrive at every level of its hierarchy; summed as one
// Ẽ, the light of a coarse link from one side cancelled what a face received from the other side
// through its own, finer links, with no remainder for it, so the ring grew darker the more the
// oracle refined (inexact_link_penalty 8 → 1000: −6.7% → −12.9% on the museum's 1140-triangle
// ring). The push keeps the links that face every face apart (face_cluster_radiosity.cpp), so
// refining must now bring the ring closer to exact, not further.
// The faces' errors are sampling noise on top of a bias, so the ring is solved at kSalts
// independent draws of every link's visibility samples (FcrOptions::link_seed_salt) and judged on
// statistics over them, not on whichever draw one seed happens to give.
TEST(FcrCurvedReceiver, RingInFurnaceRoomGetsCloserToExactWhenRefined) {
  const Scene scene = furnace_room_with_ring(0.5f, 1.0f / kPi, 2, 1000);
  const ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  ASSERT_EQ(scene.objects.back().name, "statue");
  const SceneObject& ring = scene.objects.back();
  constexpr int kSalts = 5;
  const double penalties[2] = {8.0, 64.0};
  double mean_deviation[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    std::vector<double> seed_mean_b(ring.triangle_count, 0.0), worst(kSalts), brightest(kSalts);
    for (int salt = 0; salt < kSalts; ++salt) {
      FcrOptions options;
      options.error = 1e-3;
      options.inexact_link_penalty = penalties[run];
      options.link_seed_salt = uint64_t(salt);
      const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
      double power = 0, area = 0, darkest = 0;
      brightest[salt] = 0;
      for (uint32_t i = 0; i < ring.triangle_count; ++i) {
        const uint32_t f = ring.first_triangle + i;
        const double a = scene.mesh.area(f), b = double(r.solution.radiosity[f][0]), v = b / 2.0 - 1.0;
        power += a * b;
        area += a;
        darkest = std::min(darkest, v);
        brightest[salt] = std::max(brightest[salt], v);
        seed_mean_b[i] += b / kSalts;
      }
      worst[salt] = std::max(-darkest, brightest[salt]);
      const double deviation = power / area / 2.0 - 1.0;
      mean_deviation[run] += deviation / kSalts;
      std::printf("penalty %g salt %d: %zu links, ring mean B/B* - 1 = %+.3f%%, darkest face %+.2f%%, brightest %+.2f%%\n",
                  penalties[run], salt, r.solution.stats.links, 100.0 * deviation, 100.0 * darkest,
                  100.0 * brightest[salt]);
      // Mean 5.5%, every salt: measured −2.69..−3.25% (penalty 8, salts 0-39) and −2.69..−2.89%
      // (64, salts 0-9). What remains is the ring's light from itself through its dormant
      // self-links and the coarser links into its inner faces; 5.5% keeps 2.2 points over the
      // worst salt for the visibility and pair noise.
      EXPECT_NEAR(deviation, 0.0, 0.055) << "penalty " << penalties[run] << " salt " << salt;
    }
    double worst_mean = 0;
    for (uint32_t i = 0; i < ring.triangle_count; ++i)
      worst_mean = std::max(worst_mean, std::abs(seed_mean_b[i] / 2.0 - 1.0));
    std::sort(worst.begin(), worst.end());
    const double most_bright = *std::max_element(brightest.begin(), brightest.end());
    std::printf("penalty %g: worst face of the salts' mean B %.2f%%, median worst face %.2f%%, brightest %+.2f%%\n",
                penalties[run], 100.0 * worst_mean, 100.0 * worst[kSalts / 2], 100.0 * most_bright);
    // Two mechanisms. The ripples' valleys, which see the ring itself most, are dark at every salt
    // (a bias): the worst face of the salts' mean B, 15%, measured 12.7 / 10.8% (salts 0-4),
    // 11.1% (penalty 8, salts 10-39). On top, per salt, noise, and single faces lit by one
    // near-field pair link of outsized gain (a solver defect, not fixed): worst face per salt,
    // penalty 8, salts 0-39: median 15.1%, above 20% at 5 salts of 40 (darkest −20.1%, brightest
    // up to +28.8%), so the median over the salts is held to 20% (fails when most salts do).
    EXPECT_LE(worst_mean, 0.15) << "penalty " << penalties[run];
    EXPECT_LE(worst[kSalts / 2], 0.20) << "penalty " << penalties[run];
    // The outliers' size, 35% at any salt: brightest face at most +28.8% over salts 0-39 at
    // penalty 8 (+17.1% over 0-9 at 64); before 8e8d26c's gain cap and redraw of the near-field
    // samples, above 35% at 7 salts of 35 (+44.5% at salt 2, +50% at five of 10-39).
    EXPECT_LE(most_bright, 0.35) << "penalty " << penalties[run];
  }
  // More refinement may not move the ring away from exact. Over the salts: measured −2.99% →
  // −2.82% (salts 0-4); 0.2 points of slack is 3σ of that difference from the salts' spread.
  EXPECT_LE(std::abs(mean_deviation[1]), std::abs(mean_deviation[0]) + 0.002);
}

}  // namespace
}  // namespace facerad::test
