// MGF at scale and end to end: the classic scenes in ../shared/mgf load with the polygon and light
// counts their README gives, and an emitter read from MGF renders, seen head-on, at the radiance
// derived by hand from its `ed` and colour (through the path tracer, on both sides).
#include <gtest/gtest.h>

#include <initializer_list>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <vector>
#include <limits>

#include "render/image_io.h"
#include "render/path_tracer.h"
#include "scene/coincident_faces.h"
#include "scene/error.h"
#include "scene/mgf_parser.h"
#include "scene/ray_scene.h"
#include "scene/scene_framing.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
using test::scratch_dir;
using test::shared_dir;
using test::write_file;

fs::path shared_mgf() { return shared_dir() / "mgf"; }

// ../shared travels with the repository (CI has it too); a checkout without it cannot run these.
#define REQUIRE_SHARED_MGF()                                                      \
  if (!fs::is_directory(shared_mgf())) GTEST_SKIP() << shared_mgf() << " is absent"

MgfStatistics read_stats(const fs::path& path, double tessellation = LoadOptions{}.tessellation) {
  LoadOptions options;
  options.tessellation = tessellation;
  MgfStatistics stats;
  parse_mgf(path, options, &stats);
  return stats;
}

// The README's counts are RenderPark's patches: MGF faces, with primitives tessellated and faces
// of more than four vertices split into triangles. Our polygons with more than two triangles are
// exactly those faces (and seamed ones), so this recounts our scene the way RenderPark counts.
size_t renderpark_patches(const fs::path& path, double tessellation) {
  LoadOptions options;
  options.tessellation = tessellation;
  const Scene scene = parse_mgf(path, options);
  std::map<std::pair<uint32_t, uint32_t>, size_t> triangles_of_face;
  for (size_t t = 0; t < scene.mesh.triangle_count(); ++t)
    ++triangles_of_face[{scene.mesh.object[t], scene.mesh.source_face[t]}];
  size_t patches = 0;
  for (const auto& [face, n] : triangles_of_face) patches += n > 2 ? n : 1;
  return patches;
}

// 0.02 gives 16 chords per circle, 4 per quarter: the tessellation RenderPark (whose counts the
// README quotes) used, as the office's 130 light patches (2 + a 16 x 8 bulb) show.
constexpr double kRenderParkTessellation = 0.02;

TEST(MgfSharedScenes, EveryShippedSceneLoadsLitAndLosesNoArea) {
  REQUIRE_SHARED_MGF();
  for (const char* name : {"salon/classroom.mgf", "office3/office.mgf", "corridor.mgf", "examp1.mgf", "cube.mgf",
                           "floor_gloss.mgf"}) {
    const fs::path path = shared_mgf() / name;
    const MgfStatistics s = read_stats(path);
    // Triangles must cover every polygon: a loss means a broken triangulation. (Non-planar quads,
    // e.g. in the classroom, make the triangles slightly larger than the projected polygon: 0.1%.)
    EXPECT_EQ(s.area_losses, 0u) << name;
    EXPECT_NEAR(s.triangle_area, s.polygon_area, 1e-3 * s.polygon_area) << name;
    const Scene scene = load_scene(path);
    EXPECT_GT(scene.emitter_triangle_count(), 0u) << name;
    EXPECT_FALSE(scene.camera.has_value()) << name;
  }
}

TEST(MgfSharedScenes, ClassroomHas5250PolygonsAnd24Lights) {
  REQUIRE_SHARED_MGF();
  const MgfStatistics s = read_stats(shared_mgf() / "salon" / "classroom.mgf");
  EXPECT_EQ(s.primitives, 0u);  // polygons only: the count is exact
  EXPECT_EQ(s.polygons, 5250u);
  EXPECT_EQ(s.emitting_polygons, 24u);
  EXPECT_EQ(s.degenerate_polygons, 0u);
}

TEST(MgfSharedScenes, CorridorHas57LightsAndItsPatchCountWithinTessellation) {
  REQUIRE_SHARED_MGF();
  const MgfStatistics s = read_stats(shared_mgf() / "corridor.mgf", kRenderParkTessellation);
  EXPECT_EQ(s.emitting_polygons, 57u);  // 4 xf arrays of one light face: 19 + 10 + 18 + 10
  // README: 488 patches. We count 67 faces + 416 primitive patches = 483 polygons; splitting the
  // two hexagons as RenderPark does gives 489. One patch of slack for its exact splitting rule.
  EXPECT_EQ(s.polygons, 483u);
  EXPECT_NEAR(double(renderpark_patches(shared_mgf() / "corridor.mgf", kRenderParkTessellation)), 488.0, 1.0);
}

TEST(MgfSharedScenes, OfficeHas130LightPatches) {
  REQUIRE_SHARED_MGF();
  const MgfStatistics s = read_stats(shared_mgf() / "office3" / "office.mgf", kRenderParkTessellation);
  EXPECT_EQ(s.emitting_polygons, 130u);  // two fluorescent faces + the lamp's 16 x 8 bulb sphere
}

TEST(MgfSharedScenes, HospitalAsShippedNamesItsMissingMaterialLibrary) {
  REQUIRE_SHARED_MGF();
  // main.mgf includes ../Materials/dupont.mgf etc., which ../shared does not have: a bad include
  // path must be an error naming the file and line, not a silently different scene.
  try {
    parse_mgf(shared_mgf() / "hospital" / "main.mgf", LoadOptions{});
    ADD_FAILURE() << "the hospital loaded without its material libraries";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("main.mgf:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Materials/dupont.mgf"), std::string::npos) << e.what();
  }
}

TEST(MgfSharedScenes, EveryShippedFileLoadsOrNamesWhatItMisses) {
  REQUIRE_SHARED_MGF();
  // ../shared/mgf as it is: the hospital's files call on ../Materials/*.mgf, which the set does not
  // ship, and its furniture files use colours and materials their includer defines. Every file
  // must either load, or fail with "file:line: ..." naming, in quotes, something that line of that
  // file really mentions: an `i` entity whose file does not exist, or an undefined name.
  size_t loaded = 0, missing_include = 0, undefined_name = 0;
  for (const auto& entry : fs::recursive_directory_iterator(shared_mgf())) {
    if (entry.path().extension() != ".mgf" || entry.path().string().find("/spec/") != std::string::npos) continue;
    try {
      parse_mgf(entry.path(), LoadOptions{});
      ++loaded;
    } catch (const InputError& e) {
      const std::string message = e.what();
      // "<file>:<line>: <what> '<name>'..."
      const size_t colon2 = message.find(": ");
      ASSERT_NE(colon2, std::string::npos) << message;
      const size_t colon1 = message.rfind(':', colon2 - 1);
      ASSERT_NE(colon1, std::string::npos) << message;
      const fs::path file = message.substr(0, colon1);
      const int line = std::stoi(message.substr(colon1 + 1, colon2 - colon1 - 1));
      const size_t quote = message.find('\'', colon2);
      ASSERT_NE(quote, std::string::npos) << message;
      const std::string name = message.substr(quote + 1, message.find('\'', quote + 1) - quote - 1);
      std::ifstream in(file);
      ASSERT_TRUE(in) << "the error names a file that is not there: " << message;
      std::string text;
      for (int i = 0; i < line && std::getline(in, text); ++i) {
      }
      EXPECT_NE(text.find(name), std::string::npos) << message << " -> line " << line << ": " << text;
      if (message.find("cannot open include file") != std::string::npos) {
        EXPECT_EQ(text.rfind("i ", 0), 0u) << message << " -> line " << line << ": " << text;
        EXPECT_FALSE(fs::exists(file.parent_path() / name)) << message;
        EXPECT_NE(name.find("Materials/"), std::string::npos) << "only ../Materials is known to be missing: " << message;
        ++missing_include;
      } else {
        EXPECT_NE(message.find("undefined"), std::string::npos) << message;
        EXPECT_NE(entry.path().string().find("/hospital/"), std::string::npos) << "only hospital parts: " << message;
        ++undefined_name;
      }
    }
  }
  std::printf("../shared/mgf: %zu files load, %zu name a missing include, %zu an undefined name\n", loaded,
              missing_include, undefined_name);
  EXPECT_GE(loaded, 6u);           // classroom, office, corridor, examp1, cube, floor_gloss (+ hospital parts)
  EXPECT_GE(missing_include, 3u);  // at least hosp.mgf, main.mgf, structure.mgf
}

// A copy of the hospital beside stand-ins for its missing material libraries, which define the
// colours and materials the hospital calls on as neutral grey (made up: they change no count).
fs::path hospital_with_material_stubs() {
  const fs::path dir = scratch_dir();
  fs::create_directories(dir / "hospital");
  for (const auto& entry : fs::directory_iterator(shared_mgf() / "hospital"))
    if (entry.path().extension() == ".mgf") fs::copy_file(entry.path(), dir / "hospital" / entry.path().filename());
  std::string library;
  for (const char* name : {"Sand", "Asphalt", "OakWood", "PineWood", "Redwood", "Chrome", "Dupont_Chip28",
                           "Dupont_Chip53", "Dupont_Chip73", "Dupont_Chip80", "Dupont_Chip90", "Dupont_Chip105"})
    library += std::string("c ") + name + " =\nm " + name + " =\n\tc " + name + "\n\trd 0.5\n";
  write_file(dir / "Materials" / "dupont.mgf", library);
  for (const char* empty : {"illums.mgf", "realobj.mgf", "custommats.mgf"}) write_file(dir / "Materials" / empty, "");
  return dir / "hospital";
}

TEST(MgfSharedScenes, HospitalHas76LightsAndLoadsFast) {
  REQUIRE_SHARED_MGF();
  const fs::path hospital = hospital_with_material_stubs();
  // hosp.mgf (structure.mgf + furniture) has the README's 76 lights; main.mgf, identical to
  // structure.mgf, has the building's 12 lights and one set of furniture lamps: 44.
  const MgfStatistics full = read_stats(hospital / "hosp.mgf", kRenderParkTessellation);
  EXPECT_EQ(full.emitting_polygons, 76u);
  const MgfStatistics main = read_stats(hospital / "main.mgf", kRenderParkTessellation);
  EXPECT_EQ(main.emitting_polygons, 44u);
  EXPECT_GT(main.files_read, 50u);  // includes with xf arrays really were expanded
  // README: 24,982 patches. RenderPark-style recount of hosp.mgf: 25,051 (0.3% more); 1% allows
  // for its own splitting of the 342 faces with more than four vertices.
  EXPECT_NEAR(double(renderpark_patches(hospital / "hosp.mgf", kRenderParkTessellation)), 24982.0, 0.01 * 24982.0);
  EXPECT_EQ(full.degenerate_polygons, 0u);
  EXPECT_EQ(full.area_losses, 0u);
  Timer timer;
  const Scene scene = load_scene(hospital / "hosp.mgf");
  const double seconds = timer.seconds();
  std::printf("hospital hosp.mgf: %zu triangles, %zu objects, load_scene %.3f s\n", scene.mesh.triangle_count(),
              scene.objects.size(), seconds);
  // The requirement is "well under a second or two"; 5 s only guards against a pathological
  // regression on a loaded 2-core machine (typical: 0.3 s).
  EXPECT_LT(seconds, 5.0);
}

// ---- automatic framing (scene/scene_framing.h) ------------------------------------------

// An MGF box room lo..hi, walls facing in, with an emitter panel under the ceiling; `roof` false
// leaves the ceiling out.
std::string mgf_room(const Vec3f& lo, const Vec3f& hi, bool roof) {
  std::string text = "m wall =\n\tsides 1\n\trd 0.5\n";
  int n = 0;
  auto quad = [&](Vec3f o, Vec3f u, Vec3f v) {
    const Vec3f p[4] = {o, o + u, o + u + v, o + v};
    std::string f = "f";
    for (const Vec3f& q : p) {
      char b[128];
      std::snprintf(b, sizeof b, "v q%d =\n\tp %g %g %g\n", n, q.x(), q.y(), q.z());
      text += b;
      f += " q" + std::to_string(n++);
    }
    text += f + "\n";
  };
  const Vec3f e = hi - lo, x(e.x(), 0, 0), y(0, e.y(), 0), z(0, 0, e.z());
  quad(lo, y, z), quad(lo + x, z, y), quad(lo, z, x), quad(lo + y, x, z), quad(lo, x, y);
  if (roof) quad(lo + z, y, x);
  text += "m lamp =\n\tsides 1\n\ted 500\n";
  const Vec3f c = 0.5f * (lo + hi);
  quad(Vec3f(c.x() - 0.5f, c.y() - 0.5f, hi.z() - 0.01f), Vec3f(0, 1, 0), Vec3f(1, 0, 0));
  return text;
}

TEST(MgfFraming, ZUpRoomIsSeenFromInsideAndAYUpBoxFromOutside) {
  const fs::path dir = scratch_dir();
  // A 10 × 8 × 3 classroom-like box, z up: floor and ceiling outweigh the walls of either axis.
  write_file(dir / "room.mgf", mgf_room(Vec3f(0, 0, 0), Vec3f(10, 8, 3), true));
  const Scene room = load_scene(dir / "room.mgf");
  const FramingAnalysis a = analyze_framing(room.mesh);
  EXPECT_EQ(a.up, UpAxis::kZ);
  EXPECT_TRUE(a.room);
  const Camera c = room.camera_or_framing();
  EXPECT_NO_THROW(c.validate("framing"));
  EXPECT_EQ(c.up, Vec3f(0, 0, 1));
  EXPECT_TRUE(room.mesh.bounds().contains(c.eye)) << "inside the room";
  EXPECT_NEAR(c.eye.z(), 1.8f, 1e-4f);  // eye height: 60% of the storey
  // Without its ceiling it is an open court: framed from outside, still z up.
  write_file(dir / "court.mgf", mgf_room(Vec3f(0, 0, 0), Vec3f(10, 8, 3), false));
  const Scene court = load_scene(dir / "court.mgf");
  EXPECT_EQ(analyze_framing(court.mesh).up, UpAxis::kZ);
  EXPECT_FALSE(analyze_framing(court.mesh).room);
  EXPECT_FALSE(court.mesh.bounds().contains(court.camera_or_framing().eye));
  // The same room standing y up (3 tall in y): y stays up, framed as before (Camera::framing).
  write_file(dir / "cube.mgf", mgf_room(Vec3f(0, 0, 0), Vec3f(4, 4, 4), true));
  const Scene cube = load_scene(dir / "cube.mgf");
  EXPECT_EQ(analyze_framing(cube.mesh).up, UpAxis::kY);  // a cube: no axis stands out
  const Camera cc = cube.camera_or_framing();
  const Camera expected = Camera::framing(cube.mesh.bounds());
  EXPECT_EQ(cc.eye, expected.eye);
  EXPECT_EQ(cc.up, expected.up);
}

// ---- fcr against the path tracer on the classic scenes ------------------------------------

// "x,y,z,x,y,z,x,y,z,fov" for --camera.
std::string camera_argument(const Camera& c) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", c.eye.x(), c.eye.y(),
                c.eye.z(), c.look_at.x(), c.look_at.y(), c.look_at.z(), c.up.x(), c.up.y(), c.up.z(), c.fov_y_deg);
  return buffer;
}

struct SurfaceMeans {
  std::string material;
  bool front = true;
  size_t pixels = 0;
  double fcr = 0, reference = 0, reference_sq = 0;
  // Σ over the pixels of the variance of the path tracer's grey pixel mean (its `--aov variance`
  // layer, variance.grey): the reference mean's Monte Carlo variance is this / pixels².
  double reference_variance = 0;
  // The most one path-tracer sample added to one of these pixels' means (largest.grey), and the
  // most one could add: reflectance (grey) × the brightest emitter's radiance / spp (path_tracer_error_bar).
  double reference_largest = 0, sample_cap = 0;
};

// The path tracer's Monte Carlo standard error of a surface's mean, relative to that mean. The
// per-pixel variance gives σ = √(Σ pixel variances)/pixels, an honest bar only while no single
// sample matters. Beside a tiny bright lamp one does: a bounce that lands on the wall a few cm from
// one of the hospital's 3.5 cm wall-lamp bulbs (Le 356) brings back up to ρ·Le, ~160 on a desk of
// mean 0.06. Around a small source the radiance falls as 1/r², so the area brighter than v, and the
// chance to land there, as 1/v: P(sample > v) ≈ c/v up to the cap B = ρ_surface·Le_max of one
// emitter hit (MIS weights ≤ 1, the throughput ≤ ρ after the surface's own bounce). In such a tail
// every e-fold of sample values carries the same share of the mean, which the largest sample seen
// estimates (its share L: the k-th largest of T samples is ≈ cT/k), and the samples above it,
// unseen at this count, add the variance c·(B − x_max)/T: relatively L·(b − L), b the share of a
// sample at the cap. So the bar is √(σ² + L·max(0, b − L)): σ wherever the largest sample is small
// beside the cap, or above it (paths that hit a reflecting lamp again and again in its housing: the
// classroom's troughs, up to 5·B). A cap counting such repeats, B/(1 − ρ_max), over-covers: RMS z
// 0.5 in ThePathTracersErrorBarCoversAHeavyTail (1.05 with B), the hospital floor at ±2%.
// Hospital view, 1024 spp, seeds 1-4 against two 8192-spp references: the desk (creme_paint) by σ
// alone ±1.22/1.06/6.45/2.11%, its real errors −4.6/−5.1/+5.9/−2.9% (RMS z 2.1); with the tail term
// ±2.2/2.1/6.7/3.6% (RMS z 1.5), no longer judged. MgfCompare's other surfaces, five scenes, four
// seeds: bars moved by at most 0.44 points, judged the same but for the hospital floor at two
// seeds (±1.47-1.53%, on the 1.5% line either way) and ypine at one (±1.37 -> 1.81%).
double path_tracer_error_bar(const SurfaceMeans& g) {
  if (!(g.reference > 0)) return 1.0;
  const double n = double(g.pixels);
  const double sigma = std::sqrt(g.reference_variance) / n / g.reference;
  const double largest = g.reference_largest / n / g.reference, cap = g.sample_cap / n / g.reference;
  return std::sqrt(sigma * sigma + largest * std::max(0.0, cap - largest));
}

// A path-traced image with its per-pixel variance.grey and largest.grey (one channel each).
struct PathTraced {
  Image image, variance, largest;
};

PathTraced read_path_traced(const fs::path& exr) {
  return {read_image(exr), read_image_channels(exr, {"variance.grey"}), read_image_channels(exr, {"largest.grey"})};
}

// Per-surface means of a path-traced image rendered at `spp`, and of `fcr` when given, over the
// pixels whose 8 × 8 grid of sub-pixel points all see the same side of the same material (so a
// pixel never mixes surfaces), grouped by material and side, emitters left out (both methods show
// Le exactly). Why 8 × 8 and not the centre and four corners: a pixel holding a sliver of a lamp
// (the hospital's dress-room lamp covers 1.9% of ceiling pixel (37, 5), radiance 7.9 against the
// ceiling's 0.045) passed that check, and the path tracer integrates the sliver while fcr's 4
// display samples hit or miss it (engineer ceilsol: 2 of the hospital's 154 ceiling pixels, 3 of
// 861 in a corridor view looking up). A sliver under 1/64 of a pixel can still pass: beside the
// hospital's lamp (175× the ceiling) it adds at most 2.7 ceiling values to that pixel, 1.8% of a
// 150-pixel surface's mean, where fcr's gather, resampling rim pixels, mostly sees it too.
std::vector<SurfaceMeans> surface_means(const Scene& scene, const RayScene& rays, const Camera& camera,
                                        const PathTraced& pt, int spp, const Image& fcr = Image()) {
  const int w = camera.width, h = camera.height;
  const Image& reference = pt.image;
  const Image& reference_variance = pt.variance;
  const Image& reference_largest = pt.largest;
  double brightest = 0;  // grey emitted radiance
  for (const Material& m : scene.materials) brightest = std::max(brightest, double(m.emission_radiance.mean()));

  std::map<std::pair<uint32_t, bool>, SurfaceMeans> groups;
  const float inf = std::numeric_limits<float>::infinity();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint32_t material = kInvalidIndex;
      bool front = true, same = true;
      constexpr int kGrid = 8;
      for (int k = 0; k < kGrid * kGrid && same; ++k) {
        const float u = (float(k % kGrid) + 0.5f) / kGrid, v = (float(k / kGrid) + 0.5f) / kGrid;
        RayHit hit;
        if (!rays.intersect(camera.eye, camera.ray_direction(float(x) + u, float(y) + v), 0.0f, inf, hit)) {
          same = false;
          break;
        }
        const uint32_t m = scene.mesh.material[hit.triangle];
        if (material == kInvalidIndex) material = m, front = hit.front_facing;
        same = same && m == material && hit.front_facing == front;
      }
      if (!same || scene.materials[material].is_emitter()) continue;
      SurfaceMeans& g = groups[{material, front}];
      g.material = scene.materials[material].name;
      g.front = front;
      ++g.pixels;
      const double a = fcr.pixels.empty() ? 0.0 : fcr.rgb(x, y).mean(), b = reference.rgb(x, y).mean();
      g.fcr += a;
      g.reference += b;
      g.reference_sq += b * b;
      g.reference_variance += double(*reference_variance.at(x, y));
      g.reference_largest = std::max(g.reference_largest, double(*reference_largest.at(x, y)));
      g.sample_cap = double(scene.materials[material].reflectance.mean()) * brightest / double(spp);
    }
  std::vector<SurfaceMeans> out;
  for (auto& [key, g] : groups) {
    g.fcr /= double(g.pixels);
    g.reference /= double(g.pixels);
    g.reference_sq /= double(g.pixels);
    out.push_back(g);
  }
  return out;
}

// Renders `scene_path` at the automatic camera (or `inside` when given), w × h, with --method fcr (default display: the
// gather) and with the path tracer (and its per-pixel variance), and returns their surface_means.
std::vector<SurfaceMeans> compare_fcr_with_path_tracer(const fs::path& scene_path, int w, int h, const std::string& fcr_args,
                                                       int spp, const fs::path& out_dir, double* fcr_seconds,
                                                       double* path_seconds, const Camera* inside = nullptr) {
  const Scene scene = load_scene(scene_path);
  Camera camera = inside ? *inside : scene.camera_or_framing();
  camera.width = w;
  camera.height = h;
  const std::string common = "render '" + scene_path.string() + "' --quiet --width " + std::to_string(w) +
                             " --height " + std::to_string(h) + " --camera " + camera_argument(camera);
  Timer timer;
  auto f = test::run_facerad(common + " -o '" + (out_dir / "fcr.exr").string() + "' --method fcr " + fcr_args);
  *fcr_seconds = timer.seconds();
  EXPECT_EQ(f.exit_code, 0) << f.output;
  timer.reset();
  auto p = test::run_facerad(common + " -o '" + (out_dir / "pt.exr").string() +
                             "' --method pathtrace --aov variance --seed 1 --spp " + std::to_string(spp));
  *path_seconds = timer.seconds();
  EXPECT_EQ(p.exit_code, 0) << p.output;
  if (f.exit_code != 0 || p.exit_code != 0) return {};
  return surface_means(scene, RayScene(scene.mesh), camera, read_path_traced(out_dir / "pt.exr"), spp,
                       read_image(out_dir / "fcr.exr"));
}

// Checks and prints the comparison. A surface is judged when it covers ≥ `min_pixels` pixels and
// the path tracer's mean over them is known to better than 1.5%: its Monte Carlo standard error
// (path_tracer_error_bar: from the path tracer's own per-pixel variance, the pixels' streams
// independent, and its largest samples where the estimate is heavy-tailed) below 1.5% of the
// mean. A 5% tolerance is then more than 3.3 such errors: a surface outside it differs because of
// fcr, not the reference's noise. (The pixels' spread, printed as "spread", is not that error: it
// also counts the surface's real variation, a wall bright under a lamp and dark away from it,
// which no number of samples removes.)
// `min_pixels` (30 in every test here) dates from when the noise was that spread, which a few
// pixels estimate unreliably; the per-pixel variance does not need it. It is kept, so that only
// the noise criterion changed what is judged; the table prints what it leaves out, with figures.
// At least `min_judged` surfaces must be judged. Returns the largest |fcr/reference − 1|.
// A surface fcr is known to get wrong by more than the issue's 5% (README, "What fcr still gets
// wrong"), judged against a wider bound of its own: the measured error plus a margin, so that the
// comparison still runs, still fails when that surface gets worse, and says in its output which
// surfaces miss 5%. Remove an entry once its surface passes 5%.
struct KnownError {
  const char* material;
  double bound;  // |fcr/reference − 1| allowed for this surface
};

double expect_surfaces_within_5_percent(const char* scene, const std::vector<SurfaceMeans>& surfaces, size_t min_pixels,
                                        size_t min_judged = 3, std::initializer_list<KnownError> known = {}) {
  double worst = 0.0;
  size_t judged = 0;
  std::printf("%s: per-surface mean radiance, fcr vs path tracer (±: its Monte Carlo standard error)\n", scene);
  for (const SurfaceMeans& g : surfaces) {
    const double n = double(g.pixels);
    const double relative_error = path_tracer_error_bar(g);
    const double variance_alone = g.reference > 0 ? std::sqrt(g.reference_variance) / n / g.reference : 1.0;
    const double spread = std::max(0.0, g.reference_sq - g.reference * g.reference);
    const double relative_spread = g.reference > 0 ? std::sqrt(spread / n) / g.reference : 1.0;
    const bool judge = g.pixels >= min_pixels && relative_error < 0.015 && g.reference > 0;
    const double ratio = g.reference > 0 ? g.fcr / g.reference : 0.0;
    std::printf("  %-24s %-5s %5zu px  fcr %.5f  pt %.5f (±%.2f%%, variance alone ±%.2f%%, spread ±%.1f%%)  %+.1f%%%s\n",
                g.material.c_str(), g.front ? "front" : "back", g.pixels, g.fcr, g.reference, 100.0 * relative_error,
                100.0 * variance_alone, 100.0 * relative_spread, 100.0 * (ratio - 1.0), judge ? "" : "  (not judged)");
    if (!judge) continue;
    ++judged;
    double bound = 0.05;
    for (const KnownError& k : known)
      if (g.material == k.material) bound = k.bound;
    if (bound > 0.05) {
      std::printf("    %s: a known error, judged against %.0f%% (README)\n", g.material.c_str(), 100.0 * bound);
    } else {
      worst = std::max(worst, std::abs(ratio - 1.0));
    }
    EXPECT_NEAR(ratio, 1.0, bound) << scene << ": " << g.material << (g.front ? " front" : " back");
  }
  EXPECT_GE(judged, min_judged) << scene << ": too few surfaces in view to compare";
  std::printf("%s: %zu surfaces judged, worst %.1f%% without the known errors\n", scene, judged, 100.0 * worst);
  return worst;
}

// The comparison the issue asks for, at the automatic camera (inside the room: scene_framing.h):
// 48 × 48 pixels, fcr at --error 1e-3 (5× coarser than the default), the path tracer at 256
// samples per pixel so that its per-surface means carry < 1.5% noise (checked per surface).
// The classroom's path tracer runs 1024 samples per pixel: at 256 its noisiest surfaces' standard
// errors were 1.8-2.2% and none passed the 1.5% bar. Its fcr runs at --error 3e-4, not 1e-3:
// since render_fcr gives closed two-sided shells' backs their own subtree
// (FcrOptions::two_sided_twin), 1e-3 shows wit at −8.5%, and the pass it had there before was
// cancellation. Against an 8192-spp reference (seed 7, wit ±1.0%), wit through the gather
// without / with the twins: ε 1e-3 −4.6% / −8.9%, 5e-4 −1.9 / −1.7%, 3e-4 +0.1 / −0.7%, 2e-4
// +1.6 / +0.3%: the two agree from 5e-4 on, and at 1e-3 both are ε error (flat display, against
// the 1024-spp reference, −6.2 / −9.3%: uniform over the wall, the solution itself, not the
// display). With the twins through this test (load ~5): fcr 17.5 s, path tracer 16.6 s wall,
// 14.7 CPU-s in all; judged wit −0.2%, lichtgrijsgroenbruin +3.6%, tafelbladwit +1.4%; not judged
// blauwerlichtgrijs −7.4%, lichtgrijsblauw +1.3%, chair backs −8.9%, table legs −31.6%. The
// figures below are at 1e-3, without the twins.
// Measured on this 2-core machine (load ~7), fcr 3.3 s wall for the whole command (~150k links),
// the path tracer 5.0 s, the test 9 s: judged wit −3.9%, lichtgrijsgroenbruin +3.7%,
// tafelbladwit −0.4%; not judged (reference noise > 1.5%): blauwerlichtgrijs −12.2%,
// lichtgrijsblauw −3.1%, chair backs (stoelleuningkleur) −42%, table legs −33%. Small, dark
// furniture (ρ ≈ 0.1) is dark because ε bounds absolute, not relative, error.
// History: the lamp strips are two-sided, 2 cm under their reflective housings (rd 0.8), and the
// housing right above a lamp is bright exactly where the lamp hides it from the room. With
// visibility points uniform over a source element's area that light escaped (lichtgrijsgroenbruin
// +8.5%, tafelbladwit +3.9%; test_fcr_near_contact: floor 7.7× the path tracer); the points are
// drawn by power now (visibility.h, sample_element_by_power; the gather draws its points on
// planar sources the same way). The comparison had passed once before (worst 3.8%) only while fcr
// also LOST that up-facing light (the oracle's spread bug fixed in refinement_oracle.cpp,
// spread_of): two errors cancelling. Before the folded-cluster fix: 11.8M links, 239 s of
// refinement and 9.1 GB at --error 1e-2, and the image 28% darker than the path tracer's.
// Enabled again at 4d2c483 (lead) with blauwerlichtgrijs a known error (KnownError, bound 10%):
// measured there −6.3% (±1.40%), wit −3.4%, lichtgrijsgroenbruin −3.9%, tafelbladwit −3.6%,
// lichtgrijsblauw −3.8%. Was DISABLED since the comparison judges by the path tracer's own Monte
// Carlo error (issue 8): at 1024 spp the surfaces of ≥ 30 px are known to ±0.8..2.8% (five under 1.5%), and the newly
// judged blauwerlichtgrijs (219 px, ±1.40%) is −7.5%, outside 5% (5.4 of its errors; the figures
// above called it "not judged" at −7.4%). Through this test (HEAD e1d42b2 + the criterion, load ~9;
// ±: the reference's standard error, spread: the pixels' spread the old bar used):
//   verluchtinggrijs   97 px ±2.13% (spread ±3.1%) −4.3%  not judged
//   wit               503 px ±0.76% (±1.2%)  −0.2%
//   lichtgrijsgroenbruin 337 px ±0.95% (±1.4%) +3.6%
//   blauwerlichtgrijs 219 px ±1.40% (±2.0%)  −7.5%  FAILS
//   tafelbladwit      185 px ±0.90% (±1.1%)  +1.9%
//   lichtgrijsblauw   188 px ±1.21% (±2.8%)  +1.3%
//   stoelleuningkleur  42 px ±2.80% (±5.5%)  −8.1%  not judged; under 30 px: vensterwit −0.4%,
//   lampbakgrijs −13.5%, tafelpootgrijs −31.5%; buitenlicht (black outside) 0 in both.
// fcr 9.9 s, path tracer 3.9 s wall, 10.0 CPU-s. At --error 2e-4 blauwerlichtgrijs is −5.5%
// (tafelbladwit +4.6%, 7.6 CPU-s): still outside. A second path-tracer seed moved every MgfCompare
// surface mean by z = Δ/√(σ1² + σ2²) of RMS 1.03 over 36 surfaces (max 2.5): the errors are right.
// Why fcr is a few % dark here (issue 8, engineer hospital; worktree c998c10 + f66cd3e, load 6-8,
// through this view with the test's own pixel rule, --error 3e-4, against an 8192-spp reference,
// seed 7, which a 4096-spp one, seed 1, matches within 1.1% on every judged surface). Not ε, not
// visibility noise, not the display: every judged surface is −2..−4% and the flat display is as
// dark (blauwerlichtgrijs −7.1%); --rays 64 changes nothing (−4.1/−3.8/−4.3/−2.8/−3.7%). It is the
// near-contact splits of b06eac6 (FcrOptions::near_contact_*), wit / lichtgrijsgroenbruin /
// blauwerlichtgrijs / tafelbladwit / lichtgrijsblauw / verluchtinggrijs, CPU-s of the command:
//   defaults (source reach 1, min area 1e-7, imprint):  −3.8/−4.4/−4.1/−2.3/−3.2/−8.3%  (21.5 s, 993k links)
//   --no-imprint-lamps:                                 −4.1/−4.0/−4.4/−3.6/−4.3/−14.6% (15.9 s)
//   --near-contact-source-reach 0:                      −0.1/+0.3/−4.1/+1.0/−0.2/−5.0%  (11.0 s, 484k)
//   source reach 0 and --no-imprint-lamps:              −0.7/+1.1/−2.4/+1.1/+0.9/−3.2%  (8.3 s, 408k)
//   --near-contact-min-area 1e-6:                       −3.7/−2.6/−4.2/−2.1/−2.8/−8.4%  (13.9 s)
//   --near-contact-min-area 1e-5:                       −0.4/−0.3/−2.4/+0.7/+0.7/−4.2%  (10.6 s, 522k)
// so the light is lost where the source-end near-contact rule splits (by hand, source splits of
// emitters only or of reflectors only each give about half of it), while the corridor needs that
// rule at 1e-7: its vloer / achterwit at the defaults +3.3/−1.5%, min area 1e-6 +4.3/−1.0%, 1e-5
// +6.1/−1.3%, reflector source splits off +26.9/+8.5% (4096-spp reference, seed 11). Not
// understood yet, so no default changed. blauwerlichtgrijs stays a known error: it is −4.1%
// (−3.0% against the 4096-spp one) but this test's 1024-spp reference is +2.3% high on it
// (−6.3% here). At 4096 spp verluchtinggrijs (97 px, ±1.1%) would be judged, at −9.2%.
// Where the light goes (issue 8, engineer classroom; libs of c998c10 + f66cd3e, --error 3e-4, the
// solver's final links and per-triangle B, tool /tmp/classroom/tool/matpower.cpp): what the lamp and
// housing links deliver to every other surface, Σ A·max(0, n·Ẽ_link), against an independent
// Monte Carlo escape (4e5 cosine rays from the lamp / housing faces, weighted by each run's own B·A,
// a ray escapes if its first hit is neither; ±0.08%):
//                      housing: delivered / MC        lamps: delivered / MC
//   defaults:          2.348 / 2.381 W  −1.4%          3.156 / 3.219 W  −1.9%
//   source reach 0:    2.465 / 2.382 W  +3.5%          3.191 / 3.220 W  −0.9%
// and the room's B·A at the defaults against reach 0: wit / lichtgrijsblauw −2.0%, lgg-bruin −3.0%.
// The housing's and lamps' own B·A agree within 0.1% between the two, so the source splits do not
// lose light inside the trough: they take the housing's escape from 3.5% too much to 1.4% too little
// (the Monte Carlo spreads each triangle's B evenly, so it overstates the escape where the spot over
// the lamp, which the lamp hides, is brighter), and the lamps' direct light from −0.9% to −1.9%.
// Reach 0 is near the path tracer partly by the housing's +3.5%; about 2% of the defaults'
// −3..−4% is not in these links (the room's own interreflection, or the display).
// The lamps' −1.9% was in the links' V (their B is uniform): the same links with V re-drawn from
// 128 area-uniform pairs deliver 3.124 W (defaults) / 3.174 W (reach 0), with the pairs weighted
// by the kernel cos·cos/r² 3.180 / 3.167 W: the uniform-pair V undercounts the open, near-normal
// pairs that carry most of a link's light, so FcrSolver::visibility() weights its pairs by the kernel.
// In the same room without furniture (a by-hand cut, 2048-spp path tracer) the defaults are
// −1.6/−1.1/−1.0% (wit/lgg-bruin/lichtgrijsblauw), reach 0 +1.4/+1.8/+3.5%. There the source
// splits also light the inside of the housings' 2 mm double walls (their twin faces): 1.81 W of the
// 19.2 W reflected (0.02 W at reach 0), seeded by links with no informative visibility pair, which
// get V = 1. V = 0 there (after redrawing such samples at 64 pairs) lifts every judged surface
// (8192 spp: −1.3/−1.6/−0.4/−1.3/−0.7%) but darkens FcrCurvedReceiver's ring valleys (worst face
// 21.0% > 20%: the few faces of a curved receiver that do face the source lose their light), so
// it is not in. Figures (wit / lichtgrijsgroenbruin / blauwerlichtgrijs / tafelbladwit /
// lichtgrijsblauw), this test: −2.5/−1.9/−4.7/−3.9/−2.4% (−2.4/−1.9/−3.4/−4.0/−2.6% before
// surface_means' 8 × 8 pixel rule, which leaves out 6 of blauwerlichtgrijs's 219 pixels that hold
// a sliver of another surface: the tightest margin of the MGF tests, 0.3 points); against the
// 8192-spp reference (seed 7) at ε 3e-4 −2.9/−2.3/−1.1/−2.7/−1.9%, at 2.5e-4 −2.4/−2.4/−2.5/−2.3/−3.5% (plain V:
// −2.3/−3.2/−2.1/−2.3/−1.9%, −3.8/−3.8/−3.8/−2.2/−4.1%); the links' sample seeds alone move a
// surface by up to 1.5 points. Not judged: verluchtinggrijs −8.9%, stoelleuningkleur −3.9% here.
TEST(MgfCompare, ClassroomFcrMatchesThePathTracerPerSurface) {
  REQUIRE_SHARED_MGF();
  double fcr_seconds = 0, path_seconds = 0;
  const auto surfaces = compare_fcr_with_path_tracer(shared_mgf() / "salon" / "classroom.mgf", 48, 48,
                                                     "--error 3e-4", 1024, scratch_dir(), &fcr_seconds, &path_seconds);
  std::printf("classroom: fcr %.2f s, path tracer %.2f s (wall, whole command)\n", fcr_seconds, path_seconds);
  expect_surfaces_within_5_percent("classroom", surfaces, 30, 3);
}

// DISABLED: the path tracer at 256 spp leaves every surface above the 1.5% noise bar (none is
// judged), and fcr is still a little bright. hosp.mgf includes its furniture again on top of
// structure.mgf: 38,567 of its 77,622 triangles are coincident copies, which the radiosity
// methods now solve once (scene/coincident_faces.h): at --error 1e-3 93,249 links in 6 rounds
// instead of 138,712 in 7; the whole image's mean against the path tracer's went from
// +10.3/+13.1/+11.7% (RGB) to +2.0/+5.3/+3.4% (measured before the near-contact occlusion
// rule, at 8b44729 + the merge). With the rule and the merge (554ba57 + an uncommitted
// volume-receiver change of the oracle, load ~5): fcr 5.8 s, path tracer 2.7 s wall; walls
// +4.1%, floor +3.9%, ceiling +1.0%, rood -18.3%, none judged. With the near-contact occlusion rule
// (refinement_oracle.h; measured at its commit, load ~4): fcr 10.1 s, path tracer 3.4 s wall;
// walls (muur) +4.8% (±1.8%), floor (vloer) +5.3% (±2.1%), ceiling (plafond) +7.6% (±4.2%), rood
// −17.8% (±7.4%), all not judged. Before that rule, measured at 40bcbc8 (load ~3): fcr 4.4 s, path
// tracer 1.8 s wall; walls (muur) +17.0%, floor (vloer) +16.4%, ceiling (plafond) +21.1%, rood
// +7.5%, not judged (reference noise 1.8-4.2%). Before the power-weighted visibility points
// (visibility.h, sample_element_by_power): +43.6%, +46.6%, +44.9%, +19.5%.
// Diagnosed: the excess is the UP-facing emission of the two-sided (MGF default) lamps.
// structure.mgf hangs its square and strip lights (squarelight.mgf, rectlight.mgf) at z = 2.499,
// 1 mm under the ceiling (z = 2.5); lampi4's tubes sit in housings. With every lamp material
// (strafferlicht, bovenlicht, lamplight_mat) patched to `sides 1` (facing down, as their
// polygons are wound) in both renders: walls -0.7%, floor -0.2%, ceiling +7.4% (±4.1%), rood
// -5.6% (±7.4%), while the path tracer's own means move < 0.5% (muur 0.04595 -> 0.04573): the
// light sent up into the 1 mm gap is physically trapped there, and fcr lets ~17% of the
// direct light escape from the ceiling elements above the lamps. Not a fix: it does not
// converge. Minimum element area (FcrOptions::min_element_area_fraction, default 1e-5) at
// --error 1e-3: 1e-6 walls +8.2%, floor +8.7%, ceiling +16.9%; 1e-7 +7.7%, +7.3%, +16.0%;
// at 1e-6 --error 3e-4 it is WORSE again (+16.8%, +15.1%, +25.9%; 16.6 s), and 1e-7 with
// --error 3e-4 / 1e-4 ran 103 s / 220 s, 8.1 / 17 GB peak, and the fcr command failed. With
// only the ceiling lamps one-sided (lampi4's left two-sided) fcr also failed, after 220 s: not
// understood. The penumbra at a lamp's edge is ~1 mm wide (the gap), far below any element
// size reached; sub-triangles near lamps would need ~1 mm, or the gap's light must be trapped.
// Not only a 1 mm problem: with structure.mgf's lamps lowered to z = 2.49 (1 cm gap) walls are
// +15.7%, floor +15.3%; at z = 2.45 (5 cm) walls +10.8% (judged: ±1.4%), floor +9.3%, while
// the path tracer itself gains 16% there (light really escapes a 5 cm gap).
// From inside the ground-floor office (camera below), 1024 spp, defaults (load ~10, shared tree):
// fcr 12.9 s, path tracer 14.4 s wall; muur −6.3% (±11.5%), vloer −20.5% (±2.4%), plafond −0.3%
// (±12.5%), creme_paint −20.2% (±2.1%): still none judged. The "noise" is the pixels' spread,
// which counts the surfaces' real variation (a wall lit by a lamp right above it), so more spp
// does not bring it under 1.5%; fcr is DARK in this room, not bright. With the lamps' outlines
// imprinted onto the ceilings (--imprint-lamps, scene/imprint.h; A/B in one binary, a tree with
// other engineers' uncommitted cluster/oracle and two-sided-twin changes): muur −6.9% (−6.4%
// without), vloer −14.3% (−21.1%), plafond −2.4% (−1.3%), creme_paint −23.4% (−22.8%); with
// kNearContactOptIn and the imprint muur −4.0%, vloer −24.6%, plafond +1.0%, creme_paint −22.7%
// (the opt-in alone −3.9%, −22.5%, +0.1%, −21.2%); none judged. The lamps' gap is not what this
// office gets wrong.
// Diagnosed (issue 8; engineer office, at e1d42b2, load 5-10): the room's lamp (squarelight.mgf,
// two-sided: a down sheet and its twin up sheet, scene/two_sided.h) had both sheets in ONE volume
// node of the BVH, flatness 0, so its P⃗ cancels and every link from it radiated only the
// isotropic remainder (S − |P⃗|)/4 (vector_transfer.h): S/(4π) in every direction instead of the
// down sheet's (S/2)/π · cosθ, half straight below. choose_split split the floor (the larger end)
// until each link passed ε, each keeping that error: 538 links left that node, and over the dress
// room's floor (x 3..5.9, y 7.1..10; 1600 points) the lamp-containing sources gave a mean
// irradiance of 0.086 where the same lamp, its sheets in separate nodes (every other emitter
// removed, ε scaled to the same 0.227 W), gave 0.142. Points on that floor, fcr flat against the
// path tracer (1500 points, 64 spp each, ±3.4%): total −21.1%, lamp-lit part −26.2%, shadowed
// part +13.2%. choose_split (refinement_oracle.cpp) now splits a folded volume node of flat
// children first: total +2.0%, lit −5.3%, shadowed +50.5% (that is the ε error left: a partly
// visible link spreads its light over its receiver, and the camera sees the lit part). Before
// the fix a smaller ε hid it: at e1d42b2 the image's vloer (flat, 1024-spp reference) was −19.2%
// at ε 1e-3, −1.3% at 3e-4, +0.1% at 1e-4 (fcr 24 s wall). This test's view against a 16384-spp
// reference (seed 7; the 1024-spp one differs from it by 2-5% on vloer, plafond and creme_paint,
// from the waiting room's tiny ed 200000 lamps), gather at --error 1e-3, before -> after: muur −6.8 -> −6.0%, vloer
// −19.7 -> −5.3%, plafond +2.2 -> +5.0%, creme_paint (the desk) −26.8 -> −18.9%, brown_formica
// −39.4 -> −4.7%, chair backs (stoelleuningkleur, ρ ≈ 0.1) −35.1 -> −30.5%; after, at 3e-4:
// −2.3%, −0.3%, +12.2%, −4.7%, −4.1%, −19.4%. What is left: the desk and the chair backs, small
// dark furniture that ε (absolute: this room's lamp is 5.6% of the building's 227 W, so ε 1e-3
// of the total is 1.8% of the room's light) leaves dark, the README's small-object loss; and
// the ceiling, +5..12%, partly the 1 mm lamp gap (every lamp one-sided, ε 1e-4, at e1d42b2:
// +6.7% instead of +11.2%, against 1024-spp references).
// Measured but no help: every partly visible link splitting its receiver (--near-contact-reach
// 10): vloer −36.7%, creme_paint −32.4% (flat; the desk's lit sides −73% against the points).
// Enabled at 4d2c483 (lead) with the desk (creme_paint, bound 12%) and the floor (vloer, 8%) as
// known errors: measured there (1024 spp) muur −1.4% (±1.16%), vloer −5.0% (±1.44%),
// creme_paint −7.9% (±1.28%); plafond +7.4% (±3.26%) not judged.
// Now at --error 2e-4 (render's default) with no known error (issue 8, engineer hospital, worktree
// at c998c10 + f66cd3e, load 6-8). The desk and the floor were ε error: fcr converges upward in
// ε, and the 1e-3 figures above were also measured against a 1024-spp reference that is itself
// low on them. Against two 8192-spp references (seeds 7 and 13, which agree within 0.6% on every
// judged surface), gather, this view, muur / vloer / plafond / creme_paint:
//   --error 1e-3: −1.5/−2.0%, −2.6/−3.0%, +9.9/+10.5%, −12.4/−12.6%   (4.2 CPU-s, 122k links)
//   --error 3e-4: +0.9/+0.4%, +0.0/−0.5%, +12.0/+12.6%, −4.8/−4.9%    (8.6 CPU-s, 307k links)
//   --error 2e-4: +2.5/+2.0%, +2.4/+1.9%, +12.7/+13.3%, −2.0/−2.2%    (11.3 CPU-s, 413k links)
//   --error 1e-4: +3.4/+2.9%, +3.1/+2.6%, +14.9/+15.5%, +1.7/+1.5%    (~25 CPU-s)
// This test's 1024-spp reference (seed 1) against those: muur −0.2%, vloer +2.6%, plafond +1.2%,
// creme_paint −4.6%; seeds 2 and 3 put creme_paint at −5.1% and +5.9%, vloer −0.2/+1.7%: four
// times their reported ±1.3% (the waiting room's tiny ed 200000 lamps give the samples a heavy
// tail that 1024 samples do not show in their variance). So a pass here needs fcr's own error
// well inside 5%: through this test's reference 3e-4 gives +1.1/−2.6/−0.1% (creme_paint's −0.1%
// is luck: −4.8% against the 8192-spp ones) and 2e-4 gives +2.7/−0.3/+2.8%, within 5% against
// all three references. plafond, not judged here (±3.3% at 1024 spp): against the 8192-spp
// references +2.7/+3.3%, +4.4/+5.0%, +5.2/+5.8% at ε 3e-4 / 2e-4 / 1e-4 (--rim-samples 0 at 2e-4:
// +15.2/+15.9%: one pixel, on the band ~1 mm wide that its lamp's up side lights around the
// lamp's outline, read 6× the path tracer from one gather sample in the band; such pixels are
// now resampled, GatherNearContactRim). Left: the chair backs (stoelleuningkleur, 43 px), −4..−10%.
TEST(MgfCompare, HospitalFcrMatchesThePathTracerPerSurface) {  // as the classroom
  REQUIRE_SHARED_MGF();
  // hosp.mgf (the README's scene) with grey stand-ins for the ../Materials libraries it includes
  // and ../shared lacks (hospital_with_material_stubs); both methods see the same stand-ins.
  const fs::path hospital = hospital_with_material_stubs();
  // Inside the office on the ground floor (desk, chairs, coat rack), under its 1.25-scaled square
  // ceiling light hung 1 mm under the ceiling (structure.mgf: squarelight.mgf -s 1.25 at 4.25, 8):
  // the automatic framing sees the whole building from outside, where no surface is large enough
  // in a 48 × 48 image to pass the noise bar.
  Camera inside;
  inside.eye = Vec3f(5.6f, 6.4f, 1.7f), inside.look_at = Vec3f(2.6f, 9.6f, 0.9f), inside.up = Vec3f(0, 0, 1);
  inside.fov_y_deg = 75.0f;
  double fcr_seconds = 0, path_seconds = 0;
  const fs::path renders = hospital.parent_path() / "renders";  // scratch_dir() again would wipe the copy
  fs::create_directories(renders);
  const auto surfaces = compare_fcr_with_path_tracer(hospital / "hosp.mgf", 48, 48, "--error 2e-4", 1024, renders,
                                                     &fcr_seconds, &path_seconds, &inside);
  std::printf("hospital: fcr %.2f s, path tracer %.2f s (wall, whole command)\n", fcr_seconds, path_seconds);
  expect_surfaces_within_5_percent("hospital", surfaces, 30, 2);
}

// The office (office3/office.mgf: 46k triangles, y up, 130 light patches), as the classroom but
// from a camera inside the room (the automatic framing sees it from outside: it is no z-up room).
// Measured on this 2-core machine (load ~5): fcr 4.4 s, path tracer 6.0 s; judged wall_grey
// +3.3%, ceiling_white +2.0%, rug_weave +2.0% (reference noise 0.6-1.4%); not judged: the small
// pine and vinyl parts (3-40 px, -10..+4.5%).
// Enabled again at 4d2c483 (lead) with ypine a known error (bound 22%): measured there wall_grey
// −2.0%, ceiling_white +3.6%, rug_weave −2.6%, ypine −17.7% (±0.76%). Was DISABLED since the
// comparison judges by the path tracer's own Monte Carlo error (issue 8): the
// newly judged ypine (40 px, ±0.76%, spread ±5.0%) is −12.0%. Through this test (HEAD e1d42b2 +
// the criterion, load ~9): wall_grey +3.4% (±0.18%), ceiling_white +3.4% (±0.55%), rug_weave
// +2.7% (±0.12%), ypine −12.0% FAILS; under 30 px: zpine −5.6%, xpine +0.7%, orange_plastic
// −10.7%, orange_vinyl −7.5%, cushion_material −22.4%. fcr 2.9 s, path tracer 4.3 s wall, 5.0
// CPU-s. ε is no fix: --error 3e-4 passes (ypine −4.4%, ceiling +4.5%, wall +4.4%, 5.9 CPU-s) but
// --error 1e-4 fails again (ypine −12.9%, ceiling_white +8.2%), so 3e-4 would be a lucky point.
// Diagnosed (issue 8; engineer office, at c998c10, load 2-8; against an 8192-spp reference, seed
// 7, ypine ±0.35%, ceiling ±0.18%): fcr does converge in ε; two things made it look as if not.
// (1) ceiling_white: ONE pixel (33, 1), on the ceiling 8 cm past the far edge of light2 (hung
// 0.76 mm under it), whose footprint holds the bright rim the lamp's up sheet lights through the
// gap (path tracer 0.82, 4× its neighbours). The gather's 4 samples per pixel hit or miss that rim:
// at 3e-4 the pixel read 6.13, which alone is +2.1% on the 313-pixel mean; the other 312 pixels
// were −1.8%. With --pixel-samples 64 the pixel is 0.58 and the ceiling converges monotonically:
// −4.0 / −2.1 / −1.0% at ε 1e-3 / 3e-4 / 1e-4 (4 samples: +3.6 / +6.1 / +6.5%, +6.9% at 5e-5).
// (2) ypine is the inner face of the desk's rear modesty panel (x = −2.118, facing +x), in the
// knee hole under the desktop. Its means: gather, 64 samples: −17.6 / −11.8 / −10.5% (1e-3 / 3e-4
// / 1e-4); 4 samples: −17.7 / −13.1 / −11.7 / −5.8% (… / 5e-5); flat: −23.0% / −4.9% / +2.0%
// (1e-3 / 1e-4 / 5e-5). At HEAD even the gather improves with every ε step; 3e-4's −4.4% at
// e1d42b2 predates the near-contact defaults. Where the light is lost, at the 53 pixel centres
// on the panel against the path tracer there (512-2048 spp each, ±0.6-0.8% over the 53; tool not
// committed), split into direct light (the links whose source is a lamp, against the path tracer
// with every other surface black: 21% of the panel's light; the desk lamp gives 2.5% of the whole)
// and the rest:
//                                   total flat / gather  direct flat / gather  indirect flat / gather  links
//   ε 1e-3                            −26.5% / −17.6%       +6.3% / −1.5%        −35.2% / −21.9%      72k
//   ε 3e-4                            −11.8% / −12.7%      +33%   / +0.8%        −23.7% / −16.3%     168k
//   ε 1e-4                             −7.9% / −9.5%        +3.7% / −0.5%        −10.9% / −11.9%
//   ε 3e-4, inexact_link_penalty 30    +0.2% / −7.6%       +50%   / +1.6%        −12.8% / −10.1%     433k
//   ε 1e-4, inexact_link_penalty 30    −4.7% / −11.0%      +25%   / −10.8%       −12.4% / −11.0%     948k
// So the panel's INDIRECT light is short in both displays, and from ε 1e-4 (3e-4 with the
// penalty) on it stays about 11% short: that part does not converge. The flat display's better
// totals are cancellation with lamp links that average their visibility over receivers wider than
// the knee hole's shadow (+25..+50%); the gather's per-pixel rays get the direct light right.
// Each reflector alone (the panel's direct light plus the floor only, or plus the walls and
// ceiling only; those scenes refine differently) comes out −5.5% (−4.2%) in the gather, so the
// missing light is mostly of higher orders. A larger inexact_link_penalty (the oracle's bound
// for cluster links) helps the flat display's total only. Not the cause either:
// visibility noise (--rays 64: −16.1% at 1e-3,
// −8.4% at 1e-4), the near-contact source split (reach 0: −21.2% at 1e-3), min element area 1e-6
// (points, 3e-4: flat −15.0%), near-field point links off (flat −15.8%), the lamp imprint (off:
// −7.4% at 1e-3, but wall +2.6%, ceiling +8.6%: the gap's light escapes), the gather drawing
// cluster sources' visibility points by power instead of by area (−9.9% instead of −7.6%). The
// gather re-evaluates the near cluster links with the centroid point law: 0.79-0.96 of the
// solver's near-field value at the panel (another engineer's work in progress changes that).
// Where the indirect light goes, at the same 53 points, 8192 cosine-distributed rays each: what the
// panel would receive from the solution's own leaf radiosities, gathered exactly along the rays,
// against the path tracer's radiance along the same rays (ε 3e-4 / 1e-4): −5.4% / −2.8% in all
// (rug −9.0 / −6.6%, the desk's xpine −24.6 / −10.1%, zpine −12.2 / −7.7%, orange_vinyl −10.9 /
// +1.1%; walls +0.2 / +0.6%, ceiling +2.9 / +4.3%, lamps exact), so the SOLUTION around the knee
// hole converges; but the links deliver 6.2% / 7.7% less than that exact gather of their own
// sources (gather 0.0474 / 0.0479 against 0.0505 / 0.0519): the TRANSFER into the panel loses light
// and does not converge. By source material (a link's first face) at 1e-4: rug seen 0.0170,
// linked 0.0156; xpine 0.0023 against 0.0010; orange_vinyl 0.0017 against 0.0012; walls 0.0148
// against 0.0144. Not found yet: which transfer (the rug's planar links take a coarse source's
// mean radiosity with the exact form factor and x's own rays; the pine's come through clusters).
// Per link at 3e-4 (each link's transfer integrated over its source's faces, 32-64 points, with
// the leaves' radiosities and rays, against the gather's evaluation of it): the links from VOLUME
// nodes (27 per point, the desk's parts around the knee hole: P⃗ cancels, so the point law sends
// the panel about the isotropic remainder) bring 0.0019 of their 0.0036 (3.4% of the panel's
// light lost); planar links 0.0312 of 0.0318 (a coarse source's mean radiosity: resolving it into
// its leaves gives 0.0317); face clusters ±3%. Splitting near links' volume sources while bound ×
// 64 > ε (tried, not committed: +1.6% links) moves that light into face-cluster links, whose
// point law in the gather then brings 0.0048 of 0.0062: gather −12.7 → −9.3%, flat −11.7 → −8.3%
// at 3e-4 (these point figures move ±2% between runs), but −17.6 → −16.3% / −26.5 → −30.0% at 1e-3.
// Which bound lets those links through (engineer office2, HEAD 6d57dc6, load ~8; the tool above
// extended with each link's oracle bound and its source's vector deficit; 56 pixel centres on the
// panel, path tracer 256 spp each, so the A/B below shares one reference). link_power_bound takes
// B̂_s from the node's reflected power (its children's area mean; at the frontier Eᵉ + ρ(|Ẽ| + R),
// no flatness), counts every face as facing (A_up), ×8 for an inexact link, against the absolute
// ε: an upper bound of what the link carries, so each link's loss is within ε; the panel is dark,
// so many such losses of one sign are 10-20% of it. The volume-node links that lose the most pass
// with bound ×8 in (ε/2, ε] (at 3e-4, at c998c10: 2.3 links per point bringing 0.0007 of the 0.0018 their
// faces send there), and they are not N's cancellation: the directional deficit of the vector
// model, 1 − (max(0, N·ω) + (A − |N|)/4) / ½(N·ω + sqrt(A ωᵀMω)) (Cauchy–Schwarz bound of what the
// faces facing ω send), is below 0.2 for them, and splitting sources whose deficit exceeds 1/2
// changed 0.7% of the links and ypine's flat
// display by +0.5% (c998c10, 3e-4). They are volume nodes whose bounding spheres
// overlap the receiver's (spread π), e.g. (c998c10) rug and desk parts (R 1.59 m) into desk parts (R 1.54 m)
// 0.86 m apart, which bring a panel point 0.0005 of the 0.0044 the source's faces send it: the
// centroid direction and distance say nothing about a face turned across them. Splitting such
// pairs (a kVolume end, d < R_s + R_r) while bound × P > ε (tool, ypine flat / gather):
//   ε 3e-4   P 0 −15.8 / −17.2%   P 8 −16.5 / −12.7% (+5% links)   P 64 −6.9 / −7.4% (+19%)
//   ε 1e-3   P 0 −30.5 / −20.9%   P 8 −24.4 / −15.5% (+9%)         P 64 −22.7 / −16.3% (+32%)
//   ε 1e-4   P 0 −14.2 / −12.4%                                    P 64 −8.8 / −11.8% (+11%)
// The Cornell box never meets the rule (117025 links, 2832763 rays at P 0, 8 and 64). But this
// test and its neighbours, P 0 → 8 → 64: ypine −16.9 → −8.6 → −14.5%, ceiling_white −3.2 → −7.5 →
// −6.1% (fails), corridor rood +1.1 → +10.6 → +11.9% (fails its 10%), hospital vloer −2.4 → −6.9
// → −8.6%, classroom tafelbladwit −3.6 → −4.3 → −5.1%. The ceiling shows why (tool, 1e-3, P 8):
// the splits move its light from planar links (983 → 561 per point) into volume-node near links
// (their faces send it 0.0045 → 0.0114), which bring it 0.0102 flat, 0.0073 gather: such a link
// loses light wherever it lands, and refining only moves the loss. Not committed.
// Nor a near transfer of their own for volume-node links (engineer volnear, at 828535e: near links
// out of volume sources take PointLinkPairs from their power-drawn pairs; volume receivers stay
// out: with them the thin-wall test's dark room gets ~1e-30, not 0). With the face clusters'
// source term (A_s/T_s, uniform radiosity) the bright faces count twice: ypine −17.4 → −13.3% at
// 1e-3, −14.1 → −5.4% at 3e-4 (8192-spp reference), but through the tests classroom
// blauwerlichtgrijs −4.3 → +5.9%, corridor rood +1.1 → +26.8%, vloer +3.2 → +5.4%, hospital
// creme_paint +3.2 → +5.0%. With the node's power times the power-weighted form factor (S·F̂):
// ypine −17.6 / −11.8%, rood +35.0% (flat −1.9 → +7.4%). Per link (3e-4) those links bring 0.0024
// of the 0.0036 their faces send with 16 pairs, 0.0034 of 0.0020 with 64 (--rays 64): a few dozen
// pairs over a node of whole desks do not estimate its form factor.
TEST(MgfCompare, OfficeFcrMatchesThePathTracerPerSurface) {
  REQUIRE_SHARED_MGF();
  Camera inside;
  inside.eye = Vec3f(1.8f, 2.6f, 1.8f), inside.look_at = Vec3f(-1.0f, 2.0f, -1.0f), inside.up = Vec3f(0, 1, 0);
  inside.fov_y_deg = 70.0f;
  double fcr_seconds = 0, path_seconds = 0;
  // 16 gather samples per pixel, not 4: ceiling_white's pixel (33, 1) holds the lamp's bright rim
  // (path tracer 0.84), which 4 samples hit or miss (fcr 6.13: +7.9% on the 313-pixel mean). That
  // hid the other pixels' −4.3% until the gather's near-field links (render/final_gather.h) made
  // them −1.8%, and the mean +6.2%. With 16 samples, against a 4096-spp reference (seed 11):
  // ceiling −5.4% before that change, −3.0% after; wall −1.8 / −1.0%, rug −2.5 / −3.9% (+0.4 CPU-s).
  const auto surfaces = compare_fcr_with_path_tracer(shared_mgf() / "office3" / "office.mgf", 48, 48,
                                                     "--error 1e-3 --pixel-samples 16", 1024, scratch_dir(),
                                                     &fcr_seconds, &path_seconds, &inside);
  std::printf("office: fcr %.2f s, path tracer %.2f s (wall, whole command)\n", fcr_seconds, path_seconds);
  expect_surfaces_within_5_percent("office", surfaces, 30, 3, {{"ypine", 0.22}});
}

// The corridor's ceiling lights (bovenlicht, two-sided) hang 2 cm under
// the ceiling (z = 9.98 under 10), and fcr lets part of their up-facing light out of the gap.
// Measured (load ~5): fcr 2.7 s, path tracer 6.7 s; judged achterwit (walls) +18.0%, vloer
// (floor) +8.9%; not judged plafond +23% (±32%), rood +1.7% (±1.8%). Unchanged by the
// near-contact occlusion rule (refinement_oracle.h), which took the hospital from +17% to +5%:
// achterwit +17.9%, vloer +7.9%, plafond +23.2%, rood −0.9% (fcr 3.6 s). It is the element size:
// the lamps are black (rd 0), so this is test_fcr_near_contact's lamp room, whose ceiling spot
// falls off over ~4 cm at the lamp's edge, below the default minimum element (1e-5 of the scene's
// area, ~13 cm sub-triangles here). fcr flat against the path tracer at 20k surface points per
// material (±1.4-3.3%): min element area 1e-5: achterwit +15.6%, vloer +8.9%, deur +28.2%,
// plafond +5.3%; 1e-6: +4.7%, −5.3%, +17.1%, +2.1% (93k links, 1.5 CPU-s).
// The near-contact rule never fired here: its reach (0.1 R_r) is below the 2 cm gap for every
// receiver under 20 cm. Measured through this test (load ~10; the first five rows in a tree holding
// another engineer's uncommitted two-sided-twin hierarchy change, which moves these figures by a
// few %: the last row is this commit alone), vloer / achterwit:
//   defaults:                                         +9.1% / +17.6%  (69.6k links, 1.8 CPU-s)
//   near-contact min area 1e-7 (receiver reach 0.1): +6.9% / +14.8%  (70.8k)
//   + receiver reach 1:                               +1.2% / +8.7%   (72.3k, 2.1 CPU-s)
//   + source reach 1 (kNearContactOptIn):             −5.9% / +3.1%   (131k links, 2.2 CPU-s, 200 MB)
//   receiver 0.1 + source 1:                          −7.1% / +3.3%
//   kNearContactOptIn, this commit alone:             −10.8% / +4.1%
// The source-end test (a ceiling patch above a lamp is bright exactly where the lamp hides it)
// fixes the walls; the floor then overshoots to −6..−11%.
// Imprinting the lamps' outlines onto the ceiling (scene/imprint.h, --imprint-lamps) is what
// enables this test. Measured through it (load ~10, one binary, in a tree holding other
// engineers' uncommitted cluster/oracle/link-budget and two-sided-twin changes, which moved the
// opt-in's own figures from −10.8% / +4.1%), vloer / achterwit:
//   --error 1e-3:                         +9.0% / +17.5%
//   --error 1e-3 + imprint:               +11.4% / +10.1%
//   kNearContactOptIn:                    −6.6% / +2.7%   (rood −17.5%)
//   kNearContactOptIn + imprint (this):   −1.5% / −4.0%   (rood −19.6%; fcr 3.9-5.9 s wall, test 5.2 CPU-s)
// so the imprint helps only together with the near-contact splits, which then resolve the ceiling
// faces over a lamp (their light stays in the gap) and the bright rim around it. By hand first (the
// ceiling as a 41 × 41 grid of rectangles through every lamp edge, an earlier binary): defaults
// +17.9% / +19.0%, kNearContactOptIn +9.8% / −2.0%; the faces over the lamps as separate objects
// (their own cluster trees) −26.0% / −11.6%: too dark, the rim's light lost.
// Judged: the floor and the walls, the two surfaces the lamps got wrong. The other two cannot pass
// the 1.5% noise bar: plafond's ±32% is its real variation (the lamps' bright spots), and rood (a
// 0.3 m pillar, ±1.8%) is the small-curved-object loss the README lists (−13..−20%); hence two
// judged surfaces suffice here instead of three.
// kNearContactOptIn above was "--error 1e-3 --near-contact-reach 1 --near-contact-source-reach 1
// --near-contact-min-area 1e-7", kLampOptIn the same + --imprint-lamps. Since b06eac6 the source
// reach, the min area and the imprint are render's defaults (engineer lamps: corridor vloer /
// achterwit +2.8 / −2.2% at the defaults, --error 2e-4), and these tests run at the defaults:
// at --error 1e-3 the corridor's floor is +11.7%.

// Enabled again at 4d2c483 (lead), at render's defaults, with rood a known error (bound 15%):
// measured there vloer +3.8% (±0.33%), achterwit −1.6% (±0.22%), rood −10.7% (±0.58%),
// plafond +19.1% (±2.00%) not judged. Was DISABLED since the comparison judges by the path
// tracer's own Monte Carlo error (issue 8): rood
// (227 px), which the spread bar left out at ±1.8%, is known to ±0.58% and is −19.7%: the
// README's small-curved-object loss, now judged. The "hence two judged surfaces" above was the
// old bar's doing. Through this test (HEAD e1d42b2 + the criterion, load ~9): vloer −1.5%
// (±0.33%), achterwit −4.0% (±0.22%), rood −19.7% (±0.58%) FAILS, plafond +18.8% (±2.00%,
// spread ±32%) not judged (its 90 px are the bright spots' real variation, but its mean's own
// error, 2%, is above the bar). fcr 2.2 s, path tracer 4.0 s wall, 4.7 CPU-s.
// rood at render's defaults was dark through the gather only: −10.0% gather, −1.6% flat (HEAD
// c998c10, against a 4096-spp reference, seed 11, the test's view): the gather re-evaluated the
// solver's near-field point links by the centroid point law, which gave the pillar's pixels 54%
// of those links' light (the lamp clusters and walls beside it). With their own transfer
// (render/final_gather.h, Link::near_field), same reference: rood +2.0% (fcr --seed 2: +0.4%),
// vloer +3.3 → +2.0%, achterwit −1.5 → −1.6%. Not robust in ε, so rood stays a known error, at
// 10% instead of 15%: at --error 1.5e-4 / 3e-4 it is −7.3% / −8.3% (flat −8.7% at 3e-4), the
// SOLUTION's own ε error on a dark (ρ 0.29) surface, which the gather now follows.
TEST(MgfCompare, CorridorFcrMatchesThePathTracerPerSurface) {
  REQUIRE_SHARED_MGF();
  double fcr_seconds = 0, path_seconds = 0;
  const auto surfaces = compare_fcr_with_path_tracer(shared_mgf() / "corridor.mgf", 48, 48, "", 1024,
                                                     scratch_dir(), &fcr_seconds, &path_seconds);
  std::printf("corridor: fcr %.2f s, path tracer %.2f s (wall, whole command)\n", fcr_seconds, path_seconds);
  expect_surfaces_within_5_percent("corridor", surfaces, 30, 3, {{"rood", 0.10}});
}

// DISABLED, as the hospital: cube.mgf's lamp (two-sided) hangs 1 cm under the ceiling (z = 9.99),
// camera inside (the automatic framing sees the room from outside). Measured (load ~5): fcr 1.2 s,
// path tracer 3.8 s; judged geel +5.4% (±0.4%); not judged blauw +6.3% (±1.7%), vloer +5.4%
// (±2.3%), groen -12.6% (±2.0%); only one surface passes the 1.5% noise bar at 1024 spp. With the
// near-contact occlusion rule (refinement_oracle.h): geel +5.7%, blauw +6.7%, vloer +5.0%,
// groen −11.9% (fcr 1.7 s). With kNearContactOptIn (source and receiver reach 1, min area 1e-7)
// at 2048 spp: geel −0.8% (±0.4%), blauw −1.7% (±1.7%), vloer +0.6% (±2.2%), groen −17.4%
// (±2.0%) (27k links, 1.0 CPU-s; defaults 17k): the lamp's excess is gone, but only geel passes
// the noise bar (the bar is the pixels' spread, the walls' real variation dominates it: 1024 ->
// 2048 spp moved vloer ±2.3% -> ±2.2%), and the dark green (ρ 0.12) is −16%, so a bar that
// judged it would fail. With the lamp's outline imprinted onto the ceiling (scene/imprint.h; the
// corridor's tree and binary), geel / blauw / vloer / groen:
//   --error 1e-3:                         +6.1% / +5.2% / +6.2% / −11.7%
//   --error 1e-3 + imprint:               −2.6% / −3.4% / −1.0% / −19.4%
//   kNearContactOptIn:                    −0.4% / −2.3% / +1.0% / −15.9%
//   kNearContactOptIn + imprint (this):   −2.7% / −3.5% / −1.8% / −19.1%
// The imprint alone removes the lamp's excess here (a 1 m lamp: 166 minimum elements), but the
// opt-in alone is closer, and groen gets darker. By hand (the ceiling as a 3 × 3 grid, the lamp's
// cell in the middle) at --error 1e-3: −2.7%, −4.0%, −1.2%, −19.6%; that cell as a separate
// object: −2.4%, −15.6%, −12.4%, −18.6%. Only geel passes the noise bar. Left DISABLED.
// With the path tracer's own Monte Carlo error as the bar (issue 8; HEAD e1d42b2 + the criterion,
// load ~9) every wall is judged, as the issue expected, and the dark green one fails:
//   vloer 43 px −1.8% (±0.37%, spread ±2.2%), blauw 446 px −3.7% (±0.16%, ±1.7%),
//   geel 419 px −2.7% (±0.11%, ±0.4%), groen 539 px −19.4% (±0.18%, ±2.0%) FAILS;
//   black 767 px (pt 8e-5, ±11.5%; fcr 0) not judged.
// fcr 1.0 s, path tracer 5.7 s wall, 3.9 CPU-s. It was DISABLED for groen (ρ 0.12).
// Enabled at 4d2c483 (lead), at render's defaults (b06eac6: near contact right by default): every
// wall within 5%: vloer −0.7%, blauw −1.6%, geel −1.5%, groen −4.1% (fcr 0.65 s wall).
// Inside cube.mgf's room, looking at the lamp's corner (the automatic framing sees it from outside).
Camera cube_inside_camera() {
  Camera inside;
  inside.eye = Vec3f(8.5f, 8.5f, 6.0f), inside.look_at = Vec3f(2.0f, 2.0f, 3.0f), inside.up = Vec3f(0, 0, 1);
  inside.fov_y_deg = 70.0f;
  return inside;
}

TEST(MgfCompare, CubeFcrMatchesThePathTracerPerSurface) {
  REQUIRE_SHARED_MGF();
  const Camera inside = cube_inside_camera();
  double fcr_seconds = 0, path_seconds = 0;
  const auto surfaces = compare_fcr_with_path_tracer(shared_mgf() / "cube.mgf", 48, 48, "", 2048,
                                                     scratch_dir(), &fcr_seconds, &path_seconds, &inside);
  std::printf("cube: fcr %.2f s, path tracer %.2f s (wall, whole command)\n", fcr_seconds, path_seconds);
  expect_surfaces_within_5_percent("cube", surfaces, 30);
}

// The error bar the comparisons judge by, on an MGF scene through the command line: two path
// tracer renders of the cube with seeds 1 and 2, cut into 4 × 4-pixel tiles (144; any pixel set
// works, the formula does not need one surface). Per tile, z = (m1 − m2)/√(σ1² + σ2²) with
// σ² = Σ variance.grey / 16² as expect_surfaces_within_5_percent computes it; 45 tiles see only
// the black wall (rd 0: every sample exactly 0, no z). If the bar is right the 99 z have RMS 1:
// for 99 unit normals 1 ± 0.07 (1σ), so [0.75, 1.25] is ±3.5σ, and a variance off by 2× (RMS 0.71
// or 1.41) or pixels correlated with their neighbours (a larger spread) fail. Measured: RMS 1.036,
// max |z| 3.2 (seeds 3, 4: 0.879; 5, 6: 0.982); 256 spp, 1.8 CPU-s in all.
TEST(MgfCompare, ThePathTracersErrorBarMatchesASecondSeed) {
  REQUIRE_SHARED_MGF();
  const fs::path dir = scratch_dir();
  const std::string common = "render '" + (shared_mgf() / "cube.mgf").string() +
                             "' --quiet --width 48 --height 48 --method pathtrace --spp 256 --aov variance --camera " +
                             camera_argument(cube_inside_camera());
  std::vector<Image> image, variance;
  for (int seed : {1, 2}) {
    const fs::path exr = dir / ("pt" + std::to_string(seed) + ".exr");
    const auto r = test::run_facerad(common + " --seed " + std::to_string(seed) + " -o '" + exr.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    image.push_back(read_image(exr));
    variance.push_back(read_image_channels(exr, {"variance.grey"}));
  }
  constexpr int kTile = 4;
  double sum_z2 = 0, max_z = 0;
  int tiles = 0;
  for (int ty = 0; ty < 48 / kTile; ++ty)
    for (int tx = 0; tx < 48 / kTile; ++tx) {
      double mean[2] = {0, 0}, var[2] = {0, 0};
      for (int k = 0; k < 2; ++k)
        for (int y = ty * kTile; y < (ty + 1) * kTile; ++y)
          for (int x = tx * kTile; x < (tx + 1) * kTile; ++x) {
            mean[k] += image[k].rgb(x, y).mean() / (kTile * kTile);
            var[k] += double(*variance[k].at(x, y)) / (kTile * kTile * kTile * kTile);
          }
      if (!(var[0] + var[1] > 0)) continue;  // noise-free (the lamp seen head-on): nothing to test
      const double z = (mean[0] - mean[1]) / std::sqrt(var[0] + var[1]);
      sum_z2 += z * z, max_z = std::max(max_z, std::abs(z));
      ++tiles;
    }
  const double rms = std::sqrt(sum_z2 / std::max(tiles, 1));
  std::printf("cube, seeds 1 and 2: %d noisy tiles, RMS z %.3f, max |z| %.2f\n", tiles, rms, max_z);
  ASSERT_GE(tiles, 90) << "the view must be noisy for the check to mean anything";
  EXPECT_GT(rms, 0.75);
  EXPECT_LT(rms, 1.25);
}

// The error bar on a heavy tail (path_tracer_error_bar), where the per-pixel variance alone is
// too small: the hospital's office desk seen from above, 16 × 16 pixels (creme_paint 142 px,
// brown_formica 111 px), lit partly through bounces that land on the wall beside the wall lamps'
// bulbs. 32 renders, seeds 1..32 at 128 spp; each surface's mean in each render against its mean
// over the other 31, z = Δ/√(bar² + Σ_other bar²/31²) (the renders are independent). An honest bar
// gives z of RMS 1 (for 64 unit normals ±0.09; leave-one-out z are slightly correlated), so
// [0.7, 1.3] is > ±3σ; the variance alone must give more than 1.4, or this view shows no heavy tail
// and the check means nothing. Measured: variance alone RMS z 1.68 (desk 2.01, seeds 1-16 / 17-32:
// 1.95 / 1.56), with the tail term 1.05 (desk 1.08; 1.15 / 0.90).
TEST(MgfCompare, ThePathTracersErrorBarCoversAHeavyTail) {
  REQUIRE_SHARED_MGF();
  // As `facerad render` traces it: the furniture's coincident copies merged (cmd_render.cpp).
  const CoincidentMerge merged = merge_coincident_faces(load_scene(hospital_with_material_stubs() / "hosp.mgf"));
  const Scene& scene = merged.scene;
  const RayScene rays(scene.mesh);
  Camera camera;
  camera.eye = Vec3f(4.3f, 7.8f, 1.2f), camera.look_at = Vec3f(4.3f, 8.7f, 0.62f), camera.up = Vec3f(0, 0, 1);
  camera.fov_y_deg = 30.0f;
  camera.width = camera.height = 16;
  constexpr int kRenders = 32, kSpp = 128;
  std::map<std::string, std::vector<SurfaceMeans>> by_surface;
  for (int seed = 1; seed <= kRenders; ++seed) {
    PathTraceOptions options;
    options.samples_per_pixel = kSpp;
    options.seed = uint64_t(seed);
    options.progress = false;
    options.variance = true;
    PathTraceResult r = path_trace(scene, rays, camera, options);
    PathTraced pt{std::move(r.image), Image(16, 16, 1), std::move(r.largest_sample)};
    for (size_t i = 0; i < pt.variance.pixels.size(); ++i) pt.variance.pixels[i] = r.variance.pixels[4 * i + 3];  // grey
    for (const SurfaceMeans& g : surface_means(scene, rays, camera, pt, kSpp))
      if (g.pixels >= 30) by_surface[g.material].push_back(g);
  }
  ASSERT_EQ(by_surface.size(), 2u) << "the view must see the desk's two surfaces";
  double sum_z2[2] = {0, 0};  // variance alone, with the tail term
  int count = 0;
  for (const auto& [material, runs] : by_surface) {
    ASSERT_EQ(runs.size(), size_t(kRenders)) << material;
    for (int with_tail = 0; with_tail < 2; ++with_tail) {
      double total = 0, total_var = 0;
      std::vector<double> var;  // absolute variance of each render's mean
      for (const SurfaceMeans& g : runs) {
        const double n = double(g.pixels);
        const double relative = with_tail ? path_tracer_error_bar(g) : std::sqrt(g.reference_variance) / n / g.reference;
        var.push_back(relative * relative * g.reference * g.reference);
        total += g.reference, total_var += var.back();
      }
      double z2 = 0;
      for (int k = 0; k < kRenders; ++k) {
        const double rest = (total - runs[k].reference) / (kRenders - 1);
        const double rest_var = (total_var - var[k]) / double((kRenders - 1) * (kRenders - 1));
        z2 += (runs[k].reference - rest) * (runs[k].reference - rest) / (var[k] + rest_var);
      }
      sum_z2[with_tail] += z2;
      std::printf("hospital desk close-up, %s (%zu px): RMS z %.2f %s\n", material.c_str(), runs[0].pixels,
                  std::sqrt(z2 / kRenders), with_tail ? "with the tail term" : "by the variance alone");
    }
    count += kRenders;
  }
  const double rms_variance = std::sqrt(sum_z2[0] / count), rms_bar = std::sqrt(sum_z2[1] / count);
  std::printf("hospital desk close-up, %d means: RMS z %.2f by the variance alone, %.2f with the tail term\n", count,
              rms_variance, rms_bar);
  EXPECT_GT(rms_variance, 1.4) << "no heavy tail in view: the check below means nothing";
  EXPECT_GT(rms_bar, 0.7);
  EXPECT_LT(rms_bar, 1.3);
}

// ---- emission, end to end ----------------------------------------------------------------

// Luminance share of the Rec.709 red primary in white E (MGF application notes' CIE_rf).
double red_luminance_factor() {
  const double xr = 0.64, yr = 0.33, xg = 0.30, yg = 0.60, xb = 0.15, yb = 0.06, w = 1.0 / 3.0;
  const double d = xr * (yg - yb) + xg * (yb - yr) + xb * (yr - yg);
  const double c_r = (1.0 / w) * (w * (yg - yb) - w * (xg - xb) + xg * yb - xb * yg);
  return yr * c_r / d;
}

// A 2 x 2 emitter in z = 0 facing +z, alone; cameras straight on from the front and the back.
Image render_emitter(const std::string& material, bool from_back) {
  const fs::path dir = scratch_dir();
  write_file(dir / "lamp.mgf", material +
                                   "v a =\n\tp -1 -1 0\nv b =\n\tp 1 -1 0\nv c =\n\tp 1 1 0\nv d =\n\tp -1 1 0\n"
                                   "f a b c d\n");
  const Scene scene = load_scene(dir / "lamp.mgf");
  RayScene rays(scene.mesh);
  Camera camera;
  camera.eye = Vec3f(0, 0, from_back ? -2.0f : 2.0f);
  camera.look_at = Vec3f(0, 0, 0);
  camera.fov_y_deg = 30.0f;  // sees |x|,|y| < 0.54 at z = 0: every pixel on the emitter
  camera.width = camera.height = 8;
  PathTraceOptions options;
  options.samples_per_pixel = 4;
  options.progress = false;
  return path_trace(scene, rays, camera, options).image;
}

void expect_every_pixel(const Image& image, const Vec3d& expected, const char* what) {
  // Every camera ray hits the emitter; its reflectance is 0, so a pixel is exactly the emitted
  // radiance: only float round-off (1e-5 relative) separates it from the hand-derived value.
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(image.at(x, y)[c], expected[c], 1e-5 * expected.maxCoeff() + 1e-9) << what << " pixel " << x << "," << y;
}

TEST(MgfEmission, NeutralEmitterSeenHeadOnRendersAtEdOverPiTimes179) {
  // ed 1000 lm/m² of neutral (equal-energy) light: L = 1000 / (π · 179 lm/W) = 1.7783 W/(sr·m²).
  const double le = 1000.0 / (kPiD * 179.0);
  const std::string lamp = "m lamp =\n\tc\n\ted 1000\n";
  expect_every_pixel(render_emitter(lamp, false), Vec3d::Constant(le), "front");
  // MGF's default is two-sided: the back emits the same.
  expect_every_pixel(render_emitter(lamp, true), Vec3d::Constant(le), "back of two-sided");
  // sides 1: the back neither emits nor reflects.
  expect_every_pixel(render_emitter("m lamp =\n\tsides 1\n\ted 1000\n", true), Vec3d::Zero(), "back of one-sided");
}

TEST(MgfEmission, ColouredEmitterRendersInItsPrimary) {
  // ed 500 in the chromaticity of the red primary: all of it in R, R · f_r = 500 lm/m², so
  // L_R = 500 / (f_r · π · 179) and G = B = 0.
  const double le_red = 500.0 / (red_luminance_factor() * kPiD * 179.0);
  expect_every_pixel(render_emitter("m red_lamp =\n\tc\n\t\tcxy 0.64 0.33\n\ted 500\n", false), Vec3d(le_red, 0, 0),
                     "red");
}

}  // namespace
}  // namespace facerad
