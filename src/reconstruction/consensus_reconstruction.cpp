/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "reconstruction/impl/consensus_reconstruction.hpp"
#include <pcl_consensus/consensus_reconstruction.h>

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

// Explicit instantiation for the normal-bearing point types (docs/design.md §6); other
// types use the header-only path with PCL_NO_PRECOMPILE.
PCL_INSTANTIATE(ConsensusReconstruction,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
