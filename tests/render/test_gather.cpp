// Final gather, smooth and flat display of a face cluster radiosity solution, against what
// physics guarantees: the path-traced Cornell box, the analytic point-to-polygon irradiance of an
// unoccluded small emitter, a zero umbra, and no light through a sealed wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/form_factor.h"
#include "render/camera_rays.h"
#include "render/compare.h"
#include "render/final_gather.h"
#include "render/image_io.h"
#include "render/path_tracer.h"
#include "render/smooth_display.h"
#include "render/solution_display.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"
#include "test_support.h"

namespace facerad::test {
namespace {

ClusterTree cluster_tree_of(const Scene& scene) {
  return build_cluster_tree(scene.mesh, build_topology(scene.mesh));
}

TEST(Gather, CornellBoxMatchesThePathTracerBetterThanFlatAndSoDoesSmooth) {
  Scene scene = load_scene(source_dir() / "scenes/cornell-box/cornell-box.json");
  RayScene rays(scene.mesh);
  ClusterTree tree = cluster_tree_of(scene);
  FcrOptions options;
  options.error = std::getenv("FACERAD_GATHER_ERROR") ? std::atof(std::getenv("FACERAD_GATHER_ERROR")) : FcrOptions{}.error;
  Timer timer;
  FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const double solve_seconds = timer.seconds();

  Camera camera = scene.camera_or_framing();
  camera.width = camera.height = 48;
  PathTraceOptions pt;
  // 4096 paths per pixel: the reference's own relative RMSE is then ≈ 1% (measured per-pixel
  // standard errors of the Cornell box at 48², ~8%/√(spp/64)), a fifth of the 5% budget.
  pt.samples_per_pixel = std::getenv("FACERAD_GATHER_SPP") ? std::atoi(std::getenv("FACERAD_GATHER_SPP")) : 4096;
  pt.progress = false;
  pt.seed = 3;
  timer.reset();
  const Image reference = render_path_traced(scene, rays, camera, pt);
  const double pt_seconds = timer.seconds();

  // Both images are box-filtered pixels (the pixel's mean radiance over its square), so a pixel
  // that the emitter's edge crosses is (fraction covered) × Le ≈ 17 against ≈ 0.2 on the walls:
  // the camera sampler's coverage error there dominates any whole-image figure. 4096 reference
  // samples make it negligible; the displays get 64 (8 × 8 strata, coverage error ~0.5·8^-1.5 of
  // Le ≈ ±0.4 on an edge pixel). Measured on this image (gather vs the reference, whole image /
  // away from the emitter): 16 samples 7.6% / 3.8%, 64 samples 2.0% / 2.6%, 256 samples 0.5% /
  // 2.3%. So the old 7.6% was the sampler, not the solution; the remaining ~2.3% away from the
  // emitter is the solution's own error plus the reference's noise (≈ 1%, above).
  GatherOptions gather;
  gather.pixel_samples = std::getenv("FACERAD_GATHER_PS") ? std::atoi(std::getenv("FACERAD_GATHER_PS")) : 64;
  gather.rays_per_link = std::getenv("FACERAD_GATHER_RAYS") ? std::atoi(std::getenv("FACERAD_GATHER_RAYS")) : 1;
  if (std::getenv("FACERAD_GATHER_SHARE")) gather.traced_share = float(std::atof(std::getenv("FACERAD_GATHER_SHARE")));
  if (std::getenv("FACERAD_GATHER_ROULETTE")) gather.roulette_share = float(std::atof(std::getenv("FACERAD_GATHER_ROULETTE")));
  GatherStats stats;
  timer.reset();
  const Image gathered = render_gather(scene, rays, camera, result, gather, &stats);
  const double gather_seconds = timer.seconds();
  const Image flat = render_flat_elements(scene, rays, camera, result, gather.pixel_samples);
  const Image smooth = render_smooth(scene, rays, camera, result, gather.pixel_samples);

  // Two figures, both asserted. The whole image is the measure, but its norm is ~90% the
  // emitter's own pixels (Le² ≫ wall²), which every display gets right, so it is lenient on the
  // walls. Hence also the relative RMSE over the pixels at least one pixel away from a visible
  // emitter: the light the solution computes.
  const CameraRays centre(camera, 1);
  std::vector<char> near_emitter(size_t(camera.width) * camera.height, 0);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      RayHit hit;
      if (rays.intersect(centre.eye(), centre.direction_at(x + 0.5f, y + 0.5f), 0.0f, 1e30f, hit) &&
          scene.material_of(hit.triangle).emission_radiance.maxCoeff() > 0.0f)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = std::clamp(x + dx, 0, camera.width - 1), yy = std::clamp(y + dy, 0, camera.height - 1);
            near_emitter[size_t(yy) * camera.width + xx] = 1;
          }
    }
  auto relative_rmse = [&](const Image& test, bool whole_image) {
    double error = 0, norm = 0;
    for (size_t p = 0; p < near_emitter.size(); ++p) {
      if (near_emitter[p] && !whole_image) continue;
      for (int c = 0; c < 3; ++c) {
        const double r = reference.pixels[3 * p + c], t = test.pixels[3 * p + c];
        error += (t - r) * (t - r);
        norm += r * r;
      }
    }
    return std::sqrt(error / norm);
  };
  struct Errors {
    double whole, lit;
  };
  const Errors g{relative_rmse(gathered, true), relative_rmse(gathered, false)};
  const Errors f{relative_rmse(flat, true), relative_rmse(flat, false)};
  const Errors s{relative_rmse(smooth, true), relative_rmse(smooth, false)};
  std::printf("cornell 48x48, %d pixel samples: solve %.2f s (%zu links, %zu elements), reference %.2f s; relative "
              "RMSE whole image / away from the emitter: gather %.4f / %.4f, smooth %.4f / %.4f, flat %.4f / %.4f; "
              "gather %.3f s, %zu visibility rays\n",
              gather.pixel_samples, solve_seconds, result.links.size(), result.hierarchy.element_count(), pt_seconds,
              g.whole, g.lit, s.whole, s.lit, f.whole, f.lit, gather_seconds, stats.visibility_rays);
  if (const char* dump = std::getenv("FACERAD_GATHER_DUMP")) {
    const std::string dir = dump;
    write_exr(dir + "/ref.exr", reference);
    write_exr(dir + "/gather.exr", gathered);
    write_exr(dir + "/flat.exr", flat);
    write_exr(dir + "/smooth.exr", smooth);
  }
  // The bound: 5% relative RMSE against the path-traced reference, and below flat.
  EXPECT_LE(g.whole, 0.05);
  EXPECT_LE(g.lit, 0.05);
  EXPECT_LT(g.whole, f.whole);
  EXPECT_LT(g.lit, f.lit);
  // Smooth interpolates the same leaves as flat shows, mean-preserving (smooth_display.h), so it
  // must be closer to the reference than flat (measured 1.97% / 5.15% against 2.08% / 5.98%).
  EXPECT_LT(s.whole, f.whole);
  EXPECT_LT(s.lit, f.lit);
}

// A small emitter (side 0.2, Le = 1, at z = 2, facing down), a black square occluder (side 0.5 at
// z = 1) and a large receiver (4 × 4 at z = 0, ρ = 0.5). Nothing else, so the receiver's light is
// direct only: L(x) = ρ·Le·F(x → emitter) where unoccluded, 0 in the umbra (|x|, |y| ≤ 0.4).
struct ShadowScene {
  Scene scene;
  std::array<Vec3d, 4> light;
};
ShadowScene shadow_scene() {
  ShadowScene s;
  const uint32_t receiver = add_material(s.scene, "receiver", Rgb::Constant(0.5f), Rgb::Zero());
  const uint32_t light = add_material(s.scene, "light", Rgb::Zero(), Rgb::Constant(1.0f));
  const uint32_t black = add_material(s.scene, "occluder", Rgb::Zero(), Rgb::Zero());
  const Vec3f up(0, 0, 1), down(0, 0, -1);
  // The receiver as an 8×8 grid, so the solver has several elements to link.
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      const float x0 = -2.0f + 0.5f * i, y0 = -2.0f + 0.5f * j;
      add_quad(s.scene, {x0, y0, 0}, {x0 + 0.5f, y0, 0}, {x0 + 0.5f, y0 + 0.5f, 0}, {x0, y0 + 0.5f, 0}, up, receiver);
    }
  Square occ = axis_square({0, 0, 1}, 2, 0.5f);
  add_quad(s.scene, occ.a, occ.b, occ.c, occ.d, down, black);
  Square l = axis_square({0, 0, 2}, 2, 0.2f);
  add_quad(s.scene, l.a, l.b, l.c, l.d, down, light);
  s.light = quad_corners(l.a, l.b, l.c, l.d, down);
  finish_scene(s.scene, "shadow");
  return s;
}

TEST(Gather, ShadowUmbraIsBlackAndLitRegionMatchesAnalyticIrradiance) {
  ShadowScene s = shadow_scene();
  RayScene rays(s.scene.mesh);
  ClusterTree tree = cluster_tree_of(s.scene);
  FcrResult result = solve_face_cluster_radiosity_detailed(s.scene, tree, rays, FcrOptions{});
  const GatherContext context = make_gather_context(s.scene, result);
  GatherOptions options;
  options.rays_per_link = 16;
  options.trust_unoccluded_links = std::getenv("FACERAD_GATHER_TRUST") != nullptr;  // measured: see final_gather.h
  Pcg32 rng(1, 2);
  size_t visibility_rays = 0;
  // The receiver triangle under a point: found with a downward ray (the occluder is above).
  auto radiance_at = [&](float x, float y) {
    RayHit hit;
    EXPECT_TRUE(rays.intersect(Vec3f(x, y, 0.5f), Vec3f(0, 0, -1), 0.0f, 1.0f, hit));
    return gather_radiance(context, rays, hit.triangle, Vec3f(x, y, 0), options, rng, visibility_rays);
  };
  // The dimmest lit point checked below (x = 1.9, y = 1.7), the scale of "near 0".
  const double dimmest_lit = 0.5 * point_polygon_form_factor(Vec3d(1.9, 1.7, 0), Vec3d(0, 0, 1), s.light.data(), 4);
  GatherOptions no_roulette = options;
  no_roulette.roulette_share = 0.0f;
  const GatherContext folded_context = make_gather_context(s.scene, result, no_roulette);
  for (float x : {0.0f, 0.15f, -0.3f})
    for (float y : {0.0f, 0.3f}) {
      // Umbra: every ray from these points to the emitter crosses the occluder, so every traced
      // link gives exactly 0. Without roulette what can remain is the folded links' light (each
      // under traced_share of its element's), which the solver spreads over an element that may
      // reach out of the umbra: at most ρ·max(0, n·folded)/π.
      RayHit hit;
      ASSERT_TRUE(rays.intersect(Vec3f(x, y, 0.5f), Vec3f(0, 0, -1), 0.0f, 1.0f, hit));
      const Vec3f p(x, y, 0);
      const Vec3f& n = result.hierarchy.face_normal[hit.triangle];
      const uint32_t leaf = folded_context.leaf_at(hit.triangle, p);
      const double folded = 0.5 * std::max(0.0f, n.dot(folded_context.folded_irradiance[leaf][0])) / kPiD;
      const Rgb plain = gather_radiance(folded_context, rays, hit.triangle, p, no_roulette, rng, visibility_rays);
      EXPECT_LE(plain[0], folded + 1e-9) << "umbra point " << x << "," << y;
      // With roulette (the default) a pick adds (0 − n·solver)/p: zero in the mean, but the
      // clamp at 0 keeps the positive draws, of the size of the folded links' light. Measured
      // 2.4e-7 at (−0.3, 0) (1e-3 of the dimmest lit point), 0 at the other points; bound 1e-2.
      EXPECT_LT(radiance_at(x, y).maxCoeff(), 1e-2 * dimmest_lit) << "umbra point " << x << "," << y;
    }
  for (float x : {0.8f, 1.2f, 1.9f})
    for (float y : {-1.0f, 0.1f, 1.7f}) {
      const double f = point_polygon_form_factor(Vec3d(x, y, 0), Vec3d(0, 0, 1), s.light.data(), 4);
      const double expected = 0.5 * 1.0 * f;  // ρ·Le·F
      const Rgb l = radiance_at(x, y);
      // 2%: the bound; a planar-source link is exact, a point link's far-field error at
      // this distance (r ≥ 2, source radius 0.14) is ~0.5%.
      EXPECT_NEAR(l[0], expected, 0.02 * expected) << "lit point " << x << "," << y;
    }
}

// The tile gather casts its rays either one by one or as 16-ray packets (camera rays per tile,
// visibility rays sorted by link): the random numbers are drawn in the same order, so the two
// images agree to float summation order.
TEST(Gather, PacketRaysGiveTheSingleRayImage) {
  ShadowScene s = shadow_scene();
  RayScene rays(s.scene.mesh);
  ClusterTree tree = cluster_tree_of(s.scene);
  FcrResult result = solve_face_cluster_radiosity_detailed(s.scene, tree, rays, FcrOptions{});
  Camera camera;
  camera.eye = Vec3f(0.3f, -2.5f, 2.2f);
  camera.look_at = Vec3f(0.0f, 0.0f, 0.0f);
  camera.up = Vec3f(0, 0, 1);
  camera.fov_y_deg = 70;
  camera.width = 40;
  camera.height = 30;
  GatherOptions options;
  options.pixel_samples = 5;  // batches of whole pixels, strata plus a remainder sample
  options.rays_per_link = 3;
  options.tile_size = 7;      // tiles cut at the image edge
  options.traced_share = 0.2f;  // many folded links: roulette picks too
  options.packet_rays = false;
  GatherStats single_stats, packet_stats;
  const Image single = render_gather(s.scene, rays, camera, result, options, &single_stats);
  options.packet_rays = true;
  const Image packet = render_gather(s.scene, rays, camera, result, options, &packet_stats);
  EXPECT_EQ(single_stats.visibility_rays, packet_stats.visibility_rays);
  EXPECT_GT(packet_stats.visibility_rays, 10000u);
  double peak = 0, lit = 0, dark = 0;
  for (float v : single.pixels) peak = std::max<double>(peak, v), lit += v > 1e-6f, dark += v == 0.0f;
  EXPECT_GT(lit, 0.3 * double(single.pixels.size()));  // the receiver, its shadow and the background
  EXPECT_GT(dark, 0.02 * double(single.pixels.size()));
  for (size_t i = 0; i < single.pixels.size(); ++i)
    // 1e-5 of the brightest pixel: float sums of up to ~100 terms in another order.
    ASSERT_NEAR(packet.pixels[i], single.pixels[i], 1e-5 * peak) << "value " << i;
}

// Two sealed boxes 0.01 apart: the left one lit by a ceiling emitter, the right one dark.
TEST(Gather, NoLightLeaksThroughAThinWall) {
  Scene scene;
  const uint32_t wall = add_material(scene, "wall", Rgb::Constant(0.7f), Rgb::Zero());
  const uint32_t light = add_material(scene, "light", Rgb::Zero(), Rgb::Constant(5.0f));
  auto add_box = [&](float x0, float x1) {
    const Vec3f c((x0 + x1) / 2, 0.5f, 0.5f);
    const Vec3f p[8] = {{x0, 0, 0}, {x1, 0, 0}, {x1, 1, 0}, {x0, 1, 0}, {x0, 0, 1}, {x1, 0, 1}, {x1, 1, 1}, {x0, 1, 1}};
    const int q[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
    for (auto& f : q) {
      const Vec3f centre = (p[f[0]] + p[f[2]]) / 2;
      add_quad(scene, p[f[0]], p[f[1]], p[f[2]], p[f[3]], c - centre, wall);  // inward
    }
  };
  add_box(-1.0f, -0.005f);
  add_box(0.005f, 1.0f);
  Square l = axis_square({-0.5f, 0.5f, 0.99f}, 2, 0.3f);
  add_quad(scene, l.a, l.b, l.c, l.d, Vec3f(0, 0, -1), light);
  finish_scene(scene, "two rooms");
  RayScene rays(scene.mesh);
  ClusterTree tree = cluster_tree_of(scene);
  FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, FcrOptions{});

  // A camera in each room looking at its floor and far wall.
  auto room_camera = [](float x) {
    Camera c;
    c.eye = Vec3f(x, 0.05f, 0.9f);
    c.look_at = Vec3f(x, 1.0f, 0.1f);
    c.up = Vec3f(0, 0, 1);
    c.fov_y_deg = 80;
    c.width = c.height = 24;
    return c;
  };
  GatherOptions options;
  if (std::getenv("FACERAD_GATHER_SHARE")) options.traced_share = float(std::atof(std::getenv("FACERAD_GATHER_SHARE")));
  for (float x : {-0.5f, 0.5f}) {
    const Camera camera = room_camera(x);
    const Image gathered = render_gather(scene, rays, camera, result, options);
    const Image smooth = render_smooth(scene, rays, camera, result, 1);
    double gather_max = 0, smooth_max = 0, gather_mean = 0;
    for (float v : gathered.pixels) gather_max = std::max<double>(gather_max, v), gather_mean += v;
    for (float v : smooth.pixels) smooth_max = std::max<double>(smooth_max, v);
    gather_mean /= double(gathered.pixels.size());
    std::printf("room at x=%+.1f: gather max %.3g mean %.3g, smooth max %.3g\n", x, gather_max, gather_mean, smooth_max);
    if (x < 0) {
      EXPECT_GT(gather_mean, 0.1);  // the lit room is lit (Le 5 × ρ 0.7 × form factors ~0.1)
    } else {
      // Sealed: physically exactly zero; every gather ray from the dark room is blocked.
      EXPECT_EQ(gather_max, 0.0);
      EXPECT_EQ(smooth_max, 0.0);
    }
  }
}

}  // namespace
}  // namespace facerad::test
