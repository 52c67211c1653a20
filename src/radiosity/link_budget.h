// The memory the face cluster radiosity solver's link structure takes, checked against the run's
// MemoryBudget (--max-memory, default the machine's MemAvailable) while the solver refines, so that
// a scene whose links would not fit stops with "the link structure would need ~X GB, more than
// --max-memory Y GB" instead of being killed by the kernel's OOM killer.
//
// Called once per breadth-first level of a refinement round (face_cluster_radiosity.cpp), with
// the links the round holds so far (last round's, accepted and still to decide): the figure is a
// lower bound on the round's peak, and it is checked before the next level multiplies it.
#pragma once
#include <cstddef>
#include <cstdint>

#include "scene/memory_budget.h"

namespace facerad {

// Bytes per link while refining: the Link in the previous round's list, in the accepted list of
// this round, in the final links_/dormant_ list, and its Candidate + Decision while it is decided.
uint64_t link_bytes_while_refining();
// Bytes per element: the hierarchy's per-element arrays (kind, tree links, face range, corners,
// moments, centroid, cone, radius) plus the solver's gathered/total/power vectors and estimate.
uint64_t element_bytes();

// links × link_bytes_while_refining() + elements × element_bytes().
uint64_t link_structure_bytes(size_t links, size_t elements);

// The most links one refinement round may produce (accepted plus still to decide) before the
// solver stops splitting and accepts the round's remaining candidates as they are: a bound on the
// refinement's time and memory, linear in the scene. The oracle's bound (refinement_oracle.h) is a
// per-link test; where many elements lie within each other's bounding spheres it cannot fall by
// splitting (a "book" of 10^4 pages on one edge: every pair of pages, each behind its neighbour,
// is refined to single triangles, 10^8 pairs, > 5 min and > 1.7 GB at 10^4 pages; 608 s and
// 6.1 GB before it was killed at 10^6), and the memory check below only fails the run once the
// links would not fit (~20 GB here), it never bounds the time. The cap is
//     max(kFloorLinks, kLinksPerTriangle × triangles):
// 4M links (~0.6 GB while refining) is over 10× the link counts recorded for the suite's scenes
// (README and commit notes: museum 10k..3M ~300k; Cornell at ε 1.25e-4 164k; MGF corridor with
// the near-contact opt-in 131k), and
// 4 per triangle keeps room for scenes whose triangles each need a few links. A run that reaches
// the cap says so (a warning, and "link_cap_hit" in its --stats rounds): its links there are
// coarser than ε asked for.
constexpr size_t kFloorLinks = size_t(1) << 22;
constexpr size_t kLinksPerTriangle = 4;
size_t refinement_link_cap(size_t triangles);

// Throws std::runtime_error (MemoryBudget::check's message, naming the link and element counts)
// when the structure exceeds the budget. A null budget means unlimited.
void check_link_budget(const MemoryBudget* budget, size_t links, size_t elements);

}  // namespace facerad
