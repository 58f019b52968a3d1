/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>

namespace pcl_consensus {

/** \brief Points of \a cloud whose normal is non-finite or (near) zero length. O(n). */
std::size_t countInvalidNormals(const pcl::PointCloud<pcl::PointNormal>& cloud);

/** \brief Scales every valid normal to unit length; invalid ones (non-finite or zero)
 * become NaN. Returns the number of invalid normals. O(n). */
std::size_t normalizeNormals(pcl::PointCloud<pcl::PointNormal>& cloud);

/** \brief Unoriented normals by PCA of each point's \a k nearest neighbours
 * (pcl::NormalEstimationOMP; k ≥ 3, default 16), unit length, curvature filled. Points
 * whose neighbourhood is degenerate get NaN normals (pcl's convention).
 *
 * \param[in] threads OpenMP threads, 0 = all (default)
 * \return false (PCL_ERROR, normals untouched) when the cloud has fewer than 3 points or
 * k < 3. Cost: one kd-tree build, O(n k log n) queries, O(n k) 3×3 eigen-solves.
 */
bool estimateNormals(pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k = 16,
                     unsigned threads = 0);

/** \brief Flips every valid normal to face \a viewpoint (n·(v − p) ≥ 0), the orientation
 * of a single range image seen from its sensor. O(n). */
void orientNormalsTowardViewpoint(pcl::PointCloud<pcl::PointNormal>& cloud,
                                  const Eigen::Vector3f& viewpoint);

/** \brief What orientNormalsByPropagation() did. */
struct OrientationStats
{
  std::size_t components = 0; ///< connected components of the k-NN graph (valid points)
  std::size_t flipped = 0;    ///< normals that were reversed
  std::size_t skipped = 0;    ///< points with invalid normals, left as they are
};

/** \brief Consistent orientation by propagation over a minimum spanning tree (Hoppe et
 * al. 1992, "Surface reconstruction from unorganized points").
 *
 * Graph: the symmetric \a k-nearest-neighbour graph of the points with valid normals,
 * edge weight 1 − |n_i·n_j| (near 0 between nearly parallel planes, so the tree follows
 * flat regions and crosses creases last). Its minimum spanning forest is found with the
 * Boost Graph Library's prim_minimum_spanning_tree from a virtual root joined to every
 * point with a weight above any real edge ranked by height, so each connected component
 * is rooted at its highest point (largest z) — an extreme point of the component, whose
 * outward normal has n_z ≥ 0, which is how the seed is oriented. Every other normal is
 * then flipped, in tree order, to agree with its parent (n·n_parent ≥ 0).
 *
 * Closed and open surfaces of ordinary scans orient consistently; thin sheets closer than
 * the k-NN distance and sharp edges (creases near 90°) are where propagation can fail.
 * Invalid normals (NaN, zero) are skipped. \param[in] k neighbours per point, ≥ 1
 * (default 10). \return false (PCL_ERROR, normals untouched) when k is 0 or bad_alloc.
 * Cost: kd-tree + O(n k log n) queries, Prim O(n k log n); ~40·k bytes per point.
 */
bool orientNormalsByPropagation(pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k = 10,
                                OrientationStats* stats = nullptr);

/** \brief Flips each valid normal of \a cloud that disagrees (dot < 0) with the
 * corresponding normal of \a reference (same size and order), e.g. to orient normals
 * re-estimated after denoising like the originals. Returns the number flipped; 0 when the
 * sizes differ. O(n). */
std::size_t orientNormalsLike(pcl::PointCloud<pcl::PointNormal>& cloud,
                              const pcl::PointCloud<pcl::PointNormal>& reference);

/** \brief Vertex normals of a mesh: n_v = Σ (b − a) × (c − a) over the faces at v (the
 * area-weighted face normals, oriented as the faces are), made unit length. Vertices no
 * face uses, or whose sum vanishes, get NaN. Faces indexing outside the cloud are
 * ignored. Returns the number of vertices given a normal. O(F + n). */
std::size_t normalsFromFaces(pcl::PointCloud<pcl::PointNormal>& cloud,
                             const Triangles& faces);

} // namespace pcl_consensus
