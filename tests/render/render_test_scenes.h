// Scenes built in code for the render tests: plain arrays, no loader involved, so the physics
// tests stand on their own.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "radiosity/visibility.h"
#include "scene/scene.h"

namespace facerad::test {

inline uint32_t add_material(Scene& scene, const std::string& name, Rgb reflectance, Rgb emission,
                             bool two_sided = false) {
  Material m;
  m.name = name;
  m.reflectance = reflectance;
  m.emission_radiance = emission;
  m.two_sided = two_sided;
  scene.materials.push_back(m);
  return uint32_t(scene.materials.size() - 1);
}

inline void add_triangle(Scene& scene, const Vec3f& a, const Vec3f& b, const Vec3f& c, uint32_t material) {
  TriangleMesh& mesh = scene.mesh;
  uint32_t base = uint32_t(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), {a, b, c});
  mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2});
  mesh.material.push_back(material);
  mesh.object.push_back(0);
  mesh.source_face.push_back(uint32_t(mesh.material.size() - 1));
}

// Planar quad a, b, c, d (in order around it); its front (counter-clockwise side) is turned
// toward `front` by reversing the order when needed.
inline void add_quad(Scene& scene, Vec3f a, Vec3f b, Vec3f c, Vec3f d, const Vec3f& front, uint32_t material) {
  if ((b - a).cross(c - a).dot(front) < 0.0f) std::swap(b, d);
  add_triangle(scene, a, b, c, material);
  add_triangle(scene, a, c, d, material);
}

// The same quad's corners in counter-clockwise order (as add_quad stores them), as doubles for
// the analytic form factor.
inline std::array<Vec3d, 4> quad_corners(Vec3f a, Vec3f b, Vec3f c, Vec3f d, const Vec3f& front) {
  if ((b - a).cross(c - a).dot(front) < 0.0f) std::swap(b, d);
  return {a.cast<double>(), b.cast<double>(), c.cast<double>(), d.cast<double>()};
}

// Axis-aligned square of side `side` centred at `center`, spanning the two axes other than `axis`.
struct Square {
  Vec3f a, b, c, d;
};
inline Square axis_square(const Vec3f& center, int axis, float side) {
  int u = (axis + 1) % 3, v = (axis + 2) % 3;
  Vec3f eu = Vec3f::Zero(), ev = Vec3f::Zero();
  eu[u] = 0.5f * side;
  ev[v] = 0.5f * side;
  return {center - eu - ev, center + eu - ev, center + eu + ev, center - eu + ev};
}

inline void finish_scene(Scene& scene, const std::string& name) {
  scene.path = name;
  SceneObject object;
  object.name = name;
  object.source = name;
  object.first_triangle = 0;
  object.triangle_count = uint32_t(scene.mesh.triangle_count());
  scene.objects = {object};
}

// Closed cube [-1, 1]³ with every face turned inward, one material for all walls.
// The walls of a 4 m furnace cube, fronts inward: each side as 2 × 2 quads of 2 m, each quad cut
// into n × n squares (the gather tests' furnace rooms; the receivers they test go inside).
inline void add_furnace_room_walls(Scene& scene, uint32_t material, int n) {
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {0.0f, 4.0f})
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          Vec3f centre = Vec3f::Constant(2.0f);
          centre[axis] = side;
          centre[(axis + 1) % 3] = 1.0f + 2.0f * float(i);
          centre[(axis + 2) % 3] = 1.0f + 2.0f * float(j);
          for (int a = 0; a < n; ++a)
            for (int b = 0; b < n; ++b) {
              Vec3f c = centre;
              c[(axis + 1) % 3] += 2.0f * ((float(a) + 0.5f) / float(n) - 0.5f);
              c[(axis + 2) % 3] += 2.0f * ((float(b) + 0.5f) / float(n) - 0.5f);
              const Square s = axis_square(c, axis, 2.0f / float(n));
              add_quad(scene, s.a, s.b, s.c, s.d, Vec3f::Constant(2.0f) - centre, material);
            }
        }
}

// Points on triangles [first, end) of a mesh, stratified by area: point i of `count` lies in the
// i-th of `count` equal slices of the triangles' total area (the gather tests' object means).
class AreaStratifiedPoints {
 public:
  AreaStratifiedPoints(const TriangleMesh& mesh, size_t first, size_t end) : mesh_(mesh), first_(first) {
    for (size_t t = first; t < end; ++t) cdf_.push_back(total_ += mesh.area(t));
  }
  struct Point {
    uint32_t triangle;
    Vec3f position;
  };
  Point operator()(int i, int count, Pcg32& rng) const {
    const double target = (double(i) + rng.next_float()) / count * total_;
    const uint32_t t = uint32_t(first_ + std::min<size_t>(
        size_t(std::upper_bound(cdf_.begin(), cdf_.end(), target) - cdf_.begin()), cdf_.size() - 1));
    const Vec3f x = triangle_point(mesh_.corner(t, 0), mesh_.corner(t, 1), mesh_.corner(t, 2), rng.next_float(),
                                   rng.next_float());
    return {t, x};
  }

 private:
  const TriangleMesh& mesh_;
  size_t first_;
  std::vector<double> cdf_;
  double total_ = 0;
};

inline Scene furnace_scene(Rgb reflectance, Rgb emission) {
  Scene scene;
  uint32_t wall = add_material(scene, "wall", reflectance, emission);
  for (int axis = 0; axis < 3; ++axis) {
    for (float sign : {-1.0f, 1.0f}) {
      Vec3f center = Vec3f::Zero();
      center[axis] = sign;
      Square s = axis_square(center, axis, 2.0f);
      add_quad(scene, s.a, s.b, s.c, s.d, -center, wall);
    }
  }
  finish_scene(scene, "furnace (generated)");
  return scene;
}

// A closed, lit room for determinism and speed checks: a box of coloured walls with a small
// ceiling light and one block (not a physics reference).
inline Scene small_room_scene() {
  Scene scene;
  uint32_t white = add_material(scene, "white", Rgb(0.73f, 0.73f, 0.73f), Rgb::Zero());
  uint32_t red = add_material(scene, "red", Rgb(0.63f, 0.065f, 0.05f), Rgb::Zero());
  uint32_t green = add_material(scene, "green", Rgb(0.14f, 0.45f, 0.091f), Rgb::Zero());
  uint32_t light = add_material(scene, "light", Rgb(0.78f, 0.78f, 0.78f), Rgb(17.0f, 12.0f, 4.0f));
  for (int axis = 0; axis < 3; ++axis) {
    for (float sign : {-1.0f, 1.0f}) {
      Vec3f center = Vec3f::Zero();
      center[axis] = sign;
      Square s = axis_square(center, axis, 2.0f);
      uint32_t m = axis == 0 ? (sign < 0 ? red : green) : white;
      add_quad(scene, s.a, s.b, s.c, s.d, -center, m);
    }
  }
  Square l = axis_square(Vec3f(0.0f, 0.999f, 0.0f), 1, 0.5f);
  add_quad(scene, l.a, l.b, l.c, l.d, Vec3f(0, -1, 0), light);
  // A block on the floor: its four sides and top face outward.
  const float lo = -0.5f, hi = 0.0f, y0 = -1.0f, y1 = -0.2f;
  add_quad(scene, {lo, y1, lo}, {hi, y1, lo}, {hi, y1, hi}, {lo, y1, hi}, {0, 1, 0}, white);
  add_quad(scene, {lo, y0, lo}, {hi, y0, lo}, {hi, y1, lo}, {lo, y1, lo}, {0, 0, -1}, white);
  add_quad(scene, {lo, y0, hi}, {hi, y0, hi}, {hi, y1, hi}, {lo, y1, hi}, {0, 0, 1}, white);
  add_quad(scene, {lo, y0, lo}, {lo, y0, hi}, {lo, y1, hi}, {lo, y1, lo}, {-1, 0, 0}, white);
  add_quad(scene, {hi, y0, lo}, {hi, y0, hi}, {hi, y1, hi}, {hi, y1, lo}, {1, 0, 0}, white);
  finish_scene(scene, "small room (generated)");
  Camera camera;
  camera.eye = Vec3f(0.0f, 0.0f, -0.99f);
  camera.look_at = Vec3f(0.0f, 0.0f, 0.0f);
  camera.up = Vec3f(0, 1, 0);
  camera.fov_y_deg = 80.0f;
  camera.width = 32;
  camera.height = 24;
  scene.camera = camera;
  return scene;
}

}  // namespace facerad::test
