#include "radiosity/progressive_radiosity.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>

#include "radiosity/form_factor.h"
#include "radiosity/visibility.h"
#include "scene/cancellation.h"
#include "scene/log.h"
#include "scene/timer.h"

namespace facerad {

namespace {

constexpr int kMaxShooterSamples = 64;
constexpr int kMaxReceiverSamples = 16;
constexpr int kMaxElementLevel = 3;
constexpr int kMaxElementsPerPatch = 1 << (2 * kMaxElementLevel);  // 4^3 = 64

// The patches, as parallel arrays. Corners run counter-clockwise seen from the side the patch
// emits and receives on, so `normal` is that side's outward normal (a two-sided face's back
// patch has its corners reversed).
struct Patches {
  std::vector<std::array<Vec3f, 3>> corners;
  std::vector<Vec3f> normal;
  std::vector<Vec3f> centroid;
  std::vector<float> area_m2;
  std::vector<float> radius_m;  // largest centroid-to-corner distance
  std::vector<uint32_t> triangle;
  std::vector<uint8_t> back_side;
  std::vector<Rgb> reflectance;
  std::vector<Rgb> emitted_radiosity;

  // The receiving elements (Cohen et al. 1986 substructuring): patch i's elements_per_patch
  // sub-triangles are elements [i·K, (i+1)·K), in subdivide()'s order, with the patch's normal,
  // triangle and material.
  int elements_per_patch = 1;
  std::vector<std::array<Vec3f, 3>> element_corners;
  std::vector<Vec3f> element_centroid;
  std::vector<float> element_area_m2;

  size_t size() const { return area_m2.size(); }
  size_t element_count() const { return element_area_m2.size(); }
};

// Regular 4-way midpoint subdivision of one patch into 4^level elements, subdivide()'s order.
void add_elements(Patches& p, const Vec3f& a, const Vec3f& b, const Vec3f& c, int level) {
  if (level == 0) {
    p.element_corners.push_back({a, b, c});
    p.element_centroid.push_back((a + b + c) / 3.0f);
    p.element_area_m2.push_back(0.5f * (b - a).cross(c - a).norm());
    return;
  }
  Vec3f ab = 0.5f * (a + b), bc = 0.5f * (b + c), ca = 0.5f * (c + a);
  add_elements(p, a, ab, ca, level - 1);
  add_elements(p, ab, b, bc, level - 1);
  add_elements(p, ca, bc, c, level - 1);
  add_elements(p, ab, bc, ca, level - 1);
}

void add_patch(Patches& p, const Vec3f& a, const Vec3f& b, const Vec3f& c, uint32_t t, bool back,
               const Material& m) {
  Vec3f n2 = (b - a).cross(c - a);
  float area = 0.5f * n2.norm();
  if (!(area > 0.0f)) return;  // contributes nothing; its triangle keeps its emission
  Vec3f centroid = (a + b + c) / 3.0f;
  p.corners.push_back({a, b, c});
  p.normal.push_back(n2.normalized());
  p.centroid.push_back(centroid);
  p.area_m2.push_back(area);
  p.radius_m.push_back(std::max({(a - centroid).norm(), (b - centroid).norm(), (c - centroid).norm()}));
  p.triangle.push_back(t);
  p.back_side.push_back(back ? 1 : 0);
  p.reflectance.push_back(m.reflectance);
  p.emitted_radiosity.push_back(m.emitted_radiosity());
}

// Regular 4-way midpoint subdivision to `level`; the four children keep the parent's orientation.
void subdivide(Patches& p, const Vec3f& a, const Vec3f& b, const Vec3f& c, int level, uint32_t t, bool back,
               const Material& m) {
  if (level == 0) {
    add_patch(p, a, b, c, t, back, m);
    return;
  }
  Vec3f ab = 0.5f * (a + b), bc = 0.5f * (b + c), ca = 0.5f * (c + a);
  subdivide(p, a, ab, ca, level - 1, t, back, m);
  subdivide(p, ab, b, bc, level - 1, t, back, m);
  subdivide(p, ca, bc, c, level - 1, t, back, m);
  subdivide(p, ab, bc, ca, level - 1, t, back, m);
}

Patches build_patches(const Scene& scene, const ProgressiveOptions& options) {
  Patches p;
  const TriangleMesh& mesh = scene.mesh;
  for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
    const Material& m = scene.material_of(t);
    const int level = patch_subdivision_level(mesh.area(t), options.max_patch_area, options.max_subdivision_level);
    const Vec3f &a = mesh.corner(t, 0), &b = mesh.corner(t, 1), &c = mesh.corner(t, 2);
    subdivide(p, a, b, c, level, t, false, m);
    if (m.two_sided) subdivide(p, a, c, b, level, t, true, m);
  }
  int element_level = std::clamp(options.element_level, 0, kMaxElementLevel);
  p.elements_per_patch = 1 << (2 * element_level);
  for (size_t i = 0; i < p.size(); ++i) add_elements(p, p.corners[i][0], p.corners[i][1], p.corners[i][2], element_level);
  return p;
}

// Sutherland–Hodgman clip of a triangle to the half-space n·(y − x) ≥ 0: at most 4 vertices.
int clip_to_horizon(const std::array<Vec3f, 3>& triangle, const Vec3d& x, const Vec3d& n, Vec3d* out) {
  int count = 0;
  for (int i = 0; i < 3; ++i) {
    Vec3d a = triangle[i].cast<double>(), b = triangle[(i + 1) % 3].cast<double>();
    double da = n.dot(a - x), db = n.dot(b - x);
    if (da >= 0.0) out[count++] = a;
    if ((da >= 0.0) != (db >= 0.0)) out[count++] = a + (da / (da - db)) * (b - a);
  }
  return count;
}

// Everything one shot needs to evaluate a receiver, read-only during the parallel loop.
//
// Substructuring (Cohen, Greenberg, Immel & Brock 1986): patches shoot, elements receive, and each
// element keeps its own unshot radiosity ΔB_e. A shot of patch s sends a receiving point x
//     ΔB(x) = ρ(x) Σ_e ΔB_e F(x → e),   F(x → e) = ∫_e cosθ_x cosθ_y v(x, y) / (π r²) dy,
// the sum over s's elements. Its Wallace estimate draws the n shooter points y_j with density
// p(y) = ΔB(y) / Φ_s over the patch (luminance; ΔB(y) = ΔB_e on element e, Φ_s = Σ_e ΔB_e A_e), in
// n strata of that power's cumulative distribution, uniform (stratified) within each element:
//     Σ_e ΔB_e F(x → e) ≈ (1/n) Σ_j ΔB(y_j) G(x, y_j) v_j / p(y_j) = Σ_j ΔB_{e_j} a_{e_j} G_j v_j,
//     a_e = Φ_s / (n ΔB_e)  (the area a point of element e stands for: A_e over its expected count
//     n ΔB_e A_e / Φ_s), G = cosθ_x cosθ_y / (π r² + a), the disc-source term of Wallace et al.
// Per colour channel the point carries ΔB_e(c)·a_e (the channels share the luminance's points).
// For a uniform patch a_e = A_s/n: exactly the one-radiosity patch shot. Where ΔB is concentrated
// (a ceiling patch straddling the edge of a lamp 2 cm below it, bright only right above the lamp,
// where the lamp hides it from the room) the points sit where the power is, so their visibility
// is the visibility of the light: with one ΔB per patch spread uniformly over its area the light of
// the spot left from the parts the room can see (test_progressive_near_contact: floor 4.8×,
// walls 3.5× the path tracer). The receiving elements also resolve where a patch receives: a
// patch straddling the lamp's edge gets the spot's light on its part above the lamp only.
struct ShotContext {
  const Patches* patches;
  const RayScene* rays;
  const std::vector<SurfaceSample>* receiver_points;  // receiver_samples per element
  const std::vector<SurfaceSample>* patch_points;     // receiver_samples per patch
  float element_near_factor;
  // Adaptive substructuring (see receiver_gather): a receiver gathers at its elements when the
  // power this shot would misplace within it, kept as one radiosity, exceeds split_power
  // (luminance W: element_split_power × the emitted power).
  double split_power;
  int receiver_samples;
  int shooter_samples;
  float near_factor;
  float plane_tolerance_m;
  uint64_t seed;
  uint64_t shot;
  uint32_t shooter;
  // The shooter's elements this shot: unshot ΔB_e·a_e per point (per channel), the area share a_e,
  // the inclusive cumulative luminance power Σ ΔB·A over its elements, and, when only one element
  // holds power, that element (then every point is drawn on it, as for an unsplit patch).
  std::array<Rgb, kMaxElementsPerPatch> shot_unshot;
  std::array<Rgb, kMaxElementsPerPatch> carried;
  std::array<float, kMaxElementsPerPatch> share_m2;
  std::array<double, kMaxElementsPerPatch> cumulative_power;
  int powered_elements;
  int single_powered;
  // Every element holds the same ΔB (an emitter, a patch that never split, or one element per
  // patch): the patch shoots as one, its data in slot 0 (points on the whole patch, Lambert's
  // factor of the whole patch, a_e = A_s/n).
  bool uniform;
};

// What the n shooter points (≤ ctx.shooter_samples, drawn by power, see ShotContext) give a
// receiving point x: the Wallace sum Σ_j ΔB_e a_e G_j v_j, and the G-weighted sums of all and of
// the visible points' kernels, whose ratio is the visible fraction (the points carry equal power
// Φ_s/n each, so the G-weighted fraction is the power-weighted one). Each point then stands for
// shooter_samples/n times its area share.
struct PointShot {
  Rgb wallace = Rgb::Zero();
  double kernel = 0.0, visible_kernel = 0.0;
};

PointShot shoot_points(const ShotContext& ctx, const SurfaceSample& x, const Vec3f& nr, int n, Pcg32& rng,
                       size_t& rays_cast) {
  const Patches& p = *ctx.patches;
  const uint32_t s = ctx.shooter;
  const Vec3f& ns = p.normal[s];
  const int K = p.elements_per_patch;
  const size_t first_element = size_t(s) * K;

  // The n shooter points, drawn by power (see ShotContext), grouped by element.
  std::array<SurfaceSample, kMaxShooterSamples> samples;
  std::array<uint8_t, kMaxShooterSamples> element_of;
  const float share_scale = float(ctx.shooter_samples) / float(n);
  if (ctx.uniform || ctx.powered_elements == 1) {
    // One radiosity over the whole patch (or one element): stratified points on that triangle.
    const auto& c = ctx.uniform ? p.corners[s] : p.element_corners[first_element + ctx.single_powered];
    sample_triangle(c[0], c[1], c[2], ns, p.triangle[s], rng, std::span<SurfaceSample>(samples.data(), size_t(n)));
    std::fill(element_of.begin(), element_of.begin() + n, uint8_t(ctx.single_powered));
  } else {
    std::array<uint8_t, kMaxElementsPerPatch> count;
    std::fill(count.begin(), count.begin() + K, uint8_t(0));
    const double total = ctx.cumulative_power[K - 1];
    for (int i = 0; i < n; ++i) {
      const double u = (i + double(rng.next_float())) / n * total;
      int e = int(std::upper_bound(ctx.cumulative_power.begin(), ctx.cumulative_power.begin() + K, u) -
                  ctx.cumulative_power.begin());
      e = std::min(e, K - 1);
      while (e > 0 && ctx.share_m2[e] <= 0.0f) --e;  // u at the top edge of a zero-power element's empty range
      ++count[e];
    }
    int offset = 0;
    for (int e = 0; e < K; ++e) {
      if (count[e] == 0) continue;
      const auto& c = p.element_corners[first_element + e];
      sample_triangle(c[0], c[1], c[2], ns, p.triangle[s], rng,
                      std::span<SurfaceSample>(samples.data() + offset, size_t(count[e])));
      std::fill(element_of.begin() + offset, element_of.begin() + offset + count[e], uint8_t(e));
      offset += count[e];
    }
  }

  PointShot shot;
  const float patch_area = p.area_m2[s];
  for (int j = 0; j < n; ++j) {
    const SurfaceSample& y = samples[j];
    Vec3f d = y.position - x.position;
    float r2 = d.squaredNorm();
    float cos_r_times_r = nr.dot(d);
    float cos_s_times_r = -ns.dot(d);
    if (!(cos_r_times_r > 0.0f && cos_s_times_r > 0.0f)) continue;
    const int e = element_of[j];
    // Disc term with the point's area share, at most the patch's (a share above it belongs to
    // a rare point of a dim element, whose disc is no bigger than the patch).
    const float share = share_scale * ctx.share_m2[e];
    const float g = (cos_r_times_r * cos_s_times_r / r2) / (kPi * r2 + std::min(share, patch_area));
    shot.kernel += g;
    ++rays_cast;
    if (segment_unoccluded(*ctx.rays, x, y)) {
      shot.visible_kernel += g;
      shot.wallace += ctx.carried[e] * (share_scale * g);
    }
  }
  return shot;
}

// Lambert's exact unoccluded Σ_e ΔB_e F(x → e) over the shooter's elements (the whole patch when
// uniform), each clipped to x's horizon (normal nr); zero behind the one-sided shooter.
Rgb exact_unoccluded(const ShotContext& ctx, const Vec3f& x, const Vec3f& nr) {
  const Patches& p = *ctx.patches;
  const uint32_t s = ctx.shooter;
  if (!(p.normal[s].dot(x - p.centroid[s]) > 0.0f)) return Rgb::Zero();
  const int K = p.elements_per_patch;
  const Vec3d xd = x.cast<double>(), nd = nr.cast<double>();
  Rgb exact = Rgb::Zero();
  for (int e = 0; e < (ctx.uniform ? 1 : K); ++e) {
    if (ctx.share_m2[e] <= 0.0f) continue;
    std::array<Vec3d, 4> polygon;
    int count = clip_to_horizon(ctx.uniform ? p.corners[s] : p.element_corners[size_t(s) * K + e], xd, nd,
                                polygon.data());
    if (count < 3) continue;
    const double f = point_polygon_form_factor(xd, nd, polygon.data(), count);
    if (f > 0.0) exact += ctx.shot_unshot[e] * float(f);
  }
  return exact;
}

// The visible fraction of the shooter seen from x: the kernel-weighted one of shot's points, or,
// when every point fell below x's horizon, one ray to the horizon-clipped patch's vertex mean.
double visible_fraction(const ShotContext& ctx, const SurfaceSample& x, const Vec3f& nr, const PointShot& shot,
                        size_t& rays_cast) {
  if (shot.kernel > 0.0) return shot.visible_kernel / shot.kernel;
  const Patches& p = *ctx.patches;
  const uint32_t s = ctx.shooter;
  std::array<Vec3d, 4> polygon;
  int count = clip_to_horizon(p.corners[s], x.position.cast<double>(), nr.cast<double>(), polygon.data());
  if (count < 3) return 0.0;
  Vec3d mean = Vec3d::Zero();
  for (int k = 0; k < count; ++k) mean += polygon[k];
  SurfaceSample y{(mean / count).cast<float>(), p.normal[s], p.triangle[s]};
  ++rays_cast;
  return segment_unoccluded(*ctx.rays, x, y) ? 1.0 : 0.0;
}

// Σ_e ΔB_e F(x → e) over the shooter's elements at receiving point x (normal nr), with visibility:
// the Wallace sum, or, near the shooter (x within near_factor × its radius), where that
// point-source sum is biased, Lambert's exact unoccluded factor times the visible fraction.
Rgb point_gather(const ShotContext& ctx, const SurfaceSample& x, const Vec3f& nr, int n, Pcg32& rng,
                 size_t& rays_cast) {
  const Patches& p = *ctx.patches;
  const uint32_t s = ctx.shooter;
  if (!(p.normal[s].dot(x.position - p.centroid[s]) > 0.0f)) return Rgb::Zero();  // behind the shooter
  const PointShot shot = shoot_points(ctx, x, nr, n, rng, rays_cast);
  const float near_distance = ctx.near_factor * p.radius_m[s];
  if (!(near_distance > 0.0f && (x.position - p.centroid[s]).norm() < near_distance)) return shot.wallace;
  const Rgb exact = exact_unoccluded(ctx, x.position, nr);
  if ((exact <= 0.0f).all()) return Rgb::Zero();
  return exact * float(visible_fraction(ctx, x, nr, shot, rays_cast));
}

// How a receiver took a shot.
enum class Gathered { kNone, kPatch, kElements };

// Gathers the shot into receiver patch r: kElements writes each element's ΔB_e to gathered[0..K),
// kPatch writes one ΔB for all of r's elements to gathered[0], kNone when the pair cannot
// exchange light.
//
// Adaptive substructuring (Cohen et al. 1986, elements only where they matter). What r's
// elements change is where r's next shot leaves from: a patch that keeps one ΔB re-shoots light
// received on one part of it from its whole area (the ceiling spot above a lamp 2 cm below it,
// which the lamp hides from the room, left through the parts the room sees). If r keeps the
// shot's mean, the power placed on the wrong part of it is
//     M = ½ ∫_r |ΔB(x) − ΔB̄_r| dA,   ΔB(x) = ρ_r Σ_e ΔB_e F(x → e) (unoccluded),
// estimated at r's element points, M ≈ ½ ρ_r Σ_k A_k |ΔB_k − ΔB̄_r|, and the next bounce of M is
// what goes wrong. So r gathers at its elements (each element's points with all n shooter
// points and their own visibility) when M > split_power = element_split_power × Φ_emitted, an
// error budget in the same absolute units as the stopping threshold, and once otherwise, at its
// patch point(s) for all its elements, which stay equal: a patch that never splits shoots as
// one, as in the solver without elements. Only receivers within element_near_factor × (the two
// radii summed) of the shooter are considered: farther, F varies over r by ~2R_r/d of itself
// (the 1/d² falloff) and the shot lights r smoothly. M counts the visibility too: each element
// point's factor is Lambert's times its own visible fraction (from n/K shooter points, the rays
// an unsplit near receiver casts anyway), so a shadow edge across a near receiver splits it.
//
// One quadrature either way. Within that range the unoccluded factor is Lambert's at r's element
// points whether r splits or not (their area mean when it does not), times the visible fraction
// (the patch point's rays unsplit, each element point's split), and the M estimate reuses those
// factors. r's row sum (Σ over shooters of its factors, 1 in a closed scene) then does not depend
// on which shots split it: the patch centroid's factor for unsplit shots and the elements' for
// split ones left the furnace 1.7% off, and a centroid-factor patch mean rescaling the split
// elements put the 2 cm lamp room's floor at +61% (the centroid's factor is a poor mean of a
// spot smaller than the patch).
Gathered receiver_gather(const ShotContext& ctx, uint32_t r, Rgb* gathered, size_t& rays_cast) {
  const Patches& p = *ctx.patches;
  const uint32_t s = ctx.shooter;
  const Vec3f& ns = p.normal[s];
  const Vec3f& nr = p.normal[r];
  const Vec3f& cs = p.centroid[s];

  // Cull pairs that cannot exchange light: the receiver wholly behind the shooter (one-sided
  // emission) or the shooter wholly behind the receiver (one-sided reception).
  float ahead_of_shooter = -1e30f, ahead_of_receiver = -1e30f;
  for (int k = 0; k < 3; ++k) {
    ahead_of_shooter = std::max(ahead_of_shooter, ns.dot(p.corners[r][k] - cs));
    ahead_of_receiver = std::max(ahead_of_receiver, nr.dot(p.corners[s][k] - p.centroid[r]));
  }
  if (ahead_of_shooter <= ctx.plane_tolerance_m || ahead_of_receiver <= ctx.plane_tolerance_m) return Gathered::kNone;

  Pcg32 rng(link_seed(s, r, ctx.shot), ctx.seed);
  const int K = p.elements_per_patch;
  const int rs = ctx.receiver_samples;
  const bool near = (p.centroid[r] - cs).norm() < ctx.element_near_factor * (p.radius_m[s] + p.radius_m[r]);
  if (K == 1 || !near) {
    Rgb sum = Rgb::Zero();
    for (int j = 0; j < rs; ++j)
      sum += point_gather(ctx, (*ctx.patch_points)[size_t(r) * rs + j], nr, ctx.shooter_samples, rng, rays_cast);
    gathered[0] = p.reflectance[r] * sum / float(rs);
    return Gathered::kPatch;
  }

  // Lambert's factor at every element point, and its area mean over the patch.
  const SurfaceSample* element_points = &(*ctx.receiver_points)[size_t(r) * K * rs];
  const float* element_area = &p.element_area_m2[size_t(r) * K];
  std::array<Rgb, kMaxElementsPerPatch * kMaxReceiverSamples> exact;
  Rgb patch_exact = Rgb::Zero();
  for (int k = 0; k < K; ++k)
    for (int j = 0; j < rs; ++j)
      patch_exact += (exact[k * rs + j] = exact_unoccluded(ctx, element_points[k * rs + j].position, nr)) * element_area[k];
  if ((patch_exact <= 0.0f).all()) return Gathered::kNone;  // no point of r sees the shooter's front

  // Every element point's visible fraction from m = n/K shooter points (at least 1), so that the
  // unsplit patch costs the n rays per receiving point a far one does. The kernel sums are kept:
  // a split pools them with the rest of its n points instead of casting these again.
  const int n = ctx.shooter_samples;
  const int m = std::max(1, n / K);
  std::array<double, kMaxElementsPerPatch * kMaxReceiverSamples> kernel, visible_kernel;
  std::array<float, kMaxElementsPerPatch * kMaxReceiverSamples> visible;
  std::array<Rgb, kMaxElementsPerPatch> element_gather;
  Rgb patch_gather = Rgb::Zero();
  for (int k = 0; k < K; ++k) {
    element_gather[k] = Rgb::Zero();
    for (int j = 0; j < rs; ++j) {
      const int i = k * rs + j;
      kernel[i] = visible_kernel[i] = 0.0;
      visible[i] = 0.0f;
      if ((exact[i] <= 0.0f).all()) continue;
      const SurfaceSample& x = element_points[i];
      const PointShot shot = shoot_points(ctx, x, nr, m, rng, rays_cast);
      kernel[i] = shot.kernel, visible_kernel[i] = shot.visible_kernel;
      visible[i] = float(visible_fraction(ctx, x, nr, shot, rays_cast));
      element_gather[k] += exact[i] * visible[i];
    }
    element_gather[k] /= float(rs);
    patch_gather += element_gather[k] * element_area[k];
  }
  patch_gather /= p.area_m2[r];

  // The misplaced power M of the shot kept as r's mean, from the element values WITH their
  // visibility: where a shadow, not the geometry, makes the shot vary across r (the gap faces of
  // two slabs 1 cm apart, lit through the rim), the element points disagree in V and M sees it;
  // the unoccluded factors alone saw a uniform receiver there and kept it as one (a gap face
  // 1.30% off in ProgressiveCoincidentCopies at element_split_power 1e-5), or split one whose
  // geometric variation the shadow hid. With m = 1 ray a point's V is 0 or 1, so a penumbra
  // overstates M: it errs toward splitting, which costs rays, never accuracy.
  const double mean_luminance = luminance(patch_gather);
  double deviation = 0.0;
  for (int k = 0; k < K; ++k) deviation += std::abs(double(luminance(element_gather[k])) - mean_luminance) * element_area[k];
  const double misplaced = 0.5 * double(luminance(p.reflectance[r])) * deviation;

  if (!(misplaced > ctx.split_power)) {
    // Unsplit: the patch mean of each element point's factor times its own visible fraction
    // (each element's own, not the patch centroid's: near a shooter the visibility varies over r
    // with its factor; for two slabs 1 cm apart in a furnace the centroid's visibility for every
    // element put a gap face 1.3% off, each element's own 0.3%).
    gathered[0] = p.reflectance[r] * patch_gather;
    return Gathered::kPatch;
  }
  // Split: every element point with all n shooter points, the m above pooled with n − m more.
  for (int k = 0; k < K; ++k) {
    Rgb sum = Rgb::Zero();
    for (int j = 0; j < rs; ++j) {
      const int i = k * rs + j;
      if ((exact[i] <= 0.0f).all()) continue;
      float v = visible[i];
      if (n > m) {
        const SurfaceSample& x = element_points[i];
        const PointShot more = shoot_points(ctx, x, nr, n - m, rng, rays_cast);
        const double pooled = kernel[i] + more.kernel;
        if (pooled > 0.0) v = float((visible_kernel[i] + more.visible_kernel) / pooled);
      }
      sum += exact[i] * v;
    }
    gathered[k] = p.reflectance[r] * sum / float(rs);
  }
  return Gathered::kElements;
}

std::string round_json(size_t shots, double unshot_fraction, size_t rays, size_t element_gathers, double seconds) {
  char buffer[200];
  std::snprintf(buffer, sizeof buffer,
                "{\"shots\":%zu,\"unshot_fraction\":%.6g,\"rays\":%zu,\"element_gathers\":%zu,\"seconds\":%.6g}",
                shots, unshot_fraction, rays, element_gathers, seconds);
  return buffer;
}

// The same recursion as subdivide(), emitting triangles into a mesh.
void subdivide_into(TriangleMesh& out, const Vec3f& a, const Vec3f& b, const Vec3f& c, int level,
                    uint32_t material, uint32_t object, uint32_t source_face) {
  if (level == 0) {
    uint32_t base = uint32_t(out.positions.size());
    out.positions.insert(out.positions.end(), {a, b, c});
    out.indices.insert(out.indices.end(), {base, base + 1, base + 2});
    out.material.push_back(material);
    out.object.push_back(object);
    out.source_face.push_back(source_face);
    return;
  }
  Vec3f ab = 0.5f * (a + b), bc = 0.5f * (b + c), ca = 0.5f * (c + a);
  subdivide_into(out, a, ab, ca, level - 1, material, object, source_face);
  subdivide_into(out, ab, b, bc, level - 1, material, object, source_face);
  subdivide_into(out, ca, bc, c, level - 1, material, object, source_face);
  subdivide_into(out, ab, bc, ca, level - 1, material, object, source_face);
}

}  // namespace

int patch_subdivision_level(float area_m2, float max_patch_area_m2, int max_level) {
  int level = 0;
  if (max_patch_area_m2 > 0.0f) {
    while (level < max_level && area_m2 > max_patch_area_m2) {
      area_m2 *= 0.25f;
      ++level;
    }
  }
  return level;
}

Scene subdivide_scene(const Scene& scene, float max_patch_area_m2, int max_level) {
  Scene out;
  out.path = scene.path;
  out.materials = scene.materials;
  out.camera = scene.camera;
  const TriangleMesh& mesh = scene.mesh;
  // Objects' triangles are contiguous and in order, so each object stays one contiguous range.
  std::vector<uint32_t> object_first(scene.objects.size(), kInvalidIndex), object_count(scene.objects.size(), 0);
  for (uint32_t t = 0; t < mesh.triangle_count(); ++t) {
    const uint32_t first = uint32_t(out.mesh.triangle_count());
    const uint32_t object = mesh.object[t];
    subdivide_into(out.mesh, mesh.corner(t, 0), mesh.corner(t, 1), mesh.corner(t, 2),
                   patch_subdivision_level(mesh.area(t), max_patch_area_m2, max_level), mesh.material[t], object,
                   mesh.source_face[t]);
    if (object < scene.objects.size()) {
      if (object_first[object] == kInvalidIndex) object_first[object] = first;
      object_count[object] += uint32_t(out.mesh.triangle_count()) - first;
    }
  }
  out.objects = scene.objects;
  for (size_t o = 0; o < out.objects.size(); ++o) {
    out.objects[o].first_triangle = object_first[o] == kInvalidIndex ? uint32_t(out.mesh.triangle_count()) : object_first[o];
    out.objects[o].triangle_count = object_count[o];
  }
  return out;
}

RadiositySolution solve_progressive_radiosity(const Scene& scene, const RayScene& rays,
                                              const ProgressiveOptions& options) {
  RadiositySolution solution;
  solution.stats.method = "progressive";
  Timer mesh_timer;
  const Patches p = build_patches(scene, options);
  const size_t n = p.size();
  const int receiver_samples = std::clamp(options.receiver_samples, 1, kMaxReceiverSamples);
  const int shooter_samples = std::clamp(options.shooter_samples, 1, kMaxShooterSamples);
  // Every shot casts rays to every patch: the cost is O(patches²). Say so before a long wait.
  if (n > 20000)
    log_warning("progressive radiosity on " + std::to_string(n) + " patches casts ~" +
                std::to_string(n * size_t(shooter_samples)) + " rays per shot and needs several shots per patch");

  // Receiver points per element: its centroid, or stratified points fixed for the whole solve
  // (seeded by the element's index). Per patch (where an unsplit patch gathers) the same way; with
  // one element per patch they are the element points.
  const auto place_points = [&](size_t index, const Vec3f& centroid, const std::array<Vec3f, 3>& c, size_t patch,
                                std::span<SurfaceSample> out) {
    if (receiver_samples == 1) {
      out[0] = {centroid, p.normal[patch], p.triangle[patch]};
      return;
    }
    Pcg32 rng(link_seed(index, index, 0x7265636569766572ULL), options.seed);
    sample_triangle(c[0], c[1], c[2], p.normal[patch], p.triangle[patch], rng, out);
  };
  const int K = p.elements_per_patch;
  const size_t ne = p.element_count();
  std::vector<SurfaceSample> receiver_points(ne * receiver_samples);
  tbb::parallel_for(size_t(0), ne, [&](size_t e) {
    place_points(e, p.element_centroid[e], p.element_corners[e], e / K,
                 std::span<SurfaceSample>(&receiver_points[e * receiver_samples], size_t(receiver_samples)));
  });
  std::vector<SurfaceSample> patch_points(n * receiver_samples);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    place_points(i, p.centroid[i], p.corners[i], i,
                 std::span<SurfaceSample>(&patch_points[i * receiver_samples], size_t(receiver_samples)));
  });
  solution.stats.phase_seconds.push_back({"mesh", mesh_timer.seconds()});

  Timer shoot_timer;
  // Per element: radiosity and unshot radiosity, both starting at the patch's emission.
  std::vector<Rgb> radiosity(ne), unshot(ne);
  for (size_t e = 0; e < ne; ++e) radiosity[e] = unshot[e] = p.emitted_radiosity[e / K];
  // Per patch: its elements' unshot luminance power Σ ΔB_e A_e, kept up to date by the receivers
  // (ΔB·A_s while the elements are equal, the same rounding as with one element per patch, so a
  // solve in which no patch splits picks the same shooters as element_level 0).
  std::vector<double> unshot_power(n, 0.0);
  for (size_t i = 0; i < n; ++i) unshot_power[i] = double(luminance(p.emitted_radiosity[i])) * p.area_m2[i];
  double emitted_luminance = 0.0;
  for (size_t i = 0; i < n; ++i) emitted_luminance += unshot_power[i];

  ShotContext ctx{};
  ctx.patches = &p;
  ctx.rays = &rays;
  ctx.receiver_points = &receiver_points;
  ctx.patch_points = &patch_points;
  ctx.element_near_factor = options.element_near_factor;
  ctx.split_power = double(options.element_split_power) * emitted_luminance;
  ctx.receiver_samples = receiver_samples;
  ctx.shooter_samples = shooter_samples;
  ctx.near_factor = options.near_factor;
  ctx.plane_tolerance_m = 1e-6f * rays.bounds().diagonal();
  ctx.seed = options.seed;
  // A closed scene of reflectance 1 never converges; the guard bounds the run and says so.
  const size_t shot_cap = options.max_shots > 0 ? options.max_shots : std::max<size_t>(1000, 200 * n);
  std::atomic<size_t> total_rays{0};
  std::atomic<size_t> element_gathers{0};  // (shot, receiver) pairs gathered at the elements
  size_t shots = 0;
  size_t next_record = 1;
  double unshot_fraction = emitted_luminance > 0.0 ? 1.0 : 0.0;
  while (emitted_luminance > 0.0) {
    // Ctrl-C (scene/cancellation.h): stop between shots with what is shot so far.
    if (cancel_requested()) {
      log_warning("progressive radiosity interrupted after " + std::to_string(shots) + " shots");
      break;
    }
    // The shooter: the patch with most unshot power (its elements' sum). The O(patches) scan is
    // negligible next to the shot's patches × samples rays.
    uint32_t shooter = 0;
    double best = -1.0, unshot_total = 0.0;
    for (size_t i = 0; i < n; ++i) {
      unshot_total += unshot_power[i];
      if (unshot_power[i] > best) best = unshot_power[i], shooter = uint32_t(i);
    }
    unshot_fraction = unshot_total / emitted_luminance;
    if (unshot_fraction < options.threshold || best <= 0.0) break;
    if (shots >= shot_cap) {
      log_warning("progressive radiosity stopped after " + std::to_string(shots) +
                  " shots with unshot power " + std::to_string(unshot_fraction) + " of the emitted");
      break;
    }
    // The shooter's elements: power CDF and each point's area share a_e = Φ_s / (n ΔB_e).
    double cumulative = 0.0;
    ctx.powered_elements = 0;
    ctx.single_powered = 0;
    for (int k = 0; k < K; ++k) {
      const size_t e = size_t(shooter) * K + k;
      const Rgb delta = unshot[e];
      unshot[e] = Rgb::Zero();
      const double lum = double(luminance(delta));
      ctx.shot_unshot[k] = delta;
      cumulative += lum > 0.0 ? lum * p.element_area_m2[e] : 0.0;
      ctx.cumulative_power[k] = cumulative;
      if (lum > 0.0) ++ctx.powered_elements, ctx.single_powered = k;
    }
    for (int k = 0; k < K; ++k) {
      const double lum = double(luminance(ctx.shot_unshot[k]));
      const float share = lum > 0.0 ? float(cumulative / (double(shooter_samples) * lum)) : 0.0f;
      ctx.share_m2[k] = share;
      ctx.carried[k] = lum > 0.0 ? Rgb(ctx.shot_unshot[k] * share) : Rgb::Zero();
    }
    ctx.uniform = ctx.powered_elements == K;
    for (int k = 1; k < K && ctx.uniform; ++k) ctx.uniform = (ctx.shot_unshot[k] == ctx.shot_unshot[0]).all();
    if (ctx.uniform) {
      ctx.share_m2[0] = p.area_m2[shooter] / float(shooter_samples);
      ctx.carried[0] = ctx.shot_unshot[0] * ctx.share_m2[0];
      ctx.single_powered = 0;
    }
    unshot_power[shooter] = 0.0;
    ctx.shot = shots;
    ctx.shooter = shooter;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 32), [&](const tbb::blocked_range<size_t>& range) {
      size_t rays_cast = 0, split_here = 0;
      std::array<Rgb, kMaxElementsPerPatch> gathered;
      // A shot of a big scene casts millions of rays; polled per block of receivers so that a
      // cancel takes effect within one block (the interrupted shot reaches only part of them).
      if (cancel_requested()) return;
      for (size_t r = range.begin(); r != range.end(); ++r) {
        if (r == shooter || (p.reflectance[r] <= 0.0f).all()) continue;
        const Gathered how = receiver_gather(ctx, uint32_t(r), gathered.data(), rays_cast);
        if (how == Gathered::kNone) continue;
        if (how == Gathered::kPatch) {
          std::fill(gathered.begin() + 1, gathered.begin() + K, gathered[0]);
        } else {
          ++split_here;
        }
        double power = how == Gathered::kPatch ? double(luminance(gathered[0])) * p.area_m2[r] : 0.0;
        for (int k = 0; k < K; ++k) {
          radiosity[r * K + k] += gathered[k];
          unshot[r * K + k] += gathered[k];
          if (how == Gathered::kElements) power += double(luminance(gathered[k])) * p.element_area_m2[r * K + k];
        }
        unshot_power[r] += power;
      }
      total_rays.fetch_add(rays_cast, std::memory_order_relaxed);
      element_gathers.fetch_add(split_here, std::memory_order_relaxed);
    });
    ++shots;
    if (shots == next_record) {
      solution.stats.rounds_json.push_back(
          round_json(shots, unshot_fraction, total_rays.load(), element_gathers.load(), shoot_timer.seconds()));
      next_record *= 2;
    }
  }
  solution.stats.rounds_json.push_back(round_json(shots, unshot_fraction, total_rays.load(), element_gathers.load(), shoot_timer.seconds()));

  // Ambient (Cohen et al. 1988 §4): the unshot radiosity, spread uniformly and interreflected with
  // the scene's area-mean reflectance, added for display only (never shot).
  if (options.ambient && ne > 0) {
    Rgb reflectance_area = Rgb::Zero(), unshot_area = Rgb::Zero();
    double total_area = 0.0;
    for (size_t e = 0; e < ne; ++e) {
      reflectance_area += p.reflectance[e / K] * p.element_area_m2[e];
      unshot_area += unshot[e] * p.element_area_m2[e];
      total_area += p.element_area_m2[e];
    }
    Rgb mean_reflectance = reflectance_area / float(total_area);
    Rgb interreflection = 1.0f / (1.0f - mean_reflectance.min(0.999f));
    Rgb ambient = interreflection * unshot_area / float(total_area);
    for (size_t e = 0; e < ne; ++e) radiosity[e] += p.reflectance[e / K] * ambient;
  }
  solution.stats.phase_seconds.push_back({"shoot", shoot_timer.seconds()});

  // Back to the input triangles: area-weighted element means per side (B·A of a triangle is the
  // sum of its elements' B·A, so the power is preserved).
  const size_t nt = scene.mesh.triangle_count();
  solution.radiosity.assign(nt, Rgb::Zero());
  solution.radiosity_back.assign(nt, Rgb::Zero());
  std::vector<double> front_area(nt, 0.0), back_area(nt, 0.0);
  double reflected = 0.0;
  for (size_t e = 0; e < ne; ++e) {
    const size_t i = e / K;
    const uint32_t t = p.triangle[i];
    const float area = p.element_area_m2[e];
    Rgb power = radiosity[e] * area;
    if (p.back_side[i]) {
      solution.radiosity_back[t] += power;
      back_area[t] += area;
    } else {
      solution.radiosity[t] += power;
      front_area[t] += area;
    }
    reflected += double(luminance(radiosity[e] - p.emitted_radiosity[i])) * area;
  }
  for (size_t t = 0; t < nt; ++t) {
    const Material& m = scene.material_of(t);
    solution.radiosity[t] = front_area[t] > 0.0 ? Rgb(solution.radiosity[t] / float(front_area[t]))
                                                : m.emitted_radiosity();
    if (m.two_sided)
      solution.radiosity_back[t] = back_area[t] > 0.0 ? Rgb(solution.radiosity_back[t] / float(back_area[t]))
                                                      : m.emitted_radiosity();
  }
  solution.stats.elements = n;
  solution.stats.links = shots;
  solution.stats.rays = total_rays.load();
  solution.stats.emitted_power = emitted_luminance;
  solution.stats.reflected_power = reflected;
  return solution;
}

}  // namespace facerad
