#include "render/aov.h"

#include <tbb/parallel_for.h>

#include <limits>
#include <sstream>

#include "render/camera_rays.h"
#include "render/cluster_image.h"
#include "scene/error.h"

namespace facerad {

AovRequest parse_aov_list(const std::string& list, const std::string& option) {
  AovRequest r;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty()) continue;
    if (name == "albedo") r.albedo = true;
    else if (name == "normal") r.normal = true;
    else if (name == "depth") r.depth = true;
    else if (name == "element") r.element = true;
    else if (name == "cluster") r.cluster = true;
    else if (name == "links") r.links = true;
    else if (name == "variance") r.variance = true;
    else
      throw InputError(option + ": unknown AOV '" + name + "' (albedo, normal, depth, element, cluster, links, variance)");
  }
  return r;
}

namespace {
Image layer_image(int w, int h, std::vector<std::string> names, float fill) {
  Image image(w, h, int(names.size()));
  image.channel_names = std::move(names);
  std::fill(image.pixels.begin(), image.pixels.end(), fill);
  return image;
}
}  // namespace

std::vector<ImageLayer> render_aovs(const Scene& scene, const RayScene& rays, const Camera& camera,
                                    const AovRequest& request, const AovSources& sources) {
  const int w = camera.width, h = camera.height;
  if (request.cluster && (!sources.triangle_cluster || sources.triangle_cluster->size() != scene.mesh.triangle_count()))
    throw std::runtime_error("cluster AOV: no per-triangle cluster ids");
  Image albedo = request.albedo ? layer_image(w, h, {"R", "G", "B"}, 0) : Image();
  Image normal = request.normal ? layer_image(w, h, {"X", "Y", "Z"}, 0) : Image();
  Image depth = request.depth ? layer_image(w, h, {"Z"}, 0) : Image();
  Image element = request.element ? layer_image(w, h, {"id"}, -1) : Image();
  Image cluster = request.cluster ? layer_image(w, h, {"id", "R", "G", "B"}, -1) : Image();
  Image links = request.links && sources.gather ? layer_image(w, h, {"count"}, 0) : Image();
  if (request.cluster)
    for (size_t i = 0; i < cluster.pixels.size(); i += 4) cluster.pixels[i + 1] = cluster.pixels[i + 2] = cluster.pixels[i + 3] = 0;

  const CameraRays camera_rays(camera, 1);
  const float infinity = std::numeric_limits<float>::infinity();
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const Vec3f direction = camera_rays.direction_at(float(x) + 0.5f, float(y) + 0.5f);
      RayHit hit;
      if (!rays.intersect(camera_rays.eye(), direction, 0.0f, infinity, hit)) continue;
      const uint32_t t = hit.triangle;
      if (request.albedo) albedo.set_rgb(x, y, scene.material_of(t).reflectance);
      if (request.normal) {
        const Vec3f n = scene.mesh.normal(t);
        float* p = normal.at(x, y);
        p[0] = n.x(), p[1] = n.y(), p[2] = n.z();
      }
      if (request.depth) *depth.at(x, y) = hit.t;
      uint32_t leaf = t;
      if (sources.gather) leaf = sources.gather->leaf_at(t, camera_rays.eye() + hit.t * direction);
      if (request.element) *element.at(x, y) = float(leaf);
      if (request.cluster) {
        const uint32_t id = (*sources.triangle_cluster)[t];
        float* p = cluster.at(x, y);
        const Rgb c = cluster_colour(id) * cluster_shade(scene.mesh.normal(t), direction);
        p[0] = float(id), p[1] = c[0], p[2] = c[1], p[3] = c[2];
      }
      if (request.links && sources.gather && leaf != kInvalidIndex)
        *links.at(x, y) = float(sources.gather->gathered_link_count(leaf));
    }
  });
  std::vector<ImageLayer> layers;
  if (request.albedo) layers.push_back({"albedo", std::move(albedo)});
  if (request.normal) layers.push_back({"normal", std::move(normal)});
  if (request.depth) layers.push_back({"depth", std::move(depth)});
  if (request.element) layers.push_back({"element", std::move(element)});
  if (request.cluster) layers.push_back({"cluster", std::move(cluster)});
  if (request.links && sources.gather) layers.push_back({"links", std::move(links)});
  return layers;
}

}  // namespace facerad
