// The final gather's visibility points on a CLUSTER source whose bright part is hidden from the
// receiver (final_gather.cpp, source_point_by_power). A point link re-evaluated at x delivers the
// cluster's whole transfer toward x times the fraction of k rays from x to points on the source
// that arrive; that fraction stands for ∫ B v / ∫ B, so the points must be drawn by power, as the
// solver draws its own (visibility.h, sample_element_by_power). Drawn by area, they count hidden
// bright faces as much as visible dim ones: the MGF corridor's ceiling held its power in the
// patches just above its lamps, which the lamps hide from the floor, and the floor's near-field
// links from the ceiling delivered 1.77× their exact light (9b3975d).
//
// Scene (open, nothing else): a 2 × 1 m panel 4 m up, facing down, meshed 8 × 4 quads and welded
// (one cluster tree), its half x > 0 emitting 4× the radiosity of the half x < 0 (ρ = 0, so its
// radiosity is its emission exactly); 30 cm under the bright half a plate facing up (ρ 0.3: the
// bright half's links into it split the panel, so the panel's children are materialised; its
// back, toward the floor, is black); a 1 × 1 m floor patch at z = 0 under the panel, facing up
// (ρ 0.02: see the test).
// The plate hides the whole bright half (and a strip of the dim one) from every floor point, and
// nothing lights the floor but the panel, so its irradiance is exact by Lambert's polygon formula:
// E(x) = Σ over the panel halves of B · F(x → the half minus the plate's shadow, projected from x).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/form_factor.h"
#include "render/final_gather.h"
#include "render_test_scenes.h"
#include "scene/mesh_topology.h"
#include "scene/mesh_weld.h"

namespace facerad::test {
namespace {

constexpr float kPanelZ = 4.0f, kPlateZ = 3.7f;
constexpr float kDimRadiosity = 1.0f, kBrightRadiosity = 4.0f;  // B = π Le, W/m²

// An axis-aligned rectangle [x0, x1] × [y0, y1] of a horizontal plane.
struct Rect {
  double x0, x1, y0, y1;
  bool empty() const { return !(x1 > x0 && y1 > y0); }
};
const Rect kDim{-1.0, 0.0, -0.5, 0.5}, kBright{0.0, 1.0, -0.5, 0.5};
const Rect kPlate{-0.05, 1.0, -0.5, 0.5};
const Rect kFloor{-0.5, 0.5, -0.5, 0.5};

void add_rect_grid(Scene& scene, const Rect& r, float z, int nx, int ny, const Vec3f& front, uint32_t material) {
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const float x0 = float(r.x0 + (r.x1 - r.x0) * i / nx), x1 = float(r.x0 + (r.x1 - r.x0) * (i + 1) / nx);
      const float y0 = float(r.y0 + (r.y1 - r.y0) * j / ny), y1 = float(r.y0 + (r.y1 - r.y0) * (j + 1) / ny);
      add_quad(scene, {x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}, front, material);
    }
}

struct HiddenSourceScene {
  Scene scene;
  uint32_t dim = 0, bright = 0;  // the panel halves' materials
  size_t floor_first = 0, floor_end = 0;
};
HiddenSourceScene hidden_source_scene() {
  HiddenSourceScene s;
  Scene& scene = s.scene;
  const float dim_le = float(kDimRadiosity / kPiD), bright_le = float(kBrightRadiosity / kPiD);
  const uint32_t dim = s.dim = add_material(scene, "dim", Rgb::Zero(), Rgb::Constant(dim_le));
  const uint32_t bright = s.bright = add_material(scene, "bright", Rgb::Zero(), Rgb::Constant(bright_le));
  const uint32_t plate = add_material(scene, "plate", Rgb::Constant(0.3f), Rgb::Zero());
  const uint32_t floor = add_material(scene, "floor", Rgb::Constant(0.02f), Rgb::Zero());
  const Vec3f up(0, 0, 1), down(0, 0, -1);
  add_rect_grid(scene, kDim, kPanelZ, 4, 4, down, dim);
  add_rect_grid(scene, kBright, kPanelZ, 4, 4, down, bright);
  add_rect_grid(scene, kPlate, kPlateZ, 2, 2, up, plate);
  s.floor_first = scene.mesh.triangle_count();
  add_rect_grid(scene, kFloor, 0.0f, 4, 4, up, floor);
  s.floor_end = scene.mesh.triangle_count();
  finish_scene(scene, "hidden bright source");
  weld_vertices(scene.mesh);
  return s;
}

// F from x (on the floor, normal +z) to rectangle r of the panel's plane (front down).
double rect_form_factor(const Vec3d& x, const Rect& r) {
  if (r.empty()) return 0.0;
  const float z = kPanelZ;
  const Vec3f a(float(r.x0), float(r.y0), z), b(float(r.x1), float(r.y0), z), c(float(r.x1), float(r.y1), z),
      d(float(r.x0), float(r.y1), z);
  const std::array<Vec3d, 4> q = quad_corners(a, b, c, d, Vec3f(0, 0, -1));
  return point_polygon_form_factor(x, Vec3d(0, 0, 1), q.data(), 4);
}

// F from x to r minus the shadow rectangle s (both in the panel's plane): r \ s as up to four
// rectangles (left, right, and the middle column's bottom and top).
double visible_form_factor(const Vec3d& x, const Rect& r, const Rect& s) {
  const double sx0 = std::clamp(s.x0, r.x0, r.x1), sx1 = std::clamp(s.x1, r.x0, r.x1);
  const double sy0 = std::clamp(s.y0, r.y0, r.y1), sy1 = std::clamp(s.y1, r.y0, r.y1);
  if (!(sx1 > sx0 && sy1 > sy0)) return rect_form_factor(x, r);
  return rect_form_factor(x, {r.x0, sx0, r.y0, r.y1}) + rect_form_factor(x, {sx1, r.x1, r.y0, r.y1}) +
         rect_form_factor(x, {sx0, sx1, r.y0, sy0}) + rect_form_factor(x, {sx0, sx1, sy1, r.y1});
}

// The exact irradiance at floor point x: the plate's outline projected from x onto the panel's
// plane is its shadow there (parallel planes: a rectangle, scaled about x by z_panel / z_plate).
double exact_irradiance(const Vec3d& x) {
  const double k = double(kPanelZ) / double(kPlateZ);
  const Rect shadow{x.x() + k * (kPlate.x0 - x.x()), x.x() + k * (kPlate.x1 - x.x()), x.y() + k * (kPlate.y0 - x.y()),
                    x.y() + k * (kPlate.y1 - x.y())};
  return kDimRadiosity * visible_form_factor(x, kDim, shadow) + kBrightRadiosity * visible_form_factor(x, kBright, shadow);
}

// ε 1e-2 and the floor's ρ 0.02 keep the floor's link at the panel's root cluster: its bound
// ρ_r·B̂_s·A_s·A_r/(π d² + A_s) is 4e-4 of the emitted power, under ε even × 8 (the source-side
// near-contact rule's factor: the plate lies within the panel's radius), while the plate's links
// (ρ 0.3, 30 cm from the bright half) split the panel, whose two children are then its halves.
// (At ρ 0.5 the floor's link is split into the halves' and only the dim half's is live.)
TEST(GatherHiddenSource, TheHiddenBrightPartOfAClusterSourceSendsNothingThroughTheGather) {
  const HiddenSourceScene s = hidden_source_scene();
  const Scene& scene = s.scene;
  RayScene rays(scene.mesh);
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  FcrOptions fcr;
  fcr.error = 1e-2;
  const FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, fcr);
  const ElementHierarchy& h = result.hierarchy;
  GatherOptions options;
  options.rays_per_link = 16;
  const GatherContext context = make_gather_context(scene, result, options);

  // The scene exercises what it tests: every live link from the panel into the floor comes from
  // a cluster holding bright and dim faces, with materialised children (else the gather's points
  // are drawn by area either way).
  std::vector<char> floor_element(h.element_count(), 0);
  for (size_t t = s.floor_first; t < s.floor_end; ++t)
    for (uint32_t e = context.triangle_element[t]; e != kInvalidIndex; e = h.parent[e]) floor_element[e] = 1;
  int live = 0;
  for (const Link& link : result.links) {
    if (!floor_element[link.receiver] || !(link.visibility > 0.0f)) continue;
    const uint32_t src = link.source;
    int bright = 0, dim = 0;
    for (uint32_t i = 0; i < h.face_total[src]; ++i) {
      const uint32_t t = is_planar(h.kind[src]) ? h.node[src] : h.face_order[h.first_face[src] + i];
      bright += scene.mesh.material[t] == s.bright ? 1 : 0;
      dim += scene.mesh.material[t] == s.dim ? 1 : 0;
    }
    if (bright + dim == 0) continue;  // not from the panel (the plate's back sends nothing)
    ++live;
    EXPECT_FALSE(is_planar(h.kind[src])) << "link " << src << " -> " << link.receiver;
    EXPECT_TRUE(h.has_children(src)) << "link " << src << " -> " << link.receiver;
    EXPECT_GT(bright, 0) << "link " << src << " -> " << link.receiver;
    EXPECT_GT(dim, 0) << "link " << src << " -> " << link.receiver;
  }
  EXPECT_GE(live, 1);

  // The floor's mean irradiance over points stratified by area, each gathered on its own.
  const AreaStratifiedPoints points(scene.mesh, s.floor_first, s.floor_end);
  Pcg32 rng(5, 7);
  size_t visibility_rays = 0;
  constexpr int kPoints = 4000;
  double gathered = 0, exact = 0;
  for (int i = 0; i < kPoints; ++i) {
    const auto [t, x] = points(i, kPoints, rng);
    const Vec3f& n = h.face_normal[t];
    gathered += gather_irradiance(context, rays, t, context.leaf_at(t, x), x, n, options, rng, visibility_rays)[0];
    exact += exact_irradiance(x.cast<double>());
  }
  gathered /= kPoints, exact /= kPoints;
  std::printf("floor mean irradiance: exact %.5f W/m2, gather %.5f (%+.2f%%); %d live link(s) from the panel, "
              "%zu links, %zu visibility rays\n",
              exact, gathered, 100 * (gathered / exact - 1), live, result.links.size(), visibility_rays);
  // 5%, the MGF comparisons' bar (MgfCompare). Measured +0.6% (link-seed salts 0-4 × two gather
  // seeds: −2.2..+2.6%: the near-field gain's 16-pair estimate of the link's unoccluded transfer,
  // and the mean's own noise, ~1%). With the points drawn by area (source_point): +152.7%.
  EXPECT_NEAR(gathered / exact - 1, 0.0, 0.05);
}

}  // namespace
}  // namespace facerad::test
