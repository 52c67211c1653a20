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

constexpr double kRho = 0.5, kGapM = 0.02, kLampLo = 1.8, kLampHi = 2.2;

// Point-to-parallel-rectangle form factor, the point at height h above one corner of an a × b
// rectangle (Howell's catalogue B-3).
double corner_form_factor(double a, double b, double h) {
  const double A = a / h, B = b / h, sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * kPiD);
}

// F from the ceiling point (px, py) to the lamp square [lo, hi]² a height h below it (signed corner
// rectangles, inclusion–exclusion).
double lamp_form_factor(double px, double py, double lo, double hi, double h) {
  auto corner = [&](double u, double v) {
    return (u >= 0 ? 1 : -1) * (v >= 0 ? 1 : -1) * corner_form_factor(std::abs(u), std::abs(v), h);
  };
  return corner(hi - px, hi - py) - corner(lo - px, hi - py) - corner(hi - px, lo - py) + corner(lo - px, lo - py);
}

// Semi-analytic bounds on the room's reflected power, as fractions of the emitted power πL·A_lamp.
// The ceiling's irradiance from the lamp is πL·F(x → lamp) (Lambert), so the first bounce reflects
// ρπL∫F (every emitted watt lands on the ceiling: the room is closed and the lamp faces it). The
// share F(x → lamp) of each point's reflected light falls back on the black lamp, so only
// P_esc = ρπL(∫F − ∫F²) reaches the room; the room reflects at most ρ of what it receives per bounce
// and the lamp absorbs some, so reflected ≤ ρπL∫F + P_esc(ρ + ρ² + ...) = ρπL∫F + P_esc at ρ = ½.
struct LambertBounds {
  double first_bounce, upper;
};

LambertBounds lambert_bounds() {
  // 2.5 mm cells over [1.5, 2.5]² (F falls from 1 to 0 over ~4 cm at the lamp's edge), 2 cm cells
  // elsewhere (F < 1e-4 there, F² negligible).
  double sum_f = 0, sum_f2 = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const double lo = pass == 0 ? 1.5 : 0.0, hi = pass == 0 ? 2.5 : 4.0;
    const int n = pass == 0 ? 400 : 200;
    const double cell = (hi - lo) / n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double px = lo + (i + 0.5) * cell, py = lo + (j + 0.5) * cell;
        if (pass == 1 && px > 1.5 && px < 2.5 && py > 1.5 && py < 2.5) continue;
        const double f = lamp_form_factor(px, py, kLampLo, kLampHi, kGapM);
        sum_f += f * cell * cell;
        sum_f2 += f * f * cell * cell;
      }
  }
  const double emitted = kPiD * 0.16;
  return {kRho * kPiD * sum_f / emitted, kRho * kPiD * (2 * sum_f - sum_f2) / emitted};
}

TEST(ProgressiveNearContact, RoomMatchesThePathTracerAndTheLambertBound) {
  const Scene scene = near_contact_lamp_room(float(kGapM));
  ASSERT_EQ(scene.objects.size(), 7u);
  ASSERT_GT(scene.mesh.normal(scene.mesh.triangle_count() - 1).z(), 0.99f);
  const RayScene rays(scene.mesh);
  const LambertBounds bounds = lambert_bounds();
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

  // The path tracer: the floor's mean and the four walls' pooled mean (the light reaches them only
  // off the small bright spot, so each path-traced point is noisy).
  const PathTracedMeans reference = object_mean_radiance_path_traced(scene, rays, 400000, 3);
  const double floor_pt = reference.mean[0][0], floor_se = reference.standard_error[0][0];
  double walls_pt = 0, walls_var = 0, walls = 0;
  for (int o = 2; o < 6; ++o) {
    walls_pt += 0.25 * reference.mean[o][0];
    walls_var += 0.0625 * reference.standard_error[o][0] * reference.standard_error[o][0];
    walls += 0.25 * progressive[o][0];  // the four walls have equal areas
  }
  const double walls_se = std::sqrt(walls_var);
  std::printf("floor: progressive %.4g, path traced %.4g ± %.2g (%+.1f%%)\n", progressive[0][0], floor_pt, floor_se,
              100 * (progressive[0][0] / floor_pt - 1));
  std::printf("walls: progressive %.4g, path traced %.4g ± %.2g (%+.1f%%)\n", walls, walls_pt, walls_se,
              100 * (walls / walls_pt - 1));
  // Tolerances: 3 standard errors of the reference (so its noise cannot fail the test; 400k
  // points per object give the floor 5.6%, the walls' pooled mean 2.9%) plus 5% for progressive
  // radiosity itself, as fcr's test allows: its 6 cm elements are coarser than the ~4 cm over which
  // the spot falls off at the lamp's edge (measured floor −4.6%, walls −5.3%; patches without
  // elements: +357%, +253%).
  EXPECT_NEAR(progressive[0][0] / floor_pt, 1.0, 0.05 + 3 * floor_se / floor_pt);
  EXPECT_NEAR(walls / walls_pt, 1.0, 0.05 + 3 * walls_se / walls_pt);
}

}  // namespace
}  // namespace facerad::test
