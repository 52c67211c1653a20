// Progressive refinement radiosity (Cohen, Chen, Wallace & Greenberg 1988), the baseline that face
// cluster radiosity is compared against run for run (`facerad render --method progressive`).
//
// Patches are the input triangles, each split by regular 4-way midpoint subdivision until a patch
// is no larger than `max_patch_area` (--mesh-area). A two-sided face is two patches, one per side.
// Each step the patch with the most unshot power shoots it to every other patch. The form factor
// from a receiver point x to the shooter is ray cast in the manner of Wallace, Elmquist & Haines
// 1989: the shooter is split into n stratified samples of area A_s/n, each contributing
//     ΔF = V · (A_s/n) cosθ_s cosθ_r / (π r² + A_s/n)
// (the disc-source term keeps ΔF ≤ 1 as r → 0), V from one Embree ray. Where x is close to the
// shooter (distance < near_factor × the shooter's radius) that point-source sum is biased, so the
// unoccluded factor there is Lambert's exact polygon form factor of the shooter (clipped to x's
// horizon), scaled by the ΔF-weighted visible fraction of the same rays.
//
// Patches shoot, elements receive (Cohen et al. 1986 substructuring): each patch holds 4^L
// sub-triangle elements (element_level L), each with its own radiosity and unshot radiosity, and a
// shooter's samples are drawn by its elements' unshot power (the derivation is at ShotContext in
// the .cpp). A patch that kept one unshot radiosity shot light received on a small hidden spot
// (a ceiling 2 cm above a lamp) from points spread over its whole area, letting it escape. The
// elements are adaptive: a receiver gathers a shot at its elements only where the shot's radiosity
// would vary across it enough to misplace more than element_split_power of the emitted power
// (receiver_gather in the .cpp), and once at the patch otherwise, so a patch that never needed
// its elements casts the rays it did without them.
//
// Output: RadiositySolution keeps one radiosity per input triangle and side, the area-weighted mean
// of its patches' elements (exactly power-preserving: B·A of a triangle = Σ of its patches' B·A), so the
// shared per-triangle contract stays unchanged. To display the patches themselves, the app
// solves on subdivide_scene(scene, area) instead (then every patch is a triangle of that scene).
#pragma once
#include <cstddef>
#include <cstdint>

#include "radiosity/radiosity_solution.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

struct ProgressiveOptions {
  // Largest patch area in m² (--mesh-area); 0 keeps the input triangles as patches.
  float max_patch_area = 0.0f;
  // Subdivision never goes deeper than this (4^level patches per triangle).
  int max_subdivision_level = 7;
  // Stop when the unshot power is below threshold × the emitted power (luminance, --threshold).
  float threshold = 1e-3f;
  // Hard cap on shots (0: none beyond the threshold; progressive converges, so this is a guard).
  size_t max_shots = 0;
  // Wallace samples on the shooter per receiving point (clamped to [1, 64]).
  int shooter_samples = 16;
  // Receiving elements per patch: 4^element_level sub-triangles (regular midpoint subdivision),
  // each with its own radiosity and unshot radiosity (Cohen et al. 1986 substructuring); the patch
  // shoots from points drawn by its elements' unshot power. 0: the patch is its only element.
  // Clamped to [0, 3]. Elements are used adaptively (element_split_power): a shot is gathered at
  // a receiver's elements only where it would vary across the patch enough to matter.
  int element_level = 2;
  // A receiving patch nearer the shooter than element_near_factor × (the two bounding radii
  // summed, centroid to centroid) takes the shot's unoccluded factor from Lambert's formula at its
  // element points (their area mean when it does not split), and gathers at its elements (each
  // element point with all shooter_samples) when the power the shot would misplace within it,
  // kept as one radiosity, exceeds element_split_power × the emitted power (luminance); otherwise,
  // and always when farther, it gathers once at its patch point(s) and every element takes that
  // value. Derivation at receiver_gather in the .cpp. Measured (furnace, 108 leaves, worst leaf):
  // 1 → 1.63%, 1.25 → 1.08% (over the test's 1%), 1.5 → 0.90%, 2 → 0.75%, 3 → 0.49%; the Cornell
  // box's CPU grows with it (Lambert at 16 points per near pair): 2 is the compromise.
  float element_near_factor = 2.0f;
  // The misplaced power is estimated from Lambert's factor at the element points times each
  // point's own visible fraction (n/K shooter points each), so a shadow across a near receiver
  // splits it too. Measured at 1e-5 (0 = every near receiver splits, the old default): Cornell
  // at the app defaults (mesh area 1/500, 8 shooter samples) 19.6M rays instead of 37.4M
  // (element_level 0: 18.1M); ProgressiveCornell every surface within 1.5% of the path tracer;
  // 2 cm lamp room floor -4.5%, walls -3.3% (unchanged); ProgressiveCoincidentCopies worst face
  // 0.81% (0.29% at 0; the estimate without visibility: 1.30%, over the 1% bound).
  float element_split_power = 1e-5f;
  // Points per receiving element at which the form factor is evaluated (1: the centroid; more:
  // stratified points, averaged). Clamped to [1, 16].
  int receiver_samples = 1;
  // Use Lambert's exact unoccluded form factor when a receiver point is within near_factor × the
  // shooter's bounding radius of its centroid (0 disables: pure Wallace everywhere).
  float near_factor = 3.0f;
  // Add Cohen et al.'s ambient term ρ·(unshot radiosity spread over the scene's mean interreflection)
  // to the output. It is never shot; it only makes early termination look converged. It assumes a
  // closed scene, so energy tests turn it off.
  bool ambient = true;
  uint64_t seed = 0;
};

RadiositySolution solve_progressive_radiosity(const Scene& scene, const RayScene& rays,
                                              const ProgressiveOptions& options);

// Subdivision level of a triangle of area `area_m2`: the smallest level (≤ max_level) whose
// 4^-level share is ≤ max_patch_area_m2 (0 for max_patch_area_m2 ≤ 0).
int patch_subdivision_level(float area_m2, float max_patch_area_m2, int max_level);

// The scene with every triangle replaced by its patches (same rule and order as the solver's), so
// that a solve on it with max_patch_area = 0 keeps one radiosity per patch and the flat display
// shows the patches (what `facerad render --method progressive --mesh-area A` does). Objects,
// materials, camera and source_face are carried over; new midpoints are shared within a triangle
// only (the display does not need a welded mesh; T-junctions between levels are harmless to it).
Scene subdivide_scene(const Scene& scene, float max_patch_area_m2, int max_level = 7);

}  // namespace facerad
