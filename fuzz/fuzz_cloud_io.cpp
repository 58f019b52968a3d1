/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * libFuzzer target: the app's input loading. The first byte picks an extension (.ply
 * .pcd .xyz .pwn .obj .off .vtk), the rest is written to a file of that name and read by
 * readCloud() and readMeshFile() (cloud_io.h). Each must return an error (one line, empty
 * output) or a cloud of finite points / a mesh whose faces index its vertices; a crash,
 * a sanitizer report or a violated invariant aborts.
 */
#include <pcl_consensus/cloud_io.h>

#include <pcl/console/print.h>

#include "fuzz_check.h"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace pcl_consensus;
using pcl_consensus::fuzz::require;

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 1)
    return 0;
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  // Every input format, all parsed by src/io/ (no PCL or VTK reader: VTK's legacy one
  // crashed on corpus/cloud_io/regression_vtk_legacy_reader_segv, PCL's allocated what
  // corrupt headers claimed).
  static const char* const kExtensions[]
    = {".ply", ".pcd", ".xyz", ".pwn", ".obj", ".off", ".vtk"};
  const char* ext = kExtensions[data[0] % 7];
  // One file per process (parallel fuzzing jobs must not share it), rewritten each run.
  const std::string path = (std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp")
                           + std::string("/fuzz_cloud_io_") + std::to_string(getpid())
                           + ext;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f)
    return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);

  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudReadInfo info;
  if (readCloud(path, cloud, info)) {
    require(info.error.empty(), "success with an error message", info.error);
    require(!cloud.empty(), "success with an empty cloud");
    require(cloud.size() + info.dropped_non_finite == info.points_in_file,
            "kept + dropped = points in the file");
    require(cloud.height == 1 && cloud.is_dense, "an unorganized, dense cloud");
    for (const pcl::PointNormal& p : cloud)
      require(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
              "only finite points are kept");
  } else {
    require(!info.error.empty() && info.error.find('\n') == std::string::npos,
            "a failure has a one-line message", info.error);
    require(cloud.empty(), "a failure leaves the cloud empty");
  }

  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<pcl::Vertices> polygons;
  std::string error;
  if (readMeshFile(path, positions, normals, polygons, error)) {
    require(normals.empty() || normals.size() == positions.size(),
            "one normal per vertex or none");
    for (const pcl::Vertices& poly : polygons)
      for (const auto v : poly.vertices)
        require(v >= 0 && static_cast<std::size_t>(v) < positions.size(),
                "faces index the vertices");
  } else {
    require(!error.empty(), "a failed mesh read has a message");
    require(error.find('\n') == std::string::npos, "a failed mesh read has one line",
            error);
    require(positions.empty() && normals.empty() && polygons.empty(),
            "a failed mesh read is empty");
  }
  std::remove(path.c_str());
  return 0;
}
