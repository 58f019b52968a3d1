/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: points that repeat an earlier point (docs/orientation.md, "Coverage").
 */
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief For every point, the first earlier point (input order) within \a tolerance of
 * it, or its own index when there is none: exact duplicates always, and with
 * \a tolerance > 0 every point closer than it to an earlier representative (a point
 * that is itself its own). Returns the number of points that repeat another. Cost: a
 * flat hash of cells of side \a tolerance and a 27-cell look-up per point, O(n). */
std::size_t findDuplicatePoints(const std::vector<Eigen::Vector3f>& points,
                                double tolerance,
                                std::vector<std::uint32_t>& representative);

} // namespace pcl_consensus
