// A near-field pair link from a FOLDED source cluster (faces turned both ways, like the two sides
// of a hollow wall) must not give any face more irradiance than the source's brightest radiosity,
// whatever the source's faces' radiosities (E ≤ π L_max). The link's gain is calibrated for a
// source of uniform radiosity (vector_transfer.h, PointLinkPairs::transfer), but the solver
// multiplies it by the source's actual intensity, max(0, P⃗·ω̄) + (S − |P⃗|)/4, and for a folded
// cluster whose faces toward the receiver are the bright ones that is twice or more what the
// uniform source sends. Between close facing panels that made the Jacobi sweep grow (the MGF
// hospital at ε 2e-4: 1000 sweeps, 1.6e17 W reflected of 150 W emitted); make_link caps the gain
// by folded_source_term.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <vector>

#include "cluster_form_factors.h"
#include "fcr_test_trees.h"
#include "radiosity/element_hierarchy.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "radiosity_test_scenes.h"

namespace facerad::test {
namespace {

// The brightest irradiance over r's faces through `link` when the source faces facing `lit`
// have radiosity 1 and the others 0 (the solver's gather_link with P⃗ = Σ B_f A_f n_f, S = Σ B_f A_f).
double brightest_face(const ElementHierarchy& h, uint32_t s, uint32_t r, const Link& link, const Vec3f& lit) {
  Vec3f power = Vec3f::Zero();
  float scalar = 0;
  for (uint32_t i = h.first_face[s]; i < h.first_face[s] + h.face_total[s]; ++i) {
    const uint32_t f = h.face_order[i];
    if (h.face_normal[f].dot(lit) <= 0.5f) continue;
    power += h.face_area_m2[f] * h.face_normal[f];
    scalar += h.face_area_m2[f];
  }
  const Rgb remainder = Rgb::Constant(source_remainder(scalar, power));
  ChannelVectors e = zero_channel_vectors();
  gather_link(link, {power, power, power}, h.moments[s].area_m2, Vec3f::Zero(), remainder, e);
  double brightest = 0;
  for (uint32_t i = h.first_face[r]; i < h.first_face[r] + h.face_total[r]; ++i)
    brightest = std::max(brightest, double(std::max(0.0f, h.face_normal[h.face_order[i]].dot(e[0]))));
  return brightest;
}

TEST(NearFieldFoldedSource, NoFaceGetsMoreThanTheBrightestSourceRadiosity) {
  // Source: one object of two faces, a 1 × 1 face at x = 0.1 facing +x and a 3 × 1 face at x = 0
  // facing −x (a slab's two sides: A = 4, |N| = 2, so T_s(+x) = (A − |N|)/4 = 0.5 while the +x face
  // alone sends 1 toward +x). Receiver: a 1 × 1 panel 5 cm in front of the +x face, facing it
  // (F from the panel to that face ≈ 0.9).
  Scene scene;
  const uint32_t m = add_material(scene, "grey", Rgb::Constant(0.5f), Rgb::Zero());
  SurfaceMesh slab;
  slab.positions = {{0.1f, 0, 0}, {0.1f, 1, 0}, {0.1f, 1, 1}, {0.1f, 0, 1},
                    {0, -1, 0},   {0, -1, 1},   {0, 2, 1},    {0, 2, 0}};
  slab.indices = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  add_surface_mesh(scene, "slab", slab, m);
  add_quad(scene, "panel", {0.15f, 0, 0}, {0.15f, 0, 1}, {0.15f, 1, 1}, {0.15f, 1, 0}, m, 2);
  const ClusterTree tree = balanced_cluster_tree(scene);
  RayScene rays(scene.mesh);
  const ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  const uint32_t s = object_root(scene, h, 0), r = object_root(scene, h, 1);
  ASSERT_NE(s, kInvalidIndex);
  ASSERT_NE(r, kInvalidIndex);
  double worst = 0;
  int near_field = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Link link = solver_link(h, rays, s, r, 16, seed, /*near_field=*/true);  // 16: the solver's near-link pairs
    near_field += link.near_field ? 1 : 0;
    worst = std::max(worst, brightest_face(h, s, r, link, Vec3f::UnitX()));
  }
  std::printf("folded source, its +x face lit: brightest receiver face %.3f of the source's radiosity\n", worst);
  // Every link takes the near-field transfer (else this tests the point law).
  EXPECT_EQ(near_field, 20);
  // E ≤ B_max exactly (float rounding aside): no face sees more than a whole hemisphere of the
  // brightest radiosity. Measured over the 20 links: 1.987 with the gain capped at 1/T_s alone
  // (up to 2 by that cap: the lit face sends 1, T_s 0.5), 0.996 with folded_source_term (1 here).
  EXPECT_LE(worst, 1.0 + 1e-5);
}

}  // namespace
}  // namespace facerad::test
