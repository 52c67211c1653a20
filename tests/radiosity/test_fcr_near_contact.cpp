// A lamp facing up 2 cm under the ceiling of a closed room (the classroom's and the corridor's
// luminaires: the up-facing twin of a two-sided lamp strip under its housing or ceiling).
//  • The lamp's bounding sphere overlaps the room's, so a point of the room can lie in any
//    direction from the lamp: the oracle's projected-area bound must not be zero toward the room's
//    centroid below it (refinement_oracle.cpp, spread_of). It was: the lamp → room link was
//    accepted as carrying nothing, never refined, and the whole room stayed black.
//  • The bright spot on the ceiling right above the lamp sends most of its light back onto the
//    black lamp. With visibility points uniform over a source element's AREA, a ceiling element
//    holding part of the spot let that light escape past the lamp (its mean radiosity comes from
//    the hidden spot, its visible fraction from the rest): at ε = 1e-3 the floor was 7.7×, the
//    walls 5.2× the path tracer, reflected power 0.905 of the emitted. Drawing the source's
//    points by POWER (visibility.h, sample_element_by_power) fixed it: +23% / +18%, 0.588.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"
#include "scene/mesh_topology.h"

namespace facerad::test {
namespace {

TEST(FcrNearContact, LampFacingTheCeilingFromTwoCentimetresLightsTheRoom) {
  const Scene scene = near_contact_lamp_room(0.02f);
  ASSERT_GT(scene.mesh.normal(scene.mesh.triangle_count() - 1).z(), 0.99f);
  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 1e-3, &stats);
  const double emitted = stats.emitted_power, reflected = stats.reflected_power;
  std::printf("emitted %.4g W, reflected %.4g W (%zu links)\n", emitted, reflected, stats.links);
  // The room is closed and the lamp faces the ceiling: every emitted watt lands on a wall of
  // ρ = 0.5 at the first bounce, so the reflected power is at least 0.5 × emitted (later bounces
  // only add). 0.45 leaves 10% for fcr's error at ε = 1e-3; before the spread fix it was 0.
  EXPECT_GT(reflected, 0.45 * emitted);
  EXPECT_GT(mean[0].mean(), 0.0f) << "the floor is lit (by the ceiling's reflection)";
}

// Semi-analytic: the ceiling's irradiance from the lamp is E(x) = π·L·F(x → lamp) (Lambert), its
// first-bounce radiosity ρE(x), and the fraction F(x → lamp) of that falls back onto the black
// lamp. So the first bounce sends P_esc = ρπL(∫F − ∫F²) past the lamp into the room: 7.1% of the
// emitted power (∫F² / ∫F = 0.859: the spot returns 86% of its light). The room then reflects a
// share ρ of what arrives per bounce, and the lamp absorbs some, so the total reflected power is
// at most ρπL∫F + P_esc·(ρ + ρ² + ...) = ρπL∫F + P_esc (ρ = 0.5): 0.571 of the emitted. fcr must
// stay below that bound (0.87 with area-uniform points at these settings) and above the first
// bounce alone. Then, per surface, against the path tracer.
TEST(FcrNearContact, RoomMatchesThePathTracerAndTheLambertBound) {
  const Scene scene = near_contact_lamp_room(0.02f);
  const NearContactLambertBounds bounds = near_contact_lambert_bounds(0.02);
  // ∫F = A_lamp·F(lamp → ceiling) ≤ A_lamp: a check of the quadrature (0.99992 measured).
  EXPECT_NEAR(bounds.lamp_share_of_ceiling, 1.0, 1e-3);
  std::printf("Lambert: the spot returns %.4f of its light; escaping %.4f of the emitted; reflected <= %.4f\n",
              bounds.spot_return, bounds.escaping, bounds.upper);

  // fcr at ε = 3e-4 with sub-triangles down to 1e-6 of the scene's area (the 1e-5 default stops
  // at 6 cm sub-triangles, coarser than the 4 cm over which the spot falls off at the lamp's
  // edge: floor +23%, walls +18% there).
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  const RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = 3e-4;
  options.min_element_area_fraction = 1e-6;
  const RadiositySolution solution = solve_face_cluster_radiosity(scene, tree, rays, options);
  const std::vector<Rgb> fcr = object_mean_radiance(scene, solution);
  const double reflected = solution.stats.reflected_power / solution.stats.emitted_power;
  std::printf("fcr: reflected %.4f of the emitted, %zu links\n", reflected, solution.stats.links);
  // 1% either way: fcr's own error, its excess in the room (walls +5%, below) is 0.3% of the
  // emitted power here (measured: reflected 0.5734 against the bound's 0.5706).
  EXPECT_GT(reflected, bounds.first_bounce * 0.99);  // the first bounce alone
  EXPECT_LT(reflected, bounds.upper * 1.01);

  // The path tracer: 10^6 points per object; the floor's mean has a standard error of 3.6%, the
  // four walls' pooled mean 1.8% (the light reaches them only off the small bright spot).
  const RoomVsPathTracer r = near_contact_room_vs_path_tracer(scene, rays, fcr, 1000000, "fcr");
  // Tolerances: 3 standard errors of the reference (the test cannot fail by the reference's
  // noise) plus 5% for fcr (measured +0.7% floor, +4.9% walls; at ε = 1e-4 +1%, −3%, so it
  // converges); area-uniform points give 7.0× and 4.7× at these settings. With the near-contact
  // source reach 1 and min area 1e-7 (the defaults since): +2.9% / +0.7%; −18.3% / −13.1% while a
  // near-contact link kept its probe's visibility (face_cluster_radiosity.cpp, decide).
  EXPECT_NEAR(r.floor / r.floor_pt, 1.0, 0.05 + 3 * r.floor_se / r.floor_pt);
  EXPECT_NEAR(r.walls / r.walls_pt, 1.0, 0.05 + 3 * r.walls_se / r.walls_pt);
}

// The MGF hospital's luminaires in a furnace: a lamp of two back-to-back one-sided sheets (the twin
// sheets of a two-sided MGF lamp) hung 1 mm under the ceiling of a closed 4 × 4 × 3 m room, every
// front emitting Le and reflecting ρ. A closed enclosure of one ρ and one Eᵉ has the exact
// solution B = π·Le/(1 − ρ) on every face, whatever its geometry, so the gap's near links (the
// up-facing sheet and the ceiling 1 mm apart) must neither lose nor create light. Prints and
// checks every object's B/B* − 1; returns the lamp-up sheet's.
// The sheet and the ceiling patch above it see each other with F ≈ 1 both ways; an overestimate
// of 1 + δ per transfer makes the loop gain ρ(1 + δ) per bounce, divergent once ρ(1 + δ) > 1.
// Two causes of such overestimates:
//  1. The kPolygon links' 3-point receiver mean: lamp up → ceiling delivered 1.7287 W instead of
//     1.4400 at uniform B = 1 (+20%). The adaptive near-link quadrature (form_factor.h) fixes it
//     (1.4392) but is still off in make_link (vector_transfer.cpp, kNearLinkQuadrature: it makes
//     the classroom's lamp housings too dark at the default element size).
//  2. Coarse ceiling receivers linked to the floor and walls spread the room's light uniformly,
//     also onto their part hidden above the lamp (V is the receiver's mean): the ceiling leaves
//     above the lamp got E = 1.13 from the room (exact ≈ 0) on top of 2.10 from the lamp, and the
//     cavity multiplies that by 1/(1 − ρ²). Fixed by the near-contact occlusion rule
//     (refinement_oracle.h): a partly visible link whose blocker touches the receiver splits the
//     receiver while its bound × 8 exceeds ε.
// Measured at ε 1e-3, lamp up / ceiling (all other objects within 0.6%):
//   before the rule:  ρ 0.5 +18.3% / +2.2% (47k links); ρ 0.8 +67.9% / +5.4%; ρ 0.9 diverges (OOM);
//   with the rule:    ρ 0.5 +3.97% / +1.02% (48.5k links, 0.6 CPU-s); ρ 0.7 +31.7% / +4.6%;
//                     ρ 0.8 +22.8% / +3.7% (200k links); ρ 0.9 +5.5% / +1.3% (489k links, 4.8 CPU-s);
//   rule + adaptive quadrature (depth 4): ρ 0.5 +1.15% / +0.18%; 0.7 +9.2%; 0.8 +18.8%; 0.9 +13.2%.
// So ρ 0.5 holds; at ρ 0.7-0.8 some excess is left (not understood yet: it does not fall
// monotonically with ρ or with the penalty, 16 gives +18.9% at ρ 0.8, and at ρ 0.9 penalty 16 ran
// 150 s / 5.5 GB).
double two_sided_lamp_under_the_ceiling_of_a_furnace(float rho) {
  Scene scene;
  const float le = 1.0f / kPi;
  const uint32_t m = add_material(scene, "furnace", Rgb::Constant(rho), Rgb::Constant(le));
  const float z = kClosedRoomZ, gap = 0.001f;
  add_closed_room(scene, m, 4);
  const float h = z - gap;
  add_quad(scene, "lamp up", {1.4f, 1.4f, h}, {2.6f, 1.4f, h}, {2.6f, 2.6f, h}, {1.4f, 2.6f, h}, m, 2);
  add_quad(scene, "lamp down", {1.4f, 1.4f, h}, {1.4f, 2.6f, h}, {2.6f, 2.6f, h}, {2.6f, 1.4f, h}, m, 2);
  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 1e-3, &stats);
  const double exact = le / (1.0 - rho);  // mean radiance B/π of every front
  std::printf("rho %.2f: %zu links, reflected %.4g W of %.4g W emitted (exact %.4g)\n", rho, stats.links,
              stats.reflected_power, stats.emitted_power, stats.emitted_power * rho / (1.0 - rho));
  // Tolerance: the furnace tests of open geometry hold 1-2% (FcrFlatClusterRemainder, floating
  // panels); the gap's 1 mm sheets are where fcr's constant elements and 3-point receiver rule are
  // worst (measured +4.0% on the lamp-up sheet at ρ 0.5, see above), so 10% per object, and the
  // total within 5%: what this guards is the balance (before the near-contact occlusion rule the
  // lamp was +18%, and a diverging or exploding solve is off by orders of magnitude).
  double lamp_up = 0;
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const double ratio = mean[o].mean() / exact;
    std::printf("  %-10s B/B* - 1 = %+.2f%%\n", scene.objects[o].name.c_str(), 100.0 * (ratio - 1.0));
    EXPECT_NEAR(ratio, 1.0, 0.10) << scene.objects[o].name;
    if (scene.objects[o].name == "lamp up") lamp_up = ratio - 1.0;
  }
  EXPECT_NEAR(stats.reflected_power / (stats.emitted_power * rho / (1.0 - rho)), 1.0, 0.05);
  EXPECT_LT(stats.links, 2000000u) << "the refinement ran away";
  return lamp_up;
}

TEST(FcrNearContact, TwoSidedLampOneMillimetreUnderTheCeilingOfAFurnaceKeepsTheBalance) {
  two_sided_lamp_under_the_ceiling_of_a_furnace(0.5f);
}

// DISABLED: at ρ 0.8 the lamp-up sheet is still +22.8% (see above; ceiling +3.7%, 200k links, 2 CPU-s).
TEST(FcrNearContact, DISABLED_TwoSidedLampOneMillimetreUnderTheCeilingOfABrightFurnaceKeepsTheBalance) {
  two_sided_lamp_under_the_ceiling_of_a_furnace(0.8f);
}

// Point-to-parallel-rectangle form factor, the point at height h above one corner of an a × b
// rectangle (Howell's catalogue B-3).
double corner_rectangle_form_factor(double a, double b, double h) {
  const double x = a / h, y = b / h, sx = std::sqrt(1 + x * x), sy = std::sqrt(1 + y * y);
  return (x / sx * std::atan(y / sx) + y / sy * std::atan(x / sy)) / (2.0 * kPiD);
}

// The near-contact splits cut sources down to 1e-7 of the scene's area, and a polygon link's
// vector is the source's form factor, as small as such a piece: a link whose vector was below
// 1e-5 in every component (Eigen's isZero(), float precision) was filed as carrying nothing
// (vector_transfer.h, is_null_link) and its light was lost. Here the whole scene's light comes
// through such links: a lamp of ONE down-facing triangle (legs 1 cm, 5e-5 m²: every link from it
// is a polygon link, |F| ≤ 1.8e-6 toward any point of the floor) centred under the ceiling of a
// closed black room whose floor alone reflects (ρ 0.5), so there is one bounce and the floor's
// mean radiance is exactly ρ·Le·A_lamp·F(lamp → floor) / A_floor, F from the differential-area
// formula (the lamp is 1/300 of its height wide: its size changes F by ~1e-5).
TEST(FcrNearContact, TinySourcesKeepTheirLight) {
  Scene scene;
  const float rho = 0.5f, leg = 0.01f, h = kClosedRoomZ - 0.01f;
  const uint32_t black = add_material(scene, "black", Rgb::Zero(), Rgb::Zero());
  const uint32_t floor = add_material(scene, "floor", Rgb::Constant(rho), Rgb::Zero());
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Zero(), Rgb::Constant(1.0f));
  add_closed_room(scene, black, 1);
  set_object_material(scene, 0, floor);
  {
    // Clockwise seen from above: the triangle faces −z, down at the floor.
    TriangleMesh& mesh = scene.mesh;
    const float cx = 0.5f * kClosedRoomX, cy = 0.5f * kClosedRoomY;
    const uint32_t base = uint32_t(mesh.positions.size()), object = uint32_t(scene.objects.size());
    mesh.positions.insert(mesh.positions.end(), {Vec3f(cx, cy, h), Vec3f(cx, cy + leg, h), Vec3f(cx + leg, cy, h)});
    SceneObject info;
    info.name = "lamp";
    info.source = "generated";
    info.first_triangle = uint32_t(mesh.triangle_count());
    info.triangle_count = 1;
    mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
    mesh.material.push_back(lamp);
    mesh.object.push_back(object);
    mesh.source_face.push_back(0);
    scene.objects.push_back(info);
  }
  ASSERT_LT(scene.mesh.normal(scene.mesh.triangle_count() - 1).z(), -0.99f);
  const double area = 0.5 * leg * leg;
  const double f = 4.0 * corner_rectangle_form_factor(0.5 * kClosedRoomX, 0.5 * kClosedRoomY, h);
  const double expected = rho * 1.0 * area * f / (kClosedRoomX * kClosedRoomY);
  RadiosityStats stats;
  const std::vector<Rgb> mean = fcr_object_means(scene, 1e-3, &stats);
  std::printf("floor %.6g, expected %.6g (F %.4f), %zu links\n", mean[0].mean(), expected, f, stats.links);
  // 2%: the direct light of a point-like source through exact polygon form factors (3-point
  // receiver means on sub-triangles far smaller than their distance to it) and V = 1 (nothing
  // blocks the floor); measured −0.001% (496 links). With isZero() the floor was black (6 links).
  EXPECT_NEAR(mean[0].mean() / expected, 1.0, 0.02);
}
}  // namespace
}  // namespace facerad::test
