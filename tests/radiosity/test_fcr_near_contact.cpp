// A lamp facing up 2 cm under the ceiling of a closed room (the classroom's and the corridor's
// luminaires: the up-facing twin of a two-sided lamp strip under its housing or ceiling). The
// lamp's bounding sphere overlaps the room's, so a point of the room can lie in any direction
// from the lamp: the oracle's projected-area bound must not be zero toward the room's centroid
// below it (refinement_oracle.cpp, spread_of). It was: the lamp → room link was accepted as
// carrying nothing, never refined, and the whole room stayed black.
#include <gtest/gtest.h>

#include <cstdio>

#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

TEST(FcrNearContact, LampFacingTheCeilingFromTwoCentimetresLightsTheRoom) {
  Scene scene;
  const uint32_t wall = add_material(scene, "wall", Rgb::Constant(0.5f), Rgb::Zero());
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Zero(), Rgb::Constant(1.0f));
  const float x = 4, y = 4, z = 3;
  add_quad(scene, "floor", {0, 0, 0}, {x, 0, 0}, {x, y, 0}, {0, y, 0}, wall, 1);
  add_quad(scene, "ceiling", {0, 0, z}, {0, y, z}, {x, y, z}, {x, 0, z}, wall, 1);
  add_quad(scene, "x-", {0, 0, 0}, {0, y, 0}, {0, y, z}, {0, 0, z}, wall, 1);
  add_quad(scene, "x+", {x, 0, 0}, {x, 0, z}, {x, y, z}, {x, y, 0}, wall, 1);
  add_quad(scene, "y-", {0, 0, 0}, {0, 0, z}, {x, 0, z}, {x, 0, 0}, wall, 1);
  add_quad(scene, "y+", {0, y, 0}, {x, y, 0}, {x, y, z}, {0, y, z}, wall, 1);
  add_quad(scene, "lamp", {1.8f, 1.8f, z - 0.02f}, {2.2f, 1.8f, z - 0.02f}, {2.2f, 2.2f, z - 0.02f},
           {1.8f, 2.2f, z - 0.02f}, lamp, 1);  // counter-clockwise from above: faces +z
  ASSERT_GT(scene.mesh.normal(scene.mesh.triangle_count() - 1).z(), 0.99f);
  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 1e-3, &stats);
  const double emitted = stats.emitted_power, reflected = stats.reflected_power;
  std::printf("emitted %.4g W, reflected %.4g W (%zu links)\n", emitted, reflected, stats.links);
  // The room is closed and the lamp faces the ceiling: every emitted watt lands on a wall of
  // ρ = 0.5 at the first bounce, so the reflected power is at least 0.5 × emitted (later bounces
  // only add). 0.45 leaves 10% for fcr's error at ε = 1e-3; before the fix it was 0.
  EXPECT_GT(reflected, 0.45 * emitted);
  EXPECT_GT(mean[0].mean(), 0.0f) << "the floor is lit (by the ceiling's reflection)";
}

}  // namespace
}  // namespace facerad::test
