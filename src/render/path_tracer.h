// The reference renderer: an unbiased, diffuse-only path tracer on the Embree RayScene.
//
// Estimator (pbrt-v4 style, Lambertian BRDF ρ/π only):
// - at every diffuse vertex, next-event estimation: one emitter point sampled by power
//   (EmitterSampler) with a shadow ray, weighted by the power heuristic against the cosine
//   BSDF density;
// - the continuation direction is cosine-sampled; if it hits an emitter, that emission is
//   weighted by the power heuristic against the emitter density (camera rays count it fully);
// - Russian roulette from `russian_roulette_depth` bounces on, with survival probability
//   min(max reflectance channel of the surface, 0.95) and throughput divided by it: unbiased,
//   and terminating even in a closed white furnace. No clamping anywhere.
// Faces are one-sided unless their material is two_sided: a ray arriving at the back of a
// one-sided face sees black (no emission, no reflection) and the path ends; two-sided faces
// reflect and emit on both sides with the normal flipped to the arriving side.
//
// Pixels are box-filtered means over stratified sub-pixel samples (CameraRays); tiles run in
// parallel on TBB; each pixel has its own RNG stream, so the image depends only on the seed.
#pragma once
#include <atomic>
#include <cstdint>

#include "render/camera_rays.h"
#include "render/emitter_sampler.h"
#include "render/image.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

struct PathTraceOptions {
  int samples_per_pixel = 64;
  uint64_t seed = 0;
  int russian_roulette_depth = 3;  // bounces before roulette starts
  // Safety net only: with roulette a path this long has probability < 0.95^1000 ≈ 5e-23.
  int max_depth = 1000;
  int tile_size = 16;
  bool progress = true;         // progress bar on stderr (still subject to progress_enabled())
  bool standard_error = false;  // also estimate each pixel's standard error from its samples
  bool variance = false;        // also the variance of each pixel's mean (PathTraceResult::variance)
  // When set and becoming true, rendering stops at the next pixel row; unfinished pixels stay
  // black (PathTraceStats::tiles_done counts the complete tiles). For a clean Ctrl-C.
  const std::atomic<bool>* cancel = nullptr;
};

// All rays cast, by kind: primary (camera), bounce (continuation), shadow (next-event).
struct RayCounts {
  uint64_t primary = 0;
  uint64_t bounce = 0;
  uint64_t shadow = 0;
  uint64_t total() const { return primary + bounce + shadow; }
  RayCounts& operator+=(const RayCounts& o) {
    primary += o.primary;
    bounce += o.bounce;
    shadow += o.shadow;
    return *this;
  }
};

struct PathTraceStats {
  RayCounts rays;
  double setup_seconds = 0.0;   // emitter sampler
  double render_seconds = 0.0;  // the tiles
  uint64_t tiles_done = 0;
  uint64_t tiles_total = 0;
  double rays_per_second() const { return render_seconds > 0.0 ? double(rays.total()) / render_seconds : 0.0; }
};

// The Monte Carlo error of a pixel, from its own samples: their unbiased sample variance s² (Welford's
// update, so N equal samples give exactly 0) divided by N, the variance of the pixel's mean, in
// (W·sr⁻¹·m⁻²)². It treats the N samples as independent draws over the pixel square; the first m²
// are stratified (camera_rays.h), which can only lower the mean's true variance, by the part that
// is the radiance's own variation across the pixel (none where the pixel sees one smooth surface):
// an upper bound, exact for unstratified counts (N < 4) and smooth pixels. N = 1 gives +inf, and
// so do the pixels a cancel left unrendered.
// Pixels draw from independent RNG streams, so the variance of a mean over n pixels is
// Σ variance / n²: the standard error of a per-surface mean, without the surface's real variation
// that the pixels' spread would count.
struct PathTraceResult {
  Image image;           // linear radiance, RGB
  Image standard_error;  // per pixel and channel, when options.standard_error (else empty): √(s²/N)
  // When options.variance: 4 channels R, G, B, grey (else empty): s²/N of each channel and of the
  // grey value (R + G + B)/3, whose variance is not a function of the three channels' (they are
  // correlated: one path carries all three).
  Image variance;
  // When options.variance: 1 channel, grey: the pixel's largest grey sample divided by N, the most
  // any one of its samples added to its mean (else empty). The variance above is only an honest
  // error bar while no single sample matters (the central limit theorem's Lindeberg condition);
  // where one does (heavy tails: diffuse bounces landing beside a tiny bright lamp), this says by
  // how much, so that a per-surface comparison can tell (tests/scene/test_mgf_scenes.cpp).
  Image largest_sample;
  PathTraceStats stats;
};

// The per-path estimator, usable on its own (e.g. radiance at chosen points in tests).
class PathTracer {
 public:
  PathTracer(const Scene& scene, const RayScene& rays, const PathTraceOptions& options);

  // One-sample estimate of the radiance arriving at `origin` from unit direction -`direction`,
  // i.e. leaving the first surface hit along `direction` back toward origin. The first ray
  // counts as primary.
  Rgb radiance(const Vec3f& origin, const Vec3f& direction, Rng& rng, RayCounts& counts) const;

  const EmitterSampler& emitters() const { return emitters_; }

 private:
  struct SurfaceMaterial {
    Rgb reflectance;
    Rgb emission;
    bool two_sided;
    bool emits;
    bool reflects;
  };
  const Scene& scene_;
  const RayScene& rays_;
  PathTraceOptions options_;
  EmitterSampler emitters_;
  std::vector<SurfaceMaterial> materials_;
};

PathTraceResult path_trace(const Scene& scene, const RayScene& rays, const Camera& camera,
                           const PathTraceOptions& options);

inline Image render_path_traced(const Scene& scene, const RayScene& rays, const Camera& camera,
                                const PathTraceOptions& options) {
  return path_trace(scene, rays, camera, options).image;
}

}  // namespace facerad
