#include "render/path_tracer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/progress.h"
#include "scene/timer.h"

namespace facerad {

namespace {
constexpr float kInvPi = 1.0f / kPi;
// Roulette never survives with certainty, so a path in a closed white box still terminates.
constexpr float kMaxSurvival = 0.95f;
}  // namespace

PathTracer::PathTracer(const Scene& scene, const RayScene& rays, const PathTraceOptions& options)
    : scene_(scene), rays_(rays), options_(options), emitters_(scene) {
  materials_.reserve(scene.materials.size());
  for (const Material& m : scene.materials) {
    SurfaceMaterial s;
    s.reflectance = m.reflectance;
    s.emission = m.emission_radiance;
    s.two_sided = m.two_sided;
    s.emits = m.is_emitter();
    s.reflects = (m.reflectance > 0.0f).any();
    materials_.push_back(s);
  }
}

Rgb PathTracer::radiance(const Vec3f& origin, const Vec3f& direction, Rng& rng, RayCounts& counts) const {
  const TriangleMesh& mesh = scene_.mesh;
  const float eps = rays_.epsilon();
  Rgb radiance = Rgb::Zero();
  Rgb throughput = Rgb::Ones();
  Vec3f o = origin;
  Vec3f d = direction;
  float bsdf_pdf = 0.0f;  // solid-angle density of the direction d (0: camera ray, count emission fully)
  Vec3f shading_point = origin;  // the previous vertex, unlifted: MIS densities are measured from it

  for (int depth = 0; depth < options_.max_depth; ++depth) {
    RayHit hit;
    bool found = rays_.intersect(o, d, 0.0f, std::numeric_limits<float>::infinity(), hit);
    if (depth == 0) ++counts.primary; else ++counts.bounce;
    if (!found) break;  // no environment light

    const SurfaceMaterial& m = materials_[mesh.material[hit.triangle]];
    if (!hit.front_facing && !m.two_sided) break;  // back of a one-sided face: black
    const float normal_length = hit.geometric_normal.norm();
    if (!(normal_length > 0.0f)) break;
    // Unit normal on the side the ray arrived from.
    Vec3f n = hit.geometric_normal * ((hit.front_facing ? 1.0f : -1.0f) / normal_length);
    // Hit point from barycentrics (more accurate than o + t·d far from the origin).
    const uint32_t tri = hit.triangle;
    const Vec3f& c0 = mesh.corner(tri, 0);
    const Vec3f p = c0 + hit.u * (mesh.corner(tri, 1) - c0) + hit.v * (mesh.corner(tri, 2) - c0);

    if (m.emits) {
      if (depth == 0) {
        radiance += throughput * m.emission;
      } else {
        // The same point could have come from next-event estimation at the previous vertex:
        // convert the emitter's area density to solid angle there (d is unit, t is distance).
        float cos_emitter = -n.dot(d);
        float dist2 = (p - shading_point).squaredNorm();
        float light_pdf = cos_emitter > 0.0f ? emitters_.pdf_area(tri) * dist2 / cos_emitter : 0.0f;
        radiance += throughput * m.emission * power_heuristic(bsdf_pdf, light_pdf);
      }
    }
    if (!m.reflects) break;

    // Rays leave from the point lifted off the surface on the arriving side, so they never
    // re-hit it; distances and cosines are measured from the true point p (a lifted point would
    // see a nearby emitter closer, biasing next-event estimation by about 2·eps/distance).
    const Vec3f p_off = p + eps * n;
    const Rgb brdf = m.reflectance * kInvPi;

    // Next-event estimation.
    if (!emitters_.empty()) {
      float us = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
      EmitterSample s = emitters_.sample(mesh, us, u1, u2);
      Vec3f to_light = s.point - p;
      float dist2 = to_light.squaredNorm();
      if (s.pdf_area > 0.0f && dist2 > 0.0f) {
        float dist = std::sqrt(dist2);
        Vec3f wi = to_light / dist;
        float cos_surface = n.dot(wi);
        if (cos_surface > 0.0f) {
          const SurfaceMaterial& ml = materials_[mesh.material[s.triangle]];
          float cos_emitter = -s.normal.dot(wi);
          if (ml.two_sided) cos_emitter = std::abs(cos_emitter);
          if (cos_emitter > 0.0f) {
            ++counts.shadow;
            // Stop just short of the emitter point; the emitter and this face never occlude.
            float t_far = std::max(0.0f, 1.0f - eps / dist);
            if (!rays_.occluded(p_off, s.point - p_off, 0.0f, t_far, tri, s.triangle)) {
              float light_pdf = s.pdf_area * dist2 / cos_emitter;
              float weight = power_heuristic(light_pdf, cos_surface * kInvPi);
              radiance += throughput * brdf * ml.emission * (cos_surface * weight / light_pdf);
            }
          }
        }
      }
    }

    // Continue by cosine sampling: f·cos/pdf = ρ.
    float cos_theta;
    float u1 = rng.uniform(), u2 = rng.uniform();
    Vec3f wi = sample_cosine_hemisphere(n, u1, u2, cos_theta);
    if (!(cos_theta > 0.0f)) break;
    throughput *= m.reflectance;
    bsdf_pdf = cos_theta * kInvPi;
    if (depth + 1 >= options_.russian_roulette_depth) {
      // Survive with the surface's albedo: the throughput then stays at its level instead of
      // being boosted back to 1 from a rare survivor, which keeps the variance low (a white
      // furnace would otherwise be dominated by roulette noise).
      float survive = std::min(m.reflectance.maxCoeff(), kMaxSurvival);
      if (!(rng.uniform() < survive)) break;
      throughput /= survive;
    }
    shading_point = p;
    o = p_off;
    d = wi;
  }
  return radiance;
}

PathTraceResult path_trace(const Scene& scene, const RayScene& rays, const Camera& camera,
                           const PathTraceOptions& options) {
  PathTraceResult result;
  Timer setup_timer;
  PathTracer tracer(scene, rays, options);
  result.stats.setup_seconds = setup_timer.seconds();

  const int width = camera.width, height = camera.height;
  const int spp = std::max(1, options.samples_per_pixel);
  const int tile = std::max(1, options.tile_size);
  const CameraRays camera_rays(camera, spp);
  result.image = Image(width, height, 3);
  // Pixels a cancel leaves unrendered (black) have an unknown error, not none: +inf until done.
  const float unknown = std::numeric_limits<float>::infinity();
  if (options.standard_error) {
    result.standard_error = Image(width, height, 3);
    std::fill(result.standard_error.pixels.begin(), result.standard_error.pixels.end(), unknown);
  }
  if (options.variance) {
    result.variance = Image(width, height, 4);
    result.variance.channel_names = {"R", "G", "B", "grey"};
    std::fill(result.variance.pixels.begin(), result.variance.pixels.end(), unknown);
    result.largest_sample = Image(width, height, 1);
    result.largest_sample.channel_names = {"grey"};
    std::fill(result.largest_sample.pixels.begin(), result.largest_sample.pixels.end(), unknown);
  }
  const bool track_variance = options.standard_error || options.variance;

  const int tiles_x = (width + tile - 1) / tile, tiles_y = (height + tile - 1) / tile;
  const int tile_count = tiles_x * tiles_y;
  result.stats.tiles_total = uint64_t(tile_count);
  std::atomic<uint64_t> primary{0}, bounce{0}, shadow{0}, tiles_done{0};
  Progress progress("pathtrace", uint64_t(tile_count), options.progress);

  Timer render_timer;
  tbb::parallel_for(tbb::blocked_range<int>(0, tile_count, 1), [&](const tbb::blocked_range<int>& range) {
    for (int tile_index = range.begin(); tile_index != range.end(); ++tile_index) {
      if (options.cancel && options.cancel->load(std::memory_order_relaxed)) continue;
      RayCounts counts;
      bool complete = true;
      const int x0 = (tile_index % tiles_x) * tile, y0 = (tile_index / tiles_x) * tile;
      const int x1 = std::min(width, x0 + tile), y1 = std::min(height, y0 + tile);
      for (int y = y0; y < y1; ++y) {
        // Checked per pixel row (16 pixels) so a cancel takes effect quickly even at high spp.
        if (options.cancel && options.cancel->load(std::memory_order_relaxed)) {
          complete = false;
          break;
        }
        for (int x = x0; x < x1; ++x) {
          Rng rng(uint64_t(y) * uint64_t(width) + uint64_t(x), options.seed);
          Eigen::Array3d sum = Eigen::Array3d::Zero();
          // Welford: running mean and sum of squared deviations of (R, G, B, grey). Unlike
          // Σx² − (Σx)²/N it cannot cancel catastrophically, and equal samples give exactly 0.
          Eigen::Array4d running_mean = Eigen::Array4d::Zero(), m2 = Eigen::Array4d::Zero();
          double largest = 0.0;  // grey; radiance is never negative
          for (int s = 0; s < spp; ++s) {
            Vec3f d = camera_rays.direction(x, y, s, rng);
            Eigen::Array3d L = tracer.radiance(camera_rays.eye(), d, rng, counts).cast<double>();
            sum += L;
            if (track_variance) {
              const Eigen::Array4d v(L[0], L[1], L[2], (L[0] + L[1] + L[2]) / 3.0);
              const Eigen::Array4d delta = v - running_mean;
              running_mean += delta / double(s + 1);
              m2 += delta * (v - running_mean);
              largest = std::max(largest, v[3]);
            }
          }
          Eigen::Array3d mean = sum / double(spp);
          result.image.set_rgb(x, y, mean.cast<float>());
          if (track_variance) {
            // Unbiased sample variance of one sample, divided by N: the variance of the mean.
            // One sample says nothing about its spread: +inf, never to be read as noise-free.
            const Eigen::Array4d var_of_mean =
                spp > 1 ? Eigen::Array4d(m2 / (double(spp - 1) * double(spp)))
                        : Eigen::Array4d::Constant(std::numeric_limits<double>::infinity());
            if (options.standard_error) result.standard_error.set_rgb(x, y, var_of_mean.head<3>().sqrt().cast<float>());
            if (options.variance) {
              float* p = result.variance.at(x, y);
              for (int c = 0; c < 4; ++c) p[c] = float(var_of_mean[c]);
              *result.largest_sample.at(x, y) = float(largest / double(spp));
            }
          }
        }
      }
      primary.fetch_add(counts.primary, std::memory_order_relaxed);
      bounce.fetch_add(counts.bounce, std::memory_order_relaxed);
      shadow.fetch_add(counts.shadow, std::memory_order_relaxed);
      if (!complete) continue;
      tiles_done.fetch_add(1, std::memory_order_relaxed);
      progress.advance();
    }
  });
  progress.finish();
  result.stats.render_seconds = render_timer.seconds();
  result.stats.rays.primary = primary.load();
  result.stats.rays.bounce = bounce.load();
  result.stats.rays.shadow = shadow.load();
  result.stats.tiles_done = tiles_done.load();
  return result;
}

}  // namespace facerad
