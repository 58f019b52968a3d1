/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: the minimum-weight triangulation of one boundary loop (HoleFiller, step a).
 */
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

namespace pcl_consensus {
namespace hole {

/** A triangle of loop-local indices, oriented like the loop (i < m < j gives the loop's
 * direction). */
using LocalTriangle = std::array<int, 3>;

/** Triangulates the closed polygon \a p (k ≥ 3 vertices, edges p[i] → p[i+1]) by
 * Liepa's dynamic programme: minimise, lexicographically, (the number of diagonals for
 * which \a edge_exists is true, the largest dihedral angle between neighbouring
 * triangles — the faces beyond the loop edges included, whose unit normals are
 * \a outer[i] for edge i → i+1, zero when unknown —, the total area). O(k³) time,
 * O(k²) memory. Polygons longer than \a max_dp are first cut by the chord (i, j) of the
 * smallest length over the shorter arc length between two vertices at least k/8 edges
 * apart along the loop (a waist), recursively; each piece is then solved on its own.
 * \return the number of triangles that use a diagonal for which \a edge_exists holds
 * (0: the triangulation adds no edge the mesh already has); \a out gets k − 2
 * triangles. */
std::size_t triangulateLoop(const std::vector<Eigen::Vector3d>& p,
                            const std::vector<Eigen::Vector3d>& outer,
                            const std::function<bool(int, int)>& edge_exists,
                            std::size_t max_dp, std::vector<LocalTriangle>& out);

} // namespace hole
} // namespace pcl_consensus
