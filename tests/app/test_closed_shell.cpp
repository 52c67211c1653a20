// `facerad render --method fcr` on closed two-sided shells (MGF's default sidedness): a camera
// inside a closed box looks at the inward twins of its faces (scene/two_sided.h), which face a
// closed, unlit volume and in truth show nothing. Before render_fcr passed the twins to the
// solver (FcrOptions::two_sided_twin), a link at a volume node holding both sheets of a thin post
// pushed its light onto the inner faces too (tests/radiosity/test_fcr_closed_box.cpp has the
// library-level figures and the cause); here the same mistake is caught through the command line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "render/image_io.h"
#include "mgf_text.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
using test::run_facerad;
using test::scratch_dir;
using test::MgfText;
using test::write_file;

// FcrClosedBox's room in MGF: 4 × 4 × 3 m, one-sided walls facing in (ρ 0.5), a 0.6 m lamp 1 cm
// under the ceiling facing down, and 5 × 5 two-sided posts 1.5 × 1.5 × 45 cm (ρ 0.1, the
// classroom's chrome chair legs) standing on the floor. Post (i, j) spans x 0.9 + 0.5 i, y 0.5 + 0.6 j.
fs::path write_room_with_posts(const fs::path& dir) {
  MgfText mgf;
  mgf.line("m wall =\n\tsides 1\n\trd 0.5");
  mgf.box(Vec3f(0, 0, 0), Vec3f(4, 4, 3), /*inward=*/true);
  mgf.line("m lamp =\n\tsides 1\n\ted 100");
  mgf.quad({1.7f, 1.7f, 2.99f}, {0, 0.6f, 0}, {0.6f, 0, 0});  // faces −z
  mgf.line("m chrome =\n\trd 0.1");  // two-sided: MGF's default
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      mgf.line("o post" + std::to_string(5 * i + j));
      mgf.box(Vec3f(0.9f + 0.5f * float(i), 0.5f + 0.6f * float(j), 0.0f), Vec3f(0.015f, 0.015f, 0.45f), false);
      mgf.line("o");
    }
  const fs::path path = dir / "posts.mgf";
  write_file(path, mgf.text);
  return path;
}

struct ClosedShellImageStats {
  double mean = 0, max = 0;  // of (R + G + B) / 3 over the pixels
};

ClosedShellImageStats closed_shell_image_stats(const fs::path& path) {
  const Image image = read_image(path);
  ClosedShellImageStats s;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const double v = image.rgb(x, y).mean();
      s.mean += v;
      s.max = std::max(s.max, v);
    }
  s.mean /= double(image.width) * image.height;
  return s;
}

TEST(ClosedShellCli, ACameraInsideAClosedTwoSidedPostSeesItDark) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_room_with_posts(dir);
  auto render = [&](const std::string& camera, const std::string& args, const std::string& name) {
    const fs::path out = dir / (name + ".exr");
    const auto r = run_facerad("render '" + scene.string() + "' --width 4 --height 4 --camera " + camera + " -o '" +
                               out.string() + "' " + args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.exit_code == 0 ? closed_shell_image_stats(out) : ClosedShellImageStats{1e30, 1e30};
  };
  // A camera 20 cm up post (i, j)'s axis looks up at its inner walls and cap (90°).
  auto inside = [](int i, int j) {
    const float x = 0.9075f + 0.5f * float(i), y = 0.5075f + 0.6f * float(j);
    char text[128];
    std::snprintf(text, sizeof text, "%.9g,%.9g,0.2,%.9g,%.9g,1,1,0,0,90", x, y, x, y);
    return std::string(text);
  };
  // The light there is to leak: post (2, 2)'s −y face seen from 10 cm (4°: the face alone), path-traced.
  const double lit = render("1.9075,1.6075,0.3,1.9075,1.7075,0.3,0,0,1,4", "--method pathtrace --spp 256 --seed 3",
                            "outside-pt").mean;
  ASSERT_GT(lit, 0.0);
  // The path tracer agrees that the inside is dark (no ray gets in: the box is closed).
  EXPECT_EQ(render(inside(3, 0), "--method pathtrace --spp 16 --seed 3", "inside-pt").max, 0.0);
  // ε 1e-2: coarse, so that links to the dark posts stop at volume nodes (where a shell's two
  // sheets used to be siblings). In truth the inside is 0; 1e-3 of the outside allows for
  // round-off. Measured before render_fcr passed the twins: in the solution, Σ A·B over the posts'
  // inner faces was 0.198 of that over their outer faces, per post 0 to 3.9, which posts
  // depending on float details of the geometry (the same room rounded differently lit (2, 2)'s
  // inside at 0.085 of its outside, this one at 4e-4), so every post is looked into; through
  // this test, flat: 10 of the 25 posts lit inside, max 2.09e-5 (0.21 of the outside, 1.0e-4),
  // smooth in (3, 0) max 2.08e-5, the gather 0. With the twins every display shows exactly 0.
  // 29 commands: 18 CPU-s (most of it process start-up); under AddressSanitizer one row of posts,
  // (1..4, 0) of which leaked.
  const int rows = test::kSanitizedBuild ? 1 : 5;
  double worst = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < rows; ++j) {
      const ClosedShellImageStats s = render(inside(i, j), "--method fcr --error 1e-2 --display flat",
                                             "inside-" + std::to_string(i) + std::to_string(j));
      worst = std::max(worst, s.max);
      EXPECT_LT(s.max, 1e-3 * lit) << "post (" << i << ", " << j << "): light reaches the inside of a closed two-sided post";
    }
  std::printf("inside %d posts, flat: max %.3g (outside, path-traced: %.3g)\n", 5 * rows, worst, lit);
  // The other displays, in the post that leaked most. The gather showed 0 there even before: its
  // own rays from an inner face are blocked by the post's walls (only its folded links are the
  // solver's); smooth interpolates the flat leaves.
  for (const char* display : {"smooth", "gather"}) {
    const ClosedShellImageStats s = render(inside(3, 0), std::string("--method fcr --error 1e-2 --display ") + display,
                                           std::string("inside-30-") + display);
    std::printf("inside post (3, 0), %s: mean %.3g, max %.3g\n", display, s.mean, s.max);
    EXPECT_LT(s.max, 1e-3 * lit) << display << ": light reaches the inside of a closed two-sided post";
  }
}

}  // namespace
}  // namespace facerad
