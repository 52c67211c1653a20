// The final gather stays within the physical bound where the solution does: the reflective book
// after the refinement's link cap (radiosity/link_budget.h, FcrOptions::max_links).
//
// Scene: `pages` triangles on the edge (0,0,0)-(0,1,0), third corners on the unit circle at
// y = 0.5, each emitting Eᵉ = 1 W/m² (Le = 1/π) and reflecting ρ = 0.5. No page's front sees
// another page's front (tests/app/test_hostile_meshes.cpp derives it), so every front shows
// exactly Le. Whatever the links, a front's radiance is bounded by Le/(1 − ρ) = 2 Le: B ≤ Eᵉ + ρ·max B.
//
// What broke it (issue 4): at the cap, coarse cluster-to-cluster links remain whose sources lie
// all round their cluster receiver, so Σ Ẽ_link points every way. The solver clamps and pushes
// that sum so that its flat display is within 6.7e-5 of Le (10^4 pages). The gather folded the
// same links into one plain vector: a page read n·Σ = −26.8 W/m², and each Russian-roulette pick
// of such a link added (traced − n·Ẽ_link)/p ≈ +5.6 W/m²; clamped at 0 per sample, the negative
// fold vanished and the picks stayed: here (2000 pages, 50,000-link cap) pixels up to 4.9 × Le
// (single samples 19.9 × Le; the CLI book of 10^4 pages at its default cap: 77 × Le). Tracing every
// link (traced_share 0) gave 1 × Le: the excess was the fold and its control variates, not the
// point law. With those links clamped one by one (final_gather.cpp, make_gather_context): 1.0006.
// The solver now drops the book's pairs exactly (FcrOptions::drop_hinge_pairs, radiosity/
// hinge_pencil.h) and needs no link there; this test turns that off to keep the capped links.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "book_mesh.h"
#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/final_gather.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "test_support.h"

namespace facerad::test {
namespace {

Scene gather_reflective_book(int pages, float reflectance) {
  Scene scene;
  const uint32_t page = add_material(scene, "page", Rgb::Constant(reflectance), Rgb::Constant(1.0f / kPi));
  // Shared corners: the pages are one connected fan, as the OBJ generator writes it.
  const SurfaceMesh book = book_mesh(pages);
  TriangleMesh& mesh = scene.mesh;
  mesh.positions = book.positions;
  mesh.indices = book.indices;
  for (int k = 0; k < pages; ++k) {
    mesh.material.push_back(page);
    mesh.object.push_back(0);
    mesh.source_face.push_back(uint32_t(k));
  }
  finish_scene(scene, "generated:reflective-book");
  return scene;
}

TEST(GatherBounded, AReflectiveBookAtTheLinkCapStaysWithinThePhysicalBound) {
  // 2000 pages with a 50,000-link cap: the cap is hit in round 0 (FcrLinkCap's case), 16,372
  // links remain, 0.1 s. Sanitized: 500 pages and a cap of 5,000, the same path.
  const int pages = kSanitizedBuild ? 500 : 2000;
  const size_t cap = kSanitizedBuild ? 5000 : 50000;
  constexpr float kRho = 0.5f;
  const Scene scene = gather_reflective_book(pages, kRho);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.max_links = cap;
  options.drop_hinge_pairs = false;  // the capped oracle's links (see the top)
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  bool hit = false;
  for (const std::string& round : r.solution.stats.rounds_json)
    hit |= round.find("\"link_cap_hit\": true") != std::string::npos;
  ASSERT_TRUE(hit) << "the cap was never reached: the test no longer exercises it";

  // The CLI book's camera (issue 4), the shared edge in view.
  Camera camera;
  camera.eye = Vec3f(5, 0.5f, 0.3f);
  camera.look_at = Vec3f(0, 0.5f, 0);
  camera.fov_y_deg = 40;
  camera.width = camera.height = 16;
  const float le = 1.0f / kPi;
  float worst = 0;
  int lit = 0;  // pixels showing some front, over both images
  // The default gather (traced share, roulette) and every link traced: both must hold.
  for (const float share : {GatherOptions{}.traced_share, 0.0f}) {
    GatherOptions g;
    g.pixel_samples = 4;
    g.traced_share = share;
    const Image image = render_gather(scene, rays, camera, r, g);
    float image_worst = 0;
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const Rgb c = image.rgb(x, y);
        ASSERT_TRUE(std::isfinite(c.maxCoeff()));
        image_worst = std::max(image_worst, c.maxCoeff());
        lit += c.minCoeff() > 0.01f * le ? 1 : 0;
      }
    std::printf("  %d pages, cap %zu, %zu links, traced_share %g: brightest pixel %.6g x Le (exact 1, bound %g)\n",
                pages, cap, r.links.size(), share, image_worst / le, 1.0 / (1.0 - kRho));
    worst = std::max(worst, image_worst);
  }
  // A pixel average of fronts (Le each) and background (0) cannot exceed the fronts' bound.
  // 1e-5 of relative slack: float sums of Eᵉ/π.
  EXPECT_LE(worst, le / (1.0f - kRho) * (1.0f + 1e-5f));
  // The exact answer is Le; the solution itself reaches 1 + 6.7e-5 at 10^4 pages (--display flat).
  // 1% is far below the bound's 100% and far above what the clamps of the vector model leave.
  EXPECT_LE(worst, le * 1.01f);
  std::printf("  %d of 2 x 256 pixels show a front\n", lit);
  // Seen from this side most pages show their backs (black, one-sided): 13 pixels per image show
  // fronts, among them the shared edge's, where the overshoot was (measured 26 over both).
  EXPECT_GE(lit, 2 * 8) << "the camera no longer sees the pages' fronts";
}

}  // namespace
}  // namespace facerad::test
