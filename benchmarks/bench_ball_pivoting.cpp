/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * BM_BallPivotingPass (items = points): one ball-pivoting pass, timed on the clean bunny
 * (34,834 points), on the merged real scans (362,272 points), on the shared Kinect frame
 * (254,456 valid pixels, normals estimated with k = 16 and turned toward the sensor,
 * cached as a PLY) and on generated clouds of 200k points sampled evenly, as two regions
 * 100:1 in density and as scan lines (examples/variable_density_cloud.h), against
 * Open3D's CreateFromPointCloudBallPivoting at the same radius when built with
 * -DPCL_CONSENSUS_BENCH_PEERS=ON. BM_ConsensusBpaSweep times the whole consensus meshing
 * call with the default BPA sweep on 2 threads (issue 19: Kinect <= 5 s; a
 * variable-density cloud <= 3x the even one); its process_cpu_s counter is the CPU of all
 * threads, the figure to compare on a loaded machine. BM_SweepSample/<cloud>/<i> times
 * sample i of that sweep alone (one thread, index prepared once) with its pivots, seed
 * attempts and points read: where a sweep's time goes. Not a test: it asserts nothing.
 *
 *   xz -dc ../shared/data/bunny_scans_362272_normals.ply.xz > /tmp/scans.ply
 *   bench_ball_pivoting [--scans /tmp/scans.ply] [--bunny-radius R] [--scans-radius R]
 *                       [--kinect PCD] [--kinect-cache /tmp/kinect_normals.ply]
 *                       [--generated-points N] [--write DIR] [google-benchmark flags]
 *
 * --write DIR saves every mesh as DIR/<library>_<cloud>.ply (binary, input points as
 * vertices) for /work/shared/tools/meshcheck.py MESH --input CLOUD. Counters report
 * faces, vertices used, non-manifold edges and vertices, same-direction half-edge pairs
 * and boundary edges of the mesh from the last iteration (computed outside the timing).
 */
#include "pipeline/normal_orientation.h"
#include "samplers/ball_pivoting_index.h"
#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/consensus_reconstruction.h>

#include "../examples/variable_density_cloud.h"
#include "mesh_checks.h"

#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#ifdef PCL_CONSENSUS_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#endif

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using pcl_consensus::Triangles;

std::string g_write_dir;

void
setCounters(benchmark::State& state, const Triangles& tris)
{
  const auto topo = pcl_consensus::test::countTopology(tris);
  state.counters["faces"] = static_cast<double>(topo.faces);
  state.counters["vertices_used"] = static_cast<double>(topo.vertices_used);
  state.counters["nonmanifold_edges"] = static_cast<double>(topo.nonmanifold_edges);
  state.counters["nonmanifold_vertices"] = static_cast<double>(topo.nonmanifold_vertices);
  state.counters["same_dir_pairs"] = static_cast<double>(topo.same_direction_pairs);
  state.counters["boundary_edges"] = static_cast<double>(topo.boundary_edges);
}

void
writeMesh(const Cloud& cloud, const Triangles& tris, const std::string& name)
{
  if (g_write_dir.empty())
    return;
  std::filesystem::create_directories(g_write_dir);
  std::ofstream out(g_write_dir + "/" + name + ".ply", std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << cloud.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << tris.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : cloud) {
    const float xyz[3] = {p.x, p.y, p.z};
    out.write(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  }
  for (const auto& t : tris) {
    const unsigned char n = 3;
    const int v[3]
      = {static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])};
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(v), sizeof(v));
  }
}

/** User + system CPU seconds of every thread of this process so far. */
double
processCpuSeconds()
{
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec)
         + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/** A full pass as a user calls it: index build + pivoting (what Open3D's call does too).
 */
void
benchOurs(benchmark::State& state, Cloud::ConstPtr cloud, std::vector<double> radii,
          std::string name)
{
  Triangles tris;
  for (auto _ : state) {
    pcl_consensus::BallPivoting<pcl::PointNormal> bpa;
    bpa.setInputCloud(cloud);
    bpa.setRadii(radii);
    bpa.reconstructTriangles(tris);
    benchmark::DoNotOptimize(tris.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations())
                          * static_cast<std::int64_t>(cloud->size()));
  setCounters(state, tris);
  writeMesh(*cloud, tris, "ours_" + name);
}

/** Pivoting alone on a prebuilt index: the cost of one sampler sample. */
void
benchOursPrebuilt(benchmark::State& state, Cloud::ConstPtr cloud, double radius)
{
  pcl_consensus::BallPivotingIndex index;
  pcl_consensus::buildBallPivotingIndex(*cloud, nullptr, index);
  Triangles tris;
  pcl_consensus::BallPivotingStats stats;
  for (auto _ : state) {
    pcl_consensus::ballPivot(index, {radius}, pcl_consensus::BallPivotingOptions(), tris,
                             &stats);
    benchmark::DoNotOptimize(tris.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations())
                          * static_cast<std::int64_t>(cloud->size()));
  state.counters["faces"] = static_cast<double>(tris.size());
  state.counters["overfull"] = static_cast<double>(sampler->getOverfullPivots());
}

/** The default sweep (10 derived radii): prepare() once + every sample, on one thread. */
void
benchSweep(benchmark::State& state, Cloud::ConstPtr cloud)
{
  pcl_consensus::BallPivotingSampler<pcl::PointNormal> sampler;
  sampler.setInputCloud(cloud);
  pcl_consensus::TriangleVotes votes;
  for (auto _ : state) {
    votes.clear();
    sampler.vote(votes, static_cast<unsigned>(state.range(0)));
  }
  const auto& radii = sampler.getSampleRadii();
  // Derived radii are stored largest first.
  state.counters["r_min"]
    = radii.empty() ? 0.0 : *std::min_element(radii.begin(), radii.end());
  state.counters["r_max"]
    = radii.empty() ? 0.0 : *std::max_element(radii.begin(), radii.end());
  state.counters["distinct_triangles"] = static_cast<double>(votes.size());
  state.counters["overfull_pivots"] = static_cast<double>(sampler.getOverfullPivots());
}

/** Sample \a i of the default sweep alone (index, spacings and radii prepared once), one
 * thread: where a sweep's time goes, radius by radius. */
void
benchSweepSample(
  benchmark::State& state,
  std::shared_ptr<pcl_consensus::BallPivotingSampler<pcl::PointNormal>> sampler,
  std::size_t i)
{
  Triangles tris;
  const double radius = sampler->getSampleRadii()[i];
  for (auto _ : state) {
    sampler->generateSample(i, tris); // one ballPivot() over the sampler's shared index
    benchmark::DoNotOptimize(tris.data());
  }
  state.counters["r"] = radius;
  state.counters["scaled"] = sampler->getScalesWithSpacing() ? 1.0 : 0.0;
  state.counters["spread"] = sampler->getScaleSpread();
  state.counters["faces"] = static_cast<double>(tris.size());
  state.counters["overfull"] = static_cast<double>(sampler->getOverfullPivots());
}

/** The whole consensus meshing call with the default BPA sweep, on range(0) threads
 * (what `pcl_consensus_mesh IN OUT --sampler bpa` times as sampling + extraction). */
void
benchConsensusSweep(benchmark::State& state, Cloud::ConstPtr cloud)
{
  pcl::PolygonMesh mesh;
  std::size_t overfull = 0;
  double sampling = 0.0;
  // CPU seconds of all threads of the process over the iterations: on a loaded machine
  // the wall time says more about the other processes than about this one.
  const double cpu_start = processCpuSeconds();
  for (auto _ : state) {
    pcl_consensus::ConsensusReconstruction<pcl::PointNormal> cr;
    auto sweep = std::make_shared<pcl_consensus::BallPivotingSampler<pcl::PointNormal>>();
    cr.addSampler(sweep);
    cr.setNumberOfThreads(static_cast<unsigned>(state.range(0)));
    cr.setInputCloud(cloud);
    cr.reconstruct(mesh);
    overfull = sweep->getOverfullPivots();
    for (const auto& stage : cr.getStageSeconds())
      if (stage.first == "sampling")
        sampling = stage.second;
  }
  state.counters["faces"] = static_cast<double>(mesh.polygons.size());
  state.counters["process_cpu_s"]
    = (processCpuSeconds() - cpu_start) / static_cast<double>(state.iterations());
  state.counters["sampling_s"] = sampling;
  state.counters["overfull_pivots"] = static_cast<double>(overfull);
}

#ifdef PCL_CONSENSUS_HAVE_OPEN3D
void
benchOpen3d(benchmark::State& state, Cloud::ConstPtr cloud, std::vector<double> radii,
            std::string name)
{
  open3d::geometry::PointCloud pcd;
  for (const auto& p : *cloud) {
    pcd.points_.emplace_back(p.x, p.y, p.z);
    pcd.normals_.emplace_back(p.normal_x, p.normal_y, p.normal_z);
  }
  std::shared_ptr<open3d::geometry::TriangleMesh> mesh;
  for (auto _ : state) {
    mesh = open3d::geometry::TriangleMesh::CreateFromPointCloudBallPivoting(pcd, radii);
    benchmark::DoNotOptimize(mesh.get());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations())
                          * static_cast<std::int64_t>(cloud->size()));
  // Open3D keeps the input points as its vertices, in order, so indices compare directly.
  Triangles tris;
  for (const auto& t : mesh->triangles_)
    tris.emplace_back(static_cast<pcl_consensus::VertexIndex>(t[0]),
                      static_cast<pcl_consensus::VertexIndex>(t[1]),
                      static_cast<pcl_consensus::VertexIndex>(t[2]));
  setCounters(state, tris);
  writeMesh(*cloud, tris, "open3d_" + name);
}
#endif

Cloud::Ptr
load(const std::string& path)
{
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPLYFile(path, *cloud) != 0 || cloud->empty()) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    return nullptr;
  }
  return cloud;
}

/** The Kinect frame with normals estimated (k = 16, as the app does) and turned toward
 * the sensor; cached at \a cache so the estimation runs once. */
Cloud::Ptr
loadKinect(const std::string& pcd, const std::string& cache)
{
  if (std::filesystem::exists(cache))
    return load(cache);
  Cloud::Ptr cloud(new Cloud);
  pcl_consensus::CloudReadInfo info;
  if (!pcl_consensus::readCloud(pcd, *cloud, info)) {
    std::fprintf(stderr, "%s\n", info.error.c_str());
    return nullptr;
  }
  if (!pcl_consensus::estimateNormals(*cloud, 16))
    return nullptr;
  pcl_consensus::orientNormalsTowardViewpoint(*cloud, info.sensor_origin);
  std::string error;
  if (!pcl_consensus::writeMesh(cache, *cloud, {}, pcl_consensus::MeshWriteOptions(),
                                error))
    std::fprintf(stderr, "cannot cache the Kinect normals: %s\n", error.c_str());
  return cloud;
}

std::string
radiiLabel(const std::vector<double>& radii)
{
  std::string label = "r=";
  for (std::size_t i = 0; i < radii.size(); ++i)
    label += (i ? "," : "") + std::to_string(radii[i]);
  return label;
}

/** The default sweep's radii on \a cloud (what the sampler derives). */
std::vector<double>
sweepRadii(Cloud::ConstPtr cloud)
{
  pcl_consensus::BallPivotingSampler<pcl::PointNormal> sampler;
  sampler.setInputCloud(cloud);
  // Cloud units: the pass benchmarks (ours and Open3D's) take one absolute radius.
  sampler.setRadiusScaling(
    pcl_consensus::BallPivotingSampler<pcl::PointNormal>::RadiusScaling::absolute);
  sampler.prepare();
  // Ascending (the sampler stores derived radii largest first), so the "middle radius"
  // of the pass benchmarks stays the one of earlier runs.
  std::vector<double> radii = sampler.getSampleRadii();
  std::sort(radii.begin(), radii.end());
  return radii;
}

void
registerCloud(const std::string& name, Cloud::ConstPtr cloud, double radius,
              const std::vector<double>& multi, int iters)
{
  if (radius <= 0.0) { // the sweep's middle radius
    const auto radii = sweepRadii(cloud);
    radius = radii.empty() ? 1.0 : radii[radii.size() / 2];
  }
  const std::string suffix = "/" + name + "/" + radiiLabel({radius});
  benchmark::RegisterBenchmark(("BM_BallPivotingPass" + suffix).c_str(), benchOurs, cloud,
                               std::vector<double>{radius}, name)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(iters)
    ->UseRealTime(); // OpenMP inside: items/s from wall time, not the main thread's CPU
#ifdef PCL_CONSENSUS_HAVE_OPEN3D
  benchmark::RegisterBenchmark(("Open3D" + suffix).c_str(), benchOpen3d, cloud,
                               std::vector<double>{radius}, name)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(iters)
    ->UseRealTime(); // OpenMP inside: items/s from wall time, not the main thread's CPU
#endif
  benchmark::RegisterBenchmark(("BM_BallPivotingPassPrebuiltIndex" + suffix).c_str(),
                               benchOursPrebuilt, cloud, radius)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(iters)
    ->UseRealTime(); // OpenMP inside: items/s from wall time, not the main thread's CPU
  if (!multi.empty()) {
    // Multi-radius passes: Open3D re-pivots the border but seeds no new patches at the
    // larger radii, so regions the first ball misses stay empty there.
    const std::string msuffix = "/" + name + "/" + radiiLabel(multi);
    benchmark::RegisterBenchmark(("BallPivotingMulti" + msuffix).c_str(), benchOurs,
                                 cloud, multi, name + "_multi")
      ->Unit(benchmark::kMillisecond)
      ->Iterations(iters)
      ->UseRealTime();
#ifdef PCL_CONSENSUS_HAVE_OPEN3D
    benchmark::RegisterBenchmark(("Open3DMulti" + msuffix).c_str(), benchOpen3d, cloud,
                                 multi, name + "_multi")
      ->Unit(benchmark::kMillisecond)
      ->Iterations(iters)
      ->UseRealTime();
#endif
  }
  benchmark::RegisterBenchmark(("BallPivotingSampler10/" + name).c_str(), benchSweep,
                               cloud)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime();
  // Registered lazily would hide them from --benchmark_list_tests; the sampler is
  // prepared here once (O(n k log n)) and shared read-only by the ten benchmarks.
  auto sampler = std::make_shared<pcl_consensus::BallPivotingSampler<pcl::PointNormal>>();
  sampler->setInputCloud(cloud);
  if (sampler->prepare())
    for (std::size_t i = 0; i < sampler->getNumberOfSamples(); ++i)
      benchmark::RegisterBenchmark(
        ("BM_SweepSample/" + name + "/" + std::to_string(i)).c_str(), benchSweepSample,
        sampler, i)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1)
        ->UseRealTime();
  benchmark::RegisterBenchmark(("BM_ConsensusBpaSweep/" + name).c_str(),
                               benchConsensusSweep, cloud)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Arg(2)
    ->UseRealTime();
}

} // namespace

int
main(int argc, char** argv)
{
  std::string scans = "/tmp/scans.ply";
  std::string kinect
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/office1_kinect_organized.pcd";
  std::string kinect_cache = "/tmp/kinect_normals.ply";
  double bunny_radius = 0.0015, scans_radius = 0.001;
  std::size_t generated_points = 200000;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scans" && i + 1 < argc)
      scans = argv[++i];
    else if (a == "--bunny-radius" && i + 1 < argc)
      bunny_radius = std::atof(argv[++i]);
    else if (a == "--scans-radius" && i + 1 < argc)
      scans_radius = std::atof(argv[++i]);
    else if (a == "--kinect" && i + 1 < argc)
      kinect = argv[++i];
    else if (a == "--kinect-cache" && i + 1 < argc)
      kinect_cache = argv[++i];
    else if (a == "--generated-points" && i + 1 < argc)
      generated_points = static_cast<std::size_t>(std::atol(argv[++i]));
    else if (a == "--write" && i + 1 < argc)
      g_write_dir = argv[++i];
    else
      rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());

  const std::string bunny
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/bunny_34834_normals.ply";
  if (auto cloud = load(bunny))
    registerCloud("bunny34834", cloud, bunny_radius, {0.001, 0.002, 0.004}, 5);
  if (std::filesystem::exists(scans)) {
    if (auto cloud = load(scans))
      registerCloud("scans362272", cloud, scans_radius, {}, 2);
  } else
    std::fprintf(stderr, "%s missing: xz -dc bunny_scans_362272_normals.ply.xz > %s\n",
                 scans.c_str(), scans.c_str());
  if (std::filesystem::exists(kinect) || std::filesystem::exists(kinect_cache)) {
    if (auto cloud = loadKinect(kinect, kinect_cache))
      registerCloud("kinect254456", cloud, 0.0, {}, 1);
  }
  using pcl_consensus::examples::DensityLayout;
  const std::pair<const char*, DensityLayout> layouts[]
    = {{"even", DensityLayout::even},
       {"regions100to1", DensityLayout::regions},
       {"scanlines", DensityLayout::scan_lines}};
  for (const auto& layout : layouts) {
    Cloud::Ptr cloud(new Cloud(
      pcl_consensus::examples::variableDensityCloud(generated_points, layout.second)));
    registerCloud(std::string("generated_") + layout.first, cloud, 0.0, {}, 1);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
