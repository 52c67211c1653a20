// Bounding boxes of every cluster node, without the O(n²) cost of propagating vertex sets up an
// unbalanced tree:
// - AABB: exact at every node (a leaf's triangle, then the union of the children's boxes, which
//   loses nothing).
// - OBB, in the node's PCA frame (obb[i].axes(), set by the node geometry pass): for nodes with at most
//   ClusterOptions::exact_box_faces faces, the exact extents of their vertices along the axes;
//   above that, a conservative merge: each child's extent along the parent's axes is taken as the
//   tighter of the projections of its OBB's and its AABB's 8 corners (both enclose the child),
//   and the parent's extent is the union over the two children. Every box encloses every vertex
//   of its faces; half extents are padded by a few float ulps of the box's magnitude so that the
//   float test Obb::contains holds without a tolerance.
#pragma once
#include "cluster/cluster_options.h"
#include "cluster/cluster_tree.h"
#include "scene/triangle_mesh.h"

namespace facerad {

// The node geometry pass (node_geometry.h) calls these once per node, children before parents.

// The exact extents of the node's vertices along box.axes() (the rotation must be set); needs
// first_face / face_total / face_order.
void set_exact_box(ClusterBox& box, const ClusterTree& tree, const TriangleMesh& mesh, uint32_t node);
// The conservative merge of the children's OBBs and AABBs along box.axes() (the children's boxes
// must be final).
void set_merged_box(ClusterBox& box, const ClusterTree& tree, uint32_t node);

// How tight the conservative boxes are: for the merged (non-exact) nodes, the exact extents of
// their vertices in the same frame, against the stored box. Costs O(Σ faces of those nodes);
// at most max_nodes of them (the largest ids, i.e. the coarsest) are measured.
struct BoxTightness {
  size_t exact_nodes = 0;        // boxes computed exactly
  size_t merged_nodes = 0;       // boxes merged from children
  size_t measured = 0;
  // exact / stored, per merged node: volume (with each half extent floored at 1e-3 of the node's
  // AABB diagonal so flat clusters compare sensibly) and the sum of the three half extents.
  double mean_volume_ratio = 1, min_volume_ratio = 1;
  double mean_extent_ratio = 1, min_extent_ratio = 1;
};
BoxTightness measure_box_tightness(const ClusterTree& tree, const TriangleMesh& mesh, const ClusterOptions& options,
                                   size_t max_nodes = 4000);

}  // namespace facerad
