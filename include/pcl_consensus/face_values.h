/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief What a per-face value (a colour map, `--color-by`) shows. */
enum class FaceValue
{
  Score,   ///< consensus score / the largest score, in [0, 1]
  Quality, ///< radius ratio 2·r_in / r_circ, in [0, 1]
  Cell     ///< tiled: a hue per cell; NaN (grey) for the faces stitching added
};

/** \brief One value per face of \a triangles, for colouring (valueToColor() in
 * cloud_io.h maps [0, 1] red → blue, NaN grey).
 *
 * Cell: neighbouring cells have consecutive indices, so the golden-ratio sequence spreads
 * them over the hue range (adjacent cells get distinct colours); a face whose origin is
 * ≥ \a cells (stitching) gets NaN. Missing scores or origins give 0. O(F).
 * \param[in] by what the values show
 * \param[in] cloud the mesh's points (for Quality)
 * \param[in] triangles the faces, indices into \a cloud
 * \param[in] scores one consensus score per face (for Score; may be empty)
 * \param[in] origins one cell index per face (for Cell; may be empty)
 * \param[in] cells the number of cells of a tiled run (for Cell)
 * \return one value per face of \a triangles, in [0, 1] or NaN
 */
std::vector<float>
computeFaceValues(FaceValue by, const pcl::PointCloud<pcl::PointNormal>& cloud,
                  const Triangles& triangles, const std::vector<float>& scores,
                  const std::vector<std::uint32_t>& origins, std::size_t cells);

} // namespace pcl_consensus
