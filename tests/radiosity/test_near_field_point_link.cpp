// The near-field transfer of a point link (vector_transfer.h, PointLinkPairs): a cluster → cluster
// link whose ends are near takes its direction and gain from its visibility pairs instead of the
// centroid point law. Each case builds the link the way the solver does (points by power on the
// source, by area on the receiver, the solver's ray test), lets a source of uniform radiosity
// B = 1 shine through it with the solver's own gather (gather_link: P⃗ = N_s, remainder
// (A_s − |N_s|)/4), and reads the form factor the receiver's faces get, Σ_f A_f max(0, n_f·Ẽ)/A_s,
// against an independent reference: Howell's closed form, or Lambert's exact polygon form factor
// summed over every pair of faces.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fcr_test_trees.h"
#include "radiosity/element_hierarchy.h"
#include "radiosity/form_factor.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

// The materialised cluster element holding exactly object o's faces (its cluster root).
uint32_t object_root(const Scene& scene, const ElementHierarchy& h, uint32_t o) {
  for (uint32_t e = 0; e < h.element_count(); ++e)
    if (h.kind[e] == ElementKind::kCluster && h.face_total[e] == scene.objects[o].triangle_count &&
        scene.mesh.object[h.face_order[h.first_face[e]]] == o)
      return e;
  return kInvalidIndex;
}

// The form factor s → r that the receiver's faces get through `link` from a uniform B = 1 source.
double delivered_form_factor(const ElementHierarchy& h, uint32_t s, uint32_t r, const Link& link) {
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

// The link s → r as the solver builds it (face_cluster_radiosity.cpp, visibility + make_link),
// with `count` pairs from stream `seed`; near_field false: the centroid point law.
Link solver_link(const ElementHierarchy& h, const RayScene& rays, uint32_t s, uint32_t r, int count, uint64_t seed,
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

// Exact unoccluded form factor s → r of two sets of one-sided triangles that cannot block each
// other: (1/A_s) Σ_f A_f mean_{y ∈ f} Σ_g F(y → g), each source triangle g clipped to the
// receiver face's front half-space (Lambert's formula, triangle_mean_vector_form_factor's
// adaptive receiver quadrature), with y counted only in front of g (one-sided source; a
// receiver face straddling g's plane is split by the clip of f to g's front half-space).
double exact_form_factor(const ElementHierarchy& h, uint32_t s, uint32_t r) {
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
                                                            AdaptiveQuadrature{4.0, 5});
        sum += area * std::max(0.0, nf.dot(mean));
      }
    }
  }
  return sum / double(h.moments[s].area_m2);
}

struct Estimate {
  double near_field = 0, point_law = 0, near_field_spread = 0;
};

// Mean over `links` independent streams of the delivered form factor with `pairs` pairs per link,
// both laws, and the standard deviation of one near-field link.
Estimate mean_delivered(const Scene& scene, uint32_t so, uint32_t ro, int links, int pairs) {
  const ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  const ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  const uint32_t s = object_root(scene, h, so), r = object_root(scene, h, ro);
  EXPECT_NE(s, kInvalidIndex);
  EXPECT_NE(r, kInvalidIndex);
  Estimate e;
  double square = 0;
  for (int k = 0; k < links; ++k) {
    const double f = delivered_form_factor(h, s, r, solver_link(h, rays, s, r, pairs, uint64_t(k), true));
    e.near_field += f / links;
    square += f * f / links;
  }
  e.point_law = delivered_form_factor(h, s, r, solver_link(h, rays, s, r, pairs, 0, false));
  e.near_field_spread = std::sqrt(std::max(0.0, square - e.near_field * e.near_field));
  return e;
}

TEST(NearFieldPointLink, ParallelSquareClustersOneApartGetHowellsFormFactor) {
  // Two unit squares one apart, each a flat cluster of 32 triangles: F = 0.199825 (Howell C-11).
  // The point law gives 1/(π + 1) = 0.2415 (+21%): the centroids are as near as the squares' size.
  const Scene scene = parallel_unit_squares(1.0f, 4);
  const Estimate e = mean_delivered(scene, 0, 1, 400, 16);  // 16: the solver's near-link ray count
  std::printf("parallel squares: near field %.5f (one link ±%.4f), point law %.5f, exact 0.199825\n", e.near_field,
              e.near_field_spread, e.point_law);
  // Measured 0.19910 (−0.36%), one link ±0.023. 1.5%: the mean of 400 links has a standard
  // error of 0.6% (the streams are fixed, so the figure is reproducible, but another seed set
  // could move it that much), and the kernel's regularisation 1/(π d² + A_s/256) lowers it by at
  // most 0.12% (d ≥ 1). The point law's +21% fails it 14-fold.
  EXPECT_NEAR(e.near_field / 0.199825, 1.0, 0.015);
  EXPECT_GT(e.point_law / 0.199825, 1.15);  // what the near-field law replaces
}

TEST(NearFieldPointLink, FacingSpheresGetTheExactFormFactorWhereThePointLawIsLow) {
  // Two closed spheres of radius 0.5, centres 1.2 apart (a 0.2 gap), as two clusters: the convex
  // case of a curved object's light from itself. The point law reads both from their centres,
  // 1.2 apart, where the facing faces are 0.2 apart.
  Scene scene;
  const uint32_t m = add_material(scene, "grey", Rgb::Constant(0.5f), Rgb::Zero());
  for (int k = 0; k < 2; ++k) {
    SurfaceMesh sphere = make_sphere(SphereShape{}, 6);
    for (Vec3f& p : sphere.positions) p.x() += 1.2f * float(k);
    add_surface_mesh(scene, k == 0 ? "a" : "b", sphere, m);
  }
  const ClusterTree tree = balanced_cluster_tree(scene);
  const ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  const double exact = exact_form_factor(h, object_root(scene, h, 0), object_root(scene, h, 1));
  // 64 pairs (the most a link takes) and 2000 links: only 6.6% of the pairs of two spheres face
  // each other (one in 16 pairs on average), so one 16-pair link is ±180% and 400 of them ±9%.
  const Estimate e = mean_delivered(scene, 0, 1, 2000, 64);
  std::printf("spheres 0.2 apart (%u faces each): near field %.5f (one link ±%.4f), point law %.5f, exact %.5f\n",
              scene.objects[0].triangle_count, e.near_field, e.near_field_spread, e.point_law, exact);
  // Measured 0.0452 against the exact 0.0479 (−5.7%, one link ±0.055), the point law 0.0255
  // (−47%). 10%: the mean of 2000 links has a standard error of 2.6% of it, and R̂_r, estimated at
  // the same receiver points as F̂ (vector_transfer.h), is correlated with it, which biases their
  // ratio low by a few percent at one facing pair in 16; 10% still fails the point law 4-fold.
  EXPECT_NEAR(e.near_field / exact, 1.0, 0.10);
  EXPECT_LT(e.point_law / exact, 0.6);  // what the near-field law replaces
}

}  // namespace
}  // namespace facerad::test
