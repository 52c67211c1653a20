// Face cluster radiosity figures: the Cornell box solve time (goal ≤ 0.5 s), and a lit room with
// a closed bumpy sphere of N triangles vs the same room with a 30k-triangle sphere (goal: solve
// time within 2×, the paper's sub-linear claim), plus visibility rays/s.
//
//   bench_fcr [big_triangles=1000000] [error=2e-4]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "scene/procedural_mesh.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"
#include "lit_room_scene.h"

using namespace facerad;
using facerad::bench::lit_room;

namespace {

struct Figures {
  double cluster_s = 0, solve_s = 0, refine_s = 0;
  size_t triangles = 0, links = 0, elements = 0, rays = 0;
};

Figures run(const Scene& scene, double error) {
  Figures f;
  f.triangles = scene.mesh.triangle_count();
  RayScene rays(scene.mesh);
  Timer t;
  const MeshTopology topology = build_topology(scene.mesh);
  const ClusterTree tree = build_cluster_tree(scene.mesh, topology);
  f.cluster_s = t.seconds();
  FcrOptions options;
  options.error = error;
  t.reset();
  RadiositySolution s = solve_face_cluster_radiosity(scene, tree, rays, options);
  f.solve_s = t.seconds();
  for (const auto& [name, seconds] : s.stats.phase_seconds)
    if (name == "refine") f.refine_s = seconds;
  f.links = s.stats.links;
  f.elements = s.stats.elements;
  f.rays = s.stats.rays;
  return f;
}

void print(const char* label, const Figures& f) {
  std::printf("%-22s %9zu triangles: cluster %.3f s, solve %.3f s (refine %.3f s), %zu links, %zu elements, "
              "%.2f M rays, %.2f M rays/s in refine\n",
              label, f.triangles, f.cluster_s, f.solve_s, f.refine_s, f.links, f.elements, f.rays / 1e6,
              f.refine_s > 0 ? f.rays / 1e6 / f.refine_s : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  const size_t big = argc > 1 ? size_t(std::atoll(argv[1])) : 1000000;
  const double error = argc > 2 ? std::atof(argv[2]) : FcrOptions{}.error;
  const Scene cornell = load_scene(std::string(FACERAD_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json");
  const Figures c = run(cornell, error);
  print("cornell box", c);
  std::printf("  goal: solve <= 0.5 s: %s\n", c.solve_s <= 0.5 ? "met" : "NOT met");
  const Figures small = run(lit_room(30000), error);
  print("lit room, 30k sphere", small);
  const Figures large = run(lit_room(big), error);
  print("lit room, big sphere", large);
  const double ratio = large.solve_s / small.solve_s;
  std::printf("  solve time ratio big/30k = %.2f (goal <= 2): %s\n", ratio, ratio <= 2.0 ? "met" : "NOT met");
  return 0;
}
