// Face cluster radiosity against what geometry guarantees for a small CONVEX lamp: a wall's direct
// light from a closed, one-sided octahedron (the MGF hospital's 3.5 cm wall-lamp bulbs), exact by
// Lambert's polygon formula. Such a lamp is a non-flat source cluster at every level above its
// faces, whose vector model radiates its faces' light as max(0, P⃗·ω) plus a uniform remainder:
// the right power, misdirected, so the links out of it must be split (source_is_folded).
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "radiosity/form_factor.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

constexpr float kBulbRadius = 0.035f, kBulbRadiance = 100.0f, kWallReflectance = 0.6f;

constexpr int kOctahedronFaces[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                        {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};

// The octahedron's six corners around `centre` (faces kOctahedronFaces, fronts outward).
std::array<Vec3d, 6> octahedron_corners(const Vec3d& centre, double r) {
  return {centre + Vec3d(r, 0, 0), centre - Vec3d(r, 0, 0), centre + Vec3d(0, r, 0),
          centre - Vec3d(0, r, 0), centre + Vec3d(0, 0, r), centre - Vec3d(0, 0, r)};
}

// Mean over the wall y = 0, x ∈ [0, X], z ∈ [0, Z] (normal +y) of Σ F(x → face) over the faces
// whose fronts face x: the bulb is convex, so those are exactly the faces x sees, unoccluded.
// Cells split until under a tenth of their distance to the bulb (E varies on that scale), then a
// 2 × 2 Gauss rule.
double wall_mean_form_factor(const std::vector<std::array<Vec3d, 3>>& faces, const Vec3d& centre, double X, double Z) {
  const double g = 0.5 / std::sqrt(3.0);
  std::function<double(double, double, double, double)> cell = [&](double x0, double z0, double w, double h) {
    if (std::max(w, h) > 0.1 * (Vec3d(x0 + w / 2, 0, z0 + h / 2) - centre).norm())
      return cell(x0, z0, w / 2, h / 2) + cell(x0 + w / 2, z0, w / 2, h / 2) + cell(x0, z0 + h / 2, w / 2, h / 2) +
             cell(x0 + w / 2, z0 + h / 2, w / 2, h / 2);
    double sum = 0;
    for (double a : {0.5 - g, 0.5 + g})
      for (double b : {0.5 - g, 0.5 + g}) {
        const Vec3d x(x0 + a * w, 0, z0 + b * h);
        for (const auto& f : faces)
          if ((f[1] - f[0]).cross(f[2] - f[0]).dot(x - f[0]) > 0)
            sum += point_polygon_form_factor(x, Vec3d(0, 1, 0), f.data(), 3);
      }
    return sum / 4 * w * h;
  };
  return cell(0, 0, X, Z) / (X * Z);
}

TEST(FcrConvexLamp, WallsDirectLightMatchesLambert) {
  // The closed 4 × 4 × 3 m room, black but for the wall y = 0 (ρ 0.6), so that wall's radiosity
  // is exactly ρ × its direct light: mean radiance ρ·Le·mean ΣF. The bulb's centre is 1.7 m up,
  // 2 m along the wall, `gap` + r off it. (The quadrature agrees with the path tracer at gap
  // 0.5: 0.01516 against 0.01525 ± 1.3%, 50k points.)
  // Tolerance 4%: the quadrature is exact to far better than that, and fcr reads +2.4 / +2.6 /
  // +2.0% at gaps 0.2 / 0.5 / 1 m (ε 2e-4); with the folded-source split for lamps at a half of
  // their power in the remainder, as for reflectors, +6.3 / +6.9 / −3.5%.
  for (const float gap : {0.2f, 0.5f, 1.0f}) {
    Scene scene;
    scene.path = "generated:convex-lamp-room";
    const uint32_t black = add_material(scene, "black", Rgb::Zero(), Rgb::Zero());
    const uint32_t wall = add_material(scene, "wall", Rgb::Constant(kWallReflectance), Rgb::Zero());
    const uint32_t lamp = add_material(scene, "bulb", Rgb::Zero(), Rgb::Constant(kBulbRadiance));
    add_closed_room(scene, black, 1);
    const uint32_t lit = 4;  // "y-"
    ASSERT_EQ(scene.objects[lit].name, "y-");
    set_object_material(scene, lit, wall);
    const Vec3d centre(2.0, gap + kBulbRadius, 1.7);
    // One closed mesh on shared corners, as the MGF loader welds it, so that it clusters as one.
    const std::array<Vec3d, 6> corners = octahedron_corners(centre, kBulbRadius);
    SurfaceMesh bulb;
    std::vector<std::array<Vec3d, 3>> faces;
    for (const Vec3d& p : corners) bulb.positions.push_back(p.cast<float>());
    for (const auto& t : kOctahedronFaces) {
      bulb.indices.insert(bulb.indices.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
      faces.push_back({corners[t[0]], corners[t[1]], corners[t[2]]});
    }
    add_surface_mesh(scene, "bulb", bulb, lamp);
    const double exact = kWallReflectance * kBulbRadiance *
                         wall_mean_form_factor(faces, centre, kClosedRoomX, kClosedRoomZ);
    const double got = fcr_object_means(scene, 2e-4)[lit].x();
    std::printf("bulb %.1f m from the wall: fcr %.5f, Lambert %.5f (%+.1f%%)\n", gap, got, exact,
                100 * (got / exact - 1));
    EXPECT_NEAR(got, exact, 0.04 * exact) << "gap " << gap;
  }
}

}  // namespace
}  // namespace facerad::test
