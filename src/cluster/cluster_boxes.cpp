#include "cluster/cluster_boxes.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace facerad {

namespace {

struct Interval3 {
  Vec3d lower = Vec3d::Constant(std::numeric_limits<double>::infinity());
  Vec3d upper = Vec3d::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3d& local) {
    lower = lower.cwiseMin(local);
    upper = upper.cwiseMax(local);
  }
};

// Exact extents of a node's vertices along its (float) axes, computed in double.
Interval3 exact_extents(const ClusterTree& tree, const TriangleMesh& mesh, uint32_t node, const Mat3d& axes_t) {
  Interval3 box;
  const uint32_t begin = tree.first_face[node], end = begin + tree.face_total[node];
  for (uint32_t k = begin; k < end; ++k) {
    uint32_t t = tree.face_order[k];
    for (int c = 0; c < 3; ++c) box.extend(axes_t * mesh.corner(t, c).cast<double>());
  }
  return box;
}

// Stores the interval as center + half extents, padded so that float round-off in
// Obb::contains (p − center, then a 3x3 product) cannot push an enclosed vertex outside.
void store_obb(ClusterBox& obb, const Mat3d& axes, const Interval3& box) {
  Vec3d mid = 0.5 * (box.lower + box.upper);
  Vec3d half = 0.5 * (box.upper - box.lower);
  Vec3d center = axes * mid;
  obb.center = center.cast<float>();
  // Float epsilon is 1.2e-7; the test's subtraction and dot products err by a few ulps of the
  // magnitudes involved: pad by 8 ulps of |center| + |half| (plus the centre's own rounding).
  double magnitude = center.cwiseAbs().maxCoeff() + half.sum();
  double pad = 1e-6 * magnitude + 1e-30;
  for (int k = 0; k < 3; ++k) obb.half_extent[k] = float(half[k] + pad);
}

void obb_corners(const ClusterBox& obb, Vec3d corners[8]) {
  Mat3d axes = obb.axes().cast<double>();
  Vec3d c = obb.center.cast<double>(), h = obb.half_extent.cast<double>();
  for (int i = 0; i < 8; ++i) {
    Vec3d sign((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    corners[i] = c + axes * sign.cwiseProduct(h);
  }
}

void aabb_corners(const Aabb& box, Vec3d corners[8]) {
  for (int i = 0; i < 8; ++i)
    corners[i] = Vec3d((i & 1) ? box.upper.x() : box.lower.x(), (i & 2) ? box.upper.y() : box.lower.y(),
                       (i & 4) ? box.upper.z() : box.lower.z());
}

}  // namespace

void set_exact_box(ClusterBox& box, const ClusterTree& tree, const TriangleMesh& mesh, uint32_t node) {
  Mat3d axes = box.axes().cast<double>();
  store_obb(box, axes, exact_extents(tree, mesh, node, axes.transpose()));
}

void set_merged_box(ClusterBox& box, const ClusterTree& tree, uint32_t node) {
  Mat3d axes = box.axes().cast<double>();
  Mat3d axes_t = axes.transpose();
  Interval3 merged;
  for (uint32_t child : tree.children[node]) {
    Vec3d corners[8];
    Interval3 from_obb, from_aabb;
    obb_corners(tree.obb[child], corners);
    for (const Vec3d& p : corners) from_obb.extend(axes_t * p);
    aabb_corners(tree.aabb[child], corners);
    for (const Vec3d& p : corners) from_aabb.extend(axes_t * p);
    merged.extend(from_obb.lower.cwiseMax(from_aabb.lower));
    merged.extend(from_obb.upper.cwiseMin(from_aabb.upper));
  }
  store_obb(box, axes, merged);
}

BoxTightness measure_box_tightness(const ClusterTree& tree, const TriangleMesh& mesh, const ClusterOptions& options,
                                   size_t max_nodes) {
  BoxTightness result;
  const uint32_t exact_limit = std::max<uint32_t>(1, options.exact_box_faces);
  std::vector<uint32_t> merged;
  for (uint32_t i = 0; i < tree.node_count(); ++i) {
    if (tree.face_total[i] > exact_limit) merged.push_back(i);
    else ++result.exact_nodes;
  }
  result.merged_nodes = merged.size();
  if (merged.size() > max_nodes) merged.erase(merged.begin(), merged.end() - max_nodes);
  std::vector<double> volume_ratio(merged.size()), extent_ratio(merged.size());
  tbb::parallel_for(size_t(0), merged.size(), [&](size_t j) {
    uint32_t node = merged[j];
    Mat3d axes = tree.obb[node].axes().cast<double>();
    Interval3 exact = exact_extents(tree, mesh, node, axes.transpose());
    Vec3d exact_half = 0.5 * (exact.upper - exact.lower);
    Vec3d stored_half = tree.obb[node].half_extent.cast<double>();
    double floor = 1e-3 * tree.aabb[node].diagonal();
    volume_ratio[j] = (exact_half.array() + floor).prod() / (stored_half.array() + floor).prod();
    extent_ratio[j] = exact_half.sum() / std::max(stored_half.sum(), 1e-300);
  });
  result.measured = merged.size();
  if (!merged.empty()) {
    result.mean_volume_ratio = result.mean_extent_ratio = 0;
    for (size_t j = 0; j < merged.size(); ++j) {
      result.mean_volume_ratio += volume_ratio[j] / merged.size();
      result.mean_extent_ratio += extent_ratio[j] / merged.size();
      result.min_volume_ratio = std::min(result.min_volume_ratio, volume_ratio[j]);
      result.min_extent_ratio = std::min(result.min_extent_ratio, extent_ratio[j]);
    }
  }
  return result;
}

}  // namespace facerad
