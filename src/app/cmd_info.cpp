// `facerad info SCENE`: what was loaded — sizes, materials, emitters, area, emitted power, bounds and
// how far the welded mesh is from a clean oriented 2-manifold (see mesh_topology.h).
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "app/command_registry.h"
#include "scene/coincident_faces.h"
#include "scene/mesh_topology.h"
#include "scene/scene_framing.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"

namespace {

using namespace facerad;

struct InfoOptions {
  std::string scene;
  bool json = false;
  bool list_objects = false;
  float tessellation = LoadOptions{}.tessellation;
};

std::string format_number(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

std::string format_vec(const Eigen::Array3f& v) {
  return "(" + format_number(v[0]) + ", " + format_number(v[1]) + ", " + format_number(v[2]) + ")";
}

void run_info(const InfoOptions& options) {
  LoadOptions load;
  load.tessellation = options.tessellation;
  Timer load_timer;
  Scene scene = load_scene(options.scene, load);
  const double load_s = load_timer.seconds();
  Timer topology_timer;
  MeshTopology topology = build_topology(scene.mesh);
  // Same corner positions in the same winding, across objects too (scene/coincident_faces.h).
  const size_t coincident_copies = coincident_copy_count(scene.mesh);
  const double topology_s = topology_timer.seconds();

  const TriangleMesh& mesh = scene.mesh;
  size_t emitting_materials = 0;
  for (const Material& m : scene.materials) emitting_materials += m.is_emitter() ? 1 : 0;
  const Aabb bounds = mesh.bounds();
  const Rgb power = scene.emitted_power();
  const TopologyCounts& c = topology.counts;
  const Camera camera = scene.camera_or_framing();

  if (options.json) {
    nlohmann::ordered_json j;
    j["scene"] = scene.path;
    j["triangles"] = mesh.triangle_count();
    j["vertices"] = mesh.vertex_count();
    j["objects"] = scene.objects.size();
    j["materials"] = scene.materials.size();
    j["emitter_triangles"] = scene.emitter_triangle_count();
    j["emitter_materials"] = emitting_materials;
    j["total_area"] = mesh.total_area();
    j["emitted_power"] = {power[0], power[1], power[2]};
    j["bounds"] = {{"lower", {bounds.lower.x(), bounds.lower.y(), bounds.lower.z()}},
                   {"upper", {bounds.upper.x(), bounds.upper.y(), bounds.upper.z()}}};
    j["topology"] = {{"edges", c.edges},
                     {"boundary_edges", c.boundary_edges},
                     {"non_manifold_edges", c.non_manifold_edges},
                     {"orientation_conflicts", c.orientation_conflicts},
                     {"degenerate_faces", c.degenerate_faces},
                     {"duplicate_faces", c.duplicate_faces},
                     {"coincident_copies", coincident_copies},
                     {"components", c.components}};
    j["camera"] = {{"source", scene.camera ? "scene" : "framing"},
                   {"eye", {camera.eye.x(), camera.eye.y(), camera.eye.z()}},
                   {"look_at", {camera.look_at.x(), camera.look_at.y(), camera.look_at.z()}},
                   {"up", {camera.up.x(), camera.up.y(), camera.up.z()}},
                   {"fov_y_deg", camera.fov_y_deg},
                   {"width", camera.width},
                   {"height", camera.height}};
    j["timings_s"] = {{"load", load_s}, {"topology", topology_s}};
    if (options.list_objects) {
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const SceneObject& o : scene.objects)
        list.push_back({{"name", o.name}, {"source", o.source}, {"first_triangle", o.first_triangle},
                        {"triangles", o.triangle_count}});
      j["object_list"] = list;
    }
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }

  auto row = [](const char* label, const std::string& value) { std::printf("%-24s %s\n", label, value.c_str()); };
  row("scene", scene.path);
  row("triangles", std::to_string(mesh.triangle_count()));
  row("vertices", std::to_string(mesh.vertex_count()));
  row("objects", std::to_string(scene.objects.size()));
  row("materials", std::to_string(scene.materials.size()));
  row("emitters", std::to_string(scene.emitter_triangle_count()) + " triangles, " +
                      std::to_string(emitting_materials) + " material" + (emitting_materials == 1 ? "" : "s"));
  row("total area", format_number(mesh.total_area()));
  row("emitted power (RGB)", format_vec(power));
  row("bounds", format_vec(bounds.lower.array()) + " .. " + format_vec(bounds.upper.array()));
  row("camera", std::string(scene.camera ? "from the scene" : "automatic framing") + ": eye " +
                    format_vec(camera.eye.array()) + ", look_at " + format_vec(camera.look_at.array()) +
                    ", fov_y " + format_number(camera.fov_y_deg) + " deg, " + std::to_string(camera.width) +
                    "x" + std::to_string(camera.height));
  if (!scene.camera) {
    const FramingAnalysis f = analyze_framing(mesh);
    char text[192];
    std::snprintf(text, sizeof text, "up %s, %s (faces facing x/y/z: %.4g/%.4g/%.4g; floor %.2f, ceiling %.2f of the footprint)",
                  f.up == UpAxis::kZ ? "+z" : "+y", f.room ? "inside the room" : "outside", f.facing_area_m2[0],
                  f.facing_area_m2[1], f.facing_area_m2[2], f.floor_cover, f.ceiling_cover);
    row("framing", text);
  }
  std::printf("topology\n");
  row("  edges", std::to_string(c.edges));
  row("  boundary edges", std::to_string(c.boundary_edges));
  row("  non-manifold edges", std::to_string(c.non_manifold_edges));
  row("  orientation conflicts", std::to_string(c.orientation_conflicts));
  row("  degenerate faces", std::to_string(c.degenerate_faces) + (c.degenerate_faces > 0 ? " (dropped)" : ""));
  row("  duplicate faces", std::to_string(c.duplicate_faces));
  row("  coincident copies", std::to_string(coincident_copies) +
                                 (coincident_copies > 0 ? " (radiosity solves each group once)" : ""));
  row("  components", std::to_string(c.components));
  char times[96];
  std::snprintf(times, sizeof times, "%.3f s load, %.3f s topology", load_s, topology_s);
  row("time", times);
  if (options.list_objects) {
    std::printf("objects\n");
    for (const SceneObject& o : scene.objects)
      std::printf("  %-30s %8u triangles  (from %s)\n", o.name.c_str(), o.triangle_count, o.source.c_str());
  }
}

void setup_info(CLI::App& sub) {
  auto options = std::make_shared<InfoOptions>();
  sub.add_option("scene", options->scene, "Scene file (.obj, .json or .mgf)")->required();
  sub.add_flag("--json", options->json, "Machine-readable output (JSON on stdout)");
  sub.add_flag("--objects", options->list_objects, "List every object with its triangle count");
  sub.add_option("--tessellation", options->tessellation,
                 "MGF tessellation tolerance, fraction of a primitive's radius")
      ->check(CLI::PositiveNumber);
  sub.callback([options] { run_info(*options); });
}

}  // namespace

FACERAD_COMMAND(info, "info", "Print what a scene contains: sizes, emitters, area, power, bounds, topology", 20,
                setup_info);
