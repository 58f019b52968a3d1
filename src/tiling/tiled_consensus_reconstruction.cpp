/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tiling/impl/tiled_consensus_reconstruction.hpp"
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

// Explicit instantiation for the normal-bearing point types (docs/design.md §6); other
// types use the header-only path with PCL_NO_PRECOMPILE.
PCL_INSTANTIATE(TiledConsensusReconstruction,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
