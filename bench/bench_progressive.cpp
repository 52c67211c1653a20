// Progressive radiosity on the Cornell box: solve time, shots and rays/s of the shooting phase,
// for a few patch sizes (the cost grows as patches², which is what face cluster radiosity avoids).
//   build/bench/bench_progressive [scene.json] [threshold] [element_split_power]
// (element_split_power defaults to ProgressiveOptions'; 0 gathers every near receiver at its
// elements, for an A/B of the adaptive substructuring's cost in the same window)
#include <cstdio>
#include <cstdlib>
#include <string>

#include "radiosity/progressive_radiosity.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"

int main(int argc, char** argv) {
  using namespace facerad;
  const std::string path = argc > 1 ? argv[1] : std::string(FACERAD_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json";
  const float threshold = argc > 2 ? float(std::atof(argv[2])) : 1e-3f;
  const float split_power = argc > 3 ? float(std::atof(argv[3])) : ProgressiveOptions{}.element_split_power;
  Scene scene = load_scene(path);
  std::printf("bench_progressive: %s, %zu triangles, threshold %g, element_split_power %g\n", path.c_str(),
              scene.mesh.triangle_count(), threshold, split_power);
  std::printf("%12s %8s %8s %12s %10s %12s\n", "mesh_area", "patches", "shots", "rays", "solve_s", "Mrays/s");
  const double total_area = scene.mesh.total_area();
  for (double fraction : {1.0 / 125, 1.0 / 250, 1.0 / 500, 1.0 / 1000}) {
    const float area = float(total_area * fraction);
    Scene patches = subdivide_scene(scene, area);
    RayScene rays(patches.mesh);
    ProgressiveOptions options;
    options.threshold = threshold;
    options.shooter_samples = 8;  // the CLI default
    options.element_split_power = split_power;
    Timer timer;
    RadiositySolution solution = solve_progressive_radiosity(patches, rays, options);
    const double seconds = timer.seconds();
    double shoot = 0.0;
    for (const auto& [name, s] : solution.stats.phase_seconds)
      if (name == "shoot") shoot = s;
    std::printf("%12.1f %8zu %8zu %12zu %10.3f %12.2f\n", area, solution.stats.elements, solution.stats.links,
                solution.stats.rays, seconds, shoot > 0.0 ? 1e-6 * double(solution.stats.rays) / shoot : 0.0);
    std::fflush(stdout);
  }
  return 0;
}
