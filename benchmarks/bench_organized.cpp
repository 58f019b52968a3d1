/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * bench_organized: meshing an organized depth frame, consensus of grid triangulations
 * (OrganizedGridSampler) beside pcl::OrganizedFastMesh. Not a test: it asserts nothing.
 *
 *   bench_organized [--repeat N] [--threads T] [--steps 1,2,3] [--ratios 2,4,8,16]
 *                   [--alternate-diagonals] [--no-pairs] [--closing-pairs]
 *                   [--no-clash-row] [--write-meshes DIR]
 *                   (FRAME.pcd | --generate WxH [--seed S])
 *
 * --generate meshes a generated structured-light frame instead of a file: a floor, two
 * walls (35° and 60°) and a box in front at 1.6 m (depth jumps), 3% NaN pixels, depth
 * quantised like a Kinect's (disparity 1 / (3e-3 z) rounded: steps of 3e-3·z²), focal
 * length 580 · W / 640.
 *
 * The frame is read with pcl::io::loadPCDFile (NaN pixels kept); our methods mesh its
 * finite points (finitePointsOfOrganizedCloud), OrganizedFastMesh the organized cloud
 * (its faces are mapped to the finite points to be scored the same way). Each method's
 * meshing call is timed N times (default 5) and the fastest and median wall-clock times
 * are printed; every mesh is scored by computeMeshReport() over the finite points with
 * normals estimated (k = 16) and oriented toward the sensor, which only the
 * "agree with normals" column and the roughness's orientation use; the roughness
 * (faces more than 45° off the local PCA plane of the 30 nearest RAW points, as
 * shared/tools/roughness.py, 200k faces sampled) is always against the raw points, also
 * for the denoised rows. Rows:
 *   consensus_grid        ConsensusReconstruction + OrganizedGridSampler defaults,
 *                         clash rejection off (see the sampler: disjoint image
 *                         footprints cannot intersect)
 *   consensus_grid_clash  the same with the default clash rejection on
 *   lattice               the same consensus without the vote table (the pipeline's
 *                         path): OrganizedGridSampler::prepare + getCandidates +
 *                         ConsensusExtractor::extract, objects reused across runs;
 *                         checked to give the same triangles as consensus_grid
 *   lattice_exact_surface (generated frames) the lattice path over the exact,
 *                         unquantised points: the roughness floor (not timed)
 *   pipeline              MeshingPipeline on the organized cloud, no normals given,
 *                         --denoise none: finite filter, lattice normals, lattice
 *                         consensus (what the ROS node runs per frame, minus messages)
 *   pipeline_depth        the same with the default --denoise auto (depth denoise)
 *   ofm_adaptive          OrganizedFastMesh, TRIANGLE_ADAPTIVE_CUT, its defaults
 *                         (12.5° shadow angle, viewpoint at the origin)
 *   ofm_right             OrganizedFastMesh, TRIANGLE_RIGHT_CUT
 */
#include "pipeline/normal_orientation.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/organized_grid_sampler.h>
#include <pcl_consensus/pipeline.h>

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/surface/organized_fast_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace pcl_consensus;
using Organized = pcl::PointCloud<pcl::PointXYZRGB>;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

struct Timing
{
  double fastest = 0.0, median = 0.0; ///< wall clock
  double cpu = 0.0;                   ///< process CPU time (all threads) of the fastest
};

double
cpuSeconds()
{
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

template <typename T>
std::vector<T>
parseList(const std::string& text)
{
  std::vector<T> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    out.push_back(static_cast<T>(std::atof(text.substr(pos, end - pos).c_str())));
    pos = end + 1;
  }
  return out;
}

Timing
timeIt(int repeat, const std::function<void()>& f)
{
  std::vector<std::pair<double, double>> s; // wall, cpu
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuSeconds();
    f();
    s.emplace_back(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
      cpuSeconds() - c0);
  }
  std::sort(s.begin(), s.end());
  return {s.front().first, s[s.size() / 2].first, s.front().second};
}

double exact_over45 = -1.0; ///< the row's roughness against the exact surface, or -1

void
printRow(const std::string& name, const Timing& t, const MeshReport& r)
{
  std::printf(
    "| %s | %.3f | %.3f | %.3f | %zu | %.2f%% | %zu / %zu | %zu | %zu | %zu | %zu | "
    "%.4f | %.3f | %.2f | %.1f%% | %.1f | %s |\n",
    name.c_str(), t.fastest, t.median, t.cpu, r.faces, 100.0 * r.vertex_coverage,
    r.nonmanifold_edges, r.nonmanifold_vertices, r.same_direction_halfedge_pairs,
    r.faces_intersecting, r.components, r.boundary_loops, r.faces_agree_with_normals,
    r.radius_ratio.mean, r.area, 100.0 * r.roughness.frac_over_45, r.roughness.median_deg,
    exact_over45 < 0 ? "-"
                     : (std::to_string(100.0 * exact_over45).substr(0, 4) + "%").c_str());
}

/** The generated frame of --generate (see the header comment). */
void
generateFrame(std::uint32_t W, std::uint32_t H, std::uint32_t seed, Organized& frame,
              Organized& exact)
{
  frame.width = W;
  frame.height = H;
  frame.resize(static_cast<std::size_t>(W) * H);
  frame.is_dense = false;
  frame.sensor_origin_.setZero();
  exact = frame;
  const float f = 580.0f * static_cast<float>(W) / 640.0f;
  const float cx = 0.5f * (W - 1), cy = 0.5f * (H - 1);
  const float a35 = 35.0f * static_cast<float>(M_PI) / 180.0f,
              a60 = 60.0f * static_cast<float>(M_PI) / 180.0f;
  const Eigen::Vector3f n[3]
    = {Eigen::Vector3f(0, -1, 0), Eigen::Vector3f(std::sin(a35), 0, -std::cos(a35)),
       Eigen::Vector3f(-std::sin(a60), 0, -std::cos(a60))};
  const float d[3] = {-1.2f, -4.0f, -1.6f};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t r = 0; r < H; ++r)
    for (std::uint32_t c = 0; c < W; ++c) {
      pcl::PointXYZRGB& p = frame[static_cast<std::size_t>(r) * W + c];
      p.r = p.g = p.b = 128;
      const Eigen::Vector3f u((c - cx) / f, (r - cy) / f, 1.0f);
      float best = std::numeric_limits<float>::infinity();
      for (int k = 0; k < 3; ++k) {
        const float t = d[k] / n[k].dot(u);
        if (t > 0.0f && t < best && t < 6.0f)
          best = t;
      }
      if (c > W / 5 && c < 2 * W / 5 && r > H / 3 && r < 2 * H / 3)
        best = std::min(best, 1.6f);
      if (!std::isfinite(best) || uni(rng) < 0.03f) {
        p.x = p.y = p.z = nan;
        continue;
      }
      const double disparity = std::round(1.0 / (3e-3 * best) + 0.15 * (uni(rng) - 0.5));
      p.getVector3fMap() = static_cast<float>(1.0 / (3e-3 * disparity)) * u;
      exact[static_cast<std::size_t>(r) * W + c].getVector3fMap() = best * u;
    }
}

} // namespace

int
main(int argc, char** argv)
{
  int repeat = 5;
  unsigned threads = 2;
  std::string path, write_dir;
  std::uint32_t gen_w = 0, gen_h = 0, seed = 1;
  std::vector<unsigned> steps;
  std::vector<float> ratios;
  // closing pairs off as in the pipeline's grid runs (organized_grid_sampler.h says why)
  bool pairs = true, closing_pairs = false, clash_row = true, alternate = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && i + 1 < argc)
      threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (a == "--steps" && i + 1 < argc)
      steps = parseList<unsigned>(argv[++i]);
    else if (a == "--ratios" && i + 1 < argc)
      ratios = parseList<float>(argv[++i]);
    else if (a == "--alternate-diagonals")
      alternate = true;
    else if (a == "--no-clash-row")
      clash_row = false;
    else if (a == "--no-pairs")
      pairs = false;
    else if (a == "--closing-pairs")
      closing_pairs = true;
    else if (a == "--generate" && i + 1 < argc) {
      const std::string g = argv[++i];
      gen_w = static_cast<std::uint32_t>(std::atoi(g.c_str()));
      gen_h = static_cast<std::uint32_t>(std::atoi(g.c_str() + g.find('x') + 1));
    } else if (a == "--seed" && i + 1 < argc)
      seed = static_cast<std::uint32_t>(std::atoi(argv[++i]));
    else if (a == "--write-meshes" && i + 1 < argc)
      write_dir = argv[++i];
    else
      path = a;
  }
  if (path.empty() && gen_w == 0) {
    std::fprintf(stderr,
                 "usage: bench_organized [--repeat N] [--threads T] [--write-meshes DIR] "
                 "(FRAME.pcd | --generate WxH [--seed S])\n");
    return 2;
  }
  Organized::Ptr organized(new Organized);
  Organized exact_frame;
  if (gen_w > 0) {
    generateFrame(gen_w, gen_h, seed, *organized, exact_frame);
    path = "generated " + std::to_string(gen_w) + "x" + std::to_string(gen_h) + " (seed "
           + std::to_string(seed) + ")";
  } else if (pcl::io::loadPCDFile(path, *organized) != 0 || organized->height <= 1) {
    std::fprintf(stderr, "cannot read an organized cloud from %s\n", path.c_str());
    return 1;
  }
  Organized finite_rgb;
  std::vector<std::uint32_t> pixel_of_point;
  if (!finitePointsOfOrganizedCloud(*organized, finite_rgb, pixel_of_point))
    return 1;
  Cloud::Ptr cloud(new Cloud);
  pcl::copyPointCloud(finite_rgb, *cloud);
  cloud->sensor_origin_ = organized->sensor_origin_;
  estimateNormals(*cloud, 16, 0);
  orientNormalsTowardViewpoint(*cloud, organized->sensor_origin_.head<3>());
  std::vector<Eigen::Vector3f> positions(cloud->size()), normals(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    positions[i] = (*cloud)[i].getVector3fMap();
    normals[i] = (*cloud)[i].getNormalVector3fMap();
  }
  // Generated frames: the exact surface's points, a second roughness reference.
  std::vector<Eigen::Vector3f> exact;
  if (gen_w > 0)
    for (const std::uint32_t p : pixel_of_point)
      exact.push_back(exact_frame[p].getVector3fMap());
  {
    OrganizedGridSampler<pcl::PointNormal> probe;
    probe.setInputCloud(cloud);
    probe.setLattice(organized->width, organized->height, pixel_of_point);
    if (probe.prepare())
      std::printf("pixel angle %.6f rad (1/%.1f), %zu samples by default\n",
                  probe.getPixelAngle(), 1.0 / probe.getPixelAngle(),
                  probe.getNumberOfSamples());
  }
  std::printf("%s: %u x %u, %zu finite points, %d runs, %u threads\n\n", path.c_str(),
              organized->width, organized->height, cloud->size(), repeat, threads);
  std::printf(
    "| method | fastest s | median s | CPU s | faces | coverage | non-manifold e / v | "
    "conflicts | intersecting | components | boundary loops | agree normals | "
    "radius ratio | area | > 45° off | median ° | > 45° off exact |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");

  const auto score = [&](const std::string& name, const Timing& t, const Triangles& f,
                         const Cloud* moved = nullptr) {
    MeshReport r;
    MeshReportOptions ro;
    ro.roughness_positions = &positions; // the raw points, also for denoised meshes
    ro.roughness_normals = &normals;
    std::vector<Eigen::Vector3f> at = positions;
    if (moved)
      for (std::size_t i = 0; i < at.size(); ++i)
        at[i] = (*moved)[i].getVector3fMap();
    computeMeshReport(at, &normals, f, r, ro);
    if (!exact.empty()) { // against the exact surface: one more column
      RoughnessStats rs;
      RoughnessOptions rso;
      rso.max_faces = 200000;
      computeRoughness(at, f, exact, &normals, rs, rso);
      exact_over45 = rs.frac_over_45;
    }
    printRow(name, t, r);
    if (!write_dir.empty()) {
      std::string error;
      if (!writeMesh(write_dir + "/" + name + ".ply", *cloud, f, MeshWriteOptions{},
                     error))
        std::fprintf(stderr, "%s\n", error.c_str());
    }
  };

  Triangles generic;
  for (const bool clash : {false, true}) {
    if (clash && !clash_row)
      continue;
    Triangles tris;
    std::vector<pcl::Vertices> polygons;
    Cloud points;
    const Timing t = timeIt(repeat, [&] {
      auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
      grid->setLattice(organized->width, organized->height, pixel_of_point);
      if (!steps.empty())
        grid->setSteps(steps);
      if (!ratios.empty())
        grid->setDepthJumpRatios(ratios);
      grid->setAlternateDiagonals(alternate);
      ConsensusReconstruction<pcl::PointNormal> cr;
      cr.addSampler(grid);
      cr.setClashRejection(clash);
      cr.getExtractor().setPairExtraction(pairs);
      cr.getExtractor().setClosingPairs(closing_pairs);
      cr.setNumberOfThreads(threads);
      cr.setInputCloud(cloud);
      cr.reconstruct(points, polygons);
      tris = cr.getTriangles();
      if (clash) {
        const auto& st = cr.getStageSeconds();
        for (const auto& s : st)
          std::fprintf(stderr, "  clash on: %s %.3f s\n", s.first.c_str(), s.second);
      } else
        for (const auto& s : cr.getStageSeconds())
          std::fprintf(stderr, "  clash off: %s %.3f s (%zu candidates)\n",
                       s.first.c_str(), s.second, cr.getVotes().size());
    });
    score(clash ? "consensus_grid_clash" : "consensus_grid", t, tris);
    if (!clash)
      generic = tris;
  }

  {
    // The lattice path, objects reused across frames as the pipeline's would be.
    auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
    grid->setLattice(organized->width, organized->height, pixel_of_point);
    if (!steps.empty())
      grid->setSteps(steps);
    if (!ratios.empty())
      grid->setDepthJumpRatios(ratios);
    grid->setAlternateDiagonals(alternate);
    ConsensusExtractor ex;
    ex.setPairExtraction(pairs);
    ex.setClosingPairs(closing_pairs);
    ex.setHoleFilling(0);
    ex.setNumberOfThreads(threads);
    std::vector<VotedTriangle> candidates;
    Triangles tris;
    std::vector<float> scores;
    double t_prepare = 0, t_candidates = 0, t_extract = 0;
    const auto now = [] { return std::chrono::steady_clock::now(); };
    const auto secs
      = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    const Timing t = timeIt(repeat, [&] {
      const auto t0 = now();
      grid->setInputCloud(cloud);
      grid->prepare();
      const auto t1 = now();
      grid->getCandidates(candidates);
      const auto t2 = now();
      ex.extract(candidates, tris, scores);
      const auto t3 = now();
      t_prepare = secs(t0, t1);
      t_candidates = secs(t1, t2);
      t_extract = secs(t2, t3);
      std::fprintf(stderr,
                   "  lattice: prepare %.3f s, candidates %.3f s, extract %.3f s\n",
                   t_prepare, t_candidates, t_extract);
    });
    score("lattice", t, tris);
    if (!exact.empty()) {
      // The exact surface's points meshed the same way: what the roughness measures
      // when nothing is left of the quantisation (its floor against the raw points).
      Cloud::Ptr at_exact(new Cloud(*cloud));
      for (std::size_t i = 0; i < exact.size(); ++i)
        (*at_exact)[i].getVector3fMap() = exact[i];
      grid->setInputCloud(at_exact);
      Triangles exact_tris;
      if (grid->prepare() && grid->getCandidates(candidates))
        ex.extract(candidates, exact_tris, scores);
      score("lattice_exact_surface", Timing{}, exact_tris, at_exact.get());
    }
    std::printf(
      "\nlattice == consensus_grid (vote table): %s (%zu and %zu triangles)\n\n",
      tris == generic ? "identical, same order" : "DIFFERENT", tris.size(),
      generic.size());
  }
  for (const DenoiseMode denoise : {DenoiseMode::None, DenoiseMode::Auto}) {
    pcl::PointCloud<pcl::PointNormal>::Ptr as_normal(
      new pcl::PointCloud<pcl::PointNormal>);
    pcl::copyPointCloud(*organized, *as_normal);
    PipelineInput in;
    in.cloud = as_normal;
    in.has_sensor_origin = true;
    in.sensor_origin = organized->sensor_origin_.head<3>();
    PipelineOptions o;
    o.threads = threads;
    o.denoise = denoise;
    MeshingPipeline pipeline(o);
    pipeline.setReportLevel(ReportLevel::None);
    PipelineResult result;
    const Timing t = timeIt(repeat, [&] { pipeline.run(in, result); });
    for (const auto& st : result.report.mesh.stage_seconds)
      std::fprintf(stderr, "  pipeline (%s): %s %.3f s\n", toString(denoise),
                   st.first.c_str(), st.second);
    score(denoise == DenoiseMode::None ? "pipeline" : "pipeline_depth", t,
          result.triangles, result.cloud.get());
  }

  // OrganizedFastMesh indexes the organized cloud: map its vertices to the finite points.
  std::vector<std::uint32_t> point_of_pixel(organized->size(), 0xFFFFFFFFu);
  for (std::size_t i = 0; i < pixel_of_point.size(); ++i)
    point_of_pixel[pixel_of_point[i]] = static_cast<std::uint32_t>(i);
  using Ofm = pcl::OrganizedFastMesh<pcl::PointXYZRGB>;
  for (const auto type : {Ofm::TRIANGLE_ADAPTIVE_CUT, Ofm::TRIANGLE_RIGHT_CUT}) {
    std::vector<pcl::Vertices> polygons;
    const Timing t = timeIt(repeat, [&] {
      Ofm ofm;
      ofm.setTriangulationType(type);
      ofm.setInputCloud(organized);
      ofm.reconstruct(polygons);
    });
    Triangles tris;
    for (const pcl::Vertices& v : polygons) {
      if (v.vertices.size() != 3)
        continue;
      const std::uint32_t a = point_of_pixel[v.vertices[0]],
                          b = point_of_pixel[v.vertices[1]],
                          c = point_of_pixel[v.vertices[2]];
      if (a != 0xFFFFFFFFu && b != 0xFFFFFFFFu && c != 0xFFFFFFFFu)
        tris.emplace_back(a, b, c);
    }
    score(type == Ofm::TRIANGLE_ADAPTIVE_CUT ? "ofm_adaptive" : "ofm_right", t, tris);
  }
  return 0;
}
