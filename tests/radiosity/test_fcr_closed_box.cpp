// Light must not reach the inside of a closed two-sided box. MGF furniture (the classroom's
// chair and table legs, cupboards, table tops) is modelled as closed shells of two-sided faces:
// split for fcr (scene/two_sided.h), every face becomes an outward front plus an inward twin 4ε
// behind it, and the twins face a closed, unlit volume. In truth they receive nothing: E = 0
// exactly. Light fcr delivers there is light the outside faces (and so the room) lose.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "cluster/face_clustering.h"
#include "radiosity/element_hierarchy.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/procedural_mesh.h"
#include "scene/two_sided.h"

namespace facerad::test {
namespace {

// The 4 × 4 × 3 m closed room (ρ 0.5), a 0.6 × 0.6 m lamp 1 cm under the ceiling facing down,
// and closed two-sided boxes: a cupboard against a wall, a table top floating at 0.72 m, a box on
// the floor, and 5 × 5 dark posts 1.5 × 1.5 × 45 cm (ρ 0.1: the classroom's chrome chair legs,
// whose inner faces got as much light as their outer ones).
Scene room_with_closed_boxes() {
  Scene scene;
  scene.path = "generated:room-with-closed-boxes";
  const uint32_t wall = add_material(scene, "wall", Rgb::Constant(0.5f), Rgb::Zero());
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Constant(0.5f), Rgb::Constant(10.0f));
  const uint32_t wood = add_material(scene, "wood", Rgb::Constant(0.6f), Rgb::Zero(), /*two_sided=*/true);
  const uint32_t chrome = add_material(scene, "chrome", Rgb::Constant(0.1f), Rgb::Zero(), /*two_sided=*/true);
  add_closed_room(scene, wall, 4);
  const float z = kClosedRoomZ - 0.01f;
  // Counter-clockwise seen from below: the lamp faces −z.
  add_quad(scene, "lamp", {1.7f, 1.7f, z}, {1.7f, 2.3f, z}, {2.3f, 2.3f, z}, {2.3f, 1.7f, z}, lamp, 1);
  add_surface_mesh(scene, "cupboard", make_box(Vec3f(0.0f, 1.0f, 0.0f), Vec3f(0.5f, 3.0f, 1.8f)), wood);
  add_surface_mesh(scene, "table top", make_box(Vec3f(2.5f, 0.5f, 0.72f), Vec3f(3.7f, 1.3f, 0.75f)), wood);
  add_surface_mesh(scene, "box", make_box(Vec3f(1.8f, 1.8f, 0.0f), Vec3f(2.2f, 2.2f, 0.4f)), wood);
  constexpr float kPostWidth = 0.015f;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const float x = 0.9f + 0.5f * float(i), y = 0.5f + 0.6f * float(j);  // clear of the other boxes
      add_surface_mesh(scene, "post " + std::to_string(5 * i + j),
                       make_box(Vec3f(x, y, 0.0f), Vec3f(x + kPostWidth, y + kPostWidth, 0.45f)), chrome);
    }
  return scene;
}

// The cause (diagnosed at 4e2539b, where this test failed: the posts' inner faces got 0.165 of
// their outer faces' light, worst post 0.755): a closed two-sided sheet and its inward twin have
// the same bounds, so the volume BVH over the cluster roots made them siblings, and a link
// accepted at that node (its bound is tiny on a dark, small post) has V ≈ 0.5 (the far wall's
// inner faces face the source but are hidden by the near wall; the near wall's inner faces turn
// away and are not sampled); the push then gave every face of the node V·Ẽ: the inner faces as
// much as the outer ones, the outer ones half of theirs. Coarser nodes holding several posts
// and their twins did the same. Classroom chair leg (diag at HEAD): all its links ended at its
// 16-face volume node (8 outer + 8 inner triangles) with V 0.33..0.67.
// The fix (element_hierarchy.cpp, ElementHierarchyOptions::two_sided_twin, set through
// FcrOptions::two_sided_twin): the backs of closed two-sided shells get a volume subtree of their
// own under the root, so no node below it holds both sides of a closed shell, and a link's V is
// measured on the side it lights. NoVolumeNodeBelowTheRootHoldsBothSidesOfASheet checks that.
// `facerad render` passes the twins (tests/app/test_closed_shell.cpp checks it through the
// command line). They darken the MgfCompare classroom's wit at --error 1e-3 (−4.1% → −8.5%,
// uniformly over its wall, flat display −6.2% → −9.3%), an ε error: from 5e-4 on wit agrees with
// and without them within 1.3 points of an 8192-spp reference, so that test runs at 3e-4.
// Not taken: splitting every partly visible volume receiver (the near-contact receiver split
// without its bound gate): 0.0054 here but it moved the MgfCompare classroom's wit −4.1% → −5.1%.
TEST(FcrClosedBox, InsideOfClosedTwoSidedBoxesStaysDark) {
  const Scene user = room_with_closed_boxes();
  const TwoSidedSplit split = split_two_sided(user);
  const Scene& scene = split.scene;
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.two_sided_twin = split.twin;
  // Coarser than the MGF comparison's 1e-3 (test_mgf_scenes.cpp): the classroom's ε is a fraction
  // of 24 lamps' power, so its links to one chair are as coarse as these are to the posts.
  options.error = 3e-3;
  const FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const TriangleMesh& mesh = scene.mesh;

  // Irradiance from the solution, E_f = (B_f − Eᵉ_f)/ρ_f (every ρ here is > 0).
  auto irradiance_power = [&](uint32_t f) {
    const Material& m = scene.materials[mesh.material[f]];
    return mesh.area(f) * (luminance(result.solution.radiosity[f]) - luminance(m.emitted_radiosity())) /
           luminance(m.reflectance);
  };
  // Per box: Σ A·E over its outside faces and over their inward twins; `outside`, `inside`: the posts'.
  std::map<std::string, std::array<double, 2>> boxes;
  double outside = 0, inside = 0, emitted = 0, absorbed = 0;
  for (uint32_t f = 0; f < mesh.triangle_count(); ++f) {
    const Material& m = scene.materials[mesh.material[f]];
    emitted += mesh.area(f) * luminance(m.emitted_radiosity());
    absorbed += (1 - luminance(m.reflectance)) * irradiance_power(f);
  }
  for (uint32_t f = 0; f < split.user_triangle_count; ++f) {
    const uint32_t twin = split.twin[f];
    if (twin == kInvalidIndex) continue;
    std::array<double, 2>& box = boxes[user.objects[user.mesh.object[f]].name];
    box[0] += irradiance_power(f);
    box[1] += irradiance_power(twin);
    if (user.objects[user.mesh.object[f]].name.rfind("post", 0) != 0) continue;
    outside += irradiance_power(f);
    inside += irradiance_power(twin);
  }
  double worst = 0;
  std::string worst_box;
  for (const auto& [name, box] : boxes) {
    if (box[1] / box[0] > worst) worst_box = name;
    worst = std::max(worst, box[1] / box[0]);
  }
  std::printf("closed boxes: %zu links; the posts' inner faces receive %.3g of what their outer faces do (worst box: %s, %.3g); "
              "absorbed %.5g W of %.5g emitted (%+.2f%%)\n",
              result.links.size(), inside / outside, worst_box.c_str(), worst, absorbed, emitted,
              100 * (absorbed / emitted - 1));
  ASSERT_GT(outside, 0.0);
  // Measured (ε 3e-3): 0.165 before the fix (4e2539b), 0.0054 with the volume-receiver split
  // tried above, 5.6e-6 with the back subtree (11,212 links; 11,263 before). In truth the ratio is
  // 0, and a both-sides receiver handing V·Ẽ to its hidden twins gives ≥ 0.1 at any V between 0.1
  // and 0.9; 1e-3 is ~200× the measured value (not traced further; of the order of what crosses
  // the 4ε gap between a face and its twin where a sheet meets the floor in test_fcr_no_leak).
  EXPECT_LT(inside / outside, 1e-3) << "light reaches the inside of closed boxes";
  // Per box the worst was 0.755 before the fix (a post whose links all stopped at its both-sides
  // volume node), 0.095 with the split tried; now 0.0082, the 40 cm box standing on the floor
  // (not traced further). 0.05 is 6× that and still 2× below the split's worst.
  EXPECT_LT(worst, 0.05) << worst_box << ": light reaches its inside";
  // Energy: in a closed room every emitted watt is absorbed somewhere. What fcr loses at this ε is
  // the vector model's (measured −4.2% before the fix, −4.3% with the split tried, −4.26% with the
  // back subtree; −2.7% at ε 1e-3); 6% allows that
  // and catches a leak that gives the inside faces the outside faces' light (~10% of emitted).
  EXPECT_NEAR(absorbed / emitted, 1.0, 0.06);
}

// The cause, structurally: a volume node below the root that holds a face and its twin. With the
// twins given (ElementHierarchyOptions::two_sided_twin) the root's two children are the fronts and
// the backs and no node below mixes them; without, the sheet and its twin (same bounds) share one.
TEST(FcrClosedBox, NoVolumeNodeBelowTheRootHoldsBothSidesOfASheet) {
  const TwoSidedSplit split = split_two_sided(room_with_closed_boxes());
  const Scene& scene = split.scene;
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  auto mixed_volume_nodes = [&](std::span<const uint32_t> twin) {
    ElementHierarchyOptions options;
    options.two_sided_twin = twin;
    const ElementHierarchy h = build_element_hierarchy(scene, tree, options);
    std::vector<uint32_t> mark(scene.mesh.triangle_count(), kInvalidIndex);
    size_t mixed = 0;
    for (uint32_t e = 1; e < h.element_count(); ++e) {
      if (h.kind[e] != ElementKind::kVolume) continue;
      const uint32_t lo = h.first_face[e], hi = lo + h.face_total[e];
      for (uint32_t i = lo; i < hi; ++i) mark[h.face_order[i]] = e;
      bool both = false;
      for (uint32_t i = lo; i < hi && !both; ++i) {
        const uint32_t t = split.twin[h.face_order[i]];
        both = t != kInvalidIndex && mark[t] == e;
      }
      mixed += both ? 1 : 0;
    }
    return mixed;
  };
  EXPECT_GT(mixed_volume_nodes({}), 0u) << "the scene no longer shows the cause this test is about";
  EXPECT_EQ(mixed_volume_nodes(split.twin), 0u);
}

}  // namespace
}  // namespace facerad::test
