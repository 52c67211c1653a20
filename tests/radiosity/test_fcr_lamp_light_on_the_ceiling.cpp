// A lamp facing up 2 cm under a ceiling (the MGF corridor's bovenlicht, two-sided and black, 2 cm
// under its ceiling) lights the ceiling with E(x) = π·L·F(x → lamp) (Lambert): ≈ M right above
// it, M/2 at its edge, falling to a few percent within 5 cm outside. The ceiling is cut along the
// lamp's outline (as render's --imprint-lamps does): what lands OUTSIDE the outline is the light
// the room can see; what lands over the lamp goes mostly back onto it. The outside pieces receive
// their light in a thin band along the edge, which a polygon link's fixed 3-point receiver rule
// samples away from, while right over the lamp it overestimates (vector_transfer.cpp). Everything
// but the ceiling is black, so each ceiling piece's light is the lamp's alone, one bounce.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

TEST(FcrLampLightOnTheCeiling, TheCeilingOutsideTheLampsOutlineGetsItsShare) {
  constexpr float x = kClosedRoomX, y = kClosedRoomY, z = kClosedRoomZ, gap = 0.02f, lo = 1.8f, hi = 2.2f;
  constexpr float rho = 0.5f;
  Scene scene;
  const uint32_t black = add_material(scene, "black", Rgb::Zero(), Rgb::Zero());
  const uint32_t ceiling = add_material(scene, "ceiling", Rgb::Constant(rho), Rgb::Zero());
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Zero(), Rgb::Constant(1.0f));
  add_quad(scene, "floor", {0, 0, 0}, {x, 0, 0}, {x, y, 0}, {0, y, 0}, black, 1);
  add_quad(scene, "x-", {0, 0, 0}, {0, y, 0}, {0, y, z}, {0, 0, z}, black, 1);
  add_quad(scene, "x+", {x, 0, 0}, {x, 0, z}, {x, y, z}, {x, y, 0}, black, 1);
  add_quad(scene, "y-", {0, 0, 0}, {0, 0, z}, {x, 0, z}, {x, 0, 0}, black, 1);
  add_quad(scene, "y+", {0, y, 0}, {x, y, 0}, {x, y, z}, {0, y, z}, black, 1);
  // The ceiling (facing down) in 3 × 3 pieces cut at the lamp's outline; the middle one is over it.
  const float cuts[4] = {0, lo, hi, x};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const float x0 = cuts[i], x1 = cuts[i + 1], y0 = cuts[j], y1 = cuts[j + 1];
      add_quad(scene, i == 1 && j == 1 ? "over the lamp" : "around", {x0, y0, z}, {x0, y1, z}, {x1, y1, z},
               {x1, y0, z}, ceiling, 1);
    }
  const float h = z - gap;  // counter-clockwise seen from above: the lamp faces +z, the ceiling
  add_quad(scene, "lamp", {lo, lo, h}, {hi, lo, h}, {hi, hi, h}, {lo, hi, h}, lamp, 1);

  // Exact: ∫F over the piece over the lamp (1 mm cells, midpoint rule: F is smooth at 2 cm);
  // ∫F over the whole ceiling is A_lamp·F(lamp → ceiling) = 0.16 × 0.99992 (near_contact_lambert_bounds'
  // quadrature), the outside pieces the difference.
  double over = 0;
  const int n = 400;
  const double cell = double(hi - lo) / n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      over += square_form_factor(lo + (i + 0.5) * cell, lo + (j + 0.5) * cell, lo, hi, gap) * cell * cell;
  const double total = near_contact_lambert_bounds(gap).lamp_share_of_ceiling * 0.16, around = total - over;

  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 2e-4, &stats);  // render's ε
  // Received light per unit L of the lamp: π·(mean radiance)·area / (ρ·π) = ∫F.
  double got_over = 0, got_around = 0;
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const SceneObject& object = scene.objects[o];
    double area = 0;
    for (uint32_t t = object.first_triangle; t < object.first_triangle + object.triangle_count; ++t)
      area += scene.mesh.area(t);
    const double received = mean[o].mean() * area / rho;
    if (object.name == "over the lamp") got_over += received;
    if (object.name == "around") got_around += received;
  }
  std::printf("over the lamp %.5f (exact %.5f, %+.1f%%), around it %.5f (exact %.5f, %+.1f%%), %zu links\n", got_over,
              over, 100 * (got_over / over - 1), got_around, around, 100 * (got_around / around - 1), stats.links);
  // 3%: the adaptive receiver quadrature is within 0.2% of a brute force (form_factor.h), the rest
  // is ε's refinement. Measured (ε 2e-4): around −0.1%, over +0.0%; with the 3-point rule for the
  // lamp's links −11.6% / +0.0%.
  EXPECT_NEAR(got_around / around, 1.0, 0.03);
  EXPECT_NEAR(got_over / over, 1.0, 0.03);
}

}  // namespace
}  // namespace facerad::test
