#include "render/smooth_display.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <compare>
#include <stdexcept>

#include "render/final_gather.h"
#include "render/primary_hit_image.h"
#include "render/solution_display.h"

namespace facerad {
namespace {

// The dyadic lattice of a triangle: integer barycentrics summing to kLatticeScale. A midpoint
// halves the sum of two points, so 30 subdivision levels stay exact (a sub-triangle 4^-30 of its
// triangle is far below any minimum element area).
constexpr uint32_t kLatticeScale = 1u << 30;
constexpr int kMaxLevel = 30;
using LatticePoint = std::array<uint32_t, 3>;

LatticePoint midpoint(const LatticePoint& a, const LatticePoint& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}

// The name of a leaf vertex, the same from every triangle around it: a mesh vertex; a point of a
// mesh edge (its vertex ids in increasing order, and the lattice weight of the first); or a point
// inside triangle t (two of its weights).
struct VertexKey {
  enum Kind : uint32_t { kMeshVertex = 0, kOnEdge = 1, kInside = 2 };
  uint32_t kind = 0, a = 0, b = 0, c = 0;
  auto operator<=>(const VertexKey&) const = default;
};

VertexKey vertex_key(const TriangleMesh& mesh, uint32_t t, const LatticePoint& p) {
  const uint32_t* v = &mesh.indices[3 * size_t(t)];
  const int zeros = (p[0] == 0) + (p[1] == 0) + (p[2] == 0);
  if (zeros == 2) {
    const int k = p[0] ? 0 : p[1] ? 1 : 2;
    return {VertexKey::kMeshVertex, v[k], 0, 0};
  }
  if (zeros == 1) {
    const int z = !p[0] ? 0 : !p[1] ? 1 : 2;
    const int i = (z + 1) % 3, j = (z + 2) % 3;
    return v[i] < v[j] ? VertexKey{VertexKey::kOnEdge, v[i], v[j], p[i]} : VertexKey{VertexKey::kOnEdge, v[j], v[i], p[j]};
  }
  return {VertexKey::kInside, t, p[0], p[1]};
}

// One leaf corner under its vertex's name (corner = 3 × leaf + k).
struct KeyedCorner {
  VertexKey key;
  uint32_t corner;
  bool operator<(const KeyedCorner& o) const { return key < o.key || (key == o.key && corner < o.corner); }
};

// The quadtree being built, with each leaf's corners on its triangle's lattice.
struct LeafBuilder {
  SmoothLeaves leaves;
  std::vector<std::array<LatticePoint, 3>> lattice;  // per leaf

  uint32_t new_cells(uint32_t count) {
    const uint32_t first = uint32_t(leaves.cell_first_child.size());
    leaves.cell_first_child.resize(first + count, kInvalidIndex);
    leaves.cell_leaf.resize(first + count, kInvalidIndex);
    return first;
  }
  void set_leaf(uint32_t cell, uint32_t t, int level, const std::array<LatticePoint, 3>& corners, const Rgb& b) {
    leaves.cell_leaf[cell] = uint32_t(leaves.leaf_triangle.size());
    leaves.leaf_triangle.push_back(t);
    leaves.leaf_level.push_back(uint8_t(level));
    leaves.leaf_radiosity.push_back(b);
    lattice.push_back(corners);
  }
};

constexpr std::array<LatticePoint, 3> kTriangleCorners = {
    LatticePoint{kLatticeScale, 0, 0}, LatticePoint{0, kLatticeScale, 0}, LatticePoint{0, 0, kLatticeScale}};

// Cell `cell` holds element e (planar) of triangle t: recurses into its materialised children.
void add_element_cells(LeafBuilder& builder, const FcrResult& result, uint32_t t, uint32_t e, uint32_t cell,
                       int level, const std::array<LatticePoint, 3>& c) {
  const ElementHierarchy& h = result.hierarchy;
  if (h.has_children(e) && h.child_count[e] == 4 && level < kMaxLevel) {
    const uint32_t first = builder.new_cells(4);
    builder.leaves.cell_first_child[cell] = first;
    const LatticePoint ab = midpoint(c[0], c[1]), bc = midpoint(c[1], c[2]), ca = midpoint(c[2], c[0]);
    const std::array<std::array<LatticePoint, 3>, 4> sub = {{{c[0], ab, ca}, {ab, c[1], bc}, {ca, bc, c[2]}, {ab, bc, ca}}};
    for (uint32_t i = 0; i < 4; ++i)
      add_element_cells(builder, result, t, h.first_child[e] + i, first + i, level + 1, sub[i]);
    return;
  }
  Rgb b = h.face_emitted_radiosity[t];
  for (int ch = 0; ch < 3; ++ch)
    b[ch] += h.face_reflectance[t][ch] * result.face_irradiance(e, h.face_normal[t], ch);
  builder.set_leaf(cell, t, level, c, b);
}

// A corner and the leaf it belongs to may be averaged with another leaf's at the same vertex.
struct SmoothingRule {
  const TriangleMesh* mesh;
  const SmoothLeaves* leaves;
  const std::vector<Vec3f>* normal;  // per mesh triangle
  float cos_crease;
  bool joins(uint32_t leaf_a, uint32_t leaf_b) const {
    const uint32_t ta = leaves->leaf_triangle[leaf_a], tb = leaves->leaf_triangle[leaf_b];
    if (mesh->material[ta] != mesh->material[tb]) return false;
    return ta == tb || (*normal)[ta].dot((*normal)[tb]) >= cos_crease;
  }
};

// Mean-preserving corrections of the vertex averages (see smooth_corners). Measured, relative
// RMSE of the smooth display for 0 / 1 / 2 / 4 steps: lit floor against its analytic radiosity
// (tests/render/test_smooth.cpp) 2.69% / 1.21% / 1.20% / 1.41%; Cornell box against the path
// tracer away from the emitter (test_gather.cpp) 6.17% / 5.16% / 5.15% / 5.21% (flat: 5.98%).
// More steps start to ring at shadow edges.
constexpr int kMeanCorrections = 2;

// Vertex averages, then the T-junction rule. Fills leaves.corner_radiosity.
void smooth_corners(const Scene& scene, LeafBuilder& builder, float crease_angle_deg) {
  SmoothLeaves& leaves = builder.leaves;
  const TriangleMesh& mesh = scene.mesh;
  const size_t nl = leaves.leaf_count(), nf = mesh.triangle_count();
  std::vector<Vec3f> normal(nf);
  std::vector<float> triangle_area(nf);
  tbb::parallel_for(size_t(0), nf, [&](size_t t) {
    const Vec3f n2 = mesh.double_area_normal(t);
    triangle_area[t] = 0.5f * n2.norm();
    normal[t] = triangle_area[t] > 0 ? Vec3f(n2 / (2.0f * triangle_area[t])) : Vec3f::Zero();
  });
  auto leaf_area = [&](uint32_t leaf) {
    return std::ldexp(triangle_area[leaves.leaf_triangle[leaf]], -2 * int(leaves.leaf_level[leaf]));
  };
  const float cos_crease = std::cos(crease_angle_deg * kPi / 180.0f);
  const SmoothingRule rule{&mesh, &leaves, &normal, cos_crease};

  // Every corner under its vertex's name, sorted: the corners around one vertex are then a run.
  std::vector<KeyedCorner> keyed(3 * nl);
  tbb::parallel_for(size_t(0), nl, [&](size_t leaf) {
    for (int k = 0; k < 3; ++k)
      keyed[3 * leaf + k] = {vertex_key(mesh, leaves.leaf_triangle[leaf], builder.lattice[leaf][k]), uint32_t(3 * leaf + k)};
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> run_begin;
  for (size_t i = 0; i < keyed.size(); ++i)
    if (i == 0 || !(keyed[i].key == keyed[i - 1].key)) run_begin.push_back(uint32_t(i));
  run_begin.push_back(uint32_t(keyed.size()));

  // Per run: can all its corners share one average? One material and every normal within half
  // the crease angle of the mean, so every pair is within the crease (angles add on the sphere):
  // the common case, O(corners) instead of O(corners²).
  const size_t run_count = run_begin.size() - 1;
  const float cos_half = std::cos(0.5f * crease_angle_deg * kPi / 180.0f);
  std::vector<uint8_t> one_group(run_count);
  tbb::parallel_for(size_t(0), run_count, [&](size_t r) {
    const uint32_t begin = run_begin[r], end = run_begin[r + 1];
    const uint32_t material = mesh.material[leaves.leaf_triangle[keyed[begin].corner / 3]];
    Vec3f mean = Vec3f::Zero();
    bool same = true;
    for (uint32_t i = begin; i < end; ++i) {
      const uint32_t t = leaves.leaf_triangle[keyed[i].corner / 3];
      mean += normal[t];
      same = same && mesh.material[t] == material;
    }
    const float mean_norm = mean.norm();
    same = same && mean_norm > 0.0f;
    for (uint32_t i = begin; same && i < end; ++i)
      same = normal[leaves.leaf_triangle[keyed[i].corner / 3]].dot(mean) >= cos_half * mean_norm;
    one_group[r] = same;
  });
  // Per corner: the area-weighted average of leaf_value over the leaves its rule joins.
  auto average_at_vertices = [&](const std::vector<Rgb>& leaf_value, std::vector<Rgb>& corner_value) {
    tbb::parallel_for(size_t(0), run_count, [&](size_t r) {
      const uint32_t begin = run_begin[r], end = run_begin[r + 1];
      if (one_group[r]) {
        Rgb sum = Rgb::Zero();
        float weight = 0.0f;
        for (uint32_t i = begin; i < end; ++i) {
          const uint32_t leaf = keyed[i].corner / 3;
          sum += leaf_area(leaf) * leaf_value[leaf];
          weight += leaf_area(leaf);
        }
        for (uint32_t i = begin; i < end; ++i)
          corner_value[keyed[i].corner] = weight > 0.0f ? Rgb(sum / weight) : leaf_value[keyed[i].corner / 3];
        return;
      }
      // Each corner its own set. A vertex of very many faces (a fan's apex) compares with a
      // strided subset of at most kMaxPartners of them: O(n) for a pathological vertex, not O(n²).
      constexpr uint32_t kMaxPartners = 512;
      const uint32_t stride = std::max(1u, (end - begin) / kMaxPartners);
      for (uint32_t i = begin; i < end; ++i) {
        const uint32_t leaf = keyed[i].corner / 3;
        Rgb sum = leaf_area(leaf) * leaf_value[leaf];
        float weight = leaf_area(leaf);
        for (uint32_t j = begin; j < end; j += stride) {
          const uint32_t other = keyed[j].corner / 3;
          if (j == i || !rule.joins(leaf, other)) continue;
          sum += leaf_area(other) * leaf_value[other];
          weight += leaf_area(other);
        }
        corner_value[keyed[i].corner] = weight > 0.0f ? Rgb(sum / weight) : leaf_value[leaf];
      }
    });
  };

  // T-junctions. Only lattice points below level 0 (edge or inside names) can be hanging, so
  // only their runs are searched; mesh vertices sort first (kind 0).
  std::vector<uint32_t> runs(run_count);
  for (uint32_t r = 0; r < run_count; ++r) runs[r] = r;
  const auto first_candidate = std::partition_point(runs.begin(), runs.end(), [&](uint32_t r) {
    return keyed[run_begin[r]].key.kind == VertexKey::kMeshVertex;
  });
  const bool any_candidate = first_candidate != runs.end();
  // The run of corners at vertex `key`, or run_count when no leaf has a corner there.
  auto find_run = [&](const VertexKey& key) -> uint32_t {
    const auto it = std::lower_bound(first_candidate, runs.end(), key,
                                     [&](uint32_t r, const VertexKey& k) { return keyed[run_begin[r]].key < k; });
    return it != runs.end() && keyed[run_begin[*it]].key == key ? *it : uint32_t(run_count);
  };
  // Coarse leaves first (by level), so a leaf's own corners are final before it constrains the
  // finer leaves beyond its edges. The search is read-only and runs in parallel; the writes, few,
  // in level order.
  struct Constraint {
    uint32_t leaf;
    int edge;
  };
  std::vector<uint8_t> has_hanging(3 * nl, 0);
  if (any_candidate) {
    tbb::parallel_for(size_t(0), nl, [&](size_t leaf) {
      const uint32_t t = leaves.leaf_triangle[leaf];
      for (int k = 0; k < 3; ++k) {
        const LatticePoint m = midpoint(builder.lattice[leaf][k], builder.lattice[leaf][(k + 1) % 3]);
        if (find_run(vertex_key(mesh, t, m)) != run_count) has_hanging[3 * leaf + k] = 1;
      }
    });
  }
  std::vector<Constraint> constraints;
  for (uint32_t leaf = 0; leaf < nl; ++leaf)
    for (int k = 0; k < 3; ++k)
      if (has_hanging[3 * leaf + k]) constraints.push_back({leaf, k});
  std::stable_sort(constraints.begin(), constraints.end(), [&](const Constraint& a, const Constraint& b) {
    return leaves.leaf_level[a.leaf] < leaves.leaf_level[b.leaf];
  });
  size_t hanging = 0;
  // The points of coarse edge (a, b) that are corners of finer leaves on its other side, recursively
  // by halves: each takes the linear interpolation of the coarse edge.
  auto constrain = [&](auto&& self, uint32_t coarse, const LatticePoint& a, const LatticePoint& b, const Rgb& value_a,
                       const Rgb& value_b) -> void {
    if (((a[0] + b[0]) | (a[1] + b[1]) | (a[2] + b[2])) & 1u) return;  // finer than the lattice
    const LatticePoint m = midpoint(a, b);
    const uint32_t run = find_run(vertex_key(mesh, leaves.leaf_triangle[coarse], m));
    if (run == run_count) return;
    const Rgb value_m = 0.5f * (value_a + value_b);
    for (uint32_t i = run_begin[run]; i < run_begin[run + 1]; ++i) {
      const uint32_t corner = keyed[i].corner;
      if (corner / 3 == coarse || !rule.joins(coarse, corner / 3)) continue;
      leaves.corner_radiosity[corner] = value_m;
      ++hanging;
    }
    self(self, coarse, a, m, value_a, value_m);
    self(self, coarse, m, b, value_m, value_b);
  };
  auto remove_t_junctions = [&] {
    hanging = 0;
    for (const Constraint& c : constraints) {
      const int k1 = (c.edge + 1) % 3;
      constrain(constrain, c.leaf, builder.lattice[c.leaf][c.edge], builder.lattice[c.leaf][k1],
                leaves.corner_radiosity[3 * c.leaf + c.edge], leaves.corner_radiosity[3 * c.leaf + k1]);
    }
  };

  // The vertex averages, made mean-preserving: the solver's B of a leaf is its AREA-AVERAGE
  // radiosity, but the plain vertex average of the leaves around each corner is a low-pass
  // filter: the interpolant's mean over a leaf, (c0 + c1 + c2)/3, sinks under a peak, rises in a
  // valley, and at a crease (where the light falls steeply toward a room's edge) the corner only
  // averages the leaves inside. Each correction adds to every corner the average of its leaves'
  // residuals B − mean (Jacobi steps toward the interpolant whose leaf means are the solution's,
  // the consistent L² fit); clamped at 0 (a radiosity), and T-junction-free after every step.
  leaves.corner_radiosity.assign(3 * nl, Rgb::Zero());
  average_at_vertices(leaves.leaf_radiosity, leaves.corner_radiosity);
  remove_t_junctions();
  std::vector<Rgb> residual(nl), correction(3 * nl);
  for (int step = 0; step < kMeanCorrections; ++step) {
    tbb::parallel_for(size_t(0), nl, [&](size_t leaf) {
      const Rgb* c = &leaves.corner_radiosity[3 * leaf];
      residual[leaf] = leaves.leaf_radiosity[leaf] - (c[0] + c[1] + c[2]) / 3.0f;
    });
    average_at_vertices(residual, correction);
    tbb::parallel_for(size_t(0), 3 * nl, [&](size_t i) {
      leaves.corner_radiosity[i] = (leaves.corner_radiosity[i] + correction[i]).cwiseMax(0.0f);
    });
    remove_t_junctions();
  }
  leaves.hanging_vertices = hanging;
}

}  // namespace

uint32_t SmoothLeaves::leaf_at(uint32_t t, float u, float v, std::array<float, 3>& w) const {
  w = {1.0f - u - v, u, v};
  uint32_t cell = triangle_cell[t];
  // Each level maps the point's weights in the parent's corners to those in the child's
  // (the children of materialize_children: corners (c0,ab,ca), (ab,c1,bc), (ca,bc,c2), (ab,bc,ca)).
  while (cell_first_child[cell] != kInvalidIndex) {
    const uint32_t first = cell_first_child[cell];
    if (w[0] >= 0.5f) {
      cell = first;
      w = {2.0f * w[0] - 1.0f, 2.0f * w[1], 2.0f * w[2]};
    } else if (w[1] >= 0.5f) {
      cell = first + 1;
      w = {2.0f * w[0], 2.0f * w[1] - 1.0f, 2.0f * w[2]};
    } else if (w[2] >= 0.5f) {
      cell = first + 2;
      w = {2.0f * w[0], 2.0f * w[1], 2.0f * w[2] - 1.0f};
    } else {
      cell = first + 3;
      w = {1.0f - 2.0f * w[2], 1.0f - 2.0f * w[0], 1.0f - 2.0f * w[1]};
    }
  }
  return cell_leaf[cell];
}

Rgb SmoothLeaves::radiosity_at(uint32_t t, float u, float v) const {
  std::array<float, 3> w;
  const size_t c = 3 * size_t(leaf_at(t, u, v, w));
  return w[0] * corner_radiosity[c] + w[1] * corner_radiosity[c + 1] + w[2] * corner_radiosity[c + 2];
}

SmoothLeaves smooth_leaves(const Scene& scene, const FcrResult& result, float crease_angle_deg) {
  const ElementHierarchy& h = result.hierarchy;
  const size_t nf = scene.mesh.triangle_count();
  if (h.face_normal.size() != nf || result.irradiance.size() < h.element_count() ||
      result.solution.radiosity.size() != nf)
    throw std::runtime_error("smooth display: the solution does not match the scene's triangles");
  const std::vector<uint32_t> root = triangle_elements(h, nf);
  LeafBuilder builder;
  builder.leaves.triangle_cell.resize(nf);
  for (uint32_t t = 0; t < nf; ++t) {
    const uint32_t cell = builder.new_cells(1);
    builder.leaves.triangle_cell[t] = cell;
    const uint32_t e = root[t];
    if (e != kInvalidIndex && is_planar(h.kind[e]))
      add_element_cells(builder, result, t, e, cell, 0, kTriangleCorners);
    else  // below a frontier cluster: the face's own pushed radiosity
      builder.set_leaf(cell, t, 0, kTriangleCorners, result.solution.radiosity[t]);
  }
  smooth_corners(scene, builder, crease_angle_deg);
  return std::move(builder.leaves);
}

SmoothLeaves smooth_leaves(const Scene& scene, const RadiositySolution& solution, float crease_angle_deg) {
  const size_t nf = scene.mesh.triangle_count();
  if (solution.radiosity.size() != nf)
    throw std::runtime_error("smooth display: the radiosity solution does not match the scene's triangles");
  LeafBuilder builder;
  builder.leaves.triangle_cell.resize(nf);
  for (uint32_t t = 0; t < nf; ++t) {
    const uint32_t cell = builder.new_cells(1);
    builder.leaves.triangle_cell[t] = cell;
    builder.set_leaf(cell, t, 0, kTriangleCorners, solution.radiosity[t]);
  }
  smooth_corners(scene, builder, crease_angle_deg);
  return std::move(builder.leaves);
}

Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const SmoothLeaves& leaves,
                    const RadiositySolution& solution, int samples_per_pixel, std::span<const uint32_t> twin) {
  return render_primary_hits(camera, rays, samples_per_pixel, 0x736d6f6fULL, [&](const RayHit& hit) -> Rgb {
    if (!hit.front_facing) return flat_radiance(scene, solution, hit.triangle, false);
    return leaves.radiosity_at(hit.triangle, hit.u, hit.v) / kPi;
  }, twin);
}

Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                    int samples_per_pixel, float crease_angle_deg, std::span<const uint32_t> twin) {
  return render_smooth(scene, rays, camera, smooth_leaves(scene, result, crease_angle_deg), result.solution,
                       samples_per_pixel, twin);
}

Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const RadiositySolution& solution,
                    int samples_per_pixel, float crease_angle_deg, std::span<const uint32_t> twin) {
  return render_smooth(scene, rays, camera, smooth_leaves(scene, solution, crease_angle_deg), solution,
                       samples_per_pixel, twin);
}

}  // namespace facerad
