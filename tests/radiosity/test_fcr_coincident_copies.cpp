// Face cluster radiosity on coincident copies of the same surface: the MGF hospital's hosp.mgf
// includes every piece of its furniture again on top of structure.mgf, which already has it, so
// half of its triangles are exact copies of the other half. Visibility cannot tell coincident
// copies apart (a ray leaving one starts on the other), so a receiver facing them got the full
// form factor from each, and where two copied surfaces face each other across a thin gap (a
// tabletop over a frame, 1 cm) every face got 2ρF of its neighbour per Jacobi sweep: 1.65 at the
// hospital's ρ = 0.85, a solve that grew without bound and refined to 67M links. The gather now
// scales a planar receiver's own links whose form factors sum past 1 (face_cluster_radiosity.cpp,
// set_coverage_scales), which is what the hospital needed (--error 1e-3 converges: 7 rounds,
// 138,712 links).
//
// DISABLED: this furnace still diverges (with no scaling the refinement of the gaining solution
// ends in bad_alloc after 47 s; with the own-links scaling it had not finished after 110 s): here the copies' light also arrives through links into ancestors of
// the gap's faces and into cluster leaves, which the own-links sum does not see. Measured
// alternatives (not landed): summing each planar leaf's links and its ancestors' and scaling
// its irradiance by 1/F when F > 1 passes this test (every object -1.9..-1.2%, worst face 3.7%,
// reflected 0.980 of exact), but the ancestors' point/polygon form factors, evaluated at the
// cluster centroid, overestimate F in scenes without overlap, so the Cornell box at 1.25e-4 went
// from 1.064% to 1.998% (knot -6.2% -> -7.3%); scaling only where F > 1.5 keeps Cornell at
// 1.064% but leaves this furnace at +53% (faces with 1 < F <= 1.5 still gain). A guard that
// bounds the push itself (a unit-radiosity pass giving every element's model coverage) is the
// next step. A furnace makes the check exact: copies or not, every face has B = Eᵉ/(1 − ρ).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "fcr_test_trees.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"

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

TEST(FcrCoincidentCopies, DISABLED_CopiedSlabsAcrossAThinGapInAFurnaceStayAtTheExactRadiosity) {
  // ρ = 0.85 as the hospital's furniture: above 1/(2F) ≈ 0.52, so doubled form factors in the
  // 1 cm gap make the gap's faces gain light every sweep.
  constexpr float kReflectance = 0.85f;
  const Scene scene = furnace_cube_with_copied_slabs(kReflectance, 1.0f / kPi, 0.01f, 2);
  const ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = 1e-3;
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const double exact = 1.0 / (1.0 - kReflectance);  // B = Eᵉ/(1 − ρ), Eᵉ = π·Le = 1 W/m²
  const std::vector<Rgb> mean = object_mean_radiance(scene, r.solution);
  std::printf("%zu links, %zu elements, reflected %.4g W\n", r.solution.stats.links, r.solution.stats.elements,
              r.solution.stats.reflected_power);
  double worst_face = 0;
  size_t worst = 0;
  for (size_t f = 0; f < scene.mesh.triangle_count(); ++f) {
    const double deviation = std::abs(double(r.solution.radiosity[f][0]) / exact - 1.0);
    if (deviation > worst_face) worst_face = deviation, worst = f;
  }
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const double deviation = double(mean[o][0]) * kPiD / exact - 1.0;
    std::printf("  %-16s mean B/B* - 1 = %+.3f%%\n", scene.objects[o].name.c_str(), 100.0 * deviation);
    // 5%: at ρ = 0.85 a furnace multiplies any per-bounce error by 1/(1 − ρ) = 6.7, so the 1%
    // of the ρ = 0.5 furnace cube (test_fcr_physics.cpp, there ×2) becomes ~3%. Measured
    // -1.9..-1.2% with the all-levels scaling described above (not landed). Not all of that is
    // exactness: at 4 subdivisions without the copies the slabs are -13.5% (their rims).
    EXPECT_NEAR(deviation, 0.0, 0.05) << scene.objects[o].name;
  }
  const Vec3f normal = scene.mesh.double_area_normal(worst).normalized();
  std::printf("  worst face |B/B* - 1| = %.3f%% (%s, normal %.0f %.0f %.0f, B/B* %.3f)\n", 100.0 * worst_face,
              scene.objects[scene.mesh.object[worst]].name.c_str(), normal.x(), normal.y(), normal.z(),
              double(r.solution.radiosity[worst][0]) / exact);
  // The reflected power of the exact solution is Σ A ρ B* (with B* on every face); a gaining
  // solve exceeds it without bound. 5% as for the means. Measured 0.980 of it.
  double area = 0;
  for (size_t f = 0; f < scene.mesh.triangle_count(); ++f) area += scene.mesh.area(f);
  const double exact_reflected = area * kReflectance * exact;
  std::printf("  reflected / exact reflected = %.4f\n", r.solution.stats.reflected_power / exact_reflected);
  EXPECT_LE(r.solution.stats.reflected_power, 1.05 * exact_reflected);
  // Worst face 10%: measured 3.7% (a slab rim, all-levels scaling). At 4 subdivisions the rims are 48% dark, with or
  // without the copies (fcr's thin-slab limit, not the copies'); this scene's 2 stays clear of
  // that, so a gaining face (B/B* > 1.1) fails here.
  EXPECT_LE(worst_face, 0.10);
}

}  // namespace
}  // namespace facerad::test
