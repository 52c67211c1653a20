#include "radiosity_test_scenes.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "render/path_tracer.h"
#include "render/sampling.h"
#include "scene/mesh_topology.h"
#include "scene/scene_loader.h"
#include "test_support.h"

namespace facerad::test {

uint32_t add_material(Scene& scene, const std::string& name, const Rgb& reflectance, const Rgb& emission_radiance,
                      bool two_sided) {
  Material m;
  m.name = name;
  m.reflectance = reflectance;
  m.emission_radiance = emission_radiance;
  m.two_sided = two_sided;
  scene.materials.push_back(m);
  return uint32_t(scene.materials.size() - 1);
}

uint32_t add_quad(Scene& scene, const std::string& name, const Vec3f& p0, const Vec3f& p1, const Vec3f& p2,
                  const Vec3f& p3, uint32_t material, int subdivisions) {
  TriangleMesh& mesh = scene.mesh;
  const int n = std::max(1, subdivisions);
  const uint32_t object = uint32_t(scene.objects.size());
  const uint32_t base = uint32_t(mesh.positions.size());
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      float s = float(i) / float(n), t = float(j) / float(n);
      mesh.positions.push_back((1 - s) * (1 - t) * p0 + s * (1 - t) * p1 + s * t * p2 + (1 - s) * t * p3);
    }
  }
  SceneObject info;
  info.name = name;
  info.source = "generated";
  info.first_triangle = uint32_t(mesh.triangle_count());
  auto vertex = [&](int i, int j) { return base + uint32_t(j * (n + 1) + i); };
  uint32_t face = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const uint32_t quad[2][3] = {{vertex(i, j), vertex(i + 1, j), vertex(i + 1, j + 1)},
                                   {vertex(i, j), vertex(i + 1, j + 1), vertex(i, j + 1)}};
      for (const auto& tri : quad) {
        mesh.indices.insert(mesh.indices.end(), {tri[0], tri[1], tri[2]});
        mesh.material.push_back(material);
        mesh.object.push_back(object);
        mesh.source_face.push_back(face++);
      }
    }
  }
  info.triangle_count = uint32_t(mesh.triangle_count()) - info.first_triangle;
  scene.objects.push_back(info);
  return object;
}

void set_object_material(Scene& scene, uint32_t object, uint32_t material) {
  const SceneObject& o = scene.objects[object];
  for (uint32_t t = o.first_triangle; t < o.first_triangle + o.triangle_count; ++t) scene.mesh.material[t] = material;
}

Scene furnace_cube(float reflectance, float emission_radiance, int subdivisions) {
  Scene scene;
  scene.path = "generated:furnace-cube";
  uint32_t wall = add_material(scene, "wall", Rgb::Constant(reflectance), Rgb::Constant(emission_radiance));
  // Each wall: corner o and edge vectors u, v with u × v pointing into the cube.
  struct Face {
    const char* name;
    Vec3f o, u, v;
  };
  const Face faces[6] = {
      {"x-", {0, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {"x+", {1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
      {"y-", {0, 0, 0}, {0, 0, 1}, {1, 0, 0}}, {"y+", {0, 1, 0}, {1, 0, 0}, {0, 0, 1}},
      {"z-", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {"z+", {0, 0, 1}, {0, 1, 0}, {1, 0, 0}},
  };
  for (const Face& f : faces) add_quad(scene, f.name, f.o, f.o + f.u, f.o + f.u + f.v, f.o + f.v, wall, subdivisions);
  return scene;
}

namespace {
void add_square_materials(Scene& scene) {
  add_material(scene, "source", Rgb::Zero(), Rgb::Constant(1.0f / kPi));
  add_material(scene, "receiver", Rgb::Constant(kReceiverReflectance), Rgb::Zero());
}
}  // namespace

Scene parallel_unit_squares(float distance, int subdivisions) {
  Scene scene;
  scene.path = "generated:parallel-squares";
  add_square_materials(scene);
  add_quad(scene, "lower", {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, subdivisions);
  add_quad(scene, "upper", {0, 0, distance}, {0, 1, distance}, {1, 1, distance}, {1, 0, distance}, 1, subdivisions);
  return scene;
}

Scene perpendicular_unit_squares(int subdivisions) {
  Scene scene;
  scene.path = "generated:perpendicular-squares";
  add_square_materials(scene);
  add_quad(scene, "floor", {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0, subdivisions);
  add_quad(scene, "wall", {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, 1, subdivisions);
  return scene;
}

Scene open_room(int subdivisions) {
  Scene scene;
  scene.path = "generated:open-room";
  uint32_t floor = add_material(scene, "floor", Rgb(0.6f, 0.5f, 0.4f), Rgb::Zero());
  uint32_t wall = add_material(scene, "wall", Rgb(0.8f, 0.7f, 0.6f), Rgb::Zero());
  uint32_t light = add_material(scene, "light", Rgb::Constant(0.3f), Rgb::Constant(1.0f));
  add_quad(scene, "floor", {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, floor, subdivisions);
  add_quad(scene, "wall", {-1, -1, 0}, {-1, 1, 0}, {-1, 1, 1}, {-1, -1, 1}, wall, subdivisions);
  add_quad(scene, "light", {-0.25f, -0.25f, 1}, {-0.25f, 0.25f, 1}, {0.25f, 0.25f, 1}, {0.25f, -0.25f, 1}, light,
           std::max(1, subdivisions / 4));
  return scene;
}

uint32_t add_surface_mesh(Scene& scene, const std::string& name, const SurfaceMesh& surface, uint32_t material) {
  TriangleMesh& mesh = scene.mesh;
  const uint32_t object = uint32_t(scene.objects.size());
  const uint32_t base = uint32_t(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), surface.positions.begin(), surface.positions.end());
  SceneObject info;
  info.name = name;
  info.source = "generated";
  info.first_triangle = uint32_t(mesh.triangle_count());
  for (size_t t = 0; t < surface.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) mesh.indices.push_back(base + surface.indices[3 * t + k]);
    mesh.material.push_back(material);
    mesh.object.push_back(object);
    mesh.source_face.push_back(uint32_t(t));
  }
  info.triangle_count = uint32_t(surface.triangle_count());
  scene.objects.push_back(info);
  return object;
}

namespace {

// The furnace cube scaled to a 4 m room of one material ("room"), with `tube` (about 1 m across)
// centred in it as object "statue" of the same reflectance and emission, well clear of the walls.
Scene furnace_room_with_tube(const char* path, float reflectance, float emission_radiance, int wall_subdivisions,
                             const TubeKnotShape& tube, size_t tube_triangles) {
  Scene scene = furnace_cube(reflectance, emission_radiance, wall_subdivisions);
  scene.path = path;
  for (uint32_t t = 0; t < scene.mesh.triangle_count(); ++t) scene.mesh.material[t] = 0;
  scene.materials[0].name = "room";
  for (Vec3f& p : scene.mesh.positions) p *= 4.0f;
  const uint32_t statue = add_material(scene, "statue", Rgb::Constant(reflectance), Rgb::Constant(emission_radiance));
  const std::array<int, 2> segments = tube_segments_for(tube, tube_triangles);
  SurfaceMesh mesh = make_tube_knot(tube, segments[0], segments[1]);
  scale_and_translate(mesh, Vec3f::Ones(), Vec3f(2.0f, 2.0f, 2.0f));
  add_surface_mesh(scene, "statue", mesh, statue);
  return scene;
}

}  // namespace

Scene furnace_room_with_knot(float reflectance, float emission_radiance, int wall_subdivisions, size_t knot_triangles) {
  // The museum's trefoil scaled by 1.5: its strands come no closer than 0.32 m and bend with a
  // radius of at least 0.28 m (museum_scene.cpp), so the 0.105 m tube cannot touch itself.
  TubeKnotShape knot;
  knot.major_radius_m = 0.39f;
  knot.knot_radius_m = 0.195f;
  knot.tube_radius_m = 0.105f;
  return furnace_room_with_tube("generated:furnace-room-with-knot", reflectance, emission_radiance, wall_subdivisions,
                                knot, knot_triangles);
}

Scene furnace_room_with_ring(float reflectance, float emission_radiance, int wall_subdivisions, size_t ring_triangles) {
  TubeKnotShape ring;  // the museum's ring (museum_scene.cpp): (p, q) = (1, 0) is a torus
  ring.p = 1;
  ring.q = 0;
  ring.major_radius_m = 0.32f;
  ring.knot_radius_m = 0.0f;
  ring.tube_radius_m = 0.12f;
  ring.ripple_amplitude = 0.15f;  // nine ripples round the tube, two along it: concave valleys
  ring.ripple_t = 9;
  ring.ripple_v = 2;
  return furnace_room_with_tube("generated:furnace-room-with-ring", reflectance, emission_radiance, wall_subdivisions,
                                ring, ring_triangles);
}

Scene cornell_box() { return load_scene(source_dir() / "scenes" / "cornell-box" / "cornell-box.json"); }

std::vector<Rgb> object_mean_radiance(const Scene& scene, const RadiositySolution& solution) {
  std::vector<Rgb> mean(scene.objects.size(), Rgb::Zero());
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const SceneObject& object = scene.objects[o];
    Eigen::Array3d power = Eigen::Array3d::Zero();
    double area = 0.0;
    for (uint32_t t = object.first_triangle; t < object.first_triangle + object.triangle_count; ++t) {
      double a = scene.mesh.area(t);
      power += solution.radiosity[t].cast<double>() * a;
      area += a;
    }
    if (area > 0.0) mean[o] = (power / (area * kPiD)).cast<float>();
  }
  return mean;
}

std::vector<Rgb> fcr_object_means(const Scene& scene, double error, RadiosityStats* stats) {
  const ClusterTree tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh));
  RayScene rays(scene.mesh);
  FcrOptions options;
  options.error = error;
  const RadiositySolution solution = solve_face_cluster_radiosity(scene, tree, rays, options);
  if (stats) *stats = solution.stats;
  return object_mean_radiance(scene, solution);
}

PathTracedMeans object_mean_radiance_path_traced(const Scene& scene, const RayScene& rays, size_t points_per_object,
                                                 uint64_t seed) {
  PathTraceOptions options;
  options.progress = false;
  options.seed = seed;
  const PathTracer tracer(scene, rays, options);
  const TriangleMesh& mesh = scene.mesh;
  // The probe starts this far above the surface: well clear of RayScene's own offsets, far below
  // any feature size of the test scenes.
  const float lift = 16.0f * rays.epsilon();
  constexpr size_t kChunk = 256;

  PathTracedMeans result;
  result.points_per_object = points_per_object;
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const SceneObject& object = scene.objects[o];
    std::vector<double> cdf(object.triangle_count);
    double total = 0.0;
    for (uint32_t k = 0; k < object.triangle_count; ++k) cdf[k] = total += mesh.area(object.first_triangle + k);
    const size_t chunks = (points_per_object + kChunk - 1) / kChunk;
    std::vector<Eigen::Array3d> sum(chunks, Eigen::Array3d::Zero()), sum_sq(chunks, Eigen::Array3d::Zero());
    tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
      RayCounts counts;
      for (size_t i = c * kChunk; i < std::min(points_per_object, (c + 1) * kChunk); ++i) {
        Rng rng((uint64_t(o) << 40) | i, seed);
        Rgb L = Rgb::Zero();
        // Redraw the (rare) point whose probe would first hit another surface (a point within
        // `lift` of a touching face).
        for (int attempt = 0; attempt < 16; ++attempt) {
          double target = rng.uniform() * total;
          size_t k = std::min<size_t>(std::upper_bound(cdf.begin(), cdf.end(), target) - cdf.begin(), cdf.size() - 1);
          uint32_t t = object.first_triangle + uint32_t(k);
          float b1, b2;
          sample_uniform_triangle(rng.uniform(), rng.uniform(), b1, b2);
          Vec3f x = (1 - b1 - b2) * mesh.corner(t, 0) + b1 * mesh.corner(t, 1) + b2 * mesh.corner(t, 2);
          Vec3f n = mesh.normal(t);
          Vec3f origin = x + lift * n;
          RayHit hit;
          if (!rays.intersect(origin, -n, 0.0f, 2.0f * lift, hit) || mesh.object[hit.triangle] != o ||
              !hit.front_facing)
            continue;
          L = tracer.radiance(origin, -n, rng, counts);
          break;
        }
        Eigen::Array3d l = L.cast<double>();
        sum[c] += l;
        sum_sq[c] += l * l;
      }
    });
    Eigen::Array3d s = Eigen::Array3d::Zero(), s2 = Eigen::Array3d::Zero();
    for (size_t c = 0; c < chunks; ++c) s += sum[c], s2 += sum_sq[c];
    const double N = double(points_per_object);
    Eigen::Array3d mean = s / N;
    Eigen::Array3d variance = ((s2 / N - mean * mean) * (N / std::max(1.0, N - 1.0))).max(0.0);
    result.mean.push_back(mean.cast<float>());
    result.standard_error.push_back((variance / N).sqrt().cast<float>());
  }
  return result;
}

PathTracedMeans cornell_reference(const Scene& scene, const RayScene& rays) {
  return object_mean_radiance_path_traced(scene, rays, 200000, 7);
}

double mean_relative_error(const PathTracedMeans& reference, const std::vector<Rgb>& got) {
  double sum = 0;
  int count = 0;
  for (size_t o = 0; o < got.size(); ++o)
    for (int c = 0; c < 3; ++c, ++count) sum += std::abs(got[o][c] / reference.mean[o][c] - 1.0);
  return count > 0 ? sum / count : 0.0;
}

void expect_surface_means_near(const Scene& scene, const PathTracedMeans& reference, const std::vector<Rgb>& got,
                               double tolerance, const char* method) {
  ASSERT_EQ(got.size(), scene.objects.size());
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    for (int c = 0; c < 3; ++c) {
      const double ref = reference.mean[o][c], se = reference.standard_error[o][c], value = got[o][c];
      std::printf("%-12s ch%d  path traced %9.4f ± %.4f  %s %9.4f  (%+.2f%%)\n", scene.objects[o].name.c_str(), c, ref,
                  se, method, value, 100.0 * (value / ref - 1.0));
      ASSERT_GT(ref, 0.0);
      EXPECT_LT(se, 0.005 * ref) << scene.objects[o].name << " channel " << c << ": reference too noisy";
      EXPECT_NEAR(value, ref, tolerance * ref) << scene.objects[o].name << " channel " << c;
    }
  }
}

}  // namespace facerad::test

namespace facerad::test {

void add_closed_room(Scene& scene, uint32_t material, int n) {
  const float x = kClosedRoomX, y = kClosedRoomY, z = kClosedRoomZ;
  add_quad(scene, "floor", {0, 0, 0}, {x, 0, 0}, {x, y, 0}, {0, y, 0}, material, n);
  add_quad(scene, "ceiling", {0, 0, z}, {0, y, z}, {x, y, z}, {x, 0, z}, material, n);
  add_quad(scene, "x-", {0, 0, 0}, {0, y, 0}, {0, y, z}, {0, 0, z}, material, n);
  add_quad(scene, "x+", {x, 0, 0}, {x, 0, z}, {x, y, z}, {x, y, 0}, material, n);
  add_quad(scene, "y-", {0, 0, 0}, {0, 0, z}, {x, 0, z}, {x, 0, 0}, material, n);
  add_quad(scene, "y+", {0, y, 0}, {x, y, 0}, {x, y, z}, {0, y, z}, material, n);
}

Scene near_contact_lamp_room(float gap_m, int room_subdivisions) {
  Scene scene;
  scene.path = "generated:near-contact-lamp-room";
  const uint32_t wall = add_material(scene, "wall", Rgb::Constant(0.5f), Rgb::Zero());
  const uint32_t lamp = add_material(scene, "lamp", Rgb::Zero(), Rgb::Constant(1.0f));
  add_closed_room(scene, wall, room_subdivisions);
  const float h = kClosedRoomZ - gap_m;
  // Counter-clockwise seen from above: the lamp faces +z, toward the ceiling.
  add_quad(scene, "lamp", {1.8f, 1.8f, h}, {2.2f, 1.8f, h}, {2.2f, 2.2f, h}, {1.8f, 2.2f, h}, lamp, 1);
  return scene;
}

namespace {

// Point-to-parallel-rectangle form factor, the point at height h above one corner of an a × b
// rectangle (Howell's catalogue B-3): F = (1/2π)[A/√(1+A²) atan(B/√(1+A²)) + B/√(1+B²) atan(A/√(1+B²))],
// A = a/h, B = b/h.
double corner_form_factor(double a, double b, double h) {
  const double A = a / h, B = b / h, sa = std::sqrt(1 + A * A), sb = std::sqrt(1 + B * B);
  return (A / sa * std::atan(B / sa) + B / sb * std::atan(A / sb)) / (2 * kPiD);
}

}  // namespace

double square_form_factor(double px, double py, double lo, double hi, double h) {
  auto corner = [&](double u, double v) {
    return (u >= 0 ? 1 : -1) * (v >= 0 ? 1 : -1) * corner_form_factor(std::abs(u), std::abs(v), h);
  };
  return corner(hi - px, hi - py) - corner(lo - px, hi - py) - corner(hi - px, lo - py) + corner(lo - px, lo - py);
}

NearContactLambertBounds near_contact_lambert_bounds(double gap_m) {
  // ∫F and ∫F² over the ceiling: 2.5 mm cells over [1.5, 2.5]² (at a 2 cm gap F falls from 1 to 0
  // over ~4 cm at the lamp's edge), 2 cm cells elsewhere (F < 1e-4 there, F² negligible).
  double sum_f = 0, sum_f2 = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const double lo = pass == 0 ? 1.5 : 0.0, hi = pass == 0 ? 2.5 : 4.0;
    const int n = pass == 0 ? 400 : 200;
    const double cell = (hi - lo) / n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double px = lo + (i + 0.5) * cell, py = lo + (j + 0.5) * cell;
        if (pass == 1 && px > 1.5 && px < 2.5 && py > 1.5 && py < 2.5) continue;
        const double f = square_form_factor(px, py, 1.8, 2.2, gap_m);
        sum_f += f * cell * cell;
        sum_f2 += f * f * cell * cell;
      }
  }
  const double rho = 0.5, lamp_area = 0.16, emitted = kPiD * lamp_area;
  const double escaping = rho * kPiD * (sum_f - sum_f2);
  return {rho * kPiD * sum_f / emitted, (rho * kPiD * sum_f + escaping) / emitted, escaping / emitted,
          sum_f / lamp_area, sum_f2 / sum_f};
}

RoomVsPathTracer near_contact_room_vs_path_tracer(const Scene& scene, const RayScene& rays, const std::vector<Rgb>& got,
                                                  size_t points_per_object, const char* method) {
  const PathTracedMeans reference = object_mean_radiance_path_traced(scene, rays, points_per_object, 3);
  RoomVsPathTracer r{};
  r.floor = got[0][0], r.floor_pt = reference.mean[0][0], r.floor_se = reference.standard_error[0][0];
  double walls_var = 0;
  for (int o = 2; o < 6; ++o) {
    r.walls_pt += 0.25 * reference.mean[o][0];
    walls_var += 0.0625 * reference.standard_error[o][0] * reference.standard_error[o][0];
    r.walls += 0.25 * got[o][0];  // the four walls have equal areas
  }
  r.walls_se = std::sqrt(walls_var);
  std::printf("floor: %s %.4g, path traced %.4g ± %.2g (%+.1f%%)\n", method, r.floor, r.floor_pt, r.floor_se,
              100 * (r.floor / r.floor_pt - 1));
  std::printf("walls: %s %.4g, path traced %.4g ± %.2g (%+.1f%%)\n", method, r.walls, r.walls_pt, r.walls_se,
              100 * (r.walls / r.walls_pt - 1));
  return r;
}

}  // namespace facerad::test
