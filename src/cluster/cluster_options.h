// Knobs and measurements of face clustering (Garland, Willmott & Heckbert 2001, section 3).
#pragma once
#include <cstddef>
#include <cstdint>

namespace facerad {

struct ClusterOptions {
  // Eq. 15: E = Efit + dir_bias·Edir + shape_bias·Eshape. The paper's defaults are α1 = α2 = 1.
  double dir_bias = 1.0;
  double shape_bias = 1.0;
  // How the three terms are measured (see cluster_cost.h):
  // kAreaWeighted (default): E = (w/W)·(Efit + α1·Edir + α2·(γ − 1)), every term an integral over
  //   the merged cluster as a fraction of the model's area W, the shape term the merged cluster's
  //   irregularity excess over a disc. Balanced, compact hierarchies.
  // kPaper: the per-cluster means of eq. 15 with Eshape = 1 − max(γ1, γ2)/γ, kept for comparison:
  //   it lets one compact cluster swallow its irregular small neighbours (measured in the tests).
  enum class Cost { kAreaWeighted, kPaper } cost = Cost::kAreaWeighted;
  // Nodes with at most this many faces get exact OBB extents (their vertices projected on the
  // node's frame); larger nodes merge their children's boxes conservatively. Exact work per face
  // is bounded by the number of its ancestors below this size, so the phase stays O(n·log T).
  uint32_t exact_box_faces = 256;
  // Heap discipline for the greedy contraction (both give the same hierarchy bit for bit):
  // kLazy: entries are lower bounds of their edge's cost (stale ones skipped when popped), and a
  //   neighbour's re-evaluation is deferred under a cheap bound until it surfaces (cluster_cost.h,
  //   face_clustering.cpp); kIndexed: decrease/increase-key, every cost evaluated at once.
  enum class Heap { kLazy, kIndexed } heap = Heap::kLazy;
  // kLazy's queue: the bucketed queue (bucket_queue.h) or the run + 8-ary heap (LazyHeap,
  // cluster_heap.h). Same keys, same pop order, same hierarchy; kept switchable to measure.
  bool bucket_queue = true;
  // Fault the contraction's growing arrays in on a helper thread ahead of their use
  // (page_prefaulter.h) instead of in the sequential loop. Same hierarchy; kept switchable to
  // measure (bench_cluster --no-prefault).
  bool prefault_pages = true;
};

// What happened while building a ClusterTree (for `facerad cluster` and the benchmark).
struct ClusterStats {
  double init_seconds = 0;        // quadrics, dual graph, initial costs, heap
  double clustering_seconds = 0;  // greedy contraction
  double boxes_seconds = 0;       // face order, OBBs, AABBs
  // CPU time of the process (all threads) in the same phases: on a busy machine wall time
  // measures the neighbours, this measures us.
  double init_cpu_seconds = 0, clustering_cpu_seconds = 0, boxes_cpu_seconds = 0;
  // CPU time of the contraction's own thread alone (the sequential loop: the build's critical
  // path), without what helper threads spend meanwhile (ClusterOptions::prefault_pages).
  double clustering_thread_cpu_seconds = 0;
  // The same phases split finer (CPU seconds of the process): init = dual graph + slot arrays
  // (edges, adjacency lists, per-slot records) + initial costs + heap build; after the
  // contraction, the tree's link arrays from the formations (tree_arrays, counted in no phase
  // above: it is between clustering and boxes); boxes = face order + node geometry (planes,
  // frames, OBBs, AABBs).
  double dual_graph_cpu_seconds = 0, slots_cpu_seconds = 0, initial_costs_cpu_seconds = 0, heap_build_cpu_seconds = 0;
  double tree_arrays_cpu_seconds = 0, face_order_cpu_seconds = 0, node_geometry_cpu_seconds = 0;
  size_t faces = 0;
  size_t dual_edges = 0;                 // initial dual edges (manifold, two-face mesh edges)
  size_t non_manifold_edges_skipped = 0; // mesh edges with 3+ faces: no dual edge (see dual_graph.h)
  size_t orientation_conflict_edges = 0; // two-face edges whose faces disagree in winding (still dual edges)
  size_t parallel_edges_merged = 0;      // dual edges that a contraction made parallel and merged
  size_t contractions = 0;
  size_t cost_evaluations = 0;           // full merge costs (one 3x3 eigen-solve each)
  size_t cost_bounds = 0;                // lazy heap: neighbour updates queued under a lower bound instead
  size_t heap_pushes = 0;
  size_t stale_pops = 0;                 // lazy heap only
  size_t bound_requeues = 0;             // lazy heap: older entries re-queued at the edge's bound, not evaluated
  size_t heap_peak_entries = 0;          // lazy: pushed entries (beyond the sorted initial run)
  size_t roots = 0;
  // The process's peak resident memory (VmHWM) right after the contraction, before the node
  // geometry allocates its arrays: tells which phase sets the build's peak.
  size_t peak_bytes_after_contraction = 0;
};

}  // namespace facerad
