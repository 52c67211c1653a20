// The face cluster hierarchy (Garland, Willmott & Heckbert 2001) as flat arrays: the contract
// between clustering and everything that consumes it (radiosity elements, cluster pictures).
//
// Nodes [0, face_count) are the leaves: node f is mesh triangle f. Internal nodes follow in the
// order they were formed by greedy dual-edge contraction, so node face_count + s was formed at
// step s. The result is a binary forest, one tree per edge-connected component.
#pragma once
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "scene/math.h"

namespace facerad {

// A node's oriented box, 40 bytes instead of Obb's 60: the frame is kept as a unit quaternion
// and expanded on demand. axes() is THE frame of the box (the extents were measured along exactly
// these float axes), so contains() is exact with no tolerance for boxes built that way.
struct ClusterBox {
  Vec3f center = Vec3f::Zero();
  Eigen::Quaternion<float, Eigen::DontAlign> rotation = Eigen::Quaternion<float, Eigen::DontAlign>::Identity();
  Vec3f half_extent = Vec3f::Zero();

  Mat3f axes() const { return rotation.toRotationMatrix(); }  // columns: the box's three axes
  void set_axes(const Mat3f& axes) { rotation = Eigen::Quaternionf(axes).normalized(); }
  Obb full() const { return Obb{center, axes(), half_extent}; }
  bool contains(const Vec3f& p, float tolerance = 0.0f) const { return full().contains(p, tolerance); }
  float volume() const { return 8.0f * half_extent.prod(); }
};
static_assert(sizeof(ClusterBox) == 40);

struct ClusterTree {
  uint32_t face_count = 0;

  // Per node (size node_count()).
  std::vector<uint32_t> parent;                  // kInvalidIndex for roots
  std::vector<std::array<uint32_t, 2>> children; // {kInvalidIndex, kInvalidIndex} for leaves
  std::vector<float> cost;                       // contraction cost E at formation, see cluster_cost.h (leaves: 0)
  std::vector<float> area;
  std::vector<float> perimeter;
  std::vector<Vec3f> plane_normal;               // best-fit plane n·x + d = 0, n agrees with mean_normal
  std::vector<float> plane_d;
  std::vector<Vec3f> mean_normal;                // area-weighted mean face normal (unit, or zero)
  std::vector<ClusterBox> obb;                   // in the PCA frame of the fit; encloses all its faces
                                                 // axes() columns: major, middle, normal (= plane_normal)
  std::vector<Aabb> aabb;
  // Added: Efit of the node, the area-weighted mean squared distance of its faces to its plane
  // (world units²; leaves 0). sqrt gives an RMS planarity error.
  std::vector<float> fit_error;
  // The node's faces are face_order[first_face[i] .. first_face[i] + face_total[i]).
  std::vector<uint32_t> first_face;
  std::vector<uint32_t> face_total;

  std::vector<uint32_t> face_order;  // permutation of triangle indices
  std::vector<uint32_t> roots;       // one per component

  size_t node_count() const { return parent.size(); }
  bool is_leaf(uint32_t node) const { return node < face_count; }
  // The contraction step that formed a node (leaves: kInvalidIndex): node face_count + s was
  // formed at step s, so it is derived, not stored.
  uint32_t step(uint32_t node) const { return node < face_count ? kInvalidIndex : node - face_count; }

  // The partition with exactly K clusters where components allow (at least one per component):
  // the state after n − K contractions in greedy order. Returns the cluster node ids. O(n).
  std::vector<uint32_t> partition(size_t clusters) const;
  // Per triangle, the index (into partition(K)) of the cluster that holds it.
  std::vector<uint32_t> partition_face_ids(size_t clusters) const;
  // Same, from a partition(K) result (avoids recomputing it).
  std::vector<uint32_t> face_ids_of(const std::vector<uint32_t>& clusters) const;
  // The clusters' irregularity γ = perimeter²/(4π·area) (0 without area).
  float irregularity(uint32_t node) const {
    return area[node] > 0.0f ? perimeter[node] * perimeter[node] / (4.0f * kPi * area[node]) : 0.0f;
  }
};

}  // namespace facerad
