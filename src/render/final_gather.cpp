#include "render/final_gather.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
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

}  // namespace

GatherContext make_gather_context(const Scene& scene, const FcrResult& result) {
  const ElementHierarchy& h = result.hierarchy;
  const size_t ne = h.element_count();
  const size_t nf = scene.mesh.triangle_count();
  if (result.power.size() < ne) throw std::runtime_error("render_gather: FcrResult has fewer power vectors than elements");
  GatherContext c;
  c.scene = &scene;
  c.result = &result;

  // Links grouped by receiver (counting sort, stable, so the gather order is the solver's).
  c.link_begin.assign(ne + 1, 0);
  for (const Link& link : result.links)
    if (link.receiver < ne) ++c.link_begin[link.receiver + 1];
  for (size_t e = 0; e < ne; ++e) c.link_begin[e + 1] += c.link_begin[e];
  c.link_order.resize(c.link_begin[ne]);
  std::vector<uint32_t> cursor(c.link_begin.begin(), c.link_begin.end() - 1);
  for (uint32_t i = 0; i < result.links.size(); ++i) {
    const uint32_t r = result.links[i].receiver;
    if (r < ne) c.link_order[cursor[r]++] = i;
  }

  // Each triangle's deepest materialised element: the leaves of the materialised hierarchy
  // partition the faces (children cover their parent's face range), except that sub-triangles
  // share their triangle's face, so a subdivided triangle maps to its kTriangle element and
  // leaf_at descends by position.
  c.triangle_element.assign(nf, kInvalidIndex);
  for (uint32_t e = 0; e < ne; ++e) {
    const ElementKind k = h.kind[e];
    if (k == ElementKind::kSubTriangle) continue;
    if (k != ElementKind::kTriangle && h.has_children(e)) continue;
    for (uint32_t i = h.first_face[e], end = h.first_face[e] + h.face_total[e]; i < end; ++i)
      c.triangle_element[h.face_order[i]] = e;
  }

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
  for (uint32_t e = leaf; e != kInvalidIndex; e = h.parent[e]) count += link_begin[e + 1] - link_begin[e];
  return count;
}

Rgb gather_irradiance(const GatherContext& context, const RayScene& rays, uint32_t t, uint32_t leaf, const Vec3f& x,
                      const Vec3f& n, const GatherOptions& options, Pcg32& rng, size_t& visibility_rays) {
  const FcrResult& result = *context.result;
  const ElementHierarchy& h = result.hierarchy;
  const int k = std::clamp(options.rays_per_link, 1, kMaxRaysPerLink);
  std::array<SurfaceSample, kMaxRaysPerLink> from, to;
  for (int i = 0; i < k; ++i) from[i] = SurfaceSample{x, n, t};
  const Vec3d xd = x.cast<double>(), nd = n.cast<double>();

  Rgb irradiance = Rgb::Zero();
  for (uint32_t r = leaf; r != kInvalidIndex; r = h.parent[r]) {
    for (uint32_t li = context.link_begin[r], end = context.link_begin[r + 1]; li < end; ++li) {
      const Link& link = result.links[context.link_order[li]];
      const uint32_t s = link.source;
      Rgb transfer;  // irradiance at x from the whole source if nothing blocked it
      bool planar_source = link.kind == LinkKind::kPolygon && is_planar(h.kind[s]);
      if (planar_source) {
        const Rgb& radiosity = context.planar_radiosity[s];
        if (!(radiosity.maxCoeff() > 0.0f)) continue;
        const std::array<Vec3f, 3>& tri = h.corners[s];
        const Vec3f& ns = h.face_normal[h.node[s]];
        if (!(ns.dot(x - tri[0]) > 0.0f)) continue;  // x is behind the one-sided source
        const Vec3d in[3] = {tri[0].cast<double>(), tri[1].cast<double>(), tri[2].cast<double>()};
        Vec3d clipped[4];
        const int count = clip_polygon_to_halfspace(in, 3, nd, xd, clipped);
        if (count < 3) continue;
        const double form_factor = nd.dot(polygon_vector_form_factor(xd, clipped, count));
        if (!(form_factor > 0.0)) continue;
        transfer = radiosity * float(form_factor);
      } else {
        const Vec3f d = x - h.centroid[s];
        const float r2 = d.squaredNorm();
        if (!(r2 > 0.0f)) continue;
        const Vec3f dir = d / std::sqrt(r2);
        const float cos_receiver = -dir.dot(n);
        if (!(cos_receiver > 0.0f)) continue;
        const float gain = cos_receiver / (kPi * r2 + h.moments[s].area_m2);
        for (int ch = 0; ch < 3; ++ch) transfer[ch] = gain * std::max(0.0f, result.power[s][ch].dot(dir));
        if (!(transfer.maxCoeff() > 0.0f)) continue;
      }

      float visibility = 1.0f;
      if (!(options.trust_unoccluded_links && link.visibility >= 1.0f)) {
        if (planar_source) {
          const std::array<Vec3f, 3>& tri = h.corners[s];
          sample_triangle(tri[0], tri[1], tri[2], h.face_normal[h.node[s]], h.node[s], rng,
                          std::span<SurfaceSample>(to.data(), size_t(k)));
        } else {
          const Vec3f facing = (x - h.centroid[s]).normalized();
          for (int i = 0; i < k; ++i) {
            uint32_t face = kInvalidIndex;
            const float u0 = rng.next_float(), u1 = rng.next_float(), u2 = rng.next_float();
            const Vec3f p = h.sample_point(s, u0, u1, u2, facing, face);
            to[i] = SurfaceSample{p, face != kInvalidIndex ? h.face_normal[face] : Vec3f::Zero(), face};
          }
        }
        visibility = unoccluded_fraction(rays, std::span<const SurfaceSample>(from.data(), size_t(k)),
                                         std::span<const SurfaceSample>(to.data(), size_t(k)));
        visibility_rays += size_t(k);
      }
      irradiance += visibility * transfer;
    }
  }
  return irradiance;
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
  const GatherContext context = make_gather_context(scene, result);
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
  }
  return image;
}

}  // namespace facerad
