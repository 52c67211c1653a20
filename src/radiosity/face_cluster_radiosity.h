// Face cluster radiosity (Willmott, Heckbert & Garland 1999): hierarchical radiosity over the
// element hierarchy (volume BVH → face clusters → triangles → sub-triangles) with vector
// irradiance Ẽ and vector power P⃗, so the solve never reads the faces below the link frontier.
//
// Loop: a self-link on the root; repeat { refine every link with the oracle (refinement_oracle.h)
// at the round's ε; Jacobi gather → push–pull until the reflected power changes by less than
// `tolerance` } until a round at the final ε refines nothing; then push Ẽ to every face once and
// B = Eᵉ + ρ·max(0, n·Ẽ). ε starts at error·4^multigrid_levels and falls by 4 per round, so the
// early rounds are cheap and their solution feeds the radiosity estimates of the later ones.
#pragma once
#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "cluster/cluster_tree.h"
#include "radiosity/element_hierarchy.h"
#include "radiosity/link.h"
#include "radiosity/radiosity_solution.h"
#include "scene/memory_budget.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

// How a cluster (any element that is not a planar triangle) radiates.
enum class ClusterTransfer : uint8_t {
  // Face cluster radiosity: intensity max(0, P⃗·ω)/π from the power vector P⃗ = Σ B_f A_f n_f.
  kVector,
  // Volume clustering (Sillion 1995; Smits et al. 1994): the cluster's faces are taken as randomly
  // oriented, so it radiates its power S = Σ B_f A_f isotropically, intensity S/(4π) (the mean
  // projected area of a randomly oriented face is A/4). Exact for a uniformly bright sphere, blind
  // to orientation otherwise; the baseline of figure 7 (`--method volume`).
  kIsotropic,
};

struct FcrOptions {
  // ε as a fraction of the total emitted power (luminance): --error.
  double error = 2e-4;
  // Visibility rays for a near link (centroid distance < 3 × (R_s + R_r)); far links cast a
  // quarter of that, at least 1. The oracle's occlusion probe casts min(4, rays). --rays.
  int rays = 16;
  // Triangles are subdivided down to this fraction of the scene's total area.
  double min_element_area_fraction = 1e-5;
  // Near-contact occlusion (refinement_oracle.h): elements split by that rule only, along the
  // outline of a blocker that touches them, go down to this fraction instead (the rule's bound
  // gate, bound × 8 > ε, stopped them first in every scene measured: 1e-7 and 1e-8 split alike).
  // Default 1e-7: down to about the gap of a lamp hung 2 cm under a ceiling. (It darkened the
  // classroom's lamp housings, wit −4.1% → −7.8%, until is_null_link stopped dropping the tiny
  // pieces' links: vector_transfer.h.) With the source reach and the folded-source penalty below
  // and render's lamp imprint, see near_contact_source_reach for what the defaults give.
  double near_contact_min_element_area_fraction = 1e-7;
  // A blocked visibility pair counts as near contact when its blocker lies within this many
  // bounding radii of the receiver's point. 0.1 fires only while the receiver is 10× wider than the
  // gap (corridor, lamps 2 cm under the ceiling: never below 20 cm elements); 1 cuts the receiver
  // down to about the gap, the penumbra's width.
  double near_contact_receiver_reach = 0.1;
  // The same test at the source's end (0: off): a partly visible link whose blocker lies within
  // this many of the SOURCE's bounding radii splits the source (a ceiling patch above a lamp is
  // bright exactly where the lamp hides it, for every receiver alike). Default 1, with min area
  // 1e-7, the folded-source penalty 8 and facerad render's --imprint-lamps (all on by default):
  // the MGF scenes at render's defaults (--error 2e-4), MgfCompare pixel means of its judged
  // surfaces against 4096-spp references, before -> after (CPU-s of the fcr command):
  //   corridor vloer / achterwit          +8.5 / +19.1%        -> +2.8 / −2.2%        (1.6 -> 3.3)
  //   cube geel                           +5.1%                -> −1.4%               (0.75 -> 0.85)
  //   office wall / ceiling / rug         +4.0 / +7.0 / +4.2%  -> −0.8 / +4.2 / −1.4% (3.2 -> 4.6)
  //   classroom wit / lgg-bruin / tafel   +1.8 / +4.4 / +5.6%  -> −3.9 / −4.2 / −3.9% (6.7 -> 20.1)
  // (not judged there: corridor rood +8.7 -> −9.1%, cube groen +3.7 -> −4.5%). Receiver reach 1
  // as well darkens the classroom (wit −8.9%: its lamp housings, not understood).
  double near_contact_source_reach = 1.0;
  // The oracle's bound is multiplied by this for links where the vector model is not exact
  // (refinement_oracle.h): an exact link's error is a small fraction of the power it carries,
  // an inexact one can lose all of it. Measured on the Cornell box at error 2.5e-4 (mean
  // |relative error| of the surface means against the path tracer): 4.7% with 1, 2.4% with 4,
  // 1.6% with 30 (at 8× the solve time).
  double inexact_link_penalty = 8.0;
  // A link out of a folded source (more than half its power in the isotropic remainder, a tenth for
  // a pure lamp: a closed shell, a convex bulb, the two sheets of a two-sided lamp in one node; see
  // source_is_folded) is accepted only once its bound × this is below ε; until then the SOURCE is
  // split (face_cluster_radiosity.cpp, decide). A two-sided lamp's pair of sheets has P⃗ = 0 and
  // radiates S/(4π) in every direction, where the sheets send B·A|cos θ|/π: about half the light
  // straight down, the rest sideways. MGF corridor with its walls
  // black (the floor's direct light alone, against the path tracer): 1 (off) −22.9% (11.6k links),
  // 8 −1.8% (7.1k links). ≤ 1: off.
  double folded_source_penalty = 8.0;
  // The receiver-cancellation split compares a curved receiver's cancelled reflected power with
  // ε / this (face_cluster_radiosity.cpp, decide). Irradiance from opposite sides cancels in Ẽ
  // before any face clamps max(0, n·Ẽ); since the solver adds the cancelled part back as an
  // isotropic remainder (Σ|Ẽ_link| − |ΣẼ_link|)/4 on every face (exact in the mean for a sphere),
  // what the split still fixes is which faces get that light, an error of either sign, so ε itself
  // is the consistent threshold. Measured on museum 10k, per-object mean radiance against the path
  // tracer (4000 points per object, SE 1-1.6%), fcr links / solve (idle machine):
  //   no remainder, 1:  statues −33..−69%, room −5%          (1.7M links)
  //   no remainder, 64: statues −2..−12%, room −5..−6%, pedestals −16%   (7.1M links)
  //   remainder, 1:     statues −8.7..+7.1%, room +2.3..+8.3%, pedestals −8%  (1.74M links, 7 s)
  //   remainder, 64:    statues −3.5..+8.4%, room −0.8..+3.0%, pedestals −10% (7.07M links, 49 s)
  // Knot in a furnace room (test_fcr_curved_receiver): −43% / −8.4% / −6.1% / −6.0%.
  // (Those rows predate 8cb5504, which stopped counting links that face every face of the
  // receiver as cancelled, and 7e8ea3d, the folded clusters' finite bound and source remainder.
  // At 5d699c2, remainder and 1: statues −5..−13%, room −2.6..−3.1%, pedestals −13%, 302k links,
  // 1.1 s; knot −5.7%.) Since the push keeps the links that face every face of their receiver
  // apart and the remainder takes the receiver's own normals (CancellationMetric; measured on
  // 79e801f + that change), with 1: statues −3.9..−7.7%, room −2.5..−2.8%, pedestals −12.8%,
  // 259k links; knot −6.2%.
  double cancellation_split_divisor = 1.0;
  // Near point links from a face cluster to a face cluster or triangle (centroid distance
  // < 3 × (R_s + R_r)) take their direction and gain from their visibility pairs' kernel instead
  // of the centroid point law (vector_transfer.h, PointLinkPairs): the point law misjudges
  // clusters whose distance is comparable to their size, and underestimates convex ones facing
  // each other (a curved object's light from itself: knot in a furnace −6.1% → −2.6%; museum 10k
  // statues −3.0..−7.8% → +0.7..−4.8% against the path tracer). false: the point law everywhere.
  bool near_field_point_links = true;
  // Salt of the per-link sample seeds (visibility.h, link_seed): every link's visibility pairs
  // are drawn from link_seed(s, r, salt), so a solve is reproducible for a given salt and another
  // salt is an independent draw of all of them. 0: the default seeds. Tests that judge a
  // sampling-noise-limited figure run several salts (test_fcr_curved_receiver.cpp).
  uint64_t link_seed_salt = 0;
  int multigrid_levels = 3;
  int max_rounds = 16;
  // A solve stops when the reflected power changes between sweeps by less than this fraction of
  // the larger of the reflected and the emitted power (face_cluster_radiosity.cpp, solve).
  double tolerance = 1e-5;
  int max_iterations = 1000;
  ClusterTransfer cluster_transfer = ClusterTransfer::kVector;
  // The link structure is checked against this while refining (link_budget.h); null: unlimited.
  const MemoryBudget* memory_budget = nullptr;
  // The most links a refinement round may produce before it stops splitting and accepts the rest
  // as they are (link_budget.h; reported in the round's stats and by a warning); 0: the default
  // refinement_link_cap(triangles).
  size_t max_links = 0;
  // Drop, exactly, the pairs whose faces all lie on one hinge (a common edge) and cannot face
  // each other across it (hinge_pencil.h: a reflective "book" of 10^6 pages then refines in one
  // step instead of stopping at the link cap). false: the oracle alone (A/B, and the tests that
  // need the cap hit on a book).
  bool drop_hinge_pairs = true;
  // Per triangle its two-sided twin (TwoSidedSplit::twin, scene/two_sided.h) when the scene is a
  // two-sided split, else empty: the backs of closed two-sided shells get their own volume subtree
  // (ElementHierarchyOptions::two_sided_twin), so no link lights their inside through the outside.
  std::span<const uint32_t> two_sided_twin;
};

// The irradiance a face of normal n receives from its element's (pushed) vector irradiance Ẽ and
// the isotropic remainder of what Ẽ cancelled (one channel, W/m²): the solver's pull and final
// push and every display use this one formula.
inline float face_irradiance(const Vec3f& n, const Vec3f& irradiance, float ambient) {
  return std::max(0.0f, n.dot(irradiance)) + ambient;
}

// The same with the pushed Ẽ kept in two parts (FcrResult::front_irradiance): `front`, the sum of
// the links that face every face below the element they arrived at (n·Ẽ ≥ 0 on each, so they add
// exactly), and the rest, irradiance − front, which may be negative on some faces and is clamped
// on its own so that it never cancels the front part.
inline float face_irradiance(const Vec3f& n, const Vec3f& front, const Vec3f& irradiance, float ambient) {
  return std::max(0.0f, n.dot(front)) + std::max(0.0f, n.dot(irradiance - front)) + ambient;
}

// The most irradiance any face of the scene can receive, per channel (W/m²): irradiance at a point
// is ∫ L cos θ dω ≤ π L_max = B_max over its hemisphere, and no radiosity exceeds
// max Eᵉ / (1 − max ρ) (B ≤ Eᵉ_max + ρ_max B_max). Infinite where max ρ ≥ 1. The solver, its final
// push, every display and the gather clamp a face's irradiance to twice it (FcrResult::
// irradiance_bound; why twice: face_cluster_radiosity.cpp, kBoundSlack): a sound solution never
// gets there, and an approximate one whose links over-count stays bounded, e.g. the point links
// between overlapping elements that the link cap (FcrOptions::max_links) accepts unsplit: 70
// volume nodes of pages around a hinge each delivering ~B/4 to one receiver made the Jacobi
// sweep's gain 2.2, and the solve diverged (10^20 W reflected of 5842 W emitted) before it.
Rgb irradiance_bound(const ElementHierarchy& h);

// Everything the solver built, for tests and diagnostics. `hierarchy` points into the scene and
// the tree, which must outlive it.
// The refinement's visibility rays by what they were traced for; total() is stats.rays.
struct FcrVisibilityRays {
  size_t link = 0;      // samples that became an accepted link's V (in the round that accepted it)
  size_t probe = 0;     // near-contact probes whose sample was not kept as a V (decide(): the link split,
                        // the probe re-examined an earlier round's link, or accept() drew a fresh sample)
  size_t near_end = 0;  // the probes' near-end tests of their blocked pairs (visibility.h, blocked_near_end)
  size_t total() const { return link + probe + near_end; }
  FcrVisibilityRays& operator+=(const FcrVisibilityRays& o) {
    link += o.link, probe += o.probe, near_end += o.near_end;
    return *this;
  }
};

struct FcrResult {
  RadiositySolution solution;
  FcrVisibilityRays visibility_rays;  // solution.stats.rays by cause
  ElementHierarchy hierarchy;
  std::vector<Link> links;          // the final links, sorted by receiver
  std::vector<ChannelVectors> irradiance;  // per element: total (pushed) Ẽ at the end
  // per element: the part of `irradiance` that is non-negative on every face below it (see
  // face_irradiance): a face's irradiance is max(0, n·front) + max(0, n·(irradiance − front)) + ambient.
  std::vector<ChannelVectors> front_irradiance;
  // per element: the isotropic remainder of cancelled irradiance (W/m², pushed), added to every
  // face's max(0, n·Ẽ): a face's irradiance is max(0, n·irradiance) + ambient_irradiance.
  std::vector<Rgb> ambient_irradiance;
  // What a face of element e (normal n, reflectance per channel) receives, channel c (W/m²).
  float face_irradiance(uint32_t e, const Vec3f& n, int c) const;
  std::vector<ChannelVectors> power;       // per element: P⃗ at the end
  // per element: the source-side isotropic remainder (S − |P⃗|)/4 per channel (W), radiated by a
  // point link on top of max(0, P⃗·d̂): π × intensity = cluster_intensity_pi(power, d̂, remainder)
  // (vector_transfer.h). Zero for planar elements.
  std::vector<Rgb> source_remainder;
  // 2 × irradiance_bound(hierarchy), which face_irradiance (and the gather) clamp to.
  Rgb irradiance_bound = Rgb::Constant(std::numeric_limits<float>::infinity());
  // Elements whose irradiance the solver's last sweep clamped to irradiance_bound (0 in a sound
  // solution; the solver warns when it is not).
  size_t irradiance_clamped_elements = 0;
};

inline float FcrResult::face_irradiance(uint32_t e, const Vec3f& n, int c) const {
  const float ambient = e < ambient_irradiance.size() ? ambient_irradiance[e][c] : 0.0f;
  const float received = e < front_irradiance.size()
                             ? facerad::face_irradiance(n, front_irradiance[e][c], irradiance[e][c], ambient)
                             : facerad::face_irradiance(n, irradiance[e][c], ambient);
  return std::min(irradiance_bound[c], received);
}

FcrResult solve_face_cluster_radiosity_detailed(const Scene& scene, const ClusterTree& tree, const RayScene& rays,
                                                const FcrOptions& options);

RadiositySolution solve_face_cluster_radiosity(const Scene& scene, const ClusterTree& tree, const RayScene& rays,
                                               const FcrOptions& options);

}  // namespace facerad
