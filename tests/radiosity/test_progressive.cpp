// Progressive radiosity against what physics guarantees: the furnace, analytic form factors,
// reciprocity, energy conservation on an open scene, and one-/two-sidedness.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>

#include "radiosity/progressive_radiosity.h"
#include "radiosity/visibility.h"
#include "radiosity_test_scenes.h"
#include "render/sampling.h"

namespace facerad::test {
namespace {

RadiositySolution solve(const Scene& scene, ProgressiveOptions options) {
  RayScene rays(scene.mesh);
  return solve_progressive_radiosity(scene, rays, options);
}

// Area-weighted mean front radiosity of one object (W/m², channel 0).
double object_radiosity(const Scene& scene, const RadiositySolution& s, uint32_t object) {
  return object_mean_radiance(scene, s)[object][0] * kPiD;
}

TEST(Progressive, FurnaceEveryLeafIsEmissionOverOneMinusReflectance) {
  // Closed cube, ρ = 0.5, Le = 1/π (Eᵉ = 1): B = Eᵉ/(1 − ρ) = 2 everywhere. The ambient term is
  // off, so the answer rests on the shot transport alone; a threshold of 1e-3 leaves at most
  // 0.1% of the power unshot.
  Scene scene = furnace_cube(0.5f, 1.0f / kPi, 3);
  ProgressiveOptions options;
  options.ambient = false;
  options.threshold = 1e-3f;
  options.shooter_samples = 16;
  RadiositySolution s = solve(scene, options);
  ASSERT_EQ(s.radiosity.size(), scene.mesh.triangle_count());
  double worst = 0.0;
  for (const Rgb& b : s.radiosity) worst = std::max(worst, std::abs(double(b[0]) / 2.0 - 1.0));
  std::printf("furnace: worst leaf %+.3f%% off, %zu rays\n", 100 * worst, s.stats.rays);
  // 1% (the bound): the per-receiver form-factor row sum must be within ~1% of 1 for
  // every patch, including those along the cube's edges where the near field dominates.
  EXPECT_LT(worst, 0.01) << "worst relative error of B over " << s.radiosity.size() << " leaves";
  EXPECT_EQ(s.stats.method, "progressive");
  EXPECT_GT(s.stats.rays, 0u);
  EXPECT_GT(s.stats.links, 0u);
}

TEST(Progressive, FurnaceWithAmbientStopsEarlyButStaysUniform) {
  // With a loose threshold the ambient term supplies the unshot part: in a furnace, where it is
  // exactly right, the displayed B is still 2 within 1%.
  Scene scene = furnace_cube(0.5f, 1.0f / kPi, 2);
  ProgressiveOptions options;
  options.threshold = 0.1f;
  RadiositySolution s = solve(scene, options);
  for (const Rgb& b : s.radiosity) EXPECT_NEAR(b[0], 2.0, 0.02);
}

// F(receiver → source) from a one-bounce solve: mean receiver radiosity / (ρ Eᵉ).
double measured_form_factor(const Scene& scene, uint32_t receiver, const ProgressiveOptions& options) {
  RadiositySolution s = solve(scene, options);
  return object_radiosity(scene, s, receiver) / (kReceiverReflectance * 1.0);
}

ProgressiveOptions form_factor_options() {
  ProgressiveOptions options;
  options.ambient = false;
  options.threshold = 1e-6f;  // the black source ends the transport after one shot anyway
  options.max_patch_area = 1.0f / 256.0f;
  return options;
}

TEST(Progressive, ParallelUnitSquaresFormFactor) {
  // Two unit squares one apart: F = 0.199825 (Howell C-11). 2% (the bound) covers the
  // midpoint quadrature over 256 receiver patches and the sampled shooter.
  Scene scene = parallel_unit_squares(1.0f, 4);
  double f = measured_form_factor(scene, 1, form_factor_options());
  EXPECT_NEAR(f, 0.199825, 0.02 * 0.199825);
  // Reciprocity, A_1 F_12 = A_2 F_21 with equal areas: swap source and receiver.
  set_object_material(scene, 0, 1);
  set_object_material(scene, 1, 0);
  double f_back = measured_form_factor(scene, 0, form_factor_options());
  EXPECT_NEAR(f_back, f, 0.02 * f);
}

TEST(Progressive, PerpendicularUnitSquaresFormFactor) {
  // Sharing an edge: F = 0.200044 (Howell C-14). The near field along the shared edge is where
  // a point-source estimate fails; 2% as above.
  Scene scene = perpendicular_unit_squares(4);
  double f = measured_form_factor(scene, 1, form_factor_options());
  EXPECT_NEAR(f, 0.200044, 0.02 * 0.200044);
}

TEST(Progressive, ReciprocityWithUnequalAreas) {
  // Floor 1 × 1 (z = 0) and a wall 1 wide, 0.5 high (y = 0), sharing an edge:
  // A_floor F_floor→wall = A_wall F_wall→floor, measured with each one in turn as the source.
  Scene scene;
  add_material(scene, "source", Rgb::Zero(), Rgb::Constant(1.0f / kPi));
  add_material(scene, "receiver", Rgb::Constant(kReceiverReflectance), Rgb::Zero());
  add_quad(scene, "floor", {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, 4);
  add_quad(scene, "wall", {0, 0, 0}, {0, 0, 0.5f}, {1, 0, 0.5f}, {1, 0, 0}, 1, 4);
  double f_wall_floor = measured_form_factor(scene, 1, form_factor_options());
  set_object_material(scene, 0, 1);
  set_object_material(scene, 1, 0);
  double f_floor_wall = measured_form_factor(scene, 0, form_factor_options());
  // 2%: each factor carries the ≤ 2% error bound of the tests above; they are independent
  // estimates (different shooter, different receiver points), so reciprocity holds only as well.
  EXPECT_NEAR(1.0 * f_floor_wall, 0.5 * f_wall_floor, 0.02 * 0.5 * f_wall_floor);
  // And the value is not trivial: F_wall→floor for these rectangles is ≈ 0.29 (Howell C-14 with
  // H = 0.5, W = 1: 0.2865); loose bound, this is a sanity check of the setup, not the accuracy test.
  EXPECT_NEAR(f_wall_floor, 0.2865, 0.02);
}

TEST(Progressive, OpenSceneEnergyBalance) {
  // Emitted = absorbed + escaped, each side computed independently: absorbed from the solution's
  // irradiance H = (B − Eᵉ)/ρ, escaped by casting cosine-distributed rays from every triangle
  // weighted by its outgoing power B·A. If the solver's form factors were biased, H would be off
  // and the two sides would disagree.
  Scene scene = open_room(8);
  RayScene rays(scene.mesh);
  ProgressiveOptions options;
  options.ambient = false;
  options.threshold = 1e-4f;  // unshot power ≤ 0.01% of emitted: negligible against 1%
  options.max_patch_area = 1.0f / 64.0f;
  RadiositySolution s = solve_progressive_radiosity(scene, rays, options);

  const TriangleMesh& mesh = scene.mesh;
  const size_t nt = mesh.triangle_count();
  // Rays per triangle in proportion to its outgoing power (at least 16), 2^20 in all: the
  // escaped power is then a binomial estimate with a relative standard error of about
  // √(p(1−p)/2^20)/p ≈ 0.1% for the escape fraction p ≈ 0.6 here, far below the 1% tolerance.
  // (Equal rays per triangle would leave the few light triangles, which carry most of the power,
  // with ~1% noise on their own.)
  std::vector<double> power_weight(nt);
  double power_total = 0.0;
  for (size_t t = 0; t < nt; ++t) power_total += power_weight[t] = luminance(s.radiosity[t]) * mesh.area(t);
  std::vector<Eigen::Array3d> escaped(nt, Eigen::Array3d::Zero()), back_hit(nt, Eigen::Array3d::Zero());
  tbb::parallel_for(size_t(0), nt, [&](size_t t) {
    const int rays_here = std::max(16, int(std::ceil(double(1 << 20) * power_weight[t] / power_total)));
    Rng rng(t, 99);
    Vec3f n = mesh.normal(t);
    int escapes = 0, backs = 0;
    for (int i = 0; i < rays_here; ++i) {
      float b1, b2, cos_theta;
      sample_uniform_triangle(rng.uniform(), rng.uniform(), b1, b2);
      Vec3f x = (1 - b1 - b2) * mesh.corner(t, 0) + b1 * mesh.corner(t, 1) + b2 * mesh.corner(t, 2);
      Vec3f d = sample_cosine_hemisphere(n, rng.uniform(), rng.uniform(), cos_theta);
      RayHit hit;
      if (!rays.intersect(x + rays.epsilon() * n, d, 0.0f, 1e30f, hit)) ++escapes;
      else if (!hit.front_facing) ++backs;
    }
    Eigen::Array3d power = s.radiosity[t].cast<double>() * mesh.area(t);
    escaped[t] = power * (double(escapes) / rays_here);
    back_hit[t] = power * (double(backs) / rays_here);  // lost on one-sided backs: absorbed
  });
  Eigen::Array3d emitted = Eigen::Array3d::Zero(), absorbed = Eigen::Array3d::Zero(), out = Eigen::Array3d::Zero();
  for (size_t t = 0; t < nt; ++t) {
    const Material& m = scene.material_of(t);
    Eigen::Array3d e = m.emitted_radiosity().cast<double>(), rho = m.reflectance.cast<double>();
    Eigen::Array3d b = s.radiosity[t].cast<double>();
    Eigen::Array3d irradiance = (b - e) / rho;
    emitted += e * mesh.area(t);
    absorbed += (1.0 - rho) * irradiance * mesh.area(t) + back_hit[t];
    out += escaped[t];
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR((absorbed[c] + out[c]) / emitted[c], 1.0, 0.01) << "channel " << c << ": absorbed " << absorbed[c]
                                                                << " escaped " << out[c] << " emitted " << emitted[c];
    // Not a degenerate balance: a good part escapes and a good part is absorbed.
    EXPECT_GT(out[c], 0.1 * emitted[c]);
    EXPECT_GT(absorbed[c], 0.1 * emitted[c]);
  }
}

TEST(Progressive, OneSidedAndTwoSidedSources) {
  // A source square at z = 0.5 between two receivers at z = 0 (facing up) and z = 1 (facing
  // down). One-sided (front = −z, toward the lower one): the upper receiver gets nothing.
  // Two-sided: both get the same, by symmetry.
  auto build = [](bool two_sided) {
    Scene scene;
    add_material(scene, "source", Rgb::Zero(), Rgb::Constant(1.0f / kPi), two_sided);
    add_material(scene, "receiver", Rgb::Constant(kReceiverReflectance), Rgb::Zero());
    add_quad(scene, "source", {0, 0, 0.5f}, {0, 1, 0.5f}, {1, 1, 0.5f}, {1, 0, 0.5f}, 0, 2);
    add_quad(scene, "lower", {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 1, 4);
    add_quad(scene, "upper", {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}, 1, 4);
    return scene;
  };
  ProgressiveOptions options = form_factor_options();
  // Coarser patches than the form-factor tests: this test compares two symmetric configurations
  // (same discretisation on both sides), not against an analytic value.
  options.max_patch_area = 1.0f / 64.0f;
  Scene one = build(false);
  RadiositySolution s1 = solve(one, options);
  double lower1 = object_radiosity(one, s1, 1), upper1 = object_radiosity(one, s1, 2);
  EXPECT_GT(lower1, 0.1);
  EXPECT_EQ(upper1, 0.0);
  EXPECT_EQ(s1.radiosity_back[0][0], 0.0f);

  Scene two = build(true);
  RadiositySolution s2 = solve(two, options);
  double lower2 = object_radiosity(two, s2, 1), upper2 = object_radiosity(two, s2, 2);
  EXPECT_NEAR(upper2, lower2, 0.02 * lower2);  // same sampling error bound as the form factors
  EXPECT_NEAR(lower2, lower1, 0.02 * lower1);  // the front side is unchanged by a second side
  EXPECT_FLOAT_EQ(s2.radiosity_back[0][0], 1.0f);  // both sides emit Eᵉ = 1 (ρ = 0)
  // A one-sided receiver seen from behind gathers nothing: flip the lower receiver.
  Scene flipped = build(false);
  for (uint32_t t = flipped.objects[1].first_triangle; t < flipped.objects[1].first_triangle + flipped.objects[1].triangle_count; ++t)
    std::swap(flipped.mesh.indices[3 * t + 1], flipped.mesh.indices[3 * t + 2]);
  RadiositySolution s3 = solve(flipped, options);
  EXPECT_EQ(object_radiosity(flipped, s3, 1), 0.0);
}

TEST(Progressive, FurnaceStaysExactWhicheverShotsSplitTheReceivers) {
  // Adaptive substructuring: a receiver near the shooter gathers at its elements only when the
  // shot would misplace more than element_split_power of the emitted power within it, once for
  // all of them otherwise, both with Lambert's factor at the element points. That one quadrature
  // is what keeps each receiver's row sum at 1 in a closed scene, so the furnace must hold
  // whether no shot splits (a budget no shot can exceed: the misplaced power is at most
  // ρ_r Φ_s ≤ the emitted power), every near shot does (budget 0), or the default decides. The
  // 1% is the furnace test's bound above; mixing the patch centroid's factor for unsplit shots
  // with the elements' for split ones measured 1.7% here.
  Scene scene = furnace_cube(0.5f, 1.0f / kPi, 3);
  ProgressiveOptions options;
  options.ambient = false;
  options.threshold = 1e-3f;
  options.shooter_samples = 16;
  size_t rays_unsplit = 0, rays_split = 0;
  for (float budget : {1.0f, 0.0f}) {
    options.element_split_power = budget;
    RadiositySolution s = solve(scene, options);
    double worst = 0.0;
    for (const Rgb& b : s.radiosity) worst = std::max(worst, std::abs(double(b[0]) / 2.0 - 1.0));
    std::printf("furnace, split budget %g: worst leaf %+.3f%% off, %zu rays\n", budget, 100 * worst, s.stats.rays);
    EXPECT_LT(worst, 0.01) << "split budget " << budget;
    (budget > 0 ? rays_unsplit : rays_split) = s.stats.rays;
  }
  // The switch is live: splitting every near receiver casts each element point's own rays.
  EXPECT_GT(rays_split, rays_unsplit);
}

TEST(Progressive, ReproducibleForAFixedSeed) {
  Scene scene = open_room(4);
  ProgressiveOptions options;
  options.threshold = 1e-2f;
  RadiositySolution a = solve(scene, options), b = solve(scene, options);
  ASSERT_EQ(a.radiosity.size(), b.radiosity.size());
  for (size_t t = 0; t < a.radiosity.size(); ++t) EXPECT_TRUE((a.radiosity[t] == b.radiosity[t]).all());
  EXPECT_EQ(a.stats.rays, b.stats.rays);
}

}  // namespace
}  // namespace facerad::test
