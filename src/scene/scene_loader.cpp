// load_scene: picks the reader by extension, then turns what it read into the clean scene every
// later module assumes: degenerate faces dropped (one warning), vertices welded per object, object
// ranges contiguous, materials physically valid.
#include "scene/scene_loader.h"

#include <algorithm>
#include <cctype>

#include "scene/coordinate_range.h"
#include "scene/error.h"
#include "scene/json_scene.h"
#include "scene/log.h"
#include "scene/mesh_weld.h"
#include "scene/mgf_loader.h"
#include "scene/obj_loader.h"

namespace facerad {

namespace {

// Objects must be contiguous triangle ranges in order; after dropping faces some may be empty.
void rebuild_object_ranges(Scene& scene) {
  TriangleMesh& mesh = scene.mesh;
  const size_t nt = mesh.triangle_count();
  if (scene.objects.empty()) {
    SceneObject object;
    object.name = std::filesystem::path(scene.path).stem().string();
    object.source = scene.path;
    scene.objects.push_back(object);
  }
  if (mesh.object.size() != nt) mesh.object.assign(nt, 0);
  if (mesh.source_face.size() != nt) {
    mesh.source_face.resize(nt);
    for (size_t t = 0; t < nt; ++t) mesh.source_face[t] = uint32_t(t);
  }
  std::vector<uint32_t> count(scene.objects.size(), 0);
  for (size_t t = 0; t < nt; ++t) {
    if (t > 0 && mesh.object[t] < mesh.object[t - 1])
      throw std::logic_error("scene loader produced non-contiguous objects");
    ++count[mesh.object[t]];
  }
  std::vector<uint32_t> remap(scene.objects.size(), kInvalidIndex);
  std::vector<SceneObject> kept;
  uint32_t first = 0;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (count[i] == 0) continue;
    remap[i] = uint32_t(kept.size());
    SceneObject object = std::move(scene.objects[i]);
    object.first_triangle = first;
    object.triangle_count = count[i];
    first += count[i];
    kept.push_back(std::move(object));
  }
  for (uint32_t& o : mesh.object) o = remap[o];
  scene.objects = std::move(kept);
}

void validate_materials(const Scene& scene) {
  for (const Material& m : scene.materials) {
    if (!m.reflectance.allFinite() || (m.reflectance < 0.0f).any() || (m.reflectance > 1.0f).any())
      throw_input_error(scene.path, 0, "material '" + m.name + "': reflectance outside [0, 1]");
    if (!m.emission_radiance.allFinite() || (m.emission_radiance < 0.0f).any())
      throw_input_error(scene.path, 0, "material '" + m.name + "': emission must be finite and non-negative");
  }
  for (uint32_t m : scene.mesh.material)
    if (m >= scene.materials.size()) throw std::logic_error("scene loader produced a bad material index");
}

void finalize(Scene& scene) {
  TriangleMesh& mesh = scene.mesh;
  if (mesh.triangle_count() == 0) throw_input_error(scene.path, 0, "no faces (the scene is empty)");
  validate_materials(scene);
  check_coordinate_range(mesh, scene.path);
  size_t dropped = drop_zero_area_triangles(mesh);
  if (dropped > 0)
    log_warning(scene.path + ": dropped " + std::to_string(dropped) + " degenerate (zero-area) face" +
                (dropped == 1 ? "" : "s"));
  if (mesh.triangle_count() == 0)
    throw_input_error(scene.path, 0, "every face is degenerate (zero area): the scene is empty");
  rebuild_object_ranges(scene);
  weld_vertices(mesh);
  if (scene.emitter_triangle_count() == 0)
    log_warning(scene.path + ": the scene has no emitter (the image will be black)");
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

Scene load_scene(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw_input_error(file, 0, "no such file");
  const std::string ext = lower_extension(path);
  Scene scene;
  if (ext == ".obj") {
    scene = load_obj(path, options);
  } else if (ext == ".json") {
    scene = load_json_scene(path, options);
  } else if (ext == ".mgf") {
    scene = load_mgf(path, options);
  } else {
    throw_input_error(file, 0, "unknown scene format '" + ext + "' (expected .obj, .json or .mgf)");
  }
  scene.path = file;
  finalize(scene);
  return scene;
}

}  // namespace facerad
