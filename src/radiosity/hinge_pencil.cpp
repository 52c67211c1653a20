#include "radiosity/hinge_pencil.h"

#include <algorithm>
#include <cmath>

namespace facerad {

namespace {

constexpr double kTwoPi = 2.0 * kPiD;
// The float margin of hinge_pencil.h: angles are exact to ~1e-15 rad; anything within 1e-9 of a
// boundary is left undecided.
constexpr double kMargin = 1e-9;

double wrap(double angle) {
  angle = std::fmod(angle, kTwoPi);
  return angle < 0.0 ? angle + kTwoPi : angle;
}

// The frame of the hinge through vertices p, q (a function of the two ids only, so every element
// on that hinge measures angles alike): a along p → q, e1 ⊥ a from the coordinate axis least
// aligned with a, e2 = a × e1.
struct HingeFrame {
  Vec3d origin, a, e1, e2;
  HingeFrame(const TriangleMesh& mesh, uint32_t p, uint32_t q) {
    origin = mesh.positions[p].cast<double>();
    a = (mesh.positions[q].cast<double>() - origin).normalized();
    int axis = 0;
    a.cwiseAbs().minCoeff(&axis);
    Vec3d u = Vec3d::Zero();
    u[axis] = 1.0;
    e1 = (u - u.dot(a) * a).normalized();
    e2 = a.cross(e1);
  }
  double angle(const Vec3f& w) const {
    const Vec3d d = w.cast<double>() - origin;
    return wrap(std::atan2(d.dot(e2), d.dot(e1)));
  }
};

// Winding and third corner of triangle t relative to the hinge p, q; false when t does not have
// both on its corners.
bool on_hinge(const TriangleMesh& mesh, uint32_t t, uint32_t p, uint32_t q, bool& forward, uint32_t& third) {
  const uint32_t* c = &mesh.indices[3 * size_t(t)];
  int ip = -1, iq = -1;
  for (int k = 0; k < 3; ++k) {
    if (c[k] == p) ip = k;
    if (c[k] == q) iq = k;
  }
  if (ip < 0 || iq < 0 || ip == iq) return false;
  forward = (ip + 1) % 3 == iq;  // the cycle runs p → q
  third = c[3 - ip - iq];
  return true;
}

// The smallest arc holding every angle (sorted in place): the complement of the largest gap.
HingeArc covering_arc(std::vector<double>& angles) {
  HingeArc arc;
  if (angles.empty()) return arc;
  std::sort(angles.begin(), angles.end());
  double largest_gap = kTwoPi - (angles.back() - angles.front());
  size_t after_gap = 0;  // index of the first angle after the largest gap
  for (size_t i = 1; i < angles.size(); ++i)
    if (angles[i] - angles[i - 1] > largest_gap) {
      largest_gap = angles[i] - angles[i - 1];
      after_gap = i;
    }
  arc.start = angles[after_gap];
  arc.length = kTwoPi - largest_gap;
  return arc;
}

HingeArc point_arc(double angle) { return HingeArc{angle, 0.0}; }

// An arc holding both (the shorter of the two ways to join them; conservative, not always the
// smallest such arc).
HingeArc joined(const HingeArc& a, const HingeArc& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  const double from_a = std::max(a.length, wrap(b.start - a.start) + b.length);
  const double from_b = std::max(b.length, wrap(a.start - b.start) + a.length);
  HingeArc arc = from_a <= from_b ? HingeArc{a.start, from_a} : HingeArc{b.start, from_b};
  if (arc.length >= kTwoPi) arc = HingeArc{0.0, kTwoPi};
  return arc;
}

}  // namespace

HingeSummary hinge_summary(const ElementHierarchy& h, uint32_t e) {
  HingeSummary s;
  if (is_planar(h.kind[e])) {
    s.kind = HingeSummary::Kind::kTriangle;
    s.triangle = h.node[e];
    return s;
  }
  const TriangleMesh& mesh = *h.mesh;
  const uint32_t first = h.first_face[e], total = h.face_total[e];
  if (total < 2) return s;
  // The vertices common to every face: empties within a few faces unless they share an edge.
  std::array<uint32_t, 3> common;
  int common_count = 3;
  const uint32_t t0 = h.face_order[first];
  for (int k = 0; k < 3; ++k) common[k] = mesh.indices[3 * size_t(t0) + k];
  for (uint32_t i = 1; i < total && common_count >= 2; ++i) {
    const uint32_t* c = &mesh.indices[3 * size_t(h.face_order[first + i])];
    int kept = 0;
    for (int k = 0; k < common_count; ++k)
      if (common[k] == c[0] || common[k] == c[1] || common[k] == c[2]) common[kept++] = common[k];
    common_count = kept;
  }
  // Three common vertices: copies of one triangle, whose hinge is ambiguous; left undecided.
  if (common_count != 2) return s;
  s.p = std::min(common[0], common[1]);
  s.q = std::max(common[0], common[1]);
  const HingeFrame frame(mesh, s.p, s.q);
  std::array<std::vector<double>, 2> angles;
  for (uint32_t i = 0; i < total; ++i) {
    bool forward = false;
    uint32_t third = kInvalidIndex;
    on_hinge(mesh, h.face_order[first + i], s.p, s.q, forward, third);
    angles[forward ? 0 : 1].push_back(frame.angle(mesh.positions[third]));
  }
  s.kind = HingeSummary::Kind::kHinge;
  for (int w = 0; w < 2; ++w) s.arc[w] = covering_arc(angles[w]);
  return s;
}

bool hinge_arcs_exchange_nothing(const HingeArc& forward, const HingeArc& backward) {
  if (forward.empty() || backward.empty()) return true;
  const double span = forward.length + backward.length;  // of the differences θ₋ − θ₊
  if (!(span <= kPiD - 2.0 * kMargin)) return false;
  const double low = wrap(backward.start - forward.start - forward.length);
  return low >= kPiD + kMargin && low + span <= kTwoPi - kMargin;
}

// The summary of a union of two face sets from theirs: the common vertices are the intersection
// of the two sets' (a triangle's three, a hinge's two), the arcs join.
HingeSummary merged(const TriangleMesh& mesh, const HingeSummary& x, const HingeSummary& y) {
  HingeSummary none;
  using Kind = HingeSummary::Kind;
  if (x.kind == Kind::kNone || y.kind == Kind::kNone) return none;
  HingeSummary s;
  s.kind = Kind::kHinge;
  if (x.kind == Kind::kHinge && y.kind == Kind::kHinge) {
    if (x.p != y.p || x.q != y.q) return none;
    s.p = x.p;
    s.q = x.q;
  } else if (x.kind == Kind::kHinge || y.kind == Kind::kHinge) {
    const HingeSummary& hinge = x.kind == Kind::kHinge ? x : y;
    s.p = hinge.p;
    s.q = hinge.q;
  } else {
    const uint32_t* a = &mesh.indices[3 * size_t(x.triangle)];
    const uint32_t* b = &mesh.indices[3 * size_t(y.triangle)];
    std::array<uint32_t, 3> common;
    int n = 0;
    for (int i = 0; i < 3; ++i)
      if (a[i] == b[0] || a[i] == b[1] || a[i] == b[2]) common[n++] = a[i];
    if (n != 2) return none;  // 3: copies of one triangle (see hinge_summary)
    s.p = std::min(common[0], common[1]);
    s.q = std::max(common[0], common[1]);
  }
  const HingeFrame frame(mesh, s.p, s.q);
  auto arcs_of = [&](const HingeSummary& part, std::array<HingeArc, 2>& out) {
    if (part.kind == Kind::kHinge) {
      out = part.arc;
      return true;
    }
    bool forward = false;
    uint32_t third = kInvalidIndex;
    if (!on_hinge(mesh, part.triangle, s.p, s.q, forward, third)) return false;
    out[0] = out[1] = HingeArc{};
    out[forward ? 0 : 1] = point_arc(frame.angle(mesh.positions[third]));
    return true;
  };
  std::array<HingeArc, 2> ax, ay;
  if (!arcs_of(x, ax) || !arcs_of(y, ay)) return none;
  for (int w = 0; w < 2; ++w) s.arc[w] = joined(ax[w], ay[w]);
  return s;
}

void HingePencils::grow(const ElementHierarchy& h) {
  const size_t old = index_.size(), n = h.element_count();
  index_.resize(n, kInvalidIndex);
  // Volume nodes are materialised whole with their children (higher ids), cluster nodes one
  // level at a time: in reverse, a volume node's children are done before it and its summary is
  // their merge (O(1) each: a book of 10^6 pages is 10^6 cluster roots under ~10^6 volume
  // nodes); a cluster's comes from its faces (hinge_summary).
  std::vector<HingeSummary> fresh(n - old);
  for (size_t e = n; e-- > old;) {
    HingeSummary& s = fresh[e - old];
    const bool volume_done = h.kind[e] == ElementKind::kVolume && h.has_children(uint32_t(e)) &&
                             h.first_child[e] >= old;
    if (volume_done) {
      auto child = [&](uint32_t c) {
        if (c >= old) return fresh[c - old];
        return is_planar(h.kind[c]) ? hinge_summary(h, c) : index_[c] == kInvalidIndex ? HingeSummary{} : hinges_[index_[c]];
      };
      const uint32_t first = h.first_child[e];
      s = child(first);
      for (uint32_t k = 1; k < h.child_count[e]; ++k) s = merged(*h.mesh, s, child(first + k));
    } else {
      s = hinge_summary(h, uint32_t(e));
    }
  }
  for (size_t e = old; e < n; ++e)
    if (!is_planar(h.kind[e]) && fresh[e - old].kind == HingeSummary::Kind::kHinge) {
      index_[e] = uint32_t(hinges_.size());
      hinges_.push_back(fresh[e - old]);
    }
}

bool HingePencils::exchange_nothing(const ElementHierarchy& h, uint32_t a, uint32_t b) const {
  const bool planar_a = is_planar(h.kind[a]), planar_b = is_planar(h.kind[b]);
  const HingeSummary* ha = planar_a || index_[a] == kInvalidIndex ? nullptr : &hinges_[index_[a]];
  const HingeSummary* hb = planar_b || index_[b] == kInvalidIndex ? nullptr : &hinges_[index_[b]];
  if ((!planar_a && !ha) || (!planar_b && !hb)) return false;
  if (!ha && !hb) return false;  // two planar elements: planar_pair_exchanges_nothing's case
  const HingeSummary& hinge = ha ? *ha : *hb;
  if (ha && hb && (ha->p != hb->p || ha->q != hb->q)) return false;
  // The arcs of each end in the hinge's frame: a triangle's from its third corner.
  const HingeFrame frame(*h.mesh, hinge.p, hinge.q);
  auto arcs_of = [&](bool planar, const HingeSummary* s, uint32_t e, std::array<HingeArc, 2>& out) {
    if (!planar) {
      out = s->arc;
      return true;
    }
    bool forward = false;
    uint32_t third = kInvalidIndex;
    if (!on_hinge(*h.mesh, h.node[e], hinge.p, hinge.q, forward, third)) return false;
    out[0] = out[1] = HingeArc{};
    out[forward ? 0 : 1] = point_arc(frame.angle(h.mesh->positions[third]));
    return true;
  };
  std::array<HingeArc, 2> arcs_a, arcs_b;
  if (!arcs_of(planar_a, ha, a, arcs_a) || !arcs_of(planar_b, hb, b, arcs_b)) return false;
  // Light either way between the two sets: forward faces of one against backward faces of the
  // other (hinge_pencil.h); for a == b both calls read the same arcs.
  return hinge_arcs_exchange_nothing(arcs_a[0], arcs_b[1]) && hinge_arcs_exchange_nothing(arcs_b[0], arcs_a[1]);
}

}  // namespace facerad
