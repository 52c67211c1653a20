// Face cluster radiosity figures: the Cornell box solve time (goal ≤ 0.5 s), and a lit room with
// a closed bumpy sphere of N triangles vs the same room with a 30k-triangle sphere (goal: solve
// time within 2×, the paper's sub-linear claim), plus visibility rays/s.
//
//   bench_fcr [big_triangles=1000000] [error=2e-4]
//   bench_fcr --scene SCENE|lit:N [error=2e-4]    one scene, with a census of its final links
//
// The census answers "what does the solution touch?": final links by the kind of their receiver
// and source (volume, cluster, triangle, sub-triangle) and by the part of the scene the receiver
// lies in (the object of its first face), and the elements materialised per kind and depth. A
// solution that is sub-linear in the input keeps these flat as an object's tessellation grows.
//
// Each scene also prints its solve's CPU seconds (all threads; on the shared machine the wall
// time moves with the load, 1.3-3.6 for the same ratio in one window), the solver's phases (wall)
// and its rays by cause (FcrResult::visibility_rays). Measured at f2cbffe against c998c10
// (worktrees, interleaved, load 5-17, medians of 3), solve CPU-s: Cornell 0.736 -> 0.608 (4.19M
// -> 2.83M rays), lit room 30k 2.70 -> 2.34 (12.83M -> 7.75M), 1M 5.90 -> 5.16 (12.92M -> 7.84M);
// ratio 1M/30k 2.11 -> 2.20. The ratio rises as rays fall: the 1M room's extra is not its rays'
// number but the element hierarchy over 1M faces (phase "hierarchy" 1.58 s vs 0.04 s wall, load
// ~6) and each ray's cost in the bigger BVH (1.47 vs 2.55 M rays/s wall in refine), so with
// R rays the ratio is (H₁ + c₁R)/(H₀ + c₀R): toward c₁/c₀ ≈ 1.7 for many rays, toward H₁/H₀ for few.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <sys/resource.h>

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

// CPU seconds (user + system) of this process, all threads: on the shared machine, where the
// wall time of a solve moves with the load, its CPU time does not (much).
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Figures {
  double cluster_s = 0, solve_s = 0, refine_s = 0;
  double solve_cpu_s = 0;  // user + system CPU seconds of the solve, all threads
  size_t triangles = 0, links = 0, elements = 0, rays = 0;
  FcrVisibilityRays by_cause;
  std::vector<std::pair<std::string, double>> phases;  // the solver's phase wall seconds
};

const char* kind_name(ElementKind k) {
  switch (k) {
    case ElementKind::kVolume: return "volume";
    case ElementKind::kCluster: return "cluster";
    case ElementKind::kTriangle: return "triangle";
    case ElementKind::kSubTriangle: return "subtri";
  }
  return "?";
}

void print_census(const Scene& scene, const FcrResult& r) {
  const ElementHierarchy& h = r.hierarchy;
  const size_t n = h.element_count();
  std::vector<uint16_t> depth(n, 0);
  for (size_t e = 1; e < n; ++e) depth[e] = uint16_t(depth[h.parent[e]] + 1);  // parents precede children
  auto object_of = [&](uint32_t e) -> std::string {
    const uint32_t f = h.face_order[h.first_face[e]];
    if (h.kind[e] == ElementKind::kVolume) return "(volume)";
    return scene.objects[scene.mesh.object[f]].name;
  };
  std::map<std::pair<int, int>, size_t> by_kind;
  std::map<std::string, std::array<size_t, 4>> by_object;  // receiver object -> receiver kind counts
  std::map<std::string, size_t> source_object;
  for (const Link& l : r.links) {
    ++by_kind[{int(h.kind[l.receiver]), int(h.kind[l.source])}];
    ++by_object[object_of(l.receiver)][int(h.kind[l.receiver])];
    ++source_object[object_of(l.source)];
  }
  std::printf("  final links by receiver kind <- source kind:\n");
  for (const auto& [k, count] : by_kind)
    std::printf("    %-9s <- %-9s %9zu\n", kind_name(ElementKind(k.first)), kind_name(ElementKind(k.second)), count);
  std::printf("  final links by receiver object (volume/cluster/triangle/subtri receivers) and as sources:\n");
  for (const auto& [name, c] : by_object)
    std::printf("    %-14s %8zu %8zu %8zu %8zu   as source %8zu\n", name.c_str(), c[0], c[1], c[2], c[3],
                source_object[name]);
  // Area-weighted mean radiosity (luminance) per object: what a change of the oracle does to the
  // picture, object by object.
  std::map<std::string, std::pair<double, double>> radiosity;  // object -> (Σ A·B, Σ A)
  for (size_t f = 0; f < scene.mesh.triangle_count(); ++f) {
    auto& [ab, a] = radiosity[scene.objects[scene.mesh.object[f]].name];
    ab += double(h.face_area_m2[f]) * luminance(r.solution.radiosity[f]);
    a += double(h.face_area_m2[f]);
  }
  std::printf("  mean radiosity B per object (W/m², luminance):");
  for (const auto& [name, v] : radiosity) std::printf(" %s %.4g", name.c_str(), v.second > 0 ? v.first / v.second : 0.0);
  std::printf("\n");
  std::map<std::pair<int, int>, size_t> elements;  // (kind, depth)
  std::map<std::string, std::array<size_t, 4>> elements_by_object;
  for (size_t e = 0; e < n; ++e) {
    ++elements[{int(h.kind[e]), depth[e]}];
    ++elements_by_object[object_of(uint32_t(e))][int(h.kind[e])];
  }
  std::printf("  elements by object (volume/cluster/triangle/subtri):\n");
  for (const auto& [name, c] : elements_by_object)
    std::printf("    %-14s %8zu %8zu %8zu %8zu\n", name.c_str(), c[0], c[1], c[2], c[3]);
  std::printf("  elements by kind: depth histogram (depth:count)\n");
  int last_kind = -1;
  for (const auto& [k, count] : elements) {
    if (k.first != last_kind) std::printf("%s    %-9s", last_kind < 0 ? "" : "\n", kind_name(ElementKind(k.first)));
    last_kind = k.first;
    std::printf(" %d:%zu", k.second, count);
  }
  std::printf("\n");
}

Figures run(const Scene& scene, double error, bool census = false) {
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
  const double cpu0 = cpu_seconds();
  FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  f.solve_s = t.seconds();
  f.solve_cpu_s = cpu_seconds() - cpu0;
  const RadiositySolution& s = r.solution;
  for (const auto& [name, seconds] : s.stats.phase_seconds)
    if (name == "refine") f.refine_s = seconds;
  f.links = s.stats.links;
  f.elements = s.stats.elements;
  f.rays = s.stats.rays;
  f.by_cause = r.visibility_rays;
  f.phases = s.stats.phase_seconds;
  if (census) {
    for (const std::string& round : s.stats.rounds_json) std::printf("  %s\n", round.c_str());
    print_census(scene, r);
  }
  return f;
}

void print(const char* label, const Figures& f) {
  std::printf("%-22s %9zu triangles: cluster %.3f s, solve %.3f s (refine %.3f s), %zu links, %zu elements, "
              "%.2f M rays, %.2f M rays/s in refine\n",
              label, f.triangles, f.cluster_s, f.solve_s, f.refine_s, f.links, f.elements, f.rays / 1e6,
              f.refine_s > 0 ? f.rays / 1e6 / f.refine_s : 0.0);
  std::printf("%-22s solve %.3f CPU-s; phases (wall):", "", f.solve_cpu_s);
  for (const auto& [name, seconds] : f.phases) std::printf(" %s %.3f s", name.c_str(), seconds);
  std::printf("\n");
  std::printf("%-22s rays by cause: links' own V %.2f M, near-contact probes not kept %.2f M, near-end tests %.2f M\n",
              "", f.by_cause.link / 1e6, f.by_cause.probe / 1e6, f.by_cause.near_end / 1e6);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 && std::string(argv[1]) == "--scene") {
    const std::string which = argv[2];
    const double error = argc > 3 ? std::atof(argv[3]) : FcrOptions{}.error;
    const Scene scene = which.rfind("lit:", 0) == 0 ? lit_room(size_t(std::atoll(which.c_str() + 4))) : load_scene(which);
    print(which.c_str(), run(scene, error, /*census=*/true));
    return 0;
  }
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
  std::printf("  solve CPU-s ratio big/30k = %.2f\n", large.solve_cpu_s / small.solve_cpu_s);
  std::printf("  solve time ratio big/30k = %.2f (goal <= 2): %s\n", ratio, ratio <= 2.0 ? "met" : "NOT met");
  return 0;
}
