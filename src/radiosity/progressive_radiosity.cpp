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

  size_t size() const { return area_m2.size(); }
};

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
struct ShotContext {
  const Patches* patches;
  const RayScene* rays;
  const std::vector<SurfaceSample>* receiver_points;  // receiver_samples per patch
  int receiver_samples;
  int shooter_samples;
  float near_factor;
  float plane_tolerance_m;
  uint64_t seed;
  uint64_t shot;
  uint32_t shooter;
};

// Mean over the receiver's points of the point-to-shooter form factor F(x → s), with visibility.
double receiver_form_factor(const ShotContext& ctx, uint32_t r, size_t& rays_cast) {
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
  if (ahead_of_shooter <= ctx.plane_tolerance_m || ahead_of_receiver <= ctx.plane_tolerance_m) return 0.0;

  Pcg32 rng(link_seed(s, r, ctx.shot), ctx.seed);
  std::array<SurfaceSample, kMaxShooterSamples> samples;
  std::span<SurfaceSample> shooter_points(samples.data(), size_t(ctx.shooter_samples));
  const float sample_area = p.area_m2[s] / float(ctx.shooter_samples);
  const float near_distance = ctx.near_factor * p.radius_m[s];

  double sum = 0.0;
  for (int j = 0; j < ctx.receiver_samples; ++j) {
    const SurfaceSample& x = (*ctx.receiver_points)[size_t(r) * ctx.receiver_samples + j];
    if (!(ns.dot(x.position - cs) > 0.0f)) continue;  // x behind the shooter: it emits nothing there
    sample_triangle(p.corners[s][0], p.corners[s][1], p.corners[s][2], ns, p.triangle[s], rng, shooter_points);
    double wallace = 0.0, weight = 0.0;
    for (const SurfaceSample& y : shooter_points) {
      Vec3f d = y.position - x.position;
      float r2 = d.squaredNorm();
      float cos_r_times_r = nr.dot(d);
      float cos_s_times_r = -ns.dot(d);
      if (!(cos_r_times_r > 0.0f && cos_s_times_r > 0.0f)) continue;
      float w = sample_area * (cos_r_times_r * cos_s_times_r / r2) / (kPi * r2 + sample_area);
      weight += w;
      ++rays_cast;
      if (segment_unoccluded(*ctx.rays, x, y)) wallace += w;
    }
    if (near_distance > 0.0f && (x.position - cs).norm() < near_distance) {
      // Near the shooter: exact unoccluded factor × the ΔF-weighted visible fraction.
      std::array<Vec3d, 4> polygon;
      const Vec3d xd = x.position.cast<double>(), nd = nr.cast<double>();
      int count = clip_to_horizon(p.corners[s], xd, nd, polygon.data());
      if (count < 3) continue;
      double exact = std::max(0.0, point_polygon_form_factor(xd, nd, polygon.data(), count));
      double visible;
      if (weight > 0.0) {
        visible = wallace / weight;
      } else {
        // Every sample fell below x's horizon: one ray to the clipped polygon's vertex mean.
        Vec3d mean = Vec3d::Zero();
        for (int k = 0; k < count; ++k) mean += polygon[k];
        SurfaceSample y{(mean / count).cast<float>(), ns, p.triangle[s]};
        ++rays_cast;
        visible = segment_unoccluded(*ctx.rays, x, y) ? 1.0 : 0.0;
      }
      sum += exact * visible;
    } else {
      sum += wallace;
    }
  }
  return sum / ctx.receiver_samples;
}

std::string round_json(size_t shots, double unshot_fraction, size_t rays, double seconds) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "{\"shots\":%zu,\"unshot_fraction\":%.6g,\"rays\":%zu,\"seconds\":%.6g}",
                shots, unshot_fraction, rays, seconds);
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

  // Receiver points: the centroid, or stratified points fixed per patch for the whole solve.
  std::vector<SurfaceSample> receiver_points(n * receiver_samples);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    std::span<SurfaceSample> out(&receiver_points[i * receiver_samples], size_t(receiver_samples));
    if (receiver_samples == 1) {
      out[0] = {p.centroid[i], p.normal[i], p.triangle[i]};
    } else {
      Pcg32 rng(link_seed(i, i, 0x7265636569766572ULL), options.seed);
      sample_triangle(p.corners[i][0], p.corners[i][1], p.corners[i][2], p.normal[i], p.triangle[i], rng, out);
    }
  });
  solution.stats.phase_seconds.push_back({"mesh", mesh_timer.seconds()});

  Timer shoot_timer;
  std::vector<Rgb> radiosity(p.emitted_radiosity);
  std::vector<Rgb> unshot(p.emitted_radiosity);
  double emitted_luminance = 0.0;
  for (size_t i = 0; i < n; ++i) emitted_luminance += double(luminance(p.emitted_radiosity[i])) * p.area_m2[i];

  ShotContext ctx{&p, &rays, &receiver_points, receiver_samples, shooter_samples, options.near_factor,
                  1e-6f * rays.bounds().diagonal(), options.seed, 0, 0};
  // A closed scene of reflectance 1 never converges; the guard bounds the run and says so.
  const size_t shot_cap = options.max_shots > 0 ? options.max_shots : std::max<size_t>(1000, 200 * n);
  std::atomic<size_t> total_rays{0};
  size_t shots = 0;
  size_t next_record = 1;
  double unshot_fraction = emitted_luminance > 0.0 ? 1.0 : 0.0;
  while (emitted_luminance > 0.0) {
    // Ctrl-C (scene/cancellation.h): stop between shots with what is shot so far.
    if (cancel_requested()) {
      log_warning("progressive radiosity interrupted after " + std::to_string(shots) + " shots");
      break;
    }
    // The shooter: most unshot power. The O(n) scan is negligible next to the shot's n rays.
    uint32_t shooter = 0;
    double best = -1.0, unshot_total = 0.0;
    for (size_t i = 0; i < n; ++i) {
      double power = double(luminance(unshot[i])) * p.area_m2[i];
      unshot_total += power;
      if (power > best) best = power, shooter = uint32_t(i);
    }
    unshot_fraction = unshot_total / emitted_luminance;
    if (unshot_fraction < options.threshold || best <= 0.0) break;
    if (shots >= shot_cap) {
      log_warning("progressive radiosity stopped after " + std::to_string(shots) +
                  " shots with unshot power " + std::to_string(unshot_fraction) + " of the emitted");
      break;
    }
    const Rgb shot_radiosity = unshot[shooter];
    unshot[shooter] = Rgb::Zero();
    ctx.shot = shots;
    ctx.shooter = shooter;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 32), [&](const tbb::blocked_range<size_t>& range) {
      size_t rays_cast = 0;
      // A shot of a big scene casts millions of rays; polled per block of receivers so that a
      // cancel takes effect within one block (the interrupted shot reaches only part of them).
      if (cancel_requested()) return;
      for (size_t r = range.begin(); r != range.end(); ++r) {
        if (r == shooter || (p.reflectance[r] <= 0.0f).all()) continue;
        double f = receiver_form_factor(ctx, uint32_t(r), rays_cast);
        if (f <= 0.0) continue;
        Rgb gathered = p.reflectance[r] * shot_radiosity * float(f);
        radiosity[r] += gathered;
        unshot[r] += gathered;
      }
      total_rays.fetch_add(rays_cast, std::memory_order_relaxed);
    });
    ++shots;
    if (shots == next_record) {
      solution.stats.rounds_json.push_back(
          round_json(shots, unshot_fraction, total_rays.load(), shoot_timer.seconds()));
      next_record *= 2;
    }
  }
  solution.stats.rounds_json.push_back(round_json(shots, unshot_fraction, total_rays.load(), shoot_timer.seconds()));

  // Ambient (Cohen et al. 1988 §4): the unshot radiosity, spread uniformly and interreflected with
  // the scene's area-mean reflectance, added for display only (never shot).
  if (options.ambient && n > 0) {
    Rgb reflectance_area = Rgb::Zero(), unshot_area = Rgb::Zero();
    double total_area = 0.0;
    for (size_t i = 0; i < n; ++i) {
      reflectance_area += p.reflectance[i] * p.area_m2[i];
      unshot_area += unshot[i] * p.area_m2[i];
      total_area += p.area_m2[i];
    }
    Rgb mean_reflectance = reflectance_area / float(total_area);
    Rgb interreflection = 1.0f / (1.0f - mean_reflectance.min(0.999f));
    Rgb ambient = interreflection * unshot_area / float(total_area);
    for (size_t i = 0; i < n; ++i) radiosity[i] += p.reflectance[i] * ambient;
  }
  solution.stats.phase_seconds.push_back({"shoot", shoot_timer.seconds()});

  // Back to the input triangles: area-weighted patch means per side.
  const size_t nt = scene.mesh.triangle_count();
  solution.radiosity.assign(nt, Rgb::Zero());
  solution.radiosity_back.assign(nt, Rgb::Zero());
  std::vector<double> front_area(nt, 0.0), back_area(nt, 0.0);
  double reflected = 0.0;
  for (size_t i = 0; i < n; ++i) {
    uint32_t t = p.triangle[i];
    Rgb power = radiosity[i] * p.area_m2[i];
    if (p.back_side[i]) {
      solution.radiosity_back[t] += power;
      back_area[t] += p.area_m2[i];
    } else {
      solution.radiosity[t] += power;
      front_area[t] += p.area_m2[i];
    }
    reflected += double(luminance(radiosity[i] - p.emitted_radiosity[i])) * p.area_m2[i];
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
