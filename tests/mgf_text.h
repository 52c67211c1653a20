#pragma once
// MGF scene text built in code for the tests: quads and boxes with their own named vertices (the
// loader welds each object's corners by position, so a box of six quads is one closed sheet).

#include <cstdio>
#include <initializer_list>
#include <string>

#include "scene/math.h"

namespace facerad::test {

struct MgfText {
  std::string text;
  int vertices = 0;
  void line(const std::string& s) { text += s + "\n"; }
  // A polygon face; its front is the side from which the corners run counter-clockwise.
  void polygon(std::initializer_list<Vec3f> corners) {
    std::string face = "f";
    for (const Vec3f& p : corners) {
      const std::string name = "v" + std::to_string(vertices++);
      char buffer[128];
      std::snprintf(buffer, sizeof buffer, "v %s =\n\tp %.9g %.9g %.9g\n", name.c_str(), p.x(), p.y(), p.z());
      text += buffer;
      face += " " + name;
    }
    line(face);
  }
  // Quad o, o+u, o+u+v, o+v: its front (counter-clockwise side) faces u × v.
  void quad(const Vec3f& o, const Vec3f& u, const Vec3f& v) { polygon({o, o + u, o + u + v, o + v}); }
  // The box [lo, lo + size]: fronts outward, or inward (a room) with `inward`.
  void box(const Vec3f& lo, const Vec3f& size, bool inward) {
    const Vec3f x(size.x(), 0, 0), y(0, size.y(), 0), z(0, 0, size.z()), hi = lo + size;
    const Vec3f o[6] = {lo, Vec3f(hi.x(), lo.y(), lo.z()), lo, Vec3f(lo.x(), hi.y(), lo.z()), lo,
                        Vec3f(lo.x(), lo.y(), hi.z())};
    const Vec3f u[6] = {z, y, x, z, y, x}, v[6] = {y, z, z, x, x, y};  // u × v: −x, +x, −y, +y, −z, +z
    for (int i = 0; i < 6; ++i) inward ? quad(o[i], v[i], u[i]) : quad(o[i], u[i], v[i]);
  }
  // The unit cube [0,1]³ with every wall's front facing inward.
  void inward_unit_cube() { box(Vec3f(0, 0, 0), Vec3f(1, 1, 1), /*inward=*/true); }
};

}  // namespace facerad::test
