/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <vector>

namespace pcl_consensus {

/** \brief The points a sampler can mesh, by one rule for every sampler (ball pivoting,
 * tangent Delaunay): a finite position and a finite normal longer than 1e-12, made unit
 * length. Points failing it are skipped and counted; an index outside the cloud is
 * counted apart — the caller's error (PCL_ERROR, no mesh), as PCL treats bad indices. */
struct UsablePoints
{
  std::vector<Eigen::Vector3f> points;  ///< positions of the usable points
  std::vector<Eigen::Vector3f> normals; ///< their unit normals
  std::vector<VertexIndex> ids;         ///< their input-cloud indices
  std::size_t skipped = 0;              ///< points without a finite position or normal
  std::size_t out_of_range = 0;         ///< indices outside the cloud
};

/** \brief Collects the usable points of \a cloud (restricted to \a indices when not
 * null), in index order. O(n). */
template <typename PointNT>
void
collectUsablePoints(const pcl::PointCloud<PointNT>& cloud, const pcl::Indices* indices,
                    UsablePoints& out)
{
  out = UsablePoints();
  const std::size_t n = indices ? indices->size() : cloud.size();
  out.points.reserve(n);
  out.normals.reserve(n);
  out.ids.reserve(n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto i = indices ? static_cast<std::size_t>((*indices)[j]) : j;
    if (i >= cloud.size()) { // a negative index wraps to a huge one
      ++out.out_of_range;
      continue;
    }
    const PointNT& p = cloud[i];
    const Eigen::Vector3f x(p.x, p.y, p.z);
    const Eigen::Vector3f nv(p.normal_x, p.normal_y, p.normal_z);
    const float len = nv.norm();
    if (!x.allFinite() || !std::isfinite(len) || len <= 1e-12f) {
      ++out.skipped;
      continue;
    }
    out.points.push_back(x);
    out.normals.push_back(nv / len);
    out.ids.push_back(static_cast<VertexIndex>(i));
  }
}

} // namespace pcl_consensus
