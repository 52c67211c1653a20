#include "cluster/node_geometry.h"

#include <tbb/enumerable_thread_specific.h>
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

inline void prefetch_read(const void* p) { __builtin_prefetch(p, 0, 3); }
inline void prefetch_write(const void* p) { __builtin_prefetch(p, 1, 3); }

// How many nodes ahead of the one being finished its records are prefetched: enough to cover a
// memory latency (~100-200 ns) with the ~100 ns or more a node's plane fit and box take.
constexpr size_t kPrefetchAhead = 8;

// A subtree task's reusable lists (finish_subtree).
struct SubtreeScratch {
  std::vector<uint32_t> nodes;        // breadth first from the subtree's root
  std::vector<uint32_t> first_child;  // per entry, its first child's entry (the second's is next); leaves: none
  std::vector<uint32_t> sum_index;    // per entry, its quadric's place in sums; leaves: none
  std::vector<ClusterQuadric> sums;   // per internal entry, its quadric
};

struct Pass {
  ClusterTree& tree;
  const TriangleMesh& mesh;
  const ModelFrame frame;
  const uint32_t exact_limit;

  // An internal node whose children (c0, c1: tree.children[node]) are final, from its summed quadric.
  void finish_internal(uint32_t node, uint32_t c0, uint32_t c1, const ClusterQuadric& q) {
    store_node(tree, node, q, fit_plane(q, true), frame);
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

  // The subtree of `root` (internal), children before parents; returns root's quadric.
  //
  // Node ids follow the global greedy order, so a subtree's nodes lie scattered over the whole id
  // range: every node's children, face count and seven output records are cache misses. A
  // depth-first walk chases them one after the other (perf on the 1.31M sphere: 57% of the walk's
  // own samples at the load of children[node], 42% of store_node's at its stores). So the subtree is first
  // collected breadth first — a node's children are read long after they were prefetched, when
  // the sweep reaches them — and then finished in reverse (every child after its parent in the
  // sweep, so before it here), with the records of the node kPrefetchAhead places further on
  // prefetched. Each node's sums are its first child's plus its second's, as the contraction
  // added them (first + second, element by element), so every value is bit for bit the
  // depth-first walk's. Scratch, one per thread: at most 2·grain entries of 12 bytes and grain
  // quadrics (0.36 MB at grain 2048).
  ClusterQuadric finish_subtree(uint32_t root, SubtreeScratch& s) {
    s.nodes.clear();
    s.first_child.clear();
    s.sum_index.clear();
    s.nodes.push_back(root);
    uint32_t internal = 0;
    for (size_t i = 0; i < s.nodes.size(); ++i) {
      const uint32_t node = s.nodes[i];
      if (tree.is_leaf(node)) {
        s.first_child.push_back(kInvalidIndex);
        s.sum_index.push_back(kInvalidIndex);
        prefetch_read(&mesh.indices[3 * size_t(node)]);
        continue;
      }
      const auto [c0, c1] = tree.children[node];
      s.first_child.push_back(uint32_t(s.nodes.size()));
      s.sum_index.push_back(internal++);
      s.nodes.push_back(c0);
      s.nodes.push_back(c1);
      for (uint32_t c : {c0, c1})
        if (!tree.is_leaf(c)) prefetch_read(&tree.children[c]);
    }
    // Only internal nodes keep their sums (a leaf's are recomputed from the mesh for its one parent).
    s.sums.resize(internal);
    auto sums_of = [&](size_t entry) {
      return s.sum_index[entry] != kInvalidIndex ? s.sums[s.sum_index[entry]] : leaf_quadric(mesh, frame, s.nodes[entry]);
    };
    for (size_t i = s.nodes.size(); i-- > 0;) {
      if (i >= kPrefetchAhead) prefetch_records(s, i - kPrefetchAhead);
      if (s.sum_index[i] == kInvalidIndex) continue;  // a leaf: finished by the leaf pass
      const uint32_t k = s.first_child[i];
      ClusterQuadric& sum = s.sums[s.sum_index[i]];
      sum = sums_of(k) + sums_of(k + 1);  // first + second, the contraction's order
      finish_internal(s.nodes[i], s.nodes[k], s.nodes[k + 1], sum);
    }
    return s.sums[0];
  }

  // Starts loading what finishing entry j of the sweep reads and writes: a leaf's corners (its
  // sums), an internal node's face range, its children's boxes and its own output records. Only
  // addresses known from the scratch lists (no load here waits on a miss: the children's ids are
  // the sweep's, not tree.children's).
  void prefetch_records(const SubtreeScratch& s, size_t j) const {
    const uint32_t node = s.nodes[j];
    if (tree.is_leaf(node)) {
      const uint32_t* v = &mesh.indices[3 * size_t(node)];
      for (int c = 0; c < 3; ++c) prefetch_read(&mesh.positions[v[c]]);
      return;
    }
    prefetch_read(&tree.face_total[node]);
    prefetch_read(&tree.first_face[node]);
    prefetch_read(&tree.aabb[s.nodes[s.first_child[j]]]);
    prefetch_read(&tree.aabb[s.nodes[s.first_child[j] + 1]]);
    prefetch_write(&tree.area[node]);
    prefetch_write(&tree.plane_normal[node]);
    prefetch_write(&tree.plane_d[node]);
    prefetch_write(&tree.mean_normal[node]);
    prefetch_write(&tree.fit_error[node]);
    prefetch_write(&tree.obb[node]);
    prefetch_write(&tree.aabb[node]);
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

  // Subtrees of at most `grain` faces are independent tasks (640 at 1.31M faces); the nodes above
  // them are few in a balanced tree (~2n/grain) and go in formation order (children first). The
  // grain also bounds each thread's scratch (finish_subtree), which adds to the build's peak: at
  // n/256 faces (5120 at 1.31M) the scratch cost 3 bytes/face of peak, at 2048 it is 0.4 MB a thread.
  constexpr uint32_t grain = 2048;
  std::vector<uint32_t> tasks, above;
  for (uint32_t i = n; i < nodes; ++i) {
    if (tree.face_total[i] > grain) above.push_back(i);
    else if (tree.parent[i] == kInvalidIndex || tree.face_total[tree.parent[i]] > grain) tasks.push_back(i);
  }
  std::vector<ClusterQuadric> task_sums(tasks.size());
  tbb::enumerable_thread_specific<SubtreeScratch> scratches([] {
    SubtreeScratch s;
    s.nodes.reserve(2 * grain);
    s.first_child.reserve(2 * grain);
    s.sum_index.reserve(2 * grain);
    s.sums.reserve(grain);
    return s;
  });
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tasks.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
    Pass pass = prototype;
    SubtreeScratch& scratch = scratches.local();
    for (size_t j = r.begin(); j != r.end(); ++j) task_sums[j] = pass.finish_subtree(tasks[j], scratch);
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
    pass.finish_internal(node, tree.children[node][0], tree.children[node][1], above_sums[j]);
  }

  // A cluster without area has no fit plane of its own: put its plane through its box centre
  // (the normal is its mean normal or +z, see plane_fit.h).
  tbb::parallel_for(size_t(0), nodes, [&](size_t i) {
    if (!(tree.area[i] > 0.0f)) tree.plane_d[i] = -tree.plane_normal[i].vector().dot(tree.aabb[i].center());
  });
}

}  // namespace facerad
