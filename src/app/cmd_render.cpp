// `facerad render SCENE -o out.exr`: load, build the ray scene, render with one method, write
// linear-radiance EXR (+ optional sRGB preview), print timings and statistics.
//
// Adding a method is one function returning a MethodResult and one line in kMethods below.
#include <tbb/global_control.h>

#include <cstdio>
#include <fstream>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>

#include "app/command_registry.h"
#include "app/interrupt.h"
#include "render/image_io.h"
#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/progressive_radiosity.h"
#include "radiosity/volume_clustering.h"
#include "render/path_tracer.h"
#include "render/solution_display.h"
#include "scene/cancellation.h"
#include "scene/coincident_faces.h"
#include "scene/error.h"
#include "scene/imprint.h"
#include "scene/log.h"
#include "scene/memory_budget.h"
#include "scene/output_path.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"
#include "scene/two_sided.h"

namespace facerad::app {
namespace {

namespace fs = std::filesystem;

struct RenderSettings {
  std::string scene_path;
  std::string output;
  std::string method = "fcr";  // the renderer's own method; `pathtrace` is the reference
  int spp = 64;
  uint64_t seed = 0;
  int width = 0, height = 0;  // 0: the scene camera's
  std::string camera;         // "eye_x,eye_y,eye_z,at_x,at_y,at_z,up_x,up_y,up_z,fov"
  std::string preview;
  float exposure = 0.0f;
  bool half = false;
  bool quiet = false;
  bool verbose = false;  // each refinement round's statistics as it finishes
  int threads = 0;  // 0: all cores
  bool partial = false;    // on Ctrl-C, write the finished part of the image
  std::string max_memory;  // "8G"; empty: the machine's available memory
  // Progressive radiosity: patch size (scene units²; 0 = the input triangles, < 0 = automatic),
  // stopping threshold (unshot / emitted power), shooter samples; flat display sub-pixel samples.
  float mesh_area = -1.0f;
  float threshold = 1e-3f;
  int shooter_samples = 8;
  int element_level = ProgressiveOptions{}.element_level;  // receiving elements per patch: 4^level
  int display_spp = 4;
  // Radiosity display (fcr): mode ("": gather), stratified pixel samples (0: --display-spp),
  // visibility rays per link per sample, smooth crease angle, AOV layers and the cluster AOV's K.
  std::string display;
  int pixel_samples = 0;
  int gather_rays = 1;
  int rim_samples = DisplayOptions{}.rim_samples;
  float crease_angle_deg = 30.0f;
  std::string aov;
  size_t aov_clusters = 64;
  // Face cluster radiosity: ε as a fraction of the emitted power, visibility rays per near link,
  // and where to write the per-round statistics (JSON; empty: nowhere).
  double fcr_error = FcrOptions{}.error;
  int fcr_rays = FcrOptions{}.rays;
  // Near-contact occlusion reach at the receiver and at the source (FcrOptions; 0 at the source: off).
  double near_contact_reach = FcrOptions{}.near_contact_receiver_reach;
  double near_contact_source_reach = FcrOptions{}.near_contact_source_reach;
  double near_contact_min_area = FcrOptions{}.near_contact_min_element_area_fraction;
  // fcr: links per refinement round before it stops splitting (0: the default cap). Signed, so that
  // CLI11 rejects a negative count instead of wrapping it to a huge unsigned one.
  int64_t max_links = 0;
  // fcr: imprint lamp outlines onto the ceiling just above (scene/imprint.h); on by default with the
  // near-contact defaults it completes (FcrOptions::near_contact_source_reach has the figures).
  bool imprint_lamps = true;
  std::string stats_path;
};

// What every method hands back: the radiance image, its own metadata, timings and statistics.
struct MethodResult {
  Image image;
  std::vector<ImageLayer> layers;                            // AOVs, written as "<layer>.<chan>"
  ImageMetadata metadata;                                    // method-specific "facerad:*" entries
  std::vector<std::pair<std::string, double>> phase_seconds; // in order
  std::vector<std::string> statistics;                       // one line each, printed at the end
};

struct RenderInputs {
  const Scene& scene;
  const RayScene& rays;
  const Camera& camera;
  const RenderSettings& settings;
};

std::string millions(double n) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f M", n * 1e-6);
  return buffer;
}

// Coincident copies of a surface (scene/coincident_faces.h) are one surface: every method solves,
// displays or traces the merged scene, on its own ray scene (render_pathtrace says why the path
// tracer needs it too). Nothing is copied when the scene has none. Not movable (the ray scene
// points into the merged mesh).
struct MergedCopies {
  std::optional<CoincidentMerge> merge;
  std::optional<RayScene> merged_rays;
  const Scene* scene = nullptr;
  const RayScene* rays = nullptr;

  MergedCopies(const RenderInputs& in, MethodResult& out) : scene(&in.scene), rays(&in.rays) {
    Timer phase;
    const size_t copies = coincident_copy_count(in.scene.mesh);
    out.metadata.emplace_back("facerad:coincident_copies", std::to_string(copies));
    if (copies == 0) return;
    merge.emplace(merge_coincident_faces(in.scene));
    merged_rays.emplace(merge->scene.mesh);
    scene = &merge->scene;
    rays = &*merged_rays;
    out.phase_seconds.emplace_back("coincident", phase.seconds());
    out.statistics.push_back("coincident copies: " + std::to_string(copies) + " triangles solved once");
  }
  MergedCopies(const MergedCopies&) = delete;
};

// The path tracer traces the merged scene too: a ray hits one copy of a coincident pair either
// way, but next-event estimation would sample both copies of a copied emitter (a shadow ray to
// one copy is not blocked by the other, which lies at the same distance) and count its direct
// light twice against once for a bounce that hits it. Merged, every method sees one surface
// with the same (lowest-index) material.
MethodResult render_pathtrace(const RenderInputs& in) {
  PathTraceOptions options;
  options.samples_per_pixel = in.settings.spp;
  options.seed = in.settings.seed;
  options.progress = !in.settings.quiet;
  options.cancel = &cancel_flag();
  options.variance = parse_aov_list(in.settings.aov).variance;  // run_render refused the others
  MethodResult out;
  const MergedCopies merged(in, out);
  PathTraceResult r = path_trace(*merged.scene, *merged.rays, in.camera, options);
  out.image = std::move(r.image);
  // The variance of each pixel's mean, (W·sr⁻¹·m⁻²)² (render/aov.h, render/path_tracer.h).
  if (options.variance) out.layers.push_back({"variance", std::move(r.variance)});
  // Beside it, the most one sample added to each pixel's mean (path_tracer.h: the heavy-tail check).
  if (options.variance) out.layers.push_back({"largest", std::move(r.largest_sample)});
  const RayCounts& rays = r.stats.rays;
  out.metadata.insert(out.metadata.end(),
                      {{"facerad:spp", std::to_string(options.samples_per_pixel)},
                       {"facerad:seed", std::to_string(options.seed)},
                       {"facerad:rays", std::to_string(rays.total())},
                       {"facerad:russian_roulette_depth", std::to_string(options.russian_roulette_depth)}});
  if (r.stats.tiles_done < r.stats.tiles_total)
    out.metadata.emplace_back("facerad:partial", std::to_string(r.stats.tiles_done) + " of " +
                                                     std::to_string(r.stats.tiles_total) + " tiles (interrupted)");
  out.phase_seconds.insert(out.phase_seconds.end(),
                           {{"emitters", r.stats.setup_seconds}, {"pathtrace", r.stats.render_seconds}});
  out.statistics.push_back("rays: " + millions(double(rays.total())) + " (primary " + millions(double(rays.primary)) +
                           ", bounce " + millions(double(rays.bounce)) + ", shadow " + millions(double(rays.shadow)) +
                           "), " + millions(r.stats.rays_per_second()) + " rays/s");
  out.statistics.push_back(std::to_string(r.stats.tiles_done) + " tiles of " + std::to_string(options.tile_size) + "x" +
                           std::to_string(options.tile_size) + ", " + std::to_string(options.samples_per_pixel) +
                           " samples per pixel, seed " + std::to_string(options.seed));
  return out;
}

// Progressive radiosity (Cohen et al. 1988) on the input triangles split to at most --mesh-area.
// The solve runs on the subdivided scene, so the flat display shows every patch.
MethodResult render_progressive(const RenderInputs& in) {
  const RenderSettings& s = in.settings;
  MethodResult out;
  Timer phase;
  // Automatic patch size: 1/500 of the total area gives a few hundred to a few thousand patches
  // (the Cornell box: ~800, a few seconds); progressive costs O(patches²) rays.
  const float mesh_area = s.mesh_area >= 0.0f ? s.mesh_area : float(in.scene.mesh.total_area() / 500.0);
  const MergedCopies merged(in, out);
  std::optional<Scene> patch_scene;
  std::optional<RayScene> patch_rays;
  const Scene* scene = merged.scene;
  const RayScene* rays = merged.rays;
  if (mesh_area > 0.0f) {
    patch_scene.emplace(subdivide_scene(*merged.scene, mesh_area));
    patch_rays.emplace(patch_scene->mesh);
    scene = &*patch_scene;
    rays = &*patch_rays;
  }
  out.phase_seconds.emplace_back("patches", phase.seconds());
  ProgressiveOptions options;
  options.threshold = s.threshold;
  options.shooter_samples = s.shooter_samples;
  options.element_level = s.element_level;
  options.seed = s.seed;
  RadiositySolution solution = solve_progressive_radiosity(*scene, *rays, options);
  out.phase_seconds.insert(out.phase_seconds.end(), solution.stats.phase_seconds.begin(),
                           solution.stats.phase_seconds.end());
  phase.reset();
  out.image = render_flat(*scene, *rays, in.camera, solution, s.display_spp);
  out.phase_seconds.emplace_back("display", phase.seconds());
  double shoot_seconds = 0.0;
  for (const auto& [name, seconds] : solution.stats.phase_seconds)
    if (name == "shoot") shoot_seconds = seconds;
  char area_text[32], threshold_text[32];
  std::snprintf(area_text, sizeof area_text, "%g", mesh_area);
  std::snprintf(threshold_text, sizeof threshold_text, "%g", options.threshold);
  out.metadata.insert(out.metadata.end(), {{"facerad:mesh_area", area_text},
                                           {"facerad:threshold", threshold_text},
                                           {"facerad:element_level", std::to_string(options.element_level)},
                                           {"facerad:patches", std::to_string(solution.stats.elements)},
                                           {"facerad:shots", std::to_string(solution.stats.links)},
                                           {"facerad:rays", std::to_string(solution.stats.rays)},
                                           {"facerad:display_spp", std::to_string(s.display_spp)}});
  out.statistics.push_back("progressive: " + std::to_string(solution.stats.elements) + " patches (mesh area " +
                           area_text + "), " + std::to_string(solution.stats.links) + " shots, threshold " +
                           threshold_text);
  out.statistics.push_back("rays: " + millions(double(solution.stats.rays)) + ", " +
                           millions(shoot_seconds > 0.0 ? double(solution.stats.rays) / shoot_seconds : 0.0) +
                           " rays/s");
  if (!solution.stats.rounds_json.empty()) out.statistics.push_back("last round: " + solution.stats.rounds_json.back());
  return out;
}

// Hierarchical radiosity on volume clusters (radiosity/volume_clustering.h): the face cluster
// solver's links, visibility and oracle on a centroid BVH instead of face clusters (the volume
// curve of the paper's figure 7), with the isotropic cluster transfer of Sillion 1995.
MethodResult render_volume(const RenderInputs& in) {
  MethodResult out;
  const MergedCopies merged(in, out);
  const Scene& scene = *merged.scene;
  VolumeClusterStats cluster_stats;
  const ClusterTree tree = build_volume_cluster_tree(scene.mesh, &cluster_stats);
  out.phase_seconds.emplace_back("cluster", cluster_stats.seconds);
  const MemoryBudget budget = MemoryBudget::from_option(in.settings.max_memory);  // checked while refining
  FcrOptions options;
  options.memory_budget = &budget;
  options.error = in.settings.fcr_error;  // the same --error and --rays as fcr: only the hierarchy
  options.rays = in.settings.fcr_rays;    // and the cluster transfer differ
  options.cluster_transfer = ClusterTransfer::kIsotropic;
  RadiositySolution solution = solve_face_cluster_radiosity(scene, tree, *merged.rays, options);
  out.phase_seconds.insert(out.phase_seconds.end(), solution.stats.phase_seconds.begin(),
                           solution.stats.phase_seconds.end());
  Timer phase;
  out.image = render_flat(scene, *merged.rays, in.camera, solution, in.settings.display_spp);
  out.phase_seconds.emplace_back("display", phase.seconds());
  out.metadata.insert(out.metadata.end(), {{"facerad:elements", std::to_string(solution.stats.elements)},
                                           {"facerad:links", std::to_string(solution.stats.links)},
                                           {"facerad:rays", std::to_string(solution.stats.rays)}});
  out.statistics.push_back("volume clusters: depth " + std::to_string(cluster_stats.depth) + ", " +
                           std::to_string(solution.stats.elements) + " elements, " +
                           std::to_string(solution.stats.links) + " links, rays " +
                           millions(double(solution.stats.rays)));
  return out;
}

// Face cluster radiosity (radiosity/face_cluster_radiosity.h) on the greedy face cluster
// hierarchy, flat display. --stats writes the phases and per-round records as JSON.
MethodResult render_fcr(const RenderInputs& in) {
  const RenderSettings& s = in.settings;
  MethodResult out;
  const MergedCopies merged(in, out);  // before the two-sided split: a copy's back twin goes too
  Timer phase;
  // --imprint-lamps: lamps hung just under a ceiling get their outlines imprinted onto it
  // (scene/imprint.h), before the two-sided split so that both sheets of the ceiling take them.
  std::optional<ImprintResult> imprinted;
  std::optional<RayScene> imprinted_rays;
  if (s.imprint_lamps) imprinted = imprint_near_parallel_faces(*merged.scene);
  if (imprinted) {
    out.statistics.push_back("imprint: " + std::to_string(imprinted->pairs) + " lamp outlines, " +
                             std::to_string(imprinted->split_triangles) + " triangles split");
    out.phase_seconds.emplace_back("imprint", phase.seconds());
    phase.reset();
  }
  const Scene& unsplit = imprinted ? imprinted->scene : *merged.scene;
  // Two-sided faces (MGF's default) are solved and displayed as twin one-sided faces on a doubled
  // scene with its own ray scene (scene/two_sided.h); the displays show a face's back as its twin.
  std::optional<TwoSidedSplit> split;
  std::optional<RayScene> split_rays;
  if (has_two_sided_triangles(unsplit)) {
    split.emplace(split_two_sided(unsplit));
    split_rays.emplace(split->scene.mesh);
    out.phase_seconds.emplace_back("two-sided", phase.seconds());
    out.statistics.push_back("two-sided: " + std::to_string(split->scene.mesh.triangle_count() - split->user_triangle_count) +
                             " triangles solved as twin one-sided faces");
    phase.reset();
  }
  if (!split && imprinted) imprinted_rays.emplace(unsplit.mesh);
  const Scene& scene = split ? split->scene : unsplit;
  const RayScene& rays = split ? *split_rays : imprinted ? *imprinted_rays : *merged.rays;
  const MeshTopology topology = build_topology(scene.mesh);
  const ClusterTree tree = build_cluster_tree(scene.mesh, topology);
  out.phase_seconds.emplace_back("cluster", phase.seconds());
  FcrOptions options;
  options.error = s.fcr_error;
  options.rays = s.fcr_rays;
  options.near_contact_receiver_reach = s.near_contact_reach;
  options.near_contact_source_reach = s.near_contact_source_reach;
  options.near_contact_min_element_area_fraction = s.near_contact_min_area;
  options.max_links = size_t(s.max_links);
  // The backs of closed two-sided shells (MGF furniture) get a volume subtree of their own, so no
  // link at a node holding both sides of a shell lights its inside (FcrOptions::two_sided_twin;
  // tests/app/test_closed_shell.cpp: a camera inside such a box sees it dark).
  if (split) options.two_sided_twin = split->twin;
  const MemoryBudget budget = MemoryBudget::from_option(s.max_memory);  // checked while refining
  options.memory_budget = &budget;
  const FcrResult result = solve_face_cluster_radiosity_detailed(scene, tree, rays, options);
  const RadiositySolution& solution = result.solution;
  out.phase_seconds.insert(out.phase_seconds.end(), solution.stats.phase_seconds.begin(),
                           solution.stats.phase_seconds.end());
  // Display (render/solution_display.h): gather (default), smooth or flat, and the AOVs.
  DisplayOptions display;
  display.mode = parse_display_mode(s.display.empty() ? "gather" : s.display);
  display.pixel_samples = s.pixel_samples > 0 ? s.pixel_samples : s.display_spp;
  display.gather_rays = s.gather_rays;
  display.rim_samples = s.rim_samples;
  display.crease_angle_deg = s.crease_angle_deg;
  display.seed = s.seed;
  display.aov = parse_aov_list(s.aov);
  display.tree = &tree;
  display.cluster_count = s.aov_clusters;
  if (split) display.twin = split->twin;
  DisplayResult shown = display_solution(scene, rays, in.camera, solution, &result, display);
  out.image = std::move(shown.image);
  out.layers = std::move(shown.layers);
  out.phase_seconds.insert(out.phase_seconds.end(), shown.phase_seconds.begin(), shown.phase_seconds.end());
  out.statistics.insert(out.statistics.end(), shown.statistics.begin(), shown.statistics.end());
  char error_text[32];
  std::snprintf(error_text, sizeof error_text, "%g", options.error);
  out.metadata.insert(out.metadata.end(), {{"facerad:error", error_text},
                                           {"facerad:rays_per_link", std::to_string(options.rays)},
                                           {"facerad:elements", std::to_string(solution.stats.elements)},
                                           {"facerad:links", std::to_string(solution.stats.links)},
                                           {"facerad:rays", std::to_string(solution.stats.rays)},
                                           {"facerad:display_spp", std::to_string(display.pixel_samples)}});
  out.metadata.insert(out.metadata.end(), shown.metadata.begin(), shown.metadata.end());
  out.statistics.push_back("fcr: " + std::to_string(solution.stats.elements) + " elements, " +
                           std::to_string(solution.stats.links) + " links, " +
                           std::to_string(solution.stats.rounds_json.size()) + " rounds, error " + error_text +
                           ", rays " + millions(double(solution.stats.rays)));
  if (!s.stats_path.empty()) {
    std::ostringstream json;
    json << "{\n  \"method\": \"fcr\",\n  \"scene\": \"" << in.scene.path << "\",\n  \"error\": " << error_text
         << ",\n  \"elements\": " << solution.stats.elements << ",\n  \"links\": " << solution.stats.links
         << ",\n  \"rays\": " << solution.stats.rays << ",\n  \"emitted_power\": " << solution.stats.emitted_power
         << ",\n  \"reflected_power\": " << solution.stats.reflected_power << ",\n  \"phase_seconds\": {";
    for (size_t i = 0; i < out.phase_seconds.size(); ++i)
      json << (i ? ", " : "") << "\"" << out.phase_seconds[i].first << "\": " << out.phase_seconds[i].second;
    json << "},\n  \"rounds\": [";
    for (size_t i = 0; i < solution.stats.rounds_json.size(); ++i)
      json << (i ? ",\n    " : "\n    ") << solution.stats.rounds_json[i];
    json << "\n  ]\n}\n";
    std::ofstream file(s.stats_path);
    if (!file || !(file << json.str())) throw std::runtime_error("cannot write " + s.stats_path);
  }
  return out;
}

using RenderMethod = MethodResult (*)(const RenderInputs&);
struct MethodEntry {
  const char* name;
  RenderMethod render;
};
constexpr MethodEntry kMethods[] = {
    {"pathtrace", render_pathtrace},
    {"progressive", render_progressive},
    {"volume", render_volume},
    {"fcr", render_fcr},
};

// Is `candidate` the same file as `input` (or would writing it replace it)?
bool same_file(const fs::path& candidate, const fs::path& input) {
  std::error_code ec;
  if (fs::exists(candidate, ec) && fs::exists(input, ec) && fs::equivalent(candidate, input, ec)) return true;
  return fs::weakly_canonical(candidate, ec) == fs::weakly_canonical(input, ec);
}

bool has_extension(const std::string& path, const char* ext) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e == ext;
}

Camera parse_camera_override(const std::string& text, Camera camera) {
  std::vector<float> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stof(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw CLI::ValidationError("--camera", "'" + item + "' is not a number");
    }
  }
  if (values.size() != 10)
    throw CLI::ValidationError("--camera", "expected 10 comma-separated numbers "
                                           "(eye_x,eye_y,eye_z,at_x,at_y,at_z,up_x,up_y,up_z,fov), got " +
                                               std::to_string(values.size()));
  camera.eye = Vec3f(values[0], values[1], values[2]);
  camera.look_at = Vec3f(values[3], values[4], values[5]);
  camera.up = Vec3f(values[6], values[7], values[8]);
  camera.fov_y_deg = values[9];
  return camera;
}

std::string camera_text(const Camera& c) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, "eye %g,%g,%g look_at %g,%g,%g up %g,%g,%g fov_y_deg %g %dx%d", c.eye.x(),
                c.eye.y(), c.eye.z(), c.look_at.x(), c.look_at.y(), c.look_at.z(), c.up.x(), c.up.y(), c.up.z(),
                c.fov_y_deg, c.width, c.height);
  return buffer;
}

void run_render(const RenderSettings& s) {
  // Usage checks first: nothing is loaded or written when the command line is wrong.
  if (!has_extension(s.output, ".exr")) throw CLI::ValidationError("-o", "the output must be an .exr file: " + s.output);
  if (same_file(s.output, s.scene_path))
    throw CLI::ValidationError("-o", "refusing to overwrite the input scene " + s.scene_path);
  if (!s.preview.empty()) {
    if (!has_extension(s.preview, ".png"))
      throw CLI::ValidationError("--preview", "the preview must be a .png file: " + s.preview);
    if (same_file(s.preview, s.scene_path) || same_file(s.preview, s.output))
      throw CLI::ValidationError("--preview", "the preview path must differ from the scene and the output");
  }
  if (s.spp <= 0) throw CLI::ValidationError("--spp", "must be positive");
  {
    const AovRequest aov = parse_aov_list(s.aov);
    if (aov.variance && s.method != "pathtrace")
      throw CLI::ValidationError("--aov", "variance is the path tracer's (--method pathtrace)");
    if (aov.variance && s.spp < 2)
      throw CLI::ValidationError("--aov", "variance needs --spp 2 or more (one sample has no spread)");
    // Half floats have 11 significant bits and flush below 6e-8: a pixel's variance (here often
    // 1e-8..1e-6) would come out as a few steps of round-off or as 0, read as "noise-free".
    if (aov.variance && s.half) throw CLI::ValidationError("--aov", "variance is written in float only (drop --half)");
    if (aov.any() && s.method == "pathtrace")
      throw CLI::ValidationError("--aov", "the path tracer writes only variance; albedo, normal, depth, element, "
                                          "cluster and links are fcr's");
  }
  const MemoryBudget budget = MemoryBudget::from_option(s.max_memory);
  // Ctrl-C from here on stops the render cleanly (the path tracer polls the cancel flag).
  install_interrupt_handler();
  if (s.width < 0 || s.height < 0) throw CLI::ValidationError("--width/--height", "must be positive");

  if (s.quiet && s.verbose) throw CLI::ValidationError("--verbose", "cannot be combined with --quiet");
  if (s.quiet) set_log_level(LogLevel::kWarning);
  if (s.verbose) set_log_level(LogLevel::kVerbose);
  std::optional<tbb::global_control> threads;
  if (s.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, size_t(s.threads));

  const MethodEntry* method = nullptr;
  for (const MethodEntry& m : kMethods)
    if (s.method == m.name) method = &m;
  if (!method) throw CLI::ValidationError("--method", "unknown method " + s.method);

  Timer total;
  std::vector<std::pair<std::string, double>> phases;
  Timer phase;
  Scene scene = load_scene(s.scene_path);
  phases.emplace_back("load", phase.seconds());
  // Every file the scene was read from (meshes, MTL libraries), not just the scene file.
  const std::vector<fs::path> inputs = scene_input_files(scene);
  check_output_path(s.output, inputs, "-o");
  if (!s.preview.empty()) check_output_path(s.preview, inputs, "--preview");

  Camera camera = scene.camera_or_framing();
  std::string camera_source = scene.path + ": camera";
  if (!s.camera.empty()) {
    camera = parse_camera_override(s.camera, camera);
    camera_source = "--camera";
  }
  if (s.width > 0) camera.width = s.width;
  if (s.height > 0) camera.height = s.height;
  camera.validate(camera_source);

  // Before the big allocations: the welded mesh copy and Embree's BVH (~140 bytes per triangle
  // measured for Embree 3's default build, see test_memory_limit.cpp) and the image buffers.
  const uint64_t ray_tracing_bytes = uint64_t(scene.mesh.triangle_count()) * 140 + uint64_t(scene.mesh.vertex_count()) * 16 +
                                     uint64_t(camera.width) * uint64_t(camera.height) * 3 * sizeof(float) * 3;
  budget.check(ray_tracing_bytes, "the ray-tracing structure (mesh + BVH + image)");

  phase.reset();
  RayScene rays(scene.mesh);
  phases.emplace_back("bvh", phase.seconds());

  MethodResult result = method->render(RenderInputs{scene, rays, camera, s});
  phases.insert(phases.end(), result.phase_seconds.begin(), result.phase_seconds.end());

  ImageMetadata metadata = {{"facerad:version", FACERAD_VERSION},
                            {"facerad:scene", s.scene_path},
                            {"facerad:method", s.method},
                            {"facerad:camera", camera_text(camera)}};
  metadata.insert(metadata.end(), result.metadata.begin(), result.metadata.end());
  std::string timings;
  for (const auto& [name, seconds] : phases) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%s%s=%.4f", timings.empty() ? "" : " ", name.c_str(), seconds);
    timings += buffer;
  }
  metadata.emplace_back("facerad:timings_seconds", timings);

  const bool interrupted = cancel_requested();
  if (interrupted && !s.partial)
    throw Interrupted("interrupted: no image written (--partial writes the finished part)");
  if (interrupted) metadata.emplace_back("facerad:interrupted", "true");

  phase.reset();
  write_exr(s.output, result.image, metadata, result.layers, s.half ? ExrPixelType::kHalf : ExrPixelType::kFloat);
  if (!s.preview.empty()) write_png(s.preview, result.image, s.exposure);
  phases.emplace_back("write", phase.seconds());
  if (interrupted) throw Interrupted("interrupted: wrote the finished part of the image to " + s.output);

  if (s.quiet) return;
  std::printf("facerad render: %s, %s, %zu triangles, %zu emitting\n", s.method.c_str(), scene.path.c_str(),
              scene.mesh.triangle_count(), scene.emitter_triangle_count());
  std::printf("  camera: %s\n", camera_text(camera).c_str());
  for (const std::string& line : result.statistics) std::printf("  %s\n", line.c_str());
  std::printf("  time:");
  for (const auto& [name, seconds] : phases) std::printf(" %s %.3f s,", name.c_str(), seconds);
  std::printf(" total %.3f s; peak memory %.1f MB\n", total.seconds(), double(peak_memory_bytes()) / (1 << 20));
  std::printf("  wrote %s (%s)%s%s\n", s.output.c_str(), s.half ? "half" : "float",
              s.preview.empty() ? "" : ", preview ", s.preview.c_str());
}

void setup_render(CLI::App& sub) {
  auto settings = std::make_shared<RenderSettings>();
  std::vector<std::string> method_names;
  for (const MethodEntry& m : kMethods) method_names.push_back(m.name);
  sub.add_option("scene", settings->scene_path, "Scene file (.json, .obj, .mgf)")->required();
  sub.add_option("-o,--output", settings->output, "Output OpenEXR file (linear radiance)")->required();
  sub.add_option("--method", settings->method, "Rendering method")
      ->check(CLI::IsMember(method_names))
      ->capture_default_str();
  sub.add_option("--spp", settings->spp, "Path tracer: samples per pixel")->capture_default_str();
  sub.add_option("--seed", settings->seed, "Random seed (the image is a function of it)")->capture_default_str();
  sub.add_option("--width", settings->width, "Image width (overrides the scene camera)");
  sub.add_option("--height", settings->height, "Image height (overrides the scene camera)");
  sub.add_option("--camera", settings->camera, "Camera override: eye_x,eye_y,eye_z,at_x,at_y,at_z,up_x,up_y,up_z,fov_y_deg");
  sub.add_option("--preview", settings->preview, "Also write a tone-mapped sRGB PNG");
  sub.add_option("--exposure", settings->exposure, "Preview exposure in stops (value x 2^exposure)")
      ->capture_default_str();
  sub.add_flag("--half", settings->half, "Write half-float EXR instead of float");
  sub.add_flag("-q,--quiet", settings->quiet, "No progress bar or statistics (warnings and errors only)");
  sub.add_flag("-v,--verbose", settings->verbose,
               "fcr, volume: print each refinement round (links, elements, rays, reflected power, times) as it ends");
  sub.add_option("--threads", settings->threads, "Worker threads (default: all cores)");
  sub.add_flag("--partial", settings->partial, "On Ctrl-C, still write the finished part of the image (exit status 130)");
  sub.add_option("--max-memory", settings->max_memory,
                 "Memory limit, e.g. 8G or 512M (default: the machine's available memory); a scene that would "
                 "need more fails before the big allocations");
  sub.add_option("--mesh-area", settings->mesh_area,
                 "Progressive: largest patch area in scene units^2 (0: the input triangles; default: total area / 500)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--threshold", settings->threshold,
                 "Progressive: stop when the unshot power is below this fraction of the emitted power")
      ->check(CLI::Range(1e-9f, 1.0f))
      ->capture_default_str();
  sub.add_option("--shooter-samples", settings->shooter_samples, "Progressive: form-factor samples on each shooter")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub.add_option("--element-level", settings->element_level,
                 "Progressive: each patch receives on 4^L sub-triangle elements and shoots by their unshot power "
                 "(Cohen et al. 1986 substructuring), used only where a shot would vary enough across the patch to "
                 "matter; 0 = one radiosity per patch, about as fast on the Cornell box but lets light out of "
                 "near-contact gaps")
      ->check(CLI::Range(0, 3))
      ->capture_default_str();
  sub.add_option("--display-spp", settings->display_spp, "Radiosity display: camera samples per pixel")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  sub.add_option("--error", settings->fcr_error,
                 "FCR: link error threshold as a fraction of the emitted power (smaller: more links, more accurate)")
      ->check(CLI::Range(1e-9, 1.0))
      ->capture_default_str();
  sub.add_option("--rays", settings->fcr_rays, "FCR: visibility rays per near link (far links use a quarter)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub.add_option("--near-contact-reach", settings->near_contact_reach,
                 "FCR: a blocker within this many receiver radii of it splits a partly visible receiver")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  sub.add_option("--near-contact-source-reach", settings->near_contact_source_reach,
                 "FCR: the same at the source's end (0: off; 1 keeps more of the up-facing light of lamps hung under "
                 "a ceiling in their gap, but darkens lamp housings)")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  sub.add_option("--near-contact-min-area", settings->near_contact_min_area,
                 "FCR: smallest element the near-contact splits make, as a fraction of the scene's area")
      ->check(CLI::Range(1e-12, 1.0))
      ->capture_default_str();
  sub.add_option("--max-links", settings->max_links,
                 "FCR: links a refinement round may make before it stops splitting and accepts the rest coarser, "
                 "with a warning (0: max(4M, 4 x triangles))")
      ->check(CLI::Range(int64_t(0), int64_t(1000000000000)))
      ->capture_default_str();
  sub.add_flag("--imprint-lamps,!--no-imprint-lamps", settings->imprint_lamps,
               "FCR: split ceilings along the outlines of lamps hung just under them (gap < 0.1 x the lamp's size), so "
               "that the light a lamp sends up stays in its gap (default on; --no-imprint-lamps: off)");
  sub.add_option("--stats", settings->stats_path, "FCR: write phase timings and per-round statistics to this JSON file");
  sub.add_option("--display", settings->display, "fcr display: gather (default), smooth or flat")
      ->check(CLI::IsMember({"gather", "smooth", "flat"}));
  sub.add_option("--pixel-samples", settings->pixel_samples,
                 "fcr display: stratified sub-pixel samples (default: --display-spp)")
      ->check(CLI::Range(1, 4096));
  sub.add_option("--gather-rays", settings->gather_rays, "Gather: visibility rays per link per pixel sample")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  sub.add_option("--rim-samples", settings->rim_samples,
                 "Gather: most camera samples for a pixel holding the bright rim a near-contact source lights "
                 "around its outline (a lamp's up side 1 mm under a ceiling); 0: off")
      ->check(CLI::Range(0, 65536))
      ->capture_default_str();
  sub.add_option("--crease-angle", settings->crease_angle_deg, "Smooth display: no averaging across sharper creases (degrees)")
      ->check(CLI::Range(0.0f, 180.0f))
      ->capture_default_str();
  sub.add_option("--aov", settings->aov,
                 "Extra EXR layers, comma-separated: fcr albedo,normal,depth,element,cluster,links; pathtrace "
                 "variance (of each pixel's mean, per channel and of (R+G+B)/3, (W sr^-1 m^-2)^2; and largest.grey, "
                 "the most one sample added to the pixel's mean)");
  sub.add_option("--aov-clusters", settings->aov_clusters, "Cluster AOV: K of the partition (as facerad cluster -k)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub.callback([settings] { run_render(*settings); });
}

}  // namespace
}  // namespace facerad::app

FACERAD_COMMAND(render, "render", "Render a scene to a linear-radiance OpenEXR image", 10, facerad::app::setup_render);
