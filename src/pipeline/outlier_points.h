/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: points that are not surface (docs/orientation.md, "Points that are not
 * surface").
 */
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief Marks the points of \a points that no surface passes through, by their \a k
 * nearest neighbours (the symmetric k-NN graph, NeighbourGraph): a point is left out
 * when
 * - its neighbourhood is a curve, not a surface: the middle eigenvalue of the
 *   covariance of its neighbours within 3 × its median edge is below 0.005 of the
 *   largest (a ring of returns from the scanner's body, a wire; a strip two points wide
 *   has ~0.05), or
 * - it is isolated: its median neighbour distance exceeds 10 × the median of that over
 *   all points (a stray return).
 * \a outlier gets 1 for them. Returns their number; 0 (nothing marked) for fewer than
 * k + 1 points. Cost: the graph (n k-NN queries) and one 3×3 eigen-solve per point,
 * parallel. */
std::size_t findNonSurfacePoints(const std::vector<Eigen::Vector3f>& points, unsigned k,
                                 unsigned threads, std::vector<std::uint8_t>& outlier);

} // namespace pcl_consensus
