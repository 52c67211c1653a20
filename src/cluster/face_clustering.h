// Building the face cluster hierarchy (Garland, Willmott & Heckbert 2001, section 3): per-face
// quadrics, the dual graph, greedy contraction of the least-cost dual edge until every
// edge-connected component (in the dual graph's sense, see dual_graph.h) is one cluster, then
// the contiguous face order and the boxes (cluster_boxes.h).
#pragma once
#include "cluster/cluster_options.h"
#include "cluster/cluster_tree.h"
#include "scene/mesh_topology.h"

namespace facerad {

ClusterTree build_cluster_tree(const TriangleMesh& mesh, const MeshTopology& topology,
                               const ClusterOptions& options = {}, ClusterStats* stats = nullptr);

// Only the contraction: parent, children, cost and perimeter per node (no face order, no node
// geometry, no boxes: compute_node_geometry in node_geometry.h does those), for measuring the
// phases separately.
ClusterTree contract_dual_graph(const TriangleMesh& mesh, const MeshTopology& topology,
                                const ClusterOptions& options, ClusterStats* stats);

// first_face / face_total / face_order from the parent/children arrays, in O(n): each root's
// faces follow the previous root's, and a node's first child's faces come before its second's.
void assign_face_ranges(ClusterTree& tree);

}  // namespace facerad
