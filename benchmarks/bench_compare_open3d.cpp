/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Open3D's ball pivoting for bench_compare (built only with PCL_CONSENSUS_HAVE_OPEN3D).
 */
#include "bench_compare_peers.h"

#ifdef PCL_CONSENSUS_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#endif

namespace pcl_consensus {
namespace bench {

#ifdef PCL_CONSENSUS_HAVE_OPEN3D
bool
haveOpen3d()
{
  return true;
}

bool
open3dBallPivoting(const std::vector<Eigen::Vector3f>& points,
                   const std::vector<Eigen::Vector3f>& normals,
                   const std::vector<double>& radii, Triangles& triangles)
{
  open3d::geometry::PointCloud pcd;
  pcd.points_.reserve(points.size());
  pcd.normals_.reserve(normals.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    pcd.points_.push_back(points[i].cast<double>());
    pcd.normals_.push_back(normals[i].cast<double>());
  }
  const auto mesh
    = open3d::geometry::TriangleMesh::CreateFromPointCloudBallPivoting(pcd, radii);
  triangles.clear();
  if (!mesh)
    return false;
  triangles.reserve(mesh->triangles_.size());
  for (const auto& t : mesh->triangles_)
    triangles.emplace_back(static_cast<VertexIndex>(t[0]), static_cast<VertexIndex>(t[1]),
                           static_cast<VertexIndex>(t[2]));
  return true;
}
#else
bool
haveOpen3d()
{
  return false;
}

bool
open3dBallPivoting(const std::vector<Eigen::Vector3f>&,
                   const std::vector<Eigen::Vector3f>&, const std::vector<double>&,
                   Triangles&)
{
  return false;
}
#endif

} // namespace bench
} // namespace pcl_consensus
