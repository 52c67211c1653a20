// A link of the hierarchical solution: light flows from `source` to `receiver` (element ids).
// The transfer is precomputed when the link is accepted, so gathering is a few multiply-adds:
//
//  kPolygon (planar source, exact): the source has uniform radiosity B_s = max(0, n_s·P⃗_s)/A_s
//    per channel and adds Ẽ_r += B_s · vector, where vector = V·Φ̄ is the unoccluded Lambert
//    vector form factor of the source polygon (clipped to the receiver's front half-space when
//    the receiver is planar) averaged over the receiver's quadrature points, times visibility.
//  kPoint (cluster source, far field): the source is a point with intensity max(0, P⃗_s·d̂)/π
//    toward d̂ = `vector` (unit, source → receiver), and Ẽ_r += gain · max(0, P⃗_s·d̂) · (−d̂) with
//    gain = V/(π r² + A_s) (the on-axis disc form factor, which tends to the point law V/(π r²)
//    far away and stays bounded when the centroids come close).
//    Near point links from a face cluster (near_field) take `vector` and `gain` from their own
//    visibility pairs instead (vector_transfer.h, PointLinkPairs); the same formula applies.
#pragma once
#include <cstdint>

#include "scene/math.h"

namespace facerad {

enum class LinkKind : uint8_t { kPolygon, kPoint };

struct Link {
  uint32_t source = kInvalidIndex;
  uint32_t receiver = kInvalidIndex;
  LinkKind kind = LinkKind::kPoint;
  // A point link whose vector and gain are its visibility pairs' near-field transfer, not the
  // centroid point law (make_link): the final gather then re-evaluates it with that transfer
  // (render/final_gather.cpp), since the point law it would use misjudges exactly these links.
  bool near_field = false;
  Vec3f vector = Vec3f::Zero();
  float gain = 0.0f;
  float visibility = 1.0f;  // unoccluded fraction of the visibility rays
};
// near_field sits in the padding after `kind`: millions of links, no byte more each.
static_assert(sizeof(Link) == 32);

}  // namespace facerad
