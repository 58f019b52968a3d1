/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Tiled scaling (docs/design.md §7, issue 14): `pcl_consensus_mesh IN OUT --method tiled`
 * run through the library's MeshingPipeline (normals policy, layer test, --denoise auto,
 * the tiled defaults) with 1 and 2 threads, and the untiled defaults on 2 threads for
 * reference. Not a test: it asserts nothing. The speed-up is the ratio of the two tiled
 * real times, measured in the same run; the timed call is the whole pipeline without its
 * report (the app adds reading, the report and writing).
 *
 *   xz -dc ../shared/data/bunny_scans_362272_normals.ply.xz > /tmp/scans.ply
 *   bench_tiled --cloud /tmp/scans.ply [--tile-points N] [google-benchmark flags]
 *
 * Counters: coverage, faces, pieces, boundary loops, non-manifold vertices, orientation
 * conflicts of computeMeshReport() (topology only) on the mesh, process CPU seconds of
 * the call, and the pipeline's and the tiled run's stage seconds ("cells_s", …).
 */
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/pipeline.h>
#include <pcl_consensus/pipeline_options.h>

#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using namespace pcl_consensus;

std::string g_cloud_path;
std::size_t g_tile_points = 0; // 0: the pipeline's default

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

double
processCpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void
reportMesh(benchmark::State& state, const PipelineResult& result)
{
  std::vector<Eigen::Vector3f> positions;
  positions.reserve(result.cloud->size());
  for (const auto& p : *result.cloud)
    positions.push_back(p.getVector3fMap());
  MeshReportOptions options;
  options.compute_intersections = false; // topology only: this times the meshing
  MeshReport r;
  computeMeshReport(positions, nullptr, result.triangles, r, options);
  state.counters["coverage"] = r.vertex_coverage;
  state.counters["faces"] = static_cast<double>(r.faces);
  state.counters["pieces"] = static_cast<double>(r.components);
  state.counters["loops"] = static_cast<double>(r.boundary_loops);
  state.counters["nonmanifold_v"] = static_cast<double>(r.nonmanifold_vertices);
  state.counters["conflicts"] = static_cast<double>(r.same_direction_halfedge_pairs);
  for (const auto& s : result.report.mesh.stage_seconds)
    state.counters[s.first + "_s"] = s.second;
}

/** The pipeline with \a method on \a threads threads (OpenMP's count set process-wide,
 * as the app does). */
void
runPipeline(benchmark::State& state, const std::string& method, unsigned threads)
{
  if (!cloud()) {
    state.SkipWithError("no cloud: pass --cloud FILE.ply (with normals)");
    return;
  }
  PipelineOptions options;
  std::string error;
  bool ok = setPipelineOption(options, "method", method, error)
            && setPipelineOption(options, "threads", std::to_string(threads), error);
  if (ok && g_tile_points > 0 && method == "tiled")
    ok = setPipelineOption(options, "tile-points", std::to_string(g_tile_points), error);
  if (!ok) {
    state.SkipWithError(error.c_str());
    return;
  }
  omp_set_num_threads(static_cast<int>(threads));
  MeshingPipeline pipeline(options);
  pipeline.setReportLevel(ReportLevel::None);
  PipelineInput input;
  input.cloud = cloud();
  input.has_normals = true;
  PipelineResult result;
  double cpu = 0.0;
  for (auto _ : state) {
    const double c0 = processCpuSeconds();
    ok = pipeline.run(input, result);
    cpu += processCpuSeconds() - c0;
  }
  if (!ok) {
    state.SkipWithError(result.error.c_str());
    return;
  }
  reportMesh(state, result);
  state.counters["cpu_s"] = cpu / static_cast<double>(state.iterations());
  state.counters["cells"] = static_cast<double>(result.report.run.cells);
  state.SetItemsProcessed(
    static_cast<std::int64_t>(state.iterations() * cloud()->size()));
}

void
BM_Tiled(benchmark::State& state)
{
  runPipeline(state, "tiled", static_cast<unsigned>(state.range(0)));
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
  runPipeline(state, "consensus", 2);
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
