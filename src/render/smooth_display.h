// Smooth display of a RadiositySolution (Cohen & Wallace 1993, §10.1): each triangle corner gets
// the area-weighted average radiosity of the triangles around its vertex that share the
// triangle's material and whose normals lie within the crease angle of its own, and the radiance
// inside a triangle is the barycentric interpolation of its three corners, divided by π.
// A crease or a material boundary keeps each side's own values, so a wall's edge does not bleed
// into the floor it meets at 90°, and the lit side of a thin wall never averages with its dark
// back (the back faces point the other way: 180° apart).
#pragma once
#include <span>
#include <vector>

#include "radiosity/radiosity_solution.h"
#include "render/image.h"
#include "scene/camera.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

// Per triangle corner (3 per triangle, in mesh order): the smoothed front radiosity B (W/m²).
std::vector<Rgb> smooth_corner_radiosity(const Scene& scene, const RadiositySolution& solution,
                                         float crease_angle_deg);

// Box-filtered pixels of samples_per_pixel stratified camera rays; back faces and background
// black (one-sided), two-sided materials show their flat back radiosity.
Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const RadiositySolution& solution,
                    int samples_per_pixel, float crease_angle_deg = 30.0f, std::span<const uint32_t> twin = {});

}  // namespace facerad
