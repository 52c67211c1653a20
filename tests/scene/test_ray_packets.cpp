// RayScene's packet queries (intersect_packet, occluded_packet: Embree's 16-wide kernels) give
// the single-ray answers: same closest triangle and distance, same occlusion, the per-ray ignored
// faces honoured inside a packet, and partial packets (a count that is not a multiple of 16).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "scene/procedural_mesh.h"
#include "scene/ray_scene.h"

namespace facerad {
namespace {

// A geodesic sphere (radius 1, 3920 faces) beside a box: closed, convex sphere so a ray from
// outside enters it exactly once.
TriangleMesh packet_scene() {
  SurfaceMesh sphere = make_sphere(SphereShape{1.0f, Vec3f::Ones(), {}}, 14);
  SurfaceMesh box = make_box(Vec3f(1.5f, -0.5f, -0.5f), Vec3f(2.5f, 0.5f, 0.5f));
  TriangleMesh mesh;
  mesh.positions = sphere.positions;
  mesh.indices = sphere.indices;
  const uint32_t base = uint32_t(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), box.positions.begin(), box.positions.end());
  for (uint32_t i : box.indices) mesh.indices.push_back(base + i);
  const size_t nt = mesh.indices.size() / 3;
  mesh.material.assign(nt, 0);
  mesh.object.assign(nt, 0);
  mesh.source_face.resize(nt);
  for (size_t t = 0; t < nt; ++t) mesh.source_face[t] = uint32_t(t);
  return mesh;
}

TEST(RayPackets, IntersectPacketAgreesWithSingleRays) {
  const TriangleMesh mesh = packet_scene();
  RayScene rays(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  // A coherent camera bundle (a 31 × 33 grid toward the sphere and box) and incoherent rays from
  // random points inside the scene's box, 1023 + 517 rays: neither a multiple of 16.
  const Vec3f eye(0.5f, 0.3f, 4.0f);
  std::vector<Vec3f> camera;
  for (int y = 0; y < 33; ++y)
    for (int x = 0; x < 31; ++x)
      camera.push_back(Vec3f(-0.45f + 0.035f * float(x), -0.4f + 0.02f * float(y), -1.0f).normalized());
  std::vector<RayHit> hits(camera.size());
  rays.intersect_packet(eye, camera, 0.0f, 1e30f, hits);
  size_t found = 0;
  for (size_t i = 0; i < camera.size(); ++i) {
    RayHit single;
    const bool hit = rays.intersect(eye, camera[i], 0.0f, 1e30f, single);
    ASSERT_EQ(hits[i].triangle != kInvalidIndex, hit) << "ray " << i;
    if (!hit) continue;
    ++found;
    // Same kernel arithmetic: the same face, t to float round-off of the packet's SIMD lanes.
    EXPECT_EQ(hits[i].triangle, single.triangle) << "ray " << i;
    EXPECT_NEAR(hits[i].t, single.t, 1e-5f * single.t) << "ray " << i;
    EXPECT_EQ(hits[i].front_facing, single.front_facing);
  }
  EXPECT_GT(found, camera.size() / 3);  // the bundle really hits things (and misses some)
  EXPECT_LT(found, camera.size());

  for (int trial = 0; trial < 517; ++trial) {
    const Vec3f origin(u(rng) * 3.0f, u(rng) * 3.0f, u(rng) * 3.0f);
    const Vec3f direction = Vec3f(u(rng), u(rng), u(rng)).normalized();
    RayHit packet[1], single;
    rays.intersect_packet(origin, std::span<const Vec3f>(&direction, 1), 0.0f, 1e30f, packet);
    const bool hit = rays.intersect(origin, direction, 0.0f, 1e30f, single);
    ASSERT_EQ(packet[0].triangle != kInvalidIndex, hit);
    if (hit) EXPECT_EQ(packet[0].triangle, single.triangle);
  }
}

TEST(RayPackets, OccludedPacketAgreesWithSingleRaysAndHonoursIgnoredFaces) {
  const TriangleMesh mesh = packet_scene();
  RayScene rays(mesh);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<RayScene::OcclusionRay> queries;
  // (a) Random segments through the scene, nothing ignored.
  for (int i = 0; i < 300; ++i) {
    RayScene::OcclusionRay r;
    r.origin = Vec3f(u(rng) * 3.0f, u(rng) * 3.0f, u(rng) * 3.0f);
    r.direction = Vec3f(u(rng) * 5.0f, u(rng) * 5.0f, u(rng) * 5.0f);
    r.t_far = 1.0f;
    queries.push_back(r);
  }
  // (b) From 0.3 outside the sphere (short of the box at x = 1.5) to just past the centroid of a
  // sphere face that faces the origin: the segment enters the (convex) sphere through that face
  // only, so it is blocked unless that face is ignored. Every other query of this group ignores it.
  const size_t sphere_faces = 20 * 14 * 14;
  size_t ignored_group = 0;
  for (uint32_t t = 0; t < sphere_faces; t += 7) {
    const Vec3f c = mesh.centroid(t), n = mesh.normal(t);
    RayScene::OcclusionRay r;
    r.origin = c + 0.3f * n;
    r.direction = c - r.origin;
    r.t_far = 1.001f;  // 0.3 mm inside: far short of the sphere's other side
    if ((t / 7) % 2 == 0) r.ignore_a = t, ++ignored_group;
    queries.push_back(r);
  }
  std::vector<uint8_t> occluded(queries.size(), 2);
  rays.occluded_packet(queries, occluded);
  size_t blocked_a = 0, ignored_free = 0;
  for (size_t i = 0; i < queries.size(); ++i) {
    const RayScene::OcclusionRay& r = queries[i];
    const bool single = rays.occluded(r.origin, r.direction, r.t_near, r.t_far, r.ignore_a, r.ignore_b);
    ASSERT_EQ(occluded[i], single ? 1 : 0) << "query " << i;
    if (i < 300) blocked_a += single;
    else if (r.ignore_a != kInvalidIndex) ignored_free += !single;
    else EXPECT_TRUE(single) << "an un-ignored face in front must block, query " << i;
  }
  // The random group mixes blocked and free segments; the per-ray ignored faces were honoured
  // inside the packets (each such segment crosses only its ignored face).
  EXPECT_GT(blocked_a, 10u);
  EXPECT_LT(blocked_a, 290u);
  EXPECT_EQ(ignored_free, ignored_group);
}

}  // namespace
}  // namespace facerad
