// Faces on one hinge (radiosity/hinge_pencil.h): the exact "these two elements exchange no light"
// test for books (triangles on one edge), checked against the faces themselves, and what it does
// to the solver on the reflective book of issue 4 and on half-open books whose fronts face each
// other (where light must still pass).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cluster/face_clustering.h"
#include "radiosity/element_hierarchy.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/hinge_pencil.h"
#include "radiosity_test_scenes.h"
#include "scene/mesh_topology.h"
#include "radiosity/visibility.h"
#include "test_support.h"

namespace facerad::test {
namespace {

struct Page {
  double angle;  // of its third corner around the edge (0,0,0)-(0,1,0), in the x-z plane
  bool forward;  // corners "0 1 k" (normal (sin θ, 0, −cos θ)) or "1 0 k" (the opposite)
  uint32_t object = 0;
};

// Pages on the edge (0,0,0)-(0,1,0), third corners at y = 0.5 on the unit circle, all in one
// mesh with shared edge vertices (the OBJ book's layout). Object o has reflectance rho[o] and
// emitted radiance le[o] (grey).
Scene book_scene(const std::vector<Page>& pages, const std::vector<float>& rho, const std::vector<float>& le) {
  Scene scene;
  scene.path = "generated:book";
  std::vector<uint32_t> material;
  for (size_t o = 0; o < rho.size(); ++o)
    material.push_back(add_material(scene, "page" + std::to_string(o), Rgb::Constant(rho[o]), Rgb::Constant(le[o])));
  TriangleMesh& mesh = scene.mesh;
  mesh.positions = {Vec3f(0, 0, 0), Vec3f(0, 1, 0)};
  for (size_t k = 0; k < pages.size(); ++k) {
    mesh.positions.push_back(Vec3f(float(std::cos(pages[k].angle)), 0.5f, float(std::sin(pages[k].angle))));
    const uint32_t v = uint32_t(k + 2);
    if (pages[k].forward) mesh.indices.insert(mesh.indices.end(), {0u, 1u, v});
    else mesh.indices.insert(mesh.indices.end(), {1u, 0u, v});
    mesh.material.push_back(material[pages[k].object]);
    mesh.object.push_back(pages[k].object);
    mesh.source_face.push_back(uint32_t(k));
  }
  // Objects are contiguous runs of pages (the callers list them so).
  for (size_t o = 0; o < rho.size(); ++o) {
    SceneObject info;
    info.name = "object" + std::to_string(o);
    info.source = "generated";
    info.first_triangle = uint32_t(mesh.triangle_count());
    info.triangle_count = 0;
    for (size_t t = 0; t < mesh.triangle_count(); ++t)
      if (mesh.object[t] == o) {
        info.first_triangle = std::min(info.first_triangle, uint32_t(t));
        ++info.triangle_count;
      }
    scene.objects.push_back(info);
  }
  return scene;
}

// Independent of hinge_pencil: faces f and g can exchange light only if a corner of each lies
// strictly in front of the other's plane (one-sided faces; a triangle lies in the convex hull of
// its corners). Tolerance: 1e-6 of the unit-sized book, far above float rounding.
bool faces_may_exchange(const TriangleMesh& mesh, uint32_t f, uint32_t g) {
  auto in_front = [&](uint32_t a, uint32_t b) {
    const Vec3d n = mesh.double_area_normal(a).cast<double>().normalized();
    const Vec3d o = mesh.corner(a, 0).cast<double>();
    for (int k = 0; k < 3; ++k)
      if (n.dot(mesh.corner(b, k).cast<double>() - o) > 1e-6) return true;
    return false;
  };
  return in_front(f, g) && in_front(g, f);
}

// Every element of the hierarchy materialised (clusters down to the triangles).
ElementHierarchy full_hierarchy(const Scene& scene, const ClusterTree& tree) {
  ElementHierarchy h = build_element_hierarchy(scene, tree, {});
  for (uint32_t e = 0; e < h.element_count(); ++e)
    if (!is_planar(h.kind[e])) h.materialize_children(e);
  return h;
}

std::vector<uint32_t> faces_of(const ElementHierarchy& h, uint32_t e) {
  return std::vector<uint32_t>(h.face_order.begin() + h.first_face[e],
                               h.face_order.begin() + h.first_face[e] + h.face_total[e]);
}

// Books with random windings and angles: whenever the test says "nothing", no pair of their
// faces may exchange light (the test's claim, checked face by face); and it must decide pairs
// (a test that never says "nothing" would pass the first check too), also where both windings
// meet (the arcs, not only the windings, decide there).
TEST(HingePencil, ADroppedPairHasNoFacePairThatExchangesLight) {
  Pcg32 rng(20261225, 7);
  size_t pairs = 0, decided = 0, decided_mixed = 0, exchanging_pairs = 0;
  for (int trial = 0; trial < 24; ++trial) {
    // Trials 0..7: one winding (no exchange anywhere); 8..15: two wedges of opposite winding,
    // facing each other or not; 16..23: windings at random over random angles.
    const int n = 8 + int(rng.next_below(40));
    const double wedge = 0.2 + 1.5 * rng.next_float(), gap = 3.0 * rng.next_float();
    const bool facing = trial % 2 == 0;
    std::vector<Page> pages;
    for (int k = 0; k < n; ++k) {
      Page p;
      if (trial < 8) {
        p.angle = 2.0 * kPiD * rng.next_float();
        p.forward = trial % 2 == 0;
      } else if (trial < 16) {
        const bool first = k < n / 2;
        p.angle = (first ? 0.0 : wedge + gap) + wedge * rng.next_float();
        p.forward = first != facing;
      } else {
        p.angle = 2.0 * kPiD * rng.next_float();
        p.forward = rng.next_below(2) == 0;
      }
      pages.push_back(p);
    }
    const Scene scene = book_scene(pages, {0.5f}, {0.0f});
    const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
    const ElementHierarchy h = full_hierarchy(scene, tree);
    HingePencils pencils;
    pencils.grow(h);
    ASSERT_EQ(pencils.size(), h.element_count());
    for (uint32_t a = 0; a < h.element_count(); ++a)
      for (uint32_t b = a; b < h.element_count(); ++b) {
        ++pairs;
        bool exchange = false, mixed = false;
        const std::vector<uint32_t> fa = faces_of(h, a), fb = faces_of(h, b);
        for (uint32_t f : fa)
          for (uint32_t g : fb) {
            exchange = exchange || (f != g && faces_may_exchange(scene.mesh, f, g));
            mixed = mixed || pages[f].forward != pages[g].forward;
          }
        exchanging_pairs += exchange ? 1 : 0;
        ASSERT_EQ(pencils.exchange_nothing(h, a, b), pencils.exchange_nothing(h, b, a)) << a << " " << b;
        if (!pencils.exchange_nothing(h, a, b)) continue;
        ++decided;
        decided_mixed += mixed ? 1 : 0;
        ASSERT_FALSE(exchange) << "trial " << trial << ": elements " << a << ", " << b << " were said to exchange nothing";
      }
    if (trial < 8) {
      // One winding: nothing anywhere, decided at the root already (the cure of issue 4).
      EXPECT_TRUE(pencils.exchange_nothing(h, 0, 0)) << "trial " << trial;
    }
  }
  std::printf("  %zu element pairs, %zu with a face pair that may exchange, %zu decided \"nothing\" (%zu of "
              "them with both windings)\n", pairs, exchanging_pairs, decided, decided_mixed);
  EXPECT_GT(exchanging_pairs, pairs / 20) << "the random books hardly exchange light: the check proves little";
  EXPECT_GT(decided_mixed, pairs / 50) << "pairs with both windings are never decided";
}

// The reflective book of issue 4 (every page "0 1 k" over the whole circle, Eᵉ = 1 W/m², ρ 0.5):
// exact B = Eᵉ everywhere (no front sees another front, hinge_pencil.h). The oracle alone split
// every pair of page clusters (the bound has the whole-sphere spread) until the link cap stopped
// it from 10^4 pages on; with the hinge test the root's self-link is dropped at once: no link, no
// ray, the cap never near, B = Eᵉ to the last bit. Sanitized: 10^4 pages (the same path).
TEST(HingePencil, AReflectiveBookNeedsNoLinkAndStaysExact) {
  const int n = kSanitizedBuild ? 10000 : 100000;
  std::vector<Page> pages;
  for (int k = 0; k < n; ++k) pages.push_back(Page{2.0 * kPiD * (k + 0.5) / n, true, 0});
  const Scene scene = book_scene(pages, {0.5f}, {1.0f / kPi});
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  RayScene rays(scene.mesh);
  const FcrResult r = solve_face_cluster_radiosity_detailed(scene, tree, rays, FcrOptions{});
  const RadiosityStats& stats = r.solution.stats;
  for (const std::string& round : stats.rounds_json) {
    EXPECT_NE(round.find("\"links\": 0,"), std::string::npos) << round;
    EXPECT_NE(round.find("\"link_cap_hit\": false"), std::string::npos) << round;
  }
  EXPECT_EQ(stats.links, 0u);
  EXPECT_EQ(stats.rays, 0u);
  EXPECT_EQ(stats.reflected_power, 0.0);
  ASSERT_EQ(r.solution.radiosity.size(), size_t(n));
  for (const Rgb& b : r.solution.radiosity) ASSERT_TRUE((b == Rgb::Constant(1.0f)).all()) << "B must be Eᵉ exactly: " << b.transpose();
  std::printf("  %d pages: %zu links, %zu elements, %zu rays\n", n, stats.links, stats.elements, stats.rays);
}

// Half-open books, where the hinge test must let light through. Emitters (ρ 0, Eᵉ = 1 W/m²)
// on [0°, 40°] and receivers (ρ 0.5, dark) on [60°, 100°], 8 pages each, one mesh on one edge.
//  • Facing (emitters "1 0 k", whose fronts face increasing angles, receivers "0 1 k"): every
//    emitter's front sees every receiver's front; the clusters mix both windings and their arcs
//    overlap, so nothing between the groups may be dropped. Reference: the path tracer's
//    per-object means (one bounce: the emitters are black). The receivers' mean is within 3% of
//    it (the Cornell box's tolerance; measured below), the emitters' exact (Le).
//  • Turned away (the windings swapped): fronts face away from the other group, so the exact
//    answer is B = 0 on the receivers, and the hinge test drops everything: no link.
TEST(HingePencil, AHalfOpenBookPassesLightOnlyWhereFrontsFaceEachOther) {
  for (const bool facing : {true, false}) {
    std::vector<Page> pages;
    const double degree = kPiD / 180.0;
    for (int k = 0; k < 8; ++k) pages.push_back(Page{(2.5 + 5.0 * k) * degree, !facing, 0});
    for (int k = 0; k < 8; ++k) pages.push_back(Page{(62.5 + 5.0 * k) * degree, facing, 1});
    const Scene scene = book_scene(pages, {0.0f, 0.5f}, {1.0f / kPi, 0.0f});
    RadiosityStats stats;
    const std::vector<Rgb> fcr = fcr_object_means(scene, 2e-4, &stats);
    const RayScene rays(scene.mesh);
    const PathTracedMeans reference = object_mean_radiance_path_traced(scene, rays, 100000, 11);
    std::printf("  %s: fcr %zu links, %zu elements; receivers fcr %.5g, path tracer %.5g +- %.2g; emitters %.5g\n",
                facing ? "facing" : "turned away", stats.links, stats.elements, fcr[1][0], reference.mean[1][0],
                reference.standard_error[1][0], fcr[0][0]);
    EXPECT_FLOAT_EQ(fcr[0][0], 1.0f / kPi);
    if (facing) {
      ASSERT_GT(reference.mean[1][0], 0.01f) << "the receivers see the emitters";
      EXPECT_GT(stats.links, 0u);
      EXPECT_NEAR(fcr[1][0], reference.mean[1][0], 0.03 * reference.mean[1][0]);
    } else {
      EXPECT_EQ(reference.mean[1][0], 0.0f) << "the path tracer finds light where no front faces another";
      EXPECT_EQ(fcr[1][0], 0.0f);
      EXPECT_EQ(stats.links, 0u);
    }
  }
}

}  // namespace
}  // namespace facerad::test
