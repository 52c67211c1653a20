#include "scene/coincident_faces.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

namespace facerad {
namespace {

// A triangle's corners as 9 floats, rotated so that the lexicographically smallest rotation comes
// first: two triangles are copies exactly when their keys are equal (a rotation keeps the winding,
// so the reversed triangle has a different key unless it has repeated corners).
using CornerKey = std::array<float, 9>;

CornerKey canonical_corners(const TriangleMesh& mesh, size_t t) {
  std::array<std::array<float, 3>, 3> c;
  for (int k = 0; k < 3; ++k) {
    const Vec3f& p = mesh.corner(t, k);
    // + 0.0f turns −0 into +0, so that the bit hash below agrees with float equality.
    c[k] = {p.x() + 0.0f, p.y() + 0.0f, p.z() + 0.0f};
  }
  int first = 0;
  for (int r = 1; r < 3; ++r) {
    const std::array<std::array<float, 3>, 3> a = {c[r], c[(r + 1) % 3], c[(r + 2) % 3]};
    const std::array<std::array<float, 3>, 3> b = {c[first], c[(first + 1) % 3], c[(first + 2) % 3]};
    if (a < b) first = r;
  }
  CornerKey key;
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 3; ++i) key[3 * k + i] = c[(first + k) % 3][i];
  return key;
}

uint64_t hash_key(const CornerKey& key) {
  // FNV-1a over the float bits, then a final mix (splitmix64) so the low bits spread.
  uint64_t h = 1469598103934665603ull;
  for (float f : key) {
    h ^= std::bit_cast<uint32_t>(f);
    h *= 1099511628211ull;
  }
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  h ^= h >> 31;
  return h;
}

}  // namespace

std::vector<uint32_t> find_coincident_faces(const TriangleMesh& mesh) {
  const size_t n = mesh.triangle_count();
  std::vector<uint32_t> kept(n);
  if (n == 0) return kept;
  // Open addressing (linear probing) on triangle indices, load ≤ 1/2. Triangles are inserted in
  // index order, so the first one found with an equal key is the lowest-index copy.
  const size_t capacity = std::bit_ceil(2 * n);
  const size_t mask = capacity - 1;
  std::vector<uint32_t> table(capacity, kInvalidIndex);
  std::vector<CornerKey> keys(n);
  for (size_t t = 0; t < n; ++t) {
    keys[t] = canonical_corners(mesh, t);
    size_t slot = size_t(hash_key(keys[t])) & mask;
    kept[t] = uint32_t(t);
    while (table[slot] != kInvalidIndex) {
      if (keys[table[slot]] == keys[t]) {
        kept[t] = table[slot];
        break;
      }
      slot = (slot + 1) & mask;
    }
    if (kept[t] == t) table[slot] = uint32_t(t);
  }
  return kept;
}

size_t coincident_copy_count(const TriangleMesh& mesh) {
  const std::vector<uint32_t> kept = find_coincident_faces(mesh);
  size_t copies = 0;
  for (size_t t = 0; t < kept.size(); ++t) copies += kept[t] != t ? 1 : 0;
  return copies;
}

CoincidentMerge merge_coincident_faces(const Scene& scene) {
  CoincidentMerge out;
  const TriangleMesh& mesh = scene.mesh;
  const size_t n = mesh.triangle_count();
  out.user_triangle_count = n;
  out.kept = find_coincident_faces(mesh);
  out.merged.assign(n, kInvalidIndex);
  for (size_t t = 0; t < n; ++t) out.dropped += out.kept[t] != t ? 1 : 0;

  out.scene.path = scene.path;
  out.scene.materials = scene.materials;
  out.scene.camera = scene.camera;
  out.scene.objects = scene.objects;
  TriangleMesh& m = out.scene.mesh;
  m.dropped_degenerate_faces = mesh.dropped_degenerate_faces;
  if (out.dropped == 0) {
    out.scene.mesh = mesh;
    out.original.resize(n);
    for (size_t t = 0; t < n; ++t) out.merged[t] = out.original[t] = uint32_t(t);
    return out;
  }

  const size_t kept_count = n - out.dropped;
  m.indices.reserve(3 * kept_count);
  m.material.reserve(kept_count);
  m.object.reserve(kept_count);
  m.source_face.reserve(kept_count);
  out.original.reserve(kept_count);
  // Vertices used by a kept triangle, renumbered in their original order.
  std::vector<uint32_t> vertex(mesh.vertex_count(), kInvalidIndex);
  for (size_t t = 0; t < n; ++t)
    if (out.kept[t] == t)
      for (int k = 0; k < 3; ++k) vertex[mesh.indices[3 * t + k]] = 0;
  for (size_t v = 0; v < vertex.size(); ++v) {
    if (vertex[v] == kInvalidIndex) continue;
    vertex[v] = uint32_t(m.positions.size());
    m.positions.push_back(mesh.positions[v]);
  }
  // Objects' triangles are contiguous and in order, so each object stays one contiguous range.
  std::vector<uint32_t> object_first(scene.objects.size(), kInvalidIndex), object_count(scene.objects.size(), 0);
  for (size_t t = 0; t < n; ++t) {
    if (out.kept[t] != t) continue;
    const uint32_t id = uint32_t(m.material.size());
    out.merged[t] = id;
    out.original.push_back(uint32_t(t));
    for (int k = 0; k < 3; ++k) m.indices.push_back(vertex[mesh.indices[3 * t + k]]);
    m.material.push_back(mesh.material[t]);
    m.object.push_back(mesh.object[t]);
    m.source_face.push_back(t < mesh.source_face.size() ? mesh.source_face[t] : uint32_t(t));
    const uint32_t object = mesh.object[t];
    if (object < scene.objects.size()) {
      if (object_first[object] == kInvalidIndex) object_first[object] = id;
      ++object_count[object];
    }
  }
  // A copy's kept twin has a lower index, so it is already numbered.
  for (size_t t = 0; t < n; ++t) out.merged[t] = out.merged[out.kept[t]];
  for (size_t o = 0; o < out.scene.objects.size(); ++o) {
    out.scene.objects[o].first_triangle = object_first[o] == kInvalidIndex ? uint32_t(m.triangle_count()) : object_first[o];
    out.scene.objects[o].triangle_count = object_count[o];
  }
  return out;
}

void unmerge_coincident_faces(const CoincidentMerge& merge, std::span<const Rgb> merged_values,
                              std::vector<Rgb>& user_values) {
  user_values.assign(merge.user_triangle_count, Rgb::Zero());
  for (size_t t = 0; t < merge.user_triangle_count; ++t) {
    const uint32_t m = merge.merged[t];
    if (m < merged_values.size()) user_values[t] = merged_values[m];
  }
}

}  // namespace facerad
