// Progressive radiosity with a black lamp facing UP 2 cm under the ceiling of a closed room (the
// classroom's, corridor's and hospital's luminaires: the up-facing side of a lamp strip under its
// ceiling). The lamp lights a bright spot on the ceiling right above itself and hides that spot
// from the room. A ceiling patch that keeps ONE unshot radiosity and shoots it from points spread
// uniformly over its area lets the spot's light leave from the parts the room can see: with
// patches only (element_level 0, the solver before elements) at --mesh-area 0.1 the floor came out
// 4.57×, the walls 3.53× the path tracer, the reflected power 0.994 of the emitted (bound 0.571).
// Patches must shoot from where their unshot power is: per-element unshot radiosity and
// power-drawn shooter samples (progressive_radiosity.cpp, ShotContext).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "radiosity/progressive_radiosity.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

constexpr double kGapM = 0.02;

// The Lambert bounds on the reflected power are near_contact_lambert_bounds' (derivation there).
TEST(ProgressiveNearContact, RoomMatchesThePathTracerAndTheLambertBound) {
  const Scene scene = near_contact_lamp_room(float(kGapM));
  ASSERT_EQ(scene.objects.size(), 7u);
  ASSERT_GT(scene.mesh.normal(scene.mesh.triangle_count() - 1).z(), 0.99f);
  const RayScene rays(scene.mesh);
  const NearContactLambertBounds bounds = near_contact_lambert_bounds(kGapM);
  std::printf("Lambert: first bounce %.4f, reflected <= %.4f of the emitted\n", bounds.first_bounce, bounds.upper);

  // The setting the defect was measured at (--mesh-area 0.1: 0.03-0.09 m² patches, 1538 of them),
  // the default 16 elements per patch, the app's 8 shooter samples, converged to 0.1% unshot with no ambient term (it is never shot, and the
  // energy balance below is about the shot transport).
  ProgressiveOptions options;
  options.max_patch_area = 0.1f;
  options.shooter_samples = 8;
  options.threshold = 1e-3f;
  options.ambient = false;
  const RadiositySolution solution = solve_progressive_radiosity(scene, rays, options);
  const std::vector<Rgb> progressive = object_mean_radiance(scene, solution);
  const double reflected = solution.stats.reflected_power / solution.stats.emitted_power;
  std::printf("progressive: reflected %.4f of the emitted, %zu patches, %zu shots, %zu rays\n", reflected,
              solution.stats.elements, solution.stats.links, solution.stats.rays);
  // Between the first bounce alone and the Lambert bound, 1% either way for the Monte Carlo
  // error of the Wallace estimate (measured 0.553 against 0.500 and 0.571; patches shooting one
  // radiosity from area-uniform points gave 0.994).
  EXPECT_GT(reflected, 0.99 * bounds.first_bounce);
  EXPECT_LT(reflected, 1.01 * bounds.upper);

  // The path tracer: the floor's mean and the four walls' pooled mean.
  const RoomVsPathTracer r = near_contact_room_vs_path_tracer(scene, rays, progressive, 400000, "progressive");
  // Tolerances: 3 standard errors of the reference (so its noise cannot fail the test; 400k
  // points per object give the floor 5.6%, the walls' pooled mean 2.9%) plus 5% for progressive
  // radiosity itself, as fcr's test allows: its 6 cm elements are coarser than the ~4 cm over which
  // the spot falls off at the lamp's edge (measured floor −4.5%, walls −3.3% with Lambert's factor
  // at the element points of every near receiver, the same with the adaptive elements at
  // element_split_power 1e-5, −4.6% / −5.3% before; patches without elements: +357%, +253%).
  EXPECT_NEAR(r.floor / r.floor_pt, 1.0, 0.05 + 3 * r.floor_se / r.floor_pt);
  EXPECT_NEAR(r.walls / r.walls_pt, 1.0, 0.05 + 3 * r.walls_se / r.walls_pt);
}

}  // namespace
}  // namespace facerad::test
