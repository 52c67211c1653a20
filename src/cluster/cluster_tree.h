// The face cluster hierarchy (Garland, Willmott & Heckbert 2001) as flat arrays: the contract
// between clustering and everything that consumes it (radiosity elements, cluster pictures).
//
// Nodes [0, face_count) are the leaves: node f is mesh triangle f. Internal nodes follow in the
// order they were formed by greedy dual-edge contraction, so node face_count + s was formed at
// step s. The result is a binary forest, one tree per edge-connected component.
#pragma once
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "scene/math.h"

namespace facerad {

// A unit quaternion in 8 bytes ("smallest three"): the index of its largest component (made
// positive, q and −q are one rotation) and the other three, each within ±1/√2, on 20 bits as
// k·(1/√2)/K with |k| <= K = 2^19 − 1 (so 0 is exact: the identity decodes to the identity). The
// step is 1.35e-6, so the decoded rotation is within ~3e-6 rad of the encoded one; it is
// re-normalised on decoding, so its matrix is orthonormal to float precision. Default: identity.
struct PackedRotation {
  uint64_t bits = 0;

  static constexpr double kRange = 0.70710678118654752440;  // 1/√2
  static constexpr int64_t kSteps = (int64_t(1) << 19) - 1;
  static constexpr uint64_t kMask = (uint64_t(1) << 20) - 1;

  PackedRotation() { *this = PackedRotation(Eigen::Quaternionf::Identity()); }
  explicit PackedRotation(const Eigen::Quaternionf& rotation) {
    double q[4] = {rotation.x(), rotation.y(), rotation.z(), rotation.w()};
    int largest = 0;
    for (int i = 1; i < 4; ++i)
      if (std::abs(q[i]) > std::abs(q[largest])) largest = i;
    const double sign = q[largest] < 0 ? -1.0 : 1.0;
    bits = uint64_t(largest);
    int shift = 2;
    for (int i = 0; i < 4; ++i) {
      if (i == largest) continue;
      double unit = std::clamp(sign * q[i] / kRange, -1.0, 1.0);
      bits |= uint64_t(std::llround(unit * double(kSteps)) + kSteps) << shift;
      shift += 20;
    }
  }
  Eigen::Quaternionf quaternion() const {
    const int largest = int(bits & 3);
    double q[4];
    double sum = 0;
    int shift = 2;
    for (int i = 0; i < 4; ++i) {
      if (i == largest) continue;
      q[i] = double(int64_t((bits >> shift) & kMask) - kSteps) / double(kSteps) * kRange;
      sum += q[i] * q[i];
      shift += 20;
    }
    q[largest] = std::sqrt(std::max(0.0, 1.0 - sum));
    return Eigen::Quaternionf(float(q[3]), float(q[0]), float(q[1]), float(q[2])).normalized();
  }
};

// A node's oriented box, 32 bytes instead of Obb's 60: the frame is kept as a packed unit
// quaternion and expanded on demand. axes() is THE frame of the box (the extents were measured
// along exactly these decoded float axes), so contains() is exact with no tolerance for boxes
// built that way.
struct ClusterBox {
  Vec3f center = Vec3f::Zero();
  Vec3f half_extent = Vec3f::Zero();
  PackedRotation rotation;

  Mat3f axes() const { return rotation.quaternion().toRotationMatrix(); }  // columns: the box's three axes
  void set_axes(const Mat3f& axes) { rotation = PackedRotation(Eigen::Quaternionf(axes).normalized()); }
  Obb full() const { return Obb{center, axes(), half_extent}; }
  bool contains(const Vec3f& p, float tolerance = 0.0f) const { return full().contains(p, tolerance); }
  float volume() const { return 8.0f * half_extent.prod(); }
};
static_assert(sizeof(ClusterBox) == 32);

// A unit (or zero) normal in 4 bytes: octahedral encoding on 2 x 16 bits (angular error below
// 1e-4 rad), decoded normalised. Converts to and from Vec3f, so it reads and writes like one.
struct PackedNormal {
  static constexpr int16_t kZero = -32768;  // never produced by the encoding (it clamps to ±32767)
  int16_t u = kZero, v = kZero;

  PackedNormal() = default;
  template <class Derived>
  PackedNormal(const Eigen::MatrixBase<Derived>& normal) {  // NOLINT: implicit, reads like a Vec3f
    Vec3f n = normal.template cast<float>();
    float l1 = std::abs(n.x()) + std::abs(n.y()) + std::abs(n.z());
    if (!(l1 > 0.0f) || !std::isfinite(l1)) return;
    float x = n.x() / l1, y = n.y() / l1;
    if (n.z() < 0.0f) {  // fold the lower hemisphere over the diagonals
      float fx = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
      float fy = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
      x = fx;
      y = fy;
    }
    u = int16_t(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f));
    v = int16_t(std::lround(std::clamp(y, -1.0f, 1.0f) * 32767.0f));
  }
  operator Vec3f() const {  // NOLINT: implicit, reads like a Vec3f
    if (u == kZero) return Vec3f::Zero();
    float x = u / 32767.0f, y = v / 32767.0f;
    float z = 1.0f - std::abs(x) - std::abs(y);
    if (z < 0.0f) {
      float fx = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
      float fy = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
      x = fx;
      y = fy;
    }
    return Vec3f(x, y, z).normalized();
  }
  Vec3f vector() const { return *this; }
  friend bool operator==(const PackedNormal&, const PackedNormal&) = default;
};
static_assert(sizeof(PackedNormal) == 4);

struct ClusterTree {
  uint32_t face_count = 0;

  // Per node (size node_count()).
  std::vector<uint32_t> parent;                  // kInvalidIndex for roots
  std::vector<std::array<uint32_t, 2>> children; // {kInvalidIndex, kInvalidIndex} for leaves
  std::vector<float> cost;                       // contraction cost E at formation, see cluster_cost.h (leaves: 0)
  std::vector<float> area;
  std::vector<float> perimeter;
  // Best-fit plane n·x + d = 0, n agrees with mean_normal. n is stored packed (1e-4 rad, 4 bytes
  // instead of 12: 16 bytes per face) and d is the plane through the cluster's centroid with the
  // stored n, so the stored plane is consistent in itself; obb axes()·z is the same normal at 3e-6 rad.
  std::vector<PackedNormal> plane_normal;
  std::vector<float> plane_d;
  std::vector<PackedNormal> mean_normal;         // area-weighted mean face normal (unit, or zero; 1e-4 rad)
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
