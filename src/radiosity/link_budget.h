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

// Throws std::runtime_error (MemoryBudget::check's message, naming the link and element counts)
// when the structure exceeds the budget. A null budget means unlimited.
void check_link_budget(const MemoryBudget* budget, size_t links, size_t elements);

}  // namespace facerad
