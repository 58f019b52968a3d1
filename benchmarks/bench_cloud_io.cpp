/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Input loading: readCloud() (our checked readers, src/io/) against PCL's loaders on the
 * same files, to the same PointNormal cloud. Not a test: it asserts nothing; compare the
 * two real times of one format, measured in the same run. The files are written once to
 * $TMPDIR from the shared data: the bunny scans (362,272 points with normals) as binary
 * and ASCII PLY, and as binary, binary_compressed and ASCII PCD.
 *
 *   xz -dc ../shared/data/bunny_scans_362272_normals.ply.xz > /tmp/scans.ply
 *   bench_cloud_io --cloud /tmp/scans.ply [google-benchmark flags]
 */
#include <pcl_consensus/cloud_io.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

std::string g_cloud_path;

/** The test files, written on first use; empty when --cloud is missing or unreadable. */
struct Files
{
  std::string ply_binary, ply_ascii, pcd_binary, pcd_compressed, pcd_ascii;
};

const Files&
files()
{
  static const Files f = [] {
    Files out;
    Cloud cloud;
    if (g_cloud_path.empty() || pcl::io::loadPLYFile(g_cloud_path, cloud) < 0)
      return out;
    const char* tmp = std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp";
    const std::string base = std::string(tmp) + "/bench_cloud_io_";
    out.ply_binary = base + "b.ply";
    out.ply_ascii = base + "a.ply";
    out.pcd_binary = base + "b.pcd";
    out.pcd_compressed = base + "c.pcd";
    out.pcd_ascii = base + "a.pcd";
    pcl::io::savePLYFileBinary(out.ply_binary, cloud);
    pcl::io::savePLYFileASCII(out.ply_ascii, cloud);
    pcl::io::savePCDFileBinary(out.pcd_binary, cloud);
    pcl::io::savePCDFileBinaryCompressed(out.pcd_compressed, cloud);
    pcl::io::savePCDFileASCII(out.pcd_ascii, cloud);
    return out;
  }();
  return f;
}

const std::string&
file(int which)
{
  const Files& f = files();
  const std::string* all[]
    = {&f.ply_binary, &f.ply_ascii, &f.pcd_binary, &f.pcd_compressed, &f.pcd_ascii};
  return *all[which];
}

const char* const kNames[]
  = {"ply_binary", "ply_ascii", "pcd_binary", "pcd_compressed", "pcd_ascii"};

void
BM_ReadCloud(benchmark::State& state)
{
  const std::string& path = file(static_cast<int>(state.range(0)));
  if (path.empty()) {
    state.SkipWithError("no --cloud");
    return;
  }
  state.SetLabel(kNames[state.range(0)]);
  Cloud cloud;
  for (auto _ : state) {
    pcl_consensus::CloudReadInfo info;
    if (!pcl_consensus::readCloud(path, cloud, info))
      state.SkipWithError(info.error.c_str());
    benchmark::DoNotOptimize(cloud.data());
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}

void
BM_PclLoad(benchmark::State& state)
{
  const int which = static_cast<int>(state.range(0));
  const std::string& path = file(which);
  if (path.empty()) {
    state.SkipWithError("no --cloud");
    return;
  }
  state.SetLabel(kNames[which]);
  Cloud cloud;
  for (auto _ : state) {
    const int rc
      = which < 2 ? pcl::io::loadPLYFile(path, cloud) : pcl::io::loadPCDFile(path, cloud);
    if (rc < 0)
      state.SkipWithError("PCL cannot read the file");
    benchmark::DoNotOptimize(cloud.data());
  }
  state.counters["points"] = static_cast<double>(cloud.size());
}

BENCHMARK(BM_ReadCloud)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PclLoad)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace

int
main(int argc, char** argv)
{
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--cloud") == 0 && i + 1 < argc) {
      g_cloud_path = argv[i + 1];
      for (int j = i; j + 2 <= argc; ++j)
        argv[j] = argv[j + 2];
      argc -= 2;
      break;
    }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (int k = 0; k < 5; ++k)
    if (!file(k).empty())
      std::remove(file(k).c_str());
  return 0;
}
