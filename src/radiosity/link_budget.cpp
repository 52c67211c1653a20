#include "radiosity/link_budget.h"

#include <algorithm>
#include <array>
#include <string>

#include "radiosity/element_hierarchy.h"
#include "radiosity/link.h"

namespace facerad {

namespace {
// The solver's private per-candidate records (face_cluster_radiosity.cpp): a Candidate is three
// uint32_t, a Decision an Action byte plus a Link.
constexpr uint64_t kCandidateBytes = 3 * sizeof(uint32_t);
constexpr uint64_t kDecisionBytes = sizeof(uint32_t) + sizeof(Link);
}  // namespace

uint64_t link_bytes_while_refining() { return 3 * sizeof(Link) + kCandidateBytes + kDecisionBytes; }

uint64_t element_bytes() {
  const uint64_t hierarchy = sizeof(ElementKind) + 4 * sizeof(uint32_t) /* parent, first_child, node, first_face */ +
                             sizeof(uint8_t) + sizeof(uint32_t) /* child_count, face_total */ +
                             sizeof(std::array<Vec3f, 3>) + sizeof(ElementMoments) + sizeof(Vec3f) +
                             sizeof(NormalCone) + sizeof(float);
  const uint64_t solver = 3 * sizeof(ChannelVectors) + sizeof(float);  // gathered, total, power; estimate
  return hierarchy + solver;
}

uint64_t link_structure_bytes(size_t links, size_t elements) {
  return uint64_t(links) * link_bytes_while_refining() + uint64_t(elements) * element_bytes();
}

size_t refinement_link_cap(size_t triangles) { return std::max(kFloorLinks, kLinksPerTriangle * triangles); }

void check_link_budget(const MemoryBudget* budget, size_t links, size_t elements) {
  if (!budget) return;
  budget->check(link_structure_bytes(links, elements),
                "the link structure (" + std::to_string(links) + " links, " + std::to_string(elements) + " elements so far)");
}

}  // namespace facerad
