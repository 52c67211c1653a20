#include "render/cluster_image.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <memory>

#include "render/camera_rays.h"

namespace facerad {

namespace {

uint32_t hash32(uint32_t x) {
  // Murmur3 finaliser: every input bit flips each output bit with probability ~1/2.
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

Rgb hsv_to_rgb(float h, float s, float v) {
  float h6 = 6.0f * (h - std::floor(h));
  int sector = int(h6) % 6;
  float f = h6 - std::floor(h6);
  float p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (sector) {
    case 0: return Rgb(v, t, p);
    case 1: return Rgb(q, v, p);
    case 2: return Rgb(p, v, t);
    case 3: return Rgb(p, q, v);
    case 4: return Rgb(t, p, v);
    default: return Rgb(v, p, q);
  }
}

}  // namespace

Rgb cluster_colour(uint32_t id) {
  uint32_t h = hash32(id * 0x9e3779b9u + 0x7f4a7c15u);
  // Hue from the id by golden-ratio steps, jittered by the hash: consecutive ids stay far apart
  // in hue; saturation and value from other hash bits keep equal hues apart.
  float hue = float(id) * 0.6180339887f + float(h & 0xffu) / 2048.0f;
  float saturation = 0.45f + 0.5f * float((h >> 8) & 0xffu) / 255.0f;
  float value = 0.65f + 0.35f * float((h >> 16) & 0xffu) / 255.0f;
  return hsv_to_rgb(hue, saturation, value);
}

float cluster_shade(const Vec3f& normal, const Vec3f& direction) {
  float len = normal.norm() * direction.norm();
  float c = len > 0.0f ? std::abs(normal.dot(direction)) / len : 1.0f;
  return 0.25f + 0.75f * c;
}

std::vector<ClusterPlaneQuad> cluster_plane_quads(const ClusterTree& tree, const std::vector<uint32_t>& clusters) {
  std::vector<ClusterPlaneQuad> quads;
  quads.reserve(clusters.size());
  for (uint32_t c = 0; c < clusters.size(); ++c) {
    uint32_t node = clusters[c];
    const Obb box = tree.obb[node].full();
    const Vec3f& n = tree.plane_normal[node];
    // The box's third axis is the plane normal, so the plane cuts the box in a rectangle
    // spanned by the first two axes, around the box centre's projection on the plane.
    ClusterPlaneQuad q;
    q.center = box.center - (n.dot(box.center) + tree.plane_d[node]) * n;
    q.half_u = box.half_extent[0] * box.axes.col(0);
    q.half_v = box.half_extent[1] * box.axes.col(1);
    q.cluster = c;
    quads.push_back(q);
  }
  return quads;
}

Image render_cluster_image(const TriangleMesh& mesh, const RayScene& rays, const Camera& camera,
                           const std::vector<uint32_t>& triangle_cluster, const ClusterImageOptions& options,
                           const std::vector<ClusterPlaneQuad>* planes) {
  Image image(camera.width, camera.height, 3);
  CameraRays camera_rays(camera, 1);
  const int s = std::max(1, options.samples_per_axis);

  // The plane rectangles as their own small triangle mesh and Embree scene.
  TriangleMesh plane_mesh;
  std::unique_ptr<RayScene> plane_rays;
  if (planes && !planes->empty()) {
    for (const ClusterPlaneQuad& q : *planes) {
      uint32_t base = uint32_t(plane_mesh.positions.size());
      plane_mesh.positions.push_back(q.center - q.half_u - q.half_v);
      plane_mesh.positions.push_back(q.center + q.half_u - q.half_v);
      plane_mesh.positions.push_back(q.center + q.half_u + q.half_v);
      plane_mesh.positions.push_back(q.center - q.half_u + q.half_v);
      plane_mesh.indices.insert(plane_mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      for (int k = 0; k < 2; ++k) {
        plane_mesh.material.push_back(0);
        plane_mesh.object.push_back(0);
        plane_mesh.source_face.push_back(uint32_t(plane_mesh.source_face.size()));
      }
    }
    plane_rays = std::make_unique<RayScene>(plane_mesh);
  }

  tbb::parallel_for(0, camera.height, [&](int y) {
    for (int x = 0; x < camera.width; ++x) {
      Rgb sum = Rgb::Zero();
      for (int sy = 0; sy < s; ++sy)
        for (int sx = 0; sx < s; ++sx) {
          Vec3f dir = camera_rays.direction_at(float(x) + (float(sx) + 0.5f) / float(s),
                                               float(y) + (float(sy) + 0.5f) / float(s));
          RayHit hit;
          bool surface = rays.intersect(camera.eye, dir, 0.0f, std::numeric_limits<float>::infinity(), hit);
          Rgb colour = options.background;
          if (surface) {
            uint32_t id = hit.triangle < triangle_cluster.size() ? triangle_cluster[hit.triangle] : kInvalidIndex;
            colour = id == kInvalidIndex ? Rgb::Constant(0.5f) : cluster_colour(id);
            if (options.shade) colour *= cluster_shade(hit.geometric_normal, dir);
          }
          if (plane_rays) {
            RayHit plane_hit;
            float far = surface ? hit.t * (1.0f + 1e-4f) : std::numeric_limits<float>::infinity();
            if (plane_rays->intersect(camera.eye, dir, 0.0f, far, plane_hit)) {
              const ClusterPlaneQuad& q = (*planes)[plane_hit.triangle / 2];
              Vec3f p = camera.eye + plane_hit.t * dir - q.center;
              float u = std::abs(p.dot(q.half_u)) / std::max(q.half_u.squaredNorm(), 1e-30f);
              float v = std::abs(p.dot(q.half_v)) / std::max(q.half_v.squaredNorm(), 1e-30f);
              Rgb plane_colour = cluster_colour(q.cluster);
              if (options.shade) plane_colour *= cluster_shade(plane_hit.geometric_normal, dir);
              colour = (u > 0.93f || v > 0.93f) ? options.outline : plane_colour;
            } else if (surface) {
              colour = 0.45f * colour + 0.55f * Rgb::Constant(0.85f);  // pale where no plane is in front
            }
          }
          sum += colour;
        }
      image.set_rgb(x, y, (sum / float(s * s)).min(1.0f).max(0.0f));
    }
  });
  return image;
}

}  // namespace facerad
