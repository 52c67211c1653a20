// The refinement's link cap (radiosity/link_budget.h, FcrOptions::max_links): where the oracle's
// per-link bound cannot fall by splitting, a round stops splitting at the cap, accepts what is
// left as it is, and says so in its stats; the solution stays physical.
//
// Scene: a reflective "book", `pages` triangles on the edge (0,0,0)-(0,1,0), third corners on the
// unit circle at y = 0.5, each emitting Eᵉ = 1 W/m² and reflecting ρ = 0.5. Every page's bounding
// sphere overlaps every other's, so the oracle's bound is the whole-sphere one for every pair of
// clusters (a 10^4-page book asked for ~10^8 links before the cap). Exact: no front sees another
// front (tests/app/test_hostile_meshes.cpp derives it), so B = Eᵉ on every page.
// The solver now drops such pairs exactly (FcrOptions::drop_hinge_pairs, radiosity/hinge_pencil.h,
// test_hinge_pencil.cpp) and needs no link at all here; this test turns that off to reach the cap
// on a scene whose exact answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "book_mesh.h"
#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"
#include "scene/mesh_topology.h"
#include "test_support.h"

namespace facerad::test {
namespace {

// alternate: every other page wound the other way (book_mesh.h).
Scene reflective_book(int pages, float reflectance, bool alternate = false) {
  Scene scene;
  scene.path = "generated:reflective-book";
  const uint32_t page = add_material(scene, "page", Rgb::Constant(reflectance), Rgb::Constant(1.0f / kPi));
  add_surface_mesh(scene, "book", book_mesh(pages, alternate), page);
  return scene;
}

TEST(FcrLinkCap, AReflectiveBookStopsAtTheCapSaysSoAndStaysPhysical) {
  // 2000 pages uncapped take ~0.7M links in round 1 (0.17 n², measured 166,827 at 10^3); a cap of
  // 50,000 is hit in round 0 or 1. Sanitized: 500 pages and a cap of 5,000, the same path.
  const int pages = kSanitizedBuild ? 500 : 2000;
  const size_t cap = kSanitizedBuild ? 5000 : 50000;
  constexpr float kRho = 0.5f;
  const Scene scene = reflective_book(pages, kRho);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.max_links = cap;
  options.drop_hinge_pairs = false;  // the oracle alone (see the top)
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const RadiosityStats& stats = r.solution.stats;
  bool hit = false;
  for (const std::string& round : stats.rounds_json) {
    std::printf("  %s\n", round.c_str());
    hit |= round.find("\"link_cap_hit\": true") != std::string::npos;
  }
  EXPECT_TRUE(hit) << "the cap was never reached: the test no longer exercises it";
  // A round's links: the accepted ones plus the candidates it stopped splitting, each of which is
  // counted before it would split (as ≤ 4 children, ≤ 16 for a self-link): never above the cap.
  EXPECT_LE(stats.links, cap);
  // Physics: B = Eᵉ + ρ·E with E ≤ max B (a face sees at most the hemisphere at the brightest
  // radiosity), so B ≤ Eᵉ/(1 − ρ) = 2 on every face, whatever the links; finite and ≥ Eᵉ.
  double worst = 0;
  for (const Rgb& b : r.solution.radiosity)
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(b[c]));
      ASSERT_GE(b[c], 1.0f - 1e-6f);
      ASSERT_LE(b[c], 1.0f / (1.0f - kRho) * (1.0f + 1e-5f));
      worst = std::max(worst, double(b[c]) - 1.0);
    }
  std::printf("  %d pages, cap %zu: %zu links, %zu elements, worst B - Ee = %.3g (exact 0), reflected %.3g of %.3g W\n",
              pages, cap, stats.links, stats.elements, worst, stats.reflected_power, stats.emitted_power);
}

TEST(FcrLinkCap, ABookOfFacingPagesAtTheCapStaysBounded) {
  // 2000 pages of alternating winding, cap 50,000, ε 2e-5: the cap is hit in round 0, and what it
  // accepts unsplit includes point links between volume nodes of 16 pages around the hinge whose
  // centroids lie 0.07-0.3 apart inside bounding spheres of radius 0.67. Each delivers about B/4
  // to its receiver (gain ≈ 1/A_s), one receiver had ~70 of them, the Jacobi sweep's gain was
  // ~2.2 and the solve diverged: 1.0e21 W reflected of 5,842 W emitted, pixels 1.2e17 × Le
  // (before the irradiance clamp, face_cluster_radiosity.h irradiance_bound). 500 or 1000 pages
  // with caps of 1,000-10,000 stay sound without the clamp, so this size is the test (0.8 CPU-s).
  constexpr int kPages = 2000;
  constexpr size_t kCap = 50000;
  constexpr float kRho = 0.5f;
  const Scene scene = reflective_book(kPages, kRho, true);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.max_links = kCap;
  options.error = 2e-5;
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const RadiosityStats& stats = r.solution.stats;
  bool hit = false;
  for (const std::string& round : stats.rounds_json) hit |= round.find("\"link_cap_hit\": true") != std::string::npos;
  EXPECT_TRUE(hit) << "the cap was never reached: the test no longer exercises it";
  // Physics: no face reflects more than ρ × the hemisphere at the brightest radiosity, B ≤ Eᵉ/(1 − ρ)
  // = 2, so the reflected power is at most ρ/(1 − ρ) = 1 × the emitted. The solution is
  // approximate at the cap (the clamp allows faces up to Eᵉ + ρ · 2 · 2 = 3), so this bounds its
  // total, not each face.
  EXPECT_TRUE(std::isfinite(stats.reflected_power));
  EXPECT_LE(stats.reflected_power, stats.emitted_power * kRho / (1.0 - kRho));
  for (const Rgb& b : r.solution.radiosity)
    for (int c = 0; c < 3; ++c) {
      ASSERT_TRUE(std::isfinite(b[c]));
      ASSERT_GE(b[c], 1.0f - 1e-6f);
      ASSERT_LE(b[c], 1.0f + kRho * 2.0f * (1.0f / (1.0f - kRho)) * (1.0f + 1e-5f));
    }
  std::printf("  %d facing pages, cap %zu: %zu links, %zu elements, %zu elements clamped, reflected %.4g of %.4g W\n",
              kPages, kCap, stats.links, stats.elements, r.irradiance_clamped_elements, stats.reflected_power,
              stats.emitted_power);
}

}  // namespace
}  // namespace facerad::test
