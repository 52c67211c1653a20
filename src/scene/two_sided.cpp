#include "scene/two_sided.h"

#include <algorithm>
#include <string>

namespace facerad {

size_t two_sided_triangle_count(const Scene& scene) {
  size_t n = 0;
  for (size_t t = 0; t < scene.mesh.triangle_count(); ++t) n += scene.material_of(t).two_sided ? 1 : 0;
  return n;
}

bool has_two_sided_triangles(const Scene& scene) {
  for (const Material& m : scene.materials)
    if (m.two_sided) return two_sided_triangle_count(scene) > 0;
  return false;
}

float two_sided_offset(const Scene& scene) {
  // 4× RayScene's ray offset ε (ray_scene.cpp: max(1e-5 of the diagonal, 4e-7 of the largest
  // coordinate)): ≥ 2.8 ε along each face normal even where a 90° crease bends the vertex normal.
  const Aabb box = scene.mesh.bounds();
  if (box.empty()) return 0.0f;
  const float magnitude = std::max(box.lower.cwiseAbs().maxCoeff(), box.upper.cwiseAbs().maxCoeff());
  return 4.0f * std::max(1e-5f * box.diagonal(), 4e-7f * magnitude);
}

TwoSidedSplit split_two_sided(const Scene& scene, float offset) {
  if (offset < 0.0f) offset = two_sided_offset(scene);
  TwoSidedSplit split;
  split.scene = scene;
  Scene& doubled = split.scene;
  TriangleMesh& mesh = doubled.mesh;
  const size_t n = scene.mesh.triangle_count();
  split.user_triangle_count = n;
  for (Material& m : doubled.materials) m.two_sided = false;

  const size_t twins = two_sided_triangle_count(scene);
  split.twin.assign(n, kInvalidIndex);
  split.original.resize(n);
  for (size_t t = 0; t < n; ++t) split.original[t] = uint32_t(t);
  if (twins == 0) return split;

  mesh.indices.reserve(3 * (n + twins));
  mesh.material.reserve(n + twins);
  mesh.object.reserve(n + twins);
  mesh.source_face.reserve(n + twins);
  split.twin.reserve(n + twins);
  split.original.reserve(n + twins);

  // One duplicate per original vertex used by a two-sided face: the twin sheet shares vertices
  // among its own triangles exactly as the original sheet does, and none with it.
  std::vector<uint32_t> twin_vertex(scene.mesh.vertex_count(), kInvalidIndex);
  // Each duplicate sits `offset` behind its vertex, along the area-weighted normal of the
  // two-sided faces around it (see the header: the gap is what stops a visibility ray lifted to a
  // face's back side from starting beyond its twin).
  std::vector<Vec3f> vertex_normal(offset > 0.0f ? scene.mesh.vertex_count() : 0, Vec3f::Zero());
  if (offset > 0.0f)
    for (size_t t = 0; t < n; ++t)
      if (scene.material_of(t).two_sided)
        for (int k = 0; k < 3; ++k) vertex_normal[scene.mesh.indices[3 * t + k]] += scene.mesh.double_area_normal(t);
  // One "(back)" object per original object that has twins, created on its first twin.
  std::vector<uint32_t> twin_object(scene.objects.size(), kInvalidIndex);
  for (size_t t = 0; t < n; ++t) {
    if (!scene.material_of(t).two_sided) continue;
    uint32_t corner[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = scene.mesh.indices[3 * t + k];
      if (twin_vertex[v] == kInvalidIndex) {
        twin_vertex[v] = uint32_t(mesh.positions.size());
        Vec3f p = scene.mesh.positions[v];
        if (offset > 0.0f && vertex_normal[v].squaredNorm() > 0.0f) p -= offset * vertex_normal[v].normalized();
        mesh.positions.push_back(p);
      }
      corner[k] = twin_vertex[v];
    }
    const uint32_t id = uint32_t(mesh.material.size());
    // Reversed winding (c0, c2, c1): the twin's counter-clockwise side is the original's back.
    mesh.indices.insert(mesh.indices.end(), {corner[0], corner[2], corner[1]});
    mesh.material.push_back(scene.mesh.material[t]);
    mesh.source_face.push_back(scene.mesh.source_face[t]);
    const uint32_t o = scene.mesh.object[t];
    uint32_t object = o;
    if (o < scene.objects.size()) {
      if (twin_object[o] == kInvalidIndex) {
        twin_object[o] = uint32_t(doubled.objects.size());
        SceneObject back = scene.objects[o];
        back.name += " (back)";
        back.first_triangle = id;
        back.triangle_count = 0;
        doubled.objects.push_back(back);
      }
      object = twin_object[o];
      doubled.objects[object].triangle_count = id + 1 - doubled.objects[object].first_triangle;
    }
    mesh.object.push_back(object);
    split.twin[t] = id;
    split.twin.push_back(uint32_t(t));
    split.original.push_back(uint32_t(t));
  }
  return split;
}

void fold_two_sided(const TwoSidedSplit& split, std::span<const Rgb> doubled, std::vector<Rgb>& front,
                    std::vector<Rgb>& back) {
  const size_t n = split.user_triangle_count;
  front.assign(doubled.begin(), doubled.begin() + std::min(n, doubled.size()));
  front.resize(n, Rgb::Zero());
  back.assign(n, Rgb::Zero());
  for (size_t t = 0; t < n; ++t) {
    const uint32_t other = split.twin[t];
    if (other != kInvalidIndex && other < doubled.size()) back[t] = doubled[other];
  }
}

}  // namespace facerad
