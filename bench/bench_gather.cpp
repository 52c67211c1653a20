// Final gather speed: the Cornell box at 512×512, 1 sample per pixel, 1 visibility ray per link
// (time after the solve, primary and visibility rays/s), then a lit room (4 × 4 × 3 m, ceiling
// light) with a bumpy procedural statue of N triangles (default 1M) at 1920×1080, and any further
// scene file given, also at 1920×1080. With --images DIR it also writes the 256×256 side-by-side
// pictures (DIR/cornell-{pathtraced,gather,smooth,flat}.png: 1024 spp reference, 16 pixel
// samples each).
//   build/bench/bench_gather [--images DIR] [--statue N | --no-statue] [--share S] [--roulette R] [--trust]
//                            [--size WxH] [--repeat N] [--compare] [extra_scene ...]
// --repeat N: the gather's wall and CPU time are the median of N runs after one solve.
// --compare: also time the single-ray gather (GatherOptions::packet_rays off), interleaved.
// --size WxH: the resolution of the statue room and the extra scenes (default 1920x1080).
// --share S: GatherOptions::traced_share (0 = re-evaluate every link, the slow exact gather).
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/final_gather.h"
#include "render/image_io.h"
#include "render/path_tracer.h"
#include "render/smooth_display.h"
#include "render/solution_display.h"
#include "scene/mesh_topology.h"
#include "scene/procedural_mesh.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"
#include "lit_room_scene.h"

using namespace facerad;
using facerad::bench::lit_room;

namespace {

float g_share = GatherOptions{}.traced_share;
float g_roulette = GatherOptions{}.roulette_share;
bool g_trust = false;
int g_repeat = 1;
bool g_compare = false;

void bench_scene(Scene scene, int width, int height, const char* images) {
  Timer timer;
  RayScene rays(scene.mesh);
  ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  const double prep = timer.seconds();
  timer.reset();
  FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, FcrOptions{});
  const double solve = timer.seconds();
  Camera camera = scene.camera_or_framing();
  camera.width = width;
  camera.height = height;
  GatherOptions options;
  options.trust_unoccluded_links = g_trust;
  options.traced_share = g_share;
  options.roulette_share = g_roulette;
  GatherStats stats;
  // The median of g_repeat gathers (wall and CPU each), so one run disturbed by other jobs on
  // the machine does not decide the figure.
  std::vector<double> walls, cpus, single_walls, single_cpus;
  for (int run = 0; run < std::max(1, g_repeat); ++run) {
    // --compare: single-ray gathers interleaved with the packet ones, under the same load.
    for (int packets = g_compare ? 0 : 1; packets < 2; ++packets) {
      options.packet_rays = packets == 1;
      timer.reset();
      const std::clock_t cpu_start = std::clock();  // process CPU time, all threads: honest under load
      Image image = render_gather(scene, rays, camera, result, options, &stats);
      (packets ? walls : single_walls).push_back(timer.seconds());
      (packets ? cpus : single_cpus).push_back(double(std::clock() - cpu_start) / CLOCKS_PER_SEC);
    }
  }
  if (g_compare) {
    std::sort(single_walls.begin(), single_walls.end());
    std::sort(single_cpus.begin(), single_cpus.end());
    std::printf("  single rays (GatherOptions::packet_rays off), median of %zu: %.3f s wall, %.3f s CPU\n",
                single_walls.size(), single_walls[single_walls.size() / 2], single_cpus[single_cpus.size() / 2]);
  }
  std::sort(walls.begin(), walls.end());
  std::sort(cpus.begin(), cpus.end());
  const double gather = walls[walls.size() / 2];
  const double gather_cpu = cpus[cpus.size() / 2];
  std::printf("%s: %zu triangles, bvh+cluster %.2f s, solve %.2f s (%zu elements, %zu links: %zu traced, %zu folded "
              "at share %g, roulette %g%s)\n",
              scene.path.c_str(), scene.mesh.triangle_count(), prep, solve, result.hierarchy.element_count(),
              result.links.size(), stats.traced_links, stats.folded_links, double(g_share), double(g_roulette),
              g_trust ? ", V=1 links trusted" : "");
  std::printf("  gather %dx%d 1 spp 1 ray/link, median of %zu: %.3f s wall, %.3f s CPU (last run: setup %.3f s, "
              "pixels %.3f s); %.2f M primary rays/s, %.2f M visibility rays/s wall (%.1f per pixel); "
              "per CPU-second: %.2f M primary + visibility rays\n",
              width, height, walls.size(), gather, gather_cpu, stats.setup_seconds, stats.render_seconds,
              1e-6 * double(stats.primary_rays) / stats.render_seconds,
              1e-6 * double(stats.visibility_rays) / stats.render_seconds,
              double(stats.visibility_rays) / double(stats.primary_rays),
              1e-6 * double(stats.primary_rays + stats.visibility_rays) / gather_cpu);
  std::fflush(stdout);
  if (!images) return;
  camera.width = camera.height = 256;
  PathTraceOptions pt;
  pt.samples_per_pixel = 1024;
  pt.progress = false;
  const std::string dir = images;
  write_png(dir + "/cornell-pathtraced.png", render_path_traced(scene, rays, camera, pt));
  GatherOptions g;
  g.pixel_samples = 16;
  g.rays_per_link = 4;
  write_png(dir + "/cornell-gather.png", render_gather(scene, rays, camera, result, g));
  write_png(dir + "/cornell-smooth.png", render_smooth(scene, rays, camera, result, 16));
  write_png(dir + "/cornell-flat.png", render_flat_elements(scene, rays, camera, result, 16));
  std::printf("  wrote %s/cornell-{pathtraced,gather,smooth,flat}.png\n", dir.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const char* images = nullptr;
  size_t statue = 1000000;
  int width = 1920, height = 1080;
  std::vector<std::string> extra;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--images") && i + 1 < argc) images = argv[++i];
    else if (!std::strcmp(argv[i], "--statue") && i + 1 < argc) statue = size_t(std::atoll(argv[++i]));
    else if (!std::strcmp(argv[i], "--no-statue")) statue = 0;
    else if (!std::strcmp(argv[i], "--share") && i + 1 < argc) g_share = float(std::atof(argv[++i]));
    else if (!std::strcmp(argv[i], "--roulette") && i + 1 < argc) g_roulette = float(std::atof(argv[++i]));
    else if (!std::strcmp(argv[i], "--trust")) g_trust = true;
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) g_repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--compare")) g_compare = true;
    else if (!std::strcmp(argv[i], "--size") && i + 1 < argc) std::sscanf(argv[++i], "%dx%d", &width, &height);
    else extra.push_back(argv[i]);
  }
  bench_scene(load_scene(std::string(FACERAD_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json"), 512, 512, images);
  if (statue > 0) bench_scene(lit_room(statue), width, height, nullptr);
  for (const std::string& path : extra) bench_scene(load_scene(path), width, height, nullptr);
  return 0;
}
