/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief How MlsProjection::project() placed one point. */
enum class MlsFit : std::uint8_t
{
  kept,  ///< fewer than 3 neighbours, non-finite input or plane: position and normal kept
  plane, ///< 3–5 neighbours, or a singular polynomial fit: projected onto the plane
  polynomial ///< order-2 polynomial fit: projected onto the polynomial surface
};

/** \brief Moving-least-squares projection of each point onto its local surface, the
 * mathematics of pcl::MovingLeastSquares (PCL 1.13, polynomial order 2, SIMPLE
 * projection, no upsampling, computeNormals on) without its per-point allocations
 * (docs/design.md §12).
 *
 * For each point q: its neighbours are the points closer than the radius r (q itself
 * included); with fewer than 3 the point is kept. The plane goes through their unweighted
 * centroid with the normal n of their (unweighted) covariance's smallest eigenvalue
 * (pcl::eigen33); m is q projected onto it and (u, v, n) the frame
 * v = n.unitOrthogonal(), u = n × v. With at least 6 neighbours the height
 * w = c0 + c1 v + c2 v² + c3 u + c4 uv + c5 u² is fitted by least squares over the
 * neighbours' (u, v, w) about m, each weighted exp(−|p − m|² / r²); the point becomes
 * m + c0 n and its normal n − c3 u − c1 v, normalised. With 3–5 neighbours (or a fit
 * whose normal equations are not positive definite) it becomes m with normal n.
 *
 * Differences from PCL, all deliberate: a singular fit falls back to the plane (PCL
 * solves through a failed Cholesky factor and keeps whatever finite result comes out);
 * a non-finite plane (e.g. all neighbours at one place) keeps the point and its normal
 * (PCL keeps the position with the never-set normal of a default MLSResult). Nothing per
 * point is kept (PCL caches one MLSResult, with a heap-allocated coefficient vector, per
 * input point). Sums run in another order than PCL's, so positions agree with PCL's to
 * float rounding, not bit for bit (≤ 3e-6 r on the 362k scans).
 *
 * Cost: a uniform grid of cell ≥ r over the finite points (PointGrid, counting sort,
 * O(n), serial, ~2% of the call), then per point the candidates of the ≤ 27 cells around
 * it (~144 for 42 neighbours on the 362k scans) plus a 6×6 Cholesky; no allocation per
 * point (per-thread buffers): ~1 CPU s for the scans, pcl::MovingLeastSquares 3–4.
 * Memory ~16 bytes per point plus 4 per cell (at most 4 cells per point). OpenMP over
 * points, dynamic chunks; each point's result depends only on the input, so the output is
 * byte-identical for any thread count.
 */
class MlsProjection
{
public:
  using Cloud = pcl::PointCloud<pcl::PointNormal>;

  /** \brief Neighbourhood radius and Gaussian weight parameter r, cloud units (> 0).
   * Default 0: project() fails until it is set. */
  void setSearchRadius(double radius) { radius_ = radius; }
  double getSearchRadius() const { return radius_; }

  /** \brief OpenMP threads; 0 (default) = all. */
  void setNumberOfThreads(unsigned threads) { threads_ = threads; }
  unsigned getNumberOfThreads() const { return threads_; }

  /** \brief When true (default), a new normal is flipped to agree with the point's input
   * normal (where that is finite and non-zero); when false it keeps the sign PCL gives it
   * (that of the plane normal from pcl::eigen33). */
  void setOrientLikeInput(bool orient) { orient_ = orient; }
  bool getOrientLikeInput() const { return orient_; }

  /** \brief Project every point of \a input: \a output has one point per input point, in
   * input order, with the projected position and the MLS normal (unit length), or the
   * input point unchanged where \a fits says kept. \a fits, when given, is resized to the
   * input's size. Other fields (curvature) are copied from the input.
   * \return false with a PCL_ERROR (output empty) when the radius is not > 0 or finite,
   * or the input is empty or has 2^32 points or more. */
  bool project(const Cloud& input, Cloud& output,
               std::vector<MlsFit>* fits = nullptr) const;

private:
  double radius_ = 0.0;
  unsigned threads_ = 0;
  bool orient_ = true;
};

} // namespace pcl_consensus
