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

/** \brief How a cloud is split into cells for tiled meshing (docs/design.md §7). */
enum class TilingMode
{
  Octree, ///< recursive 8-way split at box midpoints until a cell holds ≤ the target
  Slabs,  ///< N×1×1: equal-count slabs along the longest axis (the paper's split)
  Grid    ///< a fixed nx×ny×nz grid over the bounding box
};

/** \brief One cell: an axis-aligned box and the points (cloud indices) inside it. Boxes
 * are half-open [lo, hi) except on the cloud's bounding box, and neighbouring boxes share
 * their face coordinate exactly, so every point lies in exactly one cell.
 */
struct TileCell
{
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(); ///< the box's lower corner (cloud units)
  Eigen::Vector3d hi = Eigen::Vector3d::Zero(); ///< the box's upper corner (cloud units)
  std::vector<std::uint32_t> points;            ///< cloud indices of the points inside
};

/** \brief A face shared by two cells i < j: the plane x[axis] = coord over the rectangle
 * [lo, hi] in the other two axes (lo/hi of the axis itself equal coord).
 */
struct TileFace
{
  std::uint32_t i = 0; ///< the first cell (index into the cells)
  std::uint32_t j = 0; ///< the second cell, j > i
  int axis = 0;        ///< the axis normal to the face: 0 = x, 1 = y, 2 = z
  double coord = 0.0;  ///< the face plane's coordinate on \a axis (cloud units)
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(); ///< the rectangle's lower corner
  Eigen::Vector3d hi = Eigen::Vector3d::Zero(); ///< the rectangle's upper corner
  /** Extent of the smaller of the two cells along the axis: the band width scale. */
  double size = 0.0;
  /** Band width w used by the tiled reconstruction (set by it; 0 until then). */
  double width = 0.0;
};

/** \brief Split \a points (indices into \a positions, finite ones only) into cells.
 * \param positions every point's position (cloud units)
 * \param points the points to split (indices into \a positions)
 * \param mode octree, slabs or grid
 * \param target  points per cell: octree leaves hold at most this many (unless a box
 *                gets too small to split), slabs are ceil(n / target) equal-count slabs
 * \param grid    divisions per axis for TilingMode::Grid
 * Empty cells are dropped; the order is deterministic (depth-first octants, slabs by
 * coordinate, grid in x-fastest order). O(n log n).
 * \return the non-empty cells
 */
std::vector<TileCell> computeTileCells(const std::vector<Eigen::Vector3f>& positions,
                                       const std::vector<std::uint32_t>& points,
                                       TilingMode mode, std::size_t target,
                                       const Eigen::Vector3i& grid
                                       = Eigen::Vector3i(2, 2, 2));

/** \brief All faces shared by two cells with a rectangle of positive area, sorted by
 * (i, j, axis). O(cells²), cells are few.
 * \param cells the cells (computeTileCells())
 * \return the faces
 */
std::vector<TileFace> computeTileFaces(const std::vector<TileCell>& cells);

/** \brief Is \a p within \a half_width of the face plane and over its rectangle grown by
 * \a half_width? (The band B_ij has half width w/2, the doubled band B'_ij w.)
 * \param face the face
 * \param p the point (cloud units)
 * \param half_width the band's half width (cloud units)
 * \return true when \a p lies in the band
 */
bool inTileBand(const TileFace& face, const Eigen::Vector3f& p, double half_width);

/** \brief Colour classes for parallel stitching. Two faces whose doubled bands can
 * share a point (their rectangles grown by their widths overlap) get different colours,
 * so the faces of one class touch disjoint points: stitching them concurrently gives
 * exactly what stitching them one after another would. Greedy colouring in face order;
 * classes in colour order, faces ascending within a class. O(F²), faces are few.
 * \param faces the faces, their width set
 * \return the classes, each a list of face indices
 */
std::vector<std::vector<std::uint32_t>>
colourTileFaces(const std::vector<TileFace>& faces);

/** \brief The vertices of band cracks, ascending: boundary edges of \a meshes whose
 * midpoint lies in some doubled band (half width face.width), except edges with both ends
 * flagged in \a data_hole (vertices on a hole of the data rather than of the tiling).
 * \param meshes the meshes searched together (input indices)
 * \param positions every point's position (cloud units)
 * \param faces the faces, their width set
 * \param data_hole one flag per position: 1 for a vertex on a hole of the data
 * \param near_band optional (empty, or one flag per position): 1 for the points within
 *        half width 2 · face.width of some face's band (inTileBand()); the result is the
 *        same, but edges away from the bands are skipped before the sort.
 * \param threads OpenMP threads of the edge scan and the two sorts (0 = all; default 1);
 *        the result does not depend on it.
 * O(T log T) in the triangles of \a meshes, or in those near the bands with \a near_band.
 * \return the crack vertices, ascending
 */
std::vector<std::uint32_t> findBandCracks(const std::vector<const Triangles*>& meshes,
                                          const std::vector<Eigen::Vector3f>& positions,
                                          const std::vector<TileFace>& faces,
                                          const std::vector<std::uint8_t>& data_hole,
                                          const std::vector<std::uint8_t>& near_band = {},
                                          unsigned threads = 1);

} // namespace pcl_consensus

namespace pcl_consensus {

/** \brief The faces of \a tris (indices, ascending) that remain when every vertex keeps
 * only its largest fan (ties: the fan holding the earliest face) and the others' faces
 * are dropped. Dropping can split a fan elsewhere, so it repeats until every vertex has
 * one fan. The input must have unique directed edges. O(F log F) per round; rounds are
 * few.
 * \param tris the mesh
 * \return the indices of the faces kept, ascending
 */
std::vector<std::uint32_t> largestFanFaces(const Triangles& tris);

} // namespace pcl_consensus
