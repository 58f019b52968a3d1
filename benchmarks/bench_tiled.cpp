/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * TiledConsensusReconstruction scaling (docs/design.md §7): the same cloud meshed with 1
 * and 2 threads (cells and stitching both parallel), and the untiled
 * ConsensusReconstruction on all cores for reference. Not a test: it asserts nothing. The
 * speed-up is the ratio of the two tiled real times, measured in the same run.
 *
 *   xz -dc ../shared/data/bunny_scans_362272_normals.ply.xz > /tmp/scans.ply
 *   bench_tiled --cloud /tmp/scans.ply [--tile-points N] [google-benchmark flags]
 *
 * Counters: coverage, faces, boundary loops, non-manifold vertices, orientation
 * conflicts (same-direction half-edge pairs) of computeMeshReport() on the last mesh,
 * and the cells/stitching seconds of the tiled run.
 */
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using namespace pcl_consensus;

std::string g_cloud_path;
std::size_t g_tile_points = 50000;

const Cloud::ConstPtr&
cloud()
{
  static Cloud::ConstPtr c = [] {
    Cloud::Ptr p(new Cloud);
    if (g_cloud_path.empty() || pcl::io::loadPLYFile(g_cloud_path, *p) < 0)
      return Cloud::ConstPtr();
    return Cloud::ConstPtr(p);
  }();
  return c;
}

void
reportMesh(benchmark::State& state, const Triangles& tris)
{
  std::vector<Eigen::Vector3f> positions;
  for (const auto& p : *cloud())
    positions.push_back(p.getVector3fMap());
  MeshReportOptions options;
  options.compute_intersections = false; // topology only: this times the meshing
  MeshReport r;
  computeMeshReport(positions, nullptr, tris, r, options);
  state.counters["coverage"] = r.vertex_coverage;
  state.counters["faces"] = static_cast<double>(r.faces);
  state.counters["loops"] = static_cast<double>(r.boundary_loops);
  state.counters["nonmanifold_v"] = static_cast<double>(r.nonmanifold_vertices);
  state.counters["conflicts"] = static_cast<double>(r.same_direction_halfedge_pairs);
}

void
BM_Tiled(benchmark::State& state)
{
  if (!cloud()) {
    state.SkipWithError("no cloud: pass --cloud FILE.ply (with normals)");
    return;
  }
  TiledConsensusReconstruction<pcl::PointNormal> t;
  t.setInputCloud(cloud());
  t.setTargetPointsPerCell(g_tile_points);
  t.setNumberOfThreads(static_cast<unsigned>(state.range(0)));
  std::vector<pcl::Vertices> polygons;
  Cloud unused;
  for (auto _ : state)
    t.reconstruct(unused, polygons);
  reportMesh(state, t.getTriangles());
  state.counters["cells"] = static_cast<double>(t.getCells().size());
  for (const auto& s : t.getStageSeconds())
    state.counters[s.first + "_s"] = s.second;
  state.SetItemsProcessed(
    static_cast<std::int64_t>(state.iterations() * cloud()->size()));
}
BENCHMARK(BM_Tiled)
  ->Arg(1)
  ->Arg(2)
  ->Unit(benchmark::kSecond)
  ->Iterations(1)
  ->UseRealTime();

void
BM_Untiled(benchmark::State& state)
{
  if (!cloud()) {
    state.SkipWithError("no cloud: pass --cloud FILE.ply (with normals)");
    return;
  }
  ConsensusReconstruction<pcl::PointNormal> c;
  c.setInputCloud(cloud());
  std::vector<pcl::Vertices> polygons;
  Cloud unused;
  for (auto _ : state)
    c.reconstruct(unused, polygons);
  reportMesh(state, c.getTriangles());
  state.SetItemsProcessed(
    static_cast<std::int64_t>(state.iterations() * cloud()->size()));
}
BENCHMARK(BM_Untiled)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

} // namespace

int
main(int argc, char** argv)
{
  // Our flags first; the rest goes to Google Benchmark.
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--cloud") && i + 1 < argc)
      g_cloud_path = argv[++i];
    else if (!std::strcmp(argv[i], "--tile-points") && i + 1 < argc)
      g_tile_points = static_cast<std::size_t>(std::strtoull(argv[++i], nullptr, 10));
    else
      argv[kept++] = argv[i];
  }
  argc = kept;
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
