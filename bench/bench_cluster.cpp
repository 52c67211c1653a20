// Face clustering at scale: a generated ~1M-triangle displaced subdivided sphere (and every mesh
// found in ../shared/meshes). Prints the time of each phase, faces per second, peak memory, the
// contraction counters, the heap comparison (lazy vs indexed) and OBB tightness.
//   build/bench/bench_cluster [--levels 8] [--geodesic F] [--skip-shared] [--heap-compare]
//                             [--face-order original|shuffle|spatial] [--queue bucket|heap] [--distances]
//                             [--no-prefault] [--compare-queues R] [--compare-prefault R] [--geometry-rounds R]
// --queue picks the lazy contraction's priority queue: the bucketed queue (default) or LazyHeap.
// --distances replays the formations and prints how far apart in the greedy order contractions
// touching the same clusters lie (print_contraction_distances: what a speculative parallel
// contraction could overlap).
// --compare-queues R times the contraction alone with each queue, R rounds interleaved, and exits;
// --compare-prefault R the same with ClusterOptions::prefault_pages off and on (with --geodesic F on
// that sphere instead of the displaced one). --no-prefault: the contraction faults its own pages.
// --geometry-rounds R times the node geometry pass alone (planes, frames, boxes) R times on one
// contracted tree, and exits.
// --face-order renumbers the generated sphere's triangles first (how much the contraction's speed
// depends on the memory locality of the input's face order; the sphere's own order is its
// subdivision order, already spatially coherent): a random shuffle, or meshoptimizer's spatial
// sort (meshopt_spatialSortTriangles). The hierarchy is then that of another numbering (another hash).
// --geodesic F adds a bumpy geodesic sphere of 20·F² triangles (F = 224: 1,003,520, the issue's
// "1M"). Peak RSS is reset before each mesh (/proc/self/clear_refs), so every mesh reports its
// own peak: everything the process holds at that moment (earlier meshes' leftovers included, so
// for a clean figure run one mesh alone, e.g. --levels 0 --geodesic 224 --skip-shared).
//
// Phase breakdown at 71f9421 (1.31M-triangle sphere, `bench_cluster --skip-shared`, CPU-s
// medians of 3 runs, machine shared at load 7-10, so every figure is inflated by the neighbours'
// cache pressure): init 1.16 (dual graph 0.23, slot arrays 0.13, initial costs 0.64, heap build
// 0.17; all TBB-parallel) | contraction 2.96 (sequential) | tree link arrays 0.09 | face order
// 0.035 | node geometry 2.09 (parallel; 1.82-2.27, --geometry-rounds gives 1.57-1.98). Peak 294
// bytes/face. The contraction alone (--compare-queues 3, same window): 2.37 min, 2.80 median.
// The sequential contraction is the floor: counting the parallel phases at half their CPU-s it is
// 63% of the build's wall (2.96 of 4.7 s here; of the ~3.1 s idle estimate that is ~1.95 s), so
// with every other phase hidden on the second core it alone is about the 2 s. And the
// contraction's working memory (290 bytes/face at its end) leaves no room to overlap the node
// geometry's arrays (76 bytes per node, 152 per face) with it under the 300 bytes/face cap.
// At 670e8c5 (the initial run's edges prefetched 8 keys ahead, the merge's sums before the
// adjacency walk): contraction alone (--compare-queues 1, bucket queue, 8 runs A/B interleaved,
// load 3.6-7.7) median 2.51 -> 2.31 CPU-s (min 2.23 -> 1.95), same hash; one full run each
// (load ~2.5) 2.55 -> 2.52, i.e. within that run's noise. Peak 294 bytes/face both. Where the
// loop's time goes (perf, cpu-clock): per merge ~5 lower bounds, ~4 queue pushes and only 0.5
// exact evaluations (0.66M in the loop, 1.97M initial), so the eigen-solve is not the cost;
// the stalls are the edge records of surfacing keys, the adjacency walk's chained edge misses and
// leaves' index triple -> corners (leaf_sums), and first-touch page faults of the sums pool.
// Session 11 (c998c10, issue 3's 1M figure: --levels 0 --geodesic 224, 1,003,520 triangles, load
// 6-10): CPU-s init 0.62-0.79 (parallel) | contraction 1.18-1.28 | tree arrays 0.05 | face order
// 0.02, node geometry 0.94-1.04 (parallel); so ~0.31 + 1.22 + 0.05 + 0.49 = ~2.07 s wall if the
// parallel phases scaled to 2 cores on an idle machine. Peak 296 bytes/face (set in the node
// geometry pass; 281 at the contraction's end). perf (cpu-clock, 2 kHz) of the contraction's
// samples: the merge (adjacency walk, marking, relinking, sums, bounds) 42%, the queue loop
// (surfacing keys' edge records: the top-of-loop load of le.cost is most of it) 22%, exact costs
// when a bound surfaces (edge_cost_now: its floors, sums and leaf corners, then the eigenvector)
// 17%, the kernel zeroing first-touched pages (clear_page_erms: the sums pool and the formations)
// 12.6%, min_eigenvalue_lower_bound 3.4%. The page zeroing now runs on the idle second core
// (PagePrefaulter, ClusterOptions::prefault_pages): --compare-prefault 5, same process, load ~6:
// the contraction's thread median 1.237 -> 1.161 CPU-s (min 1.173 -> 1.100), same hash; its
// faults left the contraction's samples (274 -> 8 of ~2000), peak at the contraction's end
// 281 -> 283-284 bytes/face (the look-ahead), overall peak 296 unchanged.
// After ad7244c..ea640aa (prefaulting, run keys' floors and sums prefetched, float_below without
// libm, working arrays populated on both cores, walk hints in the sums records), A/B against
// c998c10 in a worktree, alternating, same window (load 8-11; /tmp/contract/ab_full.sh, medians):
//   1M geodesic (4 pairs): contraction CPU-s 1.35 -> 1.22 on its own thread (1.25 process, the
//     helper's page zeroing included); init 0.68 -> 0.66, boxes 0.99 -> 0.97 CPU-s;
//   1.31M displaced (3 pairs): 1.74 -> 1.55 (1.70 process); init 0.86 -> 0.89, boxes 1.34 -> 1.32.
// Hierarchy and node geometry hashes unchanged on both, peaks 296 / 294 bytes/face. As an idle
// estimate for the 1M figure (parallel phases at half their CPU-s): 0.33 + 1.22 + 0.04 + 0.49 =
// ~2.1 s, against ~2.25 s for c998c10 from the same window's figures: the 2 s goal is not yet
// shown met, and wall under this load (7-10 s for both) cannot show it.
#include <meshoptimizer.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>

#include "../tests/cluster/test_meshes.h"
#include "cluster/cluster_boxes.h"
#include "cluster/face_clustering.h"
#include "cluster/node_geometry.h"
#include "cluster/partition_quality.h"
#include "scene/mesh_topology.h"
#include "scene/procedural_mesh.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"

using namespace facerad;

namespace {

double process_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// FNV-1a over the merge order and the costs: equal hashes mean the same hierarchy bit for bit
// (how an optimisation that must not change the result is checked against the previous build).
uint64_t hierarchy_hash(const ClusterTree& tree) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* data, size_t bytes) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  mix(tree.children.data(), tree.children.size() * sizeof(tree.children[0]));
  mix(tree.cost.data(), tree.cost.size() * sizeof(float));
  return h;
}

// FNV-1a over everything the node geometry pass writes (areas, planes, normals, fit errors, boxes):
// equal hashes mean a change to that pass left every stored value bit for bit as it was.
uint64_t geometry_hash(const ClusterTree& tree) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const auto& v) {
    const unsigned char* p = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < v.size() * sizeof(v[0]); ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  mix(tree.area);
  mix(tree.plane_normal);
  mix(tree.plane_d);
  mix(tree.mean_normal);
  mix(tree.fit_error);
  mix(tree.obb);
  mix(tree.aabb);
  return h;
}

// The heap bytes the tree's arrays hold.
double tree_bytes(const ClusterTree& t) {
  auto bytes = [](const auto& v) { return double(v.capacity() * sizeof(v[0])); };
  return bytes(t.parent) + bytes(t.children) + bytes(t.cost) + bytes(t.area) + bytes(t.perimeter) +
         bytes(t.plane_normal) + bytes(t.plane_d) + bytes(t.mean_normal) + bytes(t.obb) + bytes(t.aabb) +
         bytes(t.fit_error) + bytes(t.first_face) + bytes(t.face_total) + bytes(t.face_order) + bytes(t.roots);
}

// Resets the kernel's peak-RSS mark (VmHWM) to the current RSS (Linux ≥ 4.0; harmless if refused).
void reset_peak_memory() {
  if (FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}

// The mesh's triangles in another order (only the index triples: the generated sphere has one
// material and object, and its source_face stays the identity).
void reorder_faces(TriangleMesh& mesh, const std::string& order) {
  if (order == "original") return;
  std::vector<uint32_t> indices(mesh.indices.size());
  if (order == "shuffle") {
    std::vector<uint32_t> perm(mesh.triangle_count());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(12345));
    for (size_t t = 0; t < perm.size(); ++t)
      for (int k = 0; k < 3; ++k) indices[3 * t + k] = mesh.indices[3 * size_t(perm[t]) + k];
  } else if (order == "spatial") {
    meshopt_spatialSortTriangles(indices.data(), mesh.indices.data(), mesh.indices.size(), mesh.positions[0].data(),
                                 mesh.positions.size(), sizeof(Vec3f));
  } else {
    std::fprintf(stderr, "--face-order: unknown order '%s' (original, shuffle, spatial)\n", order.c_str());
    std::exit(2);
  }
  mesh.indices.swap(indices);
}

// How far apart in the greedy order do contractions that touch the same clusters lie? (The figure
// behind a speculative parallel contraction that keeps the hierarchy bit for bit: a second thread
// may do contraction s + 1 while s runs only if the two touch disjoint clusters.) Replays the
// formations: contraction s touches its two clusters and every cluster adjacent to either (the
// slots whose records or edges it reads or writes, conservatively); its distance is s minus the
// last contraction that touched one of those clusters (1: the previous one). Prints the share of
// contractions at distance 1, 2, ..., 7 and >= 8.
void print_contraction_distances(const ClusterTree& tree, const MeshTopology& topology) {
  const uint32_t n = tree.face_count;
  const size_t nodes = tree.node_count();
  if (nodes <= n) return;
  // Each live cluster's neighbours as node ids, stale ones resolved by climbing to the ancestor
  // formed before the current step (parents have larger ids than their children).
  std::vector<std::vector<uint32_t>> neighbours(nodes);
  for (uint32_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t e = topology.face_edges[3 * size_t(t) + k];
      if (e == kInvalidIndex || topology.edge_face_count(e) != 2) continue;  // as the dual graph
      const uint32_t* f = &topology.edge_faces[topology.edge_face_offsets[e]];
      const uint32_t other = f[0] == t ? f[1] : f[0];
      if (other != t) neighbours[t].push_back(other);
    }
  std::vector<uint32_t> last_touch(nodes, kInvalidIndex), seen(nodes, kInvalidIndex), touched;
  size_t histogram[9] = {};
  for (uint32_t node = n; node < nodes; ++node) {
    const uint32_t s = node - n;
    auto current = [&](uint32_t y) {
      while (tree.parent[y] != kInvalidIndex && tree.parent[y] < node) y = tree.parent[y];
      return y;
    };
    const auto [c0, c1] = tree.children[node];
    touched.assign({c0, c1});
    seen[c0] = seen[c1] = s;
    std::vector<uint32_t> merged;
    for (uint32_t c : {c0, c1}) {
      for (uint32_t y : neighbours[c]) {
        const uint32_t r = current(y);
        if (seen[r] == s) continue;
        seen[r] = s;
        merged.push_back(r);
        touched.push_back(r);
      }
      std::vector<uint32_t>().swap(neighbours[c]);
    }
    neighbours[node] = std::move(merged);
    uint32_t distance = 8;
    for (uint32_t z : touched)
      if (last_touch[z] != kInvalidIndex) distance = std::min(distance, s - last_touch[z]);
    for (uint32_t z : touched) last_touch[z] = s;
    last_touch[node] = s;
    ++histogram[distance];
  }
  const double total = double(nodes - n);
  std::printf("  contractions touching a cluster the k-th previous one touched (k = 1..7, >= 8 or never):");
  for (int k = 1; k <= 8; ++k) std::printf(" %.4f", histogram[k] / total);
  std::printf("\n");
}

void run(const std::string& name, const TriangleMesh& mesh, const ClusterOptions& options, bool tightness,
         bool distances = false) {
  reset_peak_memory();
  size_t memory_before = peak_memory_bytes();
  Timer timer;
  MeshTopology topology = build_topology(mesh);
  double topology_seconds = timer.seconds();
  ClusterStats stats;
  timer.reset();
  ClusterTree tree = build_cluster_tree(mesh, topology, options, &stats);
  double total = timer.seconds();
  size_t memory_after = peak_memory_bytes();
  const double n = double(mesh.triangle_count());
  std::printf("%s: %zu triangles, %zu dual edges, %zu trees, heap %s\n", name.c_str(), mesh.triangle_count(),
              stats.dual_edges, stats.roots, options.heap == ClusterOptions::Heap::kIndexed ? "indexed"
              : options.bucket_queue                        ? "lazy (bucket queue)"
                                                            : "lazy (8-ary heap)");
  std::printf("  topology %.3f s | init %.3f s, clustering %.3f s, boxes %.3f s = hierarchy %.3f s (%.2f M faces/s)\n",
              topology_seconds, stats.init_seconds, stats.clustering_seconds, stats.boxes_seconds, total,
              n / total * 1e-6);
  double cpu = stats.init_cpu_seconds + stats.clustering_cpu_seconds + stats.tree_arrays_cpu_seconds + stats.boxes_cpu_seconds;
  std::printf("  CPU time (all threads): init %.3f s, clustering %.3f s, boxes %.3f s (+ tree arrays) = %.3f s (%.2f M faces per CPU-s)\n",
              stats.init_cpu_seconds, stats.clustering_cpu_seconds, stats.boxes_cpu_seconds, cpu, n / cpu * 1e-6);
  std::printf("  contraction thread alone %.3f CPU-s (page prefaulting %s)\n", stats.clustering_thread_cpu_seconds,
              options.prefault_pages ? "on a helper thread" : "off");
  std::printf("  CPU split: dual graph %.3f, slot arrays %.3f, initial costs %.3f, heap build %.3f | contraction %.3f | "
              "tree link arrays %.3f | face order %.3f, node geometry (planes, frames, boxes) %.3f s\n",
              stats.dual_graph_cpu_seconds, stats.slots_cpu_seconds, stats.initial_costs_cpu_seconds,
              stats.heap_build_cpu_seconds, stats.clustering_cpu_seconds, stats.tree_arrays_cpu_seconds,
              stats.face_order_cpu_seconds, stats.node_geometry_cpu_seconds);
  std::printf("  peak RSS %.0f MB = %.0f bytes/face (before topology+clustering: %.0f MB; the peak above that: %.0f "
              "bytes/face)\n",
              memory_after / 1e6, memory_after / n, memory_before / 1e6, (double(memory_after) - double(memory_before)) / n);
  std::printf("  peak RSS up to the end of contraction %.0f bytes/face; the final tree holds %.0f bytes/face\n",
              stats.peak_bytes_after_contraction / n, tree_bytes(tree) / n);
  std::printf("  %zu merges, %zu cost evaluations (%.2f per merge), %zu deferred under a bound, %zu heap pushes, "
              "%zu stale pops, %zu re-queued at their bound, peak heap %zu, %zu parallel edges merged\n",
              stats.contractions, stats.cost_evaluations, double(stats.cost_evaluations) / std::max<size_t>(1, stats.contractions),
              stats.cost_bounds, stats.heap_pushes, stats.stale_pops, stats.bound_requeues, stats.heap_peak_entries, stats.parallel_edges_merged);
  for (size_t k : {size_t(100), size_t(1000), size_t(10000)}) {
    if (k > mesh.triangle_count()) continue;
    PartitionQuality q = measure_partition(tree, tree.partition(k));
    std::printf("  K=%zu: gamma mean %.3f max %.3f, RMS plane distance %.3g\n", k, q.mean_irregularity,
                q.max_irregularity, q.rms_plane_distance);
  }
  uint32_t depth_max = 0;
  {
    std::vector<uint32_t> depth(tree.node_count(), 0);
    for (size_t i = tree.node_count(); i-- > 0;) {
      if (tree.parent[i] != kInvalidIndex) depth[i] = depth[tree.parent[i]] + 1;
      depth_max = std::max(depth_max, depth[i]);
    }
  }
  // Live merged clusters over the contraction = sums records the contraction's pool held at
  // once (each formation adds one, each internal child it consumes frees one).
  size_t live_merged = 0, peak_live_merged = 0;
  for (size_t i = tree.face_count; i < tree.node_count(); ++i) {
    ++live_merged;
    for (uint32_t c : tree.children[i]) live_merged -= tree.is_leaf(c) ? 0 : 1;
    peak_live_merged = std::max(peak_live_merged, live_merged);
  }
  {
    // The exact OBBs' work: each exact node projects the corners of all its faces.
    const uint32_t exact_limit = std::max<uint32_t>(1, options.exact_box_faces);
    size_t exact_faces = 0, exact_nodes = 0;
    for (size_t i = 0; i < tree.node_count(); ++i)
      if (tree.face_total[i] <= exact_limit) exact_faces += tree.face_total[i], ++exact_nodes;
    std::printf("  exact OBBs (<= %u faces): %zu nodes, %.2f n faces projected (3 corners each)\n", exact_limit,
                exact_nodes, double(exact_faces) / n);
  }
  std::printf("  node geometry hash %016llx\n", (unsigned long long)geometry_hash(tree));
  std::printf("  tree depth %u (log2 n = %.1f), hierarchy hash %016llx; at most %zu merged clusters alive at once "
              "(%.2f n: the sums pool touched %.0f bytes/face)\n",
              depth_max, std::log2(n), (unsigned long long)hierarchy_hash(tree), peak_live_merged,
              double(peak_live_merged) / n, double(peak_live_merged) * 160.0 / n);
  if (distances) print_contraction_distances(tree, topology);
  if (tightness) {
    Timer t;
    BoxTightness b = measure_box_tightness(tree, mesh, options, 20000);
    std::printf("  OBB: %zu exact (<= %u faces), %zu merged; exact/stored over the %zu coarsest merged: volume mean %.3f "
                "min %.3f, extents mean %.3f min %.3f (%.2f s)\n",
                b.exact_nodes, options.exact_box_faces, b.merged_nodes, b.measured, b.mean_volume_ratio,
                b.min_volume_ratio, b.mean_extent_ratio, b.min_extent_ratio, t.seconds());
  }
}

// The contraction alone (contract_dual_graph) with each of two option sets in turn, `rounds` times
// interleaved in one process, so both see the same load: min and median CPU-s (process, and the
// contraction's own thread) and wall of the contraction phase, and whether the hierarchies agree
// bit for bit.
void compare_contractions(const TriangleMesh& mesh, int rounds, const ClusterOptions (&variants)[2],
                          const char* const (&names)[2]) {
  MeshTopology topology = build_topology(mesh);
  std::vector<double> cpu[2], thread_cpu[2], wall[2];
  uint64_t hash[2] = {0, 0};
  for (int r = 0; r < rounds; ++r) {
    for (int q = 0; q < 2; ++q) {
      ClusterStats stats;
      ClusterTree tree = contract_dual_graph(mesh, topology, variants[q], &stats);
      cpu[q].push_back(stats.clustering_cpu_seconds);
      thread_cpu[q].push_back(stats.clustering_thread_cpu_seconds);
      wall[q].push_back(stats.clustering_seconds);
      hash[q] = hierarchy_hash(tree);
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto least = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
  for (int q = 0; q < 2; ++q)
    std::printf("  contraction, %s: CPU-s min %.3f median %.3f | its thread min %.3f median %.3f | wall min %.3f "
                "median %.3f (%d rounds), hierarchy hash %016llx\n",
                names[q], least(cpu[q]), median(cpu[q]), least(thread_cpu[q]), median(thread_cpu[q]), least(wall[q]),
                median(wall[q]), rounds, (unsigned long long)hash[q]);
}

// The node geometry pass alone (compute_node_geometry: planes, frames, boxes), `rounds` times on
// one contracted tree, its arrays freed between rounds (each round faults its pages in afresh, as
// in a build): min and median CPU-s and wall, and the geometry hash (equal to the full run's).
void time_node_geometry(const TriangleMesh& mesh, int rounds) {
  MeshTopology topology = build_topology(mesh);
  ClusterOptions options;
  ClusterTree tree = contract_dual_graph(mesh, topology, options, nullptr);
  assign_face_ranges(tree);
  std::vector<double> cpu, wall;
  uint64_t hash = 0;
  for (int r = 0; r < rounds; ++r) {
    tree.area = {};
    tree.plane_normal = {};
    tree.plane_d = {};
    tree.mean_normal = {};
    tree.fit_error = {};
    tree.obb = {};
    tree.aabb = {};
    const double cpu_start = process_cpu_seconds();
    Timer timer;
    compute_node_geometry(tree, mesh, options);
    wall.push_back(timer.seconds());
    cpu.push_back(process_cpu_seconds() - cpu_start);
    hash = geometry_hash(tree);
  }
  std::vector<double> c = cpu, w = wall;
  std::sort(c.begin(), c.end());
  std::sort(w.begin(), w.end());
  std::printf("  node geometry: CPU-s min %.3f median %.3f | wall min %.3f median %.3f (%d rounds), node geometry hash %016llx\n",
              c.front(), c[c.size() / 2], w.front(), w[w.size() / 2], rounds, (unsigned long long)hash);
}

}  // namespace

int main(int argc, char** argv) {
  int levels = 8, geodesic = 0, compare_rounds = 0, geometry_rounds = 0, prefault_rounds = 0;
  bool skip_shared = false, heap_compare = false, distances = false, prefault = true;
  std::string face_order = "original", queue = "bucket";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--levels") && i + 1 < argc) levels = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--geodesic") && i + 1 < argc) geodesic = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--skip-shared")) skip_shared = true;
    else if (!std::strcmp(argv[i], "--heap-compare")) heap_compare = true;
    else if (!std::strcmp(argv[i], "--distances")) distances = true;
    else if (!std::strcmp(argv[i], "--no-prefault")) prefault = false;
    else if (!std::strcmp(argv[i], "--face-order") && i + 1 < argc) face_order = argv[++i];
    else if (!std::strcmp(argv[i], "--queue") && i + 1 < argc) queue = argv[++i];
    else if (!std::strcmp(argv[i], "--compare-queues") && i + 1 < argc) compare_rounds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--geometry-rounds") && i + 1 < argc) geometry_rounds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--compare-prefault") && i + 1 < argc) prefault_rounds = std::atoi(argv[++i]);
  }
  Timer gen;
  TriangleMesh sphere = test::make_sphere(levels, 0.15f);
  reorder_faces(sphere, face_order);
  std::printf("generated sphere (levels %d) in %.2f s, peak RSS so far %.0f MB\n", levels, gen.seconds(),
              peak_memory_bytes() / 1e6);
  if (compare_rounds > 0 || prefault_rounds > 0) {
    TriangleMesh geodesic_mesh;
    if (geodesic > 0) {  // compare on the geodesic sphere instead of the displaced one
      SphereShape shape;
      shape.bumps = {{Vec3f(1, 0, 0), 5.0f, 0.09f, 1.0f}, {Vec3f(0, 0.6f, 0.8f), 7.0f, 0.06f, 2.0f}};
      SurfaceMesh surface = facerad::make_sphere(shape, geodesic);
      geodesic_mesh = test::make_mesh(std::move(surface.positions), std::move(surface.indices));
    }
    const TriangleMesh& target = geodesic > 0 ? geodesic_mesh : sphere;
    ClusterOptions variants[2];
    if (compare_rounds > 0) {
      variants[0].bucket_queue = false;
      compare_contractions(target, compare_rounds, variants, {"8-ary heap  ", "bucket queue"});
    } else {
      variants[0].prefault_pages = false;
      compare_contractions(target, prefault_rounds, variants, {"no prefault ", "prefault    "});
    }
    return 0;
  }
  if (geometry_rounds > 0) {
    time_node_geometry(sphere, geometry_rounds);
    return 0;
  }
  ClusterOptions options;
  options.bucket_queue = queue != "heap";
  options.prefault_pages = prefault;
  run("displaced sphere (face order " + face_order + ")", sphere, options, true, distances);
  if (geodesic > 0) {
    SphereShape shape;
    shape.bumps = {{Vec3f(1, 0, 0), 5.0f, 0.09f, 1.0f}, {Vec3f(0, 0.6f, 0.8f), 7.0f, 0.06f, 2.0f}};
    SurfaceMesh surface = facerad::make_sphere(shape, geodesic);
    TriangleMesh mesh = test::make_mesh(std::move(surface.positions), std::move(surface.indices));
    run("bumpy geodesic sphere", mesh, options, true, distances);
  }
  if (heap_compare) {
    ClusterOptions indexed = options;
    indexed.heap = ClusterOptions::Heap::kIndexed;
    run("displaced sphere", sphere, indexed, false);
  }
  if (skip_shared) return 0;
  std::filesystem::path shared = std::filesystem::path(FACERAD_SOURCE_DIR).parent_path() / "shared" / "meshes";
  if (!std::filesystem::exists(shared)) return 0;
  std::vector<std::filesystem::path> files;
  for (auto& entry : std::filesystem::directory_iterator(shared))
    if (entry.path().extension() == ".obj") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (auto& file : files) {
    try {
      Scene scene = load_scene(file);
      run(file.filename().string(), scene.mesh, options, true, distances);
    } catch (const std::exception& e) {
      std::printf("%s: %s\n", file.filename().string().c_str(), e.what());
    }
  }
  return 0;
}
