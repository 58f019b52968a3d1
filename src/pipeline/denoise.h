/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>

namespace pcl_consensus {

/** \brief The cloud's sampling scale: the median distance to the \a k-th nearest
 * neighbour over at most \a max_samples evenly strided points (0 when no point has k
 * neighbours). Non-finite points are ignored. Exact (the distances a kd-tree gives);
 * O(n) uniform grid of about one cell per point + m queries reading the rings of cells
 * around each point: ~15 ms for 362k points. */
double medianNeighbourSpacing(const pcl::PointCloud<pcl::PointNormal>& cloud,
                              unsigned k = 6, std::size_t max_samples = 5000);

/** \brief What projectMovingLeastSquares() did. */
struct MlsResult
{
  double radius = 0.0;   ///< search radius used, cloud units
  std::size_t moved = 0; ///< points that took their projected position
};

/** \brief Moving-least-squares projection (MlsProjection: pcl::MovingLeastSquares's
 * mathematics, polynomial order 2, without its per-point allocations) of every point onto
 * the local surface: one output point per input point, in input order. Points MLS cannot
 * fit (fewer than 3 neighbours) keep their position and normal; the others take the
 * projected position and the MLS surface normal, oriented like their previous normal.
 *
 * \param[in,out] cloud replaced by the projected cloud (normals unit length)
 * \param[in] radius search radius in cloud units; ≤ 0 derives 2.5 × the median
 *            6th-neighbour distance
 * \param[in] threads OpenMP threads, 0 = all; the result does not depend on it
 * \return false when no radius can be derived (all points at one place) or the cloud is
 * empty; \a cloud is then unchanged. Cost: O(n · m) with m the points within the radius
 * (~30–60): ~1 CPU s for the 362k scans (pcl::MovingLeastSquares 3–4).
 */
bool projectMovingLeastSquares(pcl::PointCloud<pcl::PointNormal>::Ptr& cloud,
                               double radius, unsigned threads, MlsResult& result);

} // namespace pcl_consensus
