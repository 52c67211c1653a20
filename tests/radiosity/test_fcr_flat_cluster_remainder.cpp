// The isotropic remainder of cancelled irradiance (face_cluster_radiosity.cpp, ambient_) must not
// add light to receivers whose faces all face every link: there the vector sum of the links' Ẽ
// is exact, nothing cancels. A furnace room (ρ = 0.5, Eᵉ = 1 W/m² on every front, so B = 2
// exactly) whose walls are tessellated finely enough that links stop at wall CLUSTERS rather than
// triangles is the case: each wall cluster gathers from its whole hemisphere, Σ|Ẽ_link| ≈ 2πL
// against |ΣẼ_link| = πL, and counting that difference as cancelled gave every wall +16%
// (the museum's room at 100k triangles: +30..+62% against the path tracer).
#include <gtest/gtest.h>

#include <cstdio>

#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

TEST(FcrFlatClusterRemainder, FinelyTessellatedFurnaceRoomGainsNoLight) {
  // 32 × 32 quads per wall (2,048 triangles each) and a 600-triangle knot, clustered as the app
  // does (greedy face clustering), so the walls' planar clusters are receivers.
  const Scene scene = furnace_room_with_knot(0.5f, 1.0f / kPi, 32, 600);
  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 1e-3, &stats);
  std::printf("%zu links, %zu elements\n", stats.links, stats.elements);
  ASSERT_EQ(scene.objects.back().name, "statue");
  for (size_t o = 0; o + 1 < scene.objects.size(); ++o) {
    const double deviation = double(mean[o][0]) * kPiD / 2.0 - 1.0;
    std::printf("  %-8s mean B/B* - 1 = %+.3f%%\n", scene.objects[o].name.c_str(), 100.0 * deviation);
    // 4%: measured −2.0% to −2.3% at this ε (the coarse links' visibility and the knot's
    // approximations, see test_fcr_curved_receiver.cpp), +16.5% with the remainder counting
    // every link: the bound fails that by a factor of 4 and leaves the known loss room.
    EXPECT_NEAR(deviation, 0.0, 0.04) << scene.objects[o].name;
  }
}

}  // namespace
}  // namespace facerad::test
