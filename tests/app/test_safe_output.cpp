// Output never damages input: an output path that is (or links to) any file the scene was read
// from is refused before anything is written, naming both; images are written to a temporary
// file beside the target and renamed, so the target is replaced whole and no temporary is left.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>

#include "render/image_io.h"
#include "scene/output_path.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::read_file;
using test::run_facerad;
using test::scratch_dir;
using test::write_file;

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

// A lamp quad named `obj` with its MTL library `mtl` beside it.
fs::path lamp_scene(const fs::path& dir, const std::string& obj = "lamp.obj", const std::string& mtl = "lamp.mtl") {
  write_file(dir / mtl, "newmtl lamp\nKd 0 0 0\nKe 1 1 1\n");
  write_file(dir / obj, "mtllib " + mtl + "\nusemtl lamp\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  return dir / obj;
}

const char* kSmall = " --method pathtrace --width 8 --height 8 --spp 1 -q";

void expect_refused(const CommandResult& r, std::initializer_list<std::string> fragments) {
  // 1 (input error) or 2 (usage error: render checks the scene file itself while parsing options).
  EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << r.output;
  EXPECT_NE(r.output.find("refusing to overwrite"), std::string::npos) << r.output;
  for (const std::string& f : fragments) EXPECT_NE(r.output.find(f), std::string::npos) << "'" << f << "' not in " << r.output;
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(SafeOutput, IsSameFileSeesThroughSymlinksAndDotDot) {
  const fs::path dir = scratch_dir();
  write_file(dir / "a.obj", "x");
  fs::create_symlink(dir / "a.obj", dir / "link.exr");
  fs::create_directories(dir / "sub");
  EXPECT_TRUE(is_same_file(dir / "link.exr", dir / "a.obj"));
  EXPECT_TRUE(is_same_file(dir / "sub" / ".." / "a.obj", dir / "a.obj"));
  EXPECT_TRUE(is_same_file(dir / "new.exr", dir / "sub" / ".." / "new.exr")) << "neither exists yet";
  EXPECT_FALSE(is_same_file(dir / "new.exr", dir / "a.obj"));
  fs::create_hard_link(dir / "a.obj", dir / "hard.png");
  EXPECT_TRUE(is_same_file(dir / "hard.png", dir / "a.obj"));
}

TEST(SafeOutput, SceneInputFilesListTheMeshesAndTheirMtlLibraries) {
  const fs::path dir = scratch_dir();
  lamp_scene(dir, "a.obj", "a.mtl");
  write_file(dir / "b.obj", "mtllib b1.mtl b2.mtl\nv 0 0 0\n");
  Scene scene;
  scene.path = (dir / "s.json").string();
  scene.objects.push_back({"a", (dir / "a.obj").string(), 0, 0});
  scene.objects.push_back({"b", (dir / "b.obj").string(), 0, 0});
  std::vector<fs::path> files = scene_input_files(scene);
  for (const char* name : {"s.json", "a.obj", "a.mtl", "b.obj", "b1.mtl", "b2.mtl"})
    EXPECT_NE(std::find(files.begin(), files.end(), dir / name), files.end()) << name;
}

TEST(SafeOutput, RenderRefusesAnOutputThatLinksToTheScene) {
  const fs::path dir = scratch_dir();
  const fs::path obj = lamp_scene(dir);
  const std::string before = read_file(obj);
  fs::create_symlink(obj, dir / "out.exr");
  expect_refused(run_facerad("render " + quote(obj) + " -o " + quote(dir / "out.exr") + kSmall), {"lamp.obj"});
  EXPECT_EQ(read_file(obj), before);
}

TEST(SafeOutput, RenderRefusesAPreviewThatIsTheMtlLibrary) {
  // An MTL may have any name; one called lamp.png must not be overwritten by --preview lamp.png.
  const fs::path dir = scratch_dir();
  const fs::path obj = lamp_scene(dir, "lamp.obj", "lamp.png");
  const std::string before = read_file(dir / "lamp.png");
  CommandResult r = run_facerad("render " + quote(obj) + " -o " + quote(dir / "out.exr") + " --preview " +
                                quote(dir / "lamp.png") + kSmall);
  expect_refused(r, {"--preview", "lamp.png"});
  EXPECT_EQ(read_file(dir / "lamp.png"), before);
  EXPECT_FALSE(fs::exists(dir / "out.exr")) << "refused before anything is written";
}

TEST(SafeOutput, RenderRefusesAnOutputThatIsAMeshOfAJsonScene) {
  const fs::path dir = scratch_dir();
  lamp_scene(dir / "meshes");
  write_file(dir / "scene.json", R"({"objects": [{"mesh": "meshes/lamp.obj"}]})");
  fs::create_symlink(dir / "meshes" / "lamp.obj", dir / "mesh-link.exr");
  const std::string before = read_file(dir / "meshes" / "lamp.obj");
  CommandResult r = run_facerad("render " + quote(dir / "scene.json") + " -o " + quote(dir / "mesh-link.exr") + kSmall);
  expect_refused(r, {"mesh-link.exr", "lamp.obj"});
  EXPECT_EQ(read_file(dir / "meshes" / "lamp.obj"), before);
}

TEST(SafeOutput, ClusterRefusesOutputsThatAreInputs) {
  const fs::path dir = scratch_dir();
  // The input's MTL is called clusters.mtl: --obj clusters.obj would write clusters.mtl over it.
  const fs::path obj = lamp_scene(dir, "lamp.obj", "clusters.mtl");
  const std::string before = read_file(dir / "clusters.mtl");
  expect_refused(run_facerad("cluster " + quote(obj) + " -k 1 --ids " + quote(dir / "clusters.mtl")), {"--ids", "clusters.mtl"});
  expect_refused(run_facerad("cluster " + quote(obj) + " -k 1 --obj " + quote(dir / "clusters.obj")), {"clusters.mtl"});
  expect_refused(run_facerad("cluster " + quote(obj) + " -k 1 --ids " + quote(obj)), {"lamp.obj"});
  EXPECT_EQ(read_file(dir / "clusters.mtl"), before);
  EXPECT_FALSE(fs::exists(dir / "clusters.obj"));
}

ino_t inode_of(const fs::path& p) {
  struct stat info {};
  if (::stat(p.c_str(), &info) != 0) return 0;
  return info.st_ino;
}

TEST(SafeOutput, AnExistingImageIsReplacedByRenameAndNoTemporaryIsLeft) {
  const fs::path dir = scratch_dir();
  const fs::path obj = lamp_scene(dir);
  const fs::path out = dir / "out.exr", preview = dir / "out.png";
  ASSERT_EQ(run_facerad("render " + quote(obj) + " -o " + quote(out) + " --preview " + quote(preview) + " --seed 1" + kSmall).exit_code, 0);
  const ino_t first_exr = inode_of(out), first_png = inode_of(preview);
  ASSERT_NE(first_exr, 0u);
  // Keep a second name for the first file: written in place, it would change under this link too.
  fs::create_hard_link(out, dir / "first.exr.keep");
  CommandResult again = run_facerad("render " + quote(obj) + " -o " + quote(out) + " --preview " + quote(preview) +
                                    " --seed 2" + kSmall);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  // A rename gives the target a new inode; truncating and rewriting would keep the old one.
  EXPECT_NE(inode_of(out), first_exr);
  EXPECT_NE(inode_of(preview), first_png);
  ImageFileInfo old_info = read_image_info(dir / "first.exr.keep"), new_info = read_image_info(out);
  auto seed_of = [](const ImageFileInfo& info) {
    for (const auto& [k, v] : info.metadata)
      if (k == "facerad:seed") return v;
    return std::string();
  };
  EXPECT_EQ(seed_of(old_info), "1") << "the first image is intact";
  EXPECT_EQ(seed_of(new_info), "2");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"first.exr.keep", "lamp.mtl", "lamp.obj", "out.exr", "out.png"}))
      << "no temporary file left beside the outputs";
}

TEST(SafeOutput, AnUnwritableOutputIsAClearErrorAndLeavesNothing) {
  const fs::path dir = scratch_dir();
  const fs::path obj = lamp_scene(dir);
  CommandResult r = run_facerad("render " + quote(obj) + " -o " + quote(dir / "no-such-dir" / "out.exr") + kSmall);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("facerad: error: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("out.exr"), std::string::npos) << r.output;
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"lamp.mtl", "lamp.obj"}));
}

}  // namespace
}  // namespace facerad
