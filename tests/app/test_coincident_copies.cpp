// `facerad render` on a scene holding a surface twice (scene/coincident_faces.h): the radiosity
// methods solve the coincident copies once, as the path tracer sees them, and `facerad info`
// counts them.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "render/image_io.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
using test::mean_luminance;
using test::run_facerad;
using test::scratch_dir;
using test::write_file;

// A closed 2 m room (one-sided walls facing in, ρ 0.5) whose FLOOR (ρ 0.8) is in the file twice,
// as a second object on its own vertices (the MGF hospital's furniture, included twice), and a
// one-sided lamp 0.5 × 0.5 m hanging at z = 1.7 facing down. The ceiling gets no direct light:
// it is lit by what the floor and the walls reflect, so a floor whose copies both reflected
// would show on the ceiling at once.
// `copy_lamp` adds the lamp a second time too (after the floor's copy).
fs::path write_room_with_copied_floor(const fs::path& dir, bool copy_lamp = false) {
  write_file(dir / "room.mtl",
             "newmtl wall\nKd 0.5 0.5 0.5\n"
             "newmtl floor\nKd 0.8 0.8 0.8\n"
             "newmtl lamp\nKd 0 0 0\nKe 10 10 10\n");
  std::string obj = "mtllib room.mtl\n";
  int vertices = 0;
  auto quad = [&](const char* object, const char* material, const float (&p)[4][3]) {
    obj += std::string("o ") + object + "\nusemtl " + material + "\n";
    for (const auto& v : p) {
      char line[96];
      std::snprintf(line, sizeof line, "v %g %g %g\n", v[0], v[1], v[2]);
      obj += line;
    }
    const int b = vertices + 1;
    obj += "f " + std::to_string(b) + " " + std::to_string(b + 1) + " " + std::to_string(b + 2) + " " +
           std::to_string(b + 3) + "\n";
    vertices += 4;
  };
  // Counter-clockwise seen from inside the room.
  quad("floor", "floor", {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}});
  quad("ceiling", "wall", {{0, 0, 2}, {0, 2, 2}, {2, 2, 2}, {2, 0, 2}});
  quad("x0", "wall", {{0, 0, 0}, {0, 2, 0}, {0, 2, 2}, {0, 0, 2}});
  quad("x2", "wall", {{2, 0, 0}, {2, 0, 2}, {2, 2, 2}, {2, 2, 0}});
  quad("y0", "wall", {{0, 0, 0}, {0, 0, 2}, {2, 0, 2}, {2, 0, 0}});
  quad("y2", "wall", {{0, 2, 0}, {2, 2, 0}, {2, 2, 2}, {0, 2, 2}});
  quad("lamp", "lamp", {{0.75f, 0.75f, 1.7f}, {0.75f, 1.25f, 1.7f}, {1.25f, 1.25f, 1.7f}, {1.25f, 0.75f, 1.7f}});
  quad("floor copy", "floor", {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}});
  if (copy_lamp)
    quad("lamp copy", "lamp", {{0.75f, 0.75f, 1.7f}, {0.75f, 1.25f, 1.7f}, {1.25f, 1.25f, 1.7f}, {1.25f, 0.75f, 1.7f}});
  const fs::path path = dir / "room.obj";
  write_file(path, obj);
  return path;
}

std::string metadata_value(const fs::path& exr, const std::string& key) {
  for (const auto& [name, value] : read_image_info(exr).metadata)
    if (name == key) return value;
  return "(missing)";
}

TEST(CoincidentCopiesCli, InfoCountsTheCopies) {
  const fs::path scene = write_room_with_copied_floor(scratch_dir());
  const auto r = run_facerad("info --json '" + scene.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json info = nlohmann::json::parse(r.output);
  EXPECT_EQ(info["triangles"], 16);
  EXPECT_EQ(info["topology"]["coincident_copies"], 2);  // the copy's two triangles
  const auto text = run_facerad("info '" + scene.string() + "'");
  EXPECT_NE(text.output.find("coincident copies      2 (radiosity solves each group once)"), std::string::npos)
      << text.output;
}

// Per surface, from cameras that each see one surface only: the ceiling (lit only indirectly,
// mostly by the floor) and the floor. fcr and progressive against the path tracer.
TEST(CoincidentCopiesCli, RadiosityMatchesThePathTracerOnASceneWithACopiedFloor) {
  const fs::path dir = scratch_dir();
  const fs::path scene = write_room_with_copied_floor(dir);
  // Ceiling: 40° from 0.8 m below it covers [0.11, 0.69]² of the ceiling and passes beside the
  // lamp (its frustum at z = 1.7 is [0.22, 0.58]², the lamp [0.75, 1.25]²). Floor: [1.14, 1.86]².
  const char* cameras[2] = {"0.4,0.4,1.2,0.4,0.4,2,0,1,0,40", "1.5,1.5,1,1.5,1.5,0,0,1,0,40"};
  const char* names[2] = {"ceiling", "floor"};
  for (int surface = 0; surface < 2; ++surface) {
    const std::string common = "render '" + scene.string() + "' --width 16 --height 16 --camera " + cameras[surface];
    const fs::path pt_out = dir / ("pt" + std::to_string(surface) + ".exr");
    const auto p = run_facerad(common + " -o '" + pt_out.string() + "' --method pathtrace --spp 256 --seed 3");
    ASSERT_EQ(p.exit_code, 0) << p.output;
    EXPECT_NE(p.output.find("coincident copies: 2 triangles solved once"), std::string::npos) << p.output;
    const double reference = mean_luminance(pt_out);
    for (const char* method : {"fcr", "progressive"}) {
      const fs::path out = dir / (std::string(method) + std::to_string(surface) + ".exr");
      // Progressive at 16 patches per triangle, one element each (--mesh-area 0.13 m²,
      // --element-level 0: 0.5 CPU-s; the defaults took 15 CPU-s per image for ceiling -1.9%
      // instead of -2.6%, and this room has no near-contact gap that needs the elements).
      const std::string options = std::string("--method ") + method +
                                  (std::string(method) == "fcr" ? "" : " --mesh-area 0.13 --element-level 0");
      const auto r = run_facerad(common + " -o '" + out.string() + "' " + options);
      ASSERT_EQ(r.exit_code, 0) << r.output;
      EXPECT_NE(r.output.find("coincident copies: 2 triangles solved once"), std::string::npos) << r.output;
      EXPECT_EQ(metadata_value(out, "facerad:coincident_copies"), "2");
      const double got = mean_luminance(out);
      std::printf("%-8s %-11s %.5f, path tracer %.5f (%+.2f%%)\n", names[surface], method, got, reference,
                  100.0 * (got / reference - 1.0));
      // 5%: the bound for radiosity against the path tracer (per-surface means). The
      // reference's noise is below 1% (16² pixels × 256 paths of a diffuse room). Measured at
      // 8b44729: ceiling fcr -0.9%, progressive -2.6%; floor fcr -0.6%, progressive -0.9%. With
      // the copy lifted 1 µm (not a copy to the merge, but the same pair to visibility: what the
      // solvers did before the merge) the floor reflects twice: ceiling fcr +79.6%, progressive
      // +76.5% (defaults); floor +18.5%, +18.3%.
      EXPECT_NEAR(got / reference, 1.0, 0.05) << names[surface] << " " << method;
    }
  }
}

// A copied EMITTER: a ray hits one copy, but next-event estimation sampled both (a shadow ray
// to one copy is not blocked by the other at the same distance), so the path tracer counted the
// lamp's direct light twice. It traces the merged scene now: the floor under a lamp that is in
// the file twice must look as under the lamp once.
TEST(CoincidentCopiesCli, PathTracerCountsACopiedLampOnce) {
  const fs::path once_dir = scratch_dir() / "once", twice_dir = scratch_dir() / "twice";
  fs::create_directories(once_dir);
  fs::create_directories(twice_dir);
  const fs::path once = write_room_with_copied_floor(once_dir), twice = write_room_with_copied_floor(twice_dir, true);
  double floor[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path& scene = k == 0 ? once : twice;
    const fs::path out = scene.parent_path() / "floor.exr";
    const auto r = run_facerad("render '" + scene.string() + "' --width 16 --height 16 --camera 1.5,1.5,1,1.5,1.5,0,0,1,0,40" +
                               " --method pathtrace --spp 256 --seed 3 -q -o '" + out.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(metadata_value(out, "facerad:coincident_copies"), k == 0 ? "2" : "4");
    floor[k] = mean_luminance(out);
  }
  std::printf("floor under the lamp once %.5f, twice %.5f (%+.2f%%)\n", floor[0], floor[1],
              100.0 * (floor[1] / floor[0] - 1.0));
  // The merged scenes are the same triangles in the same order with the same seed, so the images
  // agree to rounding; 1% is far inside the error being guarded against (direct light is most of
  // the floor's radiance, and counting it twice made the floor nearly twice as bright).
  EXPECT_NEAR(floor[1] / floor[0], 1.0, 0.01);
}

}  // namespace
}  // namespace facerad
