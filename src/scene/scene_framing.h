// The automatic camera of a scene without one (OBJ, MGF): which way is up, and whether to look at
// the scene from outside or from inside.
//
// Up: floors, ceilings and table tops are the largest surfaces facing one axis in a room or a
// landscape, while walls split their area over the two horizontal axes. So +z is up when the
// faces facing ±z (|n_z| > 0.9) carry no less area than those facing ±x and either 1.5× the area
// of those facing ±y, or at least as much while the bounding box is flat in z (its z extent under
// half of both others: a building storey, whose many walls can outweigh its floor); otherwise +y
// stays up (OBJ's convention: a cube, a Cornell box, a scanned
// statue keep the framing they always had). Of ../shared/mgf, the classroom, corridor and hospital
// come out z-up; the office y-up (its faces facing ±y carry 2.5× those facing ±z).
//
// Inside or outside (z-up only): a scene is a room when z-facing faces cover at least half of the
// bounding box's footprint both at its floor (lowest 2% of the height) and at its ceiling (highest
// 2%): from outside one would only see the roof. A room is shown from eye height (60% of the
// height) at the most open point of a 7 × 7 grid over the footprint (enclosed above, below and
// all around, the longest mean distance to the walls of 32 level rays: the largest room, away
// from its walls), looking along its longest level ray and a little down, 65° vertical field of
// view. (It casts ~1,600 rays on its own RayScene.) Anything else is framed from outside (from −y, above, the
// whole bounding sphere in view), as Camera::framing does for y-up scenes.
#pragma once
#include "scene/camera.h"
#include "scene/triangle_mesh.h"

namespace facerad {

enum class UpAxis { kY, kZ };

struct FramingAnalysis {
  UpAxis up = UpAxis::kY;
  bool room = false;            // z-up and closed by a floor and a ceiling: camera inside
  double facing_area_m2[3] = {0, 0, 0};  // area of faces with |n_axis| > 0.9, per axis
  double floor_cover = 0, ceiling_cover = 0;  // fractions of the footprint (z-up only)
};

FramingAnalysis analyze_framing(const TriangleMesh& mesh);

// The camera described above, width × height pixels.
Camera frame_scene(const TriangleMesh& mesh, int width = 512, int height = 512);

}  // namespace facerad
