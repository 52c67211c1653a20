#pragma once
// The "book" of the link-cap and gather tests: `pages` triangles on the edge (0,0,0)-(0,1,0),
// third corners on the unit circle at y = 0.5 at angles 2π(k + 0.5)/pages, the two edge vertices
// shared (one connected fan, as tests/app/test_hostile_meshes.cpp's OBJ book).
// Page k's corners are 0 1 k (front normal (sin θ, 0, −cos θ)); with `alternate` every odd page is
// wound 1 0 k instead, so that pages 2j and 2j+1 face each other across a wedge of 360°/pages.

#include <cmath>
#include <cstdint>

#include "scene/math.h"
#include "scene/procedural_mesh.h"

namespace facerad::test {

inline SurfaceMesh book_mesh(int pages, bool alternate = false) {
  SurfaceMesh book;
  book.positions = {Vec3f(0, 0, 0), Vec3f(0, 1, 0)};
  for (int k = 0; k < pages; ++k) {
    const double angle = 2.0 * kPiD * (k + 0.5) / pages;
    book.positions.push_back(Vec3f(float(std::cos(angle)), 0.5f, float(std::sin(angle))));
    if (alternate && k % 2 == 1)
      book.indices.insert(book.indices.end(), {1u, 0u, uint32_t(k + 2)});
    else
      book.indices.insert(book.indices.end(), {0u, 1u, uint32_t(k + 2)});
  }
  return book;
}

}  // namespace facerad::test
