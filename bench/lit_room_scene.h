// The benchmarks' lit room: the scene of bench_fcr's sub-linear test and bench_gather's 1M-triangle
// display figure, built in code so the benchmarks need no files.
#pragma once
#include <string>

#include "scene/procedural_mesh.h"
#include "scene/scene.h"

namespace facerad::bench {

inline uint32_t add_material(Scene& scene, const char* name, const Rgb& rho, const Rgb& le) {
  Material m;
  m.name = name;
  m.reflectance = rho;
  m.emission_radiance = le;
  scene.materials.push_back(m);
  return uint32_t(scene.materials.size() - 1);
}

inline void add_surface(Scene& scene, const char* name, const SurfaceMesh& mesh, uint32_t material) {
  SceneObject o;
  o.name = name;
  o.source = "generated";
  o.first_triangle = uint32_t(scene.mesh.triangle_count());
  o.triangle_count = uint32_t(mesh.triangle_count());
  const uint32_t base = uint32_t(scene.mesh.positions.size());
  scene.mesh.positions.insert(scene.mesh.positions.end(), mesh.positions.begin(), mesh.positions.end());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) scene.mesh.indices.push_back(base + mesh.indices[3 * t + k]);
    scene.mesh.material.push_back(material);
    scene.mesh.object.push_back(uint32_t(scene.objects.size()));
    scene.mesh.source_face.push_back(uint32_t(t));
  }
  scene.objects.push_back(o);
}

// A 4 × 4 × 3 m room (inward walls), a 1 × 1 m ceiling light box, a bumpy sphere statue of
// ~`triangles`, and a camera in a corner looking at the statue.
inline Scene lit_room(size_t triangles) {
  Scene scene;
  scene.path = "generated:lit-room-" + std::to_string(triangles);
  const uint32_t wall = add_material(scene, "wall", Rgb(0.7f, 0.7f, 0.6f), Rgb::Zero());
  const uint32_t light = add_material(scene, "light", Rgb::Constant(0.5f), Rgb::Constant(10.0f));
  const uint32_t statue = add_material(scene, "statue", Rgb(0.6f, 0.5f, 0.4f), Rgb::Zero());
  SurfaceMesh room = make_box(Vec3f(-2, -2, 0), Vec3f(2, 2, 3));
  flip_orientation(room);  // fronts inward
  add_surface(scene, "room", room, wall);
  SurfaceMesh lamp = make_box(Vec3f(-0.5f, -0.5f, 2.9f), Vec3f(0.5f, 0.5f, 2.95f));
  add_surface(scene, "light", lamp, light);
  SphereShape shape;
  shape.radius_m = 0.6f;
  shape.bumps = {{Vec3f(1, 0, 0), 9.0f, 0.05f, 0.0f}, {Vec3f(0, 0.6f, 0.8f), 13.0f, 0.03f, 1.0f}};
  SurfaceMesh sphere = make_sphere(shape, sphere_frequency_for(triangles));
  scale_and_translate(sphere, Vec3f::Ones(), Vec3f(0.3f, 0.2f, 0.8f));
  add_surface(scene, "statue", sphere, statue);
  Camera camera;
  camera.eye = Vec3f(-1.8f, -1.8f, 1.6f);
  camera.look_at = Vec3f(0.3f, 0.2f, 0.8f);
  camera.up = Vec3f(0, 0, 1);
  camera.fov_y_deg = 60;
  scene.camera = camera;
  return scene;
}

}  // namespace facerad::bench
