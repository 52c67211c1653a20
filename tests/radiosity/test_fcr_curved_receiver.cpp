// Face cluster radiosity with a curved statue floating in a furnace room (the museum's problem in
// miniature, issue 4): every front has ρ = 0.5 and Eᵉ = 1 W/m², so the exact answer is
// B = Eᵉ/(1 − ρ) = 2 on every face of the room and of the statue. The statue is lit from every
// direction at once, which is where the vector formulation is weakest: the links' irradiance
// vectors sum before any face clamps max(0, n·Ẽ), so light from opposite sides cancels at a
// curved receiver cluster unless the receiver is split (cancellation_loss in the solver).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
      // light reaches them through the knot's approximations too. Measured −0.9% to −1.1%.
      EXPECT_NEAR(deviation, 0.0, 0.02) << scene.objects[o].name;
    } else {
      // Knot: 10%. Measured −8.4% with cancellation_split_divisor 64 (−43% with 1, the old
      // rule). What remains is not the receiver's cancellation: (a) the source side, a curved
      // source cluster radiates max(0, P⃗·ω) < Σ B A max(0, n·ω) (a 1500-triangle knot goes from
      // −6% to −0.2% when every vector-inexact link is refined, inexact_link_penalty 1000, at 4×
      // the links); (b) self-links kept dormant below ε (self_link_power_bound), 2.3 points of the
      // 8.4 here. 10% leaves room for those and the visibility rays' noise, and still fails the
      // regression by a factor of 4.
      EXPECT_NEAR(deviation, 0.0, 0.10) << "statue";
    }
  }
}

}  // namespace
}  // namespace facerad::test
