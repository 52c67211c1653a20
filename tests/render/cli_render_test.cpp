// `facerad render` and `facerad compare` as a user runs them: outputs, metadata, exit codes
// (0 ok, 1 runtime error, 2 usage error) and one-line messages.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "render/image_io.h"
#include "test_support.h"

namespace facerad::test {
namespace {

// A one-sided emitting quad facing +z in front of a grey floor quad, as OBJ + MTL.
std::filesystem::path write_lamp_scene(const std::filesystem::path& dir) {
  write_file(dir / "lamp.mtl",
             "newmtl grey\nKd 0.5 0.5 0.5\n"
             "newmtl lamp\nKd 0 0 0\nKe 2 3 4\n");
  write_file(dir / "lamp.obj",
             "mtllib lamp.mtl\n"
             "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
             "v -3 -1 -3\nv 3 -1 -3\nv 3 -1 3\nv -3 -1 3\n"
             "usemtl lamp\nf 1 2 3 4\n"
             "usemtl grey\nf 5 8 7 6\n");
  write_file(dir / "lamp.json",
             R"({"camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 40,
                            "width": 20, "height": 10},
                 "objects": [{"mesh": "lamp.obj"}]})");
  return dir / "lamp.json";
}

std::string metadata_value(const ImageMetadata& metadata, const std::string& key) {
  for (const auto& [k, v] : metadata)
    if (k == key) return v;
  return "<missing>";
}

TEST(CliRender, WritesExrWithMetadataAndPreview) {
  auto dir = scratch_dir();
  auto scene = write_lamp_scene(dir);
  auto r = run_facerad("render '" + scene.string() + "' -o '" + (dir / "out.exr").string() +
                       "' --method pathtrace --spp 4 --seed 3 --preview '" + (dir / "out.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rays/s"), std::string::npos) << r.output;
  Image image = read_image(dir / "out.exr");
  EXPECT_EQ(image.width, 20);
  EXPECT_EQ(image.height, 10);
  // The centre pixel sees the emitter's front: radiance exactly Le (emitter reflectance 0).
  EXPECT_NEAR(image.rgb(10, 5)[2], 4.0f, 1e-6f);
  ImageFileInfo info = read_image_info(dir / "out.exr");
  EXPECT_EQ(metadata_value(info.metadata, "facerad:method"), "pathtrace");
  EXPECT_EQ(metadata_value(info.metadata, "facerad:spp"), "4");
  EXPECT_EQ(metadata_value(info.metadata, "facerad:seed"), "3");
  EXPECT_EQ(metadata_value(info.metadata, "facerad:scene"), scene.string());
  EXPECT_NE(metadata_value(info.metadata, "facerad:timings_seconds").find("pathtrace="), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "out.png"));

  // Same seed: same file contents; the overrides change the size.
  auto again = run_facerad("render '" + scene.string() + "' -o '" + (dir / "again.exr").string() +
                           "' --method pathtrace --spp 4 --seed 3 --quiet");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(again.output, "") << "--quiet prints nothing";
  EXPECT_TRUE(read_image(dir / "again.exr").pixels == image.pixels);
  auto sized = run_facerad("render '" + scene.string() + "' -o '" + (dir / "sized.exr").string() +
                           "' --method pathtrace --spp 1 --width 8 --height 6 --half --threads 1 -q "
                           "--camera 0,0,5,0,0,0,0,1,0,30");
  ASSERT_EQ(sized.exit_code, 0) << sized.output;
  Image small = read_image(dir / "sized.exr");
  EXPECT_EQ(small.width, 8);
  EXPECT_EQ(small.height, 6);
}

TEST(CliRender, RendersAnObjWithAFramingCamera) {
  auto dir = scratch_dir();
  write_lamp_scene(dir);
  auto r = run_facerad("render '" + (dir / "lamp.obj").string() + "' -o '" + (dir / "obj.exr").string() +
                       "' --spp 2 --width 16 --height 12 -q");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Image image = read_image(dir / "obj.exr");
  EXPECT_EQ(image.width, 16);
  EXPECT_EQ(image.height, 12);
  // The framing camera looks at the mesh from the front (+z side): the lamp's front is in view.
  EXPECT_GT(*std::max_element(image.pixels.begin(), image.pixels.end()), 0.0f);
}

TEST(CliRender, BackSideOfTheLampIsBlack) {
  auto dir = scratch_dir();
  auto scene = write_lamp_scene(dir);
  // From behind (−z) the one-sided lamp shows its back: black, whatever lies behind it.
  auto r = run_facerad("render '" + scene.string() + "' -o '" + (dir / "back.exr").string() +
                       "' --spp 4 -q --camera 0,0,-5,0,0,0,0,1,0,10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Image image = read_image(dir / "back.exr");
  EXPECT_EQ(image.rgb(10, 5).maxCoeff(), 0.0f);
}

TEST(CliRender, UsageErrorsExitTwo) {
  auto dir = scratch_dir();
  auto scene = write_lamp_scene(dir);
  const std::string s = "'" + scene.string() + "'";
  struct Case {
    std::string args, expect;
  } cases[] = {
      {"render " + s, "--output"},                                          // -o is required
      {"render -o x.exr", "scene"},                                         // the scene is required
      {"render " + s + " -o " + s, "exr"},                                  // not an .exr output
      {"render " + s + " -o out.exr --method nope", "nope"},               // unknown method
      {"render " + s + " -o out.exr --spp 0", "--spp"},                    // non-positive spp
      {"render " + s + " -o out.exr --camera 1,2,3", "--camera"},          // wrong count
      {"render " + s + " -o out.exr --camera 1,2,3,4,5,6,7,8,9,x", "--camera"},
      {"render " + s + " -o out.exr --preview out.exr", "--preview"},
      {"render " + s + " -o out.exr -q -v", "--verbose"},                  // quiet and verbose
      {"compare onlyone.exr", "reference"},
  };
  for (const Case& c : cases) {
    auto r = run_facerad(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
  }
}

// fcr is the default method; --verbose prints each refinement round as it ends (JSON, the
// records --stats writes), so a long solve shows its progress and where its time goes.
TEST(CliRender, FcrIsTheDefaultAndVerbosePrintsEachRound) {
  auto dir = scratch_dir();
  auto scene = write_lamp_scene(dir);
  auto r = run_facerad("render '" + scene.string() + "' -o '" + (dir / "v.exr").string() + "' -v");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("facerad render: fcr,"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("{\"round\": 0,"), std::string::npos) << r.output;
  EXPECT_EQ(metadata_value(read_image_info(dir / "v.exr").metadata, "facerad:method"), "fcr");
  auto plain = run_facerad("render '" + scene.string() + "' -o '" + (dir / "plain.exr").string() + "'");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_EQ(plain.output.find("{\"round\""), std::string::npos) << "rounds only with --verbose\n" << plain.output;
}

TEST(CliRender, RefusesToOverwriteTheInput) {
  auto dir = scratch_dir();
  // An input that happens to be named .exr must still never be overwritten.
  write_lamp_scene(dir);
  std::filesystem::copy_file(dir / "lamp.json", dir / "scene.exr");
  std::string before = read_file(dir / "scene.exr");
  auto r = run_facerad("render '" + (dir / "scene.exr").string() + "' -o '" + (dir / "." / "scene.exr").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("refusing to overwrite"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(dir / "scene.exr"), before);
}

TEST(CliRender, RuntimeErrorsExitOneWithAMessage) {
  auto dir = scratch_dir();
  auto r = run_facerad("render '" + (dir / "missing.json").string() + "' -o '" + (dir / "o.exr").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.exr"));
  // An invalid camera override is named as such.
  auto scene = write_lamp_scene(dir);
  r = run_facerad("render '" + scene.string() + "' -o '" + (dir / "o.exr").string() + "' --camera 0,0,0,0,0,0,0,1,0,40");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--camera: look_at equals eye"), std::string::npos) << r.output;
  // Output directory that does not exist.
  r = run_facerad("render '" + scene.string() + "' -o '" + (dir / "nodir" / "o.exr").string() + "' -q --spp 1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot write"), std::string::npos) << r.output;
}

TEST(CliCompare, PrintsMetricsAndJson) {
  auto dir = scratch_dir();
  Image ref(4, 2), test(4, 2);
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    ref.pixels[i] = 1.0f + float(i);
    test.pixels[i] = 2.0f * ref.pixels[i];
  }
  write_exr(dir / "ref.exr", ref);
  write_exr(dir / "test.exr", test);
  auto r = run_facerad("compare '" + (dir / "test.exr").string() + "' '" + (dir / "ref.exr").string() + "' --json --diff '" +
                       (dir / "diff.png").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  // t = 2r: relative RMSE exactly 1, every ratio of means 2, max error = max r = 24.
  EXPECT_NEAR(j["relative_rmse"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["ratio_of_means"][1].get<double>(), 2.0, 1e-9);
  EXPECT_NEAR(j["max_abs_error"].get<double>(), 24.0, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir / "diff.png"));
  auto text = run_facerad("compare '" + (dir / "test.exr").string() + "' '" + (dir / "ref.exr").string() + "'");
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("relative RMSE:      1"), std::string::npos) << text.output;
}

TEST(CliCompare, ErrorsAreNamed) {
  auto dir = scratch_dir();
  write_exr(dir / "a.exr", Image(4, 4));
  write_exr(dir / "b.exr", Image(4, 3));
  auto r = run_facerad("compare '" + (dir / "a.exr").string() + "' '" + (dir / "b.exr").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("different sizes"), std::string::npos) << r.output;
  r = run_facerad("compare '" + (dir / "a.exr").string() + "' '" + (dir / "nothere.exr").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("nothere.exr"), std::string::npos) << r.output;
  r = run_facerad("compare '" + (dir / "a.exr").string() + "' '" + (dir / "a.exr").string() + "' --diff '" +
                  (dir / "a.exr").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("refusing to overwrite"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace facerad::test
