/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_mesh INPUT OUTPUT [options]      (DESIGN §8; --help lists the options)
 *
 * One command from a scan to a mesh: read the cloud (NaN/Inf points dropped, the others
 * kept in input order), keep or estimate and orient the normals, optionally denoise with
 * MLS, mesh (consensus of a BPA radius sweep, plain BPA, or the consensus of given
 * meshes), write the mesh and print a one-line summary; --report writes the DESIGN §9
 * report as JSON.
 *
 * Exit codes: 0 ok; 2 bad usage or parameter (also an OUTPUT or --report path that
 * cannot be written, checked before any work); 3 unreadable or invalid input; 4 no mesh.
 */
#include "mesh_app_from_meshes.h"
#include "mesh_app_options.h"

#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/geometry.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/normal_orientation.h>
#include <pcl_consensus/reconstruction_sampler.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include <pcl/common/point_tests.h>
#include <pcl/common/time.h>
#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <omp.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace pcl_consensus;
using namespace pcl_consensus::app;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

const char* g_argv0 = "pcl_consensus_mesh";

/** A failed run: exit code and the one-line message. */
struct Failure
{
  int code;
  std::string message;
};

/** Stage timing, progress lines on stderr (--progress) and notes (unless --quiet). */
class Run
{
public:
  Run(const MeshAppOptions& o, int stages) : o_(o), stages_(stages) {}

  void begin(const std::string& name, const std::string& detail = {})
  {
    name_ = name;
    stage_watch_.reset();
    if (o_.progress)
      std::fprintf(stderr, "%s: [%3d%%] %s%s%s (%.2f s elapsed)\n", g_argv0,
                   100 * done_ / stages_, name.c_str(), detail.empty() ? "" : ": ",
                   detail.c_str(), total_.getTimeSeconds());
  }
  void end()
  {
    seconds_.emplace_back(name_, stage_watch_.getTimeSeconds());
    done_ = std::min(done_ + 1, stages_);
  }
  /** Stages measured inside the library (sampling, extraction) are added as they are. */
  void add(const std::string& name, double seconds)
  {
    seconds_.emplace_back(name, seconds);
  }
  void note(const char* fmt, ...) const
  {
    if (o_.quiet)
      return;
    std::fprintf(stderr, "%s: ", g_argv0);
    va_list args;
    va_start(args, fmt);
    std::vfprintf(stderr, fmt, args);
    va_end(args);
    std::fputc('\n', stderr);
  }
  void finish() const
  {
    if (o_.progress)
      std::fprintf(stderr, "%s: [100%%] done (%.2f s elapsed)\n", g_argv0,
                   total_.getTimeSeconds());
  }
  const std::vector<std::pair<std::string, double>>& seconds() const { return seconds_; }

private:
  const MeshAppOptions& o_;
  int stages_;
  int done_ = 0;
  std::string name_;
  pcl::StopWatch total_, stage_watch_;
  std::vector<std::pair<std::string, double>> seconds_;
};

/** Median distance to the 6th nearest neighbour over at most ~5000 evenly strided points:
 * the cloud's sampling scale. O(m log n). */
double
sampleSpacing(const Cloud& cloud)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    (*xyz)[i].getVector3fMap() = cloud[i].getVector3fMap();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / 5000);
  std::vector<float> d;
  pcl::Indices idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < cloud.size(); i += stride)
    if (tree.nearestKSearch((*xyz)[i], 7, idx, d2) == 7)
      d.push_back(std::sqrt(d2[6]));
  if (d.empty())
    return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2),
                   d.end());
  return d[d.size() / 2];
}

/** Normals by --normals; fills \a how for the report. */
void
prepareNormals(const MeshAppOptions& o, const CloudReadInfo& info, Cloud& cloud, Run& run,
               std::string& how)
{
  const std::size_t invalid = info.has_normals ? countInvalidNormals(cloud) : 0;
  if (o.normals == NormalsMode::Keep) {
    if (!info.has_normals)
      throw Failure{3, o.input + " has no normals (--normals keep)"};
    if (invalid > 0)
      throw Failure{3, o.input + ": " + std::to_string(invalid) + " of "
                         + std::to_string(cloud.size())
                         + " normals are NaN or zero (--normals keep)"};
  }
  if (o.normals != NormalsMode::Estimate && info.has_normals && invalid == 0) {
    run.begin("normals", "keeping the input's");
    normalizeNormals(cloud);
    run.end();
    how = "kept";
    return;
  }
  if (o.normals == NormalsMode::Auto && info.has_normals)
    run.note("%zu of %zu input normals are NaN or zero: estimating all (k = %u)", invalid,
             cloud.size(), o.normal_k);
  else if (o.normals == NormalsMode::Auto)
    run.note("%s has no normals: estimating them (k = %u)", o.input.c_str(), o.normal_k);
  run.begin("normals", "estimating, k = " + std::to_string(o.normal_k));
  if (!estimateNormals(cloud, o.normal_k, o.threads))
    throw Failure{3, o.input + ": normal estimation failed ("
                       + std::to_string(cloud.size()) + " points)"};
  if (info.has_sensor_origin) {
    orientNormalsTowardViewpoint(cloud, info.sensor_origin);
    how = "estimated, oriented toward the sensor origin";
  } else {
    OrientationStats stats;
    if (!orientNormalsByPropagation(cloud, o.normal_k, &stats))
      throw Failure{3, o.input + ": normal orientation failed"};
    how = "estimated, oriented by MST propagation (" + std::to_string(stats.components)
          + " components)";
  }
  const std::size_t bad = countInvalidNormals(cloud);
  if (bad > 0)
    run.note(
      "%zu points have no estimable normal (too few distinct neighbours); they are "
      "not meshed",
      bad);
  run.end();
}

/** MLS projection: one output point per input point, in input order. Points MLS cannot
 * fit keep their position and normal; the others take the projected position and the
 * MLS surface normal, oriented like the point's previous normal. */
std::size_t
denoiseMls(const MeshAppOptions& o, Cloud::Ptr& cloud, double& radius)
{
  radius = o.mls_radius ? *o.mls_radius : 2.5 * sampleSpacing(*cloud);
  if (!(radius > 0.0))
    throw Failure{3, o.input + ": cannot derive an MLS radius (duplicate points?)"};
  pcl::MovingLeastSquares<pcl::PointNormal, pcl::PointNormal> mls;
  mls.setInputCloud(cloud);
  mls.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(
    new pcl::search::KdTree<pcl::PointNormal>(false)));
  mls.setSearchRadius(radius);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(o.threads == 0 ? static_cast<unsigned>(omp_get_max_threads())
                                        : o.threads);
  Cloud projected;
  mls.process(projected);
  const pcl::PointIndicesPtr corr = mls.getCorrespondingIndices();
  Cloud::Ptr out(new Cloud(*cloud));
  std::size_t moved = 0;
  if (corr && corr->indices.size() == projected.size())
    for (std::size_t j = 0; j < projected.size(); ++j) {
      const auto i = static_cast<std::size_t>(corr->indices[j]);
      const pcl::PointNormal& p = projected[j];
      if (i >= out->size() || !pcl::isFinite(p))
        continue;
      pcl::PointNormal& q = (*out)[i];
      const Eigen::Vector3f n = p.getNormalVector3fMap();
      q.getVector3fMap() = p.getVector3fMap();
      if (n.allFinite() && n.squaredNorm() > 0.f)
        q.getNormalVector3fMap()
          = n.dot((*cloud)[i].getNormalVector3fMap()) < 0.f ? -n : n;
      ++moved;
    }
  normalizeNormals(*out);
  cloud = out;
  return moved;
}

/** Per-face values for --color-by: f/max f, the radius ratio, or a value per cell.
 * Cells: neighbouring cells have consecutive indices, so the golden-ratio sequence
 * spreads them over the hue range (adjacent cells get distinct colours); a face a stitch
 * added (origin ≥ cells) gets NaN, which valueToColor() paints grey. */
std::vector<float>
faceValues(ColorBy by, const Cloud& cloud, const Triangles& tris,
           const std::vector<float>& scores, const std::vector<std::uint32_t>& origins,
           std::size_t cells)
{
  std::vector<float> v(tris.size(), 0.f);
  if (by == ColorBy::Cell) {
    for (std::size_t f = 0; f < tris.size() && f < origins.size(); ++f)
      v[f] = origins[f] < cells
               ? static_cast<float>(std::fmod(0.618033988749895 * origins[f], 1.0))
               : std::numeric_limits<float>::quiet_NaN();
  } else if (by == ColorBy::Score) {
    float max_score = 0.f;
    for (float s : scores)
      max_score = std::max(max_score, s);
    for (std::size_t f = 0; f < tris.size() && f < scores.size(); ++f)
      v[f] = max_score > 0.f ? scores[f] / max_score : 0.f;
  } else
    for (std::size_t f = 0; f < tris.size(); ++f)
      v[f] = static_cast<float>(geometry::radiusRatio(
        cloud[tris[f].v[0]].getVector3fMap().cast<double>().eval(),
        cloud[tris[f].v[1]].getVector3fMap().cast<double>().eval(),
        cloud[tris[f].v[2]].getVector3fMap().cast<double>().eval()));
  return v;
}

std::string
jsonString(const std::string& s)
{
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

/** Samplers (--sampler, --samples, --radii, --k) and extractor options of a consensus
 * run; unset options keep the library defaults. With --from-meshes the caller adds the
 * given meshes as the only sampler. */
void
configureConsensus(const MeshAppOptions& o, ConsensusReconstruction<pcl::PointNormal>& cr)
{
  if (o.from_meshes.empty()) {
    if (o.sampler == "bpa" || o.sampler == "both") {
      auto sweep = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
      if (o.samples)
        sweep->setNumberOfRadii(*o.samples);
      if (!o.radii.empty())
        sweep->setRadii(o.radii);
      cr.addSampler(sweep);
    }
    if (o.sampler == "gp3") // PCL's greedy projection over a mu x radius grid
      cr.addSampler(makeGreedyProjectionSweep<pcl::PointNormal>());
    if (o.sampler == "tsd" || o.sampler == "both") {
      auto tsd = std::make_shared<TangentDelaunaySampler<pcl::PointNormal>>();
      if (o.k)
        tsd->setK(*o.k);
      cr.addSampler(tsd);
    }
  }
  ConsensusExtractor& ex = cr.getExtractor();
  if (o.pairs)
    ex.setPairExtraction(*o.pairs);
  if (o.islands)
    ex.setSeedMode(*o.islands ? SeedMode::Islands : SeedMode::Grow);
  if (o.min_votes)
    ex.setMinVotes(*o.min_votes);
  if (o.clash)
    cr.setClashRejection(*o.clash);
}

int
runApp(const MeshAppOptions& o)
{
  const bool from_meshes = !o.from_meshes.empty();
  Run run(o, 5 + (from_meshes ? 1 : 0) + (o.denoise == Denoise::Mls ? 1 : 0));
  if (o.threads > 0)
    omp_set_num_threads(static_cast<int>(o.threads));

  // ------------------------------------------------------------ read
  run.begin("read", o.input);
  Cloud::Ptr cloud(new Cloud);
  CloudReadInfo info;
  if (!readCloud(o.input, *cloud, info))
    throw Failure{3, info.error};
  run.end();
  if (info.dropped_non_finite > 0)
    run.note("dropped %zu of %zu points with NaN/Inf coordinates; OUTPUT keeps the other "
             "%zu in input order",
             info.dropped_non_finite, info.points_in_file, cloud->size());
  if (cloud->size() < 3)
    throw Failure{3, o.input + ": only " + std::to_string(cloud->size())
                       + " finite points, at least 3 are needed"};

  MatchedMeshes matched;
  if (from_meshes) {
    run.begin("matching", std::to_string(o.from_meshes.size()) + " meshes");
    std::string error;
    if (!matchMeshesToCloud(o.from_meshes, *cloud, matched, error))
      throw Failure{3, error};
    run.end();
    if (matched.dropped_unmatched + matched.dropped_degenerate > 0)
      run.note("--from-meshes: dropped %zu of %zu triangles with a vertex matching no "
               "INPUT point within %.3g, %zu collapsed",
               matched.dropped_unmatched, matched.triangles_in, matched.tolerance,
               matched.dropped_degenerate);
  }

  // ------------------------------------------------------------ normals, denoise
  std::string normals_how;
  prepareNormals(o, info, *cloud, run, normals_how);
  double mls_radius = 0.0;
  std::size_t moved = 0;
  if (o.denoise == Denoise::Mls) {
    run.begin("denoise", "MLS projection");
    moved = denoiseMls(o, cloud, mls_radius);
    run.end();
    run.note("MLS (radius %.4g) moved %zu of %zu points", mls_radius, moved,
             cloud->size());
  }
  if (from_meshes) {
    orientMeshesLikeNormals(*cloud, matched);
    if (matched.flipped_meshes > 0)
      run.note(
        "--from-meshes: reversed %zu meshes whose faces disagreed with the normals",
        matched.flipped_meshes);
  }

  // ------------------------------------------------------------ mesh
  Triangles triangles;
  std::vector<float> scores;
  std::vector<std::uint32_t> origins; // --method tiled: each face's cell (or stitch)
  std::size_t cells = 0;
  std::size_t candidates = 0, samples = 0;
  if (o.method == Method::Bpa) {
    std::vector<double> radii = o.radii;
    BallPivotingSampler<pcl::PointNormal> sweep;
    if (radii.empty()) {
      run.begin("radii");
      sweep.setNumberOfRadii(o.samples ? *o.samples : 3);
      sweep.setInputCloud(cloud);
      if (!sweep.prepare())
        throw Failure{3, o.input + ": cannot derive ball radii"};
      radii = sweep.getSampleRadii();
      run.end();
    }
    run.begin("ball_pivoting", std::to_string(radii.size()) + " radii");
    BallPivoting<pcl::PointNormal> bpa;
    bpa.setInputCloud(cloud);
    bpa.setRadii(radii);
    if (!bpa.reconstructTriangles(triangles))
      triangles.clear();
    run.end();
    samples = 1;
    candidates = triangles.size();
  } else if (o.method == Method::Tiled) {
    TiledConsensusReconstruction<pcl::PointNormal> tiled;
    if (o.tile_points)
      tiled.setTargetPointsPerCell(*o.tile_points);
    tiled.setCellFactory([&o]() {
      auto cell = std::make_shared<ConsensusReconstruction<pcl::PointNormal>>();
      configureConsensus(o, *cell);
      return cell;
    });
    tiled.setNumberOfThreads(o.threads);
    if (o.progress)
      tiled.setProgressCallback([](std::size_t done, std::size_t total) {
        std::fprintf(stderr, "%s: tiled: %zu of %zu cells meshed\n", g_argv0, done,
                     total);
      });
    tiled.setInputCloud(cloud);
    run.begin("tiled", "sampler " + o.sampler);
    Cloud points;
    std::vector<pcl::Vertices> polygons;
    tiled.reconstruct(points, polygons);
    triangles = tiled.getTriangles();
    scores = tiled.getFaceScores();
    origins = tiled.getTriangleOrigins();
    cells = tiled.getCells().size();
    run.end();
    run.note("tiled: %zu cells, %zu faces stitched", tiled.getCells().size(),
             tiled.getFaces().size());
    for (const auto& s : tiled.getStageSeconds())
      run.add(s.first, s.second);
  } else {
    ConsensusReconstruction<pcl::PointNormal> cr;
    if (from_meshes)
      cr.addSampler(std::make_shared<GivenMeshesSampler>(std::move(matched.meshes)));
    configureConsensus(o, cr);
    cr.setNumberOfThreads(o.threads);
    cr.setInputCloud(cloud);
    run.begin("consensus", from_meshes ? std::to_string(o.from_meshes.size()) + " meshes"
                                       : "sampler " + o.sampler);
    Cloud points;
    std::vector<pcl::Vertices> polygons;
    cr.reconstruct(points, polygons);
    triangles = cr.getTriangles();
    scores = cr.getFaceScores();
    candidates = cr.getVotes().size();
    samples = cr.getVotes().getNumberOfSamples();
    run.end();
    // The library's own stage times ("sampling", "extraction") go into the report in
    // place of the app's "consensus" stage.
    for (const auto& s : cr.getStageSeconds())
      run.add(s.first, s.second);
  }
  if (triangles.empty())
    throw Failure{4, "no mesh produced from " + o.input + " ("
                       + std::to_string(cloud->size()) + " points, "
                       + std::to_string(candidates) + " candidate triangles)"};

  // ------------------------------------------------------------ write
  run.begin("write", o.output);
  MeshWriteOptions wo;
  wo.ascii = o.ascii;
  std::vector<float> values;
  if (o.color_by != ColorBy::None) {
    values = faceValues(o.color_by, *cloud, triangles, scores, origins, cells);
    wo.face_values = &values;
    wo.face_colors = true;
  }
  std::string error;
  if (!writeMesh(o.output, *cloud, triangles, wo, error))
    throw Failure{2, error};
  run.end();

  // ------------------------------------------------------------ report
  if (o.quiet && o.report.empty()) {
    run.finish();
    return 0;
  }
  run.begin("report", o.report.empty() ? "summary" : o.report);
  std::vector<Eigen::Vector3f> positions(cloud->size()), normals(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    positions[i] = (*cloud)[i].getVector3fMap();
    normals[i] = (*cloud)[i].getNormalVector3fMap();
  }
  MeshReport report;
  MeshReportOptions ro;
  ro.compute_intersections = !o.report.empty(); // the costly part; the summary needs none
  computeMeshReport(positions, &normals, triangles, report, ro);
  run.end();
  report.candidates = candidates;
  report.samples = samples;
  report.points_moved = o.denoise == Denoise::Mls;
  report.peak_memory_bytes = peakMemoryBytes();
  // Stage names are JSON keys: the library's own stages ("sampling"/"extraction", or
  // "cells"/"stitching") replace the app's "consensus" or "tiled".
  for (const auto& s : run.seconds())
    if (s.first != "consensus" && s.first != "tiled")
      report.stage_seconds.push_back(s);

  if (!o.report.empty()) {
    std::string json = toJson(report);
    const std::size_t close = json.find_last_of('}');
    std::ostringstream extra;
    extra << ",\n  \"run\": {\"input\": " << jsonString(o.input)
          << ", \"output\": " << jsonString(o.output) << ", \"method\": \""
          << (o.method == Method::Bpa     ? "bpa"
              : o.method == Method::Tiled ? "tiled"
              : from_meshes               ? "from-meshes"
                                          : "consensus")
          << "\", \"points_in_file\": " << info.points_in_file
          << ", \"dropped_non_finite\": " << info.dropped_non_finite
          << ", \"normals\": " << jsonString(normals_how)
          << ", \"denoise\": " << (o.denoise == Denoise::Mls ? "\"mls\"" : "\"none\"");
    if (o.denoise == Denoise::Mls)
      extra << ", \"mls_radius\": " << mls_radius << ", \"mls_points_moved\": " << moved;
    if (from_meshes)
      extra << ", \"meshes\": " << o.from_meshes.size()
            << ", \"mesh_triangles\": " << matched.triangles_in
            << ", \"dropped_unmatched\": " << matched.dropped_unmatched
            << ", \"dropped_degenerate\": " << matched.dropped_degenerate
            << ", \"flipped_meshes\": " << matched.flipped_meshes;
    extra << ", \"seed\": " << o.seed << "}\n";
    if (close != std::string::npos) {
      std::size_t body_end = close;
      while (body_end > 0 && std::isspace(static_cast<unsigned char>(json[body_end - 1])))
        --body_end;
      json = json.substr(0, body_end) + extra.str() + json.substr(close);
    }
    std::ofstream out(o.report);
    out << json;
    if (!out.good())
      throw Failure{2, "cannot write --report " + o.report};
  }
  run.finish();
  if (!o.quiet)
    std::printf("%s\n", summaryLine(report).c_str());
  return 0;
}

} // namespace

int
main(int argc, char** argv)
{
  // Library messages are silenced: every failure becomes one of our own one-line
  // messages (exit 2/3/4), and a library PCL_ERROR beside it would make it two (e.g. a
  // sampler that finds no usable point before "no mesh produced").
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  MeshAppOptions options;
  std::string error;
  if (!parseMeshAppOptions(argc, argv, options, error)) {
    std::fprintf(stderr, "%s: %s (see --help)\n", g_argv0, error.c_str());
    return 2;
  }
  if (options.help) {
    std::fputs(meshAppUsage(g_argv0).c_str(), stdout);
    return 0;
  }
  if (!validateMeshAppOptions(options, error)) {
    std::fprintf(stderr, "%s: %s\n", g_argv0, error.c_str());
    return 2;
  }
  try {
    return runApp(options);
  } catch (const Failure& f) {
    std::fprintf(stderr, "%s: %s\n", g_argv0, f.message.c_str());
    return f.code;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory meshing %s\n", g_argv0,
                 options.input.c_str());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s: %s\n", g_argv0, options.input.c_str(), e.what());
    return 3;
  }
}
