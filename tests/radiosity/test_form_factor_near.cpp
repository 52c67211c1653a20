// The receiver-mean vector form factor of a near link (form_factor.h,
// triangle_mean_vector_form_factor) against what geometry guarantees: Howell's closed form for
// directly opposed squares, a brute-force fine quadrature of the point form factor, reciprocity
// A_r F_rs = A_s F_sr, and the energy bound Σ_r A_r F_rs ≤ A_s over receivers tiling a plane.
// The old fixed 3-point rule fails each of them by 20-100% one millimetre from the source.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "radiosity/form_factor.h"
#include "radiosity/vector_transfer.h"

namespace facerad::test {
namespace {

using Triangle = std::array<Vec3d, 3>;

// Howell's catalogue C-11: directly opposed parallel a × b rectangles a distance c apart.
double opposed_rectangles_form_factor(double a, double b, double c) {
  const double x = a / c, y = b / c, x2 = x * x, y2 = y * y;
  return 2.0 / (kPiD * x * y) *
         (0.5 * std::log((1 + x2) * (1 + y2) / (1 + x2 + y2)) + x * std::sqrt(1 + y2) * std::atan(x / std::sqrt(1 + y2)) +
          y * std::sqrt(1 + x2) * std::atan(y / std::sqrt(1 + x2)) - x * std::atan(x) - y * std::atan(y));
}

double area_of(const Triangle& t) { return 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).norm(); }
Vec3d normal_of(const Triangle& t) { return (t[1] - t[0]).cross(t[2] - t[0]).normalized(); }

// A_r · F(r → s) through the near-link quadrature, the source clipped to the receiver's front
// half-space as make_link does.
double receiver_power(const Triangle& receiver, const Triangle& source, const AdaptiveQuadrature& q = {}) {
  Vec3d clipped[4];
  const Vec3d rn = normal_of(receiver);
  const int count = clip_polygon_to_halfspace(source.data(), 3, rn, receiver[0], clipped);
  const Vec3d mean = triangle_mean_vector_form_factor(receiver, clipped, count, normal_of(source), 1e-12, q);
  return area_of(receiver) * rn.dot(mean);
}

// The brute-force reference: 4^depth congruent sub-triangles, the point form factor at each
// centroid (an independent rule, not the adaptive one's 3 points). depth 10: 1M points, leaves
// 0.07 mm across for the 5 cm triangles below, 14× finer than the 1 mm gap.
double brute_force_mean(const Triangle& receiver, const Triangle& source, int depth) {
  Vec3d clipped[4];
  const Vec3d rn = normal_of(receiver), sn = normal_of(source);
  const int count = clip_polygon_to_halfspace(source.data(), 3, rn, receiver[0], clipped);
  const int n = 1 << depth;  // n × n grid of the barycentric parameter square, 2 triangles per cell
  const Vec3d u = (receiver[1] - receiver[0]) / n, v = (receiver[2] - receiver[0]) / n;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; i + j < n; ++j) {
      for (int upper = 0; upper < 2; ++upper) {
        if (upper && i + j + 1 >= n) continue;
        const Vec3d x = receiver[0] + (upper ? (i + 2.0 / 3) * u + (j + 2.0 / 3) * v : (i + 1.0 / 3) * u + (j + 1.0 / 3) * v);
        if (sn.dot(x - source[0]) > 0) sum += rn.dot(polygon_vector_form_factor(x, clipped, count));
      }
    }
  return sum / double(n * n);
}

constexpr double kGap = 1e-3;  // m, the hospital's lamps under their ceilings
constexpr double kLeg = 0.05;  // m, a receiver of a few cm: the min-area sub-triangles' scale

// The source: a right triangle in z = 0 facing +z. The receiver: the same triangle flipped to
// face −z, kGap above, shifted along x by `shift` (0: right above; kLeg/2: half overlapping).
Triangle source_triangle() { return {Vec3d(0, 0, 0), Vec3d(kLeg, 0, 0), Vec3d(0, kLeg, 0)}; }
Triangle receiver_triangle(double shift) {
  return {Vec3d(shift, 0, kGap), Vec3d(shift, kLeg, kGap), Vec3d(shift + kLeg, 0, kGap)};
}

TEST(NearFormFactor, OpposedSquaresOneMillimetreApartMatchHowell) {
  // Two 5 cm squares 1 mm apart, two triangles each: Σ over the four triangle pairs of A_r F_rs
  // is A·F(C-11) exactly. 2e-3 relative: the near-link rule's error measured on these sizes
  // (≤ 0.16%, the brute-force comparison below); a 3-point rule's error of a few % on the pairs
  // that straddle the diagonal could not pass.
  const double a = kLeg;
  const Triangle s1 = {Vec3d(0, 0, 0), Vec3d(a, 0, 0), Vec3d(a, a, 0)}, s2 = {Vec3d(0, 0, 0), Vec3d(a, a, 0), Vec3d(0, a, 0)};
  const Triangle r1 = {Vec3d(0, 0, kGap), Vec3d(a, a, kGap), Vec3d(a, 0, kGap)},
                 r2 = {Vec3d(0, 0, kGap), Vec3d(0, a, kGap), Vec3d(a, a, kGap)};
  ASSERT_LT(normal_of(r1).z(), -0.99);
  const double power = receiver_power(r1, s1) + receiver_power(r1, s2) + receiver_power(r2, s1) + receiver_power(r2, s2);
  const double exact = a * a * opposed_rectangles_form_factor(a, a, kGap);
  std::printf("opposed squares: adaptive %.7f, Howell %.7f (F = %.5f)\n", power / (a * a), exact / (a * a), exact / (a * a));
  EXPECT_NEAR(power / exact, 1.0, 2e-3);
  // The closed form itself (unit squares one apart): 0.199825.
  EXPECT_NEAR(opposed_rectangles_form_factor(1, 1, 1), 0.199825, 1e-6);
}

TEST(NearFormFactor, ReceiverMeanMatchesBruteForceAndReciprocity) {
  for (const double shift : {0.0, 0.3 * kLeg, 0.5 * kLeg, 0.9 * kLeg}) {
    const Triangle s = source_triangle(), r = receiver_triangle(shift);
    const double reference = area_of(r) * brute_force_mean(r, s, 10);
    const double adaptive = receiver_power(r, s);
    AdaptiveQuadrature fixed;
    fixed.max_depth = 0;  // the old rule: the receiver's 3 interior points
    const double three_point = receiver_power(r, s, fixed);
    const double reverse = receiver_power(s, r);  // A_s F_sr
    std::printf("shift %.3f m: brute force %.7g, adaptive %.7g (%+.4f%%), 3-point %+.1f%%, A_s F_sr %.7g\n", shift,
                reference, adaptive, 100 * (adaptive / reference - 1), 100 * (three_point / reference - 1), reverse);
    // 3e-3 relative: the brute force's own error (centroid rule at 0.07 mm cells, a 1 mm step:
    // depth 9 and 10 agree within 1e-6 of F) plus the near-link rule's (κ 4, depth 4: measured
    // ≤ 0.17% on these triangles, vector_transfer.cpp); the 3-point rule is off by 6-93% here.
    // At the 0.9 shift only the step's tail is left (F 1% of the overlapping case's, set by the
    // few leaves at the source's corner): 1e-2 there (measured −0.29%, reciprocity 0.72%).
    const double tolerance = shift < 0.8 * kLeg ? 3e-3 : 1e-2;
    EXPECT_NEAR(adaptive / reference, 1.0, tolerance) << "shift " << shift;
    // Reciprocity A_r F_rs = A_s F_sr holds for the exact means; both are computed by the same
    // rule from opposite ends, so their agreement checks the rule at both ends (as above).
    EXPECT_NEAR(adaptive / reverse, 1.0, tolerance) << "shift " << shift;
  }
  // And the old rule was wrong here (so this test can fail): +37% at half overlap (measured).
  AdaptiveQuadrature fixed;
  fixed.max_depth = 0;
  const Triangle s = source_triangle(), r = receiver_triangle(0.5 * kLeg);
  EXPECT_GT(receiver_power(r, s, fixed) / receiver_power(r, s), 1.3);
}

TEST(NearFormFactor, ReceiversTilingAPlaneGetAtMostTheSourcesPower) {
  // A 10 × 10 grid of 1 cm receiver squares (200 triangles) 1 mm above a 5 cm source triangle,
  // offset so the source's edges cross receivers anywhere: Σ_r A_r F_rs = A_s F(s → tiles) ≤ A_s,
  // and here, since the tiles extend ≥ 2.5 cm past every edge (F(s → beyond) ≈ gap/2.5 cm ≈ 4%),
  // at least 0.9 A_s. (A regular tiling of small cells is a composite rule, where the 3-point
  // errors of the cells straddling an edge cancel: the old rule passes here too, measured 0.99955.
  // Its creation needs the solver's uneven receivers, see test_fcr_near_contact.cpp.)
  const Triangle s = {Vec3d(0.013, 0.021, 0), Vec3d(0.063, 0.021, 0), Vec3d(0.013, 0.071, 0)};
  const double cell = 0.01, x0 = -0.012, y0 = -0.004;
  double adaptive = 0, three_point = 0;
  AdaptiveQuadrature fixed;
  fixed.max_depth = 0;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const double x = x0 + i * cell, y = y0 + j * cell;
      const Triangle t1 = {Vec3d(x, y, kGap), Vec3d(x + cell, y + cell, kGap), Vec3d(x + cell, y, kGap)};
      const Triangle t2 = {Vec3d(x, y, kGap), Vec3d(x, y + cell, kGap), Vec3d(x + cell, y + cell, kGap)};
      for (const Triangle& t : {t1, t2}) {
        adaptive += receiver_power(t, s);
        three_point += receiver_power(t, s, fixed);
      }
    }
  const double source_area = area_of(s);
  std::printf("tiles: adaptive %.5f A_s, 3-point %.5f A_s\n", adaptive / source_area, three_point / source_area);
  EXPECT_LE(adaptive, source_area * (1 + 2e-3));  // 2e-3: the rule's measured accuracy, as above
  EXPECT_GT(adaptive, 0.9 * source_area);
}

}  // namespace
}  // namespace facerad::test
