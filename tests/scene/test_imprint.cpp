// scene/imprint.h: a lamp's outline imprinted onto the ceiling just above it.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "scene/imprint.h"
#include "scene/mesh_topology.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"
#include "test_support.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;

// A 4 × 4 ceiling at z = 1 facing down (two triangles, MGF two-sided), and a 1 × 1 lamp quad
// (one polygon of two triangles) `gap` under it, centred off the ceiling's diagonal so that the
// lamp's projection straddles both ceiling triangles, tilted by `tilt_deg` about x.
std::string imprint_room_mgf(double gap, double tilt_deg, bool ceiling_one_sided) {
  const double s = std::sin(tilt_deg * kPiD / 180.0) * 0.5;
  char lamp[512];
  std::snprintf(lamp, sizeof lamp,
                "m lamp =\n\tc\n\t\tcxy 0.333 0.333\n\trd 0\n\ted 100\n"
                "v l0 =\n\tp 1.2 0.9 %.9g\nv l1 =\n\tp 1.2 1.9 %.9g\nv l2 =\n\tp 2.2 1.9 %.9g\nv l3 =\n\tp 2.2 0.9 %.9g\n"
                "o lamp\nf l0 l1 l2 l3\no\n",
                1.0 - gap + s, 1.0 - gap - s, 1.0 - gap - s, 1.0 - gap + s);
  return std::string("m ceiling =\n\trd 0.6\n") + (ceiling_one_sided ? "\tsides 1\n" : "") +
         "v c0 =\n\tp 0 0 1\nv c1 =\n\tp 0 4 1\nv c2 =\n\tp 4 4 1\nv c3 =\n\tp 4 0 1\n"
         "o ceiling\nf c0 c1 c2 c3\no\n" + lamp;
}

Scene imprint_load(const std::string& text, const char* name) {
  const fs::path path = test::scratch_dir() / name;
  test::write_file(path, text);
  return load_scene(path);
}

double imprint_material_area(const Scene& scene, const std::string& material) {
  double a = 0.0;
  for (size_t t = 0; t < scene.mesh.triangle_count(); ++t)
    if (scene.material_of(t).name == material) a += scene.mesh.area(t);
  return a;
}

// Every new triangle lies inside the input triangle it came from (barycentric coordinates ≥ −1e-5:
// float round-off of corners computed in double), faces the same way, and keeps its material,
// object and source face; areas per material are conserved to 1e-5 (float sums of ~100 pieces).
void expect_pieces_inside_their_originals(const Scene& in, const ImprintResult& r) {
  const TriangleMesh& a = in.mesh;
  const TriangleMesh& b = r.scene.mesh;
  ASSERT_EQ(r.original.size(), b.triangle_count());
  for (size_t t = 0; t < b.triangle_count(); ++t) {
    const uint32_t o = r.original[t];
    ASSERT_LT(o, a.triangle_count());
    EXPECT_EQ(b.material[t], a.material[o]);
    EXPECT_EQ(b.object[t], a.object[o]);
    EXPECT_EQ(b.source_face[t], a.source_face[o]);
    EXPECT_GT(b.area(t), 0.0f) << "triangle " << t;
    EXPECT_GT(b.normal(t).dot(a.normal(o)), 0.9999f) << "triangle " << t;
    const Vec3d p0 = a.corner(o, 0).cast<double>(), e1 = a.corner(o, 1).cast<double>() - p0,
                e2 = a.corner(o, 2).cast<double>() - p0;
    const Vec3d n = e1.cross(e2);
    for (int k = 0; k < 3; ++k) {
      const Vec3d q = b.corner(t, k).cast<double>() - p0;
      const double u = q.cross(e2).dot(n) / n.squaredNorm(), v = e1.cross(q).dot(n) / n.squaredNorm();
      EXPECT_GE(u, -1e-5);
      EXPECT_GE(v, -1e-5);
      EXPECT_LE(u + v, 1.0 + 1e-5);
      EXPECT_LT(std::abs(q.dot(n)) / n.norm(), 1e-5) << "off the original's plane";
    }
  }
  for (const Material& m : in.materials)
    EXPECT_NEAR(imprint_material_area(r.scene, m.name), imprint_material_area(in, m.name),
                1e-5 * imprint_material_area(in, m.name) + 1e-9)
        << m.name;
  for (size_t i = 0; i < in.objects.size(); ++i)
    for (uint32_t t = r.scene.objects[i].first_triangle;
         t < r.scene.objects[i].first_triangle + r.scene.objects[i].triangle_count; ++t)
      EXPECT_EQ(b.object[t], i);
}

// Sum of the lengths of edges used by exactly one triangle of material `name`: the outline of the
// surface, which a T-junction would lengthen (its long edge and short edges both count).
double imprint_boundary_length(const Scene& scene, const std::string& name) {
  const MeshTopology topology = build_topology(scene.mesh);
  double length = 0.0;
  for (size_t e = 0; e < topology.edge_count(); ++e) {
    uint32_t count = 0;
    for (uint32_t j = topology.edge_face_offsets[e]; j < topology.edge_face_offsets[e + 1]; ++j)
      count += scene.material_of(topology.edge_faces[j]).name == name;
    if (count == 1)
      length += (scene.mesh.positions[topology.edge_vertices[2 * e]] - scene.mesh.positions[topology.edge_vertices[2 * e + 1]]).norm();
  }
  return length;
}

TEST(Imprint, LampOutlineSplitsTheCeilingAboveIt) {
  const Scene in = imprint_load(imprint_room_mgf(0.02, 0.0, false), "room.mgf");
  ASSERT_EQ(in.mesh.triangle_count(), 4u);
  const std::optional<ImprintResult> imprinted = imprint_near_parallel_faces(in);
  ASSERT_TRUE(imprinted);
  const ImprintResult& r = *imprinted;
  EXPECT_EQ(r.pairs, 2u);  // the lamp over each of the two ceiling triangles
  EXPECT_GT(r.scene.mesh.triangle_count(), 4u);
  expect_pieces_inside_their_originals(in, r);
  // The outline is present: no ceiling triangle straddles the lamp's edge (x = 1.2, 2.2;
  // y = 0.9, 1.9), and the faces inside it add up to the lamp's area.
  double inside = 0.0;
  for (size_t t = 0; t < r.scene.mesh.triangle_count(); ++t) {
    if (r.scene.material_of(t).name != "ceiling") continue;
    int in_count = 0, out_count = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec3f p = r.scene.mesh.corner(t, k);
      const bool strictly_in = p.x() > 1.2f + 1e-5f && p.x() < 2.2f - 1e-5f && p.y() > 0.9f + 1e-5f && p.y() < 1.9f - 1e-5f;
      const bool strictly_out = p.x() < 1.2f - 1e-5f || p.x() > 2.2f + 1e-5f || p.y() < 0.9f - 1e-5f || p.y() > 1.9f + 1e-5f;
      in_count += strictly_in, out_count += strictly_out;
    }
    EXPECT_FALSE(in_count && out_count) << "ceiling triangle " << t << " straddles the lamp's outline";
    const Vec3f c = r.scene.mesh.centroid(t);
    if (c.x() > 1.2f && c.x() < 2.2f && c.y() > 0.9f && c.y() < 1.9f) inside += r.scene.mesh.area(t);
  }
  EXPECT_NEAR(inside, 1.0, 1e-5);
  // Conforming: the ceiling's one-sided-use edges add up to its perimeter, 16 (a T-junction would
  // add its split edge's length); the lamp is untouched (two triangles).
  EXPECT_NEAR(imprint_boundary_length(r.scene, "ceiling"), 16.0, 1e-4);
  EXPECT_NEAR(imprint_material_area(r.scene, "lamp"), 1.0, 1e-6);
  size_t lamp_triangles = 0;
  for (size_t t = 0; t < r.scene.mesh.triangle_count(); ++t) lamp_triangles += r.scene.material_of(t).name == "lamp";
  EXPECT_EQ(lamp_triangles, 2u);
  // Two-sidedness is the material's: unchanged.
  EXPECT_EQ(r.scene.materials.size(), in.materials.size());
  for (size_t m = 0; m < in.materials.size(); ++m) EXPECT_EQ(r.scene.materials[m].two_sided, in.materials[m].two_sided);
}

TEST(Imprint, LeavesWideGapsTiltedAndBackFacingPartnersAlone) {
  // 0.2 under a 1 × 1 lamp is twice the 0.1 · √area limit; 5° is five times the parallel limit;
  // a one-sided ceiling facing up (its front away from the lamp below) shows the lamp its back.
  const struct {
    double gap, tilt;
    bool one_sided;
    const char* what;
  } cases[] = {{0.2, 0.0, false, "wide gap"}, {0.02, 5.0, false, "tilted"}, {0.02, 0.0, true, "back-facing"}};
  for (const auto& c : cases) {
    std::string text = imprint_room_mgf(c.gap, c.tilt, c.one_sided);
    if (c.one_sided) {  // wind the ceiling counter-clockwise seen from above: its front faces up
      const std::string down = "f c0 c1 c2 c3", up = "f c3 c2 c1 c0";
      text.replace(text.find(down), down.size(), up);
    }
    const Scene in = imprint_load(text, "room.mgf");
    EXPECT_FALSE(imprint_near_parallel_faces(in)) << c.what;
  }
  // Control: the same one-sided ceiling facing down takes the imprint.
  const Scene in = imprint_load(imprint_room_mgf(0.02, 0.0, true), "room.mgf");
  const std::optional<ImprintResult> r = imprint_near_parallel_faces(in);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->pairs, 2u);
}

// The shipped corridor: 57 square lamps 2 cm under a ceiling hexagon (4 triangles). Every lamp's
// footprint becomes ceiling faces of exactly its area, the ceiling stays conforming, and nothing
// else in the scene is touched.
TEST(Imprint, CorridorCeilingTakesAllFiftySevenLampOutlines) {
  const fs::path corridor = test::shared_dir() / "mgf" / "corridor.mgf";
  if (!fs::exists(corridor)) GTEST_SKIP() << corridor << " is absent";
  const Scene in = load_scene(corridor);
  const std::optional<ImprintResult> imprinted = imprint_near_parallel_faces(in);
  ASSERT_TRUE(imprinted);
  const ImprintResult& r = *imprinted;
  expect_pieces_inside_their_originals(in, r);
  EXPECT_GE(r.pairs, 57u);
  std::map<std::string, size_t> before, after;
  for (size_t t = 0; t < in.mesh.triangle_count(); ++t) ++before[in.material_of(t).name];
  for (size_t t = 0; t < r.scene.mesh.triangle_count(); ++t) ++after[r.scene.material_of(t).name];
  for (const auto& [name, count] : before)
    if (name != "plafond") EXPECT_EQ(after[name], count) << name;
  EXPECT_GT(after["plafond"], 57u * 2u);
  EXPECT_NEAR(imprint_boundary_length(r.scene, "plafond"), imprint_boundary_length(in, "plafond"), 1e-3);
  // Area of the ceiling faces lying over a lamp: 57 × 0.4² (each lamp: |x − cx|, |y − cy| < 0.2).
  std::map<uint32_t, Aabb> lamps;  // per lamp face (its source face: one MGF quad, two triangles)
  for (size_t t = 0; t < in.mesh.triangle_count(); ++t)
    if (in.material_of(t).is_emitter())
      for (int k = 0; k < 3; ++k) lamps[in.mesh.source_face[t]].extend(in.mesh.corner(t, k));
  ASSERT_EQ(lamps.size(), 57u);
  std::vector<Vec3f> lamp_centres;
  for (const auto& [face, box] : lamps) lamp_centres.push_back(box.center());
  double over = 0.0;
  for (size_t t = 0; t < r.scene.mesh.triangle_count(); ++t) {
    if (r.scene.material_of(t).name != "plafond") continue;
    const Vec3f c = r.scene.mesh.centroid(t);
    for (const Vec3f& l : lamp_centres)
      if (std::abs(c.x() - l.x()) < 0.2f && std::abs(c.y() - l.y()) < 0.2f) {
        over += r.scene.mesh.area(t);
        break;
      }
  }
  EXPECT_NEAR(over, 57 * 0.16, 1e-3);
}

// No lamp in a closed mesh: nothing is imprinted (nullopt, nothing copied) and the early out
// returns before the topology (printed; bunny00's 75k triangles: 0.001 CPU-s, 0.27 s with the
// topology first). A lamp far from every face has no partner either.
TEST(Imprint, MeshWithoutLampsIsLeftAlone) {
  const fs::path bunny = test::shared_dir() / "meshes" / "bunny00.obj";
  if (!fs::exists(bunny)) GTEST_SKIP() << bunny << " is absent";
  Scene in = load_scene(bunny);
  Timer timer;
  EXPECT_FALSE(imprint_near_parallel_faces(in));
  std::printf("bunny00 (%zu triangles), no emitter: %.3f s\n", in.mesh.triangle_count(), timer.seconds());
  // An emitter far from every parallel face (a lamp 10 diagonals away) finds no partner either.
  in.materials.push_back(Material{"lamp", Rgb::Zero(), Rgb::Constant(1.0f), true});
  const Aabb box = in.mesh.bounds();
  const Vec3f o = box.upper + Vec3f::Constant(10.0f * box.diagonal());
  const uint32_t v = uint32_t(in.mesh.positions.size());
  in.mesh.positions.insert(in.mesh.positions.end(), {o, o + Vec3f(0.1f, 0, 0), o + Vec3f(0, 0.1f, 0)});
  in.mesh.indices.insert(in.mesh.indices.end(), {v, v + 1, v + 2});
  in.mesh.material.push_back(uint32_t(in.materials.size() - 1));
  in.mesh.object.push_back(in.mesh.object.back());
  in.mesh.source_face.push_back(0);
  ++in.objects.back().triangle_count;
  EXPECT_FALSE(imprint_near_parallel_faces(in));
}

}  // namespace
}  // namespace facerad
