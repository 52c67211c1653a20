// Everything a cluster node holds that is a function of its faces alone — area, fit plane, mean
// normal, Efit, PCA frame, OBB, AABB — computed after the contraction instead of during it.
//
// Why after: the greedy contraction is sequential; the full eigen-solve with frame, the
// world-unit conversions and the per-node stores were a third of its loop. Here subtrees are
// independent, so the pass runs in parallel (TBB over subtrees of at most a few thousand faces,
// then the few nodes above them in formation order), and the contraction's working memory is
// already freed when the node arrays are allocated (lower peak memory).
//
// The quadrics are re-summed bottom-up in the same order the contraction summed them (a node's
// first child's sums plus its second's, children[0] being the cluster that lived in the lower
// slot), so every value is bit for bit what the contraction saw.
#pragma once
#include "cluster/cluster_options.h"
#include "cluster/cluster_tree.h"
#include "scene/triangle_mesh.h"

namespace facerad {

// Requires parent / children / perimeter (from the contraction) and first_face / face_total /
// face_order (assign_face_ranges). Fills area, plane_normal, plane_d, mean_normal, fit_error,
// obb and aabb (see cluster_boxes.h for the boxes).
void compute_node_geometry(ClusterTree& tree, const TriangleMesh& mesh, const ClusterOptions& options);

}  // namespace facerad
