// Coincident copies of a surface as one surface, for the radiosity methods. A scene may hold the
// same triangle twice (the MGF hospital includes its furniture twice with the same transforms:
// 77,134 of its 155,244 triangles are copies). The path tracer is right about such a pair: a ray
// hits one of the two, so the pair reflects once. A radiosity solve is not: visibility cannot
// separate the copies (a ray leaving one starts on the other), so both receive the full
// irradiance and both emit B·A, the pair reflects twice, and two copied surfaces facing each
// other across a thin gap gain light every Jacobi sweep (2ρF > 1). So the radiosity methods solve
// a merged scene in which every group of copies is one triangle, and display that scene.
//
// A copy: a triangle whose three corner POSITIONS equal an earlier triangle's in the same cyclic
// order (the same corners in any rotation: the same front side). The same corners in the
// opposite winding are NOT copies: they are a back-to-back sheet (two one-sided faces, each lit
// from its own half-space), which the path tracer also sees as two surfaces. Positions are
// compared exactly (−0 equals +0); nearly coincident triangles stay two triangles. A triangle
// with repeated corners (zero area) equals its own reversal, so it merges with copies of either
// winding; it carries no light either way.
//
// Which copy stands for the group: the lowest-index triangle (the first in file order), with its
// OWN material. When copies differ in material, which one the path tracer shows is Embree's
// arbitrary choice between two hits at the same distance (it can differ from ray to ray), so no
// single material is "the" path tracer's; the first copy's is deterministic and independent of
// the BVH. That also settles two-sidedness: a two-sided first copy over a one-sided later one
// keeps its back side (the pair reflects on both sides, as the path tracer's hits on the
// two-sided copy do); a one-sided first copy over a two-sided one has no back side (as its hits
// on the one-sided copy do). A two-sided triangle over a one-sided one of OPPOSITE winding is not
// merged (see above) and is not handled here: split_two_sided then puts the two-sided face's back
// twin on the one-sided face, a coincident pair on that side.
//
// Layout of the merged scene: the kept triangles in their original order, with their materials,
// objects and source faces; vertices compacted (only those the kept triangles use, in their
// original order, so the loader's per-object welding is unchanged); every object kept at its
// index with its range shrunk to its kept triangles (an object all of whose triangles were copies
// has triangle_count 0), so object indices mean the same in both scenes. Materials, camera and
// path are the user's. Per-triangle solutions on the merged scene go back to the user's scene
// with unmerge_coincident_faces: every dropped copy takes its kept twin's value.
#pragma once
#include <span>
#include <vector>

#include "scene/scene.h"

namespace facerad {

// Per triangle: the lowest-index triangle that is a copy of it (see above), itself when none is
// earlier. Hashed on the canonical (lexicographically smallest) rotation of the corners: O(n).
std::vector<uint32_t> find_coincident_faces(const TriangleMesh& mesh);
// Triangles that are copies of an earlier one (the number the merge drops).
size_t coincident_copy_count(const TriangleMesh& mesh);

struct CoincidentMerge {
  Scene scene;                      // the merged scene (see the file comment)
  std::vector<uint32_t> kept;       // per user triangle: the lowest-index copy it stands for (dropped → kept)
  std::vector<uint32_t> merged;     // per user triangle: the merged-scene triangle standing for it
  std::vector<uint32_t> original;   // per merged triangle: the user triangle it is
  size_t user_triangle_count = 0;
  size_t dropped = 0;               // user triangles that were copies
};

// The merged scene. A scene without copies comes back as an unchanged copy (dropped == 0).
CoincidentMerge merge_coincident_faces(const Scene& scene);

// Per-triangle values of the merged scene (e.g. radiosity B) back onto the user's triangles:
// user[t] = merged_values[merge.merged[t]].
void unmerge_coincident_faces(const CoincidentMerge& merge, std::span<const Rgb> merged_values,
                              std::vector<Rgb>& user_values);

}  // namespace facerad
