// A scene with a perfectly white surface (ρ = 1 in some channel) and a black curved object.
//
// Where max ρ = 1 the physical irradiance bound max Eᵉ/(1 − max ρ) (face_cluster_radiosity.h,
// irradiance_bound) is infinite, and a black cluster's cap on what it reflects, ρA · bound, was
// 0 · ∞ = NaN. The reflected power the sweeps converge on was then NaN, so the stopping test
// (|change| ≤ tolerance × power) never held and every round ran all max_iterations (1000) sweeps:
// the MGF hospital (13 reflectances clamped to 1, black lamp housings) spent 111 of its 131 s wall
// in the solve at --error 1e-3 (4.2 CPU-s for the whole command after, 23.8 before), with the
// same image (per-surface means within 1.2%). The answer itself barely moves with ρ from 0.999 to
// 1, so the solve at ρ = 1 must stop as soon as the one at 0.999 does and agree with it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "radiosity_test_scenes.h"
#include "scene/procedural_mesh.h"

namespace facerad::test {
namespace {

// open_room (light escapes, so even ρ = 1 walls converge) with its wall's red reflectance set to
// `wall_red`, and a black sphere (a non-planar cluster that reflects nothing) floating in it.
Scene white_wall_room(float wall_red) {
  Scene scene = open_room(8);
  for (auto& m : scene.materials)
    if (m.name == "wall") m.reflectance[0] = wall_red;
  const uint32_t black = add_material(scene, "black", Rgb::Zero(), Rgb::Zero());
  SphereShape shape;
  shape.radius_m = 0.2f;
  SurfaceMesh sphere = make_sphere(shape, sphere_frequency_for(320));
  scale_and_translate(sphere, Vec3f::Ones(), Vec3f(0.0f, 0.0f, 0.45f));
  add_surface_mesh(scene, "sphere", sphere, black);
  return scene;
}

// The largest "iterations" of the solve's rounds, and whether every round's reflected power is finite.
size_t most_sweeps(const RadiosityStats& stats, bool* all_finite) {
  size_t most = 0;
  *all_finite = true;
  for (const std::string& round : stats.rounds_json) {
    const size_t at = round.find("\"iterations\": ");
    if (at != std::string::npos) most = std::max(most, size_t(std::stoul(round.substr(at + 14))));
    const size_t power = round.find("\"reflected_power\": ");
    if (power != std::string::npos) *all_finite = *all_finite && std::isfinite(std::stod(round.substr(power + 19)));
  }
  return most;
}

TEST(FcrWhiteSurface, AWhiteWallAndABlackSphereConvergeLikeAnAlmostWhiteWall) {
  RadiosityStats white_stats, grey_stats;
  const auto white = fcr_object_means(white_wall_room(1.0f), 1e-3, &white_stats);
  const auto grey = fcr_object_means(white_wall_room(0.999f), 1e-3, &grey_stats);
  bool white_finite = false, grey_finite = false;
  const size_t white_sweeps = most_sweeps(white_stats, &white_finite);
  const size_t grey_sweeps = most_sweeps(grey_stats, &grey_finite);
  std::printf("  wall red 1: %zu rounds, most sweeps %zu, reflected %.6g W; 0.999: %zu rounds, most sweeps %zu, "
              "reflected %.6g W\n",
              white_stats.rounds_json.size(), white_sweeps, white_stats.reflected_power, grey_stats.rounds_json.size(),
              grey_sweeps, grey_stats.reflected_power);
  EXPECT_TRUE(white_finite) << "a round's reflected power is not finite";
  EXPECT_TRUE(grey_finite);
  // Before the fix: 1000 (FcrOptions::max_iterations) in every round at ρ = 1. The two scenes
  // differ by 0.1% in one channel of one surface, which cannot cost more than a few sweeps.
  EXPECT_LE(white_sweeps, grey_sweeps + 5);
  EXPECT_LT(white_sweeps, 100u);
  // Same answer: the wall's red radiosity scales by at most 1/0.999 (+ its interreflection with
  // the floor, ρ 0.6), so 0.5% covers it; green and blue are the same scene.
  ASSERT_EQ(white.size(), grey.size());
  for (size_t o = 0; o < white.size(); ++o)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(white[o][c], grey[o][c], 5e-3 * std::max(1e-3f, grey[o][c])) << o << " " << c;
  EXPECT_NEAR(white_stats.reflected_power, grey_stats.reflected_power, 5e-3 * grey_stats.reflected_power);
}

}  // namespace
}  // namespace facerad::test
