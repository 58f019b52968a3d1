/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/tangent_delaunay_sampler.h>

#ifndef PCL_NO_PRECOMPILE
#include "samplers/impl/tangent_delaunay_sampler.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

// Explicit instantiation for the normal-bearing point types (docs/design.md §6); other
// types use the header-only path with PCL_NO_PRECOMPILE.
PCL_INSTANTIATE(TangentDelaunaySampler,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
#endif
