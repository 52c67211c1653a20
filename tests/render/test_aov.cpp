// AOV layers of `facerad render --method fcr --aov ...`: present, of the image's size, and the
// cluster ids the same partition as `facerad cluster -k K --ids` (one piece of code); the path
// tracer's variance layer.
#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "render/image_io.h"
#include "render/path_tracer.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "test_support.h"

namespace facerad::test {
namespace {

TEST(Aov, LayersPresentSizedAndClusterIdsMatchTheClusterCommand) {
  const auto dir = scratch_dir();
  const std::string scene = (source_dir() / "scenes/cornell-box/cornell-box.json").string();
  const std::string exr = (dir / "aov.exr").string(), ids = (dir / "ids.txt").string();
  CommandResult r = run_facerad("render " + scene + " --method fcr --error 4e-3 --display flat -q --width 40 --height 30 "
                                "--aov albedo,normal,depth,element,cluster,links --aov-clusters 5 -o " + exr);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ImageFileInfo info = read_image_info(exr);
  EXPECT_EQ(info.width, 40);
  EXPECT_EQ(info.height, 30);
  for (const char* c : {"albedo.R", "albedo.G", "albedo.B", "normal.X", "normal.Y", "normal.Z", "depth.Z", "element.id",
                        "cluster.id", "cluster.R", "cluster.G", "cluster.B", "links.count"})
    EXPECT_NE(std::find(info.channel_names.begin(), info.channel_names.end(), c), info.channel_names.end()) << c;

  r = run_facerad("cluster " + scene + " -k 5 --ids " + ids);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::set<long> cluster_ids;
  std::istringstream in(read_file(ids));
  for (long id; in >> id;) cluster_ids.insert(id);
  const Image cluster = read_image_channels(exr, {"cluster.id"});
  std::set<long> seen;
  for (float v : cluster.pixels)
    if (v >= 0) seen.insert(long(v));
  // Every id in the picture is one of the partition's, and the visible surfaces show several.
  for (long id : seen) EXPECT_TRUE(cluster_ids.count(id)) << id;
  EXPECT_GE(seen.size(), 3u);
  const Image links = read_image_channels(exr, {"links.count"});
  float most = 0;
  for (float v : links.pixels) most = std::max(most, v);
  EXPECT_GT(most, 0.0f);  // the visible surfaces receive links
}

// `render --method pathtrace --aov variance`: the layer is the path tracer's per-pixel variance
// (path_tracer.h, tested against independent seeds in test_path_tracer_variance.cpp) bit for bit,
// not, say, its square root; and the command refuses what it could not write honestly.
TEST(Aov, PathTracerWritesItsPixelVarianceAndRefusesWhatItCannotWrite) {
  const auto dir = scratch_dir();
  const std::string scene_path = (source_dir() / "scenes/cornell-box/cornell-box.json").string();
  const std::string exr = (dir / "pt.exr").string();
  const std::string common = "render " + scene_path + " --method pathtrace -q --width 16 --height 12 --seed 5 ";
  CommandResult r = run_facerad(common + "--spp 8 --aov variance -o " + exr);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Image written = read_image_channels(exr, {"variance.R", "variance.G", "variance.B", "variance.grey"});

  const Scene scene = load_scene(scene_path);
  RayScene rays(scene.mesh);
  Camera camera = scene.camera_or_framing();
  camera.width = 16;
  camera.height = 12;
  PathTraceOptions options;
  options.samples_per_pixel = 8;
  options.seed = 5;
  options.progress = false;
  options.variance = true;
  const PathTraceResult expected = path_trace(scene, rays, camera, options);
  ASSERT_EQ(written.pixels.size(), expected.variance.pixels.size());
  size_t positive = 0;
  for (size_t i = 0; i < written.pixels.size(); ++i) {
    ASSERT_EQ(written.pixels[i], expected.variance.pixels[i]) << i;
    positive += written.pixels[i] > 0.0f;
  }
  EXPECT_GT(positive, written.pixels.size() / 2);  // the box is noisy at 8 samples
  // Beside it, each pixel's largest sample / N (path_tracer.h), bit for bit too.
  const Image largest = read_image_channels(exr, {"largest.grey"});
  ASSERT_EQ(largest.pixels.size(), expected.largest_sample.pixels.size());
  for (size_t i = 0; i < largest.pixels.size(); ++i) ASSERT_EQ(largest.pixels[i], expected.largest_sample.pixels[i]) << i;

  // Variance is the path tracer's; fcr's layers are not; one sample has no spread; half floats
  // would round typical variances away.
  for (const std::string& bad : {std::string("render ") + scene_path + " --method fcr -q --aov variance -o " + exr,
                                 common + "--spp 8 --aov albedo -o " + exr,
                                 common + "--spp 1 --aov variance -o " + exr,
                                 common + "--spp 8 --aov variance --half -o " + exr}) {
    r = run_facerad(bad);
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.output.find("--aov"), std::string::npos) << bad << ": " << r.output;
  }
}

}  // namespace
}  // namespace facerad::test
