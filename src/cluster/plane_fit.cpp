#include "cluster/plane_fit.h"

#include <Eigen/Eigenvalues>

namespace facerad {

namespace {

// Any orthonormal right-handed frame whose third column is n.
Mat3d frame_around(const Vec3d& n) {
  Vec3d helper = std::abs(n.x()) < 0.9 ? Vec3d::UnitX() : Vec3d::UnitY();
  Vec3d major = helper.cross(n).normalized();
  Mat3d frame;
  frame.col(0) = major;
  frame.col(1) = n.cross(major);
  frame.col(2) = n;
  return frame;
}

// The eigenvector of Z's smallest eigenvalue, by exactly the arithmetic of Eigen's
// SelfAdjointEigenSolver::computeDirect (Eigen 3.4, direct_selfadjoint_eigenvalues<3>::run:
// shift by the mean diagonal, scale into [-1, 1], closed-form roots, kernel of the shifted matrix
// by the larger of two cross products) but only the one column: the cost of a merge needs the
// normal, not the frame. In the one case where Eigen derives column 0 differently we return false
// and the caller runs Eigen itself. So the result is bit for bit Eigen's (the bench's hierarchy
// hash checks it) at about half the work.
bool smallest_eigenvector_direct(const Mat3d& mat, Vec3d& out) {
  using std::sqrt;
  const double shift = mat.trace() / 3.0;
  Mat3d scaled = mat.selfadjointView<Eigen::Lower>();
  scaled.diagonal().array() -= shift;
  const double scale = scaled.cwiseAbs().maxCoeff();
  if (scale > 0) scaled /= scale;
  // computeRoots.
  const double s_inv3 = 1.0 / 3.0;
  const double s_sqrt3 = sqrt(3.0);
  const Mat3d& m = scaled;
  double c0 = m(0, 0) * m(1, 1) * m(2, 2) + 2.0 * m(1, 0) * m(2, 0) * m(2, 1) - m(0, 0) * m(2, 1) * m(2, 1) -
              m(1, 1) * m(2, 0) * m(2, 0) - m(2, 2) * m(1, 0) * m(1, 0);
  double c1 = m(0, 0) * m(1, 1) - m(1, 0) * m(1, 0) + m(0, 0) * m(2, 2) - m(2, 0) * m(2, 0) + m(1, 1) * m(2, 2) -
              m(2, 1) * m(2, 1);
  double c2 = m(0, 0) + m(1, 1) + m(2, 2);
  double c2_over_3 = c2 * s_inv3;
  double a_over_3 = (c2 * c2_over_3 - c1) * s_inv3;
  a_over_3 = std::max(a_over_3, 0.0);
  double half_b = 0.5 * (c0 + c2_over_3 * (2.0 * c2_over_3 * c2_over_3 - c1));
  double q = a_over_3 * a_over_3 * a_over_3 - half_b * half_b;
  q = std::max(q, 0.0);
  double rho = sqrt(a_over_3);
  double theta = std::atan2(sqrt(q), half_b) * s_inv3;
  double cos_theta = std::cos(theta);
  double sin_theta = std::sin(theta);
  const double root0 = c2_over_3 - rho * (cos_theta + s_sqrt3 * sin_theta);
  const double root1 = c2_over_3 - rho * (cos_theta - s_sqrt3 * sin_theta);
  const double root2 = c2_over_3 + 2.0 * rho * cos_theta;
  if (!((root2 - root0) > Eigen::NumTraits<double>::epsilon())) return false;  // Eigen: identity (or NaN)
  // Eigen takes the kernel of (scaled − root0·I) for column 0 both when root0 is the most distinct
  // eigenvalue (first) and when root2 is (second, after column 2), except in the second case when
  // root1 − root0 <= 2ε(root1 − root0) (i.e. a numerically double smallest root): it then
  // re-orthogonalises column 2's representative instead. Only that case goes to Eigen.
  const double d0 = root2 - root1, d1 = root1 - root0;
  if (d0 > d1 && d1 <= 2 * Eigen::NumTraits<double>::epsilon() * d1) return false;
  // extract_kernel of scaled − root0·I.
  Mat3d tmp = scaled;
  tmp.diagonal().array() -= root0;
  Eigen::Index i0;
  tmp.diagonal().cwiseAbs().maxCoeff(&i0);
  Vec3d representative = tmp.col(i0);
  Vec3d k0 = representative.cross(tmp.col((i0 + 1) % 3)), k1 = representative.cross(tmp.col((i0 + 2) % 3));
  double n0 = k0.squaredNorm(), n1 = k1.squaredNorm();
  out = n0 > n1 ? Vec3d(k0 / sqrt(n0)) : Vec3d(k1 / sqrt(n1));
  return true;
}

}  // namespace

PlaneFit fit_plane(const ClusterQuadric& q, bool with_frame) {
  PlaneFit fit;
  const Vec3d area_normal = q.area_normal();
  if (!(q.area > 0.0)) {
    double len = area_normal.norm();
    if (len > 0.0) fit.normal = area_normal / len;
    if (with_frame) fit.frame = frame_around(fit.normal);
    return fit;
  }
  const Vec3d b = q.b();
  Mat3d z = q.second_moment.full() - (b * b.transpose()) / q.area;
  Eigen::SelfAdjointEigenSolver<Mat3d> solver;
  Vec3d n;
  if (with_frame || !smallest_eigenvector_direct(z, n)) {
    solver.computeDirect(z, Eigen::ComputeEigenvectors);
    n = solver.eigenvectors().col(0);
  }
  double len = n.norm();
  if (!(len > 0.0) || !n.allFinite()) {
    // Numerically hopeless Z (cannot happen for finite input, kept as a guard): use the mean normal.
    double an = area_normal.norm();
    n = an > 0.0 ? Vec3d(area_normal / an) : Vec3d::UnitZ();
  } else {
    n /= len;
  }
  if (n.dot(area_normal) < 0.0) n = -n;
  fit.normal = n;
  fit.d = -n.dot(b) / q.area;
  // λ_min as the Rayleigh quotient of the (normalised) eigenvector: never negative for a
  // positive semi-definite Z up to round-off, and consistent with the normal we return.
  fit.min_eigenvalue = std::max(0.0, n.dot(z * n));
  if (with_frame) {
    Vec3d major = solver.eigenvectors().col(2);
    major -= major.dot(n) * n;  // re-orthogonalise against the sign-fixed normal
    double major_len = major.norm();
    if (!(major_len > 1e-12)) {
      fit.frame = frame_around(n);
    } else {
      major /= major_len;
      fit.frame.col(0) = major;
      fit.frame.col(1) = n.cross(major);
      fit.frame.col(2) = n;
    }
  }
  return fit;
}

}  // namespace facerad
