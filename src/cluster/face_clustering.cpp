#include "cluster/face_clustering.h"

#include <tbb/parallel_for.h>

#include "cluster/cluster_cost.h"
#include "cluster/bucket_queue.h"
#include "cluster/cluster_heap.h"
#include "cluster/dual_graph.h"
#include "cluster/huge_pages.h"
#include "cluster/node_geometry.h"
#include "cluster/page_prefaulter.h"
#include "scene/timer.h"

#include <bit>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <ctime>
#include <malloc.h>

namespace facerad {

namespace {

double process_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}
double thread_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The sums pool is populated (PagePrefaulter) this many records at a time, up to two such chunks
// ahead of the records in use: 8192 x 160 bytes = 1.25 MiB, so the look-ahead the process holds
// beyond what the contraction touches is at most ~2.5 MiB (plus the huge page in progress), and
// the prefaulting thread is woken once per 8192 new records.
constexpr size_t kPoolPrefaultRecords = 8192;

// How many keys of the sorted initial run ahead of its front the contraction prefetches edges.
constexpr size_t kRunPrefetchDistance = 8;
// How many keys ahead it prefetches those edges' end slots (floors), read from the edge records.
constexpr size_t kRunFloorDistance = 4;
// And their sums (records or leaf index triples), read from those floors.
constexpr size_t kRunSumsDistance = 2;

constexpr float kDeadEdge = std::numeric_limits<float>::quiet_NaN();
inline bool alive(float cost) { return cost == cost; }

// A dual edge during contraction. Its endpoints are cluster SLOTS: the cluster formed by merging
// slots a and b lives on in slot a, so only b's edges need relabelling. next[k] links the edge
// into the adjacency list of end[k] (intrusive singly linked lists, no allocation per merge).
// 32 bytes: two edges per cache line.
struct alignas(32) LiveEdge {
  uint32_t end[2];
  uint32_t next[2];
  float length;  // shared boundary length, model units
  // Current contraction cost, or while cost_deferred its lower bound merge_cost_lower_bound
  // (cluster_cost.h); NaN (kDeadEdge) once contracted or merged into a parallel edge.
  float cost;
  float queued;  // lazy heap only: the key of this edge's live heap entry, <= cost
  uint32_t cost_deferred;  // 1: `cost` is a lower bound, the real cost is computed when it surfaces
};
static_assert(sizeof(LiveEdge) == 32);

// What a cost evaluation reads about a cluster, in one record (160 bytes: three cache lines,
// fetched together) instead of seven arrays. (Its perimeter is the slot's floor's.)
struct alignas(32) SlotSums {
  ClusterQuadric quadric;
  // Two edges a third and two thirds down the cluster's adjacency list, as its last merge linked
  // it (kInvalidIndex: the list is shorter): only prefetched, so the next walk of the list starts
  // three chains of misses at once instead of one (between two merges of a cluster its list keeps
  // the same edges in the same order: neighbours' merges relabel or kill edges in place).
  uint32_t walk_hint[2];
};
static_assert(sizeof(SlotSums) == 160);

// Per slot, in one 40-byte record: its bookkeeping (list head, tree node, neighbour mark) and
// everything a lower bound reads (merge_cost_lower_bound: area, perimeter, fit floor), so marking
// and then bounding a neighbour touches this record only — neither the 160-byte sums nor, for a
// triangle, the mesh — and where the full sums are.
struct SlotFloor {
  double area;       // c of the cluster's quadric
  double perimeter;  // model units
  // Its cluster's λ_min(Z) (area times Efit, model units) as a float no larger than the computed
  // value: the fit part of merge_cost_lower_bound. A triangle is planar: 0.
  float fit_floor;
  uint32_t record;     // index into ClusterState::pool, or kInvalidIndex while the slot is one triangle
  uint32_t node;       // tree node currently living in the slot
  uint32_t head;       // first dual edge of the slot's adjacency list
  uint32_t mark_step;  // contraction that last marked this slot as a neighbour of slot a
  uint32_t mark_edge;  // the edge of slot a to it, at that contraction
};
static_assert(sizeof(SlotFloor) == 40);

// A live edge around a cluster being merged, as the walk of its adjacency list found it.
struct Neighbour {
  uint32_t edge;
  uint32_t slot;  // the edge's other end
  int side;       // which end of the edge is the cluster's
};

// Everything contraction needs, per slot (one slot per face, reused by merged clusters).
//
// A slot that still holds a single triangle has no stored sums: its quadric is recomputed from
// the mesh when asked for (exactly the arithmetic that built it, so bit for bit the same). Only
// merged clusters own a 160-byte record in `pool`; at most n/2 of them are alive at once (each has
// two or more faces), and a merge frees one record for reuse, so the pool touches at most half
// the memory that a record per face did (measured: see bench_cluster's peak).
struct ClusterState {
  const TriangleMesh* mesh = nullptr;
  ModelFrame frame;
  std::vector<SlotSums> pool;         // capacity n/2 + 1, never reallocated
  std::vector<uint32_t> free_records;
  std::vector<SlotFloor> floors;
  std::vector<LiveEdge> edges;
  // Scratch of run_contraction (capacity kept from merge to merge: no allocation once grown).
  std::vector<Neighbour> around_a, around_b;
  // Faults the pool's pages in ahead of new_record, on another thread (null: the loop faults them).
  PagePrefaulter* pool_faults = nullptr;

  void leaf_sums(uint32_t t, SlotSums& out) const {
    out.quadric = ClusterQuadric::triangle(frame.to_model(mesh->corner(t, 0)), frame.to_model(mesh->corner(t, 1)),
                                           frame.to_model(mesh->corner(t, 2)));
  }
  // The sums of a live slot: its record, or its triangle's, computed into scratch.
  const SlotSums& sums(uint32_t slot, SlotSums& scratch) const { return sums(slot, floors[slot].record, scratch); }
  const SlotSums& sums(uint32_t slot, uint32_t record, SlotSums& scratch) const {
    if (record != kInvalidIndex) return pool[record];
    leaf_sums(slot, scratch);
    return scratch;
  }
  // Starts loading what sums(slot, record) will read.
  void prefetch_sums(uint32_t slot, uint32_t record) const;
  uint32_t new_record() {
    if (!free_records.empty()) {
      uint32_t r = free_records.back();
      free_records.pop_back();
      return r;
    }
    assert(pool.size() < pool.capacity());
    if (pool_faults && pool.size() % kPoolPrefaultRecords == 0)
      pool_faults->request(pool.data() + std::min(pool.capacity(), pool.size() + 2 * kPoolPrefaultRecords));
    pool.emplace_back();
    return uint32_t(pool.size() - 1);
  }
  void prefetch_slot(uint32_t slot) const;
  // A leaf's three corner positions (its index triple must already be in cache, or this stalls).
  void prefetch_corners(uint32_t t) const;
};

inline int side_of(const LiveEdge& e, uint32_t slot) { return e.end[0] == slot ? 0 : 1; }

inline void prefetch(const void* p) { __builtin_prefetch(p, 0, 3); }
inline void prefetch_sums(const SlotSums& s) {
  const char* p = reinterpret_cast<const char*>(&s);
  prefetch(p);
  prefetch(p + 64);
  prefetch(p + 128);
}
// The slot's floor is needed first (it says where the sums are); a leaf's corners hang off its
// index triple, a merged cluster's sums off its record.
// Only the floor record: that is all a deferred neighbour update reads (reading the record index
// here to prefetch the sums would itself stall on the miss).
void ClusterState::prefetch_slot(uint32_t slot) const { prefetch(&floors[slot]); }
void ClusterState::prefetch_corners(uint32_t t) const {
  for (int k = 0; k < 3; ++k) prefetch(&mesh->corner(t, k));
}
void ClusterState::prefetch_sums(uint32_t slot, uint32_t record) const {
  if (record != kInvalidIndex) facerad::prefetch_sums(pool[record]);
  else prefetch(&mesh->indices[3 * size_t(slot)]);
}

// What the contraction itself records per formed node: the links, the cost, and the perimeter
// (which needs the contracted edge's shared length, known only here). 16 bytes per contraction
// instead of the 20 bytes per node (40 per face) of the tree's own arrays: those are filled after
// the working memory is freed (expand_formations), so they do not add to the contraction's peak.
// Everything else a node holds is a function of its faces and is computed afterwards, in parallel
// (node_geometry.h).
struct Formation {
  uint32_t children[2];
  float cost;
  float perimeter;  // world units
};
static_assert(sizeof(Formation) == 16);

// The tree's per-node link, cost and perimeter arrays from the formations, in parallel (a node's
// parent is written by the one node that has it as a child).
void expand_formations(ClusterTree& tree, const std::vector<Formation>& formed, const TriangleMesh& mesh,
                       const ModelFrame& frame) {
  const uint32_t n = tree.face_count;
  const size_t nodes = size_t(n) + formed.size();
  assign_on_huge_pages(tree.parent, nodes, kInvalidIndex);
  assign_on_huge_pages(tree.children, nodes, {kInvalidIndex, kInvalidIndex});
  assign_on_huge_pages(tree.cost, nodes, 0.0f);
  assign_on_huge_pages(tree.perimeter, nodes, 0.0f);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n), [&](const tbb::blocked_range<uint32_t>& r) {
    for (uint32_t t = r.begin(); t != r.end(); ++t)
      tree.perimeter[t] = float(double(triangle_perimeter(mesh, frame, t)) * frame.scale);
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, formed.size()), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t s = r.begin(); s != r.end(); ++s) {
      const uint32_t node = uint32_t(n + s);
      const Formation& f = formed[s];
      tree.children[node] = {f.children[0], f.children[1]};
      tree.cost[node] = f.cost;
      tree.perimeter[node] = f.perimeter;
      tree.parent[f.children[0]] = node;
      tree.parent[f.children[1]] = node;
    }
  });
}

// Heap keys are floats; NaN never enters (it marks dead edges), −0 becomes +0 (same order as the
// float comparison, which sees them equal).
float sanitize(double cost) {
  return cost == cost ? float(cost) + 0.0f : std::numeric_limits<float>::infinity();
}

// float no larger than v (v >= 0).
// std::nextafter(f, 0.0f) is a library call (it was ~1% of the contraction's samples); for a
// nonzero f, finite or infinite, the float next toward zero is the one whose bit pattern is one
// less (sign and magnitude), and nextafter(±0, 0) is +0: the same value in every case.
inline float float_below(double v) {
  float f = float(v);
  if (!(double(f) > v)) return f;
  if (f == 0.0f) return 0.0f;
  return std::bit_cast<float>(std::bit_cast<uint32_t>(f) - 1u);
}

// The cost of contracting edge e now. The two ends' floors are independent cache misses, and so
// are the two sums behind them: both floors are read first and both sums (a record, or a
// triangle's corner indices) prefetched before either is used, so the four misses overlap in two
// rounds instead of queueing one behind the other.
float edge_cost_now(const ClusterState& st, const LiveEdge& e, double inverse_model_area, const ClusterOptions& options) {
  const uint32_t s0 = e.end[0], s1 = e.end[1];
  const uint32_t r0 = st.floors[s0].record, r1 = st.floors[s1].record;
  st.prefetch_sums(s0, r0);
  st.prefetch_sums(s1, r1);
  SlotSums scratch_a, scratch_b;
  const SlotSums& a = st.sums(s0, r0, scratch_a);
  const SlotSums& b = st.sums(s1, r1, scratch_b);
  const double pa = st.floors[s0].perimeter, pb = st.floors[s1].perimeter;
  double rho = pa + pb - 2.0 * e.length;
  PlaneFit fit;
  MergeCost c = merge_cost(a.quadric + b.quadric, rho, irregularity(pa, a.quadric.area),
                           irregularity(pb, b.quadric.area), inverse_model_area, options, fit);
  return sanitize(c.total);
}

// A lower bound of λ_min(Z) for a cluster's quadric, without an eigen-solve: Newton's method on
// the characteristic polynomial p(λ) = det(λI − Z) = λ³ − tλ² + sλ − d from λ = 0. Z is
// positive semi-definite, so λ_min >= 0, and on (−∞, λ_min] p is increasing and concave (its
// inflection is at t/3 >= λ_min): every Newton iterate from the left stays at or below λ_min,
// converging quadratically to a simple root (linearly to a double one; any iterate is still a
// bound). Rounding can overshoot by ~1e-16·|Z|, far inside merge_cost_lower_bound's absolute
// margin (1e-10 model units² on Efit, while |Z|/area <= ~1 in model units). The greedy order
// does not depend on how tight the bound is, only the number of deferred evaluations does.
double min_eigenvalue_lower_bound(const ClusterQuadric& q) {
  if (!(q.area > 0.0)) return 0.0;
  const double* a = q.second_moment.m;  // xx, xy, xz, yy, yz, zz
  const double inv = 1.0 / q.area;
  const double bx = q.first_moment[0], by = q.first_moment[1], bz = q.first_moment[2];
  const double z00 = a[0] - bx * bx * inv, z01 = a[1] - bx * by * inv, z02 = a[2] - bx * bz * inv;
  const double z11 = a[3] - by * by * inv, z12 = a[4] - by * bz * inv, z22 = a[5] - bz * bz * inv;
  const double t = z00 + z11 + z22;
  const double s = z00 * z11 - z01 * z01 + z00 * z22 - z02 * z02 + z11 * z22 - z12 * z12;
  const double d = z00 * (z11 * z22 - z12 * z12) - z01 * (z01 * z22 - z12 * z02) + z02 * (z01 * z12 - z11 * z02);
  double lambda = 0.0;
  for (int k = 0; k < 12; ++k) {
    const double p = ((lambda - t) * lambda + s) * lambda - d;
    const double slope = (3.0 * lambda - 2.0 * t) * lambda + s;
    if (!(p < 0.0) || !(slope > 0.0)) break;  // at (or past, by round-off) the root
    const double step = -p / slope;
    lambda += step;
    if (step <= 1e-13 * lambda) break;
  }
  return std::max(0.0, lambda);
}

// The heap key of a deferred edge: the lower bound as a float below it (NaN: −∞, still a bound).
float sanitize_bound(double bound) {
  return bound == bound ? float_below(bound) + 0.0f : -std::numeric_limits<float>::infinity();
}

template <class OnNewCost, class OnKill>
void run_contraction(std::vector<Formation>& formed, uint32_t face_count, ClusterState& st, const ClusterOptions& options, const ModelFrame& frame,
                     double inverse_model_area, ClusterStats& stats, uint32_t edge, double edge_cost, bool defer,
                     OnNewCost on_new_cost, OnKill on_kill) {
  LiveEdge& contracted = st.edges[edge];
  const uint32_t sa = std::min(contracted.end[0], contracted.end[1]);
  const uint32_t sb = std::max(contracted.end[0], contracted.end[1]);
  const double shared = contracted.length;
  contracted.cost = kDeadEdge;
  const uint32_t step = uint32_t(stats.contractions++);
  const uint32_t node = face_count + step;
  const uint32_t mark = step;  // unique per contraction
  SlotFloor& la = st.floors[sa];
  SlotFloor& lb = st.floors[sb];
  // The merge below reads both ends' sums: a record, or a leaf's corners, which hang off its index
  // triple (two dependent misses). Start the first round now and the leaves' corner positions
  // after the adjacency walk, so both are in cache by the time the sums are added.
  const uint32_t record_a0 = la.record, record_b0 = lb.record;
  const double perimeter_a = la.perimeter, perimeter_b = lb.perimeter;
  st.prefetch_sums(sa, record_a0);
  st.prefetch_sums(sb, record_b0);
  for (const uint32_t r : {record_a0, record_b0})
    if (r != kInvalidIndex)
      for (const uint32_t h : st.pool[r].walk_hint)
        if (h != kInvalidIndex) prefetch(&st.edges[h]);

  // The two adjacency lists are linked through the edge records, so each step of a walk waits for
  // the previous edge's miss. Both lists are walked in one loop, a step of each per turn (two
  // independent chains of misses in flight instead of one after the other), their live edges
  // collected into the scratch lists with the neighbour's floor prefetched as soon as its slot is
  // known; marking, merging parallel edges, relinking and bounding then read records that are in
  // flight or in cache. Same edges, same order, same arithmetic as one walk after the other.
  std::vector<Neighbour>& around_a = st.around_a;
  std::vector<Neighbour>& around_b = st.around_b;
  around_a.clear();
  around_b.clear();
  auto walk_step = [&](uint32_t& g, uint32_t slot, std::vector<Neighbour>& out) {
    LiveEdge& ge = st.edges[g];
    const int side = side_of(ge, slot);
    const uint32_t next = ge.next[side];
    if (next != kInvalidIndex) prefetch(&st.edges[next]);
    if (alive(ge.cost)) {
      const uint32_t x = ge.end[1 - side];
      st.prefetch_slot(x);
      out.push_back(Neighbour{g, x, side});
    }
    g = next;
  };
  for (uint32_t ga = la.head, gb = lb.head; ga != kInvalidIndex || gb != kInvalidIndex;) {
    if (ga != kInvalidIndex) walk_step(ga, sa, around_a);
    if (gb != kInvalidIndex) walk_step(gb, sb, around_b);
  }
  if (record_a0 == kInvalidIndex) st.prefetch_corners(sa);
  if (record_b0 == kInvalidIndex) st.prefetch_corners(sb);
  // Mark a's neighbours.
  for (const Neighbour& nb : around_a) {
    st.floors[nb.slot].mark_step = mark;
    st.floors[nb.slot].mark_edge = nb.edge;
  }
  // An edge of b to a common neighbour becomes parallel to a's edge and merges into it (lengths
  // add); the rest are relabelled to slot a and kept, after a's.
  for (const Neighbour& nb : around_b) {
    LiveEdge& ge = st.edges[nb.edge];
    SlotFloor& lx = st.floors[nb.slot];
    if (lx.mark_step == mark) {
      st.edges[lx.mark_edge].length += ge.length;
      ge.cost = kDeadEdge;  // stays in x's list until x is next merged
      on_kill(nb.edge);
      ++stats.parallel_edges_merged;
    } else {
      ge.end[nb.side] = sa;
      around_a.push_back(nb);
    }
  }
  // Relink: a's live edges, then b's kept ones, as one list of slot a.
  la.head = around_a.empty() ? kInvalidIndex : around_a.front().edge;
  for (size_t i = 0; i < around_a.size(); ++i)
    st.edges[around_a[i].edge].next[around_a[i].side] =
        i + 1 < around_a.size() ? around_a[i + 1].edge : kInvalidIndex;
  lb.head = kInvalidIndex;

  // The merged cluster, in a record: a's if it has one, else b's, else a new one; b's is freed
  // when both had one. Sums are added element by element, and a + b == b + a exactly, so which
  // record receives the sum does not change a bit of it.
  uint32_t record = st.floors[sa].record;
  const uint32_t record_b = st.floors[sb].record;
  if (record != kInvalidIndex && record_b != kInvalidIndex) {
    st.pool[record].quadric += st.pool[record_b].quadric;
    st.free_records.push_back(record_b);
  } else if (record != kInvalidIndex || record_b != kInvalidIndex) {
    const uint32_t leaf = record != kInvalidIndex ? sb : sa;
    if (record == kInvalidIndex) record = record_b;
    SlotSums leaf_part;
    st.leaf_sums(leaf, leaf_part);
    st.pool[record].quadric += leaf_part.quadric;
  } else {
    record = st.new_record();
    SlotSums part_b;
    st.leaf_sums(sa, st.pool[record]);
    st.leaf_sums(sb, part_b);
    st.pool[record].quadric += part_b.quadric;
  }
  st.floors[sa].record = record;
  st.floors[sb].record = kInvalidIndex;
  SlotSums& a = st.pool[record];
  // ρa + ρb − 2·shared (a + b == b + a exactly: the same whichever record took the sum).
  const double perimeter = std::max(0.0, (perimeter_a + perimeter_b) - 2.0 * shared);
  const size_t listed = around_a.size();
  a.walk_hint[0] = (listed + 2) / 3 < listed ? around_a[(listed + 2) / 3].edge : kInvalidIndex;
  a.walk_hint[1] = (2 * listed + 2) / 3 < listed ? around_a[(2 * listed + 2) / 3].edge : kInvalidIndex;
  st.floors[sa].area = a.quadric.area;
  st.floors[sa].perimeter = perimeter;
  const uint32_t node_a = la.node, node_b = lb.node;
  la.node = node;
  lb.node = kInvalidIndex;
  formed.push_back(Formation{{node_a, node_b}, float(edge_cost), float(perimeter * frame.scale)});
  // A bound of λ_min of the merged cluster for the lower bounds; the plane, normal and frame of the node
  // wait for the parallel pass after contraction (node_geometry.h), off this sequential loop.
  st.floors[sa].fit_floor = float_below(min_eigenvalue_lower_bound(a.quadric));

  // New costs for every edge around the merged cluster: computed now, or (defer) only bounded
  // from below, the real cost waiting until the bound surfaces in the heap.
  const ClusterQuadric& qa = a.quadric;
  const double gamma_a = irregularity(perimeter, qa.area);
  for (const Neighbour& nb : around_a) {
    const uint32_t g = nb.edge, x = nb.slot;
    LiveEdge& ge = st.edges[g];
    const SlotFloor& fx = st.floors[x];
    double rho = perimeter + fx.perimeter - 2.0 * ge.length;
    if (defer) {
      double bound = merge_cost_lower_bound(qa.area + fx.area, double(st.floors[sa].fit_floor) + double(fx.fit_floor),
                                            rho, gamma_a, irregularity(fx.perimeter, fx.area), inverse_model_area,
                                            options);
      ++stats.cost_bounds;
      on_new_cost(g, ge, sanitize_bound(bound), false);
    } else {
      SlotSums scratch;
      const SlotSums& sx = st.sums(x, scratch);
      PlaneFit fit;
      MergeCost c = merge_cost(qa + sx.quadric, rho, gamma_a, irregularity(fx.perimeter, sx.quadric.area),
                               inverse_model_area, options, fit);
      ++stats.cost_evaluations;
      on_new_cost(g, ge, sanitize(c.total), true);
    }
  }
}

}  // namespace

ClusterTree contract_dual_graph(const TriangleMesh& mesh, const MeshTopology& topology, const ClusterOptions& options,
                                ClusterStats* stats_out) {
  ClusterStats local_stats;
  ClusterStats& stats = stats_out ? *stats_out : local_stats;
  Timer timer;
  double cpu_start = process_cpu_seconds();
  const uint32_t n = uint32_t(mesh.triangle_count());
  const ModelFrame frame = ModelFrame::of(mesh);
  stats.faces = n;

  ClusterTree tree;
  tree.face_count = n;
  // Reserved at the final size (at most n - 1 contractions), touched only as they happen.
  std::vector<Formation> formed;
  formed.reserve(n > 0 ? size_t(n) - 1 : 0);
  advise_huge_pages(formed.data(), formed.capacity() * sizeof(Formation));

  ClusterState st;
  {
    DualGraph graph = build_dual_graph(mesh, topology, frame);
    stats.dual_graph_cpu_seconds = process_cpu_seconds() - cpu_start;
    stats.dual_edges = graph.edge_count();
    stats.non_manifold_edges_skipped = graph.non_manifold_edges;
    stats.orientation_conflict_edges = graph.orientation_conflicts;

    // The edges first, then the graph's copies of them go before the per-slot arrays come
    // (the peak of the whole build is here).
    const size_t m = graph.edge_count();
    assign_on_huge_pages(st.edges, m);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t e = r.begin(); e != r.end(); ++e) {
        LiveEdge& le = st.edges[e];
        le.end[0] = graph.faces[e][0];
        le.end[1] = graph.faces[e][1];
        le.next[0] = le.next[1] = kInvalidIndex;
        le.length = graph.length[e];
        le.cost = 0;
        le.queued = 0;
        le.cost_deferred = 0;
      }
    });
    std::vector<float>().swap(graph.length);
    st.mesh = &mesh;
    st.frame = frame;
    // Reserved, not touched: pages are faulted in only as far as records are really used.
    st.pool.reserve(n / 2 + 1);
    advise_huge_pages(st.pool.data(), st.pool.capacity() * sizeof(SlotSums));
    // A triangle is planar: λ_min = 0.
    assign_on_huge_pages(st.floors, n,
                         SlotFloor{0.0, 0.0, 0.0f, kInvalidIndex, kInvalidIndex, kInvalidIndex, kInvalidIndex, kInvalidIndex});
    tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n), [&](const tbb::blocked_range<uint32_t>& r) {
      for (uint32_t t = r.begin(); t != r.end(); ++t) {
        // Each slot's adjacency list in increasing edge order; every (edge, side) link is
        // written by the one face at that side, so faces can go in parallel.
        uint32_t incident[3];
        int count = graph.incident_edges(topology, t, incident);
        st.floors[t].head = count > 0 ? incident[0] : kInvalidIndex;
        for (int j = 0; j < count; ++j) {
          LiveEdge& le = st.edges[incident[j]];
          le.next[side_of(le, t)] = j + 1 < count ? incident[j + 1] : kInvalidIndex;
        }

        st.floors[t].node = t;
        st.floors[t].perimeter = graph.face_perimeter[t];
        st.floors[t].area = ClusterQuadric::triangle(frame.to_model(mesh.corner(t, 0)), frame.to_model(mesh.corner(t, 1)),
                                                     frame.to_model(mesh.corner(t, 2)))
                                .area;
      }
    });
  }

  stats.slots_cpu_seconds = process_cpu_seconds() - cpu_start - stats.dual_graph_cpu_seconds;
  double model_area = 0;  // summed in face order, one thread (the cost's scale must not depend on threads)
  for (uint32_t t = 0; t < n; ++t) model_area += st.floors[t].area;
  const double inverse_model_area = model_area > 0.0 ? 1.0 / model_area : 1.0;
  // Initial costs, in parallel.
  const size_t m = st.edges.size();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t e = r.begin(); e != r.end(); ++e) {
      LiveEdge& le = st.edges[e];
      le.cost = le.queued = edge_cost_now(st, le, inverse_model_area, options);
    }
  });
  stats.cost_evaluations += m;
  stats.initial_costs_cpu_seconds =
      process_cpu_seconds() - cpu_start - stats.dual_graph_cpu_seconds - stats.slots_cpu_seconds;

  // Initialisation ends once the queue is built (either kind): its time and CPU, the queue's share
  // of the CPU, and the clocks restart for the contraction.
  // The contraction writes two growing arrays it reserved untouched: the formations (all n - 1
  // of them, in order) and the sums pool (as far as merged clusters are alive at once). Their
  // first-touch faults are taken on another thread while the contraction runs
  // (page_prefaulter.h): the formations all at once, the pool two chunks ahead of its use.
  std::optional<PagePrefaulter> formed_faults, pool_faults;
  double thread_cpu_start = 0;
  auto end_init_phase = [&] {
    stats.init_seconds = timer.seconds();
    stats.init_cpu_seconds = process_cpu_seconds() - cpu_start;
    stats.heap_build_cpu_seconds = stats.init_cpu_seconds - stats.dual_graph_cpu_seconds - stats.slots_cpu_seconds -
                                   stats.initial_costs_cpu_seconds;
    if (options.prefault_pages && n > 1) {
      formed_faults.emplace(formed.data(), formed.capacity() * sizeof(Formation));
      formed_faults->request(formed.data() + formed.capacity());
      pool_faults.emplace(st.pool.data(), st.pool.capacity() * sizeof(SlotSums));
      pool_faults->request(st.pool.data() + std::min(st.pool.capacity(), 2 * kPoolPrefaultRecords));
      st.pool_faults = &*pool_faults;
    }
    cpu_start = process_cpu_seconds();
    thread_cpu_start = thread_cpu_seconds();
    timer.reset();
  };

  if (options.heap == ClusterOptions::Heap::kLazy) {
    // Entries are lower bounds: every live edge has exactly one entry whose key equals its
    // `queued` value, and queued <= cost. A cost (or bound) that drops is pushed at once
    // (queued = it); one that rises is left alone, and when the old, lower entry surfaces the
    // edge is pushed again at its current bound (deferred) or cost, unless that is still below
    // every other key (heap.second()). A (key, edge) is contracted only when key equals the
    // evaluated cost, so it is always the least (cost, edge) over live edges: the same greedy
    // order as pushing every change, with far fewer pushes and pops (a merge mostly raises its
    // neighbours' costs).
    auto contract_lazily = [&](auto& heap) {
      {
        std::vector<uint64_t> keys(m);
        tbb::parallel_for(size_t(0), m, [&](size_t e) { keys[e] = heap_key(st.edges[e].cost, uint32_t(e)); });
        heap.assign(std::move(keys));
      }
      stats.heap_pushes += m;
      stats.heap_peak_entries = 0;  // lazy: entries pushed beyond the sorted initial run
      end_init_phase();
      size_t live = m;
      // Deferring needs a lower bound, which needs Edir's weight to be non-negative.
      const bool defer = options.dir_bias >= 0.0;
      auto on_new_cost = [&](uint32_t g, LiveEdge& ge, float key, bool exact) {
        ge.cost = key;  // the cost, or (deferred) its bound
        ge.cost_deferred = !exact;
        if (key < ge.queued) {
          ge.queued = key;
          heap.push(heap_key(key, g));
          ++stats.heap_pushes;
        }
      };
      auto on_kill = [&](uint32_t) { --live; };
      while (!heap.empty()) {
        const uint64_t top = heap.top();
        const uint32_t e = key_edge(top);
        // The key after this one is the next top whenever this iteration pops or re-queues it
        // (most do): start loading its edge now, a whole iteration before it is read.
        if (const uint64_t next = heap.second(); next != BucketQueue::kNoKey) prefetch(&st.edges[key_edge(next)]);
        // The initial run's keys come out in cost order, their edges in no memory order: each a
        // miss. Most iterations are short (a stale pop or a re-queue), too short for the one-ahead
        // prefetch above to hide it, so the run's edges are fetched kRunPrefetchDistance keys ahead
        // (the cursor moves by one per pop from the run, so each run key is prefetched once).
        if (const uint64_t ahead = heap.run_ahead(kRunPrefetchDistance); ahead != BucketQueue::kNoKey)
          prefetch(&st.edges[key_edge(ahead)]);
        // A run key that is contracted or evaluated when it surfaces reads its two ends' floors
        // next: they are fetched kRunFloorDistance keys ahead, from the edge record fetched above
        // (kRunPrefetchDistance - kRunFloorDistance iterations earlier, so usually in cache by now).
        if (const uint64_t near = heap.run_ahead(kRunFloorDistance); near != BucketQueue::kNoKey) {
          const LiveEdge& ne = st.edges[key_edge(near)];
          if (alive(ne.cost)) {
            st.prefetch_slot(ne.end[0]);
            st.prefetch_slot(ne.end[1]);
          }
        }
        // And kRunSumsDistance keys ahead, from those floors, what the ends' sums hang off (a
        // record, or a leaf's index triple).
        if (const uint64_t nearer = heap.run_ahead(kRunSumsDistance); nearer != BucketQueue::kNoKey) {
          const LiveEdge& ne = st.edges[key_edge(nearer)];
          if (alive(ne.cost)) {
            st.prefetch_sums(ne.end[0], st.floors[ne.end[0]].record);
            st.prefetch_sums(ne.end[1], st.floors[ne.end[1]].record);
          }
        }
        LiveEdge& le = st.edges[e];
        const float key = key_cost(top);
        if (!alive(le.cost) || key != le.queued) {  // dead, or superseded by a lower push
          heap.pop();
          ++stats.stale_pops;
          if (!heap.empty()) prefetch(&st.edges[key_edge(heap.top())]);
          continue;
        }
        // Every other live edge's key is >= heap.second() and <= its cost: an edge whose (key, id)
        // is below second() is the least without going back into the heap.
        if (le.cost_deferred && key < le.cost && heap_key(le.cost, e) > heap.second()) {
          // An entry older than the edge's bound surfaced (a merge raised the bound above it and
          // pushed nothing): queue the bound, and evaluate only when the bound itself surfaces.
          // The bound is within ~1e-9 relative of the cost (the shape term is exact; Efit's Weyl
          // slack and Edir are tiny beside it), the old entry often 10% or more below: evaluating
          // here was mostly wasted, as a neighbour's merge would defer the edge again before its
          // cost came up. The key stays a lower bound, so the greedy order is unchanged.
          le.queued = le.cost;
          heap.replace_top(heap_key(le.cost, e));
          ++stats.heap_pushes;
          ++stats.bound_requeues;
          prefetch(&st.edges[key_edge(heap.top())]);
          continue;
        }
        if (le.cost_deferred) {  // the bound surfaced (or is below every other key): the real cost
          le.cost = edge_cost_now(st, le, inverse_model_area, options);
          le.cost_deferred = 0;
          ++stats.cost_evaluations;
          // The bound and the cost are summed in different orders and rounded to float: the bound
          // may exceed the cost by an ulp (seen under the Debug sanitizer build: relative 1.1e-7).
          assert(key <= le.cost + 4.0f * std::numeric_limits<float>::epsilon() * std::abs(le.cost));
        }
        if (key != le.cost && heap_key(le.cost, e) > heap.second()) {
          // A lower bound, and the cost now is above another key: queue it at its cost.
          le.queued = le.cost;
          heap.replace_top(heap_key(le.cost, e));
          ++stats.heap_pushes;
          prefetch(&st.edges[key_edge(heap.top())]);
          continue;
        }
        heap.pop();
        // The next candidate's edge record is a likely cache miss: start loading it now, it is
        // needed right after this contraction.
        if (!heap.empty()) prefetch(&st.edges[key_edge(heap.top())]);
        --live;
        run_contraction(formed, n, st, options, frame, inverse_model_area, stats, e, le.cost, defer, on_new_cost, on_kill);
        stats.heap_peak_entries = std::max(stats.heap_peak_entries, heap.heap_size());
        if (heap.size() > 2 * live + 4096)
          heap.compact([&](uint64_t k) {
            const LiveEdge& x = st.edges[key_edge(k)];
            return alive(x.cost) && x.queued == key_cost(k);
          });
      }
    };
    if (options.bucket_queue) {
      BucketQueue queue;
      contract_lazily(queue);
    } else {
      LazyHeap heap;
      contract_lazily(heap);
    }
  } else {
    IndexedHeap heap;
    {
      std::vector<float> costs(m);
      for (size_t e = 0; e < m; ++e) costs[e] = st.edges[e].cost;
      heap.assign(std::move(costs));
    }
    stats.heap_peak_entries = m;
    end_init_phase();
    auto on_new_cost = [&](uint32_t g, LiveEdge& ge, float cost, bool) {
      ge.cost = cost;
      heap.update(g, cost);
    };
    auto on_kill = [&](uint32_t g) { heap.remove(g); };
    while (!heap.empty()) {
      uint32_t edge = heap.top();
      float cost = heap.cost(edge);
      heap.remove(edge);
      run_contraction(formed, n, st, options, frame, inverse_model_area, stats, edge, cost, false, on_new_cost, on_kill);
    }
  }
  stats.clustering_seconds = timer.seconds();
  stats.clustering_thread_cpu_seconds = thread_cpu_seconds() - thread_cpu_start;
  st.pool_faults = nullptr;
  formed_faults.reset();
  pool_faults.reset();
  stats.clustering_cpu_seconds = process_cpu_seconds() - cpu_start;

  cpu_start = process_cpu_seconds();
  st = ClusterState();  // the working memory goes before the tree's arrays take their own
  // Freed blocks below glibc's (adaptive) mmap threshold stay in the process unless trimmed.
  malloc_trim(0);
  expand_formations(tree, formed, mesh, frame);
  std::vector<Formation>().swap(formed);
  for (uint32_t i = 0; i < tree.node_count(); ++i)
    if (tree.parent[i] == kInvalidIndex) tree.roots.push_back(i);
  stats.roots = tree.roots.size();
  stats.tree_arrays_cpu_seconds = process_cpu_seconds() - cpu_start;
  return tree;
}

void assign_face_ranges(ClusterTree& tree) {
  const size_t nodes = tree.node_count();
  tree.face_total.assign(nodes, 0);
  tree.first_face.assign(nodes, 0);
  for (uint32_t i = 0; i < nodes; ++i) {
    if (tree.is_leaf(i)) tree.face_total[i] = 1;
    else tree.face_total[i] = tree.face_total[tree.children[i][0]] + tree.face_total[tree.children[i][1]];
  }
  uint32_t offset = 0;
  for (uint32_t root : tree.roots) {
    tree.first_face[root] = offset;
    offset += tree.face_total[root];
  }
  // Parents have larger ids than their children: a downward sweep sees every parent first.
  for (size_t i = nodes; i-- > tree.face_count;) {
    auto [c0, c1] = tree.children[i];
    tree.first_face[c0] = tree.first_face[i];
    tree.first_face[c1] = tree.first_face[i] + tree.face_total[c0];
  }
  tree.face_order.assign(tree.face_count, kInvalidIndex);
  for (uint32_t f = 0; f < tree.face_count; ++f) tree.face_order[tree.first_face[f]] = f;
}

ClusterTree build_cluster_tree(const TriangleMesh& mesh, const MeshTopology& topology, const ClusterOptions& options,
                               ClusterStats* stats_out) {
  ClusterStats local_stats;
  ClusterStats& stats = stats_out ? *stats_out : local_stats;
  ClusterTree tree = contract_dual_graph(mesh, topology, options, &stats);
  stats.peak_bytes_after_contraction = peak_memory_bytes();
  Timer timer;
  double cpu_start = process_cpu_seconds();
  assign_face_ranges(tree);
  stats.face_order_cpu_seconds = process_cpu_seconds() - cpu_start;
  compute_node_geometry(tree, mesh, options);
  stats.boxes_seconds = timer.seconds();
  stats.boxes_cpu_seconds = process_cpu_seconds() - cpu_start;
  stats.node_geometry_cpu_seconds = stats.boxes_cpu_seconds - stats.face_order_cpu_seconds;
  return tree;
}

}  // namespace facerad
