#include "scene/coordinate_range.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "scene/error.h"

namespace facerad {

void check_coordinate_range(const TriangleMesh& mesh, const std::string& file) {
  // In double: the float box's own squared norm would overflow or underflow at the scales that
  // matter here.
  double lower[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, upper[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  double largest = 0.0;
  for (uint32_t v : mesh.indices) {
    const Vec3f& p = mesh.positions[v];
    for (int k = 0; k < 3; ++k) {
      lower[k] = std::min(lower[k], double(p[k]));
      upper[k] = std::max(upper[k], double(p[k]));
      largest = std::max(largest, std::abs(double(p[k])));
    }
  }
  if (mesh.indices.empty()) return;
  char message[256];
  if (largest > kMaxCoordinate) {
    std::snprintf(message, sizeof message,
                  "coordinates reach %.3g, beyond the supported range |x| <= %.0e (single-precision areas "
                  "would overflow); rescale the model",
                  largest, kMaxCoordinate);
    throw_input_error(file, 0, message);
  }
  const double dx = upper[0] - lower[0], dy = upper[1] - lower[1], dz = upper[2] - lower[2];
  const double diagonal = std::sqrt(dx * dx + dy * dy + dz * dz);
  // A diagonal of exactly 0 (every face on one point) is left to the degenerate-face check.
  if (diagonal > 0.0 && diagonal < kMinExtent) {
    std::snprintf(message, sizeof message,
                  "the model is only %.3g across, below the supported size %.0e (single-precision areas "
                  "would underflow); rescale the model",
                  diagonal, kMinExtent);
    throw_input_error(file, 0, message);
  }
}

}  // namespace facerad
