#include "radiosity/face_cluster_radiosity.h"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>

#include "radiosity/hinge_pencil.h"
#include "radiosity/link_budget.h"
#include "radiosity/refinement_oracle.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "scene/log.h"
#include "scene/timer.h"

namespace facerad {

namespace {

constexpr std::array<float, 3> kLuminance = {0.2126f, 0.7152f, 0.0722f};
constexpr int kMaxRaysPerLink = kMaxPointLinkPairs;
// Near-contact occlusion (refinement_oracle.h): a blocker within FcrOptions::
// near_contact_receiver_reach of the receiver's bounding radius of a receiver point counts as
// touching the receiver, and such partly visible links are accepted only once their bound ×
// kNearOcclusionPenalty is below ε.
constexpr float kNearOcclusionPenalty = 8.0f;
// The near-contact probe's visibility sample stream, independent of the link's own (stream 0).
constexpr uint64_t kNearProbeStream = 1;
// A probe that finds every one of at least this many informative pairs open is kept as the
// link's V (decide()), unless the link takes its transfer from its pairs (wants_pairs); any
// other accepted probe is followed by a fresh sample. Why: the probe's V is biased where its rays
// decided the outcome. It splits partly visible samples with a near blocker, so of a
// near-contact link's samples the all-blocked ones (V = 0) are accepted out of proportion: with
// the probe's V for every link, test_fcr_near_contact's lamp room (source reach 1, min area 1e-7)
// had its floor −18.3% and walls −13.1%; +2.9%, +0.7% with a fresh V. An all-open sample is
// accepted whatever the geometry, so keeping it biases a link of visibility V only by
// P(all n open)·(1 − V) = Vⁿ(1 − V) ≤ nⁿ/(n+1)ⁿ⁺¹ of its unoccluded light, always upward: 2.2% at
// n = 16, 8.2% at n = 4 (far links' rays_for). Measured on FcrCurvedReceiver's ring in a furnace
// (penalty 8 / 64; at c998c10 mean −4.4 / −4.1%, worst face 15.7 / 13.1%): keeping every all-open
// probe gave −3.6 / −2.0%, worst face 15.3 / 20.7%; n ≥ 16 −4.5 / −3.9%, 20.7 / 12.4%; n ≥ 16 and
// not for near-field pair links (whose transfer, PointLinkPairs, is the same selected sample's:
// the ring's view of itself past its ripples) −4.3 / −4.0%, 15.6 / 13.0%. Kept probes are most
// probes (Cornell box: 4.19M rays at c998c10, which traced a second sample after each, 2.83M now).
constexpr int kMinKeptProbePairs = 16;
// visibility() redraws a near-field pair link's sample of fewer facing pairs than this at
// kMaxRaysPerLink pairs. Measured on FcrCurvedReceiver's ring (penalty 8 / 64, five seeds of
// link_seed's salt, with the kernel-weighted V and the near-field gain cap): worst face at most
// 20.4 / 16.9% with it, 25.5 / 30.4% without. Redrawing every link's sample did as well on the
// ring and cost the Cornell box +11% solve CPU (+4% this way).
constexpr int kMinFacingPairs = 4;

// Whether the faces of a visibility pair x → y face each other (each in front of the other's
// plane): only such pairs can carry light, so only they are traced (FcrSolver::visibility).
bool faces_each_other(const SurfaceSample& x, const SurfaceSample& y) {
  return pair_cosines(x.normal, y.normal, y.position - x.position).facing();
}

struct Candidate {
  uint32_t source, receiver;
  uint32_t prior;  // index of the accepted link this candidate re-evaluates, or kInvalidIndex
};

// sin α of a normal cone of half-angle α ≤ 90°, infinite beyond: a vector x faces every normal
// of the cone (n·x ≥ 0) iff axis·x ≥ |x| sin α, and none of them iff axis·x ≤ −|x| sin α.
float cone_sin_half_angle(const NormalCone& cone) {
  return cone.cos_half_angle > 0.0f ? std::sqrt(std::max(0.0f, 1.0f - cone.cos_half_angle * cone.cos_half_angle))
                                    : std::numeric_limits<float>::infinity();
}

// What the cancelled part of a vector irradiance sum is worth on average over an element's faces.
// A face of normal n gets max(0, n·x) from a link of irradiance vector x; its mean over the faces
// is μ(x) = (N̄·x + E|n·x|)/2 (N̄ = Σ ρA n / Σ ρA, the ρA-weighted mean normal: reflected power is
// what the remainder feeds). Links x_i summed into x = Σ x_i give μ(x) instead of Σ μ(x_i); the
// linear parts cancel, so the mean that the sum loses is (Σ E|n·x_i| − E|n·x|)/2. E|n·x| is taken
// as κ·sqrt(xᵀ M̄ x) (M̄ = Σ ρA n nᵀ / Σ ρA): κ = √3/2 makes it exact for the isotropic normals of
// a sphere (where it is the former |x|/4: uniform field, opposite lamps), and within −2..+4% for the
// sign-changing projections of a curved patch lit at grazing incidence (normals filling a disc or
// a ring around x's perpendicular: κ 0.85 / 0.90), −13% for two-valued ones (a box edge). The
// former |x|/4 assumed a sphere of normals for every element: for a patch whose normals span a
// cone of 30°, lit at right angles to its axis, it gave 2.3 times the true mean (0.25 vs 0.108),
// this gives 1.07 times.
struct CancellationMetric {
  SymMat3 m;  // κ²/4 · M̄, so that share(x) = κ/2 · sqrt(xᵀ M̄ x)
  static CancellationMetric of(const ElementMoments& moments, int channel) {
    constexpr float kKappaSquaredOver4 = 0.75f / 4.0f;  // κ = √3/2
    const float weight = moments.reflectance_area[channel];
    CancellationMetric c;
    if (weight > 0) c.m = moments.reflectance_moment[channel].scaled(kKappaSquaredOver4 / weight);
    return c;
  }
  float share(const Vec3f& x) const { return std::sqrt(std::max(0.0f, x.dot(m * x))); }
};

// kSplitNearReceiver: the near-contact rule's receiver split, down to its own minimum area.
enum class Action : uint8_t { kAccept, kDrop, kSplitSource, kSplitReceiver, kSplitNearReceiver, kSplitNearSource, kSplitSelf };

struct Decision {
  Action action = Action::kDrop;
  Link link;
};

class FcrSolver {
 public:
  FcrSolver(const Scene& scene, const ClusterTree& tree, const RayScene& rays, const FcrOptions& options)
      : scene_(scene), rays_(rays), options_(options),
        isotropic_(options.cluster_transfer == ClusterTransfer::kIsotropic) {
    ElementHierarchyOptions ho;
    ho.two_sided_twin = options.two_sided_twin;
    ho.min_element_area_m2 = float(options.min_element_area_fraction * scene.mesh.total_area());
    ho.near_contact_min_element_area_m2 = float(options.near_contact_min_element_area_fraction * scene.mesh.total_area());
    h_ = build_element_hierarchy(scene, tree, ho);
    bound_ = kBoundSlack * irradiance_bound(h_);
    grow_state();
  }

  FcrResult run();

 private:
  void grow_state() {
    if (options_.drop_hinge_pairs) hinge_pencils_.grow(h_);
    const size_t n = h_.element_count();
    const size_t old = gathered_.size();
    gathered_.resize(n, zero_channel_vectors());
    total_.resize(n, zero_channel_vectors());
    front_gathered_.resize(n, zero_channel_vectors());
    front_total_.resize(n, zero_channel_vectors());
    power_.resize(n, zero_channel_vectors());
    scalar_power_.resize(n, Rgb::Zero());
    remainder_.resize(n, Rgb::Zero());
    ambient_.resize(n, Rgb::Zero());
    ambient_total_.resize(n, Rgb::Zero());
    estimate_.resize(n, 0.0f);
    for (size_t e = old; e < n; ++e) {
      const uint32_t p = h_.parent[e];
      // A new element inherits its parent's irradiance until the next solve, so the oracle's
      // radiosity estimate for it is the parent's.
      if (p != kInvalidIndex && p < old) {
        total_[e] = total_[p];
        front_total_[e] = front_total_[p];
        ambient_total_[e] = ambient_total_[p];
        estimate_[e] = frontier_estimate(uint32_t(e), total_[e], ambient_total_[e]);
      }
    }
  }

  float reflectance_of(uint32_t e) const {
    const ElementMoments& m = h_.moments[e];
    return m.area_m2 > 0 ? luminance(m.reflectance_area) / m.area_m2 : 0.0f;
  }

  // B̂ of a frontier element: its emission plus ρ times an upper bound of its faces' irradiance
  // (|Ẽ| for a cluster, max(0, n·Ẽ) for a planar element), area-averaged, luminance.
  float frontier_estimate(uint32_t e, const ChannelVectors& irradiance, const Rgb& ambient) const {
    const ElementMoments& m = h_.moments[e];
    if (!(m.area_m2 > 0)) return 0.0f;
    float reflected = 0;
    const bool planar = is_planar(h_.kind[e]);
    const Vec3f n = planar ? h_.face_normal[h_.node[e]] : Vec3f::Zero();
    for (int c = 0; c < 3; ++c) {
      const float e_c = (planar ? std::max(0.0f, n.dot(irradiance[c])) : irradiance[c].norm()) + ambient[c];
      reflected += kLuminance[c] * m.reflectance_area[c] * e_c;
    }
    return (luminance(m.emitted_power_w) + reflected) / m.area_m2;
  }

  // Reflected power the receiver's vector sum may misplace (W, luminance). Ẽ adds the links'
  // vectors before any face clamps max(0, n·Ẽ): light arriving from opposite sides cancels, and
  // the isotropic remainder R (ambient_) gives it back in the mean over the element's faces, but
  // to every face alike: a face that sees only one of the sides gets R where it should get up to
  // about 2R or nothing (a box lit from behind and from the front). The reflected power so placed
  // is Σ_f ρ_f A_f R; about half of it belongs elsewhere, and as much again is missing where it
  // belongs, hence ρA·R. Planar elements never cancel: their links are zero unless they face the
  // receiver's front, so n·Ẽ sums exactly.
  float cancellation_loss(uint32_t e) const {
    if (is_planar(h_.kind[e])) return 0.0f;
    float loss = 0;
    for (int c = 0; c < 3; ++c) loss += kLuminance[c] * h_.moments[e].reflectance_area[c] * ambient_total_[e][c];
    return loss;
  }

  // Σ ρ_f A_f max(0, n_f·Ẽ) of a cluster at the frontier, from its moments only: with
  // max(0, x) = (x + |x|)/2 the signed part is (Σ ρA n)·Ẽ, and the absolute part is bounded by
  // Cauchy–Schwarz, Σ ρA |n·Ẽ| ≤ sqrt(Σ ρA · ẼᵀMẼ): equality for a flat cluster, +15% for a sphere.
  static float frontier_reflected_power(const ElementMoments& m, int ch, const Vec3f& irradiance) {
    const float signed_part = m.reflectance_vector_area[ch].dot(irradiance);
    const float quadratic = irradiance.dot(m.reflectance_moment[ch] * irradiance);
    const float absolute_part = std::sqrt(std::max(0.0f, m.reflectance_area[ch] * quadratic));
    return std::max(0.0f, 0.5f * (signed_part + absolute_part));
  }

  bool is_near(uint32_t s, uint32_t r) const {
    const float d = (h_.centroid[r] - h_.centroid[s]).norm();
    return d < 3.0f * (h_.bounding_radius[s] + h_.bounding_radius[r]);
  }

  int rays_for(uint32_t s, uint32_t r) const {
    const int n = is_near(s, r) ? options_.rays : std::max(1, options_.rays / 4);
    return std::clamp(n, 0, kMaxRaysPerLink);
  }

  // Whether the link s → r takes the near-field transfer from its visibility pairs
  // (vector_transfer.h, PointLinkPairs): a vector point link from a face cluster to a face cluster
  // or a (sub-)triangle, between near ends. Not at volume nodes: they bag whole objects (two rooms
  // across a thin wall, a box and its inward twin), whose pairs measure how well faces couple
  // that may carry none of the node's light (its points are drawn by area below the materialised
  // children), where the point law's sign keeps a dark room exactly dark (Gather.NoLightLeaks…).
  bool wants_pairs(uint32_t s, uint32_t r) const {
    return options_.near_field_point_links && !isotropic_ && h_.kind[s] == ElementKind::kCluster &&
           h_.kind[r] != ElementKind::kVolume && is_near(s, r);
  }

  void sample(uint32_t e, Pcg32& rng, std::span<SurfaceSample> out) const {
    if (is_planar(h_.kind[e])) {
      const auto& t = h_.corners[e];
      sample_triangle(t[0], t[1], t[2], h_.face_normal[h_.node[e]], h_.node[e], rng, out);
      return;
    }
    const uint32_t lo = h_.first_face[e], n = h_.face_total[e];
    sample_triangles_by_area(scene_.mesh, std::span<const uint32_t>(h_.face_order.data() + lo, n),
                             std::span<const double>(h_.face_area_prefix.data() + lo + 1, n), h_.face_area_prefix[lo],
                             rng, out);
  }

  // Fraction of the sample pairs that see each other, each pair weighted by its point-to-point
  // kernel K_i = cosθ_s cosθ_r / (π r² + A_s/N²): V = Σ K_i v_i / Σ K_i, the share of the link's
  // unoccluded ∫∫ G that arrives. The plain mean of v_i is that only while G and v are
  // uncorrelated, and near contact they are not: once the splits resolve a lamp's housing, its
  // open pairs are the near-normal ones that carry most of the light (classroom lamps' final
  // links, V from 128 pairs: plain 3.124 W, weighted 3.180 W, Monte Carlo escape 3.219 W). K_i
  // is pair_kernel's, the near-field transfer's own (vector_transfer.h). Pairs where either end's face
  // turns away from the other point carry no light in any model, so they say nothing about
  // occlusion and are skipped (otherwise a curved cluster would count its own back as a blocker,
  // on top of the vector model's projected area). A near-field pair link (`pairs`) whose sample
  // has fewer than kMinFacingPairs facing pairs (curved clusters, most of whose faces turn away
  // from each other) would take its whole transfer from one or two pairs, so its sample is
  // redrawn at kMaxRaysPerLink pairs before any ray is traced (only facing pairs are traced). The
  // choice depends on the geometry alone, not on any ray's answer, so it biases nothing.
  // rays_cast: adds the segments traced; near_rays: the near-end tests.
  // near_blocked (optional): counts the blocked pairs whose blocker lies within
  // near_contact_receiver_reach × R_r of the receiver's point (visibility.h, blocked_near_end).
  // near_blocked_source (optional): the same at the source's end (near_contact_source_reach × R_s).
  // Both are counted only when some pair is open: decide() splits on them only when 0 < V < 1,
  // so a sample that came out all blocked would trace them for nothing.
  // pairs (optional): the pairs' kernel sums for the near-field point-link gain (make_link).
  float visibility(uint32_t s, uint32_t r, int count, size_t& rays_cast, size_t& near_rays,
                   int* near_blocked = nullptr, int* near_blocked_source = nullptr, PointLinkPairs* pairs = nullptr,
                   uint64_t stream = 0) const {
    if (count <= 0) return 1.0f;
    std::array<SurfaceSample, kMaxRaysPerLink> a, b;
    Pcg32 rng(link_seed(s, r, options_.link_seed_salt), stream);
    // The source's points by power where its children know it (visibility.h,
    // sample_element_by_power: near-contact sources are bright where they are hidden).
    sample_element_by_power(h_, estimate_, s, rng, std::span<SurfaceSample>(a.data(), count));
    sample(r, rng, std::span<SurfaceSample>(b.data(), count));
    if (pairs && count < kMaxRaysPerLink) {
      int facing = 0;
      for (int i = 0; i < count; ++i) facing += faces_each_other(a[i], b[i]) ? 1 : 0;
      if (facing < kMinFacingPairs) {
        count = kMaxRaysPerLink;
        sample_element_by_power(h_, estimate_, s, rng, std::span<SurfaceSample>(a.data(), count));
        sample(r, rng, std::span<SurfaceSample>(b.data(), count));
      }
    }
    int informative = 0, visible = 0;
    double kernel_sum = 0, kernel_open = 0;  // Σ K_i, Σ K_i v_i over the informative pairs
    std::array<uint8_t, kMaxRaysPerLink> blocked;  // the blocked pairs, for the near-end tests
    int blocked_count = 0;
    const float sample_area = PointLinkPairs::regularization_area(h_.moments[s].area_m2, count);
    for (int i = 0; i < count; ++i) {
      // faces_each_other's test, whose cosines give the kernel too (no second facing test).
      const Vec3f d = b[i].position - a[i].position;
      const PairCosines cosines = pair_cosines(a[i].normal, b[i].normal, d);
      if (!cosines.facing()) {
        if (pairs) pairs->add(a[i].position, a[i].normal, b[i].position, b[i].normal, 0.0, 0.0, sample_area);
        continue;
      }
      ++informative;
      const bool open = segment_unoccluded(rays_, a[i], b[i]);
      const double kernel = facing_pair_kernel(cosines, d, sample_area);
      if (pairs) pairs->add(a[i].position, a[i].normal, b[i].position, b[i].normal, open ? kernel : 0.0, kernel, sample_area);
      visible += open ? 1 : 0;
      kernel_sum += kernel;
      kernel_open += open ? kernel : 0.0;
      if (!open) blocked[blocked_count++] = uint8_t(i);
    }
    rays_cast += size_t(informative);
    if (visible > 0)
      for (int k = 0; k < blocked_count; ++k) {
        const int i = blocked[k];
        if (near_blocked) {
          ++near_rays;
          *near_blocked += blocked_near_end(rays_, a[i], b[i], near_reach_ * h_.bounding_radius[r]) ? 1 : 0;
        }
        if (near_blocked_source) {
          ++near_rays;
          *near_blocked_source += blocked_near_end(rays_, b[i], a[i], near_source_reach_ * h_.bounding_radius[s]) ? 1 : 0;
        }
      }
    // No facing pair at all (informative == 0): the sample says nothing about occlusion, and V = 1
    // (the model's transfer) is the better guess than 0. Near-field pair links get no light from
    // such a sample anyway (make_link: gain 0); for the rest, V = 0 here darkened
    // FcrCurvedReceiver's ring (worst face of the salts' mean B 12.7 / 10.8% → 20.0 / 21.7%; 15.5
    // / 17.0% when first redrawn at kMaxRaysPerLink pairs) and the classroom's ventilation grilles
    // (verluchtinggrijs −8.6 → −9.9%, 8192-spp reference), and lifted no judged classroom surface
    // beyond the link seeds' noise: the lamp housings' 2 mm double walls it closes take 0.027 W of
    // the classroom's 14.9 W reflected (abf336d, ε 3e-4).
    if (informative == 0 || visible == informative) return 1.0f;
    if (visible == 0) return 0.0f;
    // Strictly inside (0, 1), as the plain fraction is: decide() tells partly visible links apart.
    if (kernel_sum > 0) return std::clamp(float(kernel_open / kernel_sum), 0x1p-24f, 0x1.fffffep-1f);
    return float(visible) / float(informative);
  }

  Decision accept(const Candidate& c, FcrVisibilityRays& rays) const {
    Decision d;
    if (c.prior != kInvalidIndex) {
      d.action = Action::kAccept;
      d.link = previous_[c.prior];
      return d;
    }
    // A link that carries nothing (all probe rays blocked, or facing away at this level) is
    // still accepted, as a dormant link: it is re-evaluated in later rounds at a smaller ε, where
    // its children may well carry light. Dropping it for good would bias the solution low (a
    // coarse link with few rays is often V = 0 by chance).
    // Its light is not lost to the solution: V is a sampled fraction (kernel-weighted, a ratio
    // estimator), so the partly open samples carry what the V = 0 ones miss. Corridor, ε 2e-4, 16
    // rays, every link re-sampled by 64 fresh rays (another stream, same transfer): the non-null
    // V = 0 links would give the floor 29.8 (1.1% of its 2619), the live links' own V gives it 25.6
    // more than the fresh V: +0.2% net (−0.3 / +0.3% at ε 3e-4 / 1.5e-4, 0.0% at 64 rays). Reviving
    // them in the solver would count that light twice; the final gather, which re-traces links
    // with fresh rays, must trace them too (run() hands them on in FcrResult::links).
    PointLinkPairs pairs;
    const bool near_field = wants_pairs(c.source, c.receiver);
    const float v = visibility(c.source, c.receiver, rays_for(c.source, c.receiver), rays.link, rays.near_end, nullptr,
                               nullptr, near_field ? &pairs : nullptr);
    d.link = make_link(h_, c.source, c.receiver, v, near_field ? &pairs : nullptr);
    d.action = Action::kAccept;
    return d;
  }

  Decision decide(const Candidate& c, float epsilon, FcrVisibilityRays& rays) const {
    Decision d;
    const uint32_t s = c.source, r = c.receiver;
    // Faces on one hinge that cannot face each other across it exchange nothing, exactly, in this
    // pair and in every pair of their descendants (hinge_pencil.h): drop it, self-links included.
    if (options_.drop_hinge_pairs && hinge_pencils_.exchange_nothing(h_, s, r)) {
      d.action = Action::kDrop;
      return d;
    }
    if (s == r) {
      // A planar element cannot see itself; a cluster splits into its children's pairs while
      // the light its faces exchange could exceed ε, and is kept as a dormant self-link below
      // that (re-examined at the next ε; refinement_oracle.h, self_link_power_bound).
      if (is_planar(h_.kind[s])) {
        d.action = Action::kDrop;
      } else if (self_link_power_bound(h_, s, estimate_[s], reflectance_of(s)) <= epsilon) {
        d.action = Action::kAccept;
        d.link = c.prior != kInvalidIndex ? previous_[c.prior] : Link{s, s, LinkKind::kPoint, false, Vec3f::Zero(), 0.0f, 0.0f};
      } else {
        d.action = Action::kSplitSelf;
      }
      return d;
    }
    // Exactly nothing now or in any descendant pair (refinement_oracle.h): not worth a dormant
    // link, let alone a split.
    if (planar_pair_exchanges_nothing(h_, s, r)) {
      d.action = Action::kDrop;
      return d;
    }
    float bound = link_power_bound(h_, s, r, estimate_[s], reflectance_of(r));
    // An exact link's error is a small fraction of the power it carries; an inexact one (faces
    // turning away, see refinement_oracle.h) may lose all of it: weigh it accordingly.
    if (!link_is_vector_exact(h_, s, r)) {
      bound *= float(options_.inexact_link_penalty);
      // A folded cluster (low flatness |N|/A: a closed object, a chair, a lamp and its twin)
      // gets the same finite bound: A_up counts every face as if it faced the other end, so the
      // bound covers all the power such a link could carry even if the vector model lost it, and
      // a folded source's cancelled power is radiated anyway by its isotropic remainder
      // (remainder_). An infinite bound instead ("never link a folded cluster") refined every
      // pair of furniture objects down to their flat parts: the classroom's 631 objects gave
      // 11.8M links, 239 s of refinement and 9.1 GB at --error 1e-2 (25k links, 2 s after).
    }
    // A folded SOURCE (FcrOptions::folded_source_penalty) radiates most of its power through the
    // isotropic remainder, which is right for a closed shell but not for the two sheets of a
    // two-sided lamp bagged in one node (P⃗ = 0: it sends half its light sideways, where the real
    // sheets send none). That error has one sign for every link out of such a source, so it adds
    // up instead of averaging out: split the source while its bound × the penalty exceeds ε.
    if (bound <= epsilon && bound * float(options_.folded_source_penalty) > epsilon && source_is_folded(s) &&
        h_.can_split(s)) {
      d.action = Action::kSplitSource;
      return d;
    }
    // A link into a curved receiver that other links light from other sides: its part of the
    // vector sum may cancel (cancellation_loss); split the receiver while that loss exceeds
    // ε / cancellation_split_divisor (face_cluster_radiosity.h).
    if (bound <= epsilon && !is_planar(h_.kind[r]) && h_.can_split(r) &&
        cancellation_loss(r) > epsilon / float(options_.cancellation_split_divisor) &&
        !receiver_faces_source(h_, s, r)) {
      d.action = Action::kSplitReceiver;
      return d;
    }
    if (bound <= epsilon) {
      // Near-contact occlusion at the receiver (refinement_oracle.h): a partly visible link whose
      // blocker touches the receiver splits the receiver while its bound × the penalty exceeds ε.
      const bool split_r = h_.can_split_near_contact(r), split_s = near_source_ && h_.can_split_near_contact(s);
      if (bound * kNearOcclusionPenalty > epsilon && (split_r || split_s)) {
        int near_blocked = 0, near_blocked_source = 0;
        const bool prior = c.prior != kInvalidIndex;
        const float known = prior ? previous_[c.prior].visibility : -1.0f;
        float v = known;
        size_t probe_rays = 0;
        if (!prior || (known > 0.0f && known < 1.0f))
          v = visibility(s, r, rays_for(s, r), probe_rays, rays.near_end, split_r ? &near_blocked : nullptr,
                         split_s ? &near_blocked_source : nullptr, nullptr, kNearProbeStream);
        if (v > 0.0f && v < 1.0f && (near_blocked > 0 || near_blocked_source > 0)) {
          rays.probe += probe_rays;
          d.action = near_blocked >= near_blocked_source ? Action::kSplitNearReceiver : Action::kSplitNearSource;
          return d;
        }
        // The link's V: the probe's own sample when all of at least kMinKeptProbePairs informative
        // pairs came out open, else accept()'s fresh one (stream 0). See kMinKeptProbePairs.
        // (A near-field pair link never keeps it: its transfer comes from accept()'s own pairs.)
        if (!prior && v == 1.0f && probe_rays >= size_t(kMinKeptProbePairs) && !wants_pairs(s, r)) {
          rays.link += probe_rays;
          d.link = make_link(h_, s, r, v, nullptr);
          d.action = Action::kAccept;
        } else {
          rays.probe += probe_rays;
          d = accept(c, rays);
        }
        return d;
      }
      return accept(c, rays);
    }
    const SplitChoice choice = choose_split(h_, s, r);
    if (choice == SplitChoice::kNone) return accept(c, rays);
    // No occlusion probe before splitting: with the few informative pairs a coarse, curved pair
    // has, V = 0 by chance is likely, and dropping such a link would lose all its children's
    // light. Occluded pairs are split until their bound is below ε and dropped only then.
    d.action = choice == SplitChoice::kSource ? Action::kSplitSource : Action::kSplitReceiver;
    return d;
  }

  // More than half of s's power (luminance) in its isotropic remainder (S − |P⃗|)/4 × 4, or more
  // than a tenth for a pure lamp (emits, reflects nothing): a folded source
  // (FcrOptions::folded_source_penalty). Known from the first solve on; planar: never. Why a tenth
  // for lamps: the remainder radiates uniformly what a curved cluster's faces send in particular
  // directions, so a part of a closed convex lamp (the hospital's 3.5 cm octahedron bulbs: 42% of
  // a half's power in the remainder) lit a wall 0.2-0.5 m away +6.3..+6.9% (now +2.0..+2.6%, exact
  // by Lambert's formula: test_fcr_convex_lamp.cpp; the hospital's walls and ceiling +2.8 / +4.4%
  // -> +0.6 / +0.9%), and direct light is where such an error does not average out. Why pure:
  // a tenth for every source took the classroom's lichtgrijsblauw from −1.9% to −4.9% (8192-spp
  // reference), and for sources that mostly emit (lamp and reflector in one node) the hospital's
  // solve diverged at ε 1e-4; a pure lamp's links carry emission only, no feedback.
  static constexpr float kFoldedRemainderShare = 0.5f, kFoldedLampRemainderShare = 0.1f;
  bool source_is_folded(uint32_t s) const {
    if (is_planar(h_.kind[s])) return false;
    float scalar = 0, remainder = 0;
    for (int c = 0; c < 3; ++c) scalar += kLuminance[c] * scalar_power_[s][c], remainder += kLuminance[c] * remainder_[s][c];
    const ElementMoments& m = h_.moments[s];
    const bool lamp = luminance(m.reflectance_area) == 0.0f && luminance(m.emitted_power_w) > 0.0f;
    return scalar > 0 && 4.0f * remainder > (lamp ? kFoldedLampRemainderShare : kFoldedRemainderShare) * scalar;
  }

  struct RoundRecord {
    size_t links = 0, elements = 0, rays = 0, iterations = 0;
    FcrVisibilityRays by_cause;  // rays, by what they were traced for
    double epsilon_w = 0, reflected_power = 0, refine_seconds = 0, solve_seconds = 0;
    bool refined = false;
    bool link_cap_hit = false;  // this round stopped splitting at link_cap_
  };

  // True when the links accepted so far, plus this level's accepts, plus the candidates its splits
  // would create, exceed link_cap_. A split element not materialised yet counts as 4 children
  // (a triangle's; cluster and volume nodes have 2), a self-split as 4² pairs.
  bool would_exceed_link_cap(const std::vector<Decision>& decisions, size_t accepted) const {
    size_t total = accepted;
    for (const Decision& d : decisions) {
      switch (d.action) {
        case Action::kAccept: total += 1; break;
        case Action::kDrop: break;
        case Action::kSplitSelf: total += 16; break;
        default: total += 4; break;
      }
    }
    return total > link_cap_;
  }

  // accept() for a candidate the oracle wanted split, at the link cap. A self-link is kept as
  // the dormant self-link the oracle keeps below ε (it carries nothing: a cluster's own exchange
  // is what the cap gives up).
  Decision accept_at_cap(const Candidate& c, FcrVisibilityRays& rays) const {
    if (c.source != c.receiver) return accept(c, rays);
    Decision d;
    d.action = Action::kAccept;
    d.link = c.prior != kInvalidIndex ? previous_[c.prior] : Link{c.source, c.source, LinkKind::kPoint, false, Vec3f::Zero(), 0.0f, 0.0f};
    return d;
  }

  bool refine(float epsilon, bool first, RoundRecord& record);
  size_t solve(double& reflected_power);
  void pull(double& reflected_power);
  void final_push(RadiositySolution& solution) const;

  const Scene& scene_;
  const RayScene& rays_;
  FcrOptions options_;
  bool isotropic_ = false;  // options_.cluster_transfer == kIsotropic
  // Near-contact occlusion reach at each end (FcrOptions), in bounding radii; 0 at the source: off.
  float near_reach_ = float(options_.near_contact_receiver_reach);
  float near_source_reach_ = float(options_.near_contact_source_reach);
  bool near_source_ = near_source_reach_ > 0.0f;
  ElementHierarchy h_;
  HingePencils hinge_pencils_;  // per element, grown with h_ (options_.drop_hinge_pairs)
  std::vector<Link> links_;    // links that carry light (gathered)
  std::vector<Link> dormant_;  // accepted links that carry nothing at present (V = 0 or facing away)
  std::vector<Link> previous_;  // links_ + dormant_ of the last round, while refining
  // refine()'s work lists, kept between rounds (see there).
  std::vector<Candidate> candidates_, next_candidates_;
  std::vector<Decision> decisions_;
  std::vector<Link> accepted_;
  std::vector<uint32_t> receiver_starts_;  // CSR over links_ grouped by receiver
  std::vector<ChannelVectors> gathered_, total_, power_;
  // The front part of gathered_ / total_: links that face every face of the element they arrive
  // at (see solve()); total_ − front_total_ is the part that may cancel.
  std::vector<ChannelVectors> front_gathered_, front_total_;
  // S = Σ B_f A_f per element (W): what an isotropic cluster radiates, and what the vector
  // transfer's source-side remainder (S − |P⃗|)/4 is taken from.
  std::vector<Rgb> scalar_power_;
  // The source-side isotropic remainder (S − |P⃗|)/4 per channel (vector_transfer.h,
  // cluster_intensity_pi): what a folded cluster's P⃗ cancels, radiated uniformly by its point
  // links. Zero for planar elements and for the isotropic transfer (which radiates S/4 anyway).
  std::vector<Rgb> remainder_;
  void set_remainder(uint32_t e) {
    if (isotropic_ || is_planar(h_.kind[e])) return;
    for (int ch = 0; ch < 3; ++ch) remainder_[e][ch] = source_remainder(scalar_power_[e][ch], power_[e][ch]);
  }
  // The cancelled irradiance's isotropic remainder (W/m², per channel), added to every face's
  // clamped irradiance: at a non-planar receiver Σ share(Ẽ_link) − share(Σ Ẽ_link) over the links
  // that do not face all its faces (CancellationMetric: the mean over its faces of what the sum
  // cancels; the links that face every face sum exactly and are kept apart, front_gathered_),
  // and on the push share(G_p) + share(G_c) − share(G_p + G_c) where the parent's and the child's
  // non-front parts meet. It restores the mean exactly for a sphere (a uniform field: Ẽ = 0, every
  // face π·L; two opposite lamps: Ẽ = 0, mean E/2) and is 0 for links that all come from one
  // direction. What it cannot restore (which face gets the light) is the cancellation split's job.
  std::vector<Rgb> ambient_, ambient_total_;
  std::vector<float> estimate_;
  size_t rays_total_ = 0;
  FcrVisibilityRays rays_by_cause_;
  // What the sweeps, the final push and every display clamp a face's irradiance to (W/m²): twice
  // irradiance_bound(h_). Not the bound itself: in a furnace the exact irradiance IS the bound, and
  // the estimates of single elements scatter around it while their push–pull means stay exact (the
  // furnace cube: leaves within 0.4%, yet 1 of its 14k elements above 1.5 × the bound; clamping at
  // 1× cut the sub-triangles above it and none below, and the triangles' means fell 1.2% short).
  // So the clamp never touches a sound solution, and it keeps one whose links over-count (the
  // link cap's unsplit links between overlapping elements) within twice the physical bound.
  static constexpr float kBoundSlack = 2.0f;
  Rgb bound_;
  size_t clamped_ = 0;  // elements the last pull() clamped to bound_
  size_t link_cap_ = options_.max_links > 0 ? options_.max_links : refinement_link_cap(scene_.mesh.triangle_count());
  double emitted_luminance_ = 0;  // luminance(scene_.emitted_power()), set by run()
};

bool FcrSolver::refine(float epsilon, bool first, RoundRecord& record) {
  // The round's work lists are members reused from round to round: at millions of links, fresh
  // vectors each round cost more in first-touch page faults than the decisions themselves
  // (museum 30k: 21% of the run in the kernel's page-fault path).
  std::vector<Candidate>& candidates = candidates_;
  std::vector<Candidate>& next = next_candidates_;
  std::vector<Decision>& decisions = decisions_;
  std::vector<Link>& accepted = accepted_;
  candidates.clear();
  if (first) {
    candidates.push_back({0, 0, kInvalidIndex});
  } else {
    previous_.swap(links_);  // links_ is rebuilt from `accepted` below
    previous_.insert(previous_.end(), dormant_.begin(), dormant_.end());
    candidates.resize(previous_.size());
    tbb::parallel_for(size_t(0), previous_.size(), [&](size_t i) {
      candidates[i] = {previous_[i].source, previous_[i].receiver, uint32_t(i)};
    });
  }
  accepted.clear();
  accepted.reserve(previous_.size());
  bool refined = false;
  while (!candidates.empty()) {
    decisions.resize(candidates.size());  // every entry is overwritten by decide()
    tbb::combinable<FcrVisibilityRays> rays_cast;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
      FcrVisibilityRays& local = rays_cast.local();
      for (size_t i = range.begin(); i != range.end(); ++i) decisions[i] = decide(candidates[i], epsilon, local);
    });
    rays_cast.combine_each([&](const FcrVisibilityRays& x) { record.by_cause += x; });
    if (would_exceed_link_cap(decisions, accepted.size())) {
      // The link cap (link_budget.h, refinement_link_cap): split nothing more this round, accept
      // every candidate as it is (a new one with its visibility; an old one as it was).
      record.link_cap_hit = true;
      tbb::combinable<FcrVisibilityRays> cap_rays;
      tbb::parallel_for(tbb::blocked_range<size_t>(0, candidates.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
        FcrVisibilityRays& local = cap_rays.local();
        for (size_t i = range.begin(); i != range.end(); ++i) {
          const Action a = decisions[i].action;
          if (a != Action::kAccept && a != Action::kDrop) decisions[i] = accept_at_cap(candidates[i], local);
        }
      });
      cap_rays.combine_each([&](const FcrVisibilityRays& x) { record.by_cause += x; });
    }
    // Serial, in candidate order: element ids (and so the per-link seeds) are reproducible.
    next.clear();
    for (size_t i = 0; i < candidates.size(); ++i) {
      const Candidate& c = candidates[i];
      const Decision& d = decisions[i];
      switch (d.action) {
        case Action::kAccept:
          accepted.push_back(d.link);
          break;
        case Action::kDrop:
          break;
        case Action::kSplitSource:
        case Action::kSplitReceiver:
        case Action::kSplitNearReceiver:
        case Action::kSplitNearSource:
        case Action::kSplitSelf: {
          const bool near = d.action == Action::kSplitNearReceiver;
          const bool near_source = d.action == Action::kSplitNearSource;
          const uint32_t e = d.action == Action::kSplitReceiver || near ? c.receiver : c.source;
          if (!h_.materialize_children(e, near || near_source)) {  // cannot happen (the oracle checked), but never lose the link
            Decision a = accept(c, record.by_cause);
            if (a.action == Action::kAccept) accepted.push_back(a.link);
            break;
          }
          refined = true;
          const uint32_t first_child = h_.first_child[e], count = h_.child_count[e];
          for (uint32_t k = 0; k < count; ++k) {
            const uint32_t ck = first_child + k;
            if (d.action == Action::kSplitSource || near_source) {
              next.push_back({ck, c.receiver, kInvalidIndex});
            } else if (d.action == Action::kSplitReceiver || near) {
              next.push_back({c.source, ck, kInvalidIndex});
            } else {
              for (uint32_t j = 0; j < count; ++j) next.push_back({ck, first_child + j, kInvalidIndex});
            }
          }
          break;
        }
      }
    }
    grow_state();
    candidates.swap(next);
    check_link_budget(options_.memory_budget, previous_.size() + accepted.size() + candidates.size(), h_.element_count());
  }
  tbb::parallel_sort(accepted.begin(), accepted.end(), [](const Link& a, const Link& b) {
    return a.receiver != b.receiver ? a.receiver < b.receiver : a.source < b.source;
  });
  links_.clear();
  dormant_.clear();
  for (const Link& link : accepted) {
    const bool carries = link.visibility > 0.0f && !is_null_link(link);
    (carries ? links_ : dormant_).push_back(link);
  }
  previous_.clear();
  record.rays = record.by_cause.total();
  receiver_starts_.clear();
  for (size_t i = 0; i < links_.size(); ++i)
    if (i == 0 || links_[i].receiver != links_[i - 1].receiver) receiver_starts_.push_back(uint32_t(i));
  receiver_starts_.push_back(uint32_t(links_.size()));
  return refined;
}

// Pull: P⃗ of a node is the sum of its children's; at the frontier P⃗ = Pᵉ + M·Ẽ (a planar
// element uses its exact one-sided B = Eᵉ + ρ·max(0, n·Ẽ)). Ids grow from parent to child, so a
// reverse sweep sees every child before its parent.
void FcrSolver::pull(double& reflected_power) {
  reflected_power = 0;
  clamped_ = 0;
  for (size_t i = h_.element_count(); i-- > 0;) {
    const uint32_t e = uint32_t(i);
    const ElementMoments& m = h_.moments[e];
    if (h_.has_children(e)) {
      ChannelVectors p = zero_channel_vectors();
      Rgb scalar = Rgb::Zero();
      float weighted = 0;
      for (uint32_t k = 0; k < h_.child_count[e]; ++k) {
        const uint32_t c = h_.first_child[e] + k;
        for (int ch = 0; ch < 3; ++ch) p[ch] += power_[c][ch];
        scalar += scalar_power_[c];
        weighted += estimate_[c] * h_.moments[c].area_m2;
      }
      power_[e] = p;
      scalar_power_[e] = scalar;
      set_remainder(e);
      estimate_[e] = m.area_m2 > 0 ? weighted / m.area_m2 : 0.0f;
      continue;
    }
    const ChannelVectors& irradiance = total_[e];
    const ChannelVectors& front = front_total_[e];
    const Rgb& ambient = ambient_total_[e];
    if (is_planar(h_.kind[e])) {
      const Vec3f& n = h_.face_normal[h_.node[e]];
      bool clamped = false;
      for (int ch = 0; ch < 3; ++ch) {
        float received = face_irradiance(n, front[ch], irradiance[ch], ambient[ch]);
        if (received > bound_[ch]) received = bound_[ch], clamped = true;
        const float reflected = m.reflectance_area[ch] * received;
        power_[e][ch] = m.emitted_power_vector[ch] + reflected * n;
        scalar_power_[e][ch] = m.emitted_power_w[ch] + reflected;
        reflected_power += kLuminance[ch] * reflected;
      }
      clamped_ += clamped;
    } else {
      bool clamped = false;
      for (int ch = 0; ch < 3; ++ch) {
        // The front part is non-negative on every face, so its reflected power is exactly
        // (Σ ρA n)·Ẽ_front; only the rest needs the clamped estimate.
        float reflected = std::max(0.0f, m.reflectance_vector_area[ch].dot(front[ch])) +
                                frontier_reflected_power(m, ch, irradiance[ch] - front[ch]) +
                                ambient[ch] * m.reflectance_area[ch];
        // No face receives more than bound_ (see there), so Σ ρA·bound_ caps what the
        // element reflects.
        // (A black cluster reflects nothing: 0, not 0 · ∞ = NaN where max ρ = 1 leaves bound_ infinite,
        // which made the reflected power NaN and every solve run all max_iterations sweeps.)
        const float most = m.reflectance_area[ch] > 0.0f ? m.reflectance_area[ch] * bound_[ch] : 0.0f;
        if (reflected > most) reflected = most, clamped = true;
        // M·Ẽ = Σ ρA n (n·Ẽ) counts a face turned away from Ẽ (n·Ẽ < 0) as if it reflected
        // toward Ẽ: two back-to-back faces give twice the front face's P⃗. No set of faces can
        // radiate a power vector longer than its scalar power, so the reflected part is scaled
        // down to |P⃗_refl| ≤ S_refl (which makes that example exact). Without this a folded
        // frontier cluster amplifies the light it receives and the solve diverges.
        Vec3f reflected_vector = m.reflectance_moment[ch] * irradiance[ch] + ambient[ch] * m.reflectance_vector_area[ch];
        const float length = reflected_vector.norm();
        if (length > reflected) reflected_vector *= reflected / length;
        power_[e][ch] = m.emitted_power_vector[ch] + reflected_vector;
        scalar_power_[e][ch] = m.emitted_power_w[ch] + reflected;
        if (!isotropic_) {
          reflected_power += kLuminance[ch] * std::min(most, m.reflectance_vector_area[ch].dot(irradiance[ch]) +
                                                                   ambient[ch] * m.reflectance_area[ch]);
          continue;
        }
        reflected_power += kLuminance[ch] * reflected;
      }
      clamped_ += clamped;
      set_remainder(e);
    }
    estimate_[e] = frontier_estimate(e, irradiance, ambient);
  }
}

// Jacobi sweeps of gather → push → pull until the reflected power settles. Returns the sweeps.
size_t FcrSolver::solve(double& reflected_power) {
  const size_t n = h_.element_count();
  double previous = -1;
  size_t sweep = 0;
  for (; sweep < size_t(std::max(1, options_.max_iterations)); ++sweep) {
    tbb::parallel_for(size_t(0), n, [&](size_t e) {
      gathered_[e] = zero_channel_vectors();
      front_gathered_[e] = zero_channel_vectors();
      ambient_[e] = Rgb::Zero();
    });
    const size_t groups = receiver_starts_.size() - 1;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, groups, 16), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t g = range.begin(); g != range.end(); ++g) {
        const uint32_t lo = receiver_starts_[g], hi = receiver_starts_[g + 1];
        ChannelVectors sum = zero_channel_vectors();
        const uint32_t r = links_[lo].receiver;
        const bool planar = is_planar(h_.kind[r]);
        // Σ |Ẽ_link| per channel over the links that can cancel (non-planar receivers only), plus
        // |Σ Ẽ_link| of those that cannot: a link whose Ẽ lies in the front half-space of every
        // face of r (its direction within 90° − α of the normal cone's axis) adds n·Ẽ_link ≥ 0 at
        // every face, so such links sum exactly as vectors and leave no remainder. (Counting them
        // as |Ẽ_link| gave a flat wall cluster lit from its whole hemisphere a remainder of
        // (2π − π)L/4: the museum's room +16% in a furnace at 100k triangles, where links stop at
        // wall clusters instead of triangles, −4% with this rule.)
        Rgb shares = Rgb::Zero();  // Σ share(x_link) over the links that may cancel
        ChannelVectors front_sum = zero_channel_vectors();
        const NormalCone& cone = h_.cone[r];
        const float sin_half_angle = cone_sin_half_angle(cone);
        std::array<CancellationMetric, 3> metric;
        if (!planar)
          for (int c = 0; c < 3; ++c) metric[c] = CancellationMetric::of(h_.moments[r], c);
        for (uint32_t i = lo; i < hi; ++i) {
          const Link& link = links_[i];
          const uint32_t s = link.source;
          const Vec3f normal = is_planar(h_.kind[s]) ? h_.face_normal[h_.node[s]] : Vec3f::Zero();
          ChannelVectors one = zero_channel_vectors();
          if (isotropic_ && link.kind == LinkKind::kPoint)
            gather_isotropic_link(link, scalar_power_[s], one);
          else
            gather_link(link, power_[s], h_.moments[s].area_m2, normal, remainder_[s], one);
          for (int c = 0; c < 3; ++c) sum[c] += one[c];
          if (!planar)
            for (int c = 0; c < 3; ++c) {
              if (cone.axis.dot(one[c]) >= one[c].norm() * sin_half_angle)
                front_sum[c] += one[c];
              else
                shares[c] += metric[c].share(one[c]);
            }
        }
        gathered_[r] = sum;
        // A planar receiver's links all face it (make_link), so all of them are front.
        front_gathered_[r] = planar ? sum : front_sum;
        if (!planar)
          for (int c = 0; c < 3; ++c) ambient_[r][c] = std::max(0.0f, shares[c] - metric[c].share(sum[c] - front_sum[c]));
      }
    });
    // Push: ids grow from parent to child. The front part adds exactly (non-negative on every
    // face below: a child's normals lie in its parent's cone). The parent's other part
    // G_p = Ẽ_p − Ẽ_front,p is classified against the child's narrower cone: facing all its faces
    // it becomes front; facing none of them it lights none of them and is dropped; otherwise G_p
    // and the child's own G_c are summed and what the sum cancels comes back as the remainder
    // share(G_p) + share(G_c) − share(G_p + G_c), as for the links at one element. Summing
    // everything as one Ẽ instead (max(0, n·(Ẽ_p + Ẽ_c)) ≤ max(0, n·Ẽ_p) + max(0, n·Ẽ_c), with no
    // remainder across levels) lost light the finer the links got: the museum's ring alone in its
    // room as a furnace (exact B = 2) was −6.7% at inexact_link_penalty 8 and −12.9% at 1000,
    // where clamping each of the same links on its own gives −1.6% at 1000; with this push (and
    // CancellationMetric) −6.0% at 8, −4.0% at 100, −3.4% at 1000.
    for (size_t e = 0; e < n; ++e) {
      const uint32_t p = h_.parent[e];
      total_[e] = gathered_[e];
      front_total_[e] = front_gathered_[e];
      ambient_total_[e] = ambient_[e];
      if (p != kInvalidIndex) {
        const NormalCone& cone = h_.cone[e];
        const float sin_half_angle = cone_sin_half_angle(cone);
        for (int c = 0; c < 3; ++c) {
          Vec3f front = front_gathered_[e][c] + front_total_[p][c];
          Vec3f rest = gathered_[e][c] - front_gathered_[e][c];
          const Vec3f inherited = total_[p][c] - front_total_[p][c];
          const float length = inherited.norm();
          const float along = cone.axis.dot(inherited);
          if (along >= length * sin_half_angle) {
            front += inherited;
          } else if (along > -length * sin_half_angle) {
            const Vec3f sum = rest + inherited;
            const CancellationMetric metric = CancellationMetric::of(h_.moments[e], c);
            ambient_total_[e][c] += std::max(0.0f, metric.share(inherited) + metric.share(rest) - metric.share(sum));
            rest = sum;
          }
          front_total_[e][c] = front;
          total_[e][c] = front + rest;
        }
        ambient_total_[e] += ambient_total_[p];
      }
    }
    pull(reflected_power);
    const double change = std::abs(reflected_power - previous);
    // Relative to the larger of the reflected and the emitted power: where the surfaces reflect
    // far less than they emit, the clamps of the vector model (max(0, n·Ẽ), |P⃗| ≤ S) can leave
    // the Jacobi sweeps in a limit cycle that never settles to 1e-5 of the reflected power alone
    // (reflective book of 10^5 pages: reflected 40 ± 0.3 W of 2.9e5 emitted, 1000 sweeps, 115 s),
    // while its image moves by < 1e-5 of what it shows. Unchanged wherever reflected ≥ emitted.
    if (sweep > 0 && change <= options_.tolerance * std::max({reflected_power, emitted_luminance_, 1e-30})) {
      ++sweep;
      break;
    }
    if (reflected_power == 0 && previous == 0) {
      ++sweep;
      break;
    }
    previous = reflected_power;
  }
  return sweep;
}

// Push Ẽ to every face once: B = Eᵉ + ρ·max(0, n·Ẽ) (one-sided), a triangle with sub-triangles
// takes the area-weighted mean of its leaves (which preserves its power B·A exactly).
void FcrSolver::final_push(RadiositySolution& solution) const {
  const size_t nf = scene_.mesh.triangle_count();
  solution.radiosity.assign(nf, Rgb::Zero());
  solution.radiosity_back.assign(nf, Rgb::Zero());
  auto face_radiosity = [&](uint32_t f, uint32_t e) {
    Rgb b = h_.face_emitted_radiosity[f];
    const Vec3f& n = h_.face_normal[f];
    for (int c = 0; c < 3; ++c)
      b[c] += h_.face_reflectance[f][c] *
              std::min(bound_[c], face_irradiance(n, front_total_[e][c], total_[e][c], ambient_total_[e][c]));
    return b;
  };
  std::vector<uint32_t> outputs;
  for (uint32_t e = 0; e < h_.element_count(); ++e) {
    const ElementKind k = h_.kind[e];
    if (k == ElementKind::kTriangle || (!is_planar(k) && !h_.has_children(e))) outputs.push_back(e);
  }
  tbb::parallel_for(size_t(0), outputs.size(), [&](size_t i) {
    const uint32_t e = outputs[i];
    if (h_.kind[e] != ElementKind::kTriangle) {
      const uint32_t lo = h_.first_face[e], hi = lo + h_.face_total[e];
      tbb::parallel_for(lo, hi, [&](uint32_t slot) {
        const uint32_t f = h_.face_order[slot];
        solution.radiosity[f] = face_radiosity(f, e);
      });
      return;
    }
    const uint32_t f = h_.node[e];
    if (!h_.has_children(e)) {
      solution.radiosity[f] = face_radiosity(f, e);
      return;
    }
    // Area-weighted mean over the leaf sub-triangles.
    Rgb sum = Rgb::Zero();
    double area = 0;
    uint32_t stack[64];
    int top = 0;
    stack[top++] = e;
    while (top > 0) {
      const uint32_t x = stack[--top];
      if (h_.has_children(x)) {
        for (uint32_t k = 0; k < h_.child_count[x] && top < 64; ++k) stack[top++] = h_.first_child[x] + k;
        continue;
      }
      const float a = h_.moments[x].area_m2;
      sum += a * face_radiosity(f, x);
      area += a;
    }
    solution.radiosity[f] = area > 0 ? Rgb(sum / float(area)) : face_radiosity(f, e);
  });
}

std::string round_json(size_t round, const char* phase_name, const FcrSolver* /*unused*/, double epsilon_w,
                       size_t links, size_t elements, const FcrVisibilityRays& rays, size_t iterations, double reflected,
                       double refine_s, double solve_s, bool refined, bool link_cap_hit) {
  char buffer[640];
  std::snprintf(buffer, sizeof buffer,
                "{\"round\": %zu, \"phase\": \"%s\", \"epsilon_w\": %.6g, \"links\": %zu, \"elements\": %zu, "
                "\"rays\": %zu, \"rays_link\": %zu, \"rays_probe\": %zu, \"rays_near_end\": %zu, \"iterations\": %zu, "
                "\"reflected_power\": %.8g, \"refine_seconds\": %.6f, "
                "\"solve_seconds\": %.6f, \"refined\": %s, \"link_cap_hit\": %s}",
                round, phase_name, epsilon_w, links, elements, rays.total(), rays.link, rays.probe, rays.near_end,
                iterations, reflected, refine_s, solve_s, refined ? "true" : "false", link_cap_hit ? "true" : "false");
  return buffer;
}

FcrResult FcrSolver::run() {
  FcrResult result;
  RadiosityStats& stats = result.solution.stats;
  stats.method = isotropic_ ? "volume" : "fcr";
  const double emitted = luminance(scene_.emitted_power());
  emitted_luminance_ = emitted;
  stats.emitted_power = emitted;

  size_t two_sided = 0;
  for (size_t t = 0; t < scene_.mesh.triangle_count(); ++t) two_sided += scene_.material_of(t).two_sided ? 1 : 0;
  if (two_sided > 0)
    log_warning("fcr: " + std::to_string(two_sided) +
                " two-sided triangles are solved one-sided (front only); split them first (scene/two_sided.h)");

  double refine_seconds = 0, solve_seconds = 0;
  double reflected = 0;
  bool link_cap_warned = false;
  pull(reflected);  // P⃗ = Pᵉ, estimates = emission
  const double final_epsilon = options_.error * emitted;
  if (h_.element_count() > 0 && emitted > 0) {
    const int levels = std::max(0, options_.multigrid_levels);
    for (int round = 0; round < std::max(1, options_.max_rounds); ++round) {
      const int level = std::max(0, levels - round);
      const double epsilon = final_epsilon * std::pow(4.0, level);
      RoundRecord record;
      const size_t links_before = links_.size() + dormant_.size();
      Timer t_refine;
      const bool refined = refine(float(epsilon), round == 0, record);
      record.refine_seconds = t_refine.seconds();
      refine_seconds += record.refine_seconds;
      rays_total_ += record.rays;
      rays_by_cause_ += record.by_cause;
      Timer t_solve;
      if (refined || round == 0) record.iterations = solve(reflected);
      record.solve_seconds = t_solve.seconds();
      solve_seconds += record.solve_seconds;
      stats.rounds_json.push_back(round_json(size_t(round), "round", this, epsilon, links_.size(),
                                             h_.element_count(), record.by_cause, record.iterations, reflected,
                                             record.refine_seconds, record.solve_seconds, refined,
                                             record.link_cap_hit));
      log_verbose(stats.rounds_json.back());
      if (record.link_cap_hit && !link_cap_warned) {
        link_cap_warned = true;
        char text[320];
        std::snprintf(text, sizeof text,
                      "fcr: the refinement reached its cap of %zu links (round %d, epsilon %.3g W) and accepted "
                      "the rest of that round's links unsplit: the solution may be less accurate than --error asks",
                      link_cap_, round, epsilon);
        log_warning(text);
      }
      if (!refined && level == 0) break;
      // At the final ε a round re-examines every link after the new solve raised the radiosity
      // estimates; once it splits under 1% of the links the rest of the sequence is a tail of
      // near-threshold links (Cornell box: rounds 5–7 split 1.1%, 0.01%, 0% of the links for 30%
      // of the solve time), so stop there.
      if (level == 0 && round > 0 && links_.size() + dormant_.size() < size_t(1.01 * double(links_before))) break;
    }
  }
  Timer t_push;
  final_push(result.solution);
  const double push_seconds = t_push.seconds();

  double reflected_exact = 0;
  for (size_t f = 0; f < scene_.mesh.triangle_count(); ++f)
    reflected_exact += h_.face_area_m2[f] * luminance(result.solution.radiosity[f] - h_.face_emitted_radiosity[f]);
  stats.reflected_power = reflected_exact;
  stats.elements = h_.element_count();
  stats.links = links_.size();
  stats.rays = rays_total_;
  stats.phase_seconds.push_back({"refine", refine_seconds});
  stats.phase_seconds.push_back({"solve", solve_seconds});
  stats.phase_seconds.push_back({"push", push_seconds});

  result.visibility_rays = rays_by_cause_;
  // The dormant (V = 0) links go to the gather too, all but the near-field pair links (their
  // sampled transfer was 0, and the gather has no law for them without it) and the self-links. The
  // solver's V is a sampled fraction whose live links carry, on average, what its V = 0 ones miss;
  // the gather re-traces the links it has with fresh rays, so without these it loses their share.
  // Classroom ventilation grilles / chair backs through MgfCompare (ε 3e-4): −7.6 / −11.2% without
  // them, −2.7 / −7.3% with (links from the lamp housings, seen past the lamps, were dormant).
  std::vector<Link> traced_dormant;
  for (const Link& link : dormant_)
    if (link.visibility == 0.0f && link.source != link.receiver && !wants_pairs(link.source, link.receiver))
      traced_dormant.push_back(link);
  const auto by_receiver = [](const Link& a, const Link& b) {
    return a.receiver != b.receiver ? a.receiver < b.receiver : a.source < b.source;
  };
  result.links.reserve(links_.size() + traced_dormant.size());
  std::merge(links_.begin(), links_.end(), traced_dormant.begin(), traced_dormant.end(), std::back_inserter(result.links),
             by_receiver);  // both sorted by receiver (refine)
  result.irradiance = total_;
  result.front_irradiance = front_total_;
  result.ambient_irradiance = ambient_total_;
  result.power = power_;
  result.source_remainder = remainder_;
  result.irradiance_bound = bound_;
  result.irradiance_clamped_elements = clamped_;
  if (clamped_ > 0) {
    char text[400];
    std::snprintf(text, sizeof text,
                  "fcr: %zu elements received more than twice the irradiance any surface of this scene can (2 max Ee/(1 "
                  "- max rho) = %.3g W/m2) and were clamped to it: their links over-count (near or overlapping elements, e.g. "
                  "links the link cap accepted unsplit); the image stays bounded but is not accurate there",
                  clamped_, double(bound_.maxCoeff()));
    log_warning(text);
  }
  result.hierarchy = std::move(h_);
  return result;
}

}  // namespace

Rgb irradiance_bound(const ElementHierarchy& h) {
  Rgb emitted = Rgb::Zero(), reflectance = Rgb::Zero();
  for (size_t f = 0; f < h.face_emitted_radiosity.size(); ++f) {
    emitted = emitted.cwiseMax(h.face_emitted_radiosity[f]);
    reflectance = reflectance.cwiseMax(h.face_reflectance[f]);
  }
  Rgb bound;
  for (int c = 0; c < 3; ++c)
    bound[c] = reflectance[c] < 1.0f ? emitted[c] / (1.0f - reflectance[c]) : std::numeric_limits<float>::infinity();
  return bound;
}

FcrResult solve_face_cluster_radiosity_detailed(const Scene& scene, const ClusterTree& tree, const RayScene& rays,
                                                const FcrOptions& options) {
  Timer t_build;
  FcrSolver solver(scene, tree, rays, options);
  const double build_seconds = t_build.seconds();
  FcrResult result = solver.run();
  auto& phases = result.solution.stats.phase_seconds;
  phases.insert(phases.begin(), {"hierarchy", build_seconds});
  return result;
}

RadiositySolution solve_face_cluster_radiosity(const Scene& scene, const ClusterTree& tree, const RayScene& rays,
                                               const FcrOptions& options) {
  return std::move(solve_face_cluster_radiosity_detailed(scene, tree, rays, options).solution);
}

}  // namespace facerad
