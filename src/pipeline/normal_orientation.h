/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/pipeline_options.h> // ScanPosition

#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief Whether \a p's normal can be used: finite and not (nearly) zero. O(1). */
inline bool
validNormal(const pcl::PointNormal& p)
{
  const float sq
    = p.normal_x * p.normal_x + p.normal_y * p.normal_y + p.normal_z * p.normal_z;
  return std::isfinite(sq) && sq > 1e-20f;
}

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

/** \brief Flips every valid normal of \a cloud to face the scan position it was seen
 * from (n·(v − p) ≥ 0). The candidates of point i are the positions whose range holds
 * its input index (\a input_indices[i], or i when null), else every position without a
 * range. Among them the one seeing the point most densely wins: the largest
 * |n·(v − p)| / |v − p|³ (a scanner's sampling density, cos θ / r²). Occlusion is not
 * tested. Points with no candidate are left as they are. Returns the number of points
 * oriented. O(n · positions). */
std::size_t orientNormalsTowardViewpoints(pcl::PointCloud<pcl::PointNormal>& cloud,
                                          const std::vector<ScanPosition>& positions,
                                          const std::vector<std::uint32_t>* input_indices
                                          = nullptr);

/** \brief Reads scan positions from a text file: one position per line, `x y z` or
 * `x y z first last` (input point indices, inclusive); blank lines and lines starting
 * with `#` are skipped. \return false with a one-line \a error (naming the file and the
 * line) when it cannot be read, a line is malformed, or it holds no position. */
bool readScanPositions(const std::string& path, std::vector<ScanPosition>& positions,
                       std::string& error);

/** \brief Options of orientNormalsGlobally(). */
struct GlobalOrientationOptions
{
  unsigned k = 10;     ///< neighbours of the orientation graph (≥ 1)
  float crease = 0.9f; ///< least |n_i·n_j| and |fold agreement| joining a region's points
  unsigned directions = 96; ///< ray directions on the sphere (Fibonacci points)
  unsigned samples = 16;    ///< most sample points per region that cast rays
  unsigned threads = 0;     ///< OpenMP threads, 0 = all
};

/** \brief What orientNormalsGlobally() decided. */
struct GlobalOrientationStats
{
  /** The scene rule used: "2.5-d" (seen from above), "inside" (an enclosure seen from
   * within) or "outside" (objects seen from around). */
  std::string scene;
  std::size_t regions = 0;         ///< smooth regions (propagation inside each)
  std::size_t regions_flipped = 0; ///< regions whose side differs from the seed rule's
  std::size_t points_flipped = 0;  ///< points of those regions
  std::size_t by_visibility = 0;   ///< regions whose side a visibility vote decided
  std::size_t skipped = 0;         ///< points with invalid normals, left as they are
};

/** \brief Consistent, globally decided orientation of unoriented normals when no sensor
 * is known (docs/orientation.md).
 *
 * 1. Regions: Kruskal's maximum spanning forest of the symmetric \a k-NN graph, edges
 *    ranked by the fold agreement a = n_i·n_j − 2 (n_i·d)(n_j·d) / |d|² (d = p_j − p_i:
 *    n_j reflected across the bisector plane of the edge; exactly 1 on a sphere, a plane
 *    or across a 90° crease of a box, where n_i·n_j is 0), with a signed union-find:
 *    edges with |a| ≥ crease join regions, each region's normals are made consistent.
 * 2. Each region's side from the whole scene, by rays through a voxel occupancy grid
 *    (cell ≈ the median k-NN edge, dilated once) from up to \a samples points per region
 *    in \a directions: the side whose rays escape the scene more is the outside. The
 *    scene rule: 2.5-D data (≥ 85% of occupied columns hold one surface, e.g. aerial
 *    LiDAR) is seen from above, so only upward rays count; a scene that encloses its
 *    centroid (≥ 85% of its rays blocked) and holds surfaces hidden from outside on
 *    both sides (≥ 5% of the points, e.g. furniture in a room) is seen from inside: a
 *    region faces the centroid where the line of sight to it is free; else objects are
 *    seen from outside.
 * 3. The regions' signs: a second signed Kruskal over the region graph, whose edges are
 *    the summed fold agreements across region borders and the visibility votes (to a
 *    virtual "viewer" node), strongest first. Components no vote reaches are seeded at
 *    their highest point with n_z ≥ 0 (orientNormalsByPropagation's rule).
 *
 * Invalid normals are skipped (they still occlude). \return false (PCL_ERROR, normals
 * untouched) when k is 0 or memory runs out. Cost: the k-NN graph (as propagation), a
 * bucket sort of its edges, O(n) voxel grid of at most 2^26 cells (8 MB), and
 * regions × samples × directions rays of O(grid side) steps, in parallel.
 */
bool orientNormalsGlobally(pcl::PointCloud<pcl::PointNormal>& cloud,
                           const GlobalOrientationOptions& options = {},
                           GlobalOrientationStats* stats = nullptr);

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
