// Form factors between two clusters of an element hierarchy, for the transfer tests: what the
// solver's own gather_link delivers through a link from a uniform source, and the exact
// unoccluded value by Lambert's polygon formula summed over every pair of faces.
#pragma once
#include <algorithm>
#include <array>
#include <span>
#include <vector>

#include "radiosity/element_hierarchy.h"
#include "radiosity/form_factor.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "scene/scene.h"

namespace facerad::test {

// The materialised cluster element holding exactly object o's faces (its cluster root).
inline uint32_t object_root(const Scene& scene, const ElementHierarchy& h, uint32_t o) {
  for (uint32_t e = 0; e < h.element_count(); ++e)
    if (h.kind[e] == ElementKind::kCluster && h.face_total[e] == scene.objects[o].triangle_count &&
        scene.mesh.object[h.face_order[h.first_face[e]]] == o)
      return e;
  return kInvalidIndex;
}

// The link s → r as the solver builds it (face_cluster_radiosity.cpp, visibility + make_link),
// with `count` pairs from stream `seed`; near_field false: the centroid point law.
inline Link solver_link(const ElementHierarchy& h, const RayScene& rays, uint32_t s, uint32_t r, int count, uint64_t seed,
                 bool near_field) {
  std::array<SurfaceSample, kMaxPointLinkPairs> a, b;
  const std::vector<float> uniform(h.element_count(), 1.0f);
  Pcg32 rng(link_seed(s, r, seed), 0);
  sample_element_by_power(h, uniform, s, rng, std::span<SurfaceSample>(a.data(), count));
  sample_element_by_power(h, uniform, r, rng, std::span<SurfaceSample>(b.data(), count));
  PointLinkPairs pairs;
  int informative = 0, visible = 0;
  for (int i = 0; i < count; ++i) {
    const Vec3f d = b[i].position - a[i].position;
    bool open = false;
    if (a[i].normal.dot(d) > 0.0f && b[i].normal.dot(d) < 0.0f) {
      ++informative;
      open = segment_unoccluded(rays, a[i], b[i]);
      visible += open ? 1 : 0;
    }
    pairs.add(a[i].position, a[i].normal, b[i].position, b[i].normal, open, PointLinkPairs::regularization_area(h.moments[s].area_m2, count));
  }
  const float v = informative > 0 ? float(visible) / float(informative) : 1.0f;
  return make_link(h, s, r, v, near_field ? &pairs : nullptr);
}

// The form factor s → r that the receiver's faces get through `link` from a uniform B = 1 source.
inline double delivered_form_factor(const ElementHierarchy& h, uint32_t s, uint32_t r, const Link& link) {
  const Vec3f n_s = h.moments[s].vector_area;
  const float a_s = h.moments[s].area_m2;
  const ChannelVectors power = {n_s, n_s, n_s};
  const Rgb remainder = Rgb::Constant(source_remainder(a_s, n_s));
  ChannelVectors e = zero_channel_vectors();
  gather_link(link, power, a_s, Vec3f::Zero(), remainder, e);
  double received = 0;
  for (uint32_t i = h.first_face[r]; i < h.first_face[r] + h.face_total[r]; ++i) {
    const uint32_t f = h.face_order[i];
    received += double(h.face_area_m2[f]) * std::max(0.0f, h.face_normal[f].dot(e[0]));
  }
  return received / double(a_s);
}

// Exact unoccluded form factor s → r of two sets of one-sided triangles that cannot block each
// other: (1/A_s) Σ_f A_f mean_{y ∈ f} Σ_g F(y → g), each source triangle g clipped to the
// receiver face's front half-space (Lambert's formula, triangle_mean_vector_form_factor's
// adaptive receiver quadrature), with y counted only in front of g (one-sided source; a
// receiver face straddling g's plane is split by the clip of f to g's front half-space).
// quadrature_depth: the adaptive rule's depth (5: within 1e-4 of Howell's squares; 3 is plenty
// for small faces far apart).
inline double exact_form_factor(const ElementHierarchy& h, uint32_t s, uint32_t r, int quadrature_depth = 5) {
  const TriangleMesh& mesh = *h.mesh;
  double sum = 0;
  for (uint32_t i = h.first_face[r]; i < h.first_face[r] + h.face_total[r]; ++i) {
    const uint32_t f = h.face_order[i];
    const Vec3d nf = h.face_normal[f].cast<double>();
    Vec3d receiver[3];
    for (int k = 0; k < 3; ++k) receiver[k] = mesh.corner(f, k).cast<double>();
    for (uint32_t j = h.first_face[s]; j < h.first_face[s] + h.face_total[s]; ++j) {
      const uint32_t g = h.face_order[j];
      const Vec3d ng = h.face_normal[g].cast<double>();
      Vec3d source[3], clipped_source[4], front[4];
      for (int k = 0; k < 3; ++k) source[k] = mesh.corner(g, k).cast<double>();
      // The part of f in front of g, fanned into triangles.
      const int nfront = clip_polygon_to_halfspace(receiver, 3, ng, source[0], front);
      const int nsource = clip_polygon_to_halfspace(source, 3, nf, receiver[0], clipped_source);
      if (nfront < 3 || nsource < 3) continue;
      for (int t = 1; t + 1 < nfront; ++t) {
        const std::array<Vec3d, 3> piece = {front[0], front[t], front[t + 1]};
        const double area = 0.5 * (piece[1] - piece[0]).cross(piece[2] - piece[0]).norm();
        const Vec3d mean = triangle_mean_vector_form_factor(piece, clipped_source, nsource, ng, 1e-12,
                                                            AdaptiveQuadrature{4.0, quadrature_depth});
        sum += area * std::max(0.0, nf.dot(mean));
      }
    }
  }
  return sum / double(h.moments[s].area_m2);
}

}  // namespace facerad::test
