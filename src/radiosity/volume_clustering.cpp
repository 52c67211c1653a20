#include "radiosity/volume_clustering.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "scene/timer.h"

namespace facerad {
namespace {

struct Builder {
  const TriangleMesh& mesh;
  ClusterTree& tree;
  std::vector<Vec3f> centroid;
  uint32_t depth = 0;

  // Builds the node over face_order[first, first + count) and returns its id. Children are built
  // first, so a parent's id is above its children's (the element hierarchy accumulates moments in
  // increasing node order).
  uint32_t build(uint32_t first, uint32_t count, uint32_t level) {
    depth = std::max(depth, level);
    if (count == 1) {
      const uint32_t f = tree.face_order[first];
      tree.first_face[f] = first;
      tree.face_total[f] = 1;
      return f;
    }
    Aabb bounds;
    for (uint32_t i = first; i < first + count; ++i) bounds.extend(centroid[tree.face_order[i]]);
    const Vec3f extent = bounds.upper - bounds.lower;
    int axis = 0;
    if (extent.y() > extent[axis]) axis = 1;
    if (extent.z() > extent[axis]) axis = 2;
    const uint32_t half = count / 2;
    auto begin = tree.face_order.begin() + first;
    // Ties broken by face id so the split (and the whole tree) is deterministic.
    std::nth_element(begin, begin + half, begin + count, [&](uint32_t a, uint32_t b) {
      const float ca = centroid[a][axis], cb = centroid[b][axis];
      return ca < cb || (ca == cb && a < b);
    });
    const uint32_t left = build(first, half, level + 1);
    const uint32_t right = build(first + half, count - half, level + 1);
    const uint32_t node = uint32_t(tree.parent.size());
    tree.parent.push_back(kInvalidIndex);
    tree.children.push_back({left, right});
    tree.parent[left] = tree.parent[right] = node;
    tree.first_face.push_back(first);
    tree.face_total.push_back(count);
    return node;
  }
};

}  // namespace

ClusterTree build_volume_cluster_tree(const TriangleMesh& mesh, VolumeClusterStats* stats) {
  Timer timer;
  ClusterTree tree;
  const uint32_t nf = uint32_t(mesh.triangle_count());
  tree.face_count = nf;
  if (nf == 0) {
    if (stats) *stats = {};
    return tree;
  }
  const size_t reserve = 2 * size_t(nf) - 1;
  tree.parent.assign(nf, kInvalidIndex);
  tree.children.assign(nf, {kInvalidIndex, kInvalidIndex});
  tree.first_face.assign(nf, 0);
  tree.face_total.assign(nf, 1);
  tree.parent.reserve(reserve);
  tree.children.reserve(reserve);
  tree.first_face.reserve(reserve);
  tree.face_total.reserve(reserve);
  tree.face_order.resize(nf);
  std::iota(tree.face_order.begin(), tree.face_order.end(), 0u);

  Builder builder{mesh, tree, std::vector<Vec3f>(nf)};
  for (uint32_t f = 0; f < nf; ++f)
    builder.centroid[f] = (mesh.corner(f, 0) + mesh.corner(f, 1) + mesh.corner(f, 2)) / 3.0f;
  tree.roots = {builder.build(0, nf, 0)};

  // Geometry bottom-up: nodes are in post-order, so one increasing pass sees children first.
  const size_t n = tree.node_count();
  tree.cost.assign(n, 0.0f);
  tree.area.assign(n, 0.0f);
  tree.perimeter.assign(n, 0.0f);
  tree.plane_normal.assign(n, Vec3f::Zero());
  tree.plane_d.assign(n, 0.0f);
  tree.mean_normal.assign(n, Vec3f::Zero());
  tree.obb.assign(n, ClusterBox{});
  tree.aabb.assign(n, Aabb{});
  tree.fit_error.assign(n, 0.0f);
  std::vector<Vec3f> vector_area(n, Vec3f::Zero());    // Σ A n
  std::vector<Vec3f> weighted_centroid(n, Vec3f::Zero());  // Σ A c
  for (uint32_t f = 0; f < nf; ++f) {
    const Vec3f a = mesh.corner(f, 0), b = mesh.corner(f, 1), c = mesh.corner(f, 2);
    const Vec3f cross = (b - a).cross(c - a);
    const float area = 0.5f * cross.norm();
    tree.area[f] = area;
    tree.perimeter[f] = (b - a).norm() + (c - b).norm() + (a - c).norm();
    vector_area[f] = 0.5f * cross;
    weighted_centroid[f] = area * builder.centroid[f];
    tree.aabb[f].extend(a);
    tree.aabb[f].extend(b);
    tree.aabb[f].extend(c);
  }
  for (uint32_t i = nf; i < n; ++i) {
    const auto [l, r] = tree.children[i];
    tree.area[i] = tree.area[l] + tree.area[r];
    // Upper bound only (shared edges are not subtracted): volume clusters have no boundary notion.
    tree.perimeter[i] = tree.perimeter[l] + tree.perimeter[r];
    vector_area[i] = vector_area[l] + vector_area[r];
    weighted_centroid[i] = weighted_centroid[l] + weighted_centroid[r];
    tree.aabb[i] = tree.aabb[l];
    tree.aabb[i].extend(tree.aabb[r]);
    // Not planar: the solver must never treat a volume cluster as a fitted plane.
    tree.fit_error[i] = std::numeric_limits<float>::infinity();
  }
  for (uint32_t i = 0; i < n; ++i) {
    const float len = vector_area[i].norm();
    const Vec3f normal = len > 0.0f ? Vec3f(vector_area[i] / len) : Vec3f::Zero();
    tree.mean_normal[i] = normal;
    tree.plane_normal[i] = normal;
    const Vec3f center = tree.area[i] > 0.0f ? Vec3f(weighted_centroid[i] / tree.area[i]) : tree.aabb[i].lower;
    tree.plane_d[i] = -normal.dot(center);
    tree.obb[i].center = 0.5f * (tree.aabb[i].lower + tree.aabb[i].upper);
    tree.obb[i].set_axes(Mat3f::Identity());
    tree.obb[i].half_extent = 0.5f * (tree.aabb[i].upper - tree.aabb[i].lower);
  }
  if (stats) {
    stats->seconds = timer.seconds();
    stats->depth = builder.depth;
  }
  return tree;
}

}  // namespace facerad
