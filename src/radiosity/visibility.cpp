#include "radiosity/visibility.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace facerad {

namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The stratified 2-D pattern behind both samplers. Stratum s of n gets u1 in [s/n, (s+1)/n) and
// u2 on a Kronecker lattice s·(golden ratio) + r (mod 1), a rank-1 lattice that stays well spread in
// 2-D for every n, unlike a grid that needs n to be a square. Samples visit the strata in the order
// σ(i) = (a·i + c) mod n with gcd(a, n) = 1, a bijection drawn per call: scrambled, allocation-free.
struct StratifiedPattern {
  uint32_t n, a, c;
  float rotation;

  StratifiedPattern(uint32_t count, Pcg32& rng) : n(std::max(count, 1u)) {
    a = 1 + (n > 1 ? rng.next_below(n - 1) : 0);
    while (std::gcd(a, n) != 1) a = a + 1 == n ? 1 : a + 1;  // terminates: gcd(1, n) = 1
    c = rng.next_below(n);
    rotation = rng.next_float();
  }
  uint32_t stratum(uint32_t i) const { return uint32_t((uint64_t(a) * i + c) % n); }
  // (u1, u2) of sample i; u1 ∈ [0, 1) stratified, u2 ∈ [0, 1) lattice + jitter.
  void point(uint32_t i, Pcg32& rng, double& u1, float& u2) const {
    uint32_t s = stratum(i);
    u1 = (double(s) + double(rng.next_float())) / double(n);
    constexpr double kGolden = 0.61803398874989484820;
    double v = double(rotation) + double(s) * kGolden + (double(rng.next_float()) - 0.5) / double(n);
    v -= std::floor(v);
    u2 = std::min(float(v), 0x1.fffffep-1f);
  }
};

SurfaceSample make_sample(const TriangleMesh& mesh, uint32_t t, float u1, float u2) {
  SurfaceSample s;
  s.position = triangle_point(mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2), u1, u2);
  Vec3f n = mesh.double_area_normal(t);
  float length = n.norm();
  s.normal = length > 0.0f ? Vec3f(n / length) : Vec3f::Zero();
  s.triangle = t;
  return s;
}

// The point u1 ∈ [0, 1) of the area CDF of `triangles` (cumulative_area[k]: the area up to and
// including triangles[k], from area_before): the first triangle whose cumulative area exceeds the
// target, and the position of the target inside it reused as that triangle's own u1, so the
// sample stays uniform over the whole set. The slot is found without touching the mesh, so that
// a caller can fetch the chosen triangles' corners for several samples at once.
struct AreaSlot {
  size_t k;
  float local;
};
// The slot of the target's triangle, k = the first index with target < cumulative_area[k]
// (std::upper_bound's, by the same comparisons), and the target's place inside it.
AreaSlot slot_of(size_t k, size_t triangle_count, std::span<const double> cumulative_area, double area_before,
                 double target) {
  k = std::min(k, triangle_count - 1);
  const double start = k == 0 ? area_before : cumulative_area[k - 1];
  const double width = cumulative_area[k] - start;
  const float local = width > 0.0 ? float(std::clamp((target - start) / width, 0.0, 1.0)) : 0.5f;
  return {k, std::min(local, 0x1.fffffep-1f)};
}

double area_target(std::span<const double> cumulative_area, double area_before, double u1) {
  return area_before + u1 * (cumulative_area.back() - area_before);
}

// One sample's search in a batch of area samples (sample_area_batch): the first of `face_count`
// faces whose inclusive area prefix exceeds `target` (prefix[k]: the area up to and including
// faces[k], from `before`), its point going to out[slot] with second coordinate `second`.
struct AreaQuery {
  std::span<const double> prefix;
  double before, target;
  const uint32_t* faces;
  size_t face_count;
  uint32_t slot;
  float second;
};

// Several samples' searches of area prefixes (query j: the first k with target < prefix[k]), run
// in lockstep without a branch on the targets. Why: over a big cluster every step of a lone
// search is a cache miss that waits for the one before (and, branchy, a mispredicted branch: perf,
// bench_fcr's lit room 30k, std::upper_bound 10% of the run); in lockstep the steps of the batch's
// searches are independent loads whose misses overlap. The indices are std::upper_bound's.
constexpr uint32_t kSearchBatch = 16;
void upper_bound_batch(const AreaQuery* q, uint32_t m, size_t* k) {
  const double* base[kSearchBatch];
  size_t len[kSearchBatch];
  for (uint32_t j = 0; j < m; ++j) {
    base[j] = q[j].prefix.data();
    len[j] = q[j].prefix.size();
  }
  for (bool more = true; more;) {
    more = false;
    for (uint32_t j = 0; j < m; ++j) {
      if (len[j] <= 1) continue;
      const size_t half = len[j] / 2;
      base[j] = q[j].target < base[j][half] ? base[j] : base[j] + half;
      len[j] -= half;
      more = true;
    }
  }
  for (uint32_t j = 0; j < m; ++j)
    k[j] = q[j].prefix.empty() ? 0 : size_t(base[j] - q[j].prefix.data()) + (q[j].target < *base[j] ? 0 : 1);
}

// The points of m ≤ kSearchBatch area queries, in three passes: every query's face (the searches
// in lockstep, upper_bound_batch), prefetching its corner indices; then their corners; then the
// points. Over a 1M-face cluster each sample's index and corner loads missed the cache one after
// the other (perf: ~60% of the sampling's time, which was ~10% of the 1M room's run, issue 4);
// the batch lets those misses overlap. The points are the same as one at a time. Both area
// samplers (sample_triangles_by_area, and sample_element_by_power on unsplit clusters) use it.
void sample_area_batch(const TriangleMesh& mesh, const AreaQuery* q, uint32_t m, std::span<SurfaceSample> out) {
  size_t k[kSearchBatch];
  upper_bound_batch(q, m, k);
  AreaSlot found[kSearchBatch];
  uint32_t triangle[kSearchBatch];
  for (uint32_t j = 0; j < m; ++j) {
    found[j] = slot_of(k[j], q[j].face_count, q[j].prefix, q[j].before, q[j].target);
    triangle[j] = q[j].faces[found[j].k];
    __builtin_prefetch(&mesh.indices[3 * size_t(triangle[j])]);
  }
  for (uint32_t j = 0; j < m; ++j)
    for (int c = 0; c < 3; ++c) __builtin_prefetch(&mesh.positions[mesh.indices[3 * size_t(triangle[j]) + c]]);
  for (uint32_t j = 0; j < m; ++j) out[q[j].slot] = make_sample(mesh, triangle[j], found[j].local, q[j].second);
}

}  // namespace

uint64_t link_seed(uint64_t a, uint64_t b, uint64_t salt) {
  return splitmix64(splitmix64(splitmix64(a) ^ b) ^ salt);
}

void sample_triangle(const Vec3f& p0, const Vec3f& p1, const Vec3f& p2, const Vec3f& normal, uint32_t triangle,
                     Pcg32& rng, std::span<SurfaceSample> out) {
  if (out.empty()) return;
  StratifiedPattern pattern(uint32_t(out.size()), rng);
  for (uint32_t i = 0; i < out.size(); ++i) {
    double u1;
    float u2;
    pattern.point(i, rng, u1, u2);
    out[i].position = triangle_point(p0, p1, p2, std::min(float(u1), 0x1.fffffep-1f), u2);
    out[i].normal = normal;
    out[i].triangle = triangle;
  }
}

void sample_triangle(const TriangleMesh& mesh, uint32_t t, Pcg32& rng, std::span<SurfaceSample> out) {
  Vec3f n = mesh.double_area_normal(t);
  float length = n.norm();
  sample_triangle(mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2),
                  length > 0.0f ? Vec3f(n / length) : Vec3f::Zero(), t, rng, out);
}

void sample_triangles_by_area(const TriangleMesh& mesh, std::span<const uint32_t> triangles,
                              std::span<const double> cumulative_area, double area_before, Pcg32& rng,
                              std::span<SurfaceSample> out) {
  if (out.empty() || triangles.empty()) return;
  StratifiedPattern pattern(uint32_t(out.size()), rng);
  AreaQuery batch[kSearchBatch];  // in batches (sample_area_batch)
  for (uint32_t i0 = 0; i0 < out.size(); i0 += kSearchBatch) {
    const uint32_t m = std::min<uint32_t>(kSearchBatch, uint32_t(out.size()) - i0);
    for (uint32_t j = 0; j < m; ++j) {
      double u1;
      float u2;
      pattern.point(i0 + j, rng, u1, u2);
      batch[j] = AreaQuery{cumulative_area, area_before, area_target(cumulative_area, area_before, u1),
                           triangles.data(), triangles.size(), i0 + j, u2};
    }
    sample_area_batch(mesh, batch, m, out);
  }
}

void sample_element_by_power(const ElementHierarchy& h, std::span<const float> radiosity, uint32_t e, Pcg32& rng,
                             std::span<SurfaceSample> out) {
  if (out.empty()) return;
  StratifiedPattern pattern(uint32_t(out.size()), rng);
  // The samples that land on unsplit clusters are made in batches (sample_area_batch).
  AreaQuery batch[kSearchBatch];
  uint32_t pending = 0;
  const TriangleMesh& mesh = *h.mesh;
  for (uint32_t i = 0; i < out.size(); ++i) {
    double u;  // stratified; re-used, rescaled, at every level of the descent (inverse CDF)
    float u2;
    pattern.point(i, rng, u, u2);
    uint32_t x = e;
    while (h.has_children(x)) {
      const uint32_t first = h.first_child[x], count = h.child_count[x];
      double weight[8], total = 0;
      bool by_power = true;
      for (uint32_t k = 0; k < count && k < 8; ++k) {
        const uint32_t c = first + k;
        const float b = c < radiosity.size() ? radiosity[c] : 0.0f;
        weight[k] = double(std::max(0.0f, b)) * double(h.moments[c].area_m2);
        total += weight[k];
      }
      if (!(total > 0) || count > 8) by_power = false;
      if (!by_power) {
        total = 0;
        for (uint32_t k = 0; k < count && k < 8; ++k) total += weight[k] = double(h.moments[first + k].area_m2);
      }
      if (!(total > 0)) break;  // degenerate children: sample x itself
      const double target = u * total;
      // The first child whose share reaches past the target, without a branch on the target (the
      // same sums as stepping until below + weight[k] > target: adding 0.0 leaves below as it is).
      double below = 0;
      uint32_t k = 0;
      for (uint32_t j = 0; j + 1 < std::min(count, 8u); ++j) {
        const bool step = k == j && below + weight[j] <= target;
        below += step ? weight[j] : 0.0;
        k += step ? 1u : 0u;
      }
      u = weight[k] > 0 ? std::clamp((target - below) / weight[k], 0.0, 0x1.fffffffffffffp-1) : 0.5;
      x = first + k;
    }
    const float u1 = std::min(float(u), 0x1.fffffep-1f);
    if (is_planar(h.kind[x])) {
      const auto& t = h.corners[x];
      out[i].position = triangle_point(t[0], t[1], t[2], u1, u2);
      out[i].normal = h.face_normal[h.node[x]];
      out[i].triangle = h.node[x];
      continue;
    }
    // Unsplit cluster: its faces by area, the remaining u picking the face and its place on it.
    const uint32_t lo = h.first_face[x], n = h.face_total[x];
    const std::span<const double> prefix = std::span<const double>(h.face_area_prefix).subspan(lo + 1, n);
    const double before = h.face_area_prefix[lo];
    batch[pending++] = AreaQuery{prefix, before, area_target(prefix, before, u), h.face_order.data() + lo, n, i, u2};
    if (pending == kSearchBatch) {
      sample_area_batch(mesh, batch, pending, out);
      pending = 0;
    }
  }
  sample_area_batch(mesh, batch, pending, out);
}

bool segment_ray(const RayScene& rays, const SurfaceSample& a, const SurfaceSample& b, RayScene::OcclusionRay& ray) {
  const float eps = rays.epsilon();
  const Vec3f d = b.position - a.position;
  // Lift each end toward the other's half-space of its own face plane.
  const Vec3f from = a.position + (a.normal.dot(d) >= 0.0f ? eps : -eps) * a.normal;
  const Vec3f to = b.position + (b.normal.dot(d) <= 0.0f ? eps : -eps) * b.normal;
  const Vec3f direction = to - from;
  if (!(direction.squaredNorm() > eps * eps)) return false;  // coincident points: nothing between
  // t ∈ (0, 1) spans exactly the lifted segment (the direction is not normalised).
  ray = RayScene::OcclusionRay{from, direction, 0.0f, 1.0f, a.triangle, b.triangle};
  return true;
}

bool segment_unoccluded(const RayScene& rays, const SurfaceSample& a, const SurfaceSample& b) {
  RayScene::OcclusionRay ray;
  if (!segment_ray(rays, a, b, ray)) return true;
  return !rays.occluded(ray.origin, ray.direction, ray.t_near, ray.t_far, ray.ignore_a, ray.ignore_b);
}

bool blocked_near_end(const RayScene& rays, const SurfaceSample& a, const SurfaceSample& b, float near_m) {
  RayScene::OcclusionRay ray;
  if (!segment_ray(rays, a, b, ray)) return false;
  const float length = ray.direction.norm();
  const float t_near = length > near_m ? 1.0f - near_m / length : 0.0f;
  return rays.occluded(ray.origin, ray.direction, t_near, ray.t_far, ray.ignore_a, ray.ignore_b);
}

float unoccluded_fraction(const RayScene& rays, std::span<const SurfaceSample> from,
                          std::span<const SurfaceSample> to) {
  const size_t n = std::min(from.size(), to.size());
  if (n == 0) return 1.0f;
  size_t visible = 0;
  for (size_t i = 0; i < n; ++i) visible += segment_unoccluded(rays, from[i], to[i]) ? 1 : 0;
  return float(visible) / float(n);
}

}  // namespace facerad
