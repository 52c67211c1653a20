// The element hierarchy of face cluster radiosity (Willmott, Heckbert & Garland 1999) as flat
// arrays: volume nodes (a binary BVH over the roots of the cluster forest), then the face
// clusters, then the input triangles, then 4-way midpoint subdivisions of large triangles.
//
// Elements are materialised lazily, in the order the refinement first touches them (breadth
// first from the root), so the part of the hierarchy a solution uses is a small prefix of the
// arrays and a parent's id is always below its children's. The per-cluster moments that the
// vector formulation needs (area, vector area N, emitted power vector Pᵉ, reflectance moment M
// per channel...) are computed once bottom-up over the whole cluster forest (one linear pass in
// formation order) and copied into an element when it is materialised.
//
// Only one-sided faces are modelled: a face receives and emits on its front (counter-clockwise)
// side. Two-sided materials are split into twin one-sided faces before (scene/two_sided.h); the
// solver treats any left as front-only (and logs a warning).
#pragma once
#include <array>
#include <span>
#include <vector>

#include "cluster/cluster_tree.h"
#include "scene/scene.h"

namespace facerad {

// Symmetric 3x3 matrix (xx, yy, zz, xy, xz, yz): M = Σ ρ A n nᵀ of one colour channel.
struct SymMat3 {
  float xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;

  static SymMat3 outer(const Vec3f& n, float weight) {
    return {weight * n.x() * n.x(), weight * n.y() * n.y(), weight * n.z() * n.z(),
            weight * n.x() * n.y(), weight * n.x() * n.z(), weight * n.y() * n.z()};
  }
  Vec3f operator*(const Vec3f& v) const {
    return {xx * v.x() + xy * v.y() + xz * v.z(), xy * v.x() + yy * v.y() + yz * v.z(),
            xz * v.x() + yz * v.y() + zz * v.z()};
  }
  SymMat3& operator+=(const SymMat3& o) {
    xx += o.xx; yy += o.yy; zz += o.zz; xy += o.xy; xz += o.xz; yz += o.yz;
    return *this;
  }
  SymMat3 scaled(float s) const { return {s * xx, s * yy, s * zz, s * xy, s * xz, s * yz}; }
};

// Per colour channel: three vectors (one per R, G, B).
using ChannelVectors = std::array<Vec3f, 3>;

inline ChannelVectors zero_channel_vectors() { return {Vec3f::Zero(), Vec3f::Zero(), Vec3f::Zero()}; }

// Additive moments of a set of one-sided faces: everything the vector formulation reads.
struct ElementMoments {
  float area_m2 = 0;
  Vec3f area_weighted_centroid = Vec3f::Zero();  // Σ A c
  Vec3f vector_area = Vec3f::Zero();             // N = Σ A n
  ChannelVectors emitted_power_vector = zero_channel_vectors();  // Pᵉ = Σ Eᵉ A n
  std::array<SymMat3, 3> reflectance_moment;                     // M = Σ ρ A n nᵀ
  ChannelVectors reflectance_vector_area = zero_channel_vectors();  // Σ ρ A n (reflected power = this · Ẽ)
  Rgb reflectance_area = Rgb::Zero();  // Σ ρ A
  Rgb emitted_power_w = Rgb::Zero();   // Σ Eᵉ A

  void add(const ElementMoments& o);
  ElementMoments scaled(float s) const;  // a fraction s of a planar face (a sub-triangle)
};

// Directions within half_angle of axis; cos_half_angle = −1 is the whole sphere.
struct NormalCone {
  Vec3f axis = Vec3f(0, 0, 1);
  float cos_half_angle = 1.0f;
  bool empty = true;

  static NormalCone of(const Vec3f& direction) { return {direction, 1.0f, false}; }
  static NormalCone merged(const NormalCone& a, const NormalCone& b);  // smallest cone holding both
};

enum class ElementKind : uint8_t {
  kVolume,       // a node of the BVH over the cluster roots
  kCluster,      // an internal node of a face cluster tree
  kTriangle,     // an input triangle
  kSubTriangle,  // a 4-way midpoint subdivision of a triangle (or of a sub-triangle)
};

inline bool is_planar(ElementKind k) { return k == ElementKind::kTriangle || k == ElementKind::kSubTriangle; }

struct ElementHierarchyOptions {
  // Triangles are subdivided only while the children keep at least this area (m²).
  float min_element_area_m2 = 0.0f;
  // The same for the splits the near-contact occlusion rule asks for (refinement_oracle.h), which
  // cut receivers along the outline of a blocker that touches them and may go finer; 0: as above.
  float near_contact_min_element_area_m2 = 0.0f;
  // Per triangle its two-sided twin (TwoSidedSplit::twin, scene/two_sided.h), or empty; read
  // only while building. The back sheets of closed two-sided shells (a face whose twin has the
  // lower index, on a component of zero vector area) then get a volume subtree of their own under
  // the root, so that no volume node below it holds both sides of a closed shell: a link into
  // such a node spread V times its irradiance over both, lighting the inside of closed two-sided
  // objects (tests/radiosity/test_fcr_closed_box.cpp).
  std::span<const uint32_t> two_sided_twin;
};

struct ElementHierarchy {
  // Faces in hierarchy order: every element's faces are face_order[first_face .. first_face + face_total).
  std::vector<uint32_t> face_order;
  std::vector<double> face_area_prefix;  // size faces+1, prefix sums of areas in face_order (sampling by area)

  // Per triangle of the mesh.
  std::vector<Vec3f> face_normal;
  std::vector<float> face_area_m2;
  std::vector<Rgb> face_reflectance;
  std::vector<Rgb> face_emitted_radiosity;  // Eᵉ = π Le (front side)

  // Per element (materialised so far).
  std::vector<ElementKind> kind;
  std::vector<uint32_t> parent;       // kInvalidIndex for the root (element 0)
  std::vector<uint32_t> first_child;  // kInvalidIndex until the children are materialised
  std::vector<uint8_t> child_count;
  std::vector<uint32_t> node;         // cluster node id (kCluster), triangle id (planar), BVH node (kVolume)
  std::vector<uint32_t> first_face;
  std::vector<uint32_t> face_total;
  std::vector<std::array<Vec3f, 3>> corners;  // planar elements: the (sub-)triangle; others unused
  std::vector<ElementMoments> moments;
  std::vector<Vec3f> centroid;
  std::vector<NormalCone> cone;
  std::vector<float> bounding_radius;  // sphere about the centroid enclosing every face

  size_t element_count() const { return kind.size(); }
  bool has_children(uint32_t e) const { return first_child[e] != kInvalidIndex; }
  bool can_split(uint32_t e) const;
  // can_split against the near-contact minimum area (ElementHierarchyOptions).
  bool can_split_near_contact(uint32_t e) const;
  // Creates the children of e if they do not exist yet (not thread-safe). Returns false when e
  // cannot be split (a triangle at the minimum area; the near-contact one when near_contact).
  bool materialize_children(uint32_t e, bool near_contact = false);

  // A point uniformly distributed by area on the element (u in [0,1)³), and the face it lies on.
  // facing != 0: retries a few times to land on a face whose normal has a positive component
  // along `facing` (visibility rays should leave from faces that see the other element).
  Vec3f sample_point(uint32_t e, float u0, float u1, float u2, const Vec3f& facing, uint32_t& face) const;

  // Built by build_element_hierarchy; kept for lazy materialisation.
  const TriangleMesh* mesh = nullptr;
  const ClusterTree* tree = nullptr;
  ElementHierarchyOptions options;
  // Moments of every internal cluster node (index node − face_count), computed bottom-up once.
  std::vector<ElementMoments> cluster_moments;
  std::vector<NormalCone> cluster_cone;
  std::vector<float> cluster_radius;
  std::vector<Vec3f> cluster_centroid;

  // Construction helpers (used by build_element_hierarchy and materialize_children).
  uint32_t add_element(ElementKind k, uint32_t parent_element, uint32_t node_id, uint32_t first, uint32_t total);
  void set_from_cluster_node(uint32_t e, uint32_t node_id);
  void set_planar(uint32_t e, uint32_t triangle, const std::array<Vec3f, 3>& tri);
};

// The hierarchy with its volume BVH and the cluster roots materialised (element 0 is the root).
// The tree must cover every triangle of the mesh (its face_order is a permutation of them).
ElementHierarchy build_element_hierarchy(const Scene& scene, const ClusterTree& tree,
                                         const ElementHierarchyOptions& options);

}  // namespace facerad
