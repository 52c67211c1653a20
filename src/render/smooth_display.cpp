#include "render/smooth_display.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "render/camera_rays.h"
#include "render/primary_hit_image.h"
#include "render/sampling.h"
#include "render/solution_display.h"

namespace facerad {

std::vector<Rgb> smooth_corner_radiosity(const Scene& scene, const RadiositySolution& solution,
                                         float crease_angle_deg) {
  const TriangleMesh& mesh = scene.mesh;
  const size_t nf = mesh.triangle_count(), nv = mesh.vertex_count();
  if (solution.radiosity.size() != nf)
    throw std::runtime_error("smooth display: the radiosity solution does not match the scene's triangles");
  // Vertex → incident triangles (CSR, counting sort).
  std::vector<uint32_t> begin(nv + 1, 0), incident(3 * nf);
  for (uint32_t v : mesh.indices) ++begin[v + 1];
  for (size_t v = 0; v < nv; ++v) begin[v + 1] += begin[v];
  std::vector<uint32_t> cursor(begin.begin(), begin.end() - 1);
  for (uint32_t i = 0; i < 3 * nf; ++i) incident[cursor[mesh.indices[i]]++] = i / 3;

  std::vector<Vec3f> normal(nf);
  std::vector<float> area(nf);
  for (size_t t = 0; t < nf; ++t) {
    const Vec3f n2 = mesh.double_area_normal(t);
    area[t] = 0.5f * n2.norm();
    normal[t] = area[t] > 0 ? Vec3f(n2 / (2.0f * area[t])) : Vec3f::Zero();
  }
  const float cos_crease = std::cos(crease_angle_deg * kPi / 180.0f);
  std::vector<Rgb> corner(3 * nf);
  tbb::parallel_for(size_t(0), nf, [&](size_t t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = mesh.indices[3 * t + k];
      Rgb sum = Rgb::Zero();
      float weight = 0;
      for (uint32_t i = begin[v]; i < begin[v + 1]; ++i) {
        const uint32_t u = incident[i];
        if (mesh.material[u] != mesh.material[t]) continue;
        if (u != t && normal[u].dot(normal[t]) < cos_crease) continue;
        sum += area[u] * solution.radiosity[u];
        weight += area[u];
      }
      corner[3 * t + k] = weight > 0 ? Rgb(sum / weight) : solution.radiosity[t];
    }
  });
  return corner;
}

Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const RadiositySolution& solution,
                    int samples_per_pixel, float crease_angle_deg, std::span<const uint32_t> twin) {
  const std::vector<Rgb> corner = smooth_corner_radiosity(scene, solution, crease_angle_deg);
  return render_primary_hits(camera, rays, samples_per_pixel, 0x736d6f6fULL, [&](const RayHit& hit) -> Rgb {
    if (!hit.front_facing) return flat_radiance(scene, solution, hit.triangle, false);
    const size_t c = 3 * size_t(hit.triangle);
    const Rgb b = (1.0f - hit.u - hit.v) * corner[c] + hit.u * corner[c + 1] + hit.v * corner[c + 2];
    return b / kPi;
  }, twin);
}

}  // namespace facerad
