// Imprinting the outline of a polygon onto a larger parallel polygon just across a thin gap, for
// face cluster radiosity. A lamp hung a centimetre under a ceiling (MGF's corridor, cube and
// hospital) sends its upper side's light into the gap, where the path tracer sees it trapped: it
// lights the ceiling right above the lamp, which faces the lamp's back and sees the room only
// through the gap's thin rim. fcr's ceiling elements are far larger than the lamp, so that bright
// spot is averaged over an element that also sees the room, and its light escapes (corridor
// walls +17.6%). Splitting the ceiling along the lamp's projected outline puts one set of ceiling
// faces exactly over the lamp, so clusters and elements can follow the outline: the faces over
// the lamp see the room only through the rim, the rest see the lamp's edge-on sides and the room.
// Measured (tests/scene/test_mgf_scenes.cpp, corridor floor / walls against the path tracer, one
// binary): the imprint alone does NOT fix it (+9.0% / +17.5% -> +11.4% / +10.1% at --error 1e-3;
// the faces give the refinement the outline, but at the defaults it does not split down to it,
// and a leaf element's visibility points are uniform by area: visibility.h). With fcr's
// near-contact splits (FcrOptions::near_contact_*, reach 1 at both ends, min area 1e-7) it helps:
// −6.6% / +2.7% without the imprint, −1.5% / −4.0% with it. The cube's 1 m lamp: walls and floor
// +5.2..+6.2% -> −1.0..−3.4% with the imprint alone (−0.4..−2.3% with the near-contact splits
// alone). So facerad render applies it only on request (--imprint-lamps); at --error 1e-3 the
// classroom's judged surfaces (96 pairs: its lamp strips under their housings) come out 0.8-4.5%
// darker with it, the office's 5.5-8.2% darker (two pairs: +2.7..+4.0% -> −2.8..−4.2%).
//
// Pairs: an EMITTING polygon S (the edge-connected, coplanar triangles of one material in one
// object; a lamp quad's two triangles are one polygon, so its diagonal is not an outline) is
// imprinted onto every triangle B of a LARGER polygon that is parallel to it (normals within
// `max_angle_deg`), shows S its front (or is two-sided), overlaps S's outline in projection, and
// lies behind S by a gap in (min_gap, max_gap_fraction · √area(S)]: `max_gap_fraction` 0.1 takes
// the corridor's lamps (2 cm under a 40 cm lamp: 0.05), the cube's (1 cm under 1 m: 0.01) and the
// hospital's (1 mm) and leaves gaps wider than a tenth of the lamp, whose light really escapes
// (hospital lamps lowered to 5 cm: the path tracer itself +16%), to the solver. `min_gap`: exactly
// coplanar faces are coincident copies or one surface, not a gap (scene/coincident_faces.h).
// Emitters only: the trapped light is the lamp's own (a dark blocker in near contact only
// shadows, which the oracle's near-contact rule handles), the pairs stay few (the classroom: 96,
// its lamp strips under their housings; the office: 2), and imprinting every polygon split 3183
// of the classroom's 9253 triangles and left slivers of 5e-9 m² (measured, not kept).
// Split: B is cut by the full line through each of S's outline edges that crosses B (cutting
// the convex pieces the earlier lines left), so B's pieces form a line arrangement that conforms
// inside B. Points where a line crosses one of B's original edges are computed from that edge's
// two end vertices (in the topology's order) and the line alone, so the neighbour across the edge,
// cut by the same line, gets the same vertex; every point left on an edge of an unsplit
// neighbour (or of a piece whose neighbour was cut by another line) is inserted into that face's
// outline, so the mesh has no T-junction where it had none (clustering's dual graph joins faces
// only across shared edges). Pieces are triangulated as fans from a corner whose two sides carry
// no inserted point, else from their centroid (never a zero-area triangle). Every new triangle
// keeps its original's material (so two-sidedness), object and source face, lies inside it, and
// the pieces of a triangle add up to its area (to float round-off).
//
// Cost: first a triangle-level early out (emitting triangles' gap boxes in a bounding volume
// tree, every triangle's box queried in parallel, no topology): no emitting triangle with a
// parallel partner, no work. Otherwise the topology, the polygons, and a tree over the emitting
// polygons' gap boxes queried by every triangle: O(n log k) for k lamps, never O(n²). Measured
// (CPU, loaded 2-core machine): bunny00 (75k, no emitter) 0.001 s; the corridor 0.008 s (1792 ->
// 2538 triangles); the classroom 0.013 s; the office 0.066 s; the 1M museum 2.2 s (260 pairs
// with its lights, 212 triangles split). A triangle under k outline lines becomes O(k²) pieces.
// Known: the 1M museum's result holds 101 slivers under 1e-8 m² (down to 1.5e-10, positive
// area), not understood; the shipped MGF scenes have none (smallest piece 2.4e-7 m², the office).
#pragma once
#include <optional>
#include <vector>

#include "scene/scene.h"

namespace facerad {

struct ImprintOptions {
  float max_gap_fraction = 0.1f;  // gap ≤ this × √area(smaller polygon) (see above)
  float min_gap_fraction = 1e-6f;  // gap > this × the scene's diagonal: coplanar faces are no gap
  float max_angle_deg = 1.0f;      // parallel: normals within this angle (also for coplanar neighbours)
};

struct ImprintResult {
  Scene scene;                       // the imprinted scene
  std::vector<uint32_t> original;    // per triangle of `scene`: the input triangle it lies in
  size_t pairs = 0;                  // (outline polygon, receiving triangle) pairs imprinted
  size_t split_triangles = 0;        // input triangles replaced by pieces (receivers and T-junction fixes)
};

// nullopt when no pair is found (nothing is copied: a million-triangle mesh without lamps costs
// its topology and one tree query per triangle).
std::optional<ImprintResult> imprint_near_parallel_faces(const Scene& scene, const ImprintOptions& options = {});

}  // namespace facerad
