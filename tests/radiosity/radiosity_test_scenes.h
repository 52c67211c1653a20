// Scenes built in code for the radiosity tests, and the per-surface comparison against the path
// tracer. Everything here is generated (no files) except cornell_box(), which loads the
// repository's own scenes/cornell-box/cornell-box.json.
#pragma once
#include <string>
#include <vector>

#include "radiosity/radiosity_solution.h"
#include "scene/procedural_mesh.h"
#include "scene/ray_scene.h"
#include "scene/scene.h"

namespace facerad::test {

uint32_t add_material(Scene& scene, const std::string& name, const Rgb& reflectance, const Rgb& emission_radiance,
                      bool two_sided = false);

// Adds the planar quad p0 p1 p2 p3 (counter-clockwise seen from its front) as a new object: an
// n×n grid of sub-quads, two triangles each (2n² triangles). Returns the object index.
uint32_t add_quad(Scene& scene, const std::string& name, const Vec3f& p0, const Vec3f& p1, const Vec3f& p2,
                  const Vec3f& p3, uint32_t material, int subdivisions);

// Gives every triangle of `object` the material `material`.
void set_object_material(Scene& scene, uint32_t object, uint32_t material);

// The unit cube [0,1]³, six inward-facing walls (objects "x-", "x+", ...) of one material with
// reflectance ρ and emitted radiance Le: the furnace, where every point has B = π·Le / (1 − ρ).
Scene furnace_cube(float reflectance, float emission_radiance, int subdivisions);

// Materials of the two-square scenes: 0 "source" (ρ = 0, Le = 1/π so that Eᵉ = 1 W/m²) and
// 1 "receiver" (ρ = kReceiverReflectance, no emission). With a black source there is exactly one
// bounce, so the receiver's mean radiosity is ρ·Eᵉ·F(receiver → source).
inline constexpr float kReceiverReflectance = 0.5f;

// Object 0 "lower": [0,1]² at z = 0 facing +z (source); object 1 "upper": at z = distance facing −z
// (receiver). F = 0.199825 for distance 1 (Hottel / Howell's catalogue C-11).
Scene parallel_unit_squares(float distance, int subdivisions);
// Object 0 "floor": [0,1]² at z = 0 facing +z (source); object 1 "wall": x ∈ [0,1], z ∈ [0,1] at
// y = 0 facing +y (receiver); they share the edge y = z = 0. F = 0.200044 (Howell C-14).
Scene perpendicular_unit_squares(int subdivisions);

// A room with most of its walls missing, so light escapes: floor [−1,1]² (ρ 0.6), a wall at x = −1
// (ρ 0.8), a light 0.5 × 0.5 at z = 1 facing down (Le 1, ρ 0.3). Every face reflects (ρ > 0), so
// each face's irradiance is recoverable from its radiosity: H = (B − Eᵉ)/ρ.
Scene open_room(int subdivisions);

// Adds a closed, outward-facing mesh as a new object of material `material`. Returns its index.
uint32_t add_surface_mesh(Scene& scene, const std::string& name, const SurfaceMesh& mesh, uint32_t material);

// The museum's problem in miniature: a closed 4 m cube room (walls gridded n×n, fronts inward) of
// material "room" with a closed (2, 3) trefoil knot "statue" (about knot_triangles, tube 0.105 m)
// floating at its centre, of material "statue". Every front has ρ = reflectance and Le =
// emission_radiance: a furnace (B = π·Le/(1 − ρ) everywhere) whose statue receives light from every
// direction and also sees itself, as the museum's statues do.
Scene furnace_room_with_knot(float reflectance, float emission_radiance, int wall_subdivisions, size_t knot_triangles);

// The same furnace room with the museum's ring (a torus of major radius 0.32 m, tube radius
// 0.12 m rippled by 15%, about ring_triangles) floating at its centre, axis +z, material "statue":
// a small, curved, closed object whose inner faces see mostly the ring itself across the hole.
Scene furnace_room_with_ring(float reflectance, float emission_radiance, int wall_subdivisions, size_t ring_triangles);

// scenes/cornell-box/cornell-box.json through load_scene.
Scene cornell_box();

// Area-weighted mean radiance B/π of each object's front side (W·sr⁻¹·m⁻²), per channel.
std::vector<Rgb> object_mean_radiance(const Scene& scene, const RadiositySolution& solution);

// Face cluster radiosity as the app runs it (greedy face clusters of the scene's mesh, default
// options but ε): object_mean_radiance of the solution, its statistics in *stats if given.
std::vector<Rgb> fcr_object_means(const Scene& scene, double error, RadiosityStats* stats = nullptr);

struct PathTracedMeans {
  std::vector<Rgb> mean;            // per object, mean outgoing radiance of its front side
  std::vector<Rgb> standard_error;  // per object and channel, of the mean (from the sample variance)
  size_t points_per_object = 0;
};

// The path tracer's (render/path_tracer.h, PathTracer::radiance) outgoing radiance at uniformly
// area-distributed points on each object's front side, averaged: a Monte Carlo estimate of the
// same quantity object_mean_radiance computes from a solution, with no camera involved. For a
// Lambertian surface the radiance leaving x is the same in every direction, so each point is
// probed along its normal: a ray from x + δn toward −n that hits x. Deterministic for a seed.
PathTracedMeans object_mean_radiance_path_traced(const Scene& scene, const RayScene& rays, size_t points_per_object,
                                                 uint64_t seed = 1);

// The Cornell box's reference for the per-surface tests of every method: 200 000 points per surface
// (a few seconds), seed 7, so each mean's standard error is ≤ 0.35% (the ceiling's, measured).
PathTracedMeans cornell_reference(const Scene& scene, const RayScene& rays);

// Mean |got/reference − 1| over every surface and channel.
double mean_relative_error(const PathTracedMeans& reference, const std::vector<Rgb>& got);

// Prints every surface × channel of `got` (labelled `method`) beside the reference and expects the
// reference's standard error under 0.5% of its mean (so its 2σ is ≤ 1%, well inside any tolerance
// the tests use) and `got` within tolerance × the reference.
void expect_surface_means_near(const Scene& scene, const PathTracedMeans& reference, const std::vector<Rgb>& got,
                               double tolerance, const char* method);

}  // namespace facerad::test

namespace facerad::test {

// The closed room [0, 4] × [0, 4] × [0, 3] m, fronts facing in (objects floor, ceiling, x-, x+,
// y-, y+, in that order), each an n × n grid of `material`.
constexpr float kClosedRoomX = 4, kClosedRoomY = 4, kClosedRoomZ = 3;
void add_closed_room(Scene& scene, uint32_t material, int n);

// The near-contact lamp room: the closed room above (ρ = 0.5 everywhere) with a BLACK 0.4 × 0.4 m
// lamp (object 6, Le = 1, [1.8, 2.2]²) centred under the ceiling, facing UP, `gap_m` below it.
// The lamp lights a bright spot on the ceiling right above itself, which it then hides from the
// room: the case where a patch's received light is concentrated where the room cannot see.
Scene near_contact_lamp_room(float gap_m, int room_subdivisions = 1);

// Point-to-parallel-square form factor: from (px, py) to the square [lo, hi]² a height h away,
// by signed corner rectangles (Howell's catalogue B-3, inclusion–exclusion).
double square_form_factor(double px, double py, double lo, double hi, double h);

// Semi-analytic bounds for that room (Lambert): the ceiling's irradiance from the lamp is
// E(x) = π·L·F(x → lamp), its first-bounce radiosity ρE(x), and the share F(x → lamp) of that falls
// back onto the black lamp, so the first bounce sends P_esc = ρπL(∫F − ∫F²) past the lamp into the
// room. The room reflects a share ρ of what arrives per bounce and the lamp absorbs some, so the
// total reflected power is at most ρπL∫F + P_esc·(ρ + ρ² + ...) = ρπL∫F + P_esc at ρ = ½.
// Fractions of the emitted power πL·A_lamp; lamp_share_of_ceiling = ∫F / A_lamp (≈ 1: a check of
// the quadrature, since ∫F = A_lamp·F(lamp → ceiling)); spot_return = ∫F² / ∫F.
struct NearContactLambertBounds {
  double first_bounce, upper, escaping, lamp_share_of_ceiling, spot_return;
};
NearContactLambertBounds near_contact_lambert_bounds(double gap_m);

// The room's floor (object 0) and its four walls pooled (objects 2-5, equal areas) against the
// path tracer at `points_per_object` points per object: the light reaches them only off the small
// bright spot, so each path-traced point is noisy and the standard errors matter. Prints both.
struct RoomVsPathTracer {
  double floor, floor_pt, floor_se, walls, walls_pt, walls_se;
};
RoomVsPathTracer near_contact_room_vs_path_tracer(const Scene& scene, const RayScene& rays, const std::vector<Rgb>& got,
                                                  size_t points_per_object, const char* method);

}  // namespace facerad::test
