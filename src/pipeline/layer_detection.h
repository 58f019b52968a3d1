/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace pcl_consensus {

/** \brief Options of detectLayers(). */
struct LayerDetectionOptions
{
  /** Points measured at most: a deterministic stride sample (point ⌊i·n/samples⌋) of the
   * cloud; default 4000 (the median's sampling error is then ~2%). */
  std::size_t samples = 4000;
  /** Neighbours of each sampled point (itself included) that define its local surface,
   * ≥ 10 (default 24: enough for a quadric's 6 parameters with 18 degrees of freedom
   * left, small enough that the neighbourhood stays local on coarse clouds). */
  unsigned neighbours = 24;
  /** LayerStats::ratio above which a sheet-like cloud is called layered (default 0.2;
   * see detectLayers() for why). */
  double threshold = 0.2;
  /** Flatness above which a sampled neighbourhood is not a sheet but a volume (default
   * 0.5: halfway from a sheet, 0, to a ball, 1). */
  double max_flatness = 0.5;
  unsigned threads = 0; ///< OpenMP threads, 0 = all; the result does not depend on it
};

/** \brief What detectLayers() measured. Lengths in cloud units; medians over the sampled
 * points whose neighbourhood is a sheet (flatness ≤ max_flatness; over all of them when
 * none is), except flatness (over all).
 */
struct LayerStats
{
  /** How far the points lie off the surface their neighbours define, along its normal:
   * the median distance of each sampled point to the quadric fitted through its
   * neighbours (itself left out), divided by 0.6745 (so that Gaussian noise of standard
   * deviation σ gives σ). */
  double thickness = 0.0;
  /** Local sampling spacing: sqrt(area per point) of each neighbourhood's disk in the
   * tangent plane. */
  double spacing = 0.0;
  /** Median of the per-point thickness / spacing (per point, so that density variation
   * cancels). */
  double ratio = 0.0;
  /** Median of sqrt(λ0/λ1) of the PCA of each sampled point's 4·neighbours nearest
   * points (the extent across the surface against the extent along it): ~0 on a sheet,
   * 1 in a ball of points. Measured wider than the thickness because a stack of a few
   * sheets is thin against a wider neighbourhood while a volume stays a volume. */
  double flatness = 0.0;
  /** Share of the sampled points whose neighbourhood is not a sheet (flatness >
   * max_flatness): vegetation, noise thicker than the spacing. */
  double volumetric_fraction = 0.0;
  bool volumetric = false; ///< volumetric_fraction > 0.5: the cloud is not a surface
  bool layered = false;    ///< ratio > threshold and not volumetric
  std::size_t sampled_points = 0; ///< points whose neighbourhood could be measured
};

/** \brief Whether the points of a cloud form several overlapping sheets (registered scans
 * whose layers lie a fraction of the spacing apart, each scan thin but the set thick)
 * rather than one. Positions only: normals are not used, so it works as well on a cloud
 * without (or with poor) normals. The library never acts on the answer; the pipeline's
 * `--denoise auto` does.
 *
 * Measure: for a deterministic stride sample of points, the distance of the point to the
 * quadric least-squares fit through its k nearest neighbours (itself left out, so a
 * point's offset is measured against its neighbours'; second-order curvature is not
 * counted as thickness), against the local spacing. A single scan has range noise well
 * below its sampling spacing — a scanner samples no finer than it can resolve: ratio
 * 0.00–0.12 on every real single-layer cloud measured (35k bunny 0.036, kitten 0.014,
 * PCL's bun0 0.120, a Kinect frame 0.000: its quantised depth makes most neighbourhoods
 * exactly flat). Merging L registered scans divides the spacing by √L while their
 * registration error stays, so the ratio grows (0.315 on the ten shared bunny scans; two
 * copies of a surface 0.5 spacing apart give ~0.65). The threshold 0.2 lies between, a
 * factor ~1.6 from either side; it means the median point lies a fifth of the spacing off
 * its neighbours' surface, where an interpolating mesher starts to zig-zag. Limits: this
 * is a local measure, so a single sheet with Gaussian noise above 0.2 spacing is
 * indistinguishable from layers and also called layered (it needs the same smoothing); a
 * cloud whose neighbourhoods are not sheets at all (noise thicker than the spacing,
 * vegetation) is reported volumetric and not layered, and volumetric neighbourhoods among
 * sheets (the trees of an aerial scan over its terrain and roofs) do not vote.
 *
 * \return false (PCL_ERROR, \a stats zeroed) for bad options, a non-finite point, no
 * more points than neighbours, no measurable neighbourhood, or bad_alloc. Cost: a
 * kd-tree over all points (O(n log n), the bulk: ~0.1–0.2 s for 362k points) and
 * samples k-NN queries with two 6×6 solves; parallel with OpenMP, deterministic.
 */
bool detectLayers(const std::vector<Eigen::Vector3f>& points, LayerStats& stats,
                  const LayerDetectionOptions& options = {});

/** \brief detectLayers() on the finite points of \a cloud (any PCL point type with x, y,
 * z; normals are not used). Precompiled for pcl::PointXYZ, PointNormal,
 * PointXYZRGBNormal and PointXYZINormal; define PCL_NO_PRECOMPILE for other types. */
template <typename PointT>
bool detectLayers(const pcl::PointCloud<PointT>& cloud, LayerStats& stats,
                  const LayerDetectionOptions& options = {});

} // namespace pcl_consensus

#ifdef PCL_NO_PRECOMPILE
#include "pipeline/impl/layer_detection.hpp"
#endif
