// Imprinting outlines of near-parallel polygons across thin gaps (see imprint.h for why and how).
#include "scene/imprint.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "scene/disjoint_sets.h"
#include "scene/mesh_topology.h"

namespace facerad {
namespace {

struct ImprintPolygon {
  double area = 0.0;
  Vec3d normal = Vec3d::Zero();  // unit, the largest triangle's (all are within max_angle_deg)
  Vec3d point = Vec3d::Zero();   // on the plane (the largest triangle's centroid)
  Aabb bounds;
  std::vector<uint32_t> triangles;
  std::vector<uint32_t> outline;  // topology edges on the polygon's boundary
};

// A static bounding volume hierarchy over triangle boxes (median split on the longest axis): the
// partner search must not be O(n²) on million-triangle meshes.
struct ImprintBoxTree {
  struct Node {
    Aabb box;
    uint32_t first = 0, count = 0;  // leaf: items[first, first + count); inner: count == 0
    uint32_t left = 0, right = 0;
  };
  std::vector<Node> nodes;
  std::vector<uint32_t> items;

  ImprintBoxTree(const std::vector<Aabb>& boxes) : items(boxes.size()) {
    std::iota(items.begin(), items.end(), 0u);
    if (!boxes.empty()) build(boxes, 0, uint32_t(items.size()));
  }
  uint32_t build(const std::vector<Aabb>& boxes, uint32_t first, uint32_t last) {
    const uint32_t id = uint32_t(nodes.size());
    nodes.emplace_back();
    Aabb box, centres;
    for (uint32_t i = first; i < last; ++i) box.extend(boxes[items[i]]), centres.extend(boxes[items[i]].center());
    nodes[id].box = box;
    if (last - first <= 8) {
      nodes[id].first = first, nodes[id].count = last - first;
      return id;
    }
    int axis = 0;
    centres.extent().maxCoeff(&axis);
    const uint32_t mid = (first + last) / 2;
    std::nth_element(items.begin() + first, items.begin() + mid, items.begin() + last, [&](uint32_t a, uint32_t b) {
      return boxes[a].center()[axis] < boxes[b].center()[axis];
    });
    const uint32_t l = build(boxes, first, mid), r = build(boxes, mid, last);
    nodes[id].left = l, nodes[id].right = r;
    return id;
  }
  template <class F>
  void query(const Aabb& q, F&& visit) const {
    if (nodes.empty()) return;
    std::vector<uint32_t> stack{0};
    while (!stack.empty()) {
      const Node& n = nodes[stack.back()];
      stack.pop_back();
      if ((n.box.upper.array() < q.lower.array()).any() || (n.box.lower.array() > q.upper.array()).any()) continue;
      if (n.count) {
        for (uint32_t i = n.first; i < n.first + n.count; ++i) visit(items[i]);
      } else {
        stack.push_back(n.left), stack.push_back(n.right);
      }
    }
  }
};

Vec3d imprint_to_d(const Vec3f& v) { return v.cast<double>(); }

// A cutting plane: through one outline edge of S, containing S's normal; its trace on B's plane
// is the edge's projection. `id` is the outline edge's topology index (unique in the mesh).
struct ImprintCut {
  Vec3d m;        // unit plane normal
  double offset;  // m · x = offset on the plane
  uint32_t id;
  // A corner this close to the line counts as on it: 1e-4 of the outline polygon's size, so a
  // receiver tessellated with an edge or vertex a hair off the lamp's outline gets no sliver (the
  // 1M museum's ceiling lights: 101 triangles under 1e-8 m², down to 1.5e-10, with the scene
  // tolerance alone); the outline then passes within 1e-4 of its size of where it was.
  double snap;
  double side(const Vec3d& x) const { return m.dot(x) - offset; }
};

// A vertex of a piece and the edge that leaves it: which original (topology) edge it lies on and
// which cut made it (kInvalidIndex: none).
struct ImprintCorner {
  uint32_t vertex;
  Vec3d p;
  uint32_t on_edge = kInvalidIndex;  // the edge from this corner to the next lies on this topology edge
  uint32_t on_cut = kInvalidIndex;   // ... or on this cut's line
};
using ImprintPiece = std::vector<ImprintCorner>;

// Cuts every piece of one triangle that `cut` crosses (see imprint.h). New vertices are shared
// through `points`: a crossing of a topology edge is keyed by (edge, cut), a crossing of another
// cut's line inside the triangle by (triangle, the two cuts).
struct ImprintCutter {
  const TriangleMesh& mesh;
  const MeshTopology& topology;
  double tolerance;  // |side| below this: the corner is on the line (scene units; at least, see snap)
  std::vector<Vec3f>& positions;
  std::map<std::tuple<uint32_t, uint32_t, uint32_t, uint32_t>, uint32_t> points;
  std::vector<std::vector<std::pair<double, uint32_t>>> edge_points;  // per topology edge: (t along it, vertex)

  uint32_t crossing(uint32_t triangle, const ImprintCorner& a, const ImprintCorner& b, const ImprintCut& cut,
                    Vec3d& p) {
    if (a.on_edge != kInvalidIndex) {
      const uint32_t e = a.on_edge;
      const auto key = std::make_tuple(0u, e, cut.id, 0u);
      const Vec3d v0 = imprint_to_d(mesh.positions[topology.edge_vertices[2 * e]]);
      const Vec3d v1 = imprint_to_d(mesh.positions[topology.edge_vertices[2 * e + 1]]);
      const double s0 = cut.side(v0), s1 = cut.side(v1);
      const double t = std::clamp(s0 / (s0 - s1), 0.0, 1.0);
      p = v0 + t * (v1 - v0);
      auto [it, fresh] = points.try_emplace(key, uint32_t(positions.size()));
      if (fresh) {
        // Another outline on the same line (a row of lamps shares its edges' lines) may have
        // crossed this edge already, in the triangle across it: the same point, one vertex.
        const double length = (v1 - v0).norm();
        for (const auto& [t_old, v_old] : edge_points[e])
          if (std::abs(t_old - t) * length <= tolerance) it->second = v_old;
        if (it->second == positions.size()) {
          positions.push_back(p.cast<float>());
          edge_points[e].emplace_back(t, it->second);
        }
      }
      p = imprint_to_d(positions[it->second]);
      return it->second;
    }
    // On an earlier cut's line inside this triangle: the two lines meet once.
    const uint32_t c = a.on_cut;
    const auto key = std::make_tuple(1u, triangle, std::min(c, cut.id), std::max(c, cut.id));
    // Canonical order of the edge's ends (by vertex id) so both pieces compute the same point.
    const ImprintCorner& u = a.vertex < b.vertex ? a : b;
    const ImprintCorner& w = a.vertex < b.vertex ? b : a;
    const double su = cut.side(u.p), sw = cut.side(w.p);
    p = u.p + std::clamp(su / (su - sw), 0.0, 1.0) * (w.p - u.p);
    auto [it, fresh] = points.try_emplace(key, uint32_t(positions.size()));
    if (fresh) positions.push_back(p.cast<float>());
    p = imprint_to_d(positions[it->second]);
    return it->second;
  }

  void cut_pieces(uint32_t triangle, std::vector<ImprintPiece>& pieces, const ImprintCut& cut) {
    std::vector<ImprintPiece> out;
    out.reserve(pieces.size() + 4);
    for (ImprintPiece& piece : pieces) {
      const size_t n = piece.size();
      std::vector<double> s(n);
      bool negative = false, positive = false;
      for (size_t i = 0; i < n; ++i) {
        s[i] = cut.side(piece[i].p);
        if (std::abs(s[i]) <= std::max(tolerance, cut.snap)) s[i] = 0.0;
        negative |= s[i] < 0.0, positive |= s[i] > 0.0;
      }
      if (!negative || !positive) {
        out.push_back(std::move(piece));
        continue;
      }
      ImprintPiece halves[2];  // [0]: side < 0, [1]: side > 0
      for (size_t i = 0; i < n; ++i) {
        const ImprintCorner& a = piece[i];
        const ImprintCorner& b = piece[(i + 1) % n];
        const double sa = s[i], sb = s[(i + 1) % n];
        if (sa == 0.0) {
          // On the line: a corner of both halves. The half that the edge a→b enters keeps a's
          // edge label; the other half's next corner is across the cut.
          ImprintCorner on_line = a;
          for (int h = 0; h < 2; ++h) {
            ImprintCorner c = on_line;
            const bool enters = (h == 0 && sb < 0.0) || (h == 1 && sb > 0.0);
            if (!enters) c.on_edge = kInvalidIndex, c.on_cut = cut.id;
            halves[h].push_back(c);
          }
          continue;
        }
        const int h = sa > 0.0;
        halves[h].push_back(a);
        if (sb != 0.0 && (sb > 0.0) != (sa > 0.0)) {
          Vec3d p;
          const uint32_t v = crossing(triangle, a, b, cut, p);
          ImprintCorner x{v, p, a.on_edge, a.on_cut};  // continues a's edge into the other half
          ImprintCorner y{v, p, kInvalidIndex, cut.id};  // runs along the cut in this half
          halves[h].push_back(y);
          halves[1 - h].push_back(x);
        }
      }
      // A corner exactly on the line closes its half along the cut: the corner pushed just before
      // it keeps its label, and the on-line corner labelled "enters" was set above.
      for (auto& half : halves)
        if (half.size() >= 3) out.push_back(std::move(half));
    }
    pieces = std::move(out);
  }
};

// The fan rule of imprint.h. A corner is strict unless it was inserted on a side (a T-junction
// point, collinear with its neighbours by construction: decided by how it came, not by a float
// collinearity test, which round-off would fool on small pieces far from the origin).
void triangulate_imprint_piece(const std::vector<uint32_t>& loop, const std::vector<bool>& inserted,
                               const std::vector<Vec3f>& positions, std::vector<Vec3f>& centres, uint32_t base,
                               std::vector<uint32_t>& indices) {
  const size_t n = loop.size();
  if (n == 3) {
    indices.insert(indices.end(), {loop[0], loop[1], loop[2]});
    return;
  }
  for (size_t i = 0; i < n; ++i)
    if (!inserted[i] && !inserted[(i + 1) % n] && !inserted[(i + n - 1) % n]) {
      for (size_t k = 1; k + 1 < n; ++k) indices.insert(indices.end(), {loop[i], loop[(i + k) % n], loop[(i + k + 1) % n]});
      return;
    }
  Vec3d centre = Vec3d::Zero();
  for (size_t i = 0; i < n; ++i) centre += imprint_to_d(loop[i] < base ? positions[loop[i]] : centres[loop[i] - base]);
  const uint32_t c = base + uint32_t(centres.size());
  centres.push_back((centre / double(n)).cast<float>());
  for (size_t i = 0; i < n; ++i) indices.insert(indices.end(), {c, loop[i], loop[(i + 1) % n]});
}

// The early out: is any non-emitting triangle parallel to an emitting one and within a gap
// bound that no polygon of the emitter's object exceeds (0.1 · √(the object's emitting area))?
// Triangle-level and parallel, without topology: a mesh with no lamp near a parallel face (every
// scaling-study statue) costs a tree query per triangle, not the topology (bunny00, 75k
// triangles, no emitter: 0.27 CPU-s with the topology first, measured).
bool imprint_candidates_exist(const Scene& scene, double cos_parallel, float max_gap_fraction, double min_gap) {
  const TriangleMesh& mesh = scene.mesh;
  const size_t n = mesh.triangle_count();
  std::vector<double> emitting_area(scene.objects.size() + 1, 0.0);
  std::vector<uint32_t> emitters;
  for (uint32_t t = 0; t < n; ++t)
    if (scene.material_of(t).is_emitter()) {
      emitters.push_back(t);
      emitting_area[std::min<size_t>(mesh.object[t], scene.objects.size())] += mesh.area(t);
    }
  if (emitters.empty()) return false;
  std::vector<Aabb> boxes(emitters.size());
  for (size_t i = 0; i < emitters.size(); ++i) {
    const uint32_t t = emitters[i];
    const float gap = max_gap_fraction * float(std::sqrt(emitting_area[std::min<size_t>(mesh.object[t], scene.objects.size())]));
    for (int k = 0; k < 3; ++k) boxes[i].extend(mesh.corner(t, k));
    boxes[i].lower.array() -= gap, boxes[i].upper.array() += gap;
  }
  const ImprintBoxTree tree(boxes);
  std::atomic<bool> found{false};
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(n), 8192), [&](const tbb::blocked_range<uint32_t>& range) {
    for (uint32_t b = range.begin(); b != range.end() && !found.load(std::memory_order_relaxed); ++b) {
      if (scene.material_of(b).is_emitter()) continue;
      const Vec3d nb = mesh.double_area_normal(b).cast<double>();
      if (nb.squaredNorm() == 0.0) continue;
      Aabb box;
      for (int k = 0; k < 3; ++k) box.extend(mesh.corner(b, k));
      tree.query(box, [&](uint32_t i) {
        const uint32_t s = emitters[i];
        const Vec3d ns = mesh.double_area_normal(s).cast<double>();
        if (ns.squaredNorm() == 0.0 || std::abs(nb.dot(ns)) < cos_parallel * nb.norm() * ns.norm()) return;
        const double d = nb.normalized().dot(imprint_to_d(mesh.centroid(s)) - imprint_to_d(mesh.corner(b, 0)));
        if (std::abs(d) > min_gap) found.store(true, std::memory_order_relaxed);
      });
    }
  });
  return found.load();
}

}  // namespace

std::optional<ImprintResult> imprint_near_parallel_faces(const Scene& scene, const ImprintOptions& options) {
  const TriangleMesh& mesh = scene.mesh;
  const size_t n = mesh.triangle_count();
  if (n == 0) return std::nullopt;
  const double cos_parallel = std::cos(double(options.max_angle_deg) * kPiD / 180.0);
  const double diagonal = mesh.bounds().diagonal();
  const double min_gap = double(options.min_gap_fraction) * diagonal;
  if (!imprint_candidates_exist(scene, cos_parallel, options.max_gap_fraction, min_gap)) return std::nullopt;
  const MeshTopology topology = build_topology(mesh);

  std::vector<Vec3d> normal(n);
  std::vector<double> area(n);
  for (size_t t = 0; t < n; ++t) {
    const Vec3d a = imprint_to_d(mesh.corner(t, 0)), b = imprint_to_d(mesh.corner(t, 1)), c = imprint_to_d(mesh.corner(t, 2));
    const Vec3d cr = (b - a).cross(c - a);
    area[t] = 0.5 * cr.norm();
    normal[t] = area[t] > 0.0 ? Vec3d(cr / cr.norm()) : Vec3d::Zero();
  }
  auto centroid = [&](size_t t) -> Vec3d { return (imprint_to_d(mesh.corner(t, 0)) + imprint_to_d(mesh.corner(t, 1)) + imprint_to_d(mesh.corner(t, 2))) / 3.0; };

  // Polygons: triangles joined across manifold edges when they share material, object and plane.
  DisjointSets sets(n);  // triangles grouped into polygons
  for (size_t e = 0; e < topology.edge_count(); ++e) {
    if (topology.edge_face_count(e) != 2) continue;
    const uint32_t f = topology.edge_faces[topology.edge_face_offsets[e]];
    const uint32_t g = topology.edge_faces[topology.edge_face_offsets[e] + 1];
    if (mesh.material[f] != mesh.material[g] || mesh.object[f] != mesh.object[g]) continue;
    if (area[f] == 0.0 || area[g] == 0.0 || normal[f].dot(normal[g]) < cos_parallel) continue;
    const double length = (imprint_to_d(mesh.positions[topology.edge_vertices[2 * e]]) -
                           imprint_to_d(mesh.positions[topology.edge_vertices[2 * e + 1]])).norm();
    if (std::abs(normal[f].dot(centroid(g) - centroid(f))) > 1e-4 * length) continue;
    sets.unite(f, g);
  }
  std::vector<uint32_t> polygon_of(n);
  std::vector<ImprintPolygon> polygons;
  {
    std::vector<uint32_t> root_id(n, kInvalidIndex);
    for (uint32_t t = 0; t < n; ++t) {
      const uint32_t r = sets.find(t);
      if (root_id[r] == kInvalidIndex) root_id[r] = uint32_t(polygons.size()), polygons.emplace_back();
      polygon_of[t] = root_id[r];
      ImprintPolygon& P = polygons[root_id[r]];
      if (P.triangles.empty() || area[t] > area[P.triangles.front()]) {
        P.normal = normal[t], P.point = centroid(t);
        P.triangles.insert(P.triangles.begin(), t);  // the largest first
      } else {
        P.triangles.push_back(t);
      }
      P.area += area[t];
      for (int k = 0; k < 3; ++k) P.bounds.extend(mesh.corner(t, k));
    }
    for (uint32_t t = 0; t < n; ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t e = topology.face_edges[3 * t + k];
        bool inside = false;
        for (uint32_t j = topology.edge_face_offsets[e]; j < topology.edge_face_offsets[e + 1]; ++j) {
          const uint32_t g = topology.edge_faces[j];
          inside |= g != t && polygon_of[g] == polygon_of[t] && topology.edge_face_count(e) == 2;
        }
        if (!inside) polygons[polygon_of[t]].outline.push_back(e);
      }
  }

  // Partners: a tree over the outline polygons' gap boxes, queried with every triangle's box (in
  // parallel: each triangle writes only its own list). O(n log k) for k outline polygons.
  std::vector<uint32_t> outline_polygons;
  std::vector<Aabb> gap_boxes;
  std::vector<double> max_gap_of;
  for (uint32_t s = 0; s < polygons.size(); ++s) {
    const ImprintPolygon& S = polygons[s];
    if (S.area <= 0.0 || S.outline.empty()) continue;
    if (!scene.materials[mesh.material[S.triangles.front()]].is_emitter()) continue;
    const double max_gap = double(options.max_gap_fraction) * std::sqrt(S.area);
    if (max_gap <= min_gap) continue;
    Aabb box = S.bounds;
    box.lower.array() -= float(max_gap), box.upper.array() += float(max_gap);
    outline_polygons.push_back(s), gap_boxes.push_back(box), max_gap_of.push_back(max_gap);
  }
  if (outline_polygons.empty()) return std::nullopt;
  const ImprintBoxTree tree(gap_boxes);
  std::vector<std::vector<uint32_t>> outlines_on(n);  // per receiving triangle: the polygons S
  tbb::parallel_for(tbb::blocked_range<uint32_t>(0, uint32_t(n), 4096), [&](const tbb::blocked_range<uint32_t>& range) {
    for (uint32_t b = range.begin(); b != range.end(); ++b) {
      if (area[b] == 0.0) continue;
      Aabb box;
      for (int k = 0; k < 3; ++k) box.extend(mesh.corner(b, k));
      tree.query(box, [&](uint32_t i) {
        const uint32_t s = outline_polygons[i];
        const ImprintPolygon& S = polygons[s];
        const ImprintPolygon& P = polygons[polygon_of[b]];
        if (polygon_of[b] == s || !(P.area > S.area)) return;
        if (std::abs(normal[b].dot(S.normal)) < cos_parallel) return;
        // Every outline vertex of S on the same side of B's plane, within the gap.
        const Vec3d origin = imprint_to_d(mesh.corner(b, 0));
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (uint32_t e : S.outline)
          for (int k = 0; k < 2; ++k) {
            const double d = normal[b].dot(imprint_to_d(mesh.positions[topology.edge_vertices[2 * e + k]]) - origin);
            lo = std::min(lo, d), hi = std::max(hi, d);
          }
        const bool front = lo > min_gap && hi <= max_gap_of[i];
        const bool back = hi < -min_gap && lo >= -max_gap_of[i];
        if (!front && !(back && scene.materials[mesh.material[b]].two_sided)) return;
        outlines_on[b].push_back(s);
      });
      std::sort(outlines_on[b].begin(), outlines_on[b].end());  // the cut order: independent of the tree
    }
  });

  // Cut the receivers.
  std::vector<Vec3f> positions = mesh.positions;
  ImprintCutter cutter{mesh, topology, 1e-6 * diagonal, positions, {}, {}};
  cutter.edge_points.resize(topology.edge_count());
  std::vector<std::vector<ImprintPiece>> pieces_of(n);
  size_t pairs = 0;
  std::vector<bool> cut_any(n, false);
  for (uint32_t b = 0; b < n; ++b) {
    if (outlines_on[b].empty()) continue;
    std::vector<ImprintPiece> pieces(1);
    for (int k = 0; k < 3; ++k)
      pieces[0].push_back({mesh.indices[3 * b + k], imprint_to_d(mesh.corner(b, k)), topology.face_edges[3 * b + k], kInvalidIndex});
    const Vec3d nb = normal[b];
    // B's corners in its own plane, for "does this outline edge cross B" (its projection).
    const Vec3d c0 = imprint_to_d(mesh.corner(b, 0)), c1 = imprint_to_d(mesh.corner(b, 1)), c2 = imprint_to_d(mesh.corner(b, 2));
    for (uint32_t s : outlines_on[b]) {
      const ImprintPolygon& S = polygons[s];
      bool used = false;
      for (uint32_t e : S.outline) {
        const Vec3d p = imprint_to_d(mesh.positions[topology.edge_vertices[2 * e]]);
        const Vec3d q = imprint_to_d(mesh.positions[topology.edge_vertices[2 * e + 1]]);
        // Clip the projected segment p→q to B's triangle (three half-planes in B's plane).
        double t0 = 0.0, t1 = 1.0;
        const Vec3d corner[3] = {c0, c1, c2};
        for (int k = 0; k < 3 && t0 <= t1; ++k) {
          const Vec3d inward = nb.cross(corner[(k + 1) % 3] - corner[k]);  // CCW triangle: points inside
          const double a = inward.dot(p - corner[k]), d = inward.dot(q - p);
          if (std::abs(d) < 1e-30) {
            if (a < 0.0) t1 = -1.0;
          } else if (d > 0.0) {
            t0 = std::max(t0, -a / d);
          } else {
            t1 = std::min(t1, -a / d);
          }
        }
        if (t0 >= t1) continue;  // the edge's projection misses B (or only touches it)
        Vec3d m = (q - p).cross(S.normal);
        if (m.norm() == 0.0) continue;
        m.normalize();
        cutter.cut_pieces(b, pieces, ImprintCut{m, m.dot(p), e, 1e-4 * std::sqrt(S.area)});
        used = true;
      }
      pairs += used;
    }
    if (pieces.size() > 1) pieces_of[b] = std::move(pieces), cut_any[b] = true;
  }

  // Assemble: every triangle in order (objects keep contiguous ranges), pieces and T-junction
  // points inserted, each polygon fanned.
  const uint32_t base = uint32_t(positions.size());
  for (auto& points : cutter.edge_points) std::sort(points.begin(), points.end());
  bool any_edge_point = false;
  for (const auto& points : cutter.edge_points) any_edge_point |= !points.empty();
  if (!any_edge_point && std::none_of(cut_any.begin(), cut_any.end(), [](bool c) { return c; })) return std::nullopt;

  ImprintResult result;
  result.scene = scene;
  result.pairs = pairs;
  TriangleMesh& out = result.scene.mesh;
  out.indices.clear(), out.material.clear(), out.object.clear(), out.source_face.clear();
  std::vector<Vec3f> centres;  // fan centres, appended after `positions`
  std::vector<bool> inserted;
  auto loop_with_edge_points = [&](const ImprintPiece& piece, std::vector<uint32_t>& loop) {
    loop.clear(), inserted.clear();
    for (size_t i = 0; i < piece.size(); ++i) {
      const ImprintCorner& a = piece[i];
      const ImprintCorner& b = piece[(i + 1) % piece.size()];
      loop.push_back(a.vertex), inserted.push_back(false);
      if (a.on_edge == kInvalidIndex || cutter.edge_points[a.on_edge].empty()) continue;
      const uint32_t e = a.on_edge;
      const Vec3d v0 = imprint_to_d(mesh.positions[topology.edge_vertices[2 * e]]);
      const Vec3d dir = imprint_to_d(mesh.positions[topology.edge_vertices[2 * e + 1]]) - v0;
      const double ta = (a.p - v0).dot(dir) / dir.squaredNorm(), tb = (b.p - v0).dot(dir) / dir.squaredNorm();
      const auto& points = cutter.edge_points[e];
      const double eps = 1e-9;
      if (ta < tb) {
        for (const auto& [t, v] : points)
          if (t > ta + eps && t < tb - eps && v != a.vertex && v != b.vertex) loop.push_back(v), inserted.push_back(true);
      } else {
        for (auto it = points.rbegin(); it != points.rend(); ++it)
          if (it->first < ta - eps && it->first > tb + eps && it->second != a.vertex && it->second != b.vertex)
            loop.push_back(it->second), inserted.push_back(true);
      }
    }
  };
  std::vector<uint32_t> loop, tri;
  size_t split = 0;
  for (uint32_t t = 0; t < n; ++t) {
    std::vector<ImprintPiece> own;
    const std::vector<ImprintPiece>* pieces = &pieces_of[t];
    if (!cut_any[t]) {
      bool touched = false;
      for (int k = 0; k < 3; ++k) touched |= !cutter.edge_points[topology.face_edges[3 * t + k]].empty();
      if (!touched) {
        for (int k = 0; k < 3; ++k) out.indices.push_back(mesh.indices[3 * t + k]);
        out.material.push_back(mesh.material[t]), out.object.push_back(mesh.object[t]);
        out.source_face.push_back(mesh.source_face[t]), result.original.push_back(t);
        continue;
      }
      own.resize(1);
      for (int k = 0; k < 3; ++k)
        own[0].push_back({mesh.indices[3 * t + k], imprint_to_d(mesh.corner(t, k)), topology.face_edges[3 * t + k], kInvalidIndex});
      pieces = &own;
    }
    tri.clear();
    for (const ImprintPiece& piece : *pieces) {
      loop_with_edge_points(piece, loop);
      triangulate_imprint_piece(loop, inserted, positions, centres, base, tri);
    }
    if (tri.size() == 3 && std::equal(tri.begin(), tri.end(), mesh.indices.begin() + 3 * t)) {
      // unchanged after all (the points on its edges were its own corners)
    } else {
      ++split;
    }
    for (size_t i = 0; i < tri.size(); i += 3) {
      out.indices.insert(out.indices.end(), tri.begin() + i, tri.begin() + i + 3);
      out.material.push_back(mesh.material[t]), out.object.push_back(mesh.object[t]);
      out.source_face.push_back(mesh.source_face[t]), result.original.push_back(t);
    }
  }
  out.positions = std::move(positions);
  out.positions.insert(out.positions.end(), centres.begin(), centres.end());
  result.split_triangles = split;
  // Objects: the same ranges, over the new triangle order.
  for (SceneObject& object : result.scene.objects) {
    const uint32_t first = object.first_triangle, last = object.first_triangle + object.triangle_count;
    const auto lo = std::lower_bound(result.original.begin(), result.original.end(), first);
    const auto hi = std::lower_bound(result.original.begin(), result.original.end(), last);
    object.first_triangle = uint32_t(lo - result.original.begin());
    object.triangle_count = uint32_t(hi - lo);
  }
  return result;
}

}  // namespace facerad
