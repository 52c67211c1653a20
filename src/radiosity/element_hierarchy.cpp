#include "radiosity/element_hierarchy.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "cluster/huge_pages.h"

namespace facerad {

void ElementMoments::add(const ElementMoments& o) {
  area_m2 += o.area_m2;
  area_weighted_centroid += o.area_weighted_centroid;
  vector_area += o.vector_area;
  for (int c = 0; c < 3; ++c) {
    emitted_power_vector[c] += o.emitted_power_vector[c];
    reflectance_moment[c] += o.reflectance_moment[c];
    reflectance_vector_area[c] += o.reflectance_vector_area[c];
  }
  reflectance_area += o.reflectance_area;
  emitted_power_w += o.emitted_power_w;
}

ElementMoments ElementMoments::scaled(float s) const {
  ElementMoments m;
  m.area_m2 = s * area_m2;
  m.area_weighted_centroid = s * area_weighted_centroid;
  m.vector_area = s * vector_area;
  for (int c = 0; c < 3; ++c) {
    m.emitted_power_vector[c] = s * emitted_power_vector[c];
    m.reflectance_moment[c] = reflectance_moment[c].scaled(s);
    m.reflectance_vector_area[c] = s * reflectance_vector_area[c];
  }
  m.reflectance_area = s * reflectance_area;
  m.emitted_power_w = s * emitted_power_w;
  return m;
}

// Union of two direction cones (as in pbrt-v4's DirectionCone::Union): the cone whose edge
// passes through the far edges of both, or the whole sphere when that would exceed π.
NormalCone NormalCone::merged(const NormalCone& a, const NormalCone& b) {
  if (a.empty) return b;
  if (b.empty) return a;
  const float theta_a = std::acos(std::clamp(a.cos_half_angle, -1.0f, 1.0f));
  const float theta_b = std::acos(std::clamp(b.cos_half_angle, -1.0f, 1.0f));
  const float theta_d = std::acos(std::clamp(a.axis.dot(b.axis), -1.0f, 1.0f));
  if (std::min(theta_d + theta_b, kPi) <= theta_a) return a;
  if (std::min(theta_d + theta_a, kPi) <= theta_b) return b;
  const float theta_o = 0.5f * (theta_a + theta_d + theta_b);
  if (theta_o >= kPi) return {a.axis, -1.0f, false};
  const float theta_r = theta_o - theta_a;
  Vec3f wr = a.axis.cross(b.axis);
  if (wr.squaredNorm() < 1e-12f) return {a.axis, -1.0f, false};
  Vec3f w = Eigen::AngleAxisf(theta_r, wr.normalized()) * a.axis;
  return {w.normalized(), std::cos(theta_o), false};
}

namespace {

ElementMoments face_moments(const ElementHierarchy& h, uint32_t f, const Vec3f& centroid) {
  ElementMoments m;
  const float a = h.face_area_m2[f];
  const Vec3f& n = h.face_normal[f];
  const Rgb& rho = h.face_reflectance[f];
  const Rgb& emit = h.face_emitted_radiosity[f];
  m.area_m2 = a;
  m.area_weighted_centroid = a * centroid;
  m.vector_area = a * n;
  for (int c = 0; c < 3; ++c) {
    m.emitted_power_vector[c] = emit[c] * a * n;
    m.reflectance_moment[c] = SymMat3::outer(n, rho[c] * a);
    m.reflectance_vector_area[c] = rho[c] * a * n;
  }
  m.reflectance_area = rho * a;
  m.emitted_power_w = emit * a;
  return m;
}

float triangle_radius(const std::array<Vec3f, 3>& t, const Vec3f& c) {
  return std::max({(t[0] - c).norm(), (t[1] - c).norm(), (t[2] - c).norm()});
}

std::array<Vec3f, 3> mesh_triangle(const TriangleMesh& mesh, uint32_t f) {
  return {mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2)};
}

// A temporary binary BVH over the cluster roots (median split of the root centroids along the
// longest axis); leaves are single roots. Only used to lay out the volume elements.
struct VolumeNode {
  int child[2] = {-1, -1};
  uint32_t root = kInvalidIndex;  // cluster node id at a leaf
  uint32_t first = 0, total = 0;  // range in the hierarchy's face_order
  ElementMoments moments;
  NormalCone cone;
  Vec3f centroid = Vec3f::Zero();
  float radius = 0;
};

// Sizes a large per-node array, asking the kernel for transparent huge pages first (Linux,
// THP in "madvise" mode as on the team's machine): over 1M faces the cluster arrays are ~230 MB,
// and zero-filling them in 4 KiB pages cost more CPU in page faults than the bottom-up pass
// itself (issue 4). The array's contents and type are unchanged; only its backing pages differ.
template <class T>
void resize_on_huge_pages(std::vector<T>& v, size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));  // cluster/huge_pages.h: a hint, failure is harmless
  v.resize(n);
}

}  // namespace

uint32_t ElementHierarchy::add_element(ElementKind k, uint32_t parent_element, uint32_t node_id, uint32_t first,
                                       uint32_t total) {
  const uint32_t e = uint32_t(kind.size());
  kind.push_back(k);
  parent.push_back(parent_element);
  first_child.push_back(kInvalidIndex);
  child_count.push_back(0);
  node.push_back(node_id);
  first_face.push_back(first);
  face_total.push_back(total);
  corners.push_back({Vec3f::Zero(), Vec3f::Zero(), Vec3f::Zero()});
  moments.emplace_back();
  centroid.push_back(Vec3f::Zero());
  cone.emplace_back();
  bounding_radius.push_back(0.0f);
  return e;
}

void ElementHierarchy::set_from_cluster_node(uint32_t e, uint32_t node_id) {
  if (node_id < tree->face_count) {
    set_planar(e, node_id, mesh_triangle(*mesh, node_id));
    return;
  }
  const uint32_t i = node_id - tree->face_count;
  moments[e] = cluster_moments[i];
  centroid[e] = cluster_centroid[i];
  cone[e] = cluster_cone[i];
  bounding_radius[e] = cluster_radius[i];
}

void ElementHierarchy::set_planar(uint32_t e, uint32_t triangle, const std::array<Vec3f, 3>& tri) {
  corners[e] = tri;
  const Vec3f c = (tri[0] + tri[1] + tri[2]) / 3.0f;
  const float sub_area = 0.5f * (tri[1] - tri[0]).cross(tri[2] - tri[0]).norm();
  const float face_area = face_area_m2[triangle];
  ElementMoments m = face_moments(*this, triangle, c);
  // A sub-triangle holds the fraction sub_area / face_area of its face's moments.
  if (face_area > 0 && sub_area != face_area) m = m.scaled(sub_area / face_area);
  m.area_weighted_centroid = m.area_m2 * c;
  moments[e] = m;
  centroid[e] = c;
  cone[e] = NormalCone::of(face_normal[triangle]);
  bounding_radius[e] = triangle_radius(tri, c);
}

bool ElementHierarchy::can_split(uint32_t e) const {
  if (has_children(e)) return true;
  switch (kind[e]) {
    case ElementKind::kVolume:
    case ElementKind::kCluster:
      return true;
    default:
      return options.min_element_area_m2 > 0 && moments[e].area_m2 >= 4.0f * options.min_element_area_m2;
  }
}

bool ElementHierarchy::can_split_near_contact(uint32_t e) const {
  const float finest = options.near_contact_min_element_area_m2;
  if (!(finest > 0) || finest >= options.min_element_area_m2 || has_children(e) || !is_planar(kind[e]))
    return can_split(e);
  return moments[e].area_m2 >= 4.0f * finest;
}

bool ElementHierarchy::materialize_children(uint32_t e, bool near_contact) {
  if (has_children(e)) return true;
  if (!(near_contact ? can_split_near_contact(e) : can_split(e))) return false;
  const ElementKind k = kind[e];
  if (k == ElementKind::kCluster) {
    const uint32_t cluster_node = node[e];
    const uint32_t base = first_face[e];
    const auto kids = tree->children[cluster_node];
    const uint32_t first = uint32_t(kind.size());
    for (uint32_t child : kids) {
      const uint32_t offset = tree->first_face[child] - tree->first_face[cluster_node];
      const ElementKind ck = child < tree->face_count ? ElementKind::kTriangle : ElementKind::kCluster;
      const uint32_t c = add_element(ck, e, child, base + offset, tree->face_total[child]);
      set_from_cluster_node(c, child);
    }
    first_child[e] = first;
    child_count[e] = uint8_t(kids.size());
    return true;
  }
  if (is_planar(k)) {
    const std::array<Vec3f, 3> t = corners[e];
    const uint32_t triangle = node[e], ff = first_face[e];
    const Vec3f ab = 0.5f * (t[0] + t[1]), bc = 0.5f * (t[1] + t[2]), ca = 0.5f * (t[2] + t[0]);
    // Counter-clockwise like the parent, so the children keep its front side.
    const std::array<std::array<Vec3f, 3>, 4> sub = {{{t[0], ab, ca}, {ab, t[1], bc}, {ca, bc, t[2]}, {ab, bc, ca}}};
    const uint32_t first = uint32_t(kind.size());
    for (const auto& s : sub) {
      const uint32_t c = add_element(ElementKind::kSubTriangle, e, triangle, ff, 1);
      set_planar(c, triangle, s);
    }
    first_child[e] = first;
    child_count[e] = 4;
    return true;
  }
  return false;  // volume nodes are materialised whole at build time
}

Vec3f ElementHierarchy::sample_point(uint32_t e, float u0, float u1, float u2, const Vec3f& facing,
                                     uint32_t& face) const {
  auto on_triangle = [](const std::array<Vec3f, 3>& t, float a, float b) {
    const float s = std::sqrt(a);
    return (1.0f - s) * t[0] + s * (1.0f - b) * t[1] + s * b * t[2];
  };
  if (is_planar(kind[e])) {
    face = node[e];
    return on_triangle(corners[e], u0, u1);
  }
  const uint32_t lo = first_face[e], hi = lo + face_total[e];
  const double base = face_area_prefix[lo], span = face_area_prefix[hi] - base;
  uint32_t f = face_order[lo];
  for (int attempt = 0; attempt < 4; ++attempt) {
    const double target = base + double(u0) * span;
    auto it = std::upper_bound(face_area_prefix.begin() + lo + 1, face_area_prefix.begin() + hi, target);
    const uint32_t slot = uint32_t(it - face_area_prefix.begin()) - 1;
    f = face_order[std::min(slot, hi - 1)];
    if (facing.isZero() || face_normal[f].dot(facing) > 0.0f) break;
    // Golden-ratio rotation of the face choice: a deterministic re-draw.
    u0 = u0 + 0.6180339887f;
    u0 -= std::floor(u0);
  }
  face = f;
  return on_triangle(mesh_triangle(*mesh, f), u1, u2);
}

ElementHierarchy build_element_hierarchy(const Scene& scene, const ClusterTree& tree,
                                         const ElementHierarchyOptions& options) {
  const TriangleMesh& mesh = scene.mesh;
  const uint32_t nf = uint32_t(mesh.triangle_count());
  if (tree.face_count != nf || tree.face_order.size() != nf)
    throw std::logic_error("cluster tree does not match the mesh (" + std::to_string(tree.face_count) + " vs " +
                           std::to_string(nf) + " triangles)");
  ElementHierarchy h;
  h.mesh = &mesh;
  h.tree = &tree;
  h.options = options;

  h.face_normal.resize(nf);
  h.face_area_m2.resize(nf);
  h.face_reflectance.resize(nf);
  h.face_emitted_radiosity.resize(nf);
  tbb::parallel_for(uint32_t(0), nf, [&](uint32_t f) {
    const Vec3f dn = mesh.double_area_normal(f);
    const float len = dn.norm();
    h.face_area_m2[f] = 0.5f * len;
    h.face_normal[f] = len > 0 ? Vec3f(dn / len) : Vec3f::Zero();
    const Material& m = scene.material_of(f);
    h.face_reflectance[f] = m.reflectance;
    h.face_emitted_radiosity[f] = m.emitted_radiosity();
  });

  // Bottom-up moments of the internal cluster nodes: children are formed before their parents.
  const size_t n_nodes = tree.node_count();
  const size_t n_internal = n_nodes > nf ? n_nodes - nf : 0;
  resize_on_huge_pages(h.cluster_moments, n_internal);
  resize_on_huge_pages(h.cluster_cone, n_internal);
  resize_on_huge_pages(h.cluster_radius, n_internal);
  resize_on_huge_pages(h.cluster_centroid, n_internal);
  auto node_summary = [&](uint32_t k, ElementMoments& m, NormalCone& cone, Vec3f& c, float& r) {
    if (k < nf) {
      const auto t = mesh_triangle(mesh, k);
      c = (t[0] + t[1] + t[2]) / 3.0f;
      m = face_moments(h, k, c);
      cone = NormalCone::of(h.face_normal[k]);
      r = triangle_radius(t, c);
    } else {
      const uint32_t i = k - nf;
      m = h.cluster_moments[i];
      cone = h.cluster_cone[i];
      c = h.cluster_centroid[i];
      r = h.cluster_radius[i];
    }
  };
  // A node's summary reads only its two children's, so the nodes of one height (1 + the larger
  // height of the children; faces are 0) are independent: the pass runs height by height, each
  // in parallel. Every node still sums its children in the same order as the serial formation-
  // order pass did, so the moments are bit-identical to it; only the schedule changes (issue 4:
  // over 1M faces, 32 levels, all but ~1k nodes in levels of >= 512; the pass is ~0.4 CPU-s
  // either way, so this helps the wall time only when a second core is free).
  std::vector<uint32_t> height(n_internal);
  uint32_t max_height = 0;
  for (size_t i = 0; i < n_internal; ++i) {
    const uint32_t k = uint32_t(nf + i);
    uint32_t hk = 0;
    for (uint32_t child : tree.children[k]) {
      if (child >= k) throw std::logic_error("cluster tree: a child is formed after its parent");
      hk = std::max(hk, child < nf ? 0u : height[child - nf]);
    }
    height[i] = hk + 1;
    max_height = std::max(max_height, hk + 1);
  }
  // Counting sort of the internal nodes by height: level_begin[l] .. level_begin[l + 1] in by_level.
  std::vector<uint32_t> level_begin(size_t(max_height) + 2, 0);
  for (size_t i = 0; i < n_internal; ++i) ++level_begin[height[i] + 1];
  std::partial_sum(level_begin.begin(), level_begin.end(), level_begin.begin());
  std::vector<uint32_t> by_level(n_internal);
  {
    std::vector<uint32_t> next(level_begin.begin(), level_begin.end() - 1);
    for (size_t i = 0; i < n_internal; ++i) by_level[next[height[i]]++] = uint32_t(i);
  }
  auto summarise_internal = [&](uint32_t i) {
    const uint32_t k = uint32_t(nf + i);
    const auto kids = tree.children[k];
    ElementMoments m;
    NormalCone cone;
    Vec3f cc[2];
    float rr[2];
    for (int j = 0; j < 2; ++j) {
      ElementMoments cm;
      NormalCone ccone;
      node_summary(kids[j], cm, ccone, cc[j], rr[j]);
      m.add(cm);
      cone = NormalCone::merged(cone, ccone);
    }
    const Vec3f c = m.area_m2 > 0 ? Vec3f(m.area_weighted_centroid / m.area_m2) : Vec3f(0.5f * (cc[0] + cc[1]));
    h.cluster_moments[i] = m;
    h.cluster_cone[i] = cone;
    h.cluster_centroid[i] = c;
    h.cluster_radius[i] = std::max((c - cc[0]).norm() + rr[0], (c - cc[1]).norm() + rr[1]);
  };
  // Levels of a few nodes (the top of a tree, or a long chain) run serially: a parallel_for per
  // level costs more than their work.
  constexpr uint32_t kParallelLevel = 512;
  for (uint32_t l = 1; l <= max_height; ++l) {
    const uint32_t lo = level_begin[l], hi = level_begin[l + 1];
    if (hi - lo < kParallelLevel) {
      for (uint32_t q = lo; q < hi; ++q) summarise_internal(by_level[q]);
    } else {
      tbb::parallel_for(tbb::blocked_range<uint32_t>(lo, hi, 256), [&](const tbb::blocked_range<uint32_t>& r) {
        for (uint32_t q = r.begin(); q < r.end(); ++q) summarise_internal(by_level[q]);
      });
    }
  }

  // Volume BVH over the roots; its leaf order lays out face_order.
  std::vector<uint32_t> roots = tree.roots;
  if (roots.empty() && nf > 0) throw std::logic_error("cluster tree has no roots");
  std::vector<VolumeNode> vnodes;
  h.face_order.reserve(nf);
  // Roots [back_begin, end) are the back sheets of closed two-sided shells
  // (ElementHierarchyOptions::two_sided_twin): the root node splits there instead of at the
  // median, so the fronts and these backs each get a subtree and no volume node below the root
  // holds both sides of a closed shell. A back sheet is a connected component of twins
  // (scene/two_sided.h), so its first face says which it is; it is closed when its vector area
  // vanishes (Σ A n = 0 for any closed surface; 1e-3 A allows float round-off and leaves every
  // open sheet, whose |N| is a fair part of A, with the fronts). Open sheets stay: their backs
  // are lit from the room (a lamp's upper side, a housing's inside), and moved to the back
  // subtree they made the classroom's lamp housings depend on the visibility samples (link seed
  // salts 0/1/2: lampbakgrijs +1.5/−6.2/−2.1% against HEAD, which moves by 0.05%).
  uint32_t back_begin = 0;
  if (!options.two_sided_twin.empty()) {
    const std::span<const uint32_t> twin = options.two_sided_twin;
    auto stays_front = [&](uint32_t r) {
      const uint32_t f = tree.face_order[tree.first_face[r]];
      if (f >= twin.size() || twin[f] == kInvalidIndex || twin[f] > f) return true;
      ElementMoments m; NormalCone cone; Vec3f c; float radius;
      node_summary(r, m, cone, c, radius);
      constexpr float kClosedFlatness = 1e-3f;
      return !(m.vector_area.norm() <= kClosedFlatness * m.area_m2);
    };
    back_begin = uint32_t(std::stable_partition(roots.begin(), roots.end(), stays_front) - roots.begin());
  }
  auto build = [&](auto&& self, uint32_t lo, uint32_t hi) -> int {
    const int id = int(vnodes.size());
    vnodes.emplace_back();
    VolumeNode v;
    v.first = uint32_t(h.face_order.size());
    if (hi - lo == 1) {
      const uint32_t r = roots[lo];
      v.root = r;
      const uint32_t start = tree.first_face[r];
      for (uint32_t i = 0; i < tree.face_total[r]; ++i) h.face_order.push_back(tree.face_order[start + i]);
      node_summary(r, v.moments, v.cone, v.centroid, v.radius);
    } else {
      Aabb box;
      std::vector<Vec3f> cs;
      for (uint32_t i = lo; i < hi; ++i) {
        ElementMoments m; NormalCone cone; Vec3f c; float r;
        node_summary(roots[i], m, cone, c, r);
        box.extend(c);
      }
      int axis = 0;
      box.extent().maxCoeff(&axis);
      const bool sides = lo == 0 && hi == roots.size() && back_begin > 0 && back_begin < hi;  // the root
      const uint32_t mid = sides ? back_begin : lo + (hi - lo) / 2;
      if (!sides) std::nth_element(roots.begin() + lo, roots.begin() + mid, roots.begin() + hi, [&](uint32_t a, uint32_t b) {
        ElementMoments m; NormalCone cone; Vec3f ca, cb; float r;
        node_summary(a, m, cone, ca, r);
        node_summary(b, m, cone, cb, r);
        return ca[axis] < cb[axis];
      });
      const int left = self(self, lo, mid);
      const int right = self(self, mid, hi);
      v.child[0] = left;
      v.child[1] = right;
      const VolumeNode& l = vnodes[left];
      const VolumeNode& rn = vnodes[right];
      v.moments = l.moments;
      v.moments.add(rn.moments);
      v.cone = NormalCone::merged(l.cone, rn.cone);
      v.centroid = v.moments.area_m2 > 0 ? Vec3f(v.moments.area_weighted_centroid / v.moments.area_m2)
                                         : Vec3f(0.5f * (l.centroid + rn.centroid));
      v.radius = std::max((v.centroid - l.centroid).norm() + l.radius, (v.centroid - rn.centroid).norm() + rn.radius);
    }
    v.total = uint32_t(h.face_order.size()) - v.first;
    vnodes[id] = v;
    return id;
  };
  if (nf == 0) return h;
  build(build, 0, uint32_t(roots.size()));
  if (h.face_order.size() != nf) throw std::logic_error("cluster tree roots do not cover every triangle once");

  h.face_area_prefix.resize(nf + 1);
  h.face_area_prefix[0] = 0;
  for (uint32_t i = 0; i < nf; ++i) h.face_area_prefix[i + 1] = h.face_area_prefix[i] + h.face_area_m2[h.face_order[i]];

  // Breadth-first materialisation of the volume nodes and the cluster roots.
  auto make_from_vnode = [&](int vi, uint32_t parent_element) {
    const VolumeNode& v = vnodes[vi];
    uint32_t e;
    if (v.root != kInvalidIndex) {
      const ElementKind k = v.root < nf ? ElementKind::kTriangle : ElementKind::kCluster;
      e = h.add_element(k, parent_element, v.root, v.first, v.total);
      h.set_from_cluster_node(e, v.root);
    } else {
      e = h.add_element(ElementKind::kVolume, parent_element, uint32_t(vi), v.first, v.total);
      h.moments[e] = v.moments;
      h.centroid[e] = v.centroid;
      h.cone[e] = v.cone;
      h.bounding_radius[e] = v.radius;
    }
    return e;
  };
  std::vector<std::pair<int, uint32_t>> queue;  // (volume node, element)
  queue.push_back({0, make_from_vnode(0, kInvalidIndex)});
  for (size_t q = 0; q < queue.size(); ++q) {
    const auto [vi, e] = queue[q];
    const VolumeNode& v = vnodes[vi];
    if (v.root != kInvalidIndex) continue;
    const uint32_t first = uint32_t(h.element_count());
    for (int j = 0; j < 2; ++j) queue.push_back({v.child[j], make_from_vnode(v.child[j], e)});
    h.first_child[e] = first;
    h.child_count[e] = 2;
  }
  return h;
}

}  // namespace facerad
