/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (src/pipeline): normals and ray geometry of a depth frame's pixel lattice.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief A depth frame's lattice over an unorganized cloud of its finite points:
 * pixel_of_point[i] = row·width + col of point i (finitePointsOfOrganizedCloud()), and
 * its inverse, which build() fills (kNone where a pixel holds no point). The buffers
 * are kept between frames (no allocation in steady state for frames of one size). */
struct PointLattice
{
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint32_t> point_of_pixel;

  /** \brief False when a pixel is out of range or used twice. O(W·H). */
  bool build(std::uint32_t w, std::uint32_t h,
             const std::vector<std::uint32_t>& pixel_of_point);
};

/** \brief Normals from the lattice, no search structure: at each point the cross product
 * of its row and column tangents (central differences over ±2 pixels, else ±1, else one
 * side), each neighbour used only when its range from \a viewpoint differs from the
 * point's by at most kJumpPerPixel × the pixel distance × the range (a depth jump is no
 * tangent), oriented toward \a viewpoint. A point without two tangents gets the unit
 * vector toward the viewpoint. Unit normals; curvature untouched. O(n) on \a threads
 * (0 = all): ~2 ms for a 640 × 480 frame, against ~0.4 s for k-NN PCA.
 * \return the number of points whose normal came from tangents. */
std::size_t latticeNormals(pcl::PointCloud<pcl::PointNormal>& cloud,
                           const PointLattice& lattice,
                           const std::vector<std::uint32_t>& pixel_of_point,
                           const Eigen::Vector3f& viewpoint, unsigned threads);

/** \brief The largest relative range change per pixel that latticeNormals() takes for a
 * surface: 0.05, i.e. ~29 pixel footprints at a Kinect's 1/580 rad (surfaces up to 88°
 * of incidence); more is a depth jump. */
constexpr float kJumpPerPixel = 0.05f;

} // namespace pcl_consensus
