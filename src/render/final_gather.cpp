#include "render/final_gather.h"

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "radiosity/form_factor.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "render/camera_rays.h"
#include "render/sampling.h"
#include "scene/timer.h"

namespace facerad {
namespace {

// Per-pixel sample arrays live on the stack: the ray count per link is capped here.
constexpr int kMaxRaysPerLink = 64;

// Barycentric coordinates of p (projected into the triangle's plane).
std::array<float, 3> barycentric(const std::array<Vec3f, 3>& t, const Vec3f& p) {
  const Vec3f e1 = t[1] - t[0], e2 = t[2] - t[0], d = p - t[0];
  const float d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), dp1 = d.dot(e1), dp2 = d.dot(e2);
  const float det = d11 * d22 - d12 * d12;
  if (!(det > 0.0f)) return {1.0f, 0.0f, 0.0f};
  const float b1 = (d22 * dp1 - d12 * dp2) / det, b2 = (d11 * dp2 - d12 * dp1) / det;
  return {1.0f - b1 - b2, b1, b2};
}

// A link's vector irradiance at its receiver in the solution (exactly what the solver gathers).
ChannelVectors solver_link_irradiance(const FcrResult& result, const Link& link) {
  const ElementHierarchy& h = result.hierarchy;
  const uint32_t s = link.source;
  const Vec3f normal = is_planar(h.kind[s]) ? h.face_normal[h.node[s]] : Vec3f::Zero();
  ChannelVectors e = zero_channel_vectors();
  gather_link(link, result.power[s], h.moments[s].area_m2, normal, e);
  return e;
}

// How much light a vector irradiance brings to element r, as one number: the luminance of n·Ẽ
// for a planar element, of |Ẽ| (the most any face of it can get) for a cluster.
float irradiance_strength(const ElementHierarchy& h, uint32_t r, const ChannelVectors& e) {
  constexpr float kLuminance[3] = {0.2126f, 0.7152f, 0.0722f};
  float sum = 0.0f;
  if (is_planar(h.kind[r])) {
    const Vec3f& n = h.face_normal[h.node[r]];
    for (int ch = 0; ch < 3; ++ch) sum += kLuminance[ch] * std::max(0.0f, n.dot(e[ch]));
  } else {
    for (int ch = 0; ch < 3; ++ch) sum += kLuminance[ch] * e[ch].norm();
  }
  return sum;
}

}  // namespace

std::vector<uint32_t> triangle_elements(const ElementHierarchy& h, size_t triangle_count) {
  std::vector<uint32_t> element(triangle_count, kInvalidIndex);
  for (uint32_t e = 0; e < h.element_count(); ++e) {
    const ElementKind k = h.kind[e];
    if (k == ElementKind::kSubTriangle) continue;  // shares its triangle's face
    if (k != ElementKind::kTriangle && h.has_children(e)) continue;
    for (uint32_t i = h.first_face[e], end = h.first_face[e] + h.face_total[e]; i < end; ++i)
      element[h.face_order[i]] = e;
  }
  return element;
}

GatherContext make_gather_context(const Scene& scene, const FcrResult& result, const GatherOptions& options) {
  const ElementHierarchy& h = result.hierarchy;
  const size_t ne = h.element_count();
  const size_t nf = scene.mesh.triangle_count();
  if (result.power.size() < ne) throw std::runtime_error("render_gather: FcrResult has fewer power vectors than elements");
  GatherContext c;
  c.scene = &scene;
  c.result = &result;

  // Traced or folded: a link is traced when it brings at least traced_share of its receiver's
  // total irradiance in the solution (result.irradiance is Ẽ pushed down to the element, i.e.
  // what its pixels receive on average). A folded link adds its solver irradiance to its
  // receiver's folded vector.
  const float share = std::max(0.0f, options.traced_share);
  const bool have_totals = result.irradiance.size() >= ne;
  const float roulette = std::max(share, options.roulette_share);
  std::vector<float> probability(result.links.size(), 1.0f);
  c.folded_irradiance.assign(ne, zero_channel_vectors());
  if (share > 0.0f) {
    auto split_links = [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        const Link& link = result.links[i];
        const uint32_t r = link.receiver;
        if (r >= ne || link.source >= ne) continue;
        const ChannelVectors e = solver_link_irradiance(result, link);
        const float total = have_totals ? irradiance_strength(h, r, result.irradiance[r]) : 0.0f;
        const float strength = irradiance_strength(h, r, e);
        if (strength >= share * total && total > 0.0f) continue;
        // Folded; a roulette candidate (traced with probability ∝ its strength) when enabled.
        probability[i] = options.roulette_share > 0.0f && total > 0.0f ? strength / (roulette * total) : 0.0f;
        for (int ch = 0; ch < 3; ++ch) c.folded_irradiance[r][ch] += e[ch];
      }
    };
    // The solver's links come sorted by receiver: in parallel over whole receivers' runs, so no
    // two threads add to one folded vector (3.8M links on the museum 1M took 1.6 s alone).
    const auto by_receiver = [](const Link& a, const Link& b) { return a.receiver < b.receiver; };
    if (std::is_sorted(result.links.begin(), result.links.end(), by_receiver)) {
      std::vector<uint32_t> run_begin;
      for (size_t i = 0; i < result.links.size(); ++i)
        if (i == 0 || result.links[i].receiver != result.links[i - 1].receiver) run_begin.push_back(uint32_t(i));
      run_begin.push_back(uint32_t(result.links.size()));
      tbb::parallel_for(tbb::blocked_range<size_t>(0, run_begin.size() - 1), [&](const tbb::blocked_range<size_t>& b) {
        split_links(run_begin[b.begin()], run_begin[b.end()]);
      });
    } else {
      split_links(0, result.links.size());
    }
    // Push: ids grow from parent to child, so one forward sweep sums every chain.
    for (uint32_t e = 0; e < ne; ++e) {
      const uint32_t p = h.parent[e];
      if (p != kInvalidIndex)
        for (int ch = 0; ch < 3; ++ch) c.folded_irradiance[e][ch] += c.folded_irradiance[p][ch];
    }
  }

  // Links grouped by receiver, traced ones first (counting sort, stable, so the gather order
  // is the solver's), then the roulette candidates with their cumulative hazards.
  std::vector<uint32_t> traced_count(ne, 0), roulette_count(ne, 0);
  for (size_t i = 0; i < result.links.size(); ++i) {
    const uint32_t r = result.links[i].receiver;
    if (r >= ne || !(probability[i] > 0.0f)) continue;
    ++(probability[i] >= 1.0f ? traced_count : roulette_count)[r];
  }
  c.link_begin.assign(ne + 1, 0);
  c.roulette_begin.assign(ne, 0);
  for (size_t e = 0; e < ne; ++e) {
    c.roulette_begin[e] = c.link_begin[e] + traced_count[e];
    c.link_begin[e + 1] = c.roulette_begin[e] + roulette_count[e];
  }
  c.link_order.resize(c.link_begin[ne]);
  std::vector<uint32_t> traced_cursor(c.link_begin.begin(), c.link_begin.end() - 1);
  std::vector<uint32_t> roulette_cursor(c.roulette_begin);
  for (uint32_t i = 0; i < result.links.size(); ++i) {
    const uint32_t r = result.links[i].receiver;
    if (r >= ne || !(probability[i] > 0.0f)) continue;
    c.link_order[probability[i] >= 1.0f ? traced_cursor[r]++ : roulette_cursor[r]++] = i;
  }
  c.trace_probability.resize(c.link_order.size());
  c.roulette_hazard.assign(c.link_order.size(), 0.0);
  for (size_t e = 0; e < ne; ++e) {
    double hazard = 0.0;
    for (uint32_t li = c.link_begin[e]; li < c.link_begin[e + 1]; ++li) {
      const float p = std::min(probability[c.link_order[li]], 1.0f);
      c.trace_probability[li] = p;
      if (li < c.roulette_begin[e]) continue;
      hazard += -std::log1p(-double(std::min(p, 1.0f - 1e-7f)));
      c.roulette_hazard[li] = hazard;
    }
  }
  c.receiver_link_count.assign(ne, 0);
  for (const Link& link : result.links)
    if (link.receiver < ne) ++c.receiver_link_count[link.receiver];
  c.traced_links = size_t(std::count(probability.begin(), probability.end(), 1.0f));
  c.folded_links = result.links.size() - c.traced_links;

  c.triangle_element = triangle_elements(h, nf);

  c.planar_radiosity.assign(ne, Rgb::Zero());
  for (uint32_t e = 0; e < ne; ++e) {
    if (!is_planar(h.kind[e])) continue;
    const float area = h.moments[e].area_m2;
    if (!(area > 0.0f)) continue;
    const Vec3f& n = h.face_normal[h.node[e]];
    for (int ch = 0; ch < 3; ++ch) c.planar_radiosity[e][ch] = std::max(0.0f, n.dot(result.power[e][ch])) / area;
  }
  return c;
}

uint32_t GatherContext::leaf_at(uint32_t t, const Vec3f& p) const {
  const ElementHierarchy& h = result->hierarchy;
  uint32_t e = triangle_element[t];
  while (e != kInvalidIndex && is_planar(h.kind[e]) && h.has_children(e)) {
    // The child whose smallest barycentric coordinate is largest holds p (robust on edges).
    uint32_t best = h.first_child[e];
    float best_min = -std::numeric_limits<float>::infinity();
    for (uint32_t child = h.first_child[e], end = child + h.child_count[e]; child < end; ++child) {
      const std::array<float, 3> b = barycentric(h.corners[child], p);
      const float m = std::min({b[0], b[1], b[2]});
      if (m > best_min) best_min = m, best = child;
    }
    e = best;
  }
  return e;
}

size_t GatherContext::gathered_link_count(uint32_t leaf) const {
  size_t count = 0;
  const ElementHierarchy& h = result->hierarchy;
  for (uint32_t e = leaf; e != kInvalidIndex; e = h.parent[e]) count += receiver_link_count[e];
  return count;
}

namespace {

// Irradiance at x (normal n) from link's whole source if nothing blocked it; zero when the
// source sends nothing toward x.
Rgb unoccluded_transfer(const GatherContext& context, const Link& link, const Vec3f& x, const Vec3f& n) {
  const FcrResult& result = *context.result;
  const ElementHierarchy& h = result.hierarchy;
  const uint32_t s = link.source;
  if (link.kind == LinkKind::kPolygon && is_planar(h.kind[s])) {
    const Rgb& radiosity = context.planar_radiosity[s];
    if (!(radiosity.maxCoeff() > 0.0f)) return Rgb::Zero();
    const std::array<Vec3f, 3>& tri = h.corners[s];
    const Vec3f& ns = h.face_normal[h.node[s]];
    if (!(ns.dot(x - tri[0]) > 0.0f)) return Rgb::Zero();  // x is behind the one-sided source
    const Vec3d xd = x.cast<double>(), nd = n.cast<double>();
    const Vec3d in[3] = {tri[0].cast<double>(), tri[1].cast<double>(), tri[2].cast<double>()};
    // Clip to x's front half-space only when the source straddles it (the common case, a source
    // wholly in front, needs no clipping; wholly behind sends nothing).
    const double h0 = nd.dot(in[0] - xd), h1 = nd.dot(in[1] - xd), h2 = nd.dot(in[2] - xd);
    if (h0 <= 0.0 && h1 <= 0.0 && h2 <= 0.0) return Rgb::Zero();
    Vec3d clipped[4];
    const Vec3d* polygon = in;
    int count = 3;
    if (!(h0 > 0.0 && h1 > 0.0 && h2 > 0.0)) {
      count = clip_polygon_to_halfspace(in, 3, nd, xd, clipped);
      polygon = clipped;
    }
    if (count < 3) return Rgb::Zero();
    const double form_factor = nd.dot(polygon_vector_form_factor(xd, polygon, count));
    if (!(form_factor > 0.0)) return Rgb::Zero();
    return radiosity * float(form_factor);
  }
  const Vec3f d = x - h.centroid[s];
  const float r2 = d.squaredNorm();
  if (!(r2 > 0.0f)) return Rgb::Zero();
  const Vec3f dir = d / std::sqrt(r2);
  const float cos_receiver = -dir.dot(n);
  if (!(cos_receiver > 0.0f)) return Rgb::Zero();
  const float gain = cos_receiver / (kPi * r2 + h.moments[s].area_m2);
  Rgb transfer;
  for (int ch = 0; ch < 3; ++ch)
    transfer[ch] = gain * cluster_intensity_pi(result.power[s][ch], dir);
  return transfer;
}

// The face of cluster element e holding area fraction u of it: the inverse of its faces' area
// CDF, as std::upper_bound would find it, but searched from the face a uniform-area guess points
// to, widening by doubling: a few cache lines per sample instead of log2(faces) scattered ones
// (a statue's cluster has 10^5 faces; this search was a fifth of the gather's time).
uint32_t face_at_area_fraction(const ElementHierarchy& h, uint32_t e, float u) {
  const uint32_t lo = h.first_face[e], hi = lo + h.face_total[e];
  const double* prefix = h.face_area_prefix.data();
  const double target = prefix[lo] + double(u) * (prefix[hi] - prefix[lo]);
  // Bracket [a, b) with prefix[a] <= target < prefix[b] (b = hi: the last face, for round-off).
  uint32_t a = lo + std::min(hi - lo - 1, uint32_t(double(u) * double(hi - lo))), b;
  if (prefix[a] <= target) {
    uint32_t step = 1;
    b = a + 1;
    while (b < hi && prefix[b] <= target) a = b, step *= 2, b = std::min(hi, a + step);
  } else {
    uint32_t step = 1;
    b = a;
    a = b - 1;  // b > lo here: prefix[lo] <= target always
    while (a > lo && prefix[a] > target) b = a, step *= 2, a = a - lo > step ? a - step : lo;
  }
  const uint32_t slot = uint32_t(std::upper_bound(prefix + a + 1, prefix + b, target) - prefix) - 1;
  return h.face_order[std::min(slot, hi - 1)];
}

// A point on source element s for a visibility ray from x: uniform by area on a planar element;
// on a cluster, on a face (by area) whose normal has a positive component toward x, retried a
// few times (a face turned away is hidden by the cluster itself), as ElementHierarchy::sample_point.
SurfaceSample source_point(const ElementHierarchy& h, uint32_t s, const Vec3f& facing, Pcg32& rng) {
  float u0 = rng.next_float();
  const float u1 = rng.next_float(), u2 = rng.next_float();
  uint32_t f = kInvalidIndex;
  for (int attempt = 0; attempt < 4; ++attempt) {
    f = face_at_area_fraction(h, s, u0);
    if (h.face_normal[f].dot(facing) > 0.0f) break;
    u0 += 0.6180339887f;  // golden-ratio rotation: a deterministic re-draw
    u0 -= std::floor(u0);
  }
  const TriangleMesh& mesh = *h.mesh;
  return SurfaceSample{triangle_point(mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2), u1, u2),
                       h.face_normal[f], f};
}

// One link re-evaluated at x: its unoccluded transfer times the fraction of k rays from x to
// points on its source that arrive (no rays when the transfer is zero, or the link is trusted).
Rgb traced_link_irradiance(const GatherContext& context, const RayScene& rays, const Link& link, const Vec3f& x, const Vec3f& n, int k, const GatherOptions& options, Pcg32& rng,
                           size_t& visibility_rays, std::span<SurfaceSample> from, std::span<SurfaceSample> to) {
  const ElementHierarchy& h = context.result->hierarchy;
  const uint32_t s = link.source;
  Rgb contribution = unoccluded_transfer(context, link, x, n);
  if (!(contribution.maxCoeff() > 0.0f) || (options.trust_unoccluded_links && link.visibility >= 1.0f))
    return contribution;
  if (is_planar(h.kind[s])) {
    const std::array<Vec3f, 3>& tri = h.corners[s];
    sample_triangle(tri[0], tri[1], tri[2], h.face_normal[h.node[s]], h.node[s], rng, to.first(size_t(k)));
  } else {
    const Vec3f facing = x - h.centroid[s];
    for (int i = 0; i < k; ++i) to[i] = source_point(h, s, facing, rng);
  }
  visibility_rays += size_t(k);
  return contribution * unoccluded_fraction(rays, from.first(size_t(k)), to.first(size_t(k)));
}

}  // namespace

Rgb gather_irradiance(const GatherContext& context, const RayScene& rays, uint32_t t, uint32_t leaf, const Vec3f& x,
                      const Vec3f& n, const GatherOptions& options, Pcg32& rng, size_t& visibility_rays) {
  const FcrResult& result = *context.result;
  const ElementHierarchy& h = result.hierarchy;
  const int k = std::clamp(options.rays_per_link, 1, kMaxRaysPerLink);
  std::array<SurfaceSample, kMaxRaysPerLink> from, to;
  for (int i = 0; i < k; ++i) from[i] = SurfaceSample{x, n, t};

  // The folded links: the solver's vector irradiance, received with this point's normal.
  Rgb irradiance;
  const ChannelVectors& folded = context.folded_irradiance[leaf];
  for (int ch = 0; ch < 3; ++ch) irradiance[ch] = n.dot(folded[ch]);
  for (uint32_t r = leaf; r != kInvalidIndex; r = h.parent[r]) {
    const uint32_t begin = context.link_begin[r], roulette = context.roulette_begin[r], end = context.link_begin[r + 1];
    for (uint32_t li = begin; li < roulette; ++li)
      irradiance += traced_link_irradiance(context, rays, result.links[context.link_order[li]], x, n, k, options, rng,
                                           visibility_rays, from, to);
    // Roulette (folded links, each traced with its own probability p < 1): the next chosen
    // candidate is the first whose cumulative hazard passes base + an exponential variate. Chosen,
    // a link adds (traced − solver)/p, so its expected contribution is the traced one (unbiased).
    double base = 0.0;
    for (uint32_t li = roulette; li < end;) {
      const double target = base - std::log1p(-double(rng.next_float()));
      const double* hazard = context.roulette_hazard.data();
      li = uint32_t(std::upper_bound(hazard + li, hazard + end, target) - hazard);
      if (li == end) break;
      const Link& link = result.links[context.link_order[li]];
      Rgb contribution = traced_link_irradiance(context, rays, link, x, n, k, options, rng, visibility_rays, from, to);
      const ChannelVectors solver = solver_link_irradiance(result, link);
      for (int ch = 0; ch < 3; ++ch) contribution[ch] -= n.dot(solver[ch]);
      irradiance += contribution / context.trace_probability[li];
      base = hazard[li];
      ++li;
    }
  }
  return irradiance.cwiseMax(0.0f);
}

Rgb gather_radiance(const GatherContext& context, const RayScene& rays, uint32_t t, const Vec3f& x,
                    const GatherOptions& options, Pcg32& rng, size_t& visibility_rays) {
  const ElementHierarchy& h = context.result->hierarchy;
  const uint32_t leaf = context.leaf_at(t, x);
  const Vec3f& n = h.face_normal[t];
  Rgb radiosity = h.face_emitted_radiosity[t];
  if (leaf != kInvalidIndex && h.face_reflectance[t].maxCoeff() > 0.0f)
    radiosity += h.face_reflectance[t] * gather_irradiance(context, rays, t, leaf, x, n, options, rng, visibility_rays);
  return radiosity / kPi;
}

Image render_gather(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                    const GatherOptions& options, GatherStats* stats) {
  if (result.hierarchy.face_normal.size() != scene.mesh.triangle_count())
    throw std::runtime_error("render_gather: the solution does not match the scene's triangles");
  Timer setup;
  const GatherContext context = make_gather_context(scene, result, options);
  const double setup_seconds = setup.seconds();

  Timer render;
  const int spp = std::max(1, options.pixel_samples);
  const int tile = std::max(1, options.tile_size);
  Image image(camera.width, camera.height, 3);
  const CameraRays camera_rays(camera, spp);
  const float infinity = std::numeric_limits<float>::infinity();
  std::atomic<size_t> primary_total{0}, visibility_total{0};
  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, camera.height, tile, 0, camera.width, tile), [&](const tbb::blocked_range2d<int>& b) {
        size_t primary = 0, visibility = 0;
        for (int y = b.rows().begin(); y < b.rows().end(); ++y) {
          for (int px = b.cols().begin(); px < b.cols().end(); ++px) {
            const uint64_t pixel = uint64_t(y) * uint64_t(camera.width) + uint64_t(px);
            Rng camera_rng(pixel, options.seed ^ 0x67617468ULL);
            Pcg32 rng(link_seed(pixel, options.seed, 0x676174686572ULL), pixel);
            Rgb sum = Rgb::Zero();
            for (int i = 0; i < spp; ++i) {
              RayHit hit;
              const Vec3f direction = camera_rays.direction(px, y, i, camera_rng);
              ++primary;
              if (!rays.intersect(camera_rays.eye(), direction, 0.0f, infinity, hit)) continue;
              face_the_viewer(options.twin, hit);  // a two-sided face's back is its twin's front
              if (!hit.front_facing) continue;
              const Vec3f x = camera_rays.eye() + hit.t * direction;
              sum += gather_radiance(context, rays, hit.triangle, x, options, rng, visibility);
            }
            image.set_rgb(px, y, sum / float(spp));
          }
        }
        primary_total += primary;
        visibility_total += visibility;
      });
  if (stats) {
    stats->primary_rays = primary_total;
    stats->visibility_rays = visibility_total;
    stats->setup_seconds = setup_seconds;
    stats->render_seconds = render.seconds();
    stats->traced_links = context.traced_links;
    stats->folded_links = context.folded_links;
  }
  return image;
}

}  // namespace facerad
