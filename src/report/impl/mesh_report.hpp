/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/mesh_report.h>

#include <pcl/console/print.h>
#include <pcl/point_types.h>

#include <type_traits>

namespace pcl_consensus {

template <typename PointT>
bool
computeMeshReport(const pcl::PointCloud<PointT>& cloud,
                  const std::vector<pcl::Vertices>& polygons, MeshReport& report,
                  const MeshReportOptions& options)
{
  // Copying to flat arrays costs 12–24 bytes per point, small next to the report's own
  // scratch, and keeps all the counting in one non-template function.
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;
  Triangles triangles;
  try {
    positions.reserve(cloud.size());
    for (const PointT& p : cloud.points)
      positions.emplace_back(p.x, p.y, p.z);
    if constexpr (pcl::traits::has_normal_v<PointT>) {
      normals.reserve(cloud.size());
      for (const PointT& p : cloud.points)
        normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    }
    polygonsToTriangles(polygons, triangles);
  } catch (...) { // bad_alloc: never throw across the API
    report = MeshReport();
    report.error = "out of memory";
    PCL_ERROR("[pcl_consensus::computeMeshReport] out of memory.\n");
    return false;
  }
  return computeMeshReport(positions, normals.empty() ? nullptr : &normals, triangles,
                           report, options);
}

} // namespace pcl_consensus
