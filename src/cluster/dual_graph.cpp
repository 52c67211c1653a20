#include "cluster/dual_graph.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

namespace facerad {

namespace {

// +1 when triangle t traverses (a, b) as a→b, −1 as b→a, 0 when the edge is not one of its sides.
int traversal(const TriangleMesh& mesh, size_t t, uint32_t a, uint32_t b) {
  for (int k = 0; k < 3; ++k) {
    uint32_t from = mesh.indices[3 * t + k], to = mesh.indices[3 * t + (k + 1) % 3];
    if (from == a && to == b) return 1;
    if (from == b && to == a) return -1;
  }
  return 0;
}

}  // namespace

float triangle_perimeter(const TriangleMesh& mesh, const ModelFrame& frame, uint32_t t) {
  double perimeter = 0;
  for (int k = 0; k < 3; ++k) {
    const uint32_t a = mesh.indices[3 * size_t(t) + k], b = mesh.indices[3 * size_t(t) + (k + 1) % 3];
    if (a == b) continue;  // a repeated vertex: no edge
    perimeter += float((frame.to_model(mesh.positions[a]) - frame.to_model(mesh.positions[b])).norm());
  }
  return float(perimeter);
}

DualGraph build_dual_graph(const TriangleMesh& mesh, const MeshTopology& topology, const ModelFrame& frame) {
  DualGraph graph;
  const size_t n = mesh.triangle_count();
  const size_t edges = topology.edge_count();
  graph.face_perimeter.resize(n);

  // Lengths of every mesh edge in model units, once.
  std::vector<float> edge_length(edges);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, edges), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t e = r.begin(); e != r.end(); ++e) {
      Vec3d a = frame.to_model(mesh.positions[topology.edge_vertices[2 * e]]);
      Vec3d b = frame.to_model(mesh.positions[topology.edge_vertices[2 * e + 1]]);
      edge_length[e] = float((a - b).norm());
    }
  });
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(n)), [&](const tbb::blocked_range<uint32_t>& r) {
    for (uint32_t t = r.begin(); t != r.end(); ++t) graph.face_perimeter[t] = triangle_perimeter(mesh, frame, t);
  });

  for (size_t e = 0; e < edges; ++e)
    if (topology.edge_face_count(e) >= 3) ++graph.non_manifold_edges;

  // What triangle t emits: a dual edge per manifold mesh edge to a larger neighbour, several mesh
  // edges to the same neighbour summed into one (in the order of t's sides).
  auto emit = [&](uint32_t t, std::array<uint32_t, 2>* faces, float* length, size_t& conflicts) {
    int count = 0;
    for (int k = 0; k < 3; ++k) {
      uint32_t e = topology.face_edges[3 * t + k];
      if (e == kInvalidIndex || topology.edge_face_count(e) != 2) continue;
      const uint32_t* incident = &topology.edge_faces[topology.edge_face_offsets[e]];
      uint32_t other = incident[0] == t ? incident[1] : incident[0];
      if (other <= t) continue;  // emitted by the smaller triangle; also skips t == other
      bool merged = false;
      for (int j = 0; j < count; ++j) {
        if (faces[j][1] == other) {
          length[j] += edge_length[e];
          merged = true;
        }
      }
      if (merged) continue;
      uint32_t a = topology.edge_vertices[2 * e], b = topology.edge_vertices[2 * e + 1];
      if (traversal(mesh, t, a, b) * traversal(mesh, other, a, b) > 0) ++conflicts;
      faces[count] = {t, other};
      length[count] = edge_length[e];
      ++count;
    }
    return count;
  };
  graph.first_edge.assign(n + 1, 0);
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(n)), [&](const tbb::blocked_range<uint32_t>& r) {
    std::array<uint32_t, 2> faces[3];
    float length[3];
    size_t conflicts = 0;
    for (uint32_t t = r.begin(); t != r.end(); ++t) graph.first_edge[t + 1] = uint32_t(emit(t, faces, length, conflicts));
  });
  for (size_t t = 0; t < n; ++t) graph.first_edge[t + 1] += graph.first_edge[t];
  graph.faces.resize(graph.first_edge[n]);
  graph.length.resize(graph.first_edge[n]);
  std::atomic<size_t> conflicts_total{0};
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(n)), [&](const tbb::blocked_range<uint32_t>& r) {
    size_t conflicts = 0;
    for (uint32_t t = r.begin(); t != r.end(); ++t) {
      uint32_t first = graph.first_edge[t];
      emit(t, graph.faces.data() + first, graph.length.data() + first, conflicts);  // [first] is UB when empty
    }
    conflicts_total += conflicts;
  });
  graph.orientation_conflicts = conflicts_total;
  return graph;
}

int DualGraph::incident_edges(const MeshTopology& topology, uint32_t t, uint32_t out[3]) const {
  int count = 0;
  for (uint32_t j = first_edge[t]; j < first_edge[t + 1]; ++j) out[count++] = j;
  // Edges emitted by smaller neighbours: look each one up in that neighbour's (<= 3) emissions.
  for (int k = 0; k < 3; ++k) {
    uint32_t e = topology.face_edges[3 * t + k];
    if (e == kInvalidIndex || topology.edge_face_count(e) != 2) continue;
    const uint32_t* incident = &topology.edge_faces[topology.edge_face_offsets[e]];
    uint32_t other = incident[0] == t ? incident[1] : incident[0];
    if (other >= t) continue;
    for (uint32_t j = first_edge[other]; j < first_edge[other + 1]; ++j)
      if (faces[j][1] == t && std::find(out, out + count, j) == out + count) out[count++] = j;
  }
  std::sort(out, out + count);
  return count;
}

}  // namespace facerad
