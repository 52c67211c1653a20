// The final gather on a small object next to large ones: a pillar from floor to ceiling in a
// furnace room (every front ρ = 0.5, Eᵉ = 1 W/m², so B = Eᵉ/(1 − ρ) = 2 on every face, exactly).
// The pillar's light comes mostly through point links from the room's big face clusters whose
// centroids lie metres away while their faces touch the pillar's foot and head: the solver gives
// such near cluster links the transfer of their own visibility pairs (vector_transfer.h,
// PointLinkPairs), and the gather must re-evaluate them the same way, not by the centroid point
// law (the MGF corridor's pillar, rood, came out −10% through the gather and −1.6% flat).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/final_gather.h"
#include "render/sampling.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/mesh_weld.h"

namespace facerad::test {
namespace {

// A 4 m furnace cube (add_furnace_room_walls, each quad cut n × n) with an open
// 24-sided tube of radius 0.15 m standing from the floor to the ceiling at (2, 2.5), fronts out.
Scene furnace_room_with_pillar(size_t* room_triangles, float gap, int n) {
  Scene scene;
  const Rgb reflectance = Rgb::Constant(0.5f), emission = Rgb::Constant(1.0f / kPi);
  const uint32_t room = add_material(scene, "room", reflectance, emission);
  const uint32_t pillar = add_material(scene, "pillar", reflectance, emission);
  add_furnace_room_walls(scene, room, n);
  *room_triangles = scene.mesh.triangle_count();
  constexpr int kSides = 24, kRows = 10;
  constexpr float kRadius = 0.15f, kX = 2.0f, kHeight = 4.0f;
  const float kY = 4.0f - gap - kRadius;
  auto corner = [&](int i, int j) {
    const float a = 2.0f * kPi * float(i % kSides) / float(kSides);
    return Vec3f(kX + kRadius * std::cos(a), kY + kRadius * std::sin(a), kHeight * float(j) / float(kRows));
  };
  for (int j = 0; j < kRows; ++j)
    for (int i = 0; i < kSides; ++i) {
      // Counter-clockwise seen from outside.
      add_triangle(scene, corner(i, j), corner(i + 1, j), corner(i + 1, j + 1), pillar);
      add_triangle(scene, corner(i, j), corner(i + 1, j + 1), corner(i, j + 1), pillar);
    }
  finish_scene(scene, "furnace room with pillar");
  weld_vertices(scene.mesh);
  return scene;
}

struct Means {
  double gather = 0, point_law = 0, flat = 0;
};

// Mean outgoing radiance over triangles [first, end) by area, at points stratified by area, each
// gathered on its own (its own visibility rays and roulette picks), with the near-field links
// (gather) and with the point law for them (point_law), and the solution's own (flat).
Means object_means(const Scene& scene, const RayScene& rays, const FcrResult& result, size_t first, size_t end) {
  GatherOptions options;  // render's defaults: one visibility ray per link per point
  GatherOptions point_law = options;
  point_law.near_field_links = false;
  const GatherContext context = make_gather_context(scene, result, options);
  const ElementHierarchy& h = result.hierarchy;
  const TriangleMesh& mesh = scene.mesh;
  const AreaStratifiedPoints points(mesh, first, end);
  Pcg32 rng(23, first);
  Means m;
  size_t visibility_rays = 0;
  constexpr int kPoints = 4000;
  for (int i = 0; i < kPoints; ++i) {
    const auto [t, x] = points(i, kPoints, rng);
    m.gather += gather_radiance(context, rays, t, x, options, rng, visibility_rays)[0];
    m.point_law += gather_radiance(context, rays, t, x, point_law, rng, visibility_rays)[0];
    const uint32_t leaf = context.leaf_at(t, x);
    m.flat += (h.face_emitted_radiosity[t][0] + h.face_reflectance[t][0] * result.face_irradiance(leaf, h.face_normal[t], 0)) / kPi;
  }
  m.gather /= kPoints;
  m.point_law /= kPoints;
  m.flat /= kPoints;
  return m;
}

// The pillar 5 cm from a wall meshed 8 × 8 per 2 m quad (its clusters are point-link sources of
// many triangles, right beside the pillar), at render's default ε. Measured (4000 points per
// object; gather / point law / flat, L/L* − 1):
//   this scene, ε 2e-4:            pillar −2.6% / −12.1% / −1.1%, room −0.4% / −0.8% / −0.4%
//   ε 1e-3:                        pillar −3.7% / −14.4% / −1.5%
//   30 cm from the wall, ε 2e-4:   pillar −1.7% / −5.0% / −1.1%
//   walls one quad per 2 m (their links are mostly polygon links): pillar −0.8% / −0.8% / +0.1%
// So the point law loses a tenth of the pillar's light exactly where near cluster links carry it,
// and the near-field transfer keeps the gather within ~1.5 points of the solution's own (flat).
TEST(GatherSmallObject, PillarBesideAWallInAFurnaceRoomGetsTheFurnaceLightThroughTheGather) {
  size_t room_triangles = 0;
  const Scene scene = furnace_room_with_pillar(&room_triangles, 0.05f, 8);
  RayScene rays(scene.mesh);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  FcrOptions fcr;
  fcr.error = 2e-4;  // render's default
  const FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, fcr);
  const double exact = 2.0 / kPiD;  // B = 2, radiance B/π
  const Means room = object_means(scene, rays, result, 0, room_triangles);
  const Means pillar = object_means(scene, rays, result, room_triangles, scene.mesh.triangle_count());
  size_t near_field = 0;
  for (const Link& link : result.links) near_field += link.near_field ? 1 : 0;
  std::printf("%zu links (%zu near-field); L/L* - 1: room gather %+.2f%% point law %+.2f%% flat %+.2f%%; pillar "
              "gather %+.2f%% point law %+.2f%% flat %+.2f%%\n",
              result.links.size(), near_field, 100 * (room.gather / exact - 1), 100 * (room.point_law / exact - 1),
              100 * (room.flat / exact - 1), 100 * (pillar.gather / exact - 1), 100 * (pillar.point_law / exact - 1),
              100 * (pillar.flat / exact - 1));
  // The scene exercises what it tests: most links are near-field ones (measured 96k of 157k).
  EXPECT_GT(near_field, result.links.size() / 4);
  // The room: 2%, as the knot's furnace room (test_gather_curved.cpp).
  EXPECT_NEAR(room.gather / exact - 1, 0.0, 0.02);
  EXPECT_NEAR(room.flat / exact - 1, 0.0, 0.02);
  // The pillar's solution: 3% (measured −1.1%; −1.5% at ε 1e-3).
  EXPECT_NEAR(pillar.flat / exact - 1, 0.0, 0.03);
  // Through the gather: 5%, the MGF comparisons' bar (MgfCompare), which the point law fails
  // (−12.1%) and the near-field links pass with 2.4 points to spare (−2.6%; −3.7% at ε 1e-3). The
  // mean's own noise over 4000 points, one visibility ray per link each, is well under 1%.
  EXPECT_NEAR(pillar.gather / exact - 1, 0.0, 0.05);
}

}  // namespace
}  // namespace facerad::test
