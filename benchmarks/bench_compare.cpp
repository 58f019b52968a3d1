/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * bench_compare: end-to-end comparison of our methods and the peers on whole clouds, as
 * one markdown table per cloud (README "How it compares"; regenerate everything with
 * benchmarks/compare.sh). Not a test: it asserts nothing.
 *
 *   bench_compare [--methods m1,m2,..] [--markdown FILE] [--json FILE]
 *                 [--write-meshes DIR] CLOUD...
 *
 * Methods, run in this order on every cloud (peers only when built in). Ours are
 * pcl_consensus_mesh command lines run through the library's MeshingPipeline:
 *   consensus      defaults (tangent Delaunay; --denoise auto)    pcl_consensus_mesh IN
 * OUT consensus_bpa  the BPA radius sweep                           --sampler bpa tiled
 * tiled consensus, default cells                 --method tiled bpa            one
 * ball-pivoting run, 3 derived radii         --method bpa open3d_bpa1    Open3D ball
 * pivoting, r = 3·d̄ open3d_bpa3    Open3D ball pivoting, radii 1.5·d̄, 3·d̄, 6·d̄ pcl_gp3
 * pcl::GreedyProjectionTriangulation, mu 2.5, radius 5·s̃ cgal_afront
 * CGAL::advancing_front_surface_reconstruction, defaults d̄ is the mean distance to the
 * nearest other point (Open3D's compute_nearest_neighbor_distance, whose mean is the
 * recipe its users scale BPA radii from); s̃ is the median nearest-neighbour distance (the
 * spacing our GP3 sweep uses).
 *
 * Each method runs in a fresh child process (this program re-executed with --child), so
 * the peak memory read from wait4()'s ru_maxrss is that method's alone: loading the cloud
 * plus meshing. The child times only the meshing call (wall clock and process CPU time;
 * for ours the pipeline without its report: normals check, layer test, denoising when
 * chosen, the method), writes the triangles to a file and exits; the parent scores
 * every mesh with the same computeMeshReport() the app's --report uses. Our rows run
 * the app's own pipeline, so they match `pcl_consensus_mesh IN OUT [options] --report
 * r.json` (compare.sh checks this on the bunny).
 */
#include "bench_compare_peers.h"

#include "pipeline/normal_orientation.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/pipeline.h>

#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/surface/gp3.h>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

using namespace pcl_consensus;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

/** What one method's child sends back. */
struct MethodOutput
{
  double seconds = 0.0;     ///< wall clock of the meshing call
  double cpu_seconds = 0.0; ///< process CPU time of the meshing call (all threads)
  Triangles triangles;
  std::vector<float> scores; ///< consensus score per face; empty for non-consensus
  std::string settings;      ///< the parameters used, for the table's notes
  /** The mesh's vertex positions when the method moved the points (our --denoise
   * auto → MLS), else empty: the faces index the input's points as they are. */
  std::vector<Eigen::Vector3f> moved;
};

/** The cloud's nearest-neighbour spacing, computed once by the parent (so that the
 * peers' parameter choice costs neither their time nor their memory). */
struct Spacing
{
  double mean = 0.0;   ///< mean distance to the nearest other point (d̄)
  double median = 0.0; ///< median of the same distances (s̃)
};

struct Method
{
  const char* name;
  const char* label; ///< the table's first column
  bool peer;
  std::function<bool(const Cloud::ConstPtr&, const Spacing&, MethodOutput&)> run;
};

// ------------------------------------------------------------------ helpers

/** Reads the cloud as the app does (non-finite points dropped) and keeps its normals,
 * normalised, as the app's default --normals auto does for a cloud with valid normals. */
bool
loadCloud(const std::string& path, Cloud& cloud, std::string& error)
{
  CloudReadInfo info;
  if (!readCloud(path, cloud, info)) {
    error = info.error;
    return false;
  }
  if (!info.has_normals || countInvalidNormals(cloud) > 0) {
    error = path + ": every point needs a valid normal (the comparison keeps them)";
    return false;
  }
  normalizeNormals(cloud);
  return true;
}

void
splitCloud(const Cloud& cloud, std::vector<Eigen::Vector3f>& points,
           std::vector<Eigen::Vector3f>& normals)
{
  points.resize(cloud.size());
  normals.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    points[i] = cloud[i].getVector3fMap();
    normals[i] = cloud[i].getNormalVector3fMap();
  }
}

/** Distance from every point to its nearest other point. */
Spacing
nearestNeighbourSpacing(const Cloud& cloud)
{
  pcl::KdTreeFLANN<pcl::PointNormal> tree;
  tree.setInputCloud(cloud.makeShared());
  std::vector<double> d(cloud.size(), 0.0);
  pcl::Indices idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (tree.nearestKSearch(cloud[i], 2, idx, d2) == 2)
      d[i] = std::sqrt(static_cast<double>(d2[1]));
  double sum = 0.0;
  for (double x : d)
    sum += x;
  const double mean = d.empty() ? 0.0 : sum / static_cast<double>(d.size());
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return {mean, d.empty() ? 0.0 : *mid};
}

std::string
listRadii(const std::vector<double>& radii)
{
  std::ostringstream s;
  s.precision(3);
  for (std::size_t i = 0; i < radii.size(); ++i)
    s << (i ? ", " : "") << radii[i];
  return s.str();
}

/** Wall and CPU seconds of \a f. */
template <typename F>
void
timed(MethodOutput& out, F&& f)
{
  timespec c0{}, c1{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  const auto t0 = std::chrono::steady_clock::now();
  f();
  out.seconds
    = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  out.cpu_seconds = static_cast<double>(c1.tv_sec - c0.tv_sec)
                    + 1e-9 * static_cast<double>(c1.tv_nsec - c0.tv_nsec);
}

// ------------------------------------------------------------------ our methods
// Each row is a pcl_consensus_mesh command line run through the same library pipeline
// (MeshingPipeline: normals policy, layer test and --denoise auto, the method), so a
// row is what a user gets from that command, not a hand-configured class.

/** Runs `pcl_consensus_mesh IN OUT` + \a args (option name, value; "" for none) on
 * the cloud: the timed call is the whole pipeline without its report. */
bool
runPipeline(const Cloud::ConstPtr& cloud,
            const std::vector<std::pair<std::string, std::string>>& args,
            MethodOutput& out)
{
  PipelineOptions options;
  std::string error, command = "defaults";
  for (const auto& a : args) {
    if (!setPipelineOption(options, a.first, a.second, error)) {
      std::fprintf(stderr, "bench_compare: %s\n", error.c_str());
      return false;
    }
    command = (command == "defaults" ? "--" : command + " --") + a.first
              + (a.second.empty() ? "" : " " + a.second);
  }
  MeshingPipeline pipeline(options);
  pipeline.setReportLevel(ReportLevel::None);
  PipelineInput input;
  input.cloud = cloud;
  input.has_normals = true;
  PipelineResult result;
  bool ok = false;
  timed(out, [&] { ok = pipeline.run(input, result); });
  if (!ok) {
    std::fprintf(stderr, "bench_compare: %s\n", result.error.c_str());
    return false;
  }
  out.triangles = std::move(result.triangles);
  out.scores = std::move(result.scores);
  if (result.report.run.denoise == DenoiseMode::Mls) {
    out.moved.resize(result.cloud->size());
    for (std::size_t i = 0; i < out.moved.size(); ++i)
      out.moved[i] = (*result.cloud)[i].getVector3fMap();
  }
  const PipelineRunInfo& run = result.report.run;
  out.settings = command + ": " + run.method
                 + (run.sampler.empty() ? "" : ", " + run.sampler)
                 + (run.denoise == DenoiseMode::Mls ? ", denoised (mls)" : "")
                 + (run.cells ? ", " + std::to_string(run.cells) + " cells" : "");
  return true;
}

// ------------------------------------------------------------------ peers

bool
runOpen3d(const Cloud::ConstPtr& cloud, const Spacing& spacing, MethodOutput& out,
          const std::vector<double>& factors)
{
  std::vector<Eigen::Vector3f> points, normals;
  splitCloud(*cloud, points, normals);
  std::vector<double> radii;
  for (double f : factors)
    radii.push_back(f * spacing.mean);
  bool ok = false;
  timed(out,
        [&] { ok = bench::open3dBallPivoting(points, normals, radii, out.triangles); });
  out.settings = "radii " + listRadii(radii);
  return ok;
}

bool
runGreedyProjection(const Cloud::ConstPtr& cloud, const Spacing& spacing,
                    MethodOutput& out)
{
  const double radius = 5.0 * spacing.median;
  pcl::GreedyProjectionTriangulation<pcl::PointNormal> gp3;
  // PCL's tutorial settings, with the search radius (longest edge) scaled to the cloud:
  // 5 × the median spacing, the middle of our GP3 sweep's 3–8 × range.
  gp3.setSearchRadius(radius);
  gp3.setMu(2.5);
  gp3.setMaximumNearestNeighbors(100);
  gp3.setMaximumSurfaceAngle(M_PI / 4);
  gp3.setMinimumAngle(M_PI / 18);
  gp3.setMaximumAngle(2 * M_PI / 3);
  gp3.setNormalConsistency(true); // our normals are oriented
  std::vector<pcl::Vertices> polygons;
  timed(out, [&] {
    pcl::search::KdTree<pcl::PointNormal>::Ptr tree(
      new pcl::search::KdTree<pcl::PointNormal>);
    tree->setInputCloud(cloud);
    gp3.setInputCloud(cloud);
    gp3.setSearchMethod(tree);
    gp3.reconstruct(polygons);
  });
  polygonsToTriangles(polygons, out.triangles);
  std::ostringstream s;
  s.precision(3);
  s << "mu 2.5, radius " << radius << ", 100 NN";
  out.settings = s.str();
  return true;
}

bool
runCgal(const Cloud::ConstPtr& cloud, const Spacing&, MethodOutput& out)
{
  std::vector<Eigen::Vector3f> points, normals;
  splitCloud(*cloud, points, normals);
  bool ok = false;
  timed(out, [&] { ok = bench::cgalAdvancingFront(points, out.triangles); });
  out.settings = "defaults (radius ratio bound 5, beta 0.52)";
  // CGAL winds its surface by a convention of its own, consistently; a user with
  // oriented normals flips it once. Untimed, and said in the settings, so that
  // roughness and "agree with normals" compare surfaces, not conventions.
  std::size_t agree = 0;
  for (const Triangle& t : out.triangles) {
    const Eigen::Vector3f n
      = (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]);
    agree += n.dot(normals[t[0]] + normals[t[1]] + normals[t[2]]) > 0.0f;
  }
  if (2 * agree < out.triangles.size()) {
    for (Triangle& t : out.triangles)
      std::swap(t.v[1], t.v[2]);
    out.settings += ", all faces flipped to the normals";
  }
  return ok;
}

std::vector<Method>
allMethods()
{
  std::vector<Method> m;
  using Args = std::vector<std::pair<std::string, std::string>>;
  const auto ours = [&m](const char* name, const char* label, Args args) {
    m.push_back({name, label, false,
                 [args](auto c, auto&, auto& o) { return runPipeline(c, args, o); }});
  };
  ours("consensus", "consensus (defaults)", {});
  ours("consensus_every", "consensus, every point a seed", {{"seed-cover", "0"}});
  ours("consensus_bpa", "consensus, BPA sweep", {{"sampler", "bpa"}});
  ours("tiled", "tiled consensus", {{"method", "tiled"}});
  ours("bpa", "our BPA (3 radii)", {{"method", "bpa"}});
  if (bench::haveOpen3d()) {
    m.push_back({"open3d_bpa1", "Open3D BPA (1 radius)", true,
                 [](auto c, auto& s, auto& o) { return runOpen3d(c, s, o, {3.0}); }});
    m.push_back(
      {"open3d_bpa3", "Open3D BPA (3 radii)", true, [](auto c, auto& s, auto& o) {
         return runOpen3d(c, s, o, {1.5, 3.0, 6.0});
       }});
  }
  m.push_back({"pcl_gp3", "PCL GP3", true, runGreedyProjection});
  if (bench::haveCgal())
    m.push_back({"cgal_afront", "CGAL advancing front", true, runCgal});
  return m;
}

// ------------------------------------------------------------------ child side

template <typename T>
void
writeVector(std::ostream& out, const std::vector<T>& v)
{
  const std::uint64_t n = v.size();
  out.write(reinterpret_cast<const char*>(&n), sizeof(n));
  out.write(reinterpret_cast<const char*>(v.data()),
            static_cast<std::streamsize>(n * sizeof(T)));
}

template <typename T>
bool
readVector(std::istream& in, std::vector<T>& v)
{
  std::uint64_t n = 0;
  if (!in.read(reinterpret_cast<char*>(&n), sizeof(n)))
    return false;
  v.resize(n);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(v.data()),
                                   static_cast<std::streamsize>(n * sizeof(T))));
}

/** `--child METHOD CLOUD RESULT MEAN MEDIAN`: run one method, write its output to
 * RESULT. */
int
childMain(const std::string& method, const std::string& path, const std::string& result,
          const Spacing& spacing)
{
  Cloud::Ptr cloud(new Cloud);
  std::string error;
  if (!loadCloud(path, *cloud, error)) {
    std::fprintf(stderr, "bench_compare: %s\n", error.c_str());
    return 3;
  }
  for (const auto& m : allMethods()) {
    if (method != m.name)
      continue;
    MethodOutput out;
    if (!m.run(cloud, spacing, out))
      return 4;
    std::ofstream f(result, std::ios::binary);
    f.write(reinterpret_cast<const char*>(&out.seconds), sizeof(double));
    f.write(reinterpret_cast<const char*>(&out.cpu_seconds), sizeof(double));
    writeVector(f, out.triangles);
    writeVector(f, out.scores);
    writeVector(f, std::vector<char>(out.settings.begin(), out.settings.end()));
    writeVector(f, out.moved);
    return f.good() ? 0 : 5;
  }
  std::fprintf(stderr, "bench_compare: unknown method %s\n", method.c_str());
  return 2;
}

// ------------------------------------------------------------------ parent side

struct Row
{
  const Method* method = nullptr;
  bool ok = false;
  std::string failure;
  MethodOutput out;
  std::size_t peak_bytes = 0; ///< the child's ru_maxrss
  MeshReport report;
};

/** Re-executes this program for one method and waits for it. */
bool
spawnChild(const std::string& self, const std::string& method, const std::string& cloud,
           const Spacing& spacing, Row& row)
{
  const std::string result = std::filesystem::temp_directory_path().string()
                             + "/bench_compare_" + std::to_string(getpid()) + "_" + method
                             + ".bin";
  char mean[32], median[32];
  std::snprintf(mean, sizeof(mean), "%.17g", spacing.mean);
  std::snprintf(median, sizeof(median), "%.17g", spacing.median);
  std::vector<std::string> args{self, "--child", method, cloud, result, mean, median};
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    row.failure = "cannot start the child";
    return false;
  }
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) {
    row.failure = "wait4 failed";
    return false;
  }
  row.peak_bytes = static_cast<std::size_t>(usage.ru_maxrss) * 1024; // Linux: KiB
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    row.failure = WIFSIGNALED(status)
                    ? "killed by signal " + std::to_string(WTERMSIG(status))
                    : "exit " + std::to_string(WEXITSTATUS(status));
    std::filesystem::remove(result);
    return false;
  }
  std::ifstream f(result, std::ios::binary);
  std::vector<char> settings;
  const bool ok = f.read(reinterpret_cast<char*>(&row.out.seconds), sizeof(double))
                  && f.read(reinterpret_cast<char*>(&row.out.cpu_seconds), sizeof(double))
                  && readVector(f, row.out.triangles) && readVector(f, row.out.scores)
                  && readVector(f, settings) && readVector(f, row.out.moved);
  row.out.settings.assign(settings.begin(), settings.end());
  f.close();
  std::filesystem::remove(result);
  if (!ok)
    row.failure = "unreadable child output";
  return ok;
}

std::string
fixed(double v, int digits)
{
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

double
loadAverage()
{
  double load[1] = {0.0};
  return getloadavg(load, 1) == 1 ? load[0] : -1.0;
}

/** One markdown table for one cloud. */
void
writeMarkdown(std::ostream& md, const std::string& cloud_name, std::size_t points,
              const Spacing& spacing, const std::vector<Row>& rows, double load_before,
              double load_after)
{
  md << "#### " << cloud_name << " — " << points << " points\n\n"
     << "Nearest-neighbour spacing: mean d̄ = " << spacing.mean
     << ", median s̃ = " << spacing.median << ". "
     << "Load average (1 min) " << fixed(load_before, 2) << " before, "
     << fixed(load_after, 2) << " after; times are wall seconds of the meshing call, "
     << "× is the time relative to the consensus row of this run; roughness: the lean of "
     << "the faces against the input's local surface (mesh_report, as --report).\n\n"
     << "| method | seconds | × | CPU s | peak MB | faces | coverage | non-manifold "
        "v / e | orientation conflicts | clashing faces | boundary loops | components "
        "| agree with normals | mean radius ratio | roughness median | > 45° |\n"
     << "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  double base = 0.0;
  for (const auto& r : rows)
    if (r.ok && std::string(r.method->name) == "consensus")
      base = r.out.seconds;
  for (const auto& r : rows) {
    md << "| " << r.method->label << " | ";
    if (!r.ok) {
      md << "failed: " << r.failure << " | | | | | | | | | | | | | | |\n";
      continue;
    }
    const MeshReport& m = r.report;
    md << fixed(r.out.seconds, 2) << " | "
       << (base > 0 ? fixed(r.out.seconds / base, 2) : std::string("–")) << " | "
       << fixed(r.out.cpu_seconds, 2) << " | "
       << fixed(static_cast<double>(r.peak_bytes) / (1024.0 * 1024.0), 0) << " | "
       << m.faces << " | " << fixed(100.0 * m.vertex_coverage, 2) << "% | "
       << m.nonmanifold_vertices << " / " << m.nonmanifold_edges << " | "
       << m.same_direction_halfedge_pairs << " | " << m.faces_intersecting << " | "
       << m.boundary_loops << " | " << m.components << " | "
       << fixed(100.0 * m.faces_agree_with_normals, 2) << "% | "
       << fixed(m.radius_ratio.mean, 3) << " | ";
    if (m.roughness_computed)
      md << fixed(m.roughness.median_deg, 2) << "° | "
         << fixed(100.0 * m.roughness.frac_over_45, 2) << "% |\n";
    else
      md << "– | – |\n";
  }
  md << "\nSettings: ";
  bool first = true;
  for (const auto& r : rows)
    if (r.ok) {
      md << (first ? "" : "; ") << r.method->name << " " << r.out.settings;
      first = false;
    }
  md << ".\n\n";
}

void
writeJsonRows(std::ostream& js, const std::string& cloud, const std::vector<Row>& rows,
              bool& first)
{
  for (const auto& r : rows) {
    if (!r.ok)
      continue;
    js << (first ? "" : ",\n") << "{\"cloud\": \"" << cloud << "\", \"method\": \""
       << r.method->name << "\", \"seconds\": " << r.out.seconds
       << ", \"cpu_seconds\": " << r.out.cpu_seconds
       << ", \"peak_memory_bytes\": " << r.peak_bytes
       << ", \"report\": " << toJson(r.report, 0) << "}";
    first = false;
  }
}

/** Writes DIR/<cloud stem>_<method>.ply, coloured by score when the method has scores. */
void
writeRowMesh(const std::string& dir, const std::string& stem, const Cloud& cloud,
             const Row& row)
{
  std::filesystem::create_directories(dir);
  MeshWriteOptions wo;
  std::vector<float> values;
  if (!row.out.scores.empty()) {
    const float top = *std::max_element(row.out.scores.begin(), row.out.scores.end());
    for (float s : row.out.scores)
      values.push_back(top > 0.f ? s / top : 0.f);
    wo.face_values = &values;
    wo.face_value_name = "score";
    wo.face_colors = true;
  }
  std::string error;
  const std::string path = dir + "/" + stem + "_" + row.method->name + ".ply";
  Cloud moved;
  if (row.out.moved.size() == cloud.size()) { // the mesh as the method left its points
    moved = cloud;
    for (std::size_t i = 0; i < moved.size(); ++i)
      moved[i].getVector3fMap() = row.out.moved[i];
  }
  if (!writeMesh(path, moved.empty() ? cloud : moved, row.out.triangles, wo, error))
    std::fprintf(stderr, "bench_compare: %s\n", error.c_str());
}

int
usage()
{
  std::fprintf(
    stderr, "usage: bench_compare [--methods m1,m2,..] [--markdown FILE] [--json FILE] "
            "[--write-meshes DIR] CLOUD...\nmethods:");
  for (const auto& m : allMethods())
    std::fprintf(stderr, " %s", m.name);
  std::fprintf(stderr, "\n");
  return 2;
}

} // namespace

int
main(int argc, char** argv)
{
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  if (argc == 7 && std::string(argv[1]) == "--child")
    return childMain(argv[2], argv[3], argv[4],
                     Spacing{std::atof(argv[5]), std::atof(argv[6])});

  std::vector<std::string> clouds, only;
  std::string markdown_path, json_path, mesh_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--methods" && has_value) {
      std::stringstream s(argv[++i]);
      for (std::string name; std::getline(s, name, ',');)
        only.push_back(name);
    } else if (a == "--markdown" && has_value)
      markdown_path = argv[++i];
    else if (a == "--json" && has_value)
      json_path = argv[++i];
    else if (a == "--write-meshes" && has_value)
      mesh_dir = argv[++i];
    else if (!a.empty() && a[0] == '-')
      return usage();
    else
      clouds.push_back(a);
  }
  if (clouds.empty())
    return usage();
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::vector<Method> methods = allMethods();

  std::ostringstream md;
  std::ostringstream js;
  js << "[\n";
  bool first_json = true;
  for (const auto& path : clouds) {
    Cloud::Ptr cloud(new Cloud);
    std::string error;
    if (!loadCloud(path, *cloud, error)) {
      std::fprintf(stderr, "bench_compare: %s (skipped)\n", error.c_str());
      continue;
    }
    std::vector<Eigen::Vector3f> points, normals;
    splitCloud(*cloud, points, normals);
    const std::string name = std::filesystem::path(path).filename().string();
    const Spacing spacing = nearestNeighbourSpacing(*cloud);
    const double load_before = loadAverage();
    std::vector<Row> rows;
    for (const auto& m : methods) {
      if (!only.empty() && std::find(only.begin(), only.end(), m.name) == only.end())
        continue;
      Row row;
      row.method = &m;
      std::fprintf(stderr, "bench_compare: %s: %s ...\n", name.c_str(), m.name);
      row.ok = spawnChild(self, m.name, path, spacing, row);
      if (row.ok) {
        // The same scoring as the app's --report (clash count included): a mesh over
        // moved points is measured where its vertices are, its roughness against the
        // input as given (as the app's report and shared/tools/roughness.py do).
        MeshReportOptions ro;
        const bool moved = row.out.moved.size() == points.size();
        if (moved) {
          ro.roughness_positions = &points;
          ro.roughness_normals = &normals;
        }
        row.ok = computeMeshReport(moved ? row.out.moved : points, &normals,
                                   row.out.triangles, row.report, ro);
        if (!row.ok)
          row.failure = row.report.error;
        else
          std::fprintf(stderr, "bench_compare:   %.2f s, %s\n", row.out.seconds,
                       summaryLine(row.report).c_str());
      }
      if (row.ok && !mesh_dir.empty())
        writeRowMesh(mesh_dir, std::filesystem::path(path).stem().string(), *cloud, row);
      rows.push_back(std::move(row));
      rows.back().out.triangles.clear(); // keep only the report: big clouds, many rows
      rows.back().out.triangles.shrink_to_fit();
    }
    writeMarkdown(md, name, cloud->size(), spacing, rows, load_before, loadAverage());
    writeJsonRows(js, name, rows, first_json);
  }
  js << "\n]\n";
  std::cout << md.str();
  if (!markdown_path.empty())
    std::ofstream(markdown_path) << md.str();
  if (!json_path.empty())
    std::ofstream(json_path) << js.str();
  return 0;
}
