// Faces on one hinge: elements whose faces all contain one common line exchange light only
// between faces of opposite winding that face each other across it, and that is decided exactly
// from the faces' angles around the line, without splitting (issue 4, the reflective "book").
//
// Why the oracle needs it. A book is N triangles sharing one edge L. Every page's bounding sphere
// overlaps every other's, so link_power_bound (refinement_oracle.h) has the whole-sphere spread for
// every pair of page clusters and asks for splits while ρ·B̂·A_s·A_r/(πd² + A_s) > ε, i.e. until
// the clusters hold ~N/2500 pages (ε = 2e-4 of the emitted power, ×8 for inexact links): (N/k)²
// pairs of k-page clusters, 4·10^8 at 10^6 pages, so the link cap was hit from 10^4 pages on.
// No cone or box test decides these pairs either: every page touches L, where the margin of any
// "r lies behind every plane of s" test is exactly zero, and a cluster's OBB (or a circular normal
// cone, which adds normals along L) always has a corner or a normal on the wrong side there: an
// OBB of a wedge of pages sticks out sideways by sin(w/2) at L, toward s on one side or the other.
// What does decide them exactly is the structure itself: every face lies in a half-plane bounded
// by L.
//
// Derivation. Frame (a, e1, e2): a the unit direction of L (from vertex p to vertex q, p < q by
// id), e2 = a × e1; a face with two corners on L and its third corner w lies in the half-plane
// at angle θ = atan2((w−p)·e2, (w−p)·e1). Its front normal is the normalised (c1−c0)×(c2−c0):
// if its corner cycle runs p → q (σ = +1, "forward") that is a × dir(θ) = dir(θ + 90°), else
// (q → p, σ = −1, "backward") dir(θ − 90°). A point at angle φ (distance u > 0 from L) lies in
// front of the face at θ iff σ·u·sin(φ − θ) > 0. Light leaves the front of face f toward the
// front of face g only if g has points in front of f and f has points in front of g (both strict:
// one-sided faces; a point in the plane sees it edge-on), i.e.
//     σ_f sin(θ_g − θ_f) > 0  and  σ_g sin(θ_f − θ_g) > 0,
// which holds iff σ_f ≠ σ_g and, with θ₊ the forward face's angle and θ₋ the backward one's,
//     θ₋ − θ₊ ∈ (0, π)  (mod 2π).
// So faces of one winding never exchange light at all (the books of the tests: every page
// "f 1 2 k", whatever the angles, pages over the whole circle included), and a set of forward
// faces with angles in the arc F exchanges nothing with a set of backward faces in the arc B iff
// the arc of differences B − F lies in the closed half-circle [π, 2π]. This is exact for every
// descendant pair too (their faces are subsets, their arcs within the parents'), so the solver
// may drop the pair for good instead of keeping it dormant, and it may drop the self-link of such
// a cluster (its faces among themselves). Float rounding: the angles are computed in double from
// the float corners the solver uses everywhere, errors ~1e-15 rad; the test keeps a margin of
// 1e-9 rad, so a borderline pair (coplanar pages) is left to the oracle, never dropped wrongly.
// Sub-triangles lie inside their triangle, so in its half-plane: they take its θ and σ.
//
// Cost: a cluster's summary is found by walking its faces once when it is materialised; for
// anything but a hinge the common vertex set empties within the first few faces (O(1): in a
// manifold mesh no three faces share an edge); a hinge cluster of k faces costs O(k log k) (the
// arcs: the complement of the largest gap between the sorted angles), once. Volume nodes, built
// whole with their children, merge their children's summaries (O(1) each): the OBJ book's pages
// are 10^6 separate cluster roots under the volume BVH. Measured, reflective book (16x16, 4 spp):
// 10^6 pages 42.2 -> 17.8 CPU-s, 1.97 -> 1.79 GB, 1.32M capped links -> 0, brightest pixel
// Le·(1 + 5.7e-5) -> Le; what is left is loading, clustering and the hierarchy's BVH.
// On meshes without such pairs nothing changes: the Cornell box and the MGF cube render bit for
// bit the same (links, elements, rays, image).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "radiosity/element_hierarchy.h"

namespace facerad {

// An arc of angles [start, start + length] (radians, start in [0, 2π)); length < 0: empty,
// length ≥ 2π: the whole circle.
struct HingeArc {
  double start = 0.0, length = -1.0;
  bool empty() const { return length < 0.0; }
};

// What an element's faces share: a hinge (every face contains the line through mesh vertices
// p < q) and the arcs of their angles, arc[0] for the forward faces (corner cycle p → q), arc[1]
// for the backward ones; or a single triangle (planar elements: their input triangle); or nothing.
struct HingeSummary {
  enum class Kind : uint8_t { kNone, kTriangle, kHinge };
  Kind kind = Kind::kNone;
  uint32_t p = kInvalidIndex, q = kInvalidIndex;  // kHinge
  uint32_t triangle = kInvalidIndex;              // kTriangle
  std::array<HingeArc, 2> arc;                    // kHinge
};

// The summary of element e of h (walks its faces; see above for the cost).
HingeSummary hinge_summary(const ElementHierarchy& h, uint32_t e);

// True when the forward faces in arc `forward` and the backward faces in arc `backward` (angles
// around one hinge) exchange no light: either is empty, or backward − forward ⊂ [π, 2π] (with the
// float margin above).
bool hinge_arcs_exchange_nothing(const HingeArc& forward, const HingeArc& backward);

// The per-element summaries the solver keeps (grown with the hierarchy) and the pair test.
class HingePencils {
 public:
  // Summaries of elements [size(), h.element_count()); call after each materialisation.
  void grow(const ElementHierarchy& h);
  size_t size() const { return index_.size(); }
  // True when, exactly, no face of a sends light to a face of b or back (a == b: a's faces among
  // themselves): both lie on one hinge and their arcs say so. False when undecided.
  bool exchange_nothing(const ElementHierarchy& h, uint32_t a, uint32_t b) const;

 private:
  // Per element: an index into hinges_, or kInvalidIndex (no hinge; planar elements are read from
  // h.kind / h.node instead).
  std::vector<uint32_t> index_;
  std::vector<HingeSummary> hinges_;
};

}  // namespace facerad
