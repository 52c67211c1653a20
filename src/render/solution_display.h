// Flat display of a RadiositySolution: every camera sample shows the radiance B/π of the triangle
// it hits (the back of a one-sided face, and the background, are black). No interpolation, so the
// picture shows exactly the elements the solver produced.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "cluster/cluster_tree.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/aov.h"
#include "render/final_gather.h"
#include "render/image_io.h"
#include "radiosity/radiosity_solution.h"
#include "render/image.h"
#include "scene/camera.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

// Radiance leaving triangle t toward a viewer on its front (front = true) or back side.
inline Rgb flat_radiance(const Scene& scene, const RadiositySolution& solution, uint32_t t, bool front) {
  if (front) return solution.radiosity[t] / kPi;
  if (scene.material_of(t).two_sided && t < solution.radiosity_back.size()) return solution.radiosity_back[t] / kPi;
  return Rgb::Zero();
}

// Box-filtered pixels: samples_per_pixel stratified sub-pixel rays (CameraRays), averaged.
// Parallel over rows; each pixel's jitter comes from its own RNG stream, so the image is
// deterministic.
Image render_flat(const Scene& scene, const RayScene& rays, const Camera& camera, const RadiositySolution& solution,
                  int samples_per_pixel, std::span<const uint32_t> twin = {});

// Flat per leaf element of a face cluster radiosity solution (the elements the solver refined to:
// sub-triangles, triangles, frontier clusters), each at its own constant radiosity.
Image render_flat_elements(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                           int samples_per_pixel, std::span<const uint32_t> twin = {});

}  // namespace facerad

// ---- Every display of a radiosity solution, for the `render` command ------------------------
namespace facerad {

enum class DisplayMode { kGather, kSmooth, kFlat };
// "gather" | "smooth" | "flat"; throws InputError naming --display otherwise.
DisplayMode parse_display_mode(const std::string& name);
const char* display_mode_name(DisplayMode mode);

struct DisplayOptions {
  DisplayMode mode = DisplayMode::kGather;
  int pixel_samples = 1;         // stratified camera samples per pixel (all modes)
  int gather_rays = 1;           // gather: visibility rays per link per sample
  int rim_samples = GatherOptions{}.rim_max_samples;  // gather: most samples for a near-contact rim pixel
  float crease_angle_deg = 30;   // smooth: no averaging across sharper creases
  uint64_t seed = 0;
  AovRequest aov;
  const ClusterTree* tree = nullptr;  // cluster AOV: the tree and the partition size K
  size_t cluster_count = 64;
  std::span<const uint32_t> twin;  // two-sided faces as twins (scene/two_sided.h); empty: none
};

struct DisplayResult {
  Image image;
  std::vector<ImageLayer> layers;
  ImageMetadata metadata;  // facerad:display, parameters, counts
  std::vector<std::pair<std::string, double>> phase_seconds;
  std::vector<std::string> statistics;
};

// fcr may be null (then gather is refused with an InputError, and element/links AOVs show the
// triangles / are omitted).
DisplayResult display_solution(const Scene& scene, const RayScene& rays, const Camera& camera,
                               const RadiositySolution& solution, const FcrResult* fcr, const DisplayOptions& options);

}  // namespace facerad
