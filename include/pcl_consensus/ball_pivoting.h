/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/guarded_reconstruction.h>
#include <pcl_consensus/progress.h>
#include <pcl_consensus/triangle.h>

#include <pcl/Vertices.h>
#include <pcl/surface/reconstruction.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Parameters of one ball-pivoting run besides its radii. */
struct BallPivotingOptions
{
  /** Largest angle (radians) allowed between a triangle's normal and each of its three
   * vertex normals. Default π/2: every vertex normal must point to the triangle's front.
   */
  double max_normal_angle = 1.5707963267948966;
  /** An edge whose hit fails only for topological reasons (a third face on an edge, or
   * closing one of several fans of a vertex) goes back to the end of the queue up to 3
   * times; with this on it also gets up to two more tries at the end of each radius,
   * after the fronts around it have moved. Default true; costs at most two extra pivots
   * per such edge (rare: ~20 on the bunny). */
  bool retry_topological_failures = true;
  /** Polled before every 4096 seed candidates and every 4096 pivots; a stop makes
   * ballPivot() return false with no triangle. Default none. */
  const RunControl* control = nullptr;
  /** When > 0, the ball at a pivot or seed has radius min(r, ratio × s), s the largest
   * local spacing (BallPivotingIndex::computeSpacing) of the points it rests on; the
   * index must hold spacings, else this is ignored. A ball many times larger than the
   * local spacing reads O((r/s)²) points per query and rarely finds an empty seed on a
   * noisy surface, which is what makes a fixed radius explode on dense parts of
   * variable-density input. Default 0 (off): every ball has the pass radius, the plain
   * algorithm. */
  double max_spacing_ratio = 0.0;
  /** When true, each radius r given to ballPivot() is the ball's radius where the local
   * scale (BallPivotingIndex::computeScale) is 1, i.e. where the cloud has its median
   * density; the ball at a pivot has radius r × the largest scale of the three points it
   * rests on, at a seed r × the seed point's scale (then capped by max_spacing_ratio).
   * Every ball then holds about as many points as a ball of radius r on the median
   * part of the cloud, so a pass costs about the same whatever the density variation,
   * and each part of the cloud is meshed with balls sized to its own spacing. On an even
   * sampling (scale ~1 everywhere) it changes little. The index must hold scales, else
   * this is ignored. Default false: every ball has the pass radius. */
  bool scale_with_spacing = false;
};

/** \brief What one ballPivot() call did, over all its radii.
 *
 * A pass is planned for balls near the local spacing: a query of radius 2r about a point
 * of a surface sampled at spacing r holds about kExpectedNeighbours points. A pivot or a
 * seed attempt that reads more than kOverfullMultiple times that many (the ball is ~8×
 * the local spacing or more: dense parts of a cloud whose density varies, or a radius
 * chosen far too large) is counted as overfull. The pivot itself reads only the points
 * near the ball's path (O(r/s) for spacing s), but border edges, failed pivots and seeds
 * still read the whole 2r neighbourhood (O((r/s)²)).
 */
struct BallPivotingStats
{
  /// Points a 2r query holds on a surface sampled at spacing r (the planning figure).
  static constexpr std::size_t kExpectedNeighbours = 16;
  /// How many times kExpectedNeighbours a query may read before it counts as overfull.
  static constexpr std::size_t kOverfullMultiple = 64;
  /// Points read above which a pivot or seed attempt is overfull (1024).
  static constexpr std::size_t kOverfullReads = kExpectedNeighbours * kOverfullMultiple;

  std::size_t pivots = 0;        ///< front edges pivoted
  std::size_t seed_attempts = 0; ///< unused points tried as seeds
  std::size_t points_read = 0;   ///< neighbours read by all pivots and seed attempts
  std::size_t overfull = 0;      ///< pivots and seed attempts above kOverfullReads
};

/** \brief Ball-pivoting surface reconstruction as a PCL class (docs/design.md §5.1, §6).
 *
 * Interpolates the input points: every output polygon is a triangle of input points whose
 * circumscribed ball of the current radius is empty. Needs oriented normals: they pick
 * the side the ball rolls on and the orientation of each triangle. With several radii it
 * runs Bernardini's multi-radius passes (the border is re-pivoted with each larger ball
 * and new seeds are searched at every radius, so regions the small ball cannot reach
 * still get meshed). The output is manifold and consistently oriented by construction.
 *
 * The class builds its own flat kd-tree (BallPivotingIndex) from the input; a search
 * method given through setSearchMethod() is not used. Points with a non-finite position
 * or normal, or a zero normal, are left out (a PCL_WARN says how many).
 * The (points, polygons) form returns the input points unchanged.
 *
 * \tparam PointNT a point type with xyz and normal fields (PointNormal,
 * PointXYZRGBNormal, PointXYZINormal are precompiled; copy other point types into one
 * of them, e.g. with pcl::copyPointCloud).
 */
template <typename PointNT> class BallPivoting : public GuardedReconstruction<PointNT>
{
public:
  using Ptr = std::shared_ptr<BallPivoting<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const BallPivoting<PointNT>>;
  using PointCloud = pcl::PointCloud<PointNT>; ///< the input cloud type
  using GuardedReconstruction<PointNT>::reconstruct;

  /** \brief No radius set; PCL's search tree is not needed (the class builds its own
   * index). */
  BallPivoting() { this->check_tree_ = false; } // our own index replaces PCL's tree_

  /** \brief One ball radius, in the cloud's units. Replaces any list. Default: none set;
   * reconstruct() fails with a PCL_ERROR until a radius is given.
   * \param[in] radius the ball radius, finite and > 0 (checked by reconstruct())
   */
  void setRadius(double radius) { radii_.assign(1, radius); }

  /** \brief Several radii (cloud units) for the multi-radius passes; they are used in
   * ascending order whatever the order given, duplicates are ignored.
   * \param[in] radii the ball radii, each finite and > 0 (checked by reconstruct())
   */
  void setRadii(const std::vector<double>& radii) { radii_ = radii; }

  /** \brief Stop request polled during the run (BallPivotingOptions::control); default
   * none. A stopped run returns no triangle after a PCL_ERROR "... cancelled".
   * \param[in] control the stop request; null for none */
  void setRunControl(const RunControl::Ptr& control) { control_ = control; }

  /** \brief The radii as given.
   * \return the radii of the last setRadius() / setRadii(), unsorted; empty by default */
  const std::vector<double>& getRadii() const { return radii_; }

  /** \brief Largest angle in radians between a triangle normal and each of its vertex
   * normals; in (0, π]. Default π/2.
   * \param[in] radians the angle in radians
   */
  void setMaxNormalAngle(double radians) { options_.max_normal_angle = radians; }
  /** \brief The normal-angle limit. \return the angle in radians (default π/2) */
  double getMaxNormalAngle() const { return options_.max_normal_angle; }

  /** \brief Retry edges that failed for topological reasons once per radius. Default on.
   * \param[in] retry true to retry (BallPivotingOptions::retry_topological_failures)
   */
  void setRetryTopologicalFailures(bool retry)
  {
    options_.retry_topological_failures = retry;
  }
  /** \brief Whether topological failures are retried. \return the setting, default true
   */
  bool getRetryTopologicalFailures() const { return options_.retry_topological_failures; }

  /** \brief Cap each ball at \a ratio × the local spacing (distance to the 6th nearest
   * neighbour) of the points it rests on (BallPivotingOptions::max_spacing_ratio). 0
   * (default) = off: the plain algorithm, every ball of a pass has its radius. When on,
   * reconstruct costs one more k-NN pass, O(n log n).
   * \param[in] ratio the cap as a multiple of the local spacing, >= 0; 0 = off
   */
  void setMaxSpacingRatio(double ratio) { options_.max_spacing_ratio = ratio; }
  /** \brief The spacing cap. \return the ratio, 0 (off) by default */
  double getMaxSpacingRatio() const { return options_.max_spacing_ratio; }

  /** \brief Run on the input (and indices) and return the triangles indexing the input
   * cloud, without building a PolygonMesh.
   * \param[out] triangles the mesh, indices into the input cloud (empty on failure)
   * \return true on success; false after a PCL_ERROR on bad input (no cloud, no or
   * invalid radii, no usable point) or a stop
   */
  bool reconstructTriangles(Triangles& triangles);

  /** \brief Pivots and seed attempts of the last run that read more than
   * BallPivotingStats::kOverfullReads points (balls far larger than the local spacing);
   * a run with any says so once in a PCL_WARN.
   * \return the count of the last run; 0 before the first run */
  std::size_t getOverfullPivots() const { return stats_.overfull; }

  /** \brief All counts of the last run.
   * \return the statistics, all 0 before the first run */
  const BallPivotingStats& getStats() const { return stats_; }

  /** \brief Check radii: at least one, all finite and > 0.
   * \param[in] in the radii as given
   * \param[out] out the radii sorted ascending, duplicates removed
   * \return true when \a in is valid; false otherwise (no message)
   */
  static bool normaliseRadii(const std::vector<double>& in, std::vector<double>& out);

protected:
  /** \brief Class name for PCL's messages. \return "BallPivoting" */
  std::string getClassName() const override { return "BallPivoting"; }

  /** \brief The mesh form of reconstruct() (PCL's hook; input checked by the guard).
   * \param[out] output the mesh, the input cloud as its vertices; empty on failure */
  void performReconstruction(pcl::PolygonMesh& output) override;

  /** \brief The (points, polygons) form of reconstruct() (PCL's hook).
   * \param[out] points the input points, unchanged
   * \param[out] polygons the triangles, indices into \a points; empty on failure */
  void performReconstruction(PointCloud& points,
                             std::vector<pcl::Vertices>& polygons) override;

  using pcl::SurfaceReconstruction<PointNT>::input_;
  using pcl::SurfaceReconstruction<PointNT>::indices_;

private:
  /** \brief Shared body of both performReconstruction forms. */
  bool run(std::vector<pcl::Vertices>& polygons);

  std::vector<double> radii_;
  BallPivotingOptions options_;
  RunControl::Ptr control_;
  BallPivotingStats stats_;
};

} // namespace pcl_consensus
