/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Test helper: the shared data's compressed clouds (e.g.
 * bunny_scans_362272_normals.ply.xz) decompressed to a temporary file with xz and read by
 * readCloud().
 */
#pragma once

#include <pcl_consensus/cloud_io.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

namespace pcl_consensus {
namespace test {

/** What readXzCloud() did: skip is set (and nothing read) when the file or xz is
 * missing, a reason for GTEST_SKIP; otherwise ok tells whether readCloud() succeeded. */
struct XzRead
{
  std::string skip;
  bool ok = false;
  std::string error;
};

/** Decompress \a xz (a path ending in .xz) to a per-process temporary file, read it into
 * \a cloud and remove the file. Usage:
 *   const XzRead r = readXzCloud(path, cloud);
 *   if (!r.skip.empty()) GTEST_SKIP() << r.skip;
 *   ASSERT_TRUE(r.ok) << r.error;
 */
inline XzRead
readXzCloud(const std::string& xz, pcl::PointCloud<pcl::PointNormal>& cloud)
{
  XzRead r;
  if (!std::filesystem::exists(xz)) {
    r.skip = "shared data missing: " + xz;
    return r;
  }
  std::string name = std::filesystem::path(xz).stem().string(); // drops ".xz"
  const std::string tmp = (std::filesystem::temp_directory_path()
                           / ("pcl_consensus_" + std::to_string(::getpid()) + "_" + name))
                            .string();
  if (std::system(("xz -dc '" + xz + "' > '" + tmp + "' 2>/dev/null").c_str()) != 0) {
    std::remove(tmp.c_str());
    r.skip = "xz is not available";
    return r;
  }
  CloudReadInfo info;
  r.ok = readCloud(tmp, cloud, info);
  r.error = info.error;
  std::remove(tmp.c_str());
  return r;
}

} // namespace test
} // namespace pcl_consensus
