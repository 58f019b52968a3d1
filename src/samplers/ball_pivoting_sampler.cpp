/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/ball_pivoting_sampler.h>

#ifndef PCL_NO_PRECOMPILE
#include "samplers/impl/ball_pivoting_sampler.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#define PCL_INSTANTIATE_BallPivotingSampler(T)                                           \
  template class pcl_consensus::BallPivotingSampler<T>;
PCL_INSTANTIATE(BallPivotingSampler,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
#endif
