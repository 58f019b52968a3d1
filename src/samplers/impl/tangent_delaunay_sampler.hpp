/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "samplers/tangent_delaunay_core.h"
#include "samplers/usable_points.h"
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include <pcl/console/print.h>

#include <cmath>
#include <limits>
#include <new>

namespace pcl_consensus {

template <typename PointNT> struct TangentDelaunaySampler<PointNT>::Run
{
  detail::TangentDelaunayCore core;
  std::vector<VertexIndex> cloud_index; ///< point number -> input-cloud index
  std::vector<std::uint32_t> seeds;     ///< point numbers of the seeds
};

// The special members live here, where Run is complete.
template <typename PointNT>
TangentDelaunaySampler<PointNT>::TangentDelaunaySampler() = default;
template <typename PointNT>
TangentDelaunaySampler<PointNT>::TangentDelaunaySampler(const TangentDelaunaySampler&)
  = default;
template <typename PointNT>
TangentDelaunaySampler<PointNT>&
TangentDelaunaySampler<PointNT>::operator=(const TangentDelaunaySampler&)
  = default;
template <typename PointNT>
TangentDelaunaySampler<PointNT>::~TangentDelaunaySampler() = default;

template <typename PointNT>
std::size_t
TangentDelaunaySampler<PointNT>::getNumberOfSamples() const
{
  return run_->seeds.size();
}

template <typename PointNT>
VertexIndex
TangentDelaunaySampler<PointNT>::getSeed(std::size_t i) const
{
  return run_->cloud_index[run_->seeds[i]];
}

template <typename PointNT>
std::size_t
TangentDelaunaySampler<PointNT>::getNumberOfUsablePoints() const
{
  return run_->core.size();
}

template <typename PointNT>
bool
TangentDelaunaySampler<PointNT>::prepare()
{
  run_->core.clear();
  run_->cloud_index.clear();
  run_->seeds.clear();
  const char* name = "TangentDelaunaySampler";
  if (!input_ || input_->empty()) {
    PCL_ERROR("[pcl_consensus::%s::prepare] The input cloud is empty or not set.\n",
              name);
    return false;
  }
  const TangentDelaunayOptions& o = options_;
  if (o.k < 3 || stride_ < 1 || o.graph_neighbours < 2
      || !(o.disk_fraction > 0.0 && o.disk_fraction <= 1.0)
      || !(o.max_normal_angle > 0.0 && o.max_normal_angle <= M_PI)
      || !(o.distortion_lo > 0.0 && o.distortion_lo <= 1.0 && o.distortion_hi >= 1.0
           && std::isfinite(o.distortion_hi))
      || !(o.cover_fraction > 0.0
           && o.cover_fraction <= o.disk_fraction * o.disk_fraction)
      || !(o.cover_normal_angle > 0.0 && o.cover_normal_angle <= M_PI)) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Need k >= 3, stride >= 1, graph neighbours "
              ">= 2, disk fraction in (0, 1], max normal angle in (0, pi], distortion "
              "bounds 0 < lo <= 1 <= hi, cover fraction in (0, disk fraction^2] and "
              "cover normal angle in (0, pi] (got k %zu, stride %zu, graph %u, alpha %g, "
              "angle %g, bounds [%g, %g], cover %g, cover angle %g).\n",
              name, o.k, stride_, o.graph_neighbours, o.disk_fraction, o.max_normal_angle,
              o.distortion_lo, o.distortion_hi, o.cover_fraction, o.cover_normal_angle);
    return false;
  }
  if (input_->size() >= std::numeric_limits<VertexIndex>::max()) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Too many points for 32-bit indices.\n", name);
    return false;
  }
  try {
    UsablePoints usable;
    collectUsablePoints(*input_, indices_.get(), usable);
    const std::size_t skipped = usable.skipped, out_of_range = usable.out_of_range;
    std::vector<Eigen::Vector3f>& points = usable.points;
    std::vector<Eigen::Vector3f>& normals = usable.normals;
    run_->cloud_index = std::move(usable.ids);
    if (out_of_range > 0) {
      PCL_ERROR("[pcl_consensus::%s::prepare] %zu indices are outside the input cloud.\n",
                name, out_of_range);
      run_->cloud_index.clear();
      return false;
    }
    if (points.size() < 3) {
      PCL_ERROR("[pcl_consensus::%s::prepare] Fewer than 3 points with a finite position "
                "and a non-zero finite normal (%zu skipped): normals missing?\n",
                name, skipped);
      run_->cloud_index.clear();
      return false;
    }
    if (skipped > 0)
      PCL_WARN("[pcl_consensus::%s::prepare] %zu points without a finite position or "
               "normal are not meshed.\n",
               name, skipped);
    const std::size_t n = points.size();
    if (!run_->core.build(std::move(points), std::move(normals), options_)) {
      PCL_ERROR("[pcl_consensus::%s::prepare] Could not build the neighbour graph.\n",
                name);
      run_->cloud_index.clear();
      return false;
    }
    // A stop request between the graph and the seed cover, and inside the cover, is
    // answered here (prepare_control_: MeshSampler::vote()); vote() then returns false.
    if (stopRequested(this->prepare_control_)) {
      run_->core.clear();
      run_->cloud_index.clear();
      return false;
    }
    if (o.seed_cover > 0) {
      if (!run_->core.selectSeeds(run_->seeds, this->prepare_control_)) {
        run_->core.clear();
        run_->cloud_index.clear();
        run_->seeds.clear();
        return false;
      }
    } else {
      run_->seeds.reserve((n + stride_ - 1) / stride_);
      for (std::size_t s = 0; s < n; s += stride_)
        run_->seeds.push_back(static_cast<std::uint32_t>(s));
    }
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Out of memory.\n", name);
    run_->core.clear();
    run_->cloud_index.clear();
    run_->seeds.clear();
    return false;
  }
  return true;
}

template <typename PointNT>
void
TangentDelaunaySampler<PointNT>::generateSample(std::size_t i, Triangles& out) const
{
  out.clear();
  if (i >= run_->seeds.size())
    return;
  run_->core.meshSeed(run_->seeds[i], out);
  for (Triangle& t : out)
    for (VertexIndex& v : t.v)
      v = run_->cloud_index[v];
}

} // namespace pcl_consensus

#define PCL_INSTANTIATE_TangentDelaunaySampler(T)                                        \
  template class pcl_consensus::TangentDelaunaySampler<T>;
