/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/impl/mesh_sampler.hpp"
#include <pcl_consensus/mesh_sampler.h>

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

// The sampler base's parallel vote, compiled once here so that the public header does
// not pull OpenMP into users (docs/design.md §2, §5): every sampler of the library and of
// its users derives from these instantiations.
#define PCL_INSTANTIATE_MeshSampler(T) template class pcl_consensus::MeshSampler<T>;
PCL_INSTANTIATE(MeshSampler,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
