/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (src/pipeline): smoothing a depth frame along its viewing rays.
 */
#pragma once

#include "lattice_normals.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief Settings of denoiseDepthAlongRays(). */
struct DepthDenoiseOptions
{
  /** Depth quantisation coefficient k, 1/m: the sensor resolves depth in steps of
   * k·z² at range z (structured light and stereo: Δz = z²·Δd/(f·b) for a disparity step
   * Δd, focal length f, baseline b). Default 2.85e-3, a Kinect v1 / PrimeSense / Xtion
   * (1/8 pixel of disparity, f = 580 px, b = 7.5 cm): 1.1 cm at 2 m. */
  double depth_step = 2.85e-3;
  unsigned threads = 0; ///< OpenMP threads, 0 = all; the result does not depend on it
};

/** \brief What denoiseDepthAlongRays() did. */
struct DepthDenoiseStats
{
  std::size_t moved = 0;    ///< points whose range changed
  double pixel_angle = 0.0; ///< the lattice's angular pixel spacing ω, radians
  double mean_shift = 0.0;  ///< mean |range change| over the moved points, cloud units
  double mean_step = 0.0;   ///< mean quantisation step k·z² over the points
};

/** \brief Buffers of denoiseDepthAlongRays(), kept between frames (W·H floats each). */
struct DepthDenoiseScratch
{
  std::vector<float> range, across, fitted;
};

/** \brief Moves every point of a depth frame along its viewing ray (from \a viewpoint)
 * onto a local fit of the depth image, so that the terraces and speckle of depth
 * quantisation become the surface they sample, and keeps depth jumps.
 *
 * At each point of range ρ the depth step is q = k·ρ². The fit is separable: a line
 * of range over the pixel offset along the point's row, then one along its column over
 * the row-fitted ranges (exact for a plane, like a 2-D fit, at 4R + 2 reads per pixel
 * instead of (2R + 1)²). A neighbour at d pixels enters a fit when its range is within
 * 4·d·ω·ρ + 2q of the point's (a surface up to 76° of incidence plus two quantisation
 * steps; anything farther is across a depth jump, as for the grid sampler's shadow
 * test). R is the width of one quantisation terrace on a 45° surface, q / (ω ρ), in
 * [2, 6] pixels, so the window spans a terrace and its neighbours. Each line fit is
 * least squares, refitted once without the neighbours whose residual exceeds 1.5 q (the
 * other side of a crease, a small step the jump test let through). The point takes the
 * fitted range at its pixel, moved by at most q: the surface the sensor saw lies within
 * a step of what it reported, and a point never leaves its side of a depth jump. Fewer
 * than 3 neighbours or an ill-posed fit: that pass leaves the range as it was. The
 * angular pixel spacing ω is measured (median angle between neighbouring rays).
 *
 * \param[in,out] cloud the frame's finite points; positions change, normals do not
 * \param[in] lattice their pixels (PointLattice::build over \a pixel_of_point)
 * \param[in] pixel_of_point pixel of each point
 * \param[in] viewpoint the sensor position (rays start here)
 * \param[in] options the depth step and threads
 * \param[out] stats what moved
 * \param[in,out] scratch buffers kept between frames
 * \return false when the lattice has no two neighbouring points (nothing moved).
 * Cost: O(n · R) on the threads: ~20 ms of CPU for a 640 × 480 frame (bench_organized).
 */
bool denoiseDepthAlongRays(pcl::PointCloud<pcl::PointNormal>& cloud,
                           const PointLattice& lattice,
                           const std::vector<std::uint32_t>& pixel_of_point,
                           const Eigen::Vector3f& viewpoint,
                           const DepthDenoiseOptions& options, DepthDenoiseStats& stats,
                           DepthDenoiseScratch& scratch);

} // namespace pcl_consensus
