/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Tangent-space Delaunay sampler (docs/design.md §5.2): its parts per seed (exponential
 * map, Delaunay of k points, one whole sample) and the whole consensus of the sampler
 * alone on the clean bunny (34,834 points, k = 200 as in the paper), on the retiled
 * bun_zipper vertices (paper Fig. 6; normals: area-weighted from its faces), and on the
 * merged real scans (362,272 points) when given. Not a test: it asserts nothing.
 *
 *   xz -dc ../shared/data/bunny_scans_362272_normals.ply.xz > /tmp/scans.ply
 *   bench_tangent_delaunay [--scans /tmp/scans.ply] [--k K] [--alpha A] [--cover M]
 *                          [--beta B] [--cover-angle DEG]
 *                          [--write MESH.ply]
 *                          [google-benchmark flags]
 *
 * --cover 0 seeds every point (the paper's setting); the default is the sampler's seed
 * cover (m = 2, β = 0.25). The per-seed benchmarks cycle through the cover's seeds.
 *
 * Counters of the consensus runs are the docs/design.md §9 figures of computeMeshReport()
 * for the mesh of the last iteration (computed outside the timing): coverage, faces,
 * non-manifold edges/vertices, orientation conflicts (same-direction half-edge pairs),
 * boundary loops, components, clashing faces, radius ratio mean/median, and the
 * sampling/extraction seconds of the reconstruction. BM_GreedyProjectionSweepBunny runs
 * the black-box GP3 sweep (ReconstructionSampler) on the bunny for comparison.
 */
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/reconstruction_sampler.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using namespace pcl_consensus;

std::string g_scans;
std::size_t g_k = 200;
double g_alpha = 0.8;
std::size_t g_cover = TangentDelaunayOptions().seed_cover;
double g_beta = TangentDelaunayOptions().cover_fraction;
double g_cover_angle = TangentDelaunayOptions().cover_normal_angle;
std::string g_write; ///< --write FILE: the last consensus mesh, PLY

const std::string kData = PCL_CONSENSUS_TEST_DATA_DIR;

Cloud::Ptr
loadCloud(const std::string& path)
{
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPLYFile(path, *cloud) < 0)
    return nullptr;
  return cloud;
}

/** bun_zipper's vertices with area-weighted vertex normals from its faces (the file has
 * none). Unreferenced vertices keep a zero normal: the sampler skips them. */
Cloud::Ptr
loadZipper()
{
  pcl::PolygonMesh mesh;
  if (pcl::io::loadPLYFile(kData + "/bun_zipper.ply", mesh) < 0)
    return nullptr;
  Cloud::Ptr cloud(new Cloud);
  pcl::fromPCLPointCloud2(mesh.cloud, *cloud);
  std::vector<Eigen::Vector3d> n(cloud->size(), Eigen::Vector3d::Zero());
  for (const auto& poly : mesh.polygons) {
    if (poly.vertices.size() != 3)
      continue;
    const auto a = poly.vertices[0], b = poly.vertices[1], c = poly.vertices[2];
    const Eigen::Vector3d pa = (*cloud)[a].getVector3fMap().cast<double>();
    const Eigen::Vector3d w = ((*cloud)[b].getVector3fMap().cast<double>() - pa)
                                .cross((*cloud)[c].getVector3fMap().cast<double>() - pa);
    n[a] += w;
    n[b] += w;
    n[c] += w;
  }
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const Eigen::Vector3d u = n[i].norm() > 0 ? n[i].normalized() : n[i];
    (*cloud)[i].getNormalVector3fMap() = u.cast<float>();
  }
  return cloud;
}

void
reportCounters(benchmark::State& state, const Cloud& cloud,
               const ConsensusReconstruction<pcl::PointNormal>& cr,
               const pcl::PolygonMesh& mesh)
{
  MeshReport r;
  computeMeshReport(cloud, mesh.polygons, r);
  state.counters["coverage_pct"] = 100.0 * r.vertex_coverage;
  state.counters["faces"] = static_cast<double>(r.faces);
  state.counters["nm_edges"] = static_cast<double>(r.nonmanifold_edges);
  state.counters["nm_vertices"] = static_cast<double>(r.nonmanifold_vertices);
  state.counters["orient_conflicts"]
    = static_cast<double>(r.same_direction_halfedge_pairs);
  state.counters["boundary_loops"] = static_cast<double>(r.boundary_loops);
  state.counters["components"] = static_cast<double>(r.components);
  state.counters["clashing_faces"] = static_cast<double>(r.faces_intersecting);
  state.counters["rr_mean"] = r.radius_ratio.mean;
  state.counters["rr_median"] = r.radius_ratio.median;
  state.counters["agree_normals"] = r.faces_agree_with_normals;
  state.counters["candidates"] = static_cast<double>(cr.getVotes().size());
  for (const auto& s : cr.getStageSeconds())
    state.counters[s.first + "_s"] = s.second;
  std::fprintf(stderr, "%s\n", summaryLine(r).c_str());
}

void
runConsensus(benchmark::State& state, const Cloud::Ptr& cloud)
{
  if (!cloud) {
    state.SkipWithError("cloud not found");
    return;
  }
  pcl::PolygonMesh mesh;
  ConsensusReconstruction<pcl::PointNormal> cr;
  std::size_t samples = 0;
  for (auto _ : state) {
    auto tsd = std::make_shared<TangentDelaunaySampler<pcl::PointNormal>>();
    tsd->setK(g_k);
    tsd->setDiskFraction(g_alpha);
    tsd->setSeedCover(g_cover);
    tsd->setCoverFraction(g_beta);
    tsd->setCoverNormalAngle(g_cover_angle);
    cr.setSamplers({tsd});
    cr.setInputCloud(cloud);
    cr.reconstruct(mesh);
    samples = tsd->getNumberOfSamples();
  }
  reportCounters(state, *cloud, cr, mesh);
  if (!g_write.empty())
    pcl::io::savePLYFileBinary(g_write, mesh);
  state.counters["samples"] = static_cast<double>(samples);
}

void
BM_ConsensusBunny(benchmark::State& state)
{
  static const Cloud::Ptr cloud = loadCloud(kData + "/bunny_34834_normals.ply");
  runConsensus(state, cloud);
}

void
BM_ConsensusRetileZipper(benchmark::State& state)
{
  static const Cloud::Ptr cloud = loadZipper();
  runConsensus(state, cloud);
}

void
BM_ConsensusScans(benchmark::State& state)
{
  if (g_scans.empty()) {
    state.SkipWithError("no --scans FILE given");
    return;
  }
  static const Cloud::Ptr cloud = loadCloud(g_scans);
  runConsensus(state, cloud);
}

/** The black box for comparison: consensus of the ready GP3 sweep (8 samples). */
void
BM_GreedyProjectionSweepBunny(benchmark::State& state)
{
  static const Cloud::Ptr cloud = loadCloud(kData + "/bunny_34834_normals.ply");
  if (!cloud) {
    state.SkipWithError("cloud not found");
    return;
  }
  pcl::PolygonMesh mesh;
  ConsensusReconstruction<pcl::PointNormal> cr;
  for (auto _ : state) {
    cr.setSamplers({makeGreedyProjectionSweep<pcl::PointNormal>()});
    cr.setInputCloud(cloud);
    cr.reconstruct(mesh);
  }
  reportCounters(state, *cloud, cr, mesh);
}

/** One sample (map + Delaunay + filters) per iteration, cycling through the seeds. */
void
BM_Sample(benchmark::State& state)
{
  static const Cloud::Ptr cloud = loadCloud(kData + "/bunny_34834_normals.ply");
  if (!cloud) {
    state.SkipWithError("cloud not found");
    return;
  }
  TangentDelaunaySampler<pcl::PointNormal> tsd;
  tsd.setK(static_cast<std::size_t>(state.range(0)));
  tsd.setInputCloud(cloud);
  tsd.prepare();
  Triangles out;
  std::size_t i = 0, faces = 0;
  for (auto _ : state) {
    tsd.generateSample(i, out);
    faces += out.size();
    i = (i + 997) % tsd.getNumberOfSamples();
  }
  state.counters["faces_per_sample"]
    = static_cast<double>(faces) / static_cast<double>(state.iterations());
}

/** BM_TangentDelaunaySeeds (items = seeds): one DEM + local Delaunay (+ filters) per
 * seed, over 1,000 seeds spread evenly through the bunny per iteration; one thread. */
void
BM_TangentDelaunaySeeds(benchmark::State& state)
{
  static const Cloud::Ptr cloud = loadCloud(kData + "/bunny_34834_normals.ply");
  if (!cloud) {
    state.SkipWithError(
      "bunny_34834_normals.ply not found in " PCL_CONSENSUS_TEST_DATA_DIR);
    return;
  }
  TangentDelaunaySampler<pcl::PointNormal> tsd;
  tsd.setK(static_cast<std::size_t>(state.range(0)));
  tsd.setInputCloud(cloud);
  tsd.prepare();
  const std::size_t seeds = 1000, n = tsd.getNumberOfSamples();
  Triangles out;
  std::size_t faces = 0;
  for (auto _ : state)
    for (std::size_t s = 0; s < seeds; ++s) {
      tsd.generateSample(s * n / seeds, out);
      faces += out.size();
    }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations())
                          * static_cast<std::int64_t>(seeds));
  state.counters["faces_per_seed"]
    = static_cast<double>(faces)
      / static_cast<double>(state.iterations() * static_cast<std::int64_t>(seeds));
}

/** The exponential map alone, and Delaunay2D alone on the map's coordinates. */
void
BM_MapAndDelaunay(benchmark::State& state)
{
  static const Cloud::Ptr cloud = loadCloud(kData + "/bunny_34834_normals.ply");
  if (!cloud) {
    state.SkipWithError("cloud not found");
    return;
  }
  std::vector<Eigen::Vector3f> pts, nrm;
  for (const auto& p : *cloud) {
    pts.push_back(p.getVector3fMap());
    nrm.push_back(p.getNormalVector3fMap().normalized());
  }
  NeighbourGraph graph;
  graph.build(pts, 10);
  ExponentialMap map;
  map.setSurface(&graph, &pts, &nrm);
  map.setMaxPoints(static_cast<std::size_t>(state.range(0)));
  const bool delaunay_only = state.range(1) != 0;
  Delaunay2D del;
  std::uint32_t seed = 0;
  if (delaunay_only)
    map.compute(seed);
  for (auto _ : state) {
    if (delaunay_only) {
      del.triangulate(map.getCoordinates().data(), map.size(), map.getParents().data());
      benchmark::DoNotOptimize(del.getTriangles().data());
    } else {
      map.compute(seed);
      benchmark::DoNotOptimize(map.getCoordinates().data());
      seed = (seed + 997) % static_cast<std::uint32_t>(pts.size());
    }
  }
}

} // namespace

BENCHMARK(BM_MapAndDelaunay)
  ->ArgsProduct({{50, 200, 500}, {0, 1}})
  ->ArgNames({"k", "delaunay_only"})
  ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Sample)->Arg(200)->ArgName("k")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TangentDelaunaySeeds)
  ->Arg(200)
  ->ArgName("k")
  ->UseRealTime()
  ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ConsensusBunny)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_ConsensusRetileZipper)
  ->Iterations(1)
  ->UseRealTime()
  ->Unit(benchmark::kSecond);
BENCHMARK(BM_GreedyProjectionSweepBunny)
  ->Iterations(1)
  ->UseRealTime()
  ->Unit(benchmark::kSecond);
BENCHMARK(BM_ConsensusScans)->Iterations(1)->UseRealTime()->Unit(benchmark::kSecond);

int
main(int argc, char** argv)
{
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scans") == 0 && i + 1 < argc)
      g_scans = argv[++i];
    else if (std::strcmp(argv[i], "--alpha") == 0 && i + 1 < argc)
      g_alpha = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--k") == 0 && i + 1 < argc)
      g_k = static_cast<std::size_t>(std::atol(argv[++i]));
    else if (std::strcmp(argv[i], "--cover") == 0 && i + 1 < argc)
      g_cover = static_cast<std::size_t>(std::atol(argv[++i]));
    else if (std::strcmp(argv[i], "--beta") == 0 && i + 1 < argc)
      g_beta = std::atof(argv[++i]);
    else if (std::strcmp(argv[i], "--cover-angle") == 0 && i + 1 < argc)
      g_cover_angle = std::atof(argv[++i]) * M_PI / 180.0;
    else if (std::strcmp(argv[i], "--write") == 0 && i + 1 < argc)
      g_write = argv[++i];
    else
      rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
