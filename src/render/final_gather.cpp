#include "render/final_gather.h"

#include <tbb/blocked_range.h>
#include <tbb/blocked_range2d.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "radiosity/form_factor.h"
#include "radiosity/vector_transfer.h"
#include "radiosity/visibility.h"
#include "render/camera_rays.h"
#include "render/sampling.h"
#include "scene/timer.h"

namespace facerad {
namespace {

// Per-pixel sample arrays live on the stack: the ray count per link is capped here.
constexpr int kMaxRaysPerLink = 64;

// Barycentric coordinates of p (projected into the triangle's plane).
std::array<float, 3> barycentric(const std::array<Vec3f, 3>& t, const Vec3f& p) {
  const Vec3f e1 = t[1] - t[0], e2 = t[2] - t[0], d = p - t[0];
  const float d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2), dp1 = d.dot(e1), dp2 = d.dot(e2);
  const float det = d11 * d22 - d12 * d12;
  if (!(det > 0.0f)) return {1.0f, 0.0f, 0.0f};
  const float b1 = (d22 * dp1 - d12 * dp2) / det, b2 = (d11 * dp2 - d12 * dp1) / det;
  return {1.0f - b1 - b2, b1, b2};
}

// A cluster source's isotropic remainder (S − |P⃗|)/4 (FcrResult::source_remainder): what the
// solver radiates from it on top of max(0, P⃗·d̂); zero for planar sources and older results.
Rgb source_remainder_of(const FcrResult& result, uint32_t s) {
  return s < result.source_remainder.size() ? result.source_remainder[s] : Rgb::Zero();
}

// A link's vector irradiance at its receiver in the solution (exactly what the solver gathers).
ChannelVectors solver_link_irradiance(const FcrResult& result, const Link& link) {
  const ElementHierarchy& h = result.hierarchy;
  const uint32_t s = link.source;
  const Vec3f normal = is_planar(h.kind[s]) ? h.face_normal[h.node[s]] : Vec3f::Zero();
  ChannelVectors e = zero_channel_vectors();
  gather_link(link, result.power[s], h.moments[s].area_m2, normal, source_remainder_of(result, s), e);
  return e;
}

// How much light a vector irradiance brings to element r, as one number: the luminance of n·Ẽ
// for a planar element, of |Ẽ| (the most any face of it can get) for a cluster.
float irradiance_strength(const ElementHierarchy& h, uint32_t r, const ChannelVectors& e) {
  constexpr float kLuminance[3] = {0.2126f, 0.7152f, 0.0722f};
  float sum = 0.0f;
  if (is_planar(h.kind[r])) {
    const Vec3f& n = h.face_normal[h.node[r]];
    for (int ch = 0; ch < 3; ++ch) sum += kLuminance[ch] * std::max(0.0f, n.dot(e[ch]));
  } else {
    for (int ch = 0; ch < 3; ++ch) sum += kLuminance[ch] * e[ch].norm();
  }
  return sum;
}

// sin α of element e's normal cone (half-angle α), infinite for a cone wider than a hemisphere:
// a vector v faces every normal of the cone (n·v ≥ 0) iff axis·v ≥ |v| sin α, and none of them
// iff axis·v ≤ −|v| sin α (the solver's test, face_cluster_radiosity.cpp).
float gather_cone_sin_half_angle(const ElementHierarchy& h, uint32_t e) {
  const float c = h.cone[e].cos_half_angle;
  return c > 0.0f ? std::sqrt(std::max(0.0f, 1.0f - c * c)) : std::numeric_limits<float>::infinity();
}

// Whether a link's vector irradiance e at receiver r faces every face below r in every channel
// (n·e ≥ 0 on each): a planar receiver's links all do (make_link); a cluster's when e lies in
// the front half-space of its whole normal cone.
bool faces_every_face_below(const ElementHierarchy& h, uint32_t r, const ChannelVectors& e) {
  if (is_planar(h.kind[r])) return true;
  const Vec3f& axis = h.cone[r].axis;
  const float sin_half_angle = gather_cone_sin_half_angle(h, r);
  for (int ch = 0; ch < 3; ++ch)
    if (!(axis.dot(e[ch]) >= e[ch].norm() * sin_half_angle) && e[ch].squaredNorm() > 0.0f) return false;
  return true;
}

}  // namespace

std::vector<uint32_t> triangle_elements(const ElementHierarchy& h, size_t triangle_count) {
  std::vector<uint32_t> element(triangle_count, kInvalidIndex);
  for (uint32_t e = 0; e < h.element_count(); ++e) {
    const ElementKind k = h.kind[e];
    if (k == ElementKind::kSubTriangle) continue;  // shares its triangle's face
    if (k != ElementKind::kTriangle && h.has_children(e)) continue;
    for (uint32_t i = h.first_face[e], end = h.first_face[e] + h.face_total[e]; i < end; ++i)
      element[h.face_order[i]] = e;
  }
  return element;
}

GatherContext make_gather_context(const Scene& scene, const FcrResult& result, const GatherOptions& options) {
  const ElementHierarchy& h = result.hierarchy;
  const size_t ne = h.element_count();
  const size_t nf = scene.mesh.triangle_count();
  if (result.power.size() < ne) throw std::runtime_error("render_gather: FcrResult has fewer power vectors than elements");
  GatherContext c;
  c.scene = &scene;
  c.result = &result;

  // Traced or folded: a link is traced when it brings at least traced_share of its receiver's
  // total irradiance in the solution (result.irradiance is Ẽ pushed down to the element, i.e.
  // what its pixels receive on average). A folded link adds its solver irradiance to its
  // receiver's folded vector.
  const float share = std::max(0.0f, options.traced_share);
  const bool have_totals = result.irradiance.size() >= ne;
  const float roulette = std::max(share, options.roulette_share);
  std::vector<float> probability(result.links.size(), 1.0f);
  c.folded_irradiance.assign(ne, zero_channel_vectors());
  std::vector<uint8_t> nonfront(result.links.size(), 0);
  if (share > 0.0f) {
    auto split_links = [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) {
        const Link& link = result.links[i];
        const uint32_t r = link.receiver;
        if (r >= ne || link.source >= ne) continue;
        const ChannelVectors e = solver_link_irradiance(result, link);
        const float total = have_totals ? irradiance_strength(h, r, result.irradiance[r]) : 0.0f;
        if (!(link.visibility > 0.0f)) {
          // A dormant link (V = 0 in the solver, FcrResult::links): its light is only in the live
          // links' sampled V, which the gather does not use. It holds nothing to fold (e = 0): it
          // is traced, or a roulette candidate, by a quarter of what it would bring unoccluded
          // (all its solver rays were blocked: mostly hidden). Unbiased at any weight; the weight
          // sets the cost: Cornell render CPU +4% at 1/4, +19% at 1, +145% tracing all of them.
          const ChannelVectors open = solver_link_irradiance(result, make_link(h, link.source, r, 1.0f, nullptr));
          const float strength = 0.25f * irradiance_strength(h, r, open);
          if (strength >= share * total && total > 0.0f) continue;
          probability[i] = options.roulette_share > 0.0f && total > 0.0f ? strength / (roulette * total) : 0.0f;
          continue;
        }
        const float strength = irradiance_strength(h, r, e);
        if (strength >= share * total && total > 0.0f) continue;
        // Folded; a roulette candidate (traced with probability ∝ its strength) when enabled.
        // A link that faces every face below its receiver (n·Ẽ_link ≥ 0 on each) joins the folded
        // vector; one that does not (a cluster receiver whose sources lie all round it) is kept
        // apart, and each triangle below sums its clamped values (nonfront_folded, below).
        probability[i] = options.roulette_share > 0.0f && total > 0.0f ? strength / (roulette * total) : 0.0f;
        if (faces_every_face_below(h, r, e)) {
          for (int ch = 0; ch < 3; ++ch) c.folded_irradiance[r][ch] += e[ch];
        } else {
          nonfront[i] = 1;
        }
      }
    };
    // The solver's links come sorted by receiver: in parallel over whole receivers' runs, so no
    // two threads add to one folded vector (3.8M links on the museum 1M took 1.6 s alone).
    const auto by_receiver = [](const Link& a, const Link& b) { return a.receiver < b.receiver; };
    if (std::is_sorted(result.links.begin(), result.links.end(), by_receiver)) {
      std::vector<uint32_t> run_begin;
      for (size_t i = 0; i < result.links.size(); ++i)
        if (i == 0 || result.links[i].receiver != result.links[i - 1].receiver) run_begin.push_back(uint32_t(i));
      run_begin.push_back(uint32_t(result.links.size()));
      tbb::parallel_for(tbb::blocked_range<size_t>(0, run_begin.size() - 1), [&](const tbb::blocked_range<size_t>& b) {
        split_links(run_begin[b.begin()], run_begin[b.end()]);
      });
    } else {
      split_links(0, result.links.size());
    }
    // Push: ids grow from parent to child, so one forward sweep sums every chain. Only links
    // that face every face below their receiver are in it, so n·folded ≥ 0 at every face.
    for (uint32_t e = 0; e < ne; ++e) {
      const uint32_t p = h.parent[e];
      if (p != kInvalidIndex)
        for (int ch = 0; ch < 3; ++ch) c.folded_irradiance[e][ch] += c.folded_irradiance[p][ch];
    }
  }
  // Links grouped by receiver, traced ones first (counting sort, stable, so the gather order
  // is the solver's), then the roulette candidates with their cumulative hazards.
  std::vector<uint32_t> traced_count(ne, 0), roulette_count(ne, 0);
  for (size_t i = 0; i < result.links.size(); ++i) {
    const uint32_t r = result.links[i].receiver;
    if (r >= ne || !(probability[i] > 0.0f)) continue;
    ++(probability[i] >= 1.0f ? traced_count : roulette_count)[r];
  }
  c.link_begin.assign(ne + 1, 0);
  c.roulette_begin.assign(ne, 0);
  for (size_t e = 0; e < ne; ++e) {
    c.roulette_begin[e] = c.link_begin[e] + traced_count[e];
    c.link_begin[e + 1] = c.roulette_begin[e] + roulette_count[e];
  }
  c.link_order.resize(c.link_begin[ne]);
  std::vector<uint32_t> traced_cursor(c.link_begin.begin(), c.link_begin.end() - 1);
  std::vector<uint32_t> roulette_cursor(c.roulette_begin);
  for (uint32_t i = 0; i < result.links.size(); ++i) {
    const uint32_t r = result.links[i].receiver;
    if (r >= ne || !(probability[i] > 0.0f)) continue;
    c.link_order[probability[i] >= 1.0f ? traced_cursor[r]++ : roulette_cursor[r]++] = i;
  }
  c.trace_probability.resize(c.link_order.size());
  c.roulette_hazard.assign(c.link_order.size(), 0.0);
  for (size_t e = 0; e < ne; ++e) {
    double hazard = 0.0;
    for (uint32_t li = c.link_begin[e]; li < c.link_begin[e + 1]; ++li) {
      const float p = std::min(probability[c.link_order[li]], 1.0f);
      c.trace_probability[li] = p;
      if (li < c.roulette_begin[e]) continue;
      hazard += -std::log1p(-double(std::min(p, 1.0f - 1e-7f)));
      c.roulette_hazard[li] = hazard;
    }
  }
  c.receiver_link_count.assign(ne, 0);
  for (const Link& link : result.links)
    if (link.receiver < ne) ++c.receiver_link_count[link.receiver];
  c.traced_links = size_t(std::count(probability.begin(), probability.end(), 1.0f));
  c.folded_links = result.links.size() - c.traced_links;

  c.triangle_element = triangle_elements(h, nf);

  // The folded links that do not face every face below their receiver (links at cluster
  // receivers from sources all round them), clamped one by one per triangle below:
  //   nonfront_folded[t] = Σ_i max(0, n_t·Ẽ_i)   over those links at t's element and ancestors.
  // Why not in the folded vector: their sum points every way, so n·Σ can be far below 0 where
  // each link brings ≥ 0 (a traced link is clamped at x: cos > 0); a roulette pick then adds
  // (traced − n·Ẽ_i)/p, unbiased but with a large negative baseline, and the clamp of each
  // sample's irradiance at 0 keeps exactly the picks: the reflective book (2000 pages, 50,000-
  // link cap) read n·Σ = −26.8 W/m², picks +5.6 each, pixels 4.9 × Le (single samples 19.9 ×;
  // the 10^4-page CLI book 77 ×) where every front shows exactly Le. Clamped one by one, the
  // baseline is ≥ 0 and is at most what tracing every link unoccluded gives (each term is the
  // solver's bounded point law toward one receiver), and a pick's control variate is the same
  // clamped term, so the roulette stays unbiased for the traced sum. Sub-triangles are planar
  // receivers (all their links face them): a triangle's value serves all its sub-elements.
  {
    std::vector<uint32_t> begin(ne + 1, 0);
    for (size_t i = 0; i < result.links.size(); ++i)
      if (nonfront[i]) ++begin[result.links[i].receiver + 1];
    for (size_t e = 0; e < ne; ++e) begin[e + 1] += begin[e];
    std::vector<ChannelVectors> vectors(begin[ne]);
    std::vector<uint32_t> cursor(begin.begin(), begin.end() - 1);
    for (size_t i = 0; i < result.links.size(); ++i)
      if (nonfront[i]) vectors[cursor[result.links[i].receiver]++] = solver_link_irradiance(result, result.links[i]);
    c.nonfront_folded.assign(nf, Rgb::Zero());
    if (!vectors.empty())
      tbb::parallel_for(tbb::blocked_range<size_t>(0, nf), [&](const tbb::blocked_range<size_t>& b) {
        for (size_t t = b.begin(); t < b.end(); ++t) {
          const Vec3f& n = h.face_normal[t];
          Rgb sum = Rgb::Zero();
          for (uint32_t e = c.triangle_element[t]; e != kInvalidIndex; e = h.parent[e])
            for (uint32_t k = begin[e]; k < begin[e + 1]; ++k)
              for (int ch = 0; ch < 3; ++ch) sum[ch] += std::max(0.0f, n.dot(vectors[k][ch]));
          c.nonfront_folded[t] = sum;
        }
      });
  }

  if (options.source_tables && h.face_area_prefix.size() == h.face_order.size() + 1) {
    const TriangleMesh& mesh = scene.mesh;
    c.source_faces.resize(h.face_order.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, h.face_order.size()), [&](const tbb::blocked_range<size_t>& b) {
      for (size_t i = b.begin(); i < b.end(); ++i) {
        const uint32_t f = h.face_order[i];
        SourceFace& r = c.source_faces[i];
        r.area_prefix_end = h.face_area_prefix[i + 1];
        r.p0 = mesh.corner(f, 0), r.p1 = mesh.corner(f, 1), r.p2 = mesh.corner(f, 2);
        r.normal = h.face_normal[f];
        r.triangle = f;
      }
    });
  }

  c.planar_radiosity.assign(ne, Rgb::Zero());
  for (uint32_t e = 0; e < ne; ++e) {
    if (!is_planar(h.kind[e])) continue;
    const float area = h.moments[e].area_m2;
    if (!(area > 0.0f)) continue;
    const Vec3f& n = h.face_normal[h.node[e]];
    for (int ch = 0; ch < 3; ++ch) c.planar_radiosity[e][ch] = std::max(0.0f, n.dot(result.power[e][ch])) / area;
  }
  c.source_luminance.assign(ne, 0.0f);
  for (uint32_t e = 0; e < ne; ++e) {
    const float area = h.moments[e].area_m2;
    if (is_planar(h.kind[e]) || !(area > 0.0f)) {
      c.source_luminance[e] = luminance(c.planar_radiosity[e]);
      continue;
    }
    const Rgb remainder = source_remainder_of(result, e);
    Rgb total;
    for (int ch = 0; ch < 3; ++ch) total[ch] = result.power[e][ch].norm() + 4.0f * remainder[ch];
    c.source_luminance[e] = luminance(total) / area;
  }
  return c;
}

uint32_t GatherContext::leaf_at(uint32_t t, const Vec3f& p) const {
  const ElementHierarchy& h = result->hierarchy;
  uint32_t e = triangle_element[t];
  while (e != kInvalidIndex && is_planar(h.kind[e]) && h.has_children(e)) {
    // The child whose smallest barycentric coordinate is largest holds p (robust on edges).
    uint32_t best = h.first_child[e];
    float best_min = -std::numeric_limits<float>::infinity();
    for (uint32_t child = h.first_child[e], end = child + h.child_count[e]; child < end; ++child) {
      const std::array<float, 3> b = barycentric(h.corners[child], p);
      const float m = std::min({b[0], b[1], b[2]});
      if (m > best_min) best_min = m, best = child;
    }
    e = best;
  }
  return e;
}

Rgb GatherContext::folded_at(uint32_t t, uint32_t leaf, const Vec3f& n) const {
  Rgb e = t < nonfront_folded.size() ? nonfront_folded[t] : Rgb::Zero();
  for (int ch = 0; ch < 3; ++ch) e[ch] += n.dot(folded_irradiance[leaf][ch]);
  return e;
}

size_t GatherContext::gathered_link_count(uint32_t leaf) const {
  size_t count = 0;
  const ElementHierarchy& h = result->hierarchy;
  for (uint32_t e = leaf; e != kInvalidIndex; e = h.parent[e]) count += receiver_link_count[e];
  return count;
}

namespace {

// A cluster source s's intensity toward unit direction dir (× π, vector_transfer.h), times gain.
Rgb cluster_transfer(const FcrResult& result, uint32_t s, const Vec3f& dir, float gain) {
  const Rgb remainder = source_remainder_of(result, s);
  Rgb transfer;
  for (int ch = 0; ch < 3; ++ch) transfer[ch] = gain * cluster_intensity_pi(result.power[s][ch], dir, remainder[ch]);
  return transfer;
}

// Irradiance at x (normal n) from link's whole source if nothing blocked it; zero when the
// source sends nothing toward x.
Rgb unoccluded_transfer(const GatherContext& context, const Link& link, const Vec3f& x, const Vec3f& n,
                        bool near_field_links) {
  const FcrResult& result = *context.result;
  const ElementHierarchy& h = result.hierarchy;
  const uint32_t s = link.source;
  if (link.kind == LinkKind::kPolygon && is_planar(h.kind[s])) {
    const Rgb& radiosity = context.planar_radiosity[s];
    if (!(radiosity.maxCoeff() > 0.0f)) return Rgb::Zero();
    const std::array<Vec3f, 3>& tri = h.corners[s];
    const Vec3f& ns = h.face_normal[h.node[s]];
    // x behind the one-sided source sends nothing, and so does a source in x's own plane (a
    // neighbouring element of the same floor): its cosine at the source is 0, but float round-off
    // of the corners left tiny positive form factors (2e-7 of radiance in the shadow test's umbra).
    // 1e-5 rad of elevation is far below anything a source at a real angle sends.
    const Vec3f to_x = x - tri[0];
    if (!(ns.dot(to_x) > 1e-5f * to_x.norm())) return Rgb::Zero();
    const Vec3d xd = x.cast<double>(), nd = n.cast<double>();
    const Vec3d in[3] = {tri[0].cast<double>(), tri[1].cast<double>(), tri[2].cast<double>()};
    // Clip to x's front half-space only when the source straddles it (the common case, a source
    // wholly in front, needs no clipping; wholly behind sends nothing).
    const double h0 = nd.dot(in[0] - xd), h1 = nd.dot(in[1] - xd), h2 = nd.dot(in[2] - xd);
    if (h0 <= 0.0 && h1 <= 0.0 && h2 <= 0.0) return Rgb::Zero();
    Vec3d clipped[4];
    const Vec3d* polygon = in;
    int count = 3;
    if (!(h0 > 0.0 && h1 > 0.0 && h2 > 0.0)) {
      count = clip_polygon_to_halfspace(in, 3, nd, xd, clipped);
      polygon = clipped;
    }
    if (count < 3) return Rgb::Zero();
    const double form_factor = nd.dot(polygon_vector_form_factor(xd, polygon, count));
    if (!(form_factor > 0.0)) return Rgb::Zero();
    return radiosity * float(form_factor);
  }
  if (near_field_links && link.near_field) {
    // The solver's near-field transfer (final_gather.h): direction ω̄ = link.vector, received
    // with x's normal; gain / V is the pairs' transfer as if nothing blocked them, and x's own
    // rays supply the visibility (traced_link_irradiance).
    const float cos_receiver = -link.vector.dot(n);
    if (!(cos_receiver > 0.0f) || !(link.visibility > 0.0f) || !(link.gain > 0.0f)) return Rgb::Zero();
    return cluster_transfer(result, s, link.vector, link.gain / link.visibility * cos_receiver);
  }
  const Vec3f d = x - h.centroid[s];
  const float r2 = d.squaredNorm();
  if (!(r2 > 0.0f)) return Rgb::Zero();
  const Vec3f dir = d / std::sqrt(r2);
  // A cluster whose centroid lies in x's own plane (coplanar faces of the same floor, which the
  // solver may link to it) is seen edge-on: nothing, not round-off times its remainder (the same
  // 1e-5 rad as for planar sources above).
  const float cos_receiver = -dir.dot(n);
  if (!(cos_receiver > 1e-5f)) return Rgb::Zero();
  return cluster_transfer(result, s, dir, cos_receiver / (kPi * r2 + point_law_area(h, s, dir, r2)));
}

// The face of cluster element e holding area fraction u of it: the inverse of its faces' area
// CDF (the first slot whose inclusive prefix exceeds the target), as std::upper_bound would find
// it, but searched from the slot a uniform-area guess points to, widening by doubling: a record
// or two per sample instead of log2(faces) scattered ones (a statue's cluster has 10^5 faces).
const SourceFace& face_at_area_fraction(const GatherContext& c, uint32_t e, float u) {
  const ElementHierarchy& h = c.result->hierarchy;
  const uint32_t lo = h.first_face[e], hi = lo + h.face_total[e];
  const SourceFace* faces = c.source_faces.data();
  const double base = h.face_area_prefix[lo];
  const double target = base + double(u) * (h.face_area_prefix[hi] - base);
  const auto beyond = [target](const SourceFace& f) { return f.area_prefix_end > target; };
  uint32_t guess = lo + std::min(hi - lo - 1, uint32_t(double(u) * double(hi - lo)));
  // Bracket the answer: search [first, last), whose faces[last] is beyond (or last = hi − 1,
  // the last face, when round-off leaves the target at the very end).
  uint32_t first, last;
  if (!beyond(faces[guess])) {
    uint32_t a = guess, b = guess + 1, step = 1;  // faces[a] not beyond
    while (b < hi && !beyond(faces[b])) a = b, step *= 2, b = std::min(hi, a + step);
    last = std::min(b, hi - 1);
    first = std::min(a + 1, last);
  } else {
    uint32_t b = guess, step = 1;  // faces[b] beyond
    for (;;) {
      if (b == lo) { first = last = lo; break; }
      const uint32_t a = b - lo >= step ? b - step : lo;
      if (!beyond(faces[a])) { first = a + 1, last = b; break; }
      b = a, step *= 2;
    }
  }
  const SourceFace* found = std::partition_point(faces + first, faces + last, [&](const SourceFace& f) { return !beyond(f); });
  return *found;
}

// A point on cluster source s for a visibility ray from x: on a face (by area) whose normal has a
// positive component toward x (`facing` = x − centroid), by rejection: only those faces can send
// x light. When none is found in kFacingAttempts draws (the facing faces are under ~1/4 of the
// cluster's area... to 1e-2 of it: (1 − f)^16), the sample is returned with triangle =
// kInvalidIndex and counts as blocked: a face turned away from x sends it nothing, whereas a ray
// to it could pass (a receiver coplanar with a cluster of lit floor and lamp got the lamp's light
// through the occluder that way). 16 draws: for a statue seen from one side (f ≈ 1/2) a sample is
// lost once in 65,000; the retries are a cache line each and rare.
constexpr int kFacingAttempts = 16;
SurfaceSample source_point(const GatherContext& c, uint32_t s, const Vec3f& facing, Pcg32& rng) {
  float u0 = rng.next_float();
  const float u1 = rng.next_float(), u2 = rng.next_float();
  for (int attempt = 0; attempt < kFacingAttempts; ++attempt) {
    const SourceFace& f = face_at_area_fraction(c, s, u0);
    if (f.normal.dot(facing) > 0.0f)
      return SurfaceSample{triangle_point(f.p0, f.p1, f.p2, u1, u2), f.normal, f.triangle};
    u0 += 0.6180339887f;  // golden-ratio rotation: a deterministic re-draw
    u0 -= std::floor(u0);
  }
  return SurfaceSample{Vec3f::Zero(), Vec3f::Zero(), kInvalidIndex};
}

// The same for a cluster source with materialised children, drawn by power through them as the
// solver's visibility points are (sample_element_by_power), among the faces facing x. By area,
// the gather's V counted what the solver's V had found hidden: the corridor ceiling's power sits
// in the patches 2 cm above its lamps, which the lamps hide from the floor, so the floor's
// near-field links from the ceiling delivered 1.77x what the solution's radiosities send them
// (0.351 against 0.199 of the floor's 2.39, by a per-link accounting at the floor's pixels, issue
// 8; by power 0.192).
SurfaceSample source_point_by_power(const GatherContext& c, uint32_t s, const Vec3f& facing, Pcg32& rng) {
  const ElementHierarchy& h = c.result->hierarchy;
  SurfaceSample point;
  for (int attempt = 0; attempt < kFacingAttempts; ++attempt) {
    sample_element_by_power(h, c.source_luminance, s, rng, std::span<SurfaceSample>(&point, 1));
    if (point.triangle != kInvalidIndex && point.normal.dot(facing) > 0.0f) return point;
  }
  return SurfaceSample{Vec3f::Zero(), Vec3f::Zero(), kInvalidIndex};
}

// Where a traced link's visibility rays go. The scalar gather (gather_irradiance) casts them at
// once; the tile gather (render_gather) with packet_rays queues them and casts a whole tile's at
// the end, sorted by link so that one packet holds the rays of one link from neighbouring pixels.
// An end with triangle = kInvalidIndex (source_point found no face facing x) is blocked.
//   visible(light, from, to, key): `light` arrives at x in full if every segment from → to[i]
//   is free; returns the part known now (cast rays, or the segments that need no ray); a queued
//   ray carries light / k and is added to the sample's irradiance once it is found free.
struct ImmediateVisibility {
  const RayScene& rays;
  Rgb operator()(const Rgb& light, const SurfaceSample& from, std::span<const SurfaceSample> to, uint32_t) const {
    size_t visible = 0;
    for (const SurfaceSample& end : to)
      visible += end.triangle != kInvalidIndex && segment_unoccluded(rays, from, end) ? 1 : 0;
    return light * (float(visible) / float(to.size()));
  }
};

// A queued visibility ray: its camera sample, the light it brings if free, and the link it serves.
struct PendingRay {
  uint32_t key;     // link index: the sort key
  uint32_t sample;  // index of the camera sample in its batch
  Rgb light;
};

struct QueuedVisibility {
  const RayScene& rays;
  uint32_t sample;
  std::vector<PendingRay>& pending;
  std::vector<RayScene::OcclusionRay>& queries;
  Rgb operator()(const Rgb& light, const SurfaceSample& from, std::span<const SurfaceSample> to, uint32_t key) const {
    // The query segment_unoccluded would cast (visibility.h), cast later with the tile's others.
    const Rgb share = light / float(to.size());
    Rgb now = Rgb::Zero();
    for (const SurfaceSample& b : to) {
      if (b.triangle == kInvalidIndex) continue;  // no face of the source faces x: blocked
      RayScene::OcclusionRay ray;
      if (!segment_ray(rays, from, b, ray)) {  // coincident points: nothing between
        now += share;
        continue;
      }
      pending.push_back(PendingRay{key, sample, share});
      queries.push_back(ray);
    }
    return now;
  }
};

// One link re-evaluated at x: its unoccluded transfer (over `divisor`) through the fraction of k
// rays from x to points on its source that arrive (no rays when the transfer is zero, or the link
// is trusted).
template <class Visibility>
Rgb traced_link_irradiance(const GatherContext& context, uint32_t link_index, const SurfaceSample& from, int k,
                           float divisor, const GatherOptions& options, Pcg32& rng, size_t& visibility_rays,
                           std::span<SurfaceSample> to, const Visibility& visible) {
  const ElementHierarchy& h = context.result->hierarchy;
  const Link& link = context.result->links[link_index];
  const uint32_t s = link.source;
  const Vec3f& x = from.position;
  Rgb contribution = unoccluded_transfer(context, link, x, from.normal, options.near_field_links) / divisor;
  if (!(contribution.maxCoeff() > 0.0f) || (options.trust_unoccluded_links && link.visibility >= 1.0f))
    return contribution;
  if (is_planar(h.kind[s])) {
    // By power among the source's sub-triangles, as the solver's V (visibility.h): a source lit
    // unevenly near contact is bright exactly where an occluder hides it.
    sample_element_by_power(h, context.source_luminance, s, rng, to.first(size_t(k)));
    visibility_rays += size_t(k);
  } else {
    const Vec3f facing = x - h.centroid[s];
    const bool by_power = h.has_children(s);
    for (int i = 0; i < k; ++i) {
      to[i] = by_power ? source_point_by_power(context, s, facing, rng) : source_point(context, s, facing, rng);
      visibility_rays += to[i].triangle != kInvalidIndex ? 1 : 0;
    }
  }
  return visible(contribution, from, to.first(size_t(k)), link_index);
}

// The irradiance at x before the final clamp: the folded links, the traced ones and the roulette
// picks; what `visible` queues arrives later.
template <class Visibility>
Rgb gather_links(const GatherContext& context, uint32_t t, uint32_t leaf, const Vec3f& x, const Vec3f& n,
                 const GatherOptions& options, Pcg32& rng, size_t& visibility_rays, const Visibility& visible) {
  const FcrResult& result = *context.result;
  const ElementHierarchy& h = result.hierarchy;
  const int k = std::clamp(options.rays_per_link, 1, kMaxRaysPerLink);
  std::array<SurfaceSample, kMaxRaysPerLink> to;
  const SurfaceSample from{x, n, t};

  // The folded links: the solver's vector irradiance, received with this point's normal.
  Rgb irradiance = context.folded_at(t, leaf, n);
  for (uint32_t r = leaf; r != kInvalidIndex; r = h.parent[r]) {
    const uint32_t begin = context.link_begin[r], roulette = context.roulette_begin[r], end = context.link_begin[r + 1];
    for (uint32_t li = begin; li < roulette; ++li)
      irradiance += traced_link_irradiance(context, context.link_order[li], from, k, 1.0f, options, rng,
                                           visibility_rays, to, visible);
    // Roulette (folded links, each traced with its own probability p < 1): the next chosen
    // candidate is the first whose cumulative hazard passes base + an exponential variate. Chosen,
    // a link adds (traced − solver)/p, so its expected contribution is the traced one (unbiased).
    double base = 0.0;
    for (uint32_t li = roulette; li < end;) {
      const double target = base - std::log1p(-double(rng.next_float()));
      const double* hazard = context.roulette_hazard.data();
      li = uint32_t(std::upper_bound(hazard + li, hazard + end, target) - hazard);
      if (li == end) break;
      const uint32_t link_index = context.link_order[li];
      const float p = context.trace_probability[li];
      irradiance += traced_link_irradiance(context, link_index, from, k, p, options, rng, visibility_rays, to, visible);
      // The control variate is what the fold holds for this link at x: n·Ẽ (≥ 0) for a link in
      // the folded vector, max(0, n·Ẽ) for one kept apart in nonfront_folded.
      const ChannelVectors solver = solver_link_irradiance(result, result.links[link_index]);
      const bool front = faces_every_face_below(h, r, solver);
      for (int ch = 0; ch < 3; ++ch) {
        const float held = n.dot(solver[ch]);
        irradiance[ch] -= (front ? held : std::max(0.0f, held)) / p;
      }
      base = hazard[li];
      ++li;
    }
  }
  return irradiance;
}

// Distance from p to triangle (a, b, c).
float point_triangle_distance(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f n = (b - a).cross(c - a);
  const float n2 = n.squaredNorm();
  if (n2 > 0.0f) {
    const Vec3f q = p - n * (n.dot(p - a) / n2);  // p projected onto the plane
    if ((b - a).cross(q - a).dot(n) >= 0.0f && (c - b).cross(q - b).dot(n) >= 0.0f &&
        (a - c).cross(q - c).dot(n) >= 0.0f)
      return (p - q).norm();
  }
  const auto segment = [&p](const Vec3f& u, const Vec3f& v) {
    const Vec3f e = v - u;
    const float e2 = e.squaredNorm();
    const float s = e2 > 0.0f ? std::clamp((p - u).dot(e) / e2, 0.0f, 1.0f) : 0.0f;
    return (p - (u + s * e)).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

// The links that can light a rim (rim_samples): per receiver element e, candidates[begin[e] ..
// begin[e + 1]) are its links (traced and folded) from a lit planar source facing e's own plane
// from a parallel one (any for a cluster receiver, whose faces turn). Built once per image, so a
// sample walks a handful of links instead of all of them (the Cornell box's gather: +9% CPU).
struct RimCandidates {
  std::vector<uint32_t> begin, links;
};
RimCandidates rim_candidates(const GatherContext& c) {
  const ElementHierarchy& h = c.result->hierarchy;
  RimCandidates out;
  const size_t ne = c.link_begin.size() - 1;
  out.begin.assign(ne + 1, 0);
  for (size_t e = 0; e < ne; ++e) {
    out.begin[e] = uint32_t(out.links.size());
    for (uint32_t li = c.link_begin[e]; li < c.link_begin[e + 1]; ++li) {
      const Link& link = c.result->links[c.link_order[li]];
      const uint32_t s = link.source;
      if (link.kind != LinkKind::kPolygon || !is_planar(h.kind[s]) || !(c.source_luminance[s] > 0.0f)) continue;
      if (is_planar(h.kind[e]) && !(h.face_normal[h.node[s]].dot(h.face_normal[h.node[e]]) < -0.9f)) continue;
      out.links.push_back(c.link_order[li]);
    }
  }
  out.begin[ne] = uint32_t(out.links.size());
  return out;
}

// Camera samples a pixel needs for a near-contact rim at its sample x (unit normal n, footprint
// w: the pixel's width on the surface there, irradiance E): 0 when none. A planar source facing x
// from a parallel plane a gap g ≪ w away (a lamp's up side 1 mm under the ceiling) lights a band
// about g wide around its outline with up to half its radiosity B, falling as (g/d)² beyond:
// (B/2)(1 − d/√(d² + g²)) at distance d from a straight edge, which integrates to B·g/2 per unit
// of edge. A pixel the edge crosses (the source within w of x) then holds a mean of ~B·g/(2w)
// from a band 1/(w/g) of its area: its few stratified samples hit the band or miss it, and one
// hit reads ~B/2 (a hospital ceiling pixel read 6× its path-traced value; MgfCompare). About
// rim_hits · w/g samples put ~rim_hits in the band. Only where the band matters: B·g/(2w) over 1%
// of E. Tested against the exact pixel integrals: tests/render/test_gather_near_contact_rim.cpp.
int rim_samples(const GatherContext& c, const RimCandidates& candidates, uint32_t leaf, const Vec3f& x,
                const Vec3f& n, float w, const Rgb& irradiance, const GatherOptions& options) {
  const ElementHierarchy& h = c.result->hierarchy;
  const float received = luminance(irradiance.cwiseMax(0.0f));
  float need = 0.0f;
  for (uint32_t r = leaf; r != kInvalidIndex; r = h.parent[r])
    for (uint32_t i = candidates.begin[r]; i < candidates.begin[r + 1]; ++i) {
      const uint32_t s = c.result->links[candidates.links[i]].source;
      const Vec3f& ns = h.face_normal[h.node[s]];
      if (!(ns.dot(n) < -0.9f)) continue;  // not parallel, or not facing x
      const std::array<Vec3f, 3>& tri = h.corners[s];
      const float g = ns.dot(x - tri[0]);
      if (!(g > 0.0f) || !(g < 0.25f * w)) continue;
      if (!(c.source_luminance[s] * g > 0.02f * w * received)) continue;
      if (!(point_triangle_distance(x, tri[0], tri[1], tri[2]) < w)) continue;
      need = std::max(need, options.rim_hits * w / g);
    }
  return int(std::min(need, float(options.rim_max_samples)));
}

}  // namespace

Rgb gather_irradiance(const GatherContext& context, const RayScene& rays, uint32_t t, uint32_t leaf, const Vec3f& x,
                      const Vec3f& n, const GatherOptions& options, Pcg32& rng, size_t& visibility_rays) {
  return gather_links(context, t, leaf, x, n, options, rng, visibility_rays, ImmediateVisibility{rays})
      .cwiseMax(0.0f)
      .cwiseMin(context.result->irradiance_bound);
}

Rgb gather_radiance(const GatherContext& context, const RayScene& rays, uint32_t t, const Vec3f& x,
                    const GatherOptions& options, Pcg32& rng, size_t& visibility_rays) {
  const ElementHierarchy& h = context.result->hierarchy;
  const uint32_t leaf = context.leaf_at(t, x);
  const Vec3f& n = h.face_normal[t];
  Rgb radiosity = h.face_emitted_radiosity[t];
  if (leaf != kInvalidIndex && h.face_reflectance[t].maxCoeff() > 0.0f)
    radiosity += h.face_reflectance[t] * gather_irradiance(context, rays, t, leaf, x, n, options, rng, visibility_rays);
  return radiosity / kPi;
}

namespace {

// One thread's working arrays for the tile gather, reused from tile to tile (no allocation per
// pixel once they have grown).
struct TileScratch {
  std::vector<Vec3f> directions;
  std::vector<RayHit> hits;
  std::vector<Rgb> irradiance;  // per camera sample, before the final clamp
  std::vector<uint8_t> shaded;  // per camera sample: a reflecting front was hit
  std::vector<PendingRay> pending;
  std::vector<RayScene::OcclusionRay> queries;
  std::vector<uint64_t> order;
  std::vector<RayScene::OcclusionRay> sorted;
  std::vector<uint8_t> blocked;
};

// Casts the queued visibility rays, one link's rays together (sorted by link, then sample), and
// adds the light of the free ones to their samples.
void cast_pending(const RayScene& rays, TileScratch& s) {
  const size_t n = s.pending.size();
  if (n == 0) return;
  // (link, queue position) packed in one integer: a plain integer sort, no indirection.
  s.order.resize(n);
  for (size_t i = 0; i < n; ++i) s.order[i] = uint64_t(s.pending[i].key) << 32 | uint64_t(i);
  std::sort(s.order.begin(), s.order.end());
  s.sorted.resize(n);
  for (size_t i = 0; i < n; ++i) s.sorted[i] = s.queries[uint32_t(s.order[i])];
  s.blocked.resize(n);
  rays.occluded_packet(s.sorted, s.blocked);
  for (size_t i = 0; i < n; ++i)
    if (!s.blocked[i]) {
      const PendingRay& ray = s.pending[uint32_t(s.order[i])];
      s.irradiance[ray.sample] += ray.light;
    }
  s.pending.clear();
  s.queries.clear();
}

}  // namespace

namespace {

// Pixel (px, y) again with `count` stratified samples, one by one (rim_samples): its radiance.
Rgb rim_pixel(const RayScene& rays, const Camera& camera, const GatherContext& context, const GatherOptions& options,
              int px, int y, int count, size_t& primary, size_t& visibility) {
  const CameraRays camera_rays(camera, count);
  const uint64_t pixel = uint64_t(y) * uint64_t(camera.width) + uint64_t(px);
  Rng camera_rng(pixel, options.seed ^ 0x72696d63616dULL);
  Pcg32 rng(link_seed(pixel, options.seed, 0x72696d676174ULL), pixel);
  Rgb sum = Rgb::Zero();
  primary += size_t(count);
  for (int i = 0; i < count; ++i) {
    const Vec3f d = camera_rays.direction(px, y, i, camera_rng);
    RayHit hit;
    if (!rays.intersect(camera_rays.eye(), d, 0.0f, std::numeric_limits<float>::infinity(), hit)) continue;
    face_the_viewer(options.twin, hit);
    if (!hit.front_facing) continue;
    sum += gather_radiance(context, rays, hit.triangle, camera_rays.eye() + hit.t * d, options, rng, visibility);
  }
  return sum / float(count);
}

}  // namespace

Image render_gather(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                    const GatherOptions& options, GatherStats* stats) {
  if (result.hierarchy.face_normal.size() != scene.mesh.triangle_count())
    throw std::runtime_error("render_gather: the solution does not match the scene's triangles");
  Timer setup;
  const GatherContext context = make_gather_context(scene, result, options);
  const double setup_seconds = setup.seconds();
  const ElementHierarchy& h = result.hierarchy;

  Timer render;
  const int spp = std::max(1, options.pixel_samples);
  const int tile = std::max(1, options.tile_size);
  Image image(camera.width, camera.height, 3);
  const CameraRays camera_rays(camera, spp);
  const float infinity = std::numeric_limits<float>::infinity();
  // A tile's pixels go through in batches of at most this many camera samples (all of a 16 × 16
  // tile at up to 4 samples per pixel), and its queued rays are cast when this many wait: the
  // scratch arrays stay a few hundred kB per thread whatever the sample counts.
  constexpr size_t kBatchSamples = 1024, kMaxPending = 32768;
  tbb::enumerable_thread_specific<TileScratch> scratch;
  std::atomic<size_t> primary_total{0}, visibility_total{0}, rim_total{0};
  // Per pixel: the samples its near-contact rim asks for (rim_samples; ≤ spp: none), negated when
  // one of its samples fell on an emitter.
  std::vector<int> rim_need(size_t(camera.width) * size_t(camera.height), 0);
  const RimCandidates rim_links = options.rim_max_samples > spp ? rim_candidates(context) : RimCandidates{};
  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, camera.height, tile, 0, camera.width, tile), [&](const tbb::blocked_range2d<int>& b) {
        TileScratch& s = scratch.local();
        size_t primary = 0, visibility = 0;
        const int x0 = b.cols().begin(), tile_width = b.cols().end() - x0;
        const int pixel_count = tile_width * (b.rows().end() - b.rows().begin());
        const int batch_pixels = int(std::max<size_t>(1, kBatchSamples / size_t(spp)));
        for (int first = 0; first < pixel_count; first += batch_pixels) {
          const int count = std::min(batch_pixels, pixel_count - first);
          const size_t samples = size_t(count) * size_t(spp);
          // Camera rays of the batch, each pixel's jitter from its own stream (as before tiles).
          s.directions.resize(samples);
          for (int p = 0; p < count; ++p) {
            const int px = x0 + (first + p) % tile_width, y = b.rows().begin() + (first + p) / tile_width;
            Rng camera_rng(uint64_t(y) * uint64_t(camera.width) + uint64_t(px), options.seed ^ 0x67617468ULL);
            for (int i = 0; i < spp; ++i) s.directions[size_t(p) * spp + i] = camera_rays.direction(px, y, i, camera_rng);
          }
          s.hits.resize(samples);
          if (options.packet_rays) {
            rays.intersect_packet(camera_rays.eye(), s.directions, 0.0f, infinity, s.hits);
          } else {
            for (size_t i = 0; i < samples; ++i)
              if (!rays.intersect(camera_rays.eye(), s.directions[i], 0.0f, infinity, s.hits[i])) s.hits[i] = RayHit{};
          }
          primary += samples;
          s.irradiance.assign(samples, Rgb::Zero());
          s.shaded.assign(samples, 0);
          for (int p = 0; p < count; ++p) {
            const int px = x0 + (first + p) % tile_width, y = b.rows().begin() + (first + p) / tile_width;
            const uint64_t pixel = uint64_t(y) * uint64_t(camera.width) + uint64_t(px);
            Pcg32 rng(link_seed(pixel, options.seed, 0x676174686572ULL), pixel);
            for (int i = 0; i < spp; ++i) {
              const uint32_t sample = uint32_t(p * spp + i);
              RayHit& hit = s.hits[sample];
              if (hit.triangle == kInvalidIndex) continue;
              face_the_viewer(options.twin, hit);  // a two-sided face's back is its twin's front
              if (!hit.front_facing) continue;
              const uint32_t t = hit.triangle;
              const Vec3f x = camera_rays.eye() + hit.t * s.directions[sample];
              const uint32_t leaf = context.leaf_at(t, x);
              s.shaded[sample] = 1;
              if (leaf == kInvalidIndex || !(h.face_reflectance[t].maxCoeff() > 0.0f)) continue;
              s.irradiance[sample] =
                  options.packet_rays
                      ? gather_links(context, t, leaf, x, h.face_normal[t], options, rng, visibility,
                                     QueuedVisibility{rays, sample, s.pending, s.queries})
                      : gather_links(context, t, leaf, x, h.face_normal[t], options, rng, visibility,
                                     ImmediateVisibility{rays});
              if (s.pending.size() >= kMaxPending) cast_pending(rays, s);
            }
          }
          cast_pending(rays, s);
          for (int p = 0; p < count; ++p) {
            const int px = x0 + (first + p) % tile_width, y = b.rows().begin() + (first + p) / tile_width;
            Rgb sum = Rgb::Zero();
            int rim = 0;
            bool emitter = false;
            // The pixel's angular width (rim_samples): the ray's spread to the next pixel.
            const float spread = options.rim_max_samples > spp
                                     ? (camera_rays.direction_at(float(px) + 1.0f, float(y)) -
                                        camera_rays.direction_at(float(px), float(y))).norm()
                                     : 0.0f;
            for (int i = 0; i < spp; ++i) {
              const uint32_t sample = uint32_t(p * spp + i);
              if (!s.shaded[sample]) continue;
              const uint32_t t = s.hits[sample].triangle;
              // Clamped to [0, irradiance_bound] (face_cluster_radiosity.h: twice what any point
              // of the scene can receive), as the solver's own faces are.
              const Rgb received = s.irradiance[sample].cwiseMax(0.0f).cwiseMin(result.irradiance_bound);
              sum += (h.face_emitted_radiosity[t] + h.face_reflectance[t] * received) / kPi;
              if (options.rim_max_samples > spp) {
                emitter = emitter || h.face_emitted_radiosity[t].maxCoeff() > 0.0f;
                const Vec3f& d = s.directions[sample];
                const Vec3f x = camera_rays.eye() + s.hits[sample].t * d;
                const uint32_t leaf = context.leaf_at(t, x);
                if (leaf == kInvalidIndex) continue;
                // The pixel's width on the surface: its spread at the hit's distance, stretched by
                // the obliquity (capped at 5×, grazing views).
                const Vec3f& n = h.face_normal[t];
                const float w = s.hits[sample].t * spread / std::max(0.2f, std::abs(n.dot(d)));
                rim = std::max(rim, rim_samples(context, rim_links, leaf, x, n, w, s.irradiance[sample], options));
              }
            }
            rim_need[size_t(y) * size_t(camera.width) + size_t(px)] = emitter ? -std::max(rim, 1) : rim;
            image.set_rgb(px, y, sum / float(spp));
          }
        }
        primary_total += primary;
        visibility_total += visibility;
      });
  // Near-contact rims (rim_samples): a pixel is sampled again when one of its samples asked for
  // it, or when it holds an emitter (whose faces have no links to ask with: a lamp's edge pixel
  // whose samples all fell on the lamp) next to a pixel that asked.
  if (options.rim_max_samples > spp) {
    const int width = camera.width, height = camera.height;
    std::vector<int> rim_count(rim_need.size(), 0);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const int own = rim_need[size_t(y) * width + x];
        int need = std::abs(own);
        if (own < 0)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = x + dx, ny = y + dy;
              if (nx >= 0 && ny >= 0 && nx < width && ny < height)
                need = std::max(need, std::abs(rim_need[size_t(ny) * width + nx]));
            }
        rim_count[size_t(y) * width + x] = need > spp ? need : 0;
      }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rim_count.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
      size_t primary = 0, visibility = 0, pixels = 0;
      for (size_t i = r.begin(); i != r.end(); ++i) {
        if (rim_count[i] == 0) continue;
        const int px = int(i % size_t(width)), y = int(i / size_t(width));
        image.set_rgb(px, y, rim_pixel(rays, camera, context, options, px, y, rim_count[i], primary,
                                       visibility));
        ++pixels;
      }
      primary_total += primary;
      visibility_total += visibility;
      rim_total += pixels;
    });
  }
  if (stats) {
    stats->primary_rays = primary_total;
    stats->rim_pixels = rim_total;
    stats->visibility_rays = visibility_total;
    stats->setup_seconds = setup_seconds;
    stats->render_seconds = render.seconds();
    stats->traced_links = context.traced_links;
    stats->folded_links = context.folded_links;
  }
  return image;
}

}  // namespace facerad
