// The final gather must deliver the light of the solver's dormant links: links whose sampled
// visibility came out 0 although their source is partly visible. The solver's V is a sampled
// fraction whose live links carry, on average, what its V = 0 ones miss; a gather that re-traces
// only the live links with fresh rays loses the dormant links' true share. Behind a grille that
// lets 10% of the light through, a link's n visibility rays all miss the slits with probability
// 0.9^n (19% at 16). The classroom's ventilation grilles and chair backs lost 4-8 points this way
// (their links from the lamp housings, seen past the lamps, were dormant).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/final_gather.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/ray_scene.h"

namespace facerad::test {
namespace {

TEST(GatherDormantLinks, ReceiverBehindAGrilleGetsTheLightItsDormantLinksHold) {
  // Emitter 1 × 1 at z = 1 facing down (Le = 1); a black grille at z = 0.5 (30 slats along y,
  // period 0.1, slits 0.01 wide: 10% open), a receiver 2 × 2 at z = 0 (ρ = 0.5, an 8 × 8 grid).
  // Nothing reflects back (grille and emitter are black), so L(x) = ρ/π · E_direct(x).
  Scene scene;
  const uint32_t receiver = add_material(scene, "receiver", Rgb::Constant(0.5f), Rgb::Zero());
  const uint32_t light = add_material(scene, "light", Rgb::Zero(), Rgb::Constant(1.0f));
  const uint32_t black = add_material(scene, "grille", Rgb::Zero(), Rgb::Zero());
  const Vec3f up(0, 0, 1), down(0, 0, -1);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      const float x0 = -1.0f + 0.25f * i, y0 = -1.0f + 0.25f * j;
      add_quad(scene, {x0, y0, 0}, {x0 + 0.25f, y0, 0}, {x0 + 0.25f, y0 + 0.25f, 0}, {x0, y0 + 0.25f, 0}, up, receiver);
    }
  const float period = 0.1f, slit = 0.01f;
  for (int k = 0; k < 30; ++k) {
    const float x0 = -1.5f + period * k + slit, x1 = -1.5f + period * (k + 1);
    add_quad(scene, {x0, -1.5f, 0.5f}, {x1, -1.5f, 0.5f}, {x1, 1.5f, 0.5f}, {x0, 1.5f, 0.5f}, down, black);
  }
  add_quad(scene, {-0.5f, -0.5f, 1}, {0.5f, -0.5f, 1}, {0.5f, 0.5f, 1}, {-0.5f, 0.5f, 1}, down, light);
  finish_scene(scene, "grille");

  const RayScene rays(scene.mesh);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  FcrOptions fcr;
  fcr.error = 1e-3;
  const FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, fcr);
  const GatherContext context = make_gather_context(scene, result);
  GatherOptions options;
  Pcg32 rng(3, 5);
  size_t visibility_rays = 0;

  // 6 × 6 points over the lit middle of the receiver; per point the gather's mean over 256 calls
  // and the exact direct light by Monte Carlo over the emitter (64 × 64 stratified points, traced).
  double gathered = 0, exact = 0;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) {
      const Vec3f x(-0.6f + 0.24f * a + 0.013f, -0.6f + 0.24f * b, 0.0f);
      RayHit hit;
      ASSERT_TRUE(rays.intersect(x + Vec3f(0, 0, 0.25f), down, 0.0f, 1.0f, hit));
      for (int k = 0; k < 256; ++k)
        gathered += gather_radiance(context, rays, hit.triangle, x, options, rng, visibility_rays)[0] / 256.0;
      const int n = 64;
      double e = 0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const Vec3f y(-0.5f + (i + rng.next_float()) / n, -0.5f + (j + rng.next_float()) / n, 1.0f);
          const Vec3f d = y - x;
          const float r2 = d.squaredNorm(), r = std::sqrt(r2);
          RayHit h2;
          if (rays.intersect(x + 1e-4f * up, d / r, 0.0f, r * 0.999f, h2)) continue;
          const double c = d.z() / r;  // cos at both ends (parallel planes)
          e += c * c / r2 / (n * n);   // E = ∫ Le cosθx cosθy / r² dA (A = 1)
        }
      exact += 0.5 * e / kPiD;
    }
  const double ratio = gathered / exact;
  std::printf("grille: gathered %.5f exact %.5f (%+.1f%%)\n", gathered / 36, exact / 36, 100 * (ratio - 1));
  // 4%: the exact sum's Monte Carlo error is ~0.5% (36 × 4096 samples at 10% open) and the
  // gather's spread over seeds ±1% (+0.6..+2.7% over four when every dormant link was traced; +2.1%
  // as it stands); a gather that skips the dormant links measured −12.1%.
  EXPECT_NEAR(ratio, 1.0, 0.04);
}

}  // namespace
}  // namespace facerad::test
