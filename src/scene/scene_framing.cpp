#include "scene/scene_framing.h"

#include <cmath>
#include <limits>

#include "scene/ray_scene.h"

namespace facerad {

FramingAnalysis analyze_framing(const TriangleMesh& mesh) {
  FramingAnalysis a;
  const Aabb box = mesh.bounds();
  if (box.empty()) return a;
  const Vec3f extent = box.extent();
  const float band = 0.02f * extent.z();
  double floor_area = 0, ceiling_area = 0;
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const Vec3f n2a = mesh.double_area_normal(t);
    const float twice_area = n2a.norm();
    if (!(twice_area > 0.0f)) continue;
    const Vec3f n = n2a / twice_area;
    const double area = 0.5 * double(twice_area);
    for (int axis = 0; axis < 3; ++axis)
      if (std::abs(n[axis]) > 0.9f) a.facing_area_m2[axis] += area;
    if (std::abs(n.z()) > 0.9f) {
      const float z = mesh.centroid(t).z();
      if (z <= box.lower.z() + band) floor_area += area;
      if (z >= box.upper.z() - band) ceiling_area += area;
    }
  }
  const double* f = a.facing_area_m2;
  const bool flat_in_z = extent.z() < 0.5f * extent.x() && extent.z() < 0.5f * extent.y();
  if (f[2] > 0.0 && f[2] >= f[0] && (f[2] >= 1.5 * f[1] || (flat_in_z && f[2] >= f[1]))) a.up = UpAxis::kZ;
  const double footprint = double(extent.x()) * double(extent.y());
  if (a.up == UpAxis::kZ && footprint > 0.0 && extent.z() > 0.0f) {
    a.floor_cover = floor_area / footprint;
    a.ceiling_cover = ceiling_area / footprint;
    a.room = a.floor_cover >= 0.5 && a.ceiling_cover >= 0.5;
  }
  return a;
}

Camera frame_scene(const TriangleMesh& mesh, int width, int height) {
  const Aabb box = mesh.bounds();
  const FramingAnalysis a = analyze_framing(mesh);
  if (a.up == UpAxis::kY) return Camera::framing(box, width, height);
  Camera c;
  c.width = width;
  c.height = height;
  c.up = Vec3f(0, 0, 1);
  const Vec3f center = box.center(), extent = box.extent();
  if (a.room) {
    // Eye height 60% of the storey, at the point of a 7 × 7 grid over the footprint with the most
    // open view: enclosed (a ray up and one down hit something) and the longest mean free path of
    // 32 level rays around it, looking along its longest ray, a little down.
    c.fov_y_deg = 65.0f;
    const RayScene rays(mesh);
    const float inf = std::numeric_limits<float>::infinity();
    float best_score = -1.0f;
    Vec3f best_eye = box.lower + Vec3f(0.08f * extent.x(), 0.08f * extent.y(), 0.6f * extent.z());
    Vec3f best_dir = (center - best_eye).normalized();
    float best_reach = 0.5f * extent.norm();
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) {
        const Vec3f eye = box.lower + Vec3f((i + 0.5f) / 7.0f * extent.x(), (j + 0.5f) / 7.0f * extent.y(),
                                            0.6f * extent.z());
        RayHit hit;
        if (!rays.intersect(eye, Vec3f(0, 0, 1), 0.0f, inf, hit) || !rays.intersect(eye, Vec3f(0, 0, -1), 0.0f, inf, hit))
          continue;
        float sum = 0.0f, longest = 0.0f;
        Vec3f longest_dir = Vec3f(1, 0, 0);
        bool open = true;
        for (int k = 0; k < 32 && open; ++k) {
          const float phi = 2.0f * kPi * (k + 0.5f) / 32.0f;
          const Vec3f d(std::cos(phi), std::sin(phi), 0.0f);
          if (!rays.intersect(eye, d, 0.0f, inf, hit)) open = false;  // sees out of the building
          else {
            sum += hit.t;
            if (hit.t > longest) longest = hit.t, longest_dir = d;
          }
        }
        if (!open || !(sum > best_score)) continue;
        best_score = sum, best_eye = eye, best_dir = longest_dir, best_reach = longest;
      }
    c.eye = best_eye;
    c.look_at = best_eye + 0.5f * best_reach * best_dir - Vec3f(0, 0, 0.15f * extent.z());
    return c;
  }
  c.fov_y_deg = 40.0f;
  const float radius = std::max(0.5f * box.diagonal(), 1e-6f);
  const Vec3f dir = Vec3f(0.35f, -1.0f, 0.3f).normalized();  // from the front (−y), a little above
  const float dist = radius / std::sin(0.5f * c.fov_y_deg * kPi / 180.0f) * 1.05f;
  c.eye = center + dist * dir;
  c.look_at = center;
  return c;
}

}  // namespace facerad
