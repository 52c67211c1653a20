// The dual graph of a welded triangle mesh: a node per triangle, a dual edge per mesh edge shared
// by exactly two triangles, carrying that edge's length (model units, see model_frame.h).
//
// Non-manifold input, decided here once for every consumer:
// - A mesh edge with three or more incident faces (a fin, a T-junction, two solids touching
//   along an edge, or a duplicated face) produces NO dual edge: it is a boundary edge of every
//   face around it. Pairing the faces around such an edge has no canonical answer, and joining
//   all pairs would count the edge's length more often than it appears in any perimeter
//   (ρ1 + ρ2 − 2·shared would go negative). Faces joined only through such edges end up in
//   different trees of the forest.
// - An orientation conflict (a two-face edge traversed in the same direction by both faces, i.e.
//   one face is flipped) still produces a dual edge: the faces are neighbours on the surface and
//   the fit plane does not care about winding. The orientation quadric (Edir) sees the opposed
//   normals and makes such merges expensive, so a flipped face joins its neighbours late.
// - A mesh edge used twice by the same face, or a self-loop of a face with a repeated vertex
//   (MeshTopology gives it no edge), produces nothing.
// - Two faces sharing several mesh edges get ONE dual edge whose length is the sum.
// - Degenerate (zero-area) faces are nodes like any other; their quadrics are zero.
#pragma once
#include <array>
#include <vector>

#include "cluster/model_frame.h"
#include "scene/mesh_topology.h"

namespace facerad {

struct DualGraph {
  std::vector<std::array<uint32_t, 2>> faces;  // per dual edge, the two triangles (first < second)
  std::vector<float> length;                   // shared boundary length, model units
  std::vector<float> face_perimeter;           // per triangle, model units
  // Dual edges emitted by triangle t (as faces[j][0]): j in [first_edge[t], first_edge[t + 1]).
  std::vector<uint32_t> first_edge;
  size_t non_manifold_edges = 0;               // mesh edges with 3+ faces (no dual edge)
  size_t orientation_conflicts = 0;            // dual edges whose two faces disagree in winding

  size_t edge_count() const { return faces.size(); }
  // The (at most 3) dual edges incident to triangle t, in increasing id order; returns the count.
  int incident_edges(const MeshTopology& topology, uint32_t t, uint32_t out[3]) const;
};

// A triangle's perimeter in model units, THE one definition (the dual graph's face_perimeter, the
// contraction's leaf slots and the tree's leaf perimeters all come from it): each side's length
// rounded to float, summed in double in side order, rounded to float. A side whose two corners are
// one vertex (MeshTopology gives it no edge) adds nothing. A side's length is symmetric in its two
// ends (a − b is exactly −(b − a)), so it equals the float length of that mesh edge.
float triangle_perimeter(const TriangleMesh& mesh, const ModelFrame& frame, uint32_t t);

// Dual edges are emitted in order of their first triangle, so edge ids follow the face order.
// Built in parallel (count, scan, fill); the result does not depend on the thread count.
DualGraph build_dual_graph(const TriangleMesh& mesh, const MeshTopology& topology, const ModelFrame& frame);

}  // namespace facerad
