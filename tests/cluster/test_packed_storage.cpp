// The compact per-node storage of ClusterTree (packed box rotations and mean normals) against the
// values it encodes.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "cluster/cluster_tree.h"

namespace facerad {
namespace {

Eigen::Quaternionf random_rotation(std::mt19937& rng) {
  std::normal_distribution<float> g;
  return Eigen::Quaternionf(g(rng), g(rng), g(rng), g(rng)).normalized();
}

TEST(PackedStorage, RotationRoundTripsWithinItsQuantisationStep) {
  std::mt19937 rng(7);
  float worst = 0;
  for (int i = 0; i < 20000; ++i) {
    Eigen::Quaternionf q = random_rotation(rng);
    if (i % 4 == 0) q = Eigen::Quaternionf(-q.coeffs());  // q and −q are one rotation
    Mat3f encoded = q.toRotationMatrix();
    ClusterBox box;
    box.set_axes(encoded);
    Mat3f decoded = box.axes();
    // Orthonormal to float round-off (the decoded quaternion is re-normalised): 1e-6 is a few
    // float ulps of the 3x3 product.
    ASSERT_LT((decoded.transpose() * decoded - Mat3f::Identity()).cwiseAbs().maxCoeff(), 1e-6f);
    // Three components rounded to a 1.35e-6 grid (error <= 6.8e-7 each), the fourth recomputed
    // from them (error <= 3·0.71·6.8e-7 / 0.5 = 2.9e-6, it is the largest so >= 1/2); a matrix
    // entry is quadratic in q with partial derivatives of magnitude <= 2·√2, so it moves by at most
    // 2.83·(3·6.8e-7 + 2.9e-6) = 1.4e-5, plus float round-off: 2e-5.
    worst = std::max(worst, (decoded - encoded).cwiseAbs().maxCoeff());
    ASSERT_LT((decoded - encoded).cwiseAbs().maxCoeff(), 2e-5f) << "quaternion " << q.coeffs().transpose();
  }
  RecordProperty("worst_entry_error", std::to_string(worst));
  std::printf("worst rotation matrix entry error %.3g\n", worst);
}

TEST(PackedStorage, IdentityAndAxisPermutationsAreExact) {
  ClusterBox box;  // default: identity frame
  EXPECT_EQ(box.axes(), Mat3f::Identity());
  box.set_axes(Mat3f::Identity());
  EXPECT_EQ(box.axes(), Mat3f::Identity());
  // A quarter turn about z: components (0, 0, √½, √½) sit on the grid's ends.
  Mat3f quarter;
  quarter << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  box.set_axes(quarter);
  EXPECT_LT((box.axes() - quarter).cwiseAbs().maxCoeff(), 1e-6f);
}

TEST(PackedStorage, NormalRoundTripsWithin1e4Radians) {
  std::mt19937 rng(11);
  std::normal_distribution<float> g;
  for (int i = 0; i < 20000; ++i) {
    Vec3f n = Vec3f(g(rng), g(rng), g(rng)).normalized();
    PackedNormal packed = n;
    Vec3f back = packed;
    ASSERT_NEAR(back.norm(), 1.0f, 1e-6f);
    // 16-bit octahedral cells are ~2/32767 wide; the worst angular error is about 1e-4 rad.
    // The angle from atan2(|n × b|, n·b) in double (acos of a float dot near 1 cannot resolve it).
    const Vec3d nd = n.cast<double>(), bd = back.cast<double>();
    ASSERT_LT(std::atan2(nd.cross(bd).norm(), nd.dot(bd)), 1e-4) << n.transpose();
  }
  const Vec3f axes[] = {Vec3f::UnitX(), Vec3f::UnitY(), Vec3f::UnitZ(), -Vec3f::UnitZ()};
  for (const Vec3f& axis : axes) {
    Vec3f back = PackedNormal(axis);
    EXPECT_LT((back - axis).norm(), 1e-6f);  // the octahedron's vertices are on the grid
  }
  EXPECT_EQ(Vec3f(PackedNormal(Vec3f::Zero())), Vec3f::Zero());
  EXPECT_EQ(Vec3f(PackedNormal()), Vec3f::Zero());
}

}  // namespace
}  // namespace facerad
