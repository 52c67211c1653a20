// Smooth display of a radiosity solution (Cohen & Wallace 1993, §10.1) over its LEAF elements:
// the input triangles and the sub-triangles the solver split them into (4-way midpoint
// subdivision, radiosity/element_hierarchy.h), held here as a quadtree per triangle.
//
//  - Each leaf corner gets the area-weighted average radiosity of the leaves around its vertex
//    that share the leaf's material and whose normals lie within the crease angle of its own. A
//    crease or a material boundary keeps each side's own values, so a wall's edge does not bleed
//    into the floor it meets at 90°, and the lit side of a thin wall never averages with its dark
//    back (the back faces point the other way: 180° apart).
//  - Mean-preserving: the solver's B of a leaf is its area-average radiosity, which plain vertex
//    averages blur (a peak sinks, a crease's corner only sees the leaves inside it). Two Jacobi
//    steps move the corners toward the interpolant whose mean over every leaf is the leaf's B.
//  - No T-junctions: where a leaf's edge has finer leaves on its other side, the finer leaves'
//    corners inside that edge ("hanging" vertices) take the linear interpolation of the coarse
//    edge's two corner values, so both sides show the same values along the edge.
//  - Inside a leaf: barycentric interpolation of its three corners. Radiance is B/π.
//
// Leaf vertices are identified exactly, without positions: a corner is a point of the dyadic
// lattice of its input triangle (integer barycentrics summing to 2^30), named by the mesh vertex
// it is, or the mesh edge (its two vertex ids) and the position along it, or the triangle and the
// lattice point inside it. Two triangles sharing a welded edge then name its points alike.
#pragma once
#include <array>
#include <span>
#include <vector>

#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/radiosity_solution.h"
#include "render/image.h"
#include "scene/camera.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad {

struct SmoothLeaves {
  // The quadtree: per mesh triangle its root cell; per cell the first of its 4 consecutive
  // children (kInvalidIndex for a leaf cell) or, for a leaf cell, its leaf id. The children of a
  // cell are ordered like ElementHierarchy::materialize_children: (c0, ab, ca), (ab, c1, bc),
  // (ca, bc, c2), (ab, bc, ca), each counter-clockwise like its parent.
  std::vector<uint32_t> triangle_cell;
  std::vector<uint32_t> cell_first_child;
  std::vector<uint32_t> cell_leaf;
  // Per leaf.
  std::vector<uint32_t> leaf_triangle;
  std::vector<uint8_t> leaf_level;  // midpoint subdivisions below its input triangle
  std::vector<Rgb> leaf_radiosity;  // the solution's constant front B of the leaf (W/m²)
  // Per leaf corner (3 per leaf, counter-clockwise): the smoothed B the display interpolates.
  std::vector<Rgb> corner_radiosity;
  size_t hanging_vertices = 0;  // corners set by the T-junction rule (for tests and statistics)

  size_t leaf_count() const { return leaf_triangle.size(); }
  // The leaf holding barycentric point (u, v) of mesh triangle t (u, v: weights of corners 1 and
  // 2, as RayHit has them), and the point's barycentric weights in that leaf's own corners.
  uint32_t leaf_at(uint32_t t, float u, float v, std::array<float, 3>& weights) const;
  // Smoothed B at (u, v) of triangle t.
  Rgb radiosity_at(uint32_t t, float u, float v) const;
};

// Leaves of a face cluster radiosity solution: every materialised planar leaf element at its own
// B = Eᵉ + ρ·max(0, n·Ẽ_leaf); a triangle below a frontier cluster is one leaf at its pushed B.
SmoothLeaves smooth_leaves(const Scene& scene, const FcrResult& result, float crease_angle_deg);
// Leaves of a per-triangle solution (progressive): one leaf per triangle.
SmoothLeaves smooth_leaves(const Scene& scene, const RadiositySolution& solution, float crease_angle_deg);

// Box-filtered pixels of samples_per_pixel stratified camera rays; back faces and background
// black (one-sided), two-sided materials show their flat back radiosity (solution.radiosity_back).
Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const SmoothLeaves& leaves,
                    const RadiositySolution& solution, int samples_per_pixel, std::span<const uint32_t> twin = {});
// The two usual calls: per leaf element of an fcr solution, per triangle of any other.
Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const FcrResult& result,
                    int samples_per_pixel, float crease_angle_deg = 30.0f, std::span<const uint32_t> twin = {});
Image render_smooth(const Scene& scene, const RayScene& rays, const Camera& camera, const RadiositySolution& solution,
                    int samples_per_pixel, float crease_angle_deg = 30.0f, std::span<const uint32_t> twin = {});

}  // namespace facerad
