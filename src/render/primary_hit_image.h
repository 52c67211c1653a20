// An image whose pixels are box-filtered over what each primary ray hits: the pixel loop shared by
// the displays that shade a hit from stored values (flat, smooth). Misses are black. Each pixel
// has its own random stream (pixel index, `seed`), so images are reproducible whatever the
// thread schedule.
#pragma once
#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>

#include "render/camera_rays.h"
#include "render/image.h"
#include "render/sampling.h"
#include "scene/ray_scene.h"
#include "scene/two_sided.h"

namespace facerad {

// shade(const RayHit&) -> Rgb radiance leaving the hit point toward the camera. `twin` (scene/two_sided.h):
// a hit on the back of a triangle that has a twin is shaded as the twin's front.
template <class ShadeHit>
Image render_primary_hits(const Camera& camera, const RayScene& rays, int samples_per_pixel, uint64_t seed,
                          const ShadeHit& shade, std::span<const uint32_t> twin = {}) {
  const int spp = std::max(1, samples_per_pixel);
  Image image(camera.width, camera.height, 3);
  const CameraRays camera_rays(camera, spp);
  const float infinity = std::numeric_limits<float>::infinity();
  tbb::parallel_for(0, camera.height, [&](int y) {
    for (int x = 0; x < camera.width; ++x) {
      Rng rng(uint64_t(y) * uint64_t(camera.width) + uint64_t(x), seed);
      Rgb sum = Rgb::Zero();
      for (int i = 0; i < spp; ++i) {
        RayHit hit;
        const Vec3f direction = camera_rays.direction(x, y, i, rng);
        if (!rays.intersect(camera_rays.eye(), direction, 0.0f, infinity, hit)) continue;
        face_the_viewer(twin, hit);
        sum += shade(hit);
      }
      image.set_rgb(x, y, sum / float(spp));
    }
  });
  return image;
}

}  // namespace facerad
