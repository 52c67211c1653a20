#include "render/scaling_study.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <thread>

#include "cluster/face_clustering.h"
#include "radiosity/face_cluster_radiosity.h"
#include "radiosity/progressive_radiosity.h"
#include "radiosity/volume_clustering.h"
#include "render/compare.h"
#include "render/image_io.h"
#include "render/log_plot.h"
#include "render/path_tracer.h"
#include "render/solution_display.h"
#include "scene/log.h"
#include "scene/mesh_topology.h"
#include "scene/museum_scene.h"
#include "scene/ray_scene.h"
#include "scene/scene_loader.h"
#include "scene/timer.h"

namespace facerad {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What a child process sends back through its pipe: plain data, fixed size (well under the pipe
// buffer, so the child never blocks writing it).
struct ChildRecord {
  int ok = 0;
  char message[480] = {};
  double triangles = 0;
  double load_s = 0, bvh_s = 0, cluster_s = 0, cluster_cpu_s = 0, refine_s = 0, solve_s = 0, render_s = 0;
  double total_wall_s = 0, cpu_s = 0, peak_memory_mb = 0;
  double elements = 0, links = 0, rays = 0, relative_rmse = 0;
};

double process_cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

// Runs work(record) in a forked child; kills it after timeout_s. The returned record's ok is 0
// with a message when the child failed, crashed or timed out.
template <class Work>
ChildRecord run_in_child(Work work, double timeout_s) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("bench scaling: pipe() failed");
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("bench scaling: fork() failed");
  if (pid == 0) {
    close(fds[0]);
    ChildRecord record;
    try {
      work(record);
      record.ok = 1;
    } catch (const std::exception& e) {
      record.ok = 0;
      std::snprintf(record.message, sizeof record.message, "%s", e.what());
    }
    ssize_t written = write(fds[1], &record, sizeof record);
    (void)written;
    close(fds[1]);
    std::fflush(stdout);
    std::fflush(stderr);
    _exit(0);  // no atexit/static destructors of the parent's state in the child
  }
  close(fds[1]);
  Timer timer;
  int status = 0;
  bool timed_out = false;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (timer.seconds() > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ChildRecord record;
  const ssize_t got = timed_out ? 0 : read(fds[0], &record, sizeof record);
  close(fds[0]);
  if (timed_out) {
    record = {};
    std::snprintf(record.message, sizeof record.message, "timeout after %.0f s", timeout_s);
  } else if (got != ssize_t(sizeof record)) {
    record = {};
    if (WIFSIGNALED(status))
      std::snprintf(record.message, sizeof record.message, "crashed (signal %d)", WTERMSIG(status));
    else
      std::snprintf(record.message, sizeof record.message, "child exited with status %d and no result",
                    WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
  return record;
}

double phase(const RadiosityStats& stats, const char* name) {
  double sum = 0;
  for (const auto& [n, s] : stats.phase_seconds)
    if (n == name) sum += s;
  return sum;
}

void run_method(const ScalingOptions& options, const std::string& method, const fs::path& scene_path,
                const fs::path& reference_path, ChildRecord& record) {
  set_log_level(LogLevel::kWarning);
  Timer total;
  const double cpu_start = process_cpu_seconds();
  Timer t;
  Scene scene = load_scene(scene_path);
  record.load_s = t.seconds();
  record.triangles = double(scene.mesh.triangle_count());
  t.reset();
  RayScene rays(scene.mesh);
  record.bvh_s = t.seconds();
  Camera camera = scene.camera_or_framing();
  camera.width = options.width;
  camera.height = options.height;

  RadiositySolution solution;
  ClusterTree tree;
  if (method == "fcr" || method == "volume") {
    t.reset();
    const double cpu0 = process_cpu_seconds();
    if (method == "fcr")
      tree = build_cluster_tree(scene.mesh, build_topology(scene.mesh), ClusterOptions{}, nullptr);
    else
      tree = build_volume_cluster_tree(scene.mesh);
    record.cluster_s = t.seconds();
    record.cluster_cpu_s = process_cpu_seconds() - cpu0;
    FcrOptions fcr;
    fcr.error = options.error;
    if (method == "volume") fcr.cluster_transfer = ClusterTransfer::kIsotropic;
    solution = solve_face_cluster_radiosity(scene, tree, rays, fcr);
    record.refine_s = phase(solution.stats, "refine");
    record.solve_s = phase(solution.stats, "solve") + phase(solution.stats, "push");
  } else if (method == "progressive") {
    // Patches = the input triangles (as the paper's progressive curve); no clustering phase.
    ProgressiveOptions progressive;
    progressive.max_patch_area = 0.0f;
    progressive.threshold = float(options.error * 10.0);
    solution = solve_progressive_radiosity(scene, rays, progressive);
    record.refine_s = phase(solution.stats, "mesh");
    record.solve_s = phase(solution.stats, "shoot");
  } else {
    throw std::runtime_error("unknown method " + method);
  }
  record.elements = double(solution.stats.elements);
  record.links = double(solution.stats.links);
  record.rays = double(solution.stats.rays);
  t.reset();
  Image image = render_flat(scene, rays, camera, solution, options.display_spp);
  record.render_s = t.seconds();
  record.total_wall_s = total.seconds();
  record.cpu_s = process_cpu_seconds() - cpu_start;
  record.peak_memory_mb = double(peak_memory_bytes()) / double(1 << 20);
  const Image reference = read_image(reference_path);
  record.relative_rmse = compare_images(image, reference, method, reference_path.string()).relative_rmse;
}

std::string number(double v) {
  if (std::isnan(v)) return "nan";
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string csv_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void write_csv(const fs::path& path, const std::vector<ScalingRow>& rows) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << scaling_csv_header() << "\n";
  for (const ScalingRow& r : rows) {
    out << r.target_triangles << "," << r.triangles << "," << r.method << "," << csv_quoted(r.status);
    for (double v : {r.load_s, r.bvh_s, r.cluster_s, r.cluster_cpu_s, r.refine_s, r.solve_s, r.render_s,
                     r.total_wall_s, r.cpu_s, r.peak_memory_mb, r.elements, r.links, r.rays, r.relative_rmse})
      out << "," << number(v);
    out << "\n";
  }
  if (!out) throw std::runtime_error("error writing " + path.string());
}

ScalingRow unmeasured_row(size_t target, size_t triangles, const std::string& method, const std::string& status) {
  ScalingRow r;
  r.target_triangles = target;
  r.triangles = triangles;
  r.method = method;
  r.status = status;
  for (double* v : {&r.load_s, &r.bvh_s, &r.cluster_s, &r.cluster_cpu_s, &r.refine_s, &r.solve_s, &r.render_s,
                    &r.total_wall_s, &r.cpu_s, &r.peak_memory_mb, &r.elements, &r.links, &r.rays, &r.relative_rmse})
    *v = kNaN;
  return r;
}

void draw_plots(const ScalingOptions& options, const std::vector<ScalingRow>& rows, ScalingReport& report) {
  // Figure 7: refine + solve time (the radiosity solution, as in the paper) against input triangles.
  // Figure 6: clustering time against faces (fcr's face clusters and the volume BVH).
  LogPlot time_plot{"Radiosity time vs input triangles (fig. 7)", "input triangles", "refine + solve time (s)"};
  LogPlot cluster_plot{"Clustering time vs faces (fig. 6)", "faces", "clustering time (s)"};
  for (const std::string& method : options.methods) {
    PlotSeries solve{method, {}}, cluster{method, {}};
    for (const ScalingRow& r : rows) {
      if (r.method != method || r.status != "ok") continue;
      solve.points.push_back({double(r.triangles), r.refine_s + r.solve_s});
      if (method != "progressive") cluster.points.push_back({double(r.triangles), r.cluster_s});
    }
    time_plot.series.push_back(solve);
    if (method != "progressive") cluster_plot.series.push_back(cluster);
  }
  report.time_plot = options.out_dir / "time_vs_triangles.png";
  report.cluster_plot = options.out_dir / "cluster_time_vs_faces.png";
  write_png_display(report.time_plot, draw_log_plot(time_plot, 640, 480));
  write_png_display(report.cluster_plot, draw_log_plot(cluster_plot, 640, 480));
}

}  // namespace

std::string scaling_csv_header() {
  return "target_triangles,triangles,method,status,load_s,bvh_s,cluster_s,cluster_cpu_s,refine_s,solve_s,render_s,"
         "total_wall_s,cpu_s,peak_memory_mb,elements,links,rays,relative_rmse";
}

double project_seconds(const std::vector<std::pair<double, double>>& measured, double next_size) {
  if (measured.empty()) return 0.0;
  const auto [n1, t1] = measured.back();
  if (measured.size() == 1 || t1 <= 0.0) return t1 * next_size / n1;
  const auto [n0, t0] = measured[measured.size() - 2];
  double slope = 1.0;
  if (t0 > 0.0 && n1 > n0) slope = std::max(0.0, std::log(t1 / t0) / std::log(n1 / n0));
  return t1 * std::pow(next_size / n1, slope);
}

ScalingReport run_scaling_study(const ScalingOptions& options) {
  if (options.sizes.empty()) throw std::runtime_error("bench scaling: no sizes");
  if (options.methods.empty()) throw std::runtime_error("bench scaling: no methods");
  for (const std::string& m : options.methods)
    if (m != "fcr" && m != "volume" && m != "progressive")
      throw std::runtime_error("bench scaling: unknown method '" + m + "' (fcr, volume, progressive)");
  fs::create_directories(options.out_dir);
  // A run may exceed its projection; it is stopped at twice the budget (at least a minute), and
  // the method is then skipped for the larger sizes like a projected one.
  const double timeout_s = std::max(60.0, 2.0 * options.budget_seconds);
  ScalingReport report;
  std::vector<std::vector<std::pair<double, double>>> measured(options.methods.size());
  std::vector<std::string> stopped(options.methods.size());
  for (size_t target : options.sizes) {
    const fs::path dir = options.out_dir / ("museum-" + std::to_string(target));
    const fs::path scene_path = dir / "museum.json", reference_path = dir / "reference.exr";
    if (options.progress) std::fprintf(stderr, "bench scaling: museum %zu triangles: generating\n", target);
    ChildRecord generated = run_in_child(
        [&](ChildRecord& r) {
          set_log_level(LogLevel::kWarning);
          MuseumOptions museum;
          museum.target_triangles = target;
          MuseumScene scene = build_museum(museum);
          r.triangles = double(scene.triangle_count());
          write_museum(scene, dir, /*overwrite=*/true, "facerad bench scaling");
        },
        timeout_s);
    if (!generated.ok) {
      for (const std::string& m : options.methods)
        report.rows.push_back(unmeasured_row(target, 0, m, std::string("failed: museum: ") + generated.message));
      continue;
    }
    const size_t triangles = size_t(generated.triangles);
    if (options.progress)
      std::fprintf(stderr, "bench scaling: museum %zu: path-traced reference %dx%d, %d spp\n", triangles,
                   options.width, options.height, options.reference_spp);
    ChildRecord reference = run_in_child(
        [&](ChildRecord&) {
          set_log_level(LogLevel::kWarning);
          Scene scene = load_scene(scene_path);
          RayScene rays(scene.mesh);
          Camera camera = scene.camera_or_framing();
          camera.width = options.width;
          camera.height = options.height;
          PathTraceOptions pt;
          pt.samples_per_pixel = options.reference_spp;
          pt.progress = false;
          write_exr(reference_path, render_path_traced(scene, rays, camera, pt));
        },
        timeout_s);
    for (size_t m = 0; m < options.methods.size(); ++m) {
      const std::string& method = options.methods[m];
      if (!reference.ok) {
        report.rows.push_back(unmeasured_row(target, triangles, method,
                                             std::string("failed: reference: ") + reference.message));
        continue;
      }
      if (!stopped[m].empty()) {
        report.rows.push_back(unmeasured_row(target, triangles, method, stopped[m]));
        continue;
      }
      const double projected = project_seconds(measured[m], double(triangles));
      if (projected > options.budget_seconds) {
        char status[96];
        std::snprintf(status, sizeof status, "skipped (projected %.0f s > budget)", projected);
        stopped[m] = status;
        if (options.progress) std::fprintf(stderr, "bench scaling: %s at %zu: %s\n", method.c_str(), triangles, status);
        report.rows.push_back(unmeasured_row(target, triangles, method, status));
        continue;
      }
      if (options.progress) std::fprintf(stderr, "bench scaling: %s at %zu triangles...\n", method.c_str(), triangles);
      const ChildRecord r = run_in_child(
          [&](ChildRecord& rec) { run_method(options, method, scene_path, reference_path, rec); }, timeout_s);
      if (!r.ok) {
        report.rows.push_back(unmeasured_row(target, triangles, method, std::string("failed: ") + r.message));
        char status[96];
        std::snprintf(status, sizeof status, "skipped (failed at %zu)", triangles);
        stopped[m] = status;
        if (options.progress) std::fprintf(stderr, "bench scaling: %s failed: %s\n", method.c_str(), r.message);
        continue;
      }
      ScalingRow row;
      row.target_triangles = target;
      row.triangles = size_t(r.triangles);
      row.method = method;
      row.status = "ok";
      row.load_s = r.load_s, row.bvh_s = r.bvh_s, row.cluster_s = r.cluster_s, row.cluster_cpu_s = r.cluster_cpu_s;
      row.refine_s = r.refine_s, row.solve_s = r.solve_s, row.render_s = r.render_s;
      row.total_wall_s = r.total_wall_s, row.cpu_s = r.cpu_s, row.peak_memory_mb = r.peak_memory_mb;
      row.elements = r.elements, row.links = r.links, row.rays = r.rays, row.relative_rmse = r.relative_rmse;
      measured[m].push_back({double(row.triangles), row.total_wall_s});
      if (options.progress)
        std::fprintf(stderr,
                     "bench scaling: %s at %zu: cluster %.3f s, refine %.3f s, solve %.3f s, total %.3f s wall / "
                     "%.3f s CPU, %.0f MB, %.0f links, rel. RMSE %.4f\n",
                     method.c_str(), row.triangles, row.cluster_s, row.refine_s, row.solve_s, row.total_wall_s,
                     row.cpu_s, row.peak_memory_mb, row.links, row.relative_rmse);
      report.rows.push_back(row);
    }
    // Written after every size, so an interrupted study keeps what it measured.
    report.csv = options.out_dir / "scaling.csv";
    write_csv(report.csv, report.rows);
  }
  report.csv = options.out_dir / "scaling.csv";
  write_csv(report.csv, report.rows);
  draw_plots(options, report.rows, report);
  return report;
}

}  // namespace facerad
