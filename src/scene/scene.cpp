#include "scene/scene.h"

#include "scene/scene_framing.h"

namespace facerad {

size_t Scene::emitter_triangle_count() const {
  size_t n = 0;
  for (size_t t = 0; t < mesh.triangle_count(); ++t) n += material_of(t).is_emitter() ? 1 : 0;
  return n;
}

Rgb Scene::emitted_power() const {
  Rgb power = Rgb::Zero();
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    const Material& m = material_of(t);
    if (!m.is_emitter()) continue;
    power += m.emitted_radiosity() * mesh.area(t) * (m.two_sided ? 2.0f : 1.0f);
  }
  return power;
}

// No camera in the file: scene_framing.h picks the up axis and inside/outside.
Camera Scene::camera_or_framing() const { return camera ? *camera : frame_scene(mesh); }

}  // namespace facerad
