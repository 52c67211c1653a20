#include "render/solution_display.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include "render/camera_rays.h"
#include "render/final_gather.h"
#include "render/primary_hit_image.h"
#include "render/sampling.h"
#include "render/smooth_display.h"
#include "scene/error.h"
#include "scene/timer.h"

namespace facerad {

Image render_flat(const Scene& scene, const RayScene& rays, const Camera& camera, const RadiositySolution& solution,
                  int samples_per_pixel, std::span<const uint32_t> twin) {
  if (solution.radiosity.size() != scene.mesh.triangle_count())
    throw std::runtime_error("render_flat: the radiosity solution does not match the scene's triangles");
  return render_primary_hits(camera, rays, samples_per_pixel, 0x666c6174ULL, [&](const RayHit& hit) {
    return flat_radiance(scene, solution, hit.triangle, hit.front_facing);
  }, twin);
}

// Flat per leaf element: the hit point's leaf of the materialised hierarchy (a sub-triangle, a
// triangle or a frontier cluster) shows its own constant B = Eᵉ + ρ·max(0, n·Ẽ_leaf), the value the
// final push averages into its triangle. So the picture shows the elements the solver refined to,
// not the input triangles.
Image render_flat_elements(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                           int samples_per_pixel, std::span<const uint32_t> twin) {
  GatherOptions lookup;
  lookup.source_tables = false;  // only leaves are looked up here
  const GatherContext context = make_gather_context(scene, result, lookup);
  const ElementHierarchy& h = result.hierarchy;
  if (h.face_normal.size() != scene.mesh.triangle_count() || result.irradiance.size() < h.element_count())
    throw std::runtime_error("render_flat_elements: the solution does not match the scene's triangles");
  const TriangleMesh& mesh = scene.mesh;
  return render_primary_hits(camera, rays, samples_per_pixel, 0x666c6174ULL, [&](const RayHit& hit) {
    if (!hit.front_facing) return Rgb(Rgb::Zero());
    const uint32_t t = hit.triangle;
    const Vec3f x = (1.0f - hit.u - hit.v) * mesh.corner(t, 0) + hit.u * mesh.corner(t, 1) + hit.v * mesh.corner(t, 2);
    const uint32_t leaf = context.leaf_at(t, x);
    Rgb b = h.face_emitted_radiosity[t];
    if (leaf != kInvalidIndex)
      for (int c = 0; c < 3; ++c)
        b[c] += h.face_reflectance[t][c] * result.face_irradiance(leaf, h.face_normal[t], c);
    return Rgb(b / kPi);
  }, twin);
}

}  // namespace facerad

namespace facerad {

DisplayMode parse_display_mode(const std::string& name) {
  if (name == "gather") return DisplayMode::kGather;
  if (name == "smooth") return DisplayMode::kSmooth;
  if (name == "flat") return DisplayMode::kFlat;
  throw InputError("--display: unknown mode '" + name + "' (gather, smooth, flat)");
}

const char* display_mode_name(DisplayMode mode) {
  switch (mode) {
    case DisplayMode::kGather: return "gather";
    case DisplayMode::kSmooth: return "smooth";
    case DisplayMode::kFlat: return "flat";
  }
  return "?";
}

DisplayResult display_solution(const Scene& scene, const RayScene& rays, const Camera& camera,
                               const RadiositySolution& solution, const FcrResult* fcr, const DisplayOptions& options) {
  DisplayResult out;
  Timer phase;
  char text[64];
  out.metadata.emplace_back("facerad:display", display_mode_name(options.mode));
  out.metadata.emplace_back("facerad:pixel_samples", std::to_string(options.pixel_samples));
  switch (options.mode) {
    case DisplayMode::kGather: {
      if (!fcr) throw InputError("--display gather needs a face cluster radiosity solution (--method fcr)");
      GatherOptions g;
      g.pixel_samples = options.pixel_samples;
      g.rays_per_link = options.gather_rays;
      g.rim_max_samples = options.rim_samples;
      g.seed = options.seed;
      g.twin = options.twin;
      GatherStats stats;
      out.image = render_gather(scene, rays, camera, *fcr, g, &stats);
      out.metadata.emplace_back("facerad:gather_rays", std::to_string(options.gather_rays));
      std::snprintf(text, sizeof text, "%g", double(g.traced_share));
      out.metadata.emplace_back("facerad:gather_traced_share", text);
      std::snprintf(text, sizeof text, "%g", double(g.roulette_share));
      out.metadata.emplace_back("facerad:gather_roulette_share", text);
      out.metadata.emplace_back("facerad:gather_traced_links", std::to_string(stats.traced_links));
      out.metadata.emplace_back("facerad:gather_folded_links", std::to_string(stats.folded_links));
      out.metadata.emplace_back("facerad:primary_rays", std::to_string(stats.primary_rays));
      out.metadata.emplace_back("facerad:visibility_rays", std::to_string(stats.visibility_rays));
      out.metadata.emplace_back("facerad:gather_rim_pixels", std::to_string(stats.rim_pixels));
      const double seconds = std::max(1e-9, stats.render_seconds);
      std::snprintf(text, sizeof text, "%.2f M primary rays/s, %.2f M visibility rays/s",
                    1e-6 * double(stats.primary_rays) / seconds, 1e-6 * double(stats.visibility_rays) / seconds);
      out.statistics.push_back("gather: " + std::to_string(stats.primary_rays) + " primary, " +
                               std::to_string(stats.visibility_rays) + " visibility rays; " + text + "; " +
                               std::to_string(stats.rim_pixels) + " near-contact rim pixels resampled");
      break;
    }
    case DisplayMode::kSmooth:
      // Per leaf element for fcr (its sub-triangles), per triangle for the other methods.
      out.image = fcr ? render_smooth(scene, rays, camera, *fcr, options.pixel_samples, options.crease_angle_deg,
                                      options.twin)
                      : render_smooth(scene, rays, camera, solution, options.pixel_samples, options.crease_angle_deg,
                                      options.twin);
      std::snprintf(text, sizeof text, "%g", options.crease_angle_deg);
      out.metadata.emplace_back("facerad:crease_angle_deg", text);
      break;
    case DisplayMode::kFlat:
      out.image = fcr ? render_flat_elements(scene, rays, camera, *fcr, options.pixel_samples, options.twin)
                      : render_flat(scene, rays, camera, solution, options.pixel_samples, options.twin);
      break;
  }
  out.phase_seconds.emplace_back(display_mode_name(options.mode), phase.seconds());
  if (fcr) {
    out.metadata.emplace_back("facerad:elements", std::to_string(fcr->hierarchy.element_count()));
    out.metadata.emplace_back("facerad:links", std::to_string(fcr->links.size()));
  } else {
    out.metadata.emplace_back("facerad:elements", std::to_string(solution.stats.elements));
    out.metadata.emplace_back("facerad:links", std::to_string(solution.stats.links));
  }
  if (options.aov.any()) {
    phase.reset();
    std::optional<GatherContext> context;
    GatherOptions lookup;
    lookup.source_tables = false;  // leaves and link counts only
    if (fcr && (options.aov.element || options.aov.links)) context.emplace(make_gather_context(scene, *fcr, lookup));
    std::vector<uint32_t> triangle_cluster;
    if (options.aov.cluster) {
      if (!options.tree) throw InputError("--aov cluster: no face cluster tree for this method");
      triangle_cluster = options.tree->partition_face_ids(options.cluster_count);
      out.metadata.emplace_back("facerad:aov_clusters", std::to_string(options.cluster_count));
    }
    AovSources sources;
    sources.gather = context ? &*context : nullptr;
    sources.triangle_cluster = options.aov.cluster ? &triangle_cluster : nullptr;
    out.layers = render_aovs(scene, rays, camera, options.aov, sources);
    out.phase_seconds.emplace_back("aov", phase.seconds());
  }
  return out;
}

}  // namespace facerad
