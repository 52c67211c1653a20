// Hostile meshes through the whole CLI: `facerad info`, `facerad cluster` and `facerad render`
// (the default method and --method pathtrace) on broken scans, extreme coordinates, pathological
// topology and garbage files. Every case asserts WHICH outcome it expects:
//  - success with a correct result: info reports the counts the file implies, cluster writes one
//    id per input face, render writes an image whose pixels show the emitter's exact radiance;
//  - or a clear error: exit status 1, one line "facerad: error: <file>[:line]: <problem>", no
//    crash, no sanitizer report, no output file.
//
// The render check is exact physics, not an earlier output: every mesh here is a black (Kd 0)
// emitter of radiance Le = (1, 2, 3), seen head-on by a camera whose central pixels lie wholly on
// it. A box-filtered pixel on a non-reflecting emitter is exactly Le; a pixel on the BACK of a
// one-sided face is exactly 0.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "render/image_io.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::run_facerad;
using test::scratch_dir;
using test::write_file;

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

const char* kLampMtl = "newmtl lamp\nKd 0 0 0\nKe 1 2 3\n";
const Rgb kLe(1.0f, 2.0f, 3.0f);

// The unit quad [0,1]² at z = 0, front +z, with the lamp material; `extra` is appended.
std::string lamp_header() { return "mtllib lamp.mtl\nusemtl lamp\n"; }
std::string unit_quad() { return "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n"; }

fs::path write_obj(const fs::path& dir, const std::string& name, const std::string& body) {
  write_file(dir / "lamp.mtl", kLampMtl);
  write_file(dir / name, body);
  return dir / name;
}

// Head-on camera over the quad [0,s]² (s = scale): at distance 2s, fov 30°, the view spans
// [−0.036 s, 1.036 s], so pixels 2..13 of 16 lie wholly inside the quad.
std::string camera_over_quad(double scale = 1.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "--camera %.17g,%.17g,%.17g,%.17g,%.17g,0,0,1,0,30", 0.5 * scale, 0.5 * scale,
                2.0 * scale, 0.5 * scale, 0.5 * scale);
  return buffer;
}

void expect_clean_exit(const CommandResult& r) {
  EXPECT_EQ(r.output.find("Sanitizer"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("runtime error"), std::string::npos) << r.output;
  EXPECT_LT(r.exit_code, 128) << "killed by a signal: " << r.output;
}

void expect_success(const CommandResult& r, const std::string& what) {
  expect_clean_exit(r);
  EXPECT_EQ(r.exit_code, 0) << what << ": " << r.output;
}

// Exit 1 and exactly one error line that contains every fragment.
void expect_error(const CommandResult& r, const std::string& what, std::initializer_list<std::string> fragments) {
  expect_clean_exit(r);
  EXPECT_EQ(r.exit_code, 1) << what << ": " << r.output;
  const size_t at = r.output.find("facerad: error: ");
  ASSERT_NE(at, std::string::npos) << what << ": " << r.output;
  const size_t end = r.output.find('\n', at);
  const std::string line = r.output.substr(at, end == std::string::npos ? std::string::npos : end - at);
  EXPECT_EQ(r.output.find("facerad: error: ", at + 1), std::string::npos) << "more than one error line: " << r.output;
  EXPECT_LT(line.size(), 400u) << "an error is one readable line: " << line.substr(0, 400);
  for (const std::string& f : fragments) EXPECT_NE(line.find(f), std::string::npos) << what << ": '" << f << "' not in: " << line;
}

// run_facerad appends "2>&1" after the arguments, which overrides a "2>/dev/null" given in them:
// stderr always reaches the output. Warnings (whole lines "facerad: warning: ...", on stderr) are
// therefore taken out here; what is left must be exactly the JSON document of stdout.
nlohmann::json info_json(const fs::path& scene) {
  CommandResult r = run_facerad("info --json " + quote(scene));
  expect_success(r, "info");
  std::string json;
  for (size_t at = 0; at < r.output.size();) {
    size_t end = r.output.find('\n', at);
    end = end == std::string::npos ? r.output.size() : end + 1;
    if (r.output.compare(at, 18, "facerad: warning: ") != 0) json += r.output.substr(at, end - at);
    at = end;
  }
  try {
    return nlohmann::json::parse(json);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "info --json printed no JSON: " << r.output.substr(0, 500);
    return {};
  }
}

CommandResult cluster(const fs::path& scene, const fs::path& ids) {
  return run_facerad("cluster " + quote(scene) + " -k 1 --ids " + quote(ids));
}

CommandResult render(const fs::path& scene, const fs::path& out, const std::string& method, const std::string& camera) {
  return run_facerad("render " + quote(scene) + " -o " + quote(out) + (method.empty() ? "" : " --method " + method) +
                     " --width 16 --height 16 --spp 4 -q " + camera);
}

size_t line_count(const fs::path& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// Every pixel finite and non-negative; the central block (wholly on the front of the emitter)
// exactly Le. Radiance there is Le by definition of a non-reflecting emitter; the estimator adds
// identical samples, so the only error is float rounding of Le (relative 1e-6).
void expect_lamp_image(const fs::path& exr, int x0 = 3, int x1 = 12) {
  ASSERT_TRUE(fs::exists(exr)) << exr;
  Image image = read_image(exr);
  ASSERT_EQ(image.width, 16);
  ASSERT_EQ(image.height, 16);
  for (float v : image.pixels) ASSERT_TRUE(std::isfinite(v) && v >= 0.0f) << v;
  for (int y = 3; y <= 12; ++y)
    for (int x = x0; x <= x1; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(image.rgb(x, y)[c], kLe[c], 1e-6f * kLe[c]) << x << "," << y;
}

// All three commands must succeed with correct results.
void expect_lamp_everywhere(const fs::path& scene, size_t input_faces, const std::string& camera = camera_over_quad()) {
  const fs::path dir = scene.parent_path();
  CommandResult c = cluster(scene, dir / "ids.txt");
  expect_success(c, "cluster");
  EXPECT_EQ(line_count(dir / "ids.txt"), input_faces) << "one id per input face (dropped ones as -1)";
  for (std::string method : {"", "pathtrace"}) {
    const fs::path out = dir / ("out-" + (method.empty() ? std::string("default") : method) + ".exr");
    expect_success(render(scene, out, method, camera), "render " + method);
    expect_lamp_image(out);
  }
}

// All three commands must fail with the same clear error and write nothing.
void expect_error_everywhere(const fs::path& scene, std::initializer_list<std::string> fragments) {
  const fs::path dir = scene.parent_path();
  expect_error(run_facerad("info " + quote(scene)), "info", fragments);
  expect_error(cluster(scene, dir / "ids.txt"), "cluster", fragments);
  EXPECT_FALSE(fs::exists(dir / "ids.txt"));
  for (std::string method : {"", "pathtrace"}) {
    expect_error(render(scene, dir / "out.exr", method, camera_over_quad()), "render " + method, fragments);
    EXPECT_FALSE(fs::exists(dir / "out.exr"));
  }
}

TEST(HostileMeshes, AllCollinearFacesAreAnErrorSayingEveryFaceIsDegenerate) {
  const fs::path obj = write_obj(scratch_dir(), "collinear.obj",
                                 lamp_header() + "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\nf 1 2 4 3\n");
  expect_error_everywhere(obj, {"collinear.obj", "degenerate"});
}

TEST(HostileMeshes, ZeroAreaFacesAreDroppedWithAWarningAndTheRestIsCorrect) {
  const fs::path dir = scratch_dir();
  // Two collinear faces and one with two coincident corners before the quad (before it, so
  // that `cluster --ids` lists them as -1: see cmd_cluster.cpp on trailing dropped faces).
  const fs::path obj = write_obj(dir, "zero.obj",
                                 lamp_header() + "v 2 0 0\nv 3 0 0\nv 0 0 0\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n" +
                                     "f 4 5 1\nf 5 1 2\nf 4 3 5\nf 4 5 6\nf 4 6 7\n");
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 2);
  CommandResult warned = run_facerad("info " + quote(obj));
  EXPECT_NE(warned.output.find("dropped 3 degenerate"), std::string::npos) << warned.output;
  expect_lamp_everywhere(obj, 5);
}

TEST(HostileMeshes, DuplicateVerticesAreWeldedIntoOneSurface) {
  const fs::path dir = scratch_dir();
  // Each triangle has its own copy of the shared corners: welded, the quad has 4 vertices and
  // one interior edge.
  const fs::path obj = write_obj(dir, "dupv.obj",
                                 lamp_header() + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 4 5 6\n");
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["vertices"], 4);
  EXPECT_EQ(info["topology"]["edges"], 5);
  EXPECT_EQ(info["topology"]["boundary_edges"], 4);
  EXPECT_EQ(info["topology"]["components"], 1);
  expect_lamp_everywhere(obj, 2);
}

TEST(HostileMeshes, DuplicateFacesAreCountedAndDoNotDoubleTheRadiance) {
  const fs::path dir = scratch_dir();
  const fs::path obj = write_obj(dir, "dupf.obj", lamp_header() + unit_quad() + "f 1 2 3\nf 1 3 4\n");
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 4);
  EXPECT_EQ(info["topology"]["duplicate_faces"], 2);
  // Coincident copies: a camera ray hits one of them, so the pixel is Le, not 2 Le.
  expect_lamp_everywhere(obj, 4);
}

TEST(HostileMeshes, NanCoordinateIsAnErrorWithItsLine) {
  const fs::path obj = write_obj(scratch_dir(), "nan.obj", lamp_header() + "v 0 0 0\nv nan 0 0\nv 1 1 0\nf 1 2 3\n");
  expect_error_everywhere(obj, {"nan.obj:4", "non-finite"});
}

TEST(HostileMeshes, InfCoordinateIsAnErrorWithItsLine) {
  const fs::path obj = write_obj(scratch_dir(), "inf.obj", lamp_header() + "v 0 0 0\nv 1 0 0\nv 1 -inf 0\nf 1 2 3\n");
  expect_error_everywhere(obj, {"inf.obj:5", "non-finite"});
}

TEST(HostileMeshes, OverflowingCoordinateIsAnErrorWithItsLine) {
  // 1e39 is beyond float: read as a float it would be inf.
  const fs::path obj = write_obj(scratch_dir(), "big.obj", lamp_header() + "v 0 0 0\nv 1e39 0 0\nv 1 1 0\nf 1 2 3\n");
  expect_error_everywhere(obj, {"big.obj:4"});
}

fs::path scaled_quad(const fs::path& dir, const std::string& name, double s) {
  char body[512];
  std::snprintf(body, sizeof body, "v 0 0 0\nv %.17g 0 0\nv %.17g %.17g 0\nv 0 %.17g 0\nf 1 2 3\nf 1 3 4\n", s, s, s, s);
  return write_obj(dir, name, lamp_header() + body);
}

// Coordinates far outside single precision's comfortable range (scene/coordinate_range.h: at
// 1e30 every area overflows to inf, at 1e-30 every squared length underflows to 0) cannot give a
// correct image with float geometry, so they are a clear error naming the magnitude; just inside
// the supported range (1e8 and 1e-8: areas 1e16 and 1e-16, their reciprocals and Embree's
// degree-3 products all normal floats) the same quad renders exactly.
TEST(HostileMeshes, CoordinatesAt1e30AreAnErrorNamingTheMagnitude) {
  const fs::path obj = scaled_quad(scratch_dir(), "huge.obj", 1e30);
  expect_error_everywhere(obj, {"huge.obj", "coordinates reach 1e+30", "rescale"});
}

TEST(HostileMeshes, CoordinatesAt1eMinus30AreAnErrorNamingTheSize) {
  const fs::path obj = scaled_quad(scratch_dir(), "tiny.obj", 1e-30);
  expect_error_everywhere(obj, {"tiny.obj", "1.41e-30 across", "rescale"});
}

TEST(HostileMeshes, CoordinatesAt1e8RenderCorrectly) {
  const fs::path obj = scaled_quad(scratch_dir(), "large.obj", 1e8);
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 2);
  EXPECT_FLOAT_EQ(info["bounds"]["upper"][0].get<float>(), 1e8f);
  expect_lamp_everywhere(obj, 2, camera_over_quad(1e8));
}

TEST(HostileMeshes, CoordinatesAt1eMinus8RenderCorrectly) {
  const fs::path obj = scaled_quad(scratch_dir(), "small.obj", 1e-8);
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 2) << "a tiny face is not a degenerate face";
  expect_lamp_everywhere(obj, 2, camera_over_quad(1e-8));
}

// Under ASan+UBSan (the sanitizer stage of scripts/test.sh builds this test sanitized) every step
// runs ~10x slower; the book there has 10^5 pages, which still makes any quadratic step (10^10
// operations) a hang that the suite's timeout reports, and covers the same code paths.
constexpr int kBookPages = test::kSanitizedBuild ? 100000 : 1000000;

// The vertices and faces of a "book": `pages` triangles share the edge (0,0,0)-(0,1,0), their
// third corners at y = 0.5 on the unit circle around it, page k at angle 2π(k + ½)/pages.
std::string book_pages(int pages) {
  std::string body = "v 0 0 0\nv 0 1 0\n";
  body.reserve(size_t(pages) * 48);
  char line[96];
  for (int k = 0; k < pages; ++k) {
    const double angle = 2.0 * M_PI * (k + 0.5) / pages;
    std::snprintf(line, sizeof line, "v %.9f 0.5 %.9f\n", std::cos(angle), std::sin(angle));
    body += line;
  }
  for (int k = 0; k < pages; ++k) {
    std::snprintf(line, sizeof line, "f 1 2 %d\n", k + 3);
    body += line;
  }
  return body;
}

// The same edge with `pages` pages over [0, π] (page k at π(k + ½)/pages), the first half wound
// "f 2 1 k" (front toward increasing angles) and the second "f 1 2 k" (toward decreasing ones):
// the halves' fronts face each other.
std::string half_open_book_pages(int pages) {
  std::string body = "v 0 0 0\nv 0 1 0\n";
  char line[96];
  for (int k = 0; k < pages; ++k) {
    const double angle = M_PI * (k + 0.5) / pages;
    std::snprintf(line, sizeof line, "v %.9f 0.5 %.9f\n", std::cos(angle), std::sin(angle));
    body += line;
  }
  for (int k = 0; k < pages; ++k) {
    std::snprintf(line, sizeof line, k < pages / 2 ? "f 2 1 %d\n" : "f 1 2 %d\n", k + 3);
    body += line;
  }
  return body;
}

TEST(HostileMeshes, AMillionFacesOnOneEdge) {
  // A "book": a million triangles share the edge (0,0,0)-(0,1,0), their third corners on a
  // circle around it. One non-manifold edge of valence 10^6; every other edge is a boundary.
  // Before mesh_topology.cpp sorted big vertex buckets with std::sort, `facerad info` hung here
  // (an insertion sort over the hub vertex's 2·10^6 alternating half-edges).
  const fs::path dir = scratch_dir();
  constexpr int kPages = kBookPages;
  const fs::path obj = write_obj(dir, "book.obj", lamp_header() + book_pages(kPages));
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], kPages);
  EXPECT_EQ(info["topology"]["non_manifold_edges"], 1);
  EXPECT_EQ(info["topology"]["boundary_edges"], 2 * kPages);
  expect_success(cluster(obj, dir / "ids.txt"), "cluster");
  EXPECT_EQ(line_count(dir / "ids.txt"), size_t(kPages));
  // Seen from far out on the +x axis, the camera looks at the pages edge-on and sideways; what
  // is guaranteed is a finite, non-negative image no brighter than the emitter (pixels on a
  // black emitter are Le or 0 per channel, and a box filter averages them).
  for (std::string method : {"", "pathtrace"}) {
    const fs::path out = dir / ("book-" + method + ".exr");
    expect_success(render(obj, out, method, "--camera 5,0.5,0.3,0,0.5,0,0,1,0,40"), "render " + method);
    Image image = read_image(out);
    double max_value = 0.0;
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < 3; ++c) {
          const float v = image.rgb(x, y)[c];
          ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
          ASSERT_LE(v, kLe[c] * (1.0f + 1e-6f));
          max_value = std::max(max_value, double(v));
        }
    EXPECT_GT(max_value, 0.0) << "the book's front sides face the camera somewhere";
  }
}

// The same book with pages that reflect (ρ = 0.5) as well as emit Le = (1, 2, 3), through fcr.
// Exact answer: page j lies in the front half-space of page k (normal (sin θ_k, 0, −cos θ_k))
// iff θ_j ∈ θ_k − (0, π), and then page k lies behind page j's plane; so no front sees another
// front, nothing is reflected, and every front shows exactly Le. Before the solver dropped
// planar pairs that lie behind each other's plane (refinement_oracle.h), the oracle's bound
// (whole-sphere spread: the pages' bounding spheres all overlap) split every pair of pages down
// to the minimum element area: at 10^3 pages 83,087 elements, 5.6 GB and 220 s of refinement
// (the 10^6-page book: > 608 s and 6.1 GB before it was killed). With that drop alone the
// coarse page clusters still split until the link cap stopped them from 10^4 pages on (10^5:
// 1.3M links, 10.2 CPU-s, pixels up to Le·(1 + 5.4e-5)); the hinge test (radiosity/
// hinge_pencil.h) drops the root's self-link at once: no link, no ray, exact Le (10^5 pages
// 1.9 CPU-s in all). --max-memory 1G makes any return of the old behaviour fail fast (the link
// structure's check) instead of hanging the suite. Sanitized: 10^4 pages (the same paths).
constexpr int kReflectiveBookPages = test::kSanitizedBuild ? 10000 : 100000;

TEST(HostileMeshes, AReflectiveBookStaysCheapAndWithinThePhysicalBound) {
  const fs::path dir = scratch_dir();
  constexpr int kPages = kReflectiveBookPages;
  constexpr float kRho = 0.5f;
  write_file(dir / "page.mtl", "newmtl page\nKd 0.5 0.5 0.5\nKe 1 2 3\n");
  write_file(dir / "book.obj", "mtllib page.mtl\nusemtl page\n" + book_pages(kPages));
  const fs::path out = dir / "book.exr", stats_path = dir / "stats.json";
  const CommandResult r = run_facerad("render " + quote(dir / "book.obj") + " -o " + quote(out) +
                                      " --width 16 --height 16 --spp 4 -q --max-memory 1G --stats " +
                                      quote(stats_path) + " --camera 5,0.5,0.3,0,0.5,0,0,1,0,40");
  expect_success(r, "render the reflective book");
  std::ifstream in(stats_path);
  nlohmann::json stats = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(stats.is_discarded()) << "no --stats JSON";
  // One element per page and per BVH node (2n − 1): no triangle was subdivided (the old
  // refinement made 83,087 elements of the 10^3 pages' 1,999).
  EXPECT_LE(stats["elements"].get<double>(), 2.0 * kPages);
  // No link in any round, no visibility ray, the cap never hit: the pairs are decided, not
  // capped (was 1.3M links at the cap in round 0 at 10^5 pages).
  EXPECT_EQ(stats["links"].get<double>(), 0.0);
  EXPECT_EQ(stats["rays"].get<double>(), 0.0);
  for (const auto& round : stats["rounds"]) {
    EXPECT_EQ(round["links"].get<double>(), 0.0) << round.dump();
    EXPECT_FALSE(round["link_cap_hit"].get<bool>()) << round.dump();
  }
  // Exact reflected power: 0 (above).
  EXPECT_EQ(stats["reflected_power"].get<double>(), 0.0);
  // Image: finite, ≥ 0, and no brighter than Le/(1 − ρ) — every face emits Le and reflects ρ of
  // an irradiance that is at most π·max L, so max L ≤ Le + ρ·max L — and here Le itself holds
  // exactly (nothing is reflected), which the box filter cannot exceed (1e-6: float sums).
  Image image = read_image(out);
  double max_value = 0.0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = image.rgb(x, y)[c];
        ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
        ASSERT_LE(v, kLe[c] / (1.0f - kRho) * (1.0f + 1e-6f));
        EXPECT_LE(v, kLe[c] * (1.0f + 1e-6f)) << "pixel " << x << "," << y << " channel " << c;
        max_value = std::max(max_value, double(v));
      }
  EXPECT_GT(max_value, 0.0) << "the book's front sides face the camera somewhere";
}

// --max-links on the command line. The reflective book above no longer reaches any cap (the hinge
// test decides it), so this takes a half-open one: 2,000 pages over [0, π], the first half wound
// the other way ("f 2 1 k"), so that the two halves' fronts face each other and light does pass
// between them; its coarse clusters hold both windings, cannot get under ε by splitting
// (49a4f73: links grow with (1/ε)², not with the pages), and a low cap is hit. The cap must say so
// on stderr and in --stats, keep every round at or under it, and leave an image within the
// physical bound (no pixel may exceed Le/(1 − ρ); the gather's capped coarse links are clamped one
// by one, final_gather.cpp).
TEST(HostileMeshes, MaxLinksCapsTheRefinementSaysSoAndStaysPhysical) {
  const fs::path dir = scratch_dir();
  constexpr int kPages = test::kSanitizedBuild ? 300 : 2000;
  constexpr int kCap = test::kSanitizedBuild ? 5000 : 50000;
  constexpr float kRho = 0.5f;
  write_file(dir / "page.mtl", "newmtl page\nKd 0.5 0.5 0.5\nKe 1 2 3\n");
  write_file(dir / "book.obj", "mtllib page.mtl\nusemtl page\n" + half_open_book_pages(kPages));
  const fs::path out = dir / "book.exr", stats_path = dir / "stats.json";
  const CommandResult r = run_facerad("render " + quote(dir / "book.obj") + " -o " + quote(out) +
                                      " --width 16 --height 16 --spp 4 --max-links " + std::to_string(kCap) +
                                      " --error 2e-5 --stats " + quote(stats_path) +
                                      " --camera 5,0.5,0.3,0,0.5,0,0,1,0,40");
  expect_success(r, "render the reflective book with --max-links");
  EXPECT_NE(r.output.find("reached its cap of " + std::to_string(kCap) + " links"), std::string::npos) << r.output;
  std::ifstream in(stats_path);
  nlohmann::json stats = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(stats.is_discarded()) << "no --stats JSON";
  bool hit = false;
  for (const auto& round : stats["rounds"]) {
    hit = hit || round["link_cap_hit"].get<bool>();
    EXPECT_LE(round["links"].get<double>(), double(kCap)) << round.dump();
  }
  EXPECT_TRUE(hit) << "the cap was never reached: the test no longer exercises it";
  Image image = read_image(out);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = image.rgb(x, y)[c];
        ASSERT_TRUE(std::isfinite(v) && v >= 0.0f);
        ASSERT_LE(v, kLe[c] / (1.0f - kRho) * (1.0f + 1e-6f)) << "pixel " << x << "," << y;
      }
  // A negative cap is a usage error, not a huge unsigned one.
  const CommandResult bad = run_facerad("render " + quote(dir / "book.obj") + " -o " + quote(dir / "bad.exr") +
                                        " --max-links -1");
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad.exr"));
}

TEST(HostileMeshes, FacesWithARepeatedVertexKeepTheirRealTriangles) {
  const fs::path dir = scratch_dir();
  // "f 1 1 3": nothing; "f 1 2 2 3 4": a quad written with a repeated corner.
  const fs::path obj = write_obj(dir, "repeat.obj", lamp_header() + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 1 3\nf 1 2 2 3 4\n");
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 2);
  // Only "f 1 1 3" is degenerate: the quad's repeated corner is not a zero-area triangle of it.
  EXPECT_EQ(info["topology"]["degenerate_faces"], 1);
  CommandResult warned = run_facerad("info " + quote(obj));
  EXPECT_NE(warned.output.find("dropped 1 degenerate"), std::string::npos) << warned.output;
  expect_lamp_everywhere(obj, 2);
}

TEST(HostileMeshes, Utf8ByteOrderMarkIsReadPastInObjAndMtl) {
  // Windows editors start text files with EF BB BF; it is not part of the first statement.
  const fs::path dir = scratch_dir();
  write_file(dir / "bom.mtl", std::string("\xEF\xBB\xBF") + kLampMtl);
  write_file(dir / "bom.obj", "\xEF\xBB\xBFmtllib bom.mtl\nusemtl lamp\n" + unit_quad());
  nlohmann::json info = info_json(dir / "bom.obj");
  EXPECT_EQ(info["emitter_triangles"], 2) << "the lamp material came from the MTL";
  expect_lamp_everywhere(dir / "bom.obj", 2);
}

TEST(HostileMeshes, InconsistentWindingShowsFrontAndBackAsTheyAre) {
  const fs::path dir = scratch_dir();
  // Left half [0,0.5]x[0,1] faces +z (the camera); the right half is wound the other way and
  // shows its one-sided back: black. They share the edge x = 0.5, which is an orientation conflict.
  const fs::path obj = write_obj(dir, "winding.obj", lamp_header() +
                                                         "v 0 0 0\nv 0.5 0 0\nv 0.5 1 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\n"
                                                         "f 1 2 3\nf 1 3 4\nf 2 6 5\nf 2 3 6\n");
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["topology"]["orientation_conflicts"], 1);
  expect_success(cluster(obj, dir / "ids.txt"), "cluster");
  for (std::string method : {"", "pathtrace"}) {
    const fs::path out = dir / ("w-" + method + ".exr");
    expect_success(render(obj, out, method, camera_over_quad()), "render " + method);
    Image image = read_image(out);
    // Pixel columns 3..6 lie on x in [0.16, 0.47] (front), 9..12 on [0.57, 0.87] (back).
    for (int y = 3; y <= 12; ++y) {
      for (int x = 3; x <= 6; ++x)
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(image.rgb(x, y)[c], kLe[c], 1e-6f * kLe[c]) << x << "," << y;
      for (int x = 9; x <= 12; ++x)
        for (int c = 0; c < 3; ++c) ASSERT_EQ(image.rgb(x, y)[c], 0.0f) << "back of a one-sided emitter at " << x << "," << y;
    }
  }
}

TEST(HostileMeshes, IsolatedVerticesDoNotChangeTheSurface) {
  const fs::path dir = scratch_dir();
  const fs::path obj = write_obj(dir, "isolated.obj", lamp_header() + "v 100 100 100\n" + "v -5 7 9\n" +
                                                          "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 3 4 5\nf 3 5 6\n");
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 2);
  // The framing camera and the clusters' boxes use the surface's bounds, not stray points.
  EXPECT_EQ(info["bounds"]["upper"], nlohmann::json::array({1.0, 1.0, 0.0}));
  EXPECT_EQ(info["bounds"]["lower"], nlohmann::json::array({0.0, 0.0, 0.0}));
  expect_lamp_everywhere(obj, 2);
}

TEST(HostileMeshes, ObjWithNoFacesIsAnError) {
  const fs::path obj = write_obj(scratch_dir(), "nofaces.obj", lamp_header() + "v 0 0 0\nv 1 0 0\nv 1 1 0\n");
  expect_error_everywhere(obj, {"nofaces.obj", "no faces"});
}

TEST(HostileMeshes, EmptyFileIsAnError) {
  const fs::path obj = write_obj(scratch_dir(), "empty.obj", "");
  expect_error_everywhere(obj, {"empty.obj", "no faces"});
}

TEST(HostileMeshes, TenMegabyteCommentLineIsReadPast) {
  const fs::path dir = scratch_dir();
  const fs::path obj = write_obj(dir, "longcomment.obj", "# " + std::string(10 << 20, 'x') + "\n" + lamp_header() + unit_quad());
  nlohmann::json info = info_json(obj);
  EXPECT_EQ(info["triangles"], 2);
  expect_lamp_everywhere(obj, 2);
}

TEST(HostileMeshes, TenMegabyteNumberIsAnErrorWithItsLine) {
  // A 10 MB run of digits overflows any float: an error on line 3, with the token cut short.
  const fs::path obj = write_obj(scratch_dir(), "longnumber.obj", lamp_header() + "v 1" + std::string(10 << 20, '7') + " 0 0\n" + unit_quad());
  expect_error_everywhere(obj, {"longnumber.obj:3"});
}

TEST(HostileMeshes, TenMegabyteFaceLineIsAnErrorWithItsLine) {
  // A face of 2.5 million corners naming a vertex that does not exist at the very end.
  std::string face = "f";
  for (int k = 0; k < (10 << 20) / 8; ++k) face += " 1 2 3 4";
  face += " 99\n";
  const fs::path obj = write_obj(scratch_dir(), "longface.obj", lamp_header() + "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n" + face);
  expect_error_everywhere(obj, {"longface.obj:7", "99"});
}

std::string garbage(size_t bytes, uint32_t seed) {
  std::mt19937 rng(seed);
  std::string s(bytes, '\0');
  for (char& c : s) c = char(rng() & 0xff);
  return s;
}

TEST(HostileMeshes, BinaryGarbageObjIsAnErrorWithItsLine) {
  const fs::path obj = write_obj(scratch_dir(), "garbage.obj", garbage(1 << 16, 1));
  expect_error_everywhere(obj, {"garbage.obj:"});
}

TEST(HostileMeshes, BinaryGarbageJsonIsAnErrorWithItsLine) {
  const fs::path dir = scratch_dir();
  write_file(dir / "garbage.json", garbage(1 << 16, 2));
  expect_error_everywhere(dir / "garbage.json", {"garbage.json:", "JSON"});
}

// Found by fuzz_json_scene (scripts/fuzz.sh): a number beyond double made nlohmann throw
// out_of_range, which escaped the loader's parse_error handler (the CLI would print it without a
// line; the fuzzer saw an uncaught exception).
TEST(HostileMeshes, JsonNumberBeyondDoubleIsAnErrorWithItsLine) {
  const fs::path dir = scratch_dir();
  write_file(dir / "overflow.json", "{\"camera\": {\n  \"eye\": [0, 666.66E66666666666666666666, 1],\n  \"look_at\": [0, 0, 0]}}\n");
  expect_error_everywhere(dir / "overflow.json", {"overflow.json:2", "JSON number out of range", "666.66E6666"});
}

TEST(HostileMeshes, BinaryGarbageMgfIsAnErrorWithItsLine) {
  const fs::path dir = scratch_dir();
  write_file(dir / "garbage.mgf", garbage(1 << 16, 3));
  expect_error_everywhere(dir / "garbage.mgf", {"garbage.mgf:"});
}

TEST(HostileMeshes, BinaryGarbageMtlIsAnErrorNamingTheMtl) {
  const fs::path dir = scratch_dir();
  const fs::path obj = write_obj(dir, "badmtl.obj", "mtllib junk.mtl\nusemtl lamp\n" + unit_quad());
  write_file(dir / "junk.mtl", garbage(1 << 12, 4));
  expect_error_everywhere(obj, {"junk.mtl:"});
}

TEST(HostileMeshes, Utf8AndSpacesInPathsWork) {
  const fs::path dir = scratch_dir() / "Szene mit Leerzeichen – ñ 日本";
  fs::create_directories(dir);
  write_file(dir / "lampe ü.mtl", kLampMtl);
  write_file(dir / "objet à voir.obj", "mtllib lampe ü.mtl\nusemtl lamp\n" + unit_quad());
  write_file(dir / "scène 1.json", R"({"objects": [{"mesh": "objet à voir.obj", "name": "ñandú"}]})");
  for (const char* name : {"objet à voir.obj", "scène 1.json"}) {
    nlohmann::json info = info_json(dir / name);
    EXPECT_EQ(info["triangles"], 2) << name;
    EXPECT_EQ(info["emitter_triangles"], 2) << name << ": the MTL with a space and ü in its name was read";
    expect_lamp_everywhere(dir / name, 2);
    EXPECT_TRUE(fs::exists(dir / "out-pathtrace.exr"));
  }
  // An error names the UTF-8 path as given.
  write_file(dir / "kaputt ß.obj", "v 0 0 0\nf 1 2 3\n");
  expect_error(run_facerad("info " + quote(dir / "kaputt ß.obj")), "info", {"kaputt ß.obj:2"});
}

}  // namespace
}  // namespace facerad
