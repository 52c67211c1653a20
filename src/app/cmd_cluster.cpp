// `facerad cluster MESH.obj|SCENE.json --clusters K`: the face cluster hierarchy of a scene
// (Garland, Willmott & Heckbert 2001), its K-cluster partition as ids / OBJ groups / a picture,
// the time of each phase and the partition's irregularity and planarity.
//
// --ids writes one cluster id per INPUT face, in file order (objects in scene order, each
// object's faces in its file's order). A polygon split into several triangles gets the cluster
// holding most of its area (ties: the smaller id). A face the loader dropped (degenerate) has no
// triangle and is written as -1 when it lies before the object's last surviving face; trailing
// dropped faces of an object cannot be seen here and are not written.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "app/command_registry.h"
#include "cluster/cluster_boxes.h"
#include "cluster/face_clustering.h"
#include "cluster/partition_quality.h"
#include "render/cluster_image.h"
#include "render/image_io.h"
#include "scene/error.h"
#include "scene/mesh_topology.h"
#include "scene/output_path.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"

namespace facerad::app {
namespace {

namespace fs = std::filesystem;

struct ClusterSettings {
  std::string input, ids, image, obj;
  size_t clusters = 0;
  double dir_bias = 1.0, shape_bias = 1.0;
  bool planes = false;
  int width = 0, height = 0;
  std::string heap = "lazy";
  uint32_t exact_box_faces = 256;
  bool tightness = false;
};

bool same_path(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec)) return true;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// Per input face (see the file comment), the cluster id, or -1.
std::vector<int64_t> input_face_ids(const Scene& scene, const std::vector<uint32_t>& triangle_cluster) {
  const TriangleMesh& mesh = scene.mesh;
  size_t objects = scene.objects.size();
  for (uint32_t o : mesh.object) objects = std::max<size_t>(objects, o + 1);
  std::vector<size_t> faces_in_object(objects, 0);
  for (size_t t = 0; t < mesh.triangle_count(); ++t)
    faces_in_object[mesh.object[t]] = std::max<size_t>(faces_in_object[mesh.object[t]], mesh.source_face[t] + 1);
  std::vector<size_t> offset(objects + 1, 0);
  for (size_t o = 0; o < objects; ++o) offset[o + 1] = offset[o] + faces_in_object[o];
  const size_t input_faces = offset[objects];
  // Triangles grouped by input face (counting sort), then the majority-area cluster per face.
  std::vector<size_t> first(input_faces + 1, 0);
  std::vector<size_t> face_of(mesh.triangle_count());
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    face_of[t] = offset[mesh.object[t]] + mesh.source_face[t];
    ++first[face_of[t] + 1];
  }
  for (size_t f = 0; f < input_faces; ++f) first[f + 1] += first[f];
  std::vector<uint32_t> sorted(mesh.triangle_count());
  std::vector<size_t> cursor(first.begin(), first.end() - 1);
  for (size_t t = 0; t < mesh.triangle_count(); ++t) sorted[cursor[face_of[t]]++] = uint32_t(t);
  std::vector<int64_t> ids(input_faces, -1);
  std::vector<std::pair<uint32_t, double>> votes;
  for (size_t f = 0; f < input_faces; ++f) {
    votes.clear();
    for (size_t k = first[f]; k < first[f + 1]; ++k) {
      uint32_t t = sorted[k];
      uint32_t c = triangle_cluster[t];
      double a = mesh.area(t);
      auto it = std::find_if(votes.begin(), votes.end(), [&](auto& v) { return v.first == c; });
      if (it == votes.end()) votes.push_back({c, a});
      else it->second += a;
    }
    double best = -1;
    for (auto& [c, a] : votes)
      if (a > best || (a == best && c < ids[f])) {
        best = a;
        ids[f] = c;
      }
  }
  return ids;
}

void write_ids(const fs::path& path, const std::vector<int64_t>& ids) {
  std::ofstream out(path);
  if (!out) throw InputError(path.string() + ": cannot write");
  for (int64_t id : ids) out << id << '\n';
  if (!out) throw InputError(path.string() + ": write failed");
}

void write_cluster_obj(const fs::path& path, const TriangleMesh& mesh, const ClusterTree& tree,
                       const std::vector<uint32_t>& clusters) {
  fs::path mtl = path;
  mtl.replace_extension(".mtl");
  {
    std::ofstream out(mtl);
    if (!out) throw InputError(mtl.string() + ": cannot write");
    for (uint32_t c = 0; c < clusters.size(); ++c) {
      Rgb k = cluster_colour(c);
      out << "newmtl cluster_" << c << "\nKd " << k[0] << ' ' << k[1] << ' ' << k[2] << "\n";
    }
  }
  std::ofstream out(path);
  if (!out) throw InputError(path.string() + ": cannot write");
  out << "# facerad cluster: " << clusters.size() << " clusters, one group and material each\n";
  out << "mtllib " << mtl.filename().string() << "\n";
  char line[128];
  for (const Vec3f& p : mesh.positions) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    out << line;
  }
  for (uint32_t c = 0; c < clusters.size(); ++c) {
    uint32_t node = clusters[c];
    out << "g cluster_" << c << "\nusemtl cluster_" << c << "\n";
    for (uint32_t k = tree.first_face[node]; k < tree.first_face[node] + tree.face_total[node]; ++k) {
      uint32_t t = tree.face_order[k];
      out << "f " << mesh.indices[3 * t] + 1 << ' ' << mesh.indices[3 * t + 1] + 1 << ' ' << mesh.indices[3 * t + 2] + 1
          << '\n';
    }
  }
  if (!out) throw InputError(path.string() + ": write failed");
}

void run_cluster(const ClusterSettings& s) {
  for (const std::string* out : {&s.ids, &s.image, &s.obj})
    if (!out->empty() && same_path(*out, s.input))
      throw InputError(*out + ": refusing to overwrite the input");
  if (!s.image.empty()) {
    std::string ext = fs::path(s.image).extension().string();
    for (char& c : ext) c = char(std::tolower(c));
    if (ext != ".png" && ext != ".exr") throw InputError(s.image + ": --image must end in .png or .exr");
  }
  Timer timer;
  Scene scene = load_scene(s.input);
  double load_seconds = timer.seconds();
  {  // No output may replace any file the scene came from (mesh files, MTL libraries).
    const std::vector<fs::path> inputs = scene_input_files(scene);
    if (!s.ids.empty()) check_output_path(s.ids, inputs, "--ids");
    if (!s.image.empty()) check_output_path(s.image, inputs, "--image");
    if (!s.obj.empty()) {
      check_output_path(s.obj, inputs, "--obj");
      check_output_path(fs::path(s.obj).replace_extension(".mtl"), inputs, "--obj (its .mtl)");
    }
  }
  timer.reset();
  MeshTopology topology = build_topology(scene.mesh);
  double topology_seconds = timer.seconds();

  ClusterOptions options;
  options.dir_bias = s.dir_bias;
  options.shape_bias = s.shape_bias;
  options.exact_box_faces = s.exact_box_faces;
  options.heap = s.heap == "indexed" ? ClusterOptions::Heap::kIndexed : ClusterOptions::Heap::kLazy;
  ClusterStats stats;
  ClusterTree tree = build_cluster_tree(scene.mesh, topology, options, &stats);

  std::vector<uint32_t> clusters = tree.partition(s.clusters);
  std::vector<uint32_t> triangle_cluster = tree.face_ids_of(clusters);
  PartitionQuality q = measure_partition(tree, clusters);
  double model_size = std::max(1e-30f, scene.mesh.bounds().extent().maxCoeff());

  std::printf("%s: %zu faces, %zu dual edges, %zu tree%s (components)\n", s.input.c_str(), stats.faces,
              stats.dual_edges, stats.roots, stats.roots == 1 ? "" : "s");
  if (stats.non_manifold_edges_skipped || stats.orientation_conflict_edges)
    std::printf("  non-manifold edges (no dual edge): %zu, orientation conflicts (kept): %zu\n",
                stats.non_manifold_edges_skipped, stats.orientation_conflict_edges);
  std::printf("  phases: load %.3f s, topology %.3f s, initialisation %.3f s, clustering %.3f s, boxes %.3f s\n",
              load_seconds, topology_seconds, stats.init_seconds, stats.clustering_seconds, stats.boxes_seconds);
  std::printf("  contraction: %zu merges, %zu cost evaluations, %zu heap pushes, %zu stale pops, %zu parallel edges merged\n",
              stats.contractions, stats.cost_evaluations, stats.heap_pushes, stats.stale_pops,
              stats.parallel_edges_merged);
  if (s.clusters != clusters.size())
    std::printf("  asked %zu clusters, the components allow %zu\n", s.clusters, clusters.size());
  std::printf("  clusters: %zu\n", clusters.size());
  std::printf("  irregularity gamma: mean %.4g, max %.4g\n", q.mean_irregularity, q.max_irregularity);
  std::printf("  planarity: RMS distance to cluster planes %.4g (%.3g of model size), worst cluster %.4g\n",
              q.rms_plane_distance, q.rms_plane_distance / model_size, q.max_rms_plane_distance);
  if (s.tightness) {
    BoxTightness b = measure_box_tightness(tree, scene.mesh, options);
    std::printf("  OBBs: %zu exact, %zu merged; exact/stored over %zu merged: volume mean %.3f min %.3f, extents mean %.3f min %.3f\n",
                b.exact_nodes, b.merged_nodes, b.measured, b.mean_volume_ratio, b.min_volume_ratio,
                b.mean_extent_ratio, b.min_extent_ratio);
  }

  if (!s.ids.empty()) {
    write_ids(s.ids, input_face_ids(scene, triangle_cluster));
    std::printf("wrote %s\n", s.ids.c_str());
  }
  if (!s.obj.empty()) {
    write_cluster_obj(s.obj, scene.mesh, tree, clusters);
    std::printf("wrote %s\n", s.obj.c_str());
  }
  if (!s.image.empty()) {
    Camera camera = scene.camera_or_framing();  // the same automatic framing as render
    if (s.width > 0) camera.width = s.width;
    if (s.height > 0) camera.height = s.height;
    RayScene rays(scene.mesh);
    std::vector<ClusterPlaneQuad> quads;
    if (s.planes) quads = cluster_plane_quads(tree, clusters);
    Image image = render_cluster_image(scene.mesh, rays, camera, triangle_cluster, {}, s.planes ? &quads : nullptr);
    std::string ext = fs::path(s.image).extension().string();
    for (char& c : ext) c = char(std::tolower(c));
    if (ext == ".exr") write_exr(s.image, image, {{"facerad:content", "cluster false colour (display values)"}});
    else write_png_display(s.image, image);
    std::printf("wrote %s\n", s.image.c_str());
  }
}

void setup_cluster(CLI::App& sub) {
  auto s = std::make_shared<ClusterSettings>();
  sub.add_option("input", s->input, "Mesh (.obj, .mgf) or scene (.json)")->required()->check(CLI::ExistingFile);
  sub.add_option("--clusters,-k", s->clusters, "Number of clusters K of the partition")
      ->required()
      ->check(CLI::PositiveNumber);
  sub.add_option("--dir-bias", s->dir_bias, "Weight α1 of the orientation error Edir (default 1)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--shape-bias", s->shape_bias, "Weight α2 of the shape penalty Eshape (default 1; 0 = off)")
      ->check(CLI::NonNegativeNumber);
  sub.add_option("--ids", s->ids, "Write one cluster id per input face (file order)");
  sub.add_option("--image", s->image, "Write a false-colour picture of the partition (.png or .exr)");
  sub.add_option("--obj", s->obj, "Write the mesh with one group and material per cluster (+ .mtl)");
  sub.add_flag("--planes", s->planes, "Draw each cluster's fit plane clipped to its box in --image");
  sub.add_option("--width", s->width, "Picture width (default: the scene camera's, or 512)")->check(CLI::PositiveNumber);
  sub.add_option("--height", s->height, "Picture height")->check(CLI::PositiveNumber);
  sub.add_option("--heap", s->heap, "Contraction heap: lazy (default) or indexed")
      ->check(CLI::IsMember({"lazy", "indexed"}));
  sub.add_option("--exact-box-faces", s->exact_box_faces, "Exact OBB extents up to this many faces per node")
      ->check(CLI::PositiveNumber);
  sub.add_flag("--box-tightness", s->tightness, "Measure merged OBBs against exact extents");
  sub.callback([s] { run_cluster(*s); });
}

}  // namespace
FACERAD_COMMAND(cluster, "cluster", "Face cluster hierarchy: K-cluster partition, ids, picture, statistics", 30,
                setup_cluster);
}  // namespace facerad::app
