// The final gather on a curved receiver lit from every side: a knot floating in a furnace room
// (every front ρ = 0.5, Eᵉ = 1 W/m², so B = Eᵉ/(1 − ρ) = 2 on every face, exactly). The solver's
// vector irradiance cancels at a curved cluster and gives the cancelled part back as an isotropic
// remainder (FcrResult::ambient_irradiance) to the flat and smooth displays; the gather instead
// re-evaluates each link at the pixel with the pixel's own normal (no cancellation) and folds the
// weak ones with Russian roulette (unbiased toward that per-point value). Both must give the knot
// the furnace's light in the mean.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/final_gather.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/mesh_weld.h"
#include "scene/procedural_mesh.h"

namespace facerad::test {
namespace {

// A 4 m furnace cube (walls 2 × 2 quads, fronts inward) with the museum's trefoil knot (~600
// faces, 1 m across) at its centre: the scene of tests/radiosity/test_fcr_curved_receiver.cpp.
Scene furnace_room_with_knot(size_t* room_triangles) {
  Scene scene;
  const Rgb reflectance = Rgb::Constant(0.5f), emission = Rgb::Constant(1.0f / kPi);
  const uint32_t room = add_material(scene, "room", reflectance, emission);
  const uint32_t statue = add_material(scene, "statue", reflectance, emission);
  add_furnace_room_walls(scene, room, 1);
  *room_triangles = scene.mesh.triangle_count();
  TubeKnotShape knot;
  knot.major_radius_m = 0.39f;
  knot.knot_radius_m = 0.195f;
  knot.tube_radius_m = 0.105f;
  const std::array<int, 2> segments = tube_segments_for(knot, 600);
  SurfaceMesh mesh = make_tube_knot(knot, segments[0], segments[1]);
  scale_and_translate(mesh, Vec3f::Ones(), Vec3f(2.0f, 2.0f, 2.0f));
  TriangleMesh& m = scene.mesh;
  const uint32_t base = uint32_t(m.positions.size());
  m.positions.insert(m.positions.end(), mesh.positions.begin(), mesh.positions.end());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) m.indices.push_back(base + mesh.indices[3 * t + k]);
    m.material.push_back(statue);
    m.object.push_back(0);
    m.source_face.push_back(uint32_t(m.material.size() - 1));
  }
  finish_scene(scene, "furnace room with knot");
  weld_vertices(scene.mesh);
  return scene;
}

TEST(GatherCurvedReceiver, KnotInFurnaceRoomGetsTheFurnaceLightInGatherAndFlat) {
  size_t room_triangles = 0;
  const Scene scene = furnace_room_with_knot(&room_triangles);
  RayScene rays(scene.mesh);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  FcrOptions fcr;
  fcr.error = 1e-3;  // as the solver's own knot test
  const FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, fcr);
  GatherOptions options;
  options.rays_per_link = 4;
  if (const char* r = std::getenv("FACERAD_GATHER_ROULETTE")) options.roulette_share = float(std::atof(r));
  const GatherContext context = make_gather_context(scene, result, options);
  const ElementHierarchy& h = result.hierarchy;

  // Mean outgoing radiance over each object by area: 4000 points per object, each gathered on
  // its own (its own roulette picks and visibility rays).
  const TriangleMesh& mesh = scene.mesh;
  struct Means {
    double gather = 0, flat = 0, ambient_share = 0;
  };
  auto object_means = [&](size_t first, size_t end) {
    const AreaStratifiedPoints points(mesh, first, end);
    Pcg32 rng(17, first);
    Means m;
    size_t visibility_rays = 0;
    constexpr int kPoints = 4000;
    double ambient = 0, all = 0;
    for (int i = 0; i < kPoints; ++i) {
      const auto [t, x] = points(i, kPoints, rng);  // stratified by area
      m.gather += gather_radiance(context, rays, t, x, options, rng, visibility_rays)[0];
      const uint32_t leaf = context.leaf_at(t, x);
      const float e = result.face_irradiance(leaf, h.face_normal[t], 0);
      m.flat += (h.face_emitted_radiosity[t][0] + h.face_reflectance[t][0] * e) / kPi;
      ambient += leaf < result.ambient_irradiance.size() ? result.ambient_irradiance[leaf][0] : 0.0f;
      all += e;
    }
    m.gather /= kPoints;
    m.flat /= kPoints;
    m.ambient_share = all > 0 ? ambient / all : 0;
    return m;
  };
  const double exact = 2.0 / kPiD;  // B = 2, radiance B/π
  const Means room = object_means(0, room_triangles);
  const Means knot = object_means(room_triangles, mesh.triangle_count());
  std::printf("%zu links; mean L/L* - 1: room gather %+.2f%% flat %+.2f%%; knot gather %+.2f%% flat %+.2f%% "
              "(remainder %.1f%% of the knot's flat irradiance)\n",
              result.links.size(), 100 * (room.gather / exact - 1), 100 * (room.flat / exact - 1),
              100 * (knot.gather / exact - 1), 100 * (knot.flat / exact - 1), 100 * knot.ambient_share);
  // The walls: 2%, as the solver's test (the knot's light reaches them through its approximations).
  EXPECT_NEAR(room.gather / exact - 1, 0.0, 0.02);
  EXPECT_NEAR(room.flat / exact - 1, 0.0, 0.02);
  // The knot: 10%, the solver test's bound for the flat values (what is left there is the
  // source-side vector approximation and the dormant self-links, test_fcr_curved_receiver.cpp).
  // Measured: flat −6.0%, gather −6.7% (room −0.3% / −1.2%); gather without roulette (folded links
  // keep the solver's cancelled vector, no remainder): −9.3%.
  // The gather's points each see their links afresh, so it must stay within the same bound; its
  // own noise over 4000 points (one roulette/visibility estimate each, per-point spread well under
  // 50%) is under 1%.
  // The scene does exercise the cancellation: most of the knot's flat irradiance is remainder
  // (measured 91%), so a display that dropped it would be off by far more than 10%.
  EXPECT_GT(knot.ambient_share, 0.3);
  EXPECT_NEAR(knot.flat / exact - 1, 0.0, 0.10);
  EXPECT_NEAR(knot.gather / exact - 1, 0.0, 0.10);
}

}  // namespace
}  // namespace facerad::test
