#include "cluster/node_geometry.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <utility>

#include "cluster/cluster_boxes.h"
#include "cluster/huge_pages.h"
#include "cluster/model_frame.h"
#include "cluster/plane_fit.h"

namespace facerad {

namespace {

struct Triangle {
  Vec3d p[3];  // model coordinates
};

Triangle model_triangle(const TriangleMesh& mesh, const ModelFrame& frame, uint32_t t) {
  return {{frame.to_model(mesh.corner(t, 0)), frame.to_model(mesh.corner(t, 1)), frame.to_model(mesh.corner(t, 2))}};
}

ClusterQuadric leaf_quadric(const TriangleMesh& mesh, const ModelFrame& frame, uint32_t t) {
  Triangle tri = model_triangle(mesh, frame, t);
  return ClusterQuadric::triangle(tri.p[0], tri.p[1], tri.p[2]);
}

// A leaf's plane is its triangle's own plane (exact, not a fit). Its PCA frame is the in-plane
// eigenvectors of Z: a 2x2 symmetric problem in closed form (no 3x3 eigen-solve per triangle).
PlaneFit leaf_fit(const ClusterQuadric& q, const Triangle& tri) {
  const Vec3d &p0 = tri.p[0], &p1 = tri.p[1], &p2 = tri.p[2];
  Vec3d cross = (p1 - p0).cross(p2 - p0);
  double len = cross.norm();
  if (!(len > 0.0) || !(q.area > 0.0)) return fit_plane(q, true);
  PlaneFit fit;
  const Vec3d normal = cross / len;
  const Vec3d helper = std::abs(normal.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  const Vec3d u = helper.cross(normal).normalized(), v = normal.cross(u);
  const Vec3d b = q.b();
  const Mat3d z = q.second_moment.full() - (b * b.transpose()) / q.area;
  const double zuu = u.dot(z * u), zuv = u.dot(z * v), zvv = v.dot(z * v);
  // Larger eigenvalue of [[zuu, zuv], [zuv, zvv]] and its eigenvector, from whichever of the two
  // rows of (M − λ1·I) is better conditioned.
  const double half_gap = 0.5 * (zuu - zvv);
  const double lambda1 = 0.5 * (zuu + zvv) + std::sqrt(half_gap * half_gap + zuv * zuv);
  Eigen::Vector2d e0(zuv, lambda1 - zuu), e1(lambda1 - zvv, zuv);
  Eigen::Vector2d e = e0.squaredNorm() > e1.squaredNorm() ? e0 : e1;
  Vec3d major = e.x() * u + e.y() * v;
  if (major.norm() > 1e-9 * (zuu + zvv) && major.norm() > 0.0) major.normalize();
  else major = (p1 - p0).normalized();  // isotropic (an equilateral triangle): any in-plane axis
  fit.frame.col(0) = major;
  fit.frame.col(1) = normal.cross(major);
  fit.frame.col(2) = normal;
  fit.normal = normal;
  fit.d = -normal.dot((p0 + p1 + p2) / 3.0);
  fit.min_eigenvalue = 0.0;
  return fit;
}

// The node's values in world units (the quadric and fit are in model units).
void store_node(ClusterTree& tree, uint32_t node, const ClusterQuadric& q, const PlaneFit& fit, const ModelFrame& frame) {
  const double s = frame.scale;
  tree.area[node] = float(q.area * s * s);
  const PackedNormal normal(fit.normal);
  tree.plane_normal[node] = normal;
  // The fit plane passes through the centroid b/c (model units): in world units through
  // s·b/c + center, here with the normal as stored. (A cluster without area is given a plane
  // through its box centre afterwards.)
  const Vec3d stored = normal.vector().cast<double>();
  const Vec3d centroid = q.area > 0.0 ? Vec3d(s * q.b() / q.area + frame.center) : Vec3d(frame.center);
  tree.plane_d[node] = float(-stored.dot(centroid));
  tree.fit_error[node] = float(fit_error(q, fit) * s * s);
  Vec3d an = q.area_normal();
  double len = an.norm();
  tree.mean_normal[node] = len > 0.0 ? Vec3f((an / len).cast<float>()) : Vec3f::Zero();
  tree.obb[node].set_axes(fit.frame.cast<float>());
}

struct Pass {
  ClusterTree& tree;
  const TriangleMesh& mesh;
  const ModelFrame frame;
  const uint32_t exact_limit;

  // An internal node whose children are final, from its summed quadric.
  void finish_internal(uint32_t node, const ClusterQuadric& q) {
    store_node(tree, node, q, fit_plane(q, true), frame);
    auto [c0, c1] = tree.children[node];
    tree.aabb[node] = tree.aabb[c0];
    tree.aabb[node].extend(tree.aabb[c1]);
    if (tree.face_total[node] <= exact_limit) set_exact_box(tree.obb[node], tree, mesh, node);
    else set_merged_box(tree.obb[node], tree, node);
  }

  void finish_leaf(uint32_t t) {
    Triangle tri = model_triangle(mesh, frame, t);
    ClusterQuadric q = ClusterQuadric::triangle(tri.p[0], tri.p[1], tri.p[2]);
    store_node(tree, t, q, leaf_fit(q, tri), frame);
    Aabb box;
    for (int c = 0; c < 3; ++c) box.extend(mesh.corner(t, c));
    tree.aabb[t] = box;
    set_exact_box(tree.obb[t], tree, mesh, t);
  }

  // The subtree of `root` (internal), children before parents; returns root's quadric. An
  // explicit post-order walk: only the quadrics of the pending left siblings on the current path
  // are held (O(depth), not one per subtree node: a few MB less at the build's peak).
  ClusterQuadric finish_subtree(uint32_t root, std::vector<std::pair<uint32_t, bool>>& path,
                                std::vector<ClusterQuadric>& pending) {
    path.clear();
    pending.clear();
    path.push_back({root, false});
    while (!path.empty()) {
      auto& [node, expanded] = path.back();
      if (tree.is_leaf(node)) {
        pending.push_back(leaf_quadric(mesh, frame, node));
        path.pop_back();
      } else if (!expanded) {
        expanded = true;
        const auto [c0, c1] = tree.children[node];
        path.push_back({c1, false});
        path.push_back({c0, false});  // first child first: its sums are below its sibling's
      } else {
        const uint32_t done = node;
        path.pop_back();
        ClusterQuadric second = pending.back();
        pending.pop_back();
        pending.back() += second;  // first + second, the contraction's order
        finish_internal(done, pending.back());
      }
    }
    return pending.back();
  }
};

}  // namespace

void compute_node_geometry(ClusterTree& tree, const TriangleMesh& mesh, const ClusterOptions& options) {
  const uint32_t n = tree.face_count;
  const size_t nodes = tree.node_count();
  assign_on_huge_pages(tree.area, nodes, 0.0f);
  assign_on_huge_pages(tree.plane_normal, nodes, PackedNormal(Vec3f::UnitZ()));
  assign_on_huge_pages(tree.plane_d, nodes, 0.0f);
  assign_on_huge_pages(tree.mean_normal, nodes, PackedNormal());
  assign_on_huge_pages(tree.fit_error, nodes, 0.0f);
  assign_on_huge_pages(tree.obb, nodes);
  assign_on_huge_pages(tree.aabb, nodes);
  const Pass prototype{tree, mesh, ModelFrame::of(mesh), std::max<uint32_t>(1, options.exact_box_faces)};

  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, n, 1024), [&](const tbb::blocked_range<uint32_t>& r) {
    Pass pass = prototype;
    for (uint32_t t = r.begin(); t != r.end(); ++t) pass.finish_leaf(t);
  });

  // Subtrees of at most `grain` faces are independent tasks (a few hundred at 1M faces); the
  // nodes above them are few in a balanced tree and go in formation order (children first).
  const uint32_t grain = std::max<uint32_t>(2048, n / 256);
  std::vector<uint32_t> tasks, above;
  for (uint32_t i = n; i < nodes; ++i) {
    if (tree.face_total[i] > grain) above.push_back(i);
    else if (tree.parent[i] == kInvalidIndex || tree.face_total[tree.parent[i]] > grain) tasks.push_back(i);
  }
  std::vector<ClusterQuadric> task_sums(tasks.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tasks.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    Pass pass = prototype;
    std::vector<std::pair<uint32_t, bool>> path;
    std::vector<ClusterQuadric> pending;
    for (size_t j = r.begin(); j != r.end(); ++j) task_sums[j] = pass.finish_subtree(tasks[j], path, pending);
  });
  // tasks and above are in increasing id order: a child's sums by binary search.
  std::vector<ClusterQuadric> above_sums(above.size());
  Pass pass = prototype;
  auto sums_of = [&](uint32_t node) -> ClusterQuadric {
    if (tree.is_leaf(node)) return leaf_quadric(mesh, pass.frame, node);
    auto t = std::lower_bound(tasks.begin(), tasks.end(), node);
    if (t != tasks.end() && *t == node) return task_sums[size_t(t - tasks.begin())];
    return above_sums[size_t(std::lower_bound(above.begin(), above.end(), node) - above.begin())];
  };
  for (size_t j = 0; j < above.size(); ++j) {
    const uint32_t node = above[j];
    above_sums[j] = sums_of(tree.children[node][0]) + sums_of(tree.children[node][1]);
    pass.finish_internal(node, above_sums[j]);
  }

  // A cluster without area has no fit plane of its own: put its plane through its box centre
  // (the normal is its mean normal or +z, see plane_fit.h).
  tbb::parallel_for(size_t(0), nodes, [&](size_t i) {
    if (!(tree.area[i] > 0.0f)) tree.plane_d[i] = -tree.plane_normal[i].vector().dot(tree.aabb[i].center());
  });
}

}  // namespace facerad
