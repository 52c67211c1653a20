// Light must not leak through walls. Two rooms share a partition; only room A is lit. The dark
// room B receives nothing in truth (the partition is opaque and watertight), so every face of B
// must stay black. What could leak: a coarse link whose source cluster holds both sides of the
// partition (its lit side's power radiated toward B through visibility samples taken on its dark
// side), the source-side isotropic remainder (S − |P⃗|)/4 of a folded source (vector_transfer.h),
// or a two-sided sheet's twin. Both variants are refined at the default oracle settings.
#include <gtest/gtest.h>

#include <cstdio>

#include "radiosity_test_scenes.h"
#include "scene/two_sided.h"

namespace facerad::test {
namespace {

// Room A is [0,2]×[0,2]×[0,2], room B [2+t, 4+t]×[0,2]×[0,2]; each has five inward walls (no
// wall on the partition side). `partition` adds what closes them between x = 2 and x = 2 + t.
// A light 0.6 × 0.6 under A's ceiling, facing down.
Scene two_rooms(float t, uint32_t& first_dark_object, uint32_t& dark_objects, bool box_partition) {
  Scene scene;
  const uint32_t wall = add_material(scene, "wall", Rgb::Constant(0.7f), Rgb::Zero());
  const uint32_t light = add_material(scene, "light", Rgb::Constant(0.0f), Rgb::Constant(10.0f));
  const uint32_t sheet = add_material(scene, "sheet", Rgb::Constant(0.7f), Rgb::Zero(), /*two_sided=*/true);
  auto room = [&](const std::string& name, float x0, float x1, bool open_high_x) {
    const int n = 4;
    add_quad(scene, name + " floor", {x0, 0, 0}, {x1, 0, 0}, {x1, 2, 0}, {x0, 2, 0}, wall, n);
    add_quad(scene, name + " ceiling", {x0, 0, 2}, {x0, 2, 2}, {x1, 2, 2}, {x1, 0, 2}, wall, n);
    add_quad(scene, name + " y-", {x0, 0, 0}, {x0, 0, 2}, {x1, 0, 2}, {x1, 0, 0}, wall, n);
    add_quad(scene, name + " y+", {x0, 2, 0}, {x1, 2, 0}, {x1, 2, 2}, {x0, 2, 2}, wall, n);
    if (open_high_x)
      add_quad(scene, name + " x-", {x0, 0, 0}, {x0, 2, 0}, {x0, 2, 2}, {x0, 0, 2}, wall, n);
    else
      add_quad(scene, name + " x+", {x1, 0, 0}, {x1, 0, 2}, {x1, 2, 2}, {x1, 2, 0}, wall, n);
  };
  room("A", 0, 2, true);
  add_quad(scene, "light", {0.7f, 0.7f, 1.99f}, {0.7f, 1.3f, 1.99f}, {1.3f, 1.3f, 1.99f}, {1.3f, 0.7f, 1.99f}, light, 1);
  if (box_partition) {
    // A thick wall as one closed, outward-facing box: its −x face lights room A, its +x face is
    // room B's wall, and its other four faces close the gap (facing out of the building).
    SurfaceMesh box = make_box(Vec3f(2, 0, 0), Vec3f(2 + t, 2, 2));
    add_surface_mesh(scene, "partition", box, wall);
  } else {
    // A single two-sided sheet at x = 2 (t = 0): its front lights A, its back is B's wall.
    add_quad(scene, "partition", {2, 0, 0}, {2, 0, 2}, {2, 2, 2}, {2, 2, 0}, sheet, 4);  // front −x
  }
  first_dark_object = uint32_t(scene.objects.size());
  room("B", 2 + t, 4 + t, false);
  dark_objects = uint32_t(scene.objects.size()) - first_dark_object;
  return scene;
}

// Objects first_dark.. are room B's (and, on a split scene, the twin sheets appended after them).
void expect_dark_room_black(const Scene& scene, uint32_t first_dark, double tolerance, const char* what) {
  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 1e-3, &stats);
  double lit = 0, dark = 0;
  for (uint32_t o = 0; o < 5; ++o) lit += mean[o].mean() / 5.0;  // room A's five walls
  for (uint32_t o = first_dark; o < scene.objects.size(); ++o) {
    std::printf("  %-12s mean L = %.3g\n", scene.objects[o].name.c_str(), double(mean[o].mean()));
    dark = std::max(dark, double(mean[o].mean()));
  }
  std::printf("%s: room A mean L %.4g, brightest wall of room B %.3g (%zu links)\n", what, lit, dark,
              stats.links);
  ASSERT_GT(lit, 0.1);
  // In truth room B is exactly black; `tolerance` is relative to room A's mean radiance.
  EXPECT_LT(dark, tolerance * lit) << what << ": light leaks into the dark room";
}

TEST(FcrNoLeak, ThickWallAsClosedBoxKeepsTheDarkRoomBlack) {
  uint32_t first = 0, count = 0;
  const Scene scene = two_rooms(0.2f, first, count, true);
  EXPECT_EQ(count, 5u);
  // Measured: room B ~1e-29 of room A (nothing but denormal round-off) before and after the
  // source-side remainder: the box's P⃗ is its lit face's, S = |P⃗|, so nothing shines from its
  // dark side. Any link carrying A's light into B would show at the percent level.
  expect_dark_room_black(scene, first, 1e-6, "closed-box wall");
}

TEST(FcrNoLeak, TwoSidedSheetKeepsTheDarkRoomBlack) {
  uint32_t first = 0, count = 0;
  const Scene scene = two_rooms(0.0f, first, count, false);
  // fcr is one-sided: the sheet becomes twin one-sided faces (scene/two_sided.h), as the app does.
  const TwoSidedSplit split = split_two_sided(scene);
  ASSERT_EQ(split.scene.objects.size(), scene.objects.size() + 1);  // + "partition (back)", B's side
  // Measured: the brightest surface of room B (the twin sheet itself) at 6.7e-4 of room A's
  // radiance, B's walls at 2e-4, the same with and without the source-side remainder and the
  // frontier clamp (HEAD 17e6a02: 6.4e-4): light that crosses the 4ε gap between a face and its
  // twin along the lines where the sheet meets floor and ceiling (scene/two_sided.h). 2e-3 keeps
  // 3× margin over that and still catches a real leak (a coincident twin leaked +62%).
  expect_dark_room_black(split.scene, first, 2e-3, "two-sided sheet");
}

}  // namespace
}  // namespace facerad::test
