/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "samplers/ball_pivoting_index.h"
#include "samplers/usable_points.h"
#include <pcl_consensus/ball_pivoting.h>

#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/type_traits.h>

#include <algorithm>
#include <cmath>
#include <new>

namespace pcl_consensus {

template <typename PointNT>
void
buildBallPivotingIndex(const pcl::PointCloud<PointNT>& cloud, const pcl::Indices* indices,
                       BallPivotingIndex& index, std::size_t* skipped,
                       std::size_t* out_of_range, unsigned threads)
{
  static_assert(pcl::traits::has_normal_v<PointNT>,
                "BallPivoting needs a point type with normals");
  UsablePoints usable;
  collectUsablePoints(cloud, indices, usable);
  index.build(usable.points, usable.normals, usable.ids, threads);
  if (skipped)
    *skipped = usable.skipped;
  if (out_of_range)
    *out_of_range = usable.out_of_range;
}

template <typename PointNT>
bool
BallPivoting<PointNT>::normaliseRadii(const std::vector<double>& in,
                                      std::vector<double>& out)
{
  out.clear();
  if (in.empty())
    return false;
  for (double r : in)
    if (!std::isfinite(r) || r <= 0.0)
      return false;
  out = in;
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return true;
}

template <typename PointNT>
bool
BallPivoting<PointNT>::reconstructTriangles(Triangles& triangles)
{
  triangles.clear();
  stats_ = BallPivotingStats();
  if (!input_) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] No input cloud set.\n",
              getClassName().c_str());
    return false;
  }
  if (!this->initCompute())
    return false;
  std::vector<double> radii;
  if (!normaliseRadii(radii_, radii)) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] Radii must be given, finite and "
              "> 0 (setRadius / setRadii).\n",
              getClassName().c_str());
    this->deinitCompute();
    return false;
  }
  if (!(options_.max_normal_angle > 0.0 && options_.max_normal_angle <= M_PI)) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] Max normal angle must be in "
              "(0, pi], got %g.\n",
              getClassName().c_str(), options_.max_normal_angle);
    this->deinitCompute();
    return false;
  }
  if (!(options_.max_spacing_ratio >= 0.0 && std::isfinite(options_.max_spacing_ratio))) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] Max spacing ratio must be "
              "finite and >= 0 (0 = off), got %g.\n",
              getClassName().c_str(), options_.max_spacing_ratio);
    this->deinitCompute();
    return false;
  }
  BallPivotingIndex index;
  std::size_t skipped = 0, out_of_range = 0;
  try {
    buildBallPivotingIndex(*input_, indices_.get(), index, &skipped, &out_of_range);
    if (options_.max_spacing_ratio > 0.0)
      index.computeSpacing(6);
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] Out of memory building the "
              "index.\n",
              getClassName().c_str());
    this->deinitCompute();
    return false;
  }
  if (out_of_range > 0) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] %zu indices are outside the "
              "input cloud.\n",
              getClassName().c_str(), out_of_range);
    this->deinitCompute();
    return false;
  }
  if (index.empty()) {
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] No point with a finite position "
              "and a non-zero normal (%zu of %zu points rejected).\n",
              getClassName().c_str(), skipped, indices_->size());
    this->deinitCompute();
    return false;
  }
  if (skipped > 0)
    PCL_WARN("[pcl_consensus::%s::reconstructTriangles] %zu points without a finite "
             "position and normal were left out.\n",
             getClassName().c_str(), skipped);
  BallPivotingOptions options = options_;
  options.control = control_.get();
  const bool ok = ballPivot(index, radii, options, triangles, &stats_);
  if (!ok && stopRequested(control_.get()))
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] cancelled.\n",
              getClassName().c_str());
  else if (!ok)
    PCL_ERROR("[pcl_consensus::%s::reconstructTriangles] Out of memory.\n",
              getClassName().c_str());
  else if (stats_.overfull > 0)
    PCL_WARN("[pcl_consensus::%s::reconstructTriangles] %zu pivots read more than %zu "
             "points each: the largest radius is far above the local spacing of the "
             "densest parts, which makes them slow.\n",
             getClassName().c_str(), stats_.overfull, BallPivotingStats::kOverfullReads);
  this->deinitCompute();
  return ok;
}

template <typename PointNT>
bool
BallPivoting<PointNT>::run(std::vector<pcl::Vertices>& polygons)
{
  polygons.clear();
  Triangles triangles;
  if (!reconstructTriangles(triangles))
    return false;
  polygons.resize(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    polygons[i].vertices.assign(triangles[i].v.begin(), triangles[i].v.end());
  return true;
}

template <typename PointNT>
void
BallPivoting<PointNT>::performReconstruction(pcl::PolygonMesh& output)
{
  if (!run(output.polygons)) {
    output.polygons.clear();
    output.cloud.data
      .clear(); // bad input: empty output, as PCL does on initCompute failure
    output.cloud.width = output.cloud.height = 0;
  }
}

template <typename PointNT>
void
BallPivoting<PointNT>::performReconstruction(PointCloud& points,
                                             std::vector<pcl::Vertices>& polygons)
{
  if (run(polygons))
    points = *input_; // the mesh indexes the input cloud itself
  else
    points.clear();
}

} // namespace pcl_consensus
