// The bright rim a lamp hung 1 mm under a ceiling lights around its outline, against the exact
// integral of each pixel (Lambert's polygon formula, written out here: neither method's code).
// The lamp's up side sends the ceiling outside its outline (ρ·Le)(1 − d/√(d² + g²))/2 at a
// distance d from a straight edge (g the gap): a band ~g wide holding ρ·Le·g/2 per metre of edge,
// all of it inside the few pixels the edge crosses. A pixel's 4 gather samples hit the band or
// miss it (MgfCompare's hospital ceiling: one pixel at 6× the path tracer's value was +12.6% of
// the surface's mean); the gather resamples such pixels (GatherOptions::rim_max_samples).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "mgf_text.h"
#include "render/image_io.h"
#include "scene/scene_loader.h"
#include "test_support.h"

namespace facerad::test {
namespace {

namespace fs = std::filesystem;

// Form factor from a point x (unit normal n) to a convex polygon, Lambert's contour formula.
double lambert_form_factor(const Vec3d& x, const Vec3d& n, const std::vector<Vec3d>& polygon) {
  double sum = 0;
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Vec3d a = (polygon[i] - x).normalized(), b = (polygon[(i + 1) % polygon.size()] - x).normalized();
    const Vec3d c = a.cross(b);
    const double s = c.norm();
    if (s > 0) sum += std::atan2(s, a.dot(b)) * n.dot(c / s);
  }
  return std::abs(sum) / (2 * kPiD);
}

// 4-point Gauss-Legendre over each interval between sorted breakpoints.
template <class F>
double integrate(const std::vector<double>& breaks, const F& f) {
  static const double node[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double weight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  double sum = 0;
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double m = 0.5 * (breaks[i] + breaks[i + 1]), r = 0.5 * (breaks[i + 1] - breaks[i]);
    for (int k = 0; k < 4; ++k) sum += weight[k] * r * f(m + r * node[k]);
  }
  return sum;
}

// [a, b] cut at the lamp's edges ±(0, 10 µm .. 32 mm, doubling) and every 5 mm: the rim's profile
// varies on the scale of the gap (1 mm), the rest on the pixel's.
std::vector<double> breakpoints(double a, double b, const std::vector<double>& edges) {
  std::vector<double> cuts{a, b};
  for (double e : edges) {
    cuts.push_back(e);
    for (double d = 1e-5; d < 0.04; d *= 2) cuts.push_back(e - d), cuts.push_back(e + d);
  }
  for (double t = a; t < b; t += 0.005) cuts.push_back(t);
  std::vector<double> kept;
  for (double c : cuts)
    if (c >= a && c <= b) kept.push_back(c);
  std::sort(kept.begin(), kept.end());
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());
  return kept;
}

TEST(GatherNearContactRim, CeilingPixelsAroundALampHungOneMillimetreBelowMatchTheExactIntegral) {
  // Ceiling (ρ 0.5, one-sided, facing down) at z = 2.5; a black two-sided lamp [0, 0.5]² at
  // z = 2.499; nothing else, so the ceiling's only light is the lamp's up side: B/π = ρ·Le·F.
  const double rho = 0.5, gap = 0.001, z_ceiling = 2.5, z_lamp = z_ceiling - gap;
  MgfText mgf;
  mgf.line("m ceiling =\n\tsides 1\n\tc\n\trd 0.5");
  mgf.quad(Vec3f(-0.5f, -0.5f, 2.5f), Vec3f(0, 1.5f, 0), Vec3f(1.5f, 0, 0));  // front −z
  mgf.line("m lamp =\n\tc\n\trd 0\n\ted 100");
  mgf.quad(Vec3f(0, 0, float(z_lamp)), Vec3f(0, 0.5f, 0), Vec3f(0.5f, 0, 0));  // front −z, two-sided
  const fs::path dir = scratch_dir();
  write_file(dir / "rim.mgf", mgf.text);
  const Scene scene = load_scene(dir / "rim.mgf");
  double le = 0;
  for (const Material& m : scene.materials) le = std::max(le, double(m.emission_radiance.mean()));
  ASSERT_GT(le, 0.0);

  // Looking straight up at the lamp's corner (0.5, 0.5) from 1.5 m, 32 × 32 pixels of 1.3 cm on
  // the ceiling; a quarter-pixel shift puts the lamp's edges inside pixels, not on their borders.
  Camera camera;
  camera.eye = Vec3f(0.5033f, 0.4967f, 1.0f);
  camera.look_at = camera.eye + Vec3f(0, 0, 1);
  camera.up = Vec3f(0, 1, 0);
  camera.fov_y_deg = 16;
  camera.width = camera.height = 32;
  char cam[200];
  std::snprintf(cam, sizeof cam, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,0,1,0,16", camera.eye.x(), camera.eye.y(),
                camera.eye.z(), camera.look_at.x(), camera.look_at.y(), camera.look_at.z());
  const std::string common =
      "render '" + (dir / "rim.mgf").string() + "' --quiet --width 32 --height 32 --camera " + cam + " -o '";
  auto render = [&](const std::string& name, const std::string& args) {
    const auto r = run_facerad(common + (dir / name).string() + "' " + args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_image(dir / name);
  };
  const Image fcr = render("fcr.exr", "--method fcr");
  const Image fcr_old = render("fcr-norim.exr", "--method fcr --rim-samples 0");
  const Image pt = render("pt.exr", "--method pathtrace --spp 1024 --seed 1");

  // Each pixel's exact mean: its footprint on the ceiling plane (the view is square on to it, so
  // the box filter is uniform there), a point seeing the lamp (1 mm nearer) reading Le.
  const Vec3d eye = camera.eye.cast<double>();
  const std::vector<Vec3d> lamp_up = {{0, 0, z_lamp}, {0.5, 0, z_lamp}, {0.5, 0.5, z_lamp}, {0, 0.5, z_lamp}};
  const double lift = (z_lamp - eye.z()) / (z_ceiling - eye.z());
  auto radiance = [&](double x, double y) {
    const double lx = eye.x() + lift * (x - eye.x()), ly = eye.y() + lift * (y - eye.y());
    if (lx >= 0 && lx <= 0.5 && ly >= 0 && ly <= 0.5) return le;
    return rho * le * lambert_form_factor(Vec3d(x, y, z_ceiling), Vec3d(0, 0, -1), lamp_up);
  };
  auto on_ceiling = [&](float px, float py) {
    const Vec3d d = camera.ray_direction(px, py).cast<double>();
    const Vec3d p = eye + d * ((z_ceiling - eye.z()) / d.z());
    return p;
  };
  // The lamp's edges as the camera sees them, on the ceiling plane: at x, y = 0.5 (the rim) and
  // where the lamp's edge projects (the lamp-ceiling boundary in the image).
  const std::vector<double> edges = {0.5, eye.x() + (0.5 - eye.x()) / lift};
  const std::vector<double> edges_y = {0.5, eye.y() + (0.5 - eye.y()) / lift};
  struct Pixel {
    double exact, fcr, old, pt;
  };
  std::vector<Pixel> band;
  for (int py = 0; py < 32; ++py)
    for (int px = 0; px < 32; ++px) {
      const Vec3d a = on_ceiling(float(px), float(py)), b = on_ceiling(float(px + 1), float(py + 1));
      const double x0 = std::min(a.x(), b.x()), x1 = std::max(a.x(), b.x());
      const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
      // The band: pixels within two pixel widths of the lamp's outline, outside the lamp.
      const double w = x1 - x0;
      const bool near_x = x0 < 0.5 + 2 * w && x1 > 0.5 && y1 < 0.5 + 2 * w;
      const bool near_y = y0 < 0.5 + 2 * w && y1 > 0.5 && x1 < 0.5 + 2 * w;
      if (!near_x && !near_y) continue;
      const auto xs = breakpoints(x0, x1, edges), ys = breakpoints(y0, y1, edges_y);
      const double exact = integrate(ys, [&](double y) { return integrate(xs, [&](double x) { return radiance(x, y); }); }) /
                           ((x1 - x0) * (y1 - y0));
      band.push_back({exact, fcr.rgb(px, py).mean(), fcr_old.rgb(px, py).mean(), pt.rgb(px, py).mean()});
    }
  ASSERT_GT(band.size(), 40u);
  // The pixels the rim crosses (over 10% of the band's brightest; the rest see its 1/d² tail,
  // 1e-3 of it) and the band's sum.
  double brightest = 0;
  for (const Pixel& p : band) brightest = std::max(brightest, p.exact);
  Pixel sum{0, 0, 0, 0}, worst{0, 0, 0, 0};
  int rim = 0;
  for (const Pixel& p : band) {
    sum.exact += p.exact, sum.fcr += p.fcr, sum.old += p.old, sum.pt += p.pt;
    if (p.exact < 0.1 * brightest) continue;
    ++rim;
    worst.fcr = std::max(worst.fcr, std::abs(p.fcr / p.exact - 1));
    worst.old = std::max(worst.old, std::abs(p.old / p.exact - 1));
    worst.pt = std::max(worst.pt, std::abs(p.pt / p.exact - 1));
  }
  std::printf("band of %zu pixels, %d on the rim: fcr %+.2f%% (worst rim pixel %.1f%%), --rim-samples 0 %+.2f%% (%.1f%%), "
              "path tracer %+.2f%% (%.1f%%)\n",
              band.size(), rim, 100 * (sum.fcr / sum.exact - 1), 100 * worst.fcr, 100 * (sum.old / sum.exact - 1),
              100 * worst.old, 100 * (sum.pt / sum.exact - 1), 100 * worst.pt);
  // Measured (gather seeds 0-5): band −0.76..+0.09%, worst rim pixel 4.3-7.6%; each rim pixel
  // gets ~16 samples in the band (rim_hits 16: ~210 samples, under the cap rim_max_samples 256,
  // so the same figures at 1024), stratified. Bounds about twice that. Fewer fail the 15%:
  // rim_hits 8 10.7-19.2%, 4 14.6-32.5%; the cap at 128, 9.0-11.1% (too thin a margin).
  EXPECT_NEAR(sum.fcr / sum.exact, 1.0, 0.02);
  EXPECT_LT(worst.fcr, 0.15);
  // Without the resampling the rim pixels' 4 samples hit the band or miss it: 91-145% off (the
  // band's sum, unbiased, still −6.9..+6.3%). The check that the figures above can fail.
  EXPECT_GT(worst.old, 0.5);
  // The path tracer (NEE + MIS; its rays start ε = 2e-5 off the surfaces, under the gap) agrees:
  // −0.06% over the band, 2.2% at worst at 1024 spp, noise ~1% per pixel.
  EXPECT_NEAR(sum.pt / sum.exact, 1.0, 0.01);
  EXPECT_LT(worst.pt, 0.05);
}

}  // namespace
}  // namespace facerad::test
