// scene/coincident_faces.h: which triangles are copies of an earlier one, and the merged scene.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <random>

#include "scene/coincident_faces.h"

namespace facerad {
namespace {

// A scene builder: each add() appends one triangle on three NEW vertices (as the loader does
// across objects, so a copy shares no vertex with its original) to object `object`.
struct SceneBuilder {
  Scene scene;
  SceneBuilder() {
    scene.materials.push_back(Material{"grey", Rgb::Constant(0.5f), Rgb::Zero(), false});
    scene.materials.push_back(Material{"red", Rgb(0.8f, 0.1f, 0.1f), Rgb::Zero(), true});
  }
  uint32_t add_object(const std::string& name) {
    SceneObject o;
    o.name = name;
    o.first_triangle = uint32_t(scene.mesh.triangle_count());
    scene.objects.push_back(o);
    return uint32_t(scene.objects.size() - 1);
  }
  uint32_t add(const Vec3f& a, const Vec3f& b, const Vec3f& c, uint32_t material = 0) {
    TriangleMesh& m = scene.mesh;
    if (scene.objects.empty()) add_object("object");
    const uint32_t object = uint32_t(scene.objects.size() - 1);
    const uint32_t v = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), {a, b, c});
    m.indices.insert(m.indices.end(), {v, v + 1, v + 2});
    m.material.push_back(material);
    m.object.push_back(object);
    m.source_face.push_back(uint32_t(m.triangle_count() - 1));
    ++scene.objects[object].triangle_count;
    return uint32_t(m.triangle_count() - 1);
  }
};

const Vec3f kA(0, 0, 0), kB(1, 0, 0), kC(0, 1, 0), kD(1, 1, 0);

// The O(n²) definition: t's kept twin is the lowest s whose corners equal t's in some rotation.
std::vector<uint32_t> brute_force_kept(const TriangleMesh& mesh) {
  std::vector<uint32_t> kept(mesh.triangle_count());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    kept[t] = uint32_t(t);
    for (size_t s = 0; s < t && kept[t] == t; ++s)
      for (int r = 0; r < 3; ++r)
        if (mesh.corner(s, 0) == mesh.corner(t, r) && mesh.corner(s, 1) == mesh.corner(t, (r + 1) % 3) &&
            mesh.corner(s, 2) == mesh.corner(t, (r + 2) % 3)) {
          kept[t] = uint32_t(s);
          break;
        }
  }
  return kept;
}

TEST(CoincidentFaces, EmptySceneHasNoCopies) {
  const Scene scene;
  EXPECT_TRUE(find_coincident_faces(scene.mesh).empty());
  EXPECT_EQ(coincident_copy_count(scene.mesh), 0u);
  const CoincidentMerge merge = merge_coincident_faces(scene);
  EXPECT_EQ(merge.dropped, 0u);
  EXPECT_EQ(merge.scene.mesh.triangle_count(), 0u);
  std::vector<Rgb> user;
  unmerge_coincident_faces(merge, {}, user);
  EXPECT_TRUE(user.empty());
}

TEST(CoincidentFaces, CopiesInSeparateObjectsMergeIntoTheFirst) {
  SceneBuilder b;
  b.add_object("table");
  b.add(kA, kB, kD);
  b.add(kA, kD, kC);
  b.add_object("table again");  // the hospital's case: the same object included twice
  b.add(kA, kB, kD);
  b.add(kA, kD, kC);
  b.add_object("chair");
  b.add(kA, kB, Vec3f(0, 0, 1));
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 1, 0, 1, 4}));
  EXPECT_EQ(coincident_copy_count(b.scene.mesh), 2u);

  const CoincidentMerge merge = merge_coincident_faces(b.scene);
  EXPECT_EQ(merge.dropped, 2u);
  const TriangleMesh& m = merge.scene.mesh;
  ASSERT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(merge.original, (std::vector<uint32_t>{0, 1, 4}));
  EXPECT_EQ(merge.merged, (std::vector<uint32_t>{0, 1, 0, 1, 2}));
  // Only the kept triangles' vertices remain: 3 + 3 + 3, in order.
  EXPECT_EQ(m.vertex_count(), 9u);
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.corner(t, k), b.scene.mesh.corner(merge.original[t], k));
  EXPECT_EQ(m.object, (std::vector<uint32_t>{0, 0, 2}));
  EXPECT_EQ(m.source_face, (std::vector<uint32_t>{0, 1, 4}));
  // Every object keeps its index; the all-copies one is empty.
  ASSERT_EQ(merge.scene.objects.size(), 3u);
  EXPECT_EQ(merge.scene.objects[0].first_triangle, 0u);
  EXPECT_EQ(merge.scene.objects[0].triangle_count, 2u);
  EXPECT_EQ(merge.scene.objects[1].triangle_count, 0u);
  EXPECT_EQ(merge.scene.objects[2].first_triangle, 2u);
  EXPECT_EQ(merge.scene.objects[2].triangle_count, 1u);
  EXPECT_EQ(merge.scene.objects[1].name, "table again");

  // Values go back to the copies from their kept twin.
  const std::vector<Rgb> solved = {Rgb(1, 2, 3), Rgb(4, 5, 6), Rgb(7, 8, 9)};
  std::vector<Rgb> user;
  unmerge_coincident_faces(merge, solved, user);
  ASSERT_EQ(user.size(), 5u);
  for (size_t t = 0; t < 5; ++t) EXPECT_TRUE((user[t] == solved[merge.merged[t]]).all()) << t;
  EXPECT_TRUE((user[2] == solved[0]).all());
  EXPECT_TRUE((user[3] == solved[1]).all());
}

TEST(CoincidentFaces, RotatedCornerOrderIsACopy) {
  SceneBuilder b;
  b.add(kA, kB, kC);
  b.add(kB, kC, kA);
  b.add(kC, kA, kB);
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 0, 0}));
}

TEST(CoincidentFaces, OppositeWindingIsABackToBackSheetAndStaysTwoFaces) {
  SceneBuilder b;
  b.add(kA, kB, kC);
  b.add(kA, kC, kB);  // the same corners, front to the other side
  b.add(kC, kB, kA);
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 1, 1}));
  EXPECT_EQ(merge_coincident_faces(b.scene).scene.mesh.triangle_count(), 2u);
}

TEST(CoincidentFaces, NearButNotEqualTrianglesAreKept) {
  SceneBuilder b;
  b.add(kA, kB, kC);
  // One ulp off in one coordinate of one corner: a different surface to an exact comparison.
  b.add(kA, kB, Vec3f(0, std::nextafter(1.0f, 2.0f), 0));
  b.add(Vec3f(0, 0, 1e-7f), kB, kC);  // 0.1 µm above
  b.add(kA, kB, kD);                   // sharing an edge
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(merge_coincident_faces(b.scene).dropped, 0u);
}

TEST(CoincidentFaces, NegativeZeroEqualsZero) {
  SceneBuilder b;
  b.add(kA, kB, kC);
  b.add(Vec3f(-0.0f, 0.0f, -0.0f), kB, Vec3f(-0.0f, 1, 0));
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 0}));
}

TEST(CoincidentFaces, SeveralCopiesAllMapToTheLowestIndexAndItsMaterial) {
  SceneBuilder b;
  b.add(kB, kD, kC, 1);  // the kept one: red, two-sided
  b.add(kA, kB, kC);
  b.add(kD, kC, kB, 0);  // a grey copy (rotated)
  b.add(kA, kB, kC);
  b.add(kB, kC, kD, 0);  // not a copy: reversed
  b.add(kB, kD, kC, 0);
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 1, 0, 1, 4, 0}));
  const CoincidentMerge merge = merge_coincident_faces(b.scene);
  EXPECT_EQ(merge.dropped, 3u);
  ASSERT_EQ(merge.scene.mesh.triangle_count(), 3u);
  // The first copy's material wins (the file comment says why), two-sidedness included.
  EXPECT_EQ(merge.scene.mesh.material[0], 1u);
  EXPECT_TRUE(merge.scene.material_of(0).two_sided);
  EXPECT_EQ(merge.merged, (std::vector<uint32_t>{0, 1, 0, 1, 2, 0}));
  // Area is the union's: the two distinct fronts plus the back-to-back one.
  EXPECT_NEAR(merge.scene.mesh.total_area(), 1.5, 1e-6);
}

TEST(CoincidentFaces, DegenerateTrianglesMergeOnlyWithEqualCorners) {
  SceneBuilder b;
  const Vec3f m(0.5f, 0, 0);  // on the edge AB: (A, M, B) is collinear
  b.add(kA, kA, kB);          // repeated corner: its reversal (A, B, A) is a rotation of it
  b.add(kA, kB, kA);
  b.add(kA, kB, kB);          // other corners
  b.add(kA, m, kB);           // collinear, three distinct corners: reversal is not a rotation
  b.add(kB, m, kA);
  b.add(m, kB, kA);           // rotation of (A, M, B)
  b.add(kA, kA, kA);          // a point
  b.add(kA, kA, kA);
  EXPECT_EQ(find_coincident_faces(b.scene.mesh), (std::vector<uint32_t>{0, 0, 2, 3, 4, 3, 6, 6}));
  EXPECT_EQ(brute_force_kept(b.scene.mesh), find_coincident_faces(b.scene.mesh));
}

TEST(CoincidentFaces, HashingAgreesWithTheQuadraticDefinitionOnAShuffledMeshOfCopies) {
  // A 20 × 20 grid (800 triangles) on a shared-vertex mesh, each triangle then appended again
  // 0-3 times, rotated or reversed at random and in random order: every collision of the hash
  // table must resolve by exact comparison as the O(n²) definition does.
  SceneBuilder b;
  std::mt19937 rng(5);
  std::vector<std::array<Vec3f, 3>> grid;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const Vec3f p00(float(i), float(j), 0), p10(float(i + 1), float(j), 0), p01(float(i), float(j + 1), 0),
          p11(float(i + 1), float(j + 1), 0);
      grid.push_back({p00, p10, p11});
      grid.push_back({p00, p11, p01});
    }
  std::vector<std::array<Vec3f, 3>> all = grid;
  for (const auto& t : grid)
    for (int copies = int(rng() % 4); copies > 0; --copies) {
      std::array<Vec3f, 3> c = t;
      std::rotate(c.begin(), c.begin() + rng() % 3, c.end());
      if (rng() % 4 == 0) std::swap(c[1], c[2]);
      all.push_back(c);
    }
  std::shuffle(all.begin(), all.end(), rng);
  for (const auto& t : all) b.add(t[0], t[1], t[2]);
  const std::vector<uint32_t> kept = find_coincident_faces(b.scene.mesh);
  EXPECT_EQ(kept, brute_force_kept(b.scene.mesh));
  size_t copies = 0;
  for (size_t t = 0; t < kept.size(); ++t) copies += kept[t] != t;
  EXPECT_GT(copies, 500u);  // the test exercises copies at all (about 3/4 of 1200 appended)
  const CoincidentMerge merge = merge_coincident_faces(b.scene);
  EXPECT_EQ(merge.dropped, copies);
  // The merged scene holds each distinct oriented triangle once: no copies left.
  EXPECT_EQ(coincident_copy_count(merge.scene.mesh), 0u);
}

}  // namespace
}  // namespace facerad
