// Edges by a counting sort on each half-edge's smaller vertex: every vertex's bucket holds the few
// half-edges that start its edges, sorted by the other vertex, so an edge's half-edges are
// contiguous and the CSR arrays fall out of the bucket array directly. O(corners), no hashing.
#include "scene/mesh_topology.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <tbb/parallel_for.h>

#include "scene/disjoint_sets.h"
#include "scene/mesh_weld.h"

namespace facerad {

namespace {

std::array<uint32_t, 3> sorted_corners(const TriangleMesh& mesh, size_t t) {
  std::array<uint32_t, 3> v = {mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]};
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

MeshTopology build_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const size_t nt = mesh.triangle_count();
  const size_t nv = mesh.vertex_count();
  const uint32_t* idx = mesh.indices.data();
  auto from = [&](uint32_t h) { return idx[h]; };
  auto to = [&](uint32_t h) { return idx[h - h % 3 + (h % 3 + 1) % 3]; };

  // 1. Bucket half-edges by their smaller vertex (self-loops of degenerate faces have no edge).
  std::vector<uint32_t> bucket_start(nv + 1, 0);
  for (uint32_t h = 0; h < 3 * nt; ++h) {
    uint32_t a = from(h), b = to(h);
    if (a != b) ++bucket_start[std::min(a, b) + 1];
  }
  std::partial_sum(bucket_start.begin(), bucket_start.end(), bucket_start.begin());
  std::vector<uint32_t> half_edges(bucket_start[nv]);
  {
    std::vector<uint32_t> cursor(bucket_start.begin(), bucket_start.end() - 1);
    for (uint32_t h = 0; h < 3 * nt; ++h) {
      uint32_t a = from(h), b = to(h);
      if (a != b) half_edges[cursor[std::min(a, b)]++] = h;
    }
  }

  // 2. Sort each bucket by the larger vertex (then by half-edge, so faces come in ascending order)
  //    and count its distinct edges. Buckets are tiny (valence/2 on average): insertion sort; but a
  //    hub vertex (a fan or a "book" of a million faces on one edge) has a huge bucket whose keys
  //    alternate, where insertion sort is quadratic, so big buckets go to std::sort.
  std::vector<uint32_t> edges_before(nv + 1, 0);
  auto larger = [&](uint32_t h) { return std::max(from(h), to(h)); };
  constexpr ptrdiff_t kInsertionSortLimit = 32;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      uint32_t* begin = half_edges.data() + bucket_start[v];
      uint32_t* end = half_edges.data() + bucket_start[v + 1];
      if (end - begin > kInsertionSortLimit) {
        std::sort(begin, end, [&](uint32_t a, uint32_t b) {
          const uint32_t ka = larger(a), kb = larger(b);
          return ka < kb || (ka == kb && a < b);
        });
      } else {
        for (uint32_t* i = begin + 1; i < end; ++i) {
          uint32_t h = *i, key = larger(h);
          uint32_t* j = i;
          for (; j > begin && (larger(j[-1]) > key || (larger(j[-1]) == key && j[-1] > h)); --j) *j = j[-1];
          *j = h;
        }
      }
      uint32_t distinct = 0;
      for (uint32_t* i = begin; i < end; ++i) distinct += (i == begin || larger(i[-1]) != larger(*i)) ? 1 : 0;
      edges_before[v + 1] = distinct;
    }
  });
  std::partial_sum(edges_before.begin(), edges_before.end(), edges_before.begin());
  const size_t ne = edges_before[nv];

  // 3. CSR: edge e's half-edges are half_edges[edge_face_offsets[e] .. edge_face_offsets[e+1]).
  topo.edge_vertices.resize(2 * ne);
  topo.edge_face_offsets.resize(ne + 1);
  topo.edge_faces.resize(half_edges.size());
  topo.face_edges.assign(3 * nt, kInvalidIndex);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, nv, 4096), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v < r.end(); ++v) {
      uint32_t e = edges_before[v] - 1;
      for (uint32_t i = bucket_start[v]; i < bucket_start[v + 1]; ++i) {
        uint32_t h = half_edges[i];
        if (i == bucket_start[v] || larger(half_edges[i - 1]) != larger(h)) {
          ++e;
          topo.edge_vertices[2 * e] = uint32_t(v);
          topo.edge_vertices[2 * e + 1] = larger(h);
          topo.edge_face_offsets[e] = i;
        }
        topo.edge_faces[i] = h / 3;
        topo.face_edges[h] = e;
      }
    }
  });
  topo.edge_face_offsets[ne] = uint32_t(half_edges.size());

  // 4. Counts per edge. Orientation: a consistently oriented pair of faces traverses its shared
  //    edge in opposite directions; the same direction twice means one of them is flipped.
  TopologyCounts& c = topo.counts;
  c.edges = ne;
  DisjointSets sets(nt);
  for (size_t e = 0; e < ne; ++e) {
    const uint32_t begin = topo.edge_face_offsets[e], end = topo.edge_face_offsets[e + 1];
    const uint32_t n = end - begin;
    if (n == 1) ++c.boundary_edges;
    if (n >= 3) ++c.non_manifold_edges;
    if (n == 2) {
      uint32_t h0 = half_edges[begin], h1 = half_edges[begin + 1];
      if ((from(h0) < to(h0)) == (from(h1) < to(h1))) ++c.orientation_conflicts;
    }
    for (uint32_t i = begin + 1; i < end; ++i) sets.unite(topo.edge_faces[begin], topo.edge_faces[i]);
  }

  // 5. Components, numbered in order of their first face.
  topo.component.resize(nt);
  std::vector<uint32_t> label(nt, kInvalidIndex);
  for (uint32_t t = 0; t < nt; ++t) {
    uint32_t root = sets.find(t);
    if (label[root] == kInvalidIndex) label[root] = uint32_t(c.components++);
    topo.component[t] = label[root];
  }

  // 6. Duplicates share all three edges: compare against earlier faces on the face's least
  //    crowded edge only. Where even that edge is crowded (every edge of the face non-manifold:
  //    e.g. a face repeated a million times), scanning it per face would be quadratic; such faces
  //    are sorted by their corner set instead. A face and its duplicates have the same edges, so
  //    they all land in the same one of the two passes.
  constexpr uint32_t kScanLimit = 8;
  std::vector<uint32_t> crowded;
  for (size_t t = 0; t < nt; ++t) {
    uint32_t best = kInvalidIndex, best_count = ~0u;
    for (int k = 0; k < 3; ++k) {
      uint32_t e = topo.face_edges[3 * t + k];
      if (e != kInvalidIndex && topo.edge_face_count(e) < best_count) {
        best = e;
        best_count = topo.edge_face_count(e);
      }
    }
    if (best == kInvalidIndex || best_count < 2) continue;
    if (best_count > kScanLimit) {
      crowded.push_back(uint32_t(t));
      continue;
    }
    const auto corners = sorted_corners(mesh, t);
    for (uint32_t i = topo.edge_face_offsets[best]; i < topo.edge_face_offsets[best + 1]; ++i) {
      uint32_t other = topo.edge_faces[i];
      if (other < t && sorted_corners(mesh, other) == corners) {
        ++c.duplicate_faces;
        break;
      }
    }
  }
  if (!crowded.empty()) {
    std::sort(crowded.begin(), crowded.end(), [&](uint32_t a, uint32_t b) {
      const auto ca = sorted_corners(mesh, a), cb = sorted_corners(mesh, b);
      return ca < cb || (ca == cb && a < b);
    });
    for (size_t i = 1; i < crowded.size(); ++i)
      if (sorted_corners(mesh, crowded[i]) == sorted_corners(mesh, crowded[i - 1])) ++c.duplicate_faces;
  }

  // 7. Degenerate: those the loader dropped plus any still in this mesh.
  c.degenerate_faces = mesh.dropped_degenerate_faces;
  const double threshold = zero_area_threshold(mesh);
  for (size_t t = 0; t < nt; ++t) c.degenerate_faces += is_zero_area(mesh, t, threshold) ? 1 : 0;
  return topo;
}

}  // namespace facerad
