// Arbitrary output variables beside the radiance: each a named layer of the EXR (channels
// "<layer>.<channel>", see image_io.h), sampled once at each pixel centre (ids cannot be averaged):
//   albedo.R/G/B     Lambertian reflectance ρ of the visible face
//   normal.X/Y/Z     unit front normal of the visible face (world space)
//   depth.Z          distance from the eye along the ray (scene units; 0 for the background)
//   element.id       leaf element of the radiosity hierarchy (fcr; other methods: the triangle)
//   cluster.id/R/G/B face cluster index in the K-cluster partition (the ids of `facerad cluster
//                    --ids -k K`), and its false colour from cluster_image.h (the same code as
//                    `facerad cluster --image`)
//   links.count      links gathered at the pixel's leaf element (its own and its ancestors'): a
//                    heat map of where the solver spent its links
// The background is −1 in the id channels and 0 elsewhere.
// The path tracer has layers of its own (`variance` writes both), not sampled at the pixel centre
// but from its samples:
//   variance.R/G/B/grey  variance of the pixel's mean radiance, (W·sr⁻¹·m⁻²)², per channel and of
//                        the grey value (R + G + B)/3 (path_tracer.h: s²/N from the pixel's N
//                        samples); a mean over n pixels has the standard error √(Σ variance)/n
//   largest.grey         the pixel's largest grey sample / N: the most one sample added to its
//                        mean (a heavy tail's sign: the variance is an honest bar only if small)
#pragma once
#include <string>
#include <vector>

#include "render/final_gather.h"
#include "render/image_io.h"
#include "scene/camera.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

struct AovRequest {
  bool albedo = false, normal = false, depth = false, element = false, cluster = false, links = false;
  bool variance = false;  // the path tracer's (not a primary-hit layer: render_aovs leaves it out)
  // Any of the primary-hit layers render_aovs makes.
  bool any() const { return albedo || normal || depth || element || cluster || links; }
};

// "albedo,normal,..." → request. Throws InputError naming `option` and the unknown name.
AovRequest parse_aov_list(const std::string& list, const std::string& option = "--aov");

struct AovSources {
  const GatherContext* gather = nullptr;                   // element and links (fcr)
  const std::vector<uint32_t>* triangle_cluster = nullptr; // per triangle (cluster AOV)
};

std::vector<ImageLayer> render_aovs(const Scene& scene, const RayScene& rays, const Camera& camera,
                                    const AovRequest& request, const AovSources& sources);

}  // namespace facerad
