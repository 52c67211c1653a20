// The refinement oracle of face cluster radiosity: should the link s → r be accepted as it is,
// or should one of its ends be split?
//
// Derivation. A link stands for the power that leaves the faces of s toward the faces of r,
//     Φ_sr = ∫_s ∫_r B_s(x) cosθ_x cosθ_y V / (π |x−y|²) dy dx,
// and the error the hierarchy makes in the receiver's picture is at most (a fraction of) what
// the link carries into the image, ρ_r · Φ_sr (light that r absorbs never shows again). We bound
// Φ_sr from above without touching the faces:
//   • B_s ≤ B̂_s, the source's estimated mean radiosity (emission + ρ·|Ẽ| from the last solve);
//   • the directions from points of s to points of r lie within the spread δ = asin((R_s+R_r)/d)
//     of the centroid direction ω (R the bounding radii, d the centroid distance);
//   • every face normal of an element lies in its normal cone (axis a, half-angle α), so its
//     cosine toward any of those directions is at most cos(max(0, ∠(a,ω) − α − δ)), and the
//     projected area of the whole element is at most A_up = A · that cosine (0 past 90°);
//   • 1/(π d²) is replaced by 1/(π d² + A_s), the on-axis disc form factor, so the bound stays
//     finite as the elements touch (it then says: at most the whole receiver at B̂_s).
//     power_bound = ρ_r · B̂_s · A_up,s · A_up,r / (π d² + A_s).
// The vector model is exact for the link when every face of s faces every point of r and vice
// versa (∠(a,ω) + α + δ ≤ 90° on both ends); otherwise it neglects the faces that turn away
// (a closed cluster of uniform radiosity has P⃗ = 0). The neglected power is part of the same
// bound: A_up counts every face as if it faced the other element, while the vector model uses
// N·ω, so power_bound ≥ transported estimate + neglected power. Hence one test,
//     accept when power_bound ≤ ε,
// covers "transported power × reflectance" and "the vector approximation's neglected power",
// and it refines exactly the links whose error could exceed ε: near, bright, or badly curved.
// Two refinements of that test, applied by the solver (face_cluster_radiosity.cpp):
//  • for a link that is not vector-exact the bound is multiplied by FcrOptions::
//    inexact_link_penalty (default 8): an exact link's actual error is a small fraction of the
//    power it carries, an inexact one may lose all of it (measured on the Cornell box, see
//    face_cluster_radiosity.h);
//  • a folded cluster (flatness |N|/A < 0.5; a closed one has P⃗ ≈ 0 at any uniform radiosity)
//    is bounded like any other: since A_up takes every face as facing the other end, the bound
//    holds even if the vector model lost all of the link's power, and the solver radiates a
//    folded source's cancelled power S − |P⃗| isotropically (vector_transfer.h,
//    cluster_intensity_pi), so such a link loses little. (It used to be never linked while it
//    could be split: every pair of the classroom's 631 furniture objects was then refined down
//    to their flat parts, 11.8M links at --error 1e-2.)
// The bound is taken unoccluded, so partial visibility (0 < V < 1) refines like full visibility;
// V is only computed for links the bound would accept. Where partial visibility goes wrong at an
// accepted link, the error is not the link's own (each is below ε) but a bias common to all the
// links of one element, in two near-contact cases:
//  • at the SOURCE (a ceiling 2 cm above a lamp is bright exactly where the lamp hides it): its
//    visibility points are drawn by power (visibility.h, sample_element_by_power);
//  • at the RECEIVER (near-contact occlusion): a link of visible fraction V spreads its light
//    Φ·V evenly over the receiver, where it really falls on the visible part only, so it puts
//    Φ·V·(1 − V) on the hidden part and takes as much from the rest, 2ρΦV(1 − V) ≤ ρΦ/2 ≤ ε/2
//    of reflected power misplaced per link: within the oracle's tolerance for one link. But when
//    the blocker touches the receiver (a lamp 1 mm under the ceiling) its shadow is the same for
//    every source on that side, so every link into the receiver misplaces light onto the same
//    hidden part: the ceiling patch above a furnace's lamp got E = 1.13 from the room through
//    such links where the exact value is ≈ 0 (test_fcr_near_contact.cpp), and a cavity (the
//    1 mm gap, F ≈ 1 both ways) multiplies what lands there by 1/(1 − ρ²). The errors add up over
//    the ~1/ε links of the room instead of averaging out. So such links are held to a stricter
//    bound: the solver (face_cluster_radiosity.cpp, decide) traces, for each blocked visibility
//    pair, the last 0.1·R_r of the segment at the receiver's end (visibility.h, blocked_near_end);
//    a partly visible link with any pair blocked there splits the RECEIVER while its bound × 8
//    exceeds ε, so the receivers are cut along the blocker's outline until the pieces are wholly
//    hidden (V = 0: dormant) or small. The factor 8 is the inexact-link penalty's (the error of
//    such a link may be all its power) and was measured: furnace with a lamp 1 mm under the
//    ceiling, ρ 0.5: lamp +18.3% → +4.0%; Cornell box +2% links, +10..15% CPU (its shadows on the
//    floor, where the boxes touch it); the classroom within 4.1% of the path tracer.
// A link with V = 0 (or facing away at this level) is kept dormant and re-evaluated in later
// rounds instead of being dropped for good.
#pragma once
#include "radiosity/element_hierarchy.h"

namespace facerad {

// Upper bound of the projected area of e toward any direction within `spread` radians of the
// unit vector omega (see above).
float projected_area_bound(const ElementHierarchy& h, uint32_t e, const Vec3f& omega, float spread);

// True when the vector model is exact for the link (every face of each end faces the other end).
bool link_is_vector_exact(const ElementHierarchy& h, uint32_t s, uint32_t r);

// True when every face of the receiver r faces every point of s (the receiver end of the above).
bool receiver_faces_source(const ElementHierarchy& h, uint32_t s, uint32_t r);

// True when no face of the receiver r can face any point of s (its normal cone, widened by the
// link's spread, lies wholly in the half-space turned away from s): the link carries nothing.
bool receiver_turns_away(const ElementHierarchy& h, uint32_t s, uint32_t r);

// True when s and r are both planar (triangles or sub-triangles) and one lies wholly in or behind
// the other's plane (within a few float ulps of the coordinates, as make_link counts "in the
// plane"): one-sided faces then exchange nothing, and since a planar element's children lie in
// its own plane inside it (convexity), neither does any pair of their descendants. The solver
// drops such a pair instead of splitting it: the bound above cannot see it (its spread is the
// whole sphere once the bounding spheres overlap), so pages of a book — 10^3 triangles on one
// edge, each behind its neighbour — were split pair by pair down to the minimum element area
// (83k elements, 5.6 GB, 220 s of refinement at 10^3 pages) for links that all came out null.
bool planar_pair_exchanges_nothing(const ElementHierarchy& h, uint32_t s, uint32_t r);

// ρ_r · B̂_s · A_up,s · A_up,r / (π d² + A_s): an upper bound on the reflected power the link's
// error can affect (W, luminance). Infinite when the centroids coincide.
float link_power_bound(const ElementHierarchy& h, uint32_t source, uint32_t receiver, float source_radiosity,
                       float receiver_reflectance);

// Upper bound on the reflected power that the faces of e exchange among themselves (W,
// luminance): the light leaving e is at most B̂_e · A_e, and ρ_e of what lands back on e shows
// again, so ρ_e · B̂_e · A_e · F̂ bounds what the self-link stands for, F̂ a bound of the form
// factor F_ee. With every normal within α of the cone axis, two normals differ by at most 2α, so
// light leaving face i (n_i·d > 0) reaches the front of face j (n_j·d < 0) only along directions
// within 2α of i's plane: a cosine-weighted fraction sin²(2α) of i's hemisphere. F̂ = sin²(2α)
// for α ≤ 45°, 1 beyond; zero for a planar element or parallel normals (α = 0).
// The solver splits a self-link into its children's pairs only while this exceeds ε; below it
// the self-link is kept dormant (re-examined at the next, smaller ε) instead of recursing to
// every leaf of the cluster — which made the touched hierarchy grow with the tessellation
// (museum 30k: every statue cluster and triangle materialised, 54k statue elements; 1.5k after).
float self_link_power_bound(const ElementHierarchy& h, uint32_t e, float radiosity, float reflectance);

enum class SplitChoice : uint8_t { kNone, kSource, kReceiver };

// The end that looks larger from the other (larger bounding radius; the receiver on ties),
// the other end when that one cannot be split, kNone when neither can; but first the source when
// it is a folded volume node of flat children (twin sheets of a two-sided lamp: see the .cpp).
SplitChoice choose_split(const ElementHierarchy& h, uint32_t source, uint32_t receiver);

}  // namespace facerad
