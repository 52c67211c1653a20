// The range of coordinates facerad's single-precision geometry handles, checked once at load time
// so that a model in absurd units is a clear error instead of overflowed areas (inf), underflowed
// lengths (0) and a silently wrong image.
//
// Why these limits. Every later module stores positions, lengths and areas as float (max 3.4e38,
// smallest normal 1.2e-38), and Embree's ray-triangle test forms products of a squared edge
// length and a coordinate (degree 3 in lengths):
// - kMaxCoordinate = 1e9: a cube of it, 1e27, leaves 1e11 of headroom below float's maximum for
//   the sums and radiance factors multiplied in (e.g. 1e30 would make every area inf).
// - kMinExtent = 1e-9 (the bounding-box diagonal): the smallest face the loader keeps has a
//   doubled area of 1e-14 x diagonal^2 (see mesh_weld.h), 1e-32 here, still a normal float with
//   1e6 of margin, and so is the reciprocal (1e32) that area-sampling divides by. At 1e-30 every
//   squared length would be 0.
// Scaling a model by a power of ten changes neither its radiosity nor its image, so the remedy the
// message suggests (rescale the model, e.g. to metres) is lossless for the user.
#pragma once
#include <string>

#include "scene/triangle_mesh.h"

namespace facerad {

inline constexpr double kMaxCoordinate = 1e9;
inline constexpr double kMinExtent = 1e-9;

// Throws InputError "<file>: ..." naming the offending magnitude when the faces' vertices reach
// beyond kMaxCoordinate or their bounding box is smaller than kMinExtent across.
void check_coordinate_range(const TriangleMesh& mesh, const std::string& file);

}  // namespace facerad
