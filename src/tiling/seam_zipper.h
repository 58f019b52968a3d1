/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief Options of zipSeams(). */
struct SeamZipOptions
{
  /** Longest edge a zipping triangle may have, in the positions' unit (> 0; no default:
   * TiledConsensusReconstruction uses kZipEdges × the cells' mean edge length). */
  double max_edge = 0.0;
  /** Rounds of candidate generation; each sees the boundary the previous one left.
   * Default 8. */
  int passes = 8;
};

/** \brief Closes the cracks between the meshes of neighbouring regions (tiling cells)
 * with triangles of existing points, the way zippering joins range images (Turk & Levoy
 * 1994): the greedy extraction can join two separate sheets only through a pair
 * (docs/design.md §4.6), and where the data are noisy no sampler offers one, so a band
 * between two cells can stay a crack along its whole length.
 *
 * Candidates: for every boundary edge a→b of \a mesh with both ends flagged in \a seam,
 * the triangles (b, a, c) over boundary vertices c (flagged too) within max_edge of a and
 * b whose three vertices do not all lie in one region (\a region_of) — so holes inside
 * one region's mesh, which are the data's, are never filled. A candidate is rejected when
 * its normal disagrees with the sum of its vertices' \a normals (when given and finite).
 * Shortest first (longest edge, then the canonical key), each is added when
 * ManifoldBuilder accepts it alone, or — when it would only give c a second fan, as the
 * first triangle joining two sheets does — together with a partner over one of c's
 * boundary edges (the quad that starts the zip), and when TriangleClashFilter finds no
 * intersection with the triangles near the seam.
 *
 * \param[in] mesh a manifold, consistently oriented mesh over \a positions (every vertex
 * one fan), e.g. the tiled output after largestFanFaces().
 * \param[in] covered optional, one flag per position: the vertex was inside its region's
 * own mesh before the seams were cut out of it (TiledConsensusReconstruction: interior to
 * its cell's mesh). A candidate of three covered vertices may lie in one region: the
 * hole there is the cutting's, not the data's. Empty (default): none is.
 * \return the added triangles in order; \a mesh plus them is manifold, oriented and
 * self-intersection free near the seams. Deterministic (sequential). Cost: O(B k log B)
 * per pass for B seam boundary edges with k boundary vertices near each, plus O(T) to
 * build the topology of \a mesh.
 */
Triangles zipSeams(const std::vector<Eigen::Vector3f>& positions,
                   const std::vector<Eigen::Vector3f>& normals,
                   const std::vector<std::uint32_t>& region_of,
                   const std::vector<std::uint8_t>& seam, const Triangles& mesh,
                   const SeamZipOptions& options,
                   const std::vector<std::uint8_t>& covered = {});

} // namespace pcl_consensus
