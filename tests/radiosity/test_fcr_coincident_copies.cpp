// Radiosity on coincident copies of the same surface: the MGF hospital's hosp.mgf includes every
// piece of its furniture again on top of structure.mgf, which already has it, so half of its
// triangles are exact copies of the other half. Visibility cannot tell coincident copies apart (a
// ray leaving one starts on the other), so a receiver facing them got the full form factor from
// each, and where two copied surfaces face each other across a thin gap (a tabletop over a frame,
// 1 cm) every face got 2ρF of its neighbour per Jacobi sweep: 1.65 at the hospital's ρ = 0.85, a
// solve that grew without bound. A guard in the gather that scaled a planar receiver's own links
// whose form factors summed past 1 (set_coverage_scales, removed since: with the copies merged
// it changed nothing measurable, museum 10k image RMSE 0, hospital 4e-8) let the hospital converge, but not this furnace: the copies' light also
// arrives through ancestors' links and at cluster leaves (solving the copies as they are, the
// refinement of the gaining solution ended in bad_alloc after 47 s without the scaling and had
// not finished after 110 s with it).
//
// Now the radiosity methods solve a merged scene in which each group of copies is one triangle
// (scene/coincident_faces.h; `facerad render` does this for fcr, volume and progressive), which
// is what the path tracer sees: a ray hits one copy, the pair reflects once. These tests solve
// the merged scene as the app does and check every USER face, copies included (each takes its
// kept twin's radiosity), against the furnace's exact B = Eᵉ/(1 − ρ). Without the merge the fcr
// test does not finish (above), and the progressive test fails by far (the slabs' gap faces
// receive from both copies: slabs +2247%, measured in ProgressiveCoincidentCopies below).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/progressive_radiosity.h"
#include "radiosity_test_scenes.h"
#include "scene/coincident_faces.h"

namespace facerad::test {
namespace {

// Adds the axis-aligned box [lo, hi] as one new object of six outward-facing quads (each an n×n
// grid, two triangles per cell) of material `material`.
void add_box(Scene& scene, const std::string& name, const Vec3f& lo, const Vec3f& hi, uint32_t material,
             int subdivisions) {
  const float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  // Counter-clockwise seen from outside.
  const std::array<std::array<Vec3f, 4>, 6> quads = {{
      {Vec3f(x0, y0, z1), Vec3f(x1, y0, z1), Vec3f(x1, y1, z1), Vec3f(x0, y1, z1)},  // +z
      {Vec3f(x0, y0, z0), Vec3f(x0, y1, z0), Vec3f(x1, y1, z0), Vec3f(x1, y0, z0)},  // -z
      {Vec3f(x1, y0, z0), Vec3f(x1, y1, z0), Vec3f(x1, y1, z1), Vec3f(x1, y0, z1)},  // +x
      {Vec3f(x0, y0, z0), Vec3f(x0, y0, z1), Vec3f(x0, y1, z1), Vec3f(x0, y1, z0)},  // -x
      {Vec3f(x0, y1, z0), Vec3f(x0, y1, z1), Vec3f(x1, y1, z1), Vec3f(x1, y1, z0)},  // +y
      {Vec3f(x0, y0, z0), Vec3f(x1, y0, z0), Vec3f(x1, y0, z1), Vec3f(x0, y0, z1)},  // -y
  }};
  // Each quad is added as an object of its own, then merged into the first.
  const uint32_t first = add_quad(scene, name, quads[0][0], quads[0][1], quads[0][2], quads[0][3], material, subdivisions);
  for (size_t q = 1; q < quads.size(); ++q)
    add_quad(scene, name, quads[q][0], quads[q][1], quads[q][2], quads[q][3], material, subdivisions);
  SceneObject& box = scene.objects[first];
  for (size_t o = first + 1; o < scene.objects.size(); ++o) box.triangle_count += scene.objects[o].triangle_count;
  scene.objects.resize(first + 1);
  for (uint32_t t = box.first_triangle; t < box.first_triangle + box.triangle_count; ++t) scene.mesh.object[t] = first;
}

// The unit furnace cube (furnace_cube) with two thin horizontal slabs 0.5 × 0.5 × 0.02 m at its
// centre, stacked with a `gap_m` gap between them, each added twice as coincident copies
// (objects "slab lower", "slab upper", "slab lower copy", "slab upper copy") of the walls'
// material: the hospital's duplicated furniture in miniature.
Scene furnace_cube_with_copied_slabs(float reflectance, float emission_radiance, float gap_m, int subdivisions) {
  Scene scene = furnace_cube(reflectance, emission_radiance, subdivisions);
  scene.path = "generated:furnace-cube-with-copied-slabs";
  const float lower_top = 0.5f - 0.5f * gap_m, upper_bottom = 0.5f + 0.5f * gap_m;
  for (const char* copy : {"", " copy"}) {
    add_box(scene, std::string("slab lower") + copy, {0.25f, 0.25f, lower_top - 0.02f}, {0.75f, 0.75f, lower_top}, 0,
            subdivisions);
    add_box(scene, std::string("slab upper") + copy, {0.25f, 0.25f, upper_bottom}, {0.75f, 0.75f, upper_bottom + 0.02f},
            0, subdivisions);
  }
  return scene;
}

// Every user face's deviation from the exact furnace radiosity, per object (area-weighted mean of
// B/B* − 1) and the worst face, printed; `user_radiosity` is per triangle of `scene`.
struct FurnaceDeviation {
  std::vector<double> object_mean;
  double worst_face = 0;
  size_t worst = 0;
};

FurnaceDeviation furnace_deviation(const Scene& scene, const std::vector<Rgb>& user_radiosity, double exact) {
  FurnaceDeviation d;
  std::vector<double> weighted(scene.objects.size(), 0.0), area(scene.objects.size(), 0.0);
  for (size_t f = 0; f < scene.mesh.triangle_count(); ++f) {
    const double deviation = double(user_radiosity[f][0]) / exact - 1.0;
    if (std::abs(deviation) > d.worst_face) d.worst_face = std::abs(deviation), d.worst = f;
    weighted[scene.mesh.object[f]] += scene.mesh.area(f) * deviation;
    area[scene.mesh.object[f]] += scene.mesh.area(f);
  }
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    d.object_mean.push_back(weighted[o] / area[o]);
    std::printf("  %-16s mean B/B* - 1 = %+.3f%%\n", scene.objects[o].name.c_str(), 100.0 * d.object_mean[o]);
  }
  const Vec3f normal = scene.mesh.double_area_normal(d.worst).normalized();
  std::printf("  worst face |B/B* - 1| = %.3f%% (%s, normal %.0f %.0f %.0f)\n", 100.0 * d.worst_face,
              scene.objects[scene.mesh.object[d.worst]].name.c_str(), normal.x(), normal.y(), normal.z());
  return d;
}

TEST(FcrCoincidentCopies, CopiedSlabsAcrossAThinGapInAFurnaceStayAtTheExactRadiosity) {
  // ρ = 0.85 as the hospital's furniture: above 1/(2F) ≈ 0.52, so doubled form factors in the
  // 1 cm gap would make the gap's faces gain light every sweep.
  constexpr float kReflectance = 0.85f;
  const Scene scene = furnace_cube_with_copied_slabs(kReflectance, 1.0f / kPi, 0.01f, 2);
  const CoincidentMerge merge = merge_coincident_faces(scene);
  // Each slab's 6 faces × 2 × 2² triangles appear twice: half of the 4 slab objects' triangles.
  ASSERT_EQ(merge.dropped, size_t(2 * 6 * 2 * 4));
  const Scene& merged = merge.scene;
  const ClusterTree tree = balanced_cluster_tree(merged);
  RayScene rays(merged.mesh);
  FcrOptions options;
  options.error = 1e-3;
  const FcrResult r = solve_face_cluster_radiosity_detailed(merged, tree, rays, options);
  std::vector<Rgb> user;
  unmerge_coincident_faces(merge, r.solution.radiosity, user);
  ASSERT_EQ(user.size(), scene.mesh.triangle_count());
  const double exact = 1.0 / (1.0 - kReflectance);  // B = Eᵉ/(1 − ρ), Eᵉ = π·Le = 1 W/m²
  std::printf("%zu links, %zu elements, reflected %.4g W\n", r.solution.stats.links, r.solution.stats.elements,
              r.solution.stats.reflected_power);
  const FurnaceDeviation d = furnace_deviation(scene, user, exact);
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    // 5%: at ρ = 0.85 a furnace multiplies any per-bounce error by 1/(1 − ρ) = 6.7, so the 1%
    // of the ρ = 0.5 furnace cube (test_fcr_physics.cpp, there ×2) becomes ~3%. A doubling copy
    // would be far outside (the unmerged solve gains without bound, see the file comment).
    // Measured: walls +0.99..+1.13%, slabs -0.93..-0.92% (232,030 links, 3.6 s).
    EXPECT_NEAR(d.object_mean[o], 0.0, 0.05) << scene.objects[o].name;
  }
  // Copies carry exactly their kept twin's radiosity.
  for (size_t f = 0; f < scene.mesh.triangle_count(); ++f)
    EXPECT_TRUE((user[f] == user[merge.kept[f]]).all()) << f;
  // The reflected power of the exact merged solution is Σ A ρ B* over the merged faces; a gaining
  // solve exceeds it without bound. 5% as for the means. Measured 1.0091 of it.
  const double exact_reflected = merged.mesh.total_area() * kReflectance * exact;
  std::printf("  reflected / exact reflected = %.4f\n", r.solution.stats.reflected_power / exact_reflected);
  EXPECT_LE(r.solution.stats.reflected_power, 1.05 * exact_reflected);
  EXPECT_GE(r.solution.stats.reflected_power, 0.95 * exact_reflected);
  // Worst face 10%: the slab rims are fcr's thin-slab limit (at 4 subdivisions they are 48% dark
  // with or without copies); at this scene's 2 they stay clear of it, so a gaining face
  // (B/B* > 1.1) fails here. Measured 4.1% (the lower slab's top face, in the gap).
  EXPECT_LE(d.worst_face, 0.10);
}

TEST(ProgressiveCoincidentCopies, CopiedSlabsAcrossAThinGapInAFurnaceStayAtTheExactRadiosity) {
  // Progressive shooting on the same furnace, at ρ = 0.5 (each shot sweep costs O(patches²) rays;
  // 0.5 is the furnace and needs ~10 sweeps to the threshold). Unmerged, a gap face
  // receives the opposite slab's light from both of its copies (they shoot independently and do
  // not see each other, cos = 0 in their common plane).
  constexpr float kReflectance = 0.5f;
  const Scene scene = furnace_cube_with_copied_slabs(kReflectance, 1.0f / kPi, 0.01f, 2);
  const CoincidentMerge merge = merge_coincident_faces(scene);
  RayScene rays(merge.scene.mesh);
  ProgressiveOptions options;
  options.ambient = false;  // the answer rests on the shot transport alone
  options.threshold = 1e-3f;
  const RadiositySolution s = solve_progressive_radiosity(merge.scene, rays, options);
  std::vector<Rgb> user;
  unmerge_coincident_faces(merge, s.radiosity, user);
  ASSERT_EQ(user.size(), scene.mesh.triangle_count());
  const double exact = 1.0 / (1.0 - kReflectance);
  std::printf("%zu shots, %zu patches\n", s.stats.links, s.stats.elements);
  const FurnaceDeviation d = furnace_deviation(scene, user, exact);
  // 1%, every face: the furnace bound, which the furnace cube alone meets
  // (test_progressive.cpp). Measured with element_split_power 0: objects -0.09..-0.03%, worst face
  // 0.20%, 562 shots; at its default 1e-5 (05c73c5, the adaptive split) worst face 0.81%. The
  // same solve on the unmerged scene (the copies shooting independently) measured slabs +2247%,
  // walls +28..+37%, worst face +5652% (22,413 shots).
  for (size_t o = 0; o < scene.objects.size(); ++o) EXPECT_NEAR(d.object_mean[o], 0.0, 0.01) << scene.objects[o].name;
  EXPECT_LE(d.worst_face, 0.01);
}

}  // namespace
}  // namespace facerad::test
