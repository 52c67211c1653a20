// Two-sided surfaces in face cluster radiosity (scene/two_sided.h): the doubled scene's structure,
// the coplanar twin never shadowing its original, the furnace on both sides of a two-sided panel,
// and `facerad render --method fcr` against the path tracer on each side of a two-sided panel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/visibility.h"
#include "scene/mesh_topology.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "scene/two_sided.h"
#include "mgf_text.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
using test::mean_luminance;
using test::run_facerad;
using test::scratch_dir;
using test::MgfText;
using test::write_file;

Scene load_text(const std::string& text, const char* name = "scene.mgf") {
  const fs::path path = scratch_dir() / name;
  write_file(path, text);
  return load_scene(path);
}

// A two-sided unit square in z = 0 (front +z, two triangles) and a one-sided triangle beside it.
Scene square_and_one_sided_triangle() {
  MgfText mgf;
  mgf.line("m both =\n\trd 0.5");
  mgf.quad({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  mgf.line("m front =\n\tsides 1\n\trd 0.5");
  mgf.line("v t0 =\n\tp 2 0 0\nv t1 =\n\tp 3 0 0\nv t2 =\n\tp 2 1 0\nf t0 t1 t2");
  return load_text(mgf.text);
}

TEST(TwoSided, TwinsAreReversedOnTheirOwnVerticesAndFoldBack) {
  const Scene scene = square_and_one_sided_triangle();
  ASSERT_EQ(scene.mesh.triangle_count(), 3u);
  ASSERT_EQ(two_sided_triangle_count(scene), 2u);
  const TwoSidedSplit split = split_two_sided(scene);
  const TriangleMesh& mesh = split.scene.mesh;
  const float offset = two_sided_offset(scene);
  ASSERT_GT(offset, 0.0f);
  ASSERT_EQ(mesh.triangle_count(), 5u);
  ASSERT_EQ(split.user_triangle_count, 3u);
  for (const Material& m : split.scene.materials) EXPECT_FALSE(m.two_sided);
  for (uint32_t t = 0; t < 3; ++t) {
    const uint32_t w = split.twin[t];
    EXPECT_EQ(split.original[t], t);
    if (!scene.material_of(t).two_sided) {
      EXPECT_EQ(w, kInvalidIndex);
      continue;
    }
    ASSERT_GE(w, 3u);
    EXPECT_EQ(split.twin[w], t);
    EXPECT_EQ(split.original[w], t);
    EXPECT_EQ(mesh.material[w], mesh.material[t]);
    // Same area, opposite normal, the same corners moved `offset` behind (the flat square's
    // vertex normals are its face normal), none of the same vertices.
    EXPECT_NEAR(mesh.area(w), mesh.area(t), 1e-6);
    EXPECT_NEAR(mesh.normal(w).dot(mesh.normal(t)), -1.0, 1e-6);
    for (int k = 0; k < 3; ++k) {
      const Vec3f expected = mesh.corner(t, k == 0 ? 0 : 3 - k) - offset * mesh.normal(t);
      EXPECT_LT((mesh.corner(w, k) - expected).norm(), 1e-6f);
      for (int j = 0; j < 3; ++j) EXPECT_NE(mesh.indices[3 * w + k], mesh.indices[3 * t + j]);
    }
  }
  // The twin sheet is its own component, a clean oriented manifold like the original: no
  // non-manifold edges, no orientation conflicts, and the two twins share their diagonal.
  const MeshTopology topology = build_topology(mesh);
  EXPECT_EQ(topology.counts.non_manifold_edges, 0u);
  EXPECT_EQ(topology.counts.orientation_conflicts, 0u);
  EXPECT_EQ(topology.counts.duplicate_faces, 0u);
  EXPECT_EQ(topology.counts.components, 3u);  // square, its twin sheet, the triangle
  EXPECT_EQ(topology.component[3], topology.component[4]);
  EXPECT_NE(topology.component[3], topology.component[0]);

  std::vector<Rgb> doubled = {Rgb(1, 1, 1), Rgb(2, 2, 2), Rgb(3, 3, 3), Rgb(4, 4, 4), Rgb(5, 5, 5)};
  std::vector<Rgb> front, back;
  fold_two_sided(split, doubled, front, back);
  ASSERT_EQ(front.size(), 3u);
  ASSERT_EQ(back.size(), 3u);
  for (uint32_t t = 0; t < 3; ++t) {
    EXPECT_EQ(front[t][0], doubled[t][0]);
    EXPECT_EQ(back[t][0], split.twin[t] == kInvalidIndex ? 0.0f : doubled[split.twin[t]][0]);
  }
}

TEST(TwoSided, TwinBehindNeverShadowsItsOriginalButThePairStillBlocks) {
  const Scene scene = square_and_one_sided_triangle();
  const TwoSidedSplit split = split_two_sided(scene);
  const TriangleMesh& mesh = split.scene.mesh;
  const RayScene rays(mesh);
  const uint32_t t = 0, w = split.twin[0];
  const Vec3f n = mesh.normal(t);  // +z
  Pcg32 rng(7, 1);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    // Barycentrics all ≥ 0.03: well inside, so no ray lands on the diagonal the square shares.
    const Vec3f x = triangle_point(mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2),
                                   0.1f + 0.7f * rng.next_float(), 0.1f + 0.8f * rng.next_float());
    const Vec3f above = x + Vec3f(0.3f * (rng.next_float() - 0.5f), 0.3f * (rng.next_float() - 0.5f), 0.5f);
    const Vec3f below = 2.0f * x - above;  // the segment above → below crosses the plane at x
    const Vec3f x_back = x - two_sided_offset(scene) * n;  // the same point on the twin
    const SurfaceSample on_front{x, n, t}, on_back{x_back, -n, w}, free_above{above, Vec3f::Zero(), kInvalidIndex},
        free_below{below, Vec3f::Zero(), kInvalidIndex};
    // Leaving each face into its own half-space, and arriving at each face from it: the twin
    // behind never blocks (the lift of ε goes away from it).
    EXPECT_TRUE(segment_unoccluded(rays, on_front, free_above)) << i;
    EXPECT_TRUE(segment_unoccluded(rays, free_above, on_front)) << i;
    EXPECT_TRUE(segment_unoccluded(rays, on_back, free_below)) << i;
    EXPECT_TRUE(segment_unoccluded(rays, free_below, on_back)) << i;
    // ...while the pair is still an opaque sheet for everything else, also for a ray from a face
    // toward a point BEHIND it (lifted to the back side, it must not start beyond the twin: with
    // exactly coplanar twins it would, and light would tunnel through the sheet).
    EXPECT_FALSE(segment_unoccluded(rays, free_above, free_below)) << i;
    EXPECT_FALSE(segment_unoccluded(rays, on_front, free_below)) << i;
    EXPECT_FALSE(segment_unoccluded(rays, on_back, free_above)) << i;
    // A camera ray meets the side it looks at, whichever of the coincident pair Embree reports.
    for (const bool from_above : {true, false}) {
      const Vec3f eye = from_above ? above : below;
      RayHit hit;
      ASSERT_TRUE(rays.intersect(eye, x - eye, 0.0f, 2.0f, hit));
      face_the_viewer(split.twin, hit);
      EXPECT_TRUE(hit.front_facing);
      EXPECT_EQ(split.original[hit.triangle], t);
      EXPECT_EQ(hit.triangle, from_above ? t : w);
      // The swapped barycentrics name the same point on the twin's corners (c0, c2, c1).
      const Vec3f p = (1 - hit.u - hit.v) * mesh.corner(hit.triangle, 0) + hit.u * mesh.corner(hit.triangle, 1) +
                      hit.v * mesh.corner(hit.triangle, 2);
      EXPECT_LT((p - x).norm(), 1.01f * (from_above ? 0.0f : two_sided_offset(scene)) + 1e-5f);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 200);
}

// Was DISABLED: the panel's sides came out -29% and the walls 3-4% low, whatever the twin gap. The
// cause was the solver's: a point link from the floor cluster into the whole panel cluster (flat,
// facing away from the floor) added an Ẽ that cancelled, at the panel's triangles, what the
// ceiling's links brought them (make_link now gives such a link nothing; regression test at the
// radiosity level in tests/radiosity/test_fcr_floating_panel.cpp). Now within 0.14%.
TEST(TwoSided, FurnaceGivesEveryTwoSidedSideEmissionOverOneMinusReflectance) {
  // A closed unit cube (one-sided walls facing in) with a two-sided panel across its middle, all
  // of reflectance ρ and emission Eᵉ: in a closed furnace every side of every surface has
  // B = Eᵉ/(1 − ρ), and that holds for a panel side only if the side receives from the whole
  // enclosure it faces (its form factors sum to 1), with its twin neither shadowing it nor
  // missing from the others' view.
  MgfText mgf;
  mgf.line("m wall =\n\tsides 1\n\trd 0.5\n\ted 100");
  mgf.inward_unit_cube();
  mgf.line("m panel =\n\trd 0.5\n\ted 100");
  mgf.quad({0.5f, 0.2f, 0.15f}, {0, 0.6f, 0}, {0, 0, 0.7f});
  const Scene scene = load_text(mgf.text);
  const Material& panel = scene.materials[scene.mesh.material.back()];
  ASSERT_TRUE(panel.two_sided);
  const TwoSidedSplit split = split_two_sided(scene);
  const RayScene rays(split.scene.mesh);
  const MeshTopology topology = build_topology(split.scene.mesh);
  const ClusterTree tree = build_cluster_tree(split.scene.mesh, topology);
  FcrOptions options;
  options.error = 1e-4;  // as the solver's own furnace test (test_fcr_physics.cpp)
  const FcrResult result = solve_face_cluster_radiosity_detailed(split.scene, tree, rays, options);
  std::vector<Rgb> front, back;
  fold_two_sided(split, result.solution.radiosity, front, back);
  double worst = 0.0;
  size_t sides = 0;
  for (size_t t = 0; t < scene.mesh.triangle_count(); ++t) {
    const Material& m = scene.material_of(t);
    const Rgb expected = m.emitted_radiosity() / (1.0f - m.reflectance);
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(double(front[t][c] / expected[c]) - 1.0));
      if (m.two_sided) worst = std::max(worst, std::abs(double(back[t][c] / expected[c]) - 1.0));
    }
    sides += m.two_sided ? 2 : 1;
    if (m.two_sided) {
      EXPECT_GT(back[t].minCoeff(), 0.0f) << "back of " << t;
    }
  }
  std::printf("two-sided furnace: %zu sides, worst |B (1 - rho) / Ee - 1| = %.5f (%zu links)\n", sides, worst,
              result.links.size());
  // 1%: the furnace bound (the solver meets it on the one-sided cube).
  EXPECT_LT(worst, 0.01);
}

// ---- the CLI: fcr against the path tracer on each side -----------------------------------

// A closed room (one-sided walls facing in, ρ 0.5) split by a two-sided panel (ρ 0.6) at x = 0.5
// up to z = 0.6; a one-sided lamp on the ceiling over the x < 0.5 half. The panel's front
// (−x side) sees the lamp; its back only gets what comes over the top.
fs::path write_divided_room(const fs::path& dir) {
  MgfText mgf;
  mgf.line("m wall =\n\tsides 1\n\trd 0.5");
  mgf.inward_unit_cube();
  mgf.line("m panel =\n\trd 0.6");
  mgf.quad({0.5f, 0, 0}, {0, 0, 0.6f}, {0, 1, 0});  // front faces (0,0,0.6)×(0,1,0) = −x
  mgf.line("m lamp =\n\tsides 1\n\ted 2000");
  mgf.quad({0.15f, 0.6f, 0.999f}, {0.2f, 0, 0}, {0, -0.2f, 0});  // faces down (−z)
  const fs::path path = dir / "divided.mgf";
  write_file(path, mgf.text);
  return path;
}

TEST(TwoSidedCli, FcrMatchesThePathTracerOnBothSidesOfATwoSidedPanel) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_divided_room(dir);
  // Each camera sees only the panel (50° at 0.35 from it covers |y − 0.5|, |z − 0.3| < 0.17).
  const char* cameras[2] = {"0.15,0.5,0.3,0.5,0.5,0.3,0,0,1,50", "0.85,0.5,0.3,0.5,0.5,0.3,0,0,1,50"};
  const char* names[2] = {"front (lamp side)", "back"};
  double fcr[2], reference[2];
  for (int side = 0; side < 2; ++side) {
    const std::string common = "render '" + scene.string() + "' --width 24 --height 24 --camera " + cameras[side];
    const fs::path fcr_out = dir / ("fcr" + std::to_string(side) + ".exr");
    const fs::path pt_out = dir / ("pt" + std::to_string(side) + ".exr");
    auto r = run_facerad(common + " -o '" + fcr_out.string() + "' --method fcr");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find("one-sided (front only)"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("two-sided: 2 triangles"), std::string::npos) << r.output;
    auto p = run_facerad(common + " -o '" + pt_out.string() + "' --method pathtrace --spp 256 --seed 5");
    ASSERT_EQ(p.exit_code, 0) << p.output;
    fcr[side] = mean_luminance(fcr_out);
    reference[side] = mean_luminance(pt_out);
    std::printf("%s: fcr %.5f, path tracer %.5f (%+.2f%%)\n", names[side], fcr[side], reference[side],
                100.0 * (fcr[side] / reference[side] - 1.0));
  }
  // The sides really differ (direct light vs. only what comes over the panel), so showing one
  // side's radiosity on the other would fail by far more than the tolerance.
  EXPECT_GT(reference[0], 2.0 * reference[1]);
  EXPECT_GT(reference[1], 0.0);
  // 5%: the bound for fcr against the path tracer. The reference's own noise is far
  // below it: 24² pixels × 256 paths, one to a few bounces, relative standard error < 1%.
  for (int side = 0; side < 2; ++side)
    EXPECT_NEAR(fcr[side] / reference[side], 1.0, 0.05) << names[side];
}

}  // namespace
}  // namespace facerad
