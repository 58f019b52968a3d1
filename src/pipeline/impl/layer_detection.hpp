/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "pipeline/layer_detection.h"

#include <pcl/console/print.h>

namespace pcl_consensus {

template <typename PointT>
bool
detectLayers(const pcl::PointCloud<PointT>& cloud, LayerStats& stats,
             const LayerDetectionOptions& options)
{
  // A flat copy of the finite positions (12 bytes per point) keeps the measuring in one
  // non-template function.
  std::vector<Eigen::Vector3f> points;
  try {
    points.reserve(cloud.size());
    for (const PointT& p : cloud.points) {
      const Eigen::Vector3f q(p.x, p.y, p.z);
      if (q.allFinite())
        points.push_back(q);
    }
  } catch (...) { // bad_alloc: never throw across the API
    stats = LayerStats();
    PCL_ERROR("[pcl_consensus::detectLayers] out of memory.\n");
    return false;
  }
  return detectLayers(points, stats, options);
}

} // namespace pcl_consensus
