/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief One field of packed point records, as in sensor_msgs/PointField and
 * pcl::PCLPointField: \a datatype uses their codes (1 INT8, 2 UINT8, 3 INT16, 4 UINT16,
 * 5 INT32, 6 UINT32, 7 FLOAT32, 8 FLOAT64). */
struct PackedPointField
{
  std::string name;          ///< e.g. "x", "normal_x", "rgb"
  std::uint32_t offset = 0;  ///< bytes from the start of a point record
  std::uint8_t datatype = 0; ///< one of the codes above
  std::uint32_t count = 1;   ///< values in the field (0 is read as 1, as PCL does)
};

/** \brief A view of packed point records (a ROS PointCloud2's or a PCLPointCloud2's
 * data): \a height rows of \a width records of \a point_step bytes, rows \a row_step
 * bytes apart. Not owning: \a data must outlive the call that reads it. */
struct PackedPoints
{
  const std::uint8_t* data = nullptr;   ///< first byte of the first row
  std::size_t size = 0;                 ///< bytes at \a data
  std::uint32_t width = 0;              ///< records per row
  std::uint32_t height = 0;             ///< rows (1 for an unorganized cloud)
  std::uint32_t point_step = 0;         ///< bytes per record
  std::uint32_t row_step = 0;           ///< bytes per row (≥ width × point_step)
  bool is_bigendian = false;            ///< byte order of the values (big-endian refused)
  std::vector<PackedPointField> fields; ///< the record's layout
};

/** \brief Unpack \a in into \a cloud: x, y, z (required) and normal_x/y/z (read when all
 * three are there, else the normals are NaN) of any of the eight datatypes, at any
 * offset, other fields skipped. An organized input (height > 1) keeps width × height
 * and its NaN points.
 *
 * The layout is checked before any value is read or memory allocated: missing x/y/z, an
 * unknown datatype, a field past point_step, row_step < width × point_step, size ≠
 * row_step × height, width × height overflowing 32-bit point indices, the big-endian
 * flag, fewer than 3 points, more than \a max_points (0 = no limit; \a max_points_name
 * names that limit in the message), fewer than 3 finite points.
 *
 * \param[in] in the records and their layout
 * \param[in] max_points largest number of points accepted, 0 for no limit
 * \param[in] max_points_name what the limit is called in the error message
 * \param[out] cloud the points (width, height and is_dense set), untouched on failure
 * \param[out] has_normals whether the records carried normal_x/y/z
 * \param[out] error one line naming the problem, on failure
 * \return true on success. Never throws (out of memory is an error). Cost: O(width ×
 * height) time, 48 bytes per point.
 */
bool unpackPointNormals(const PackedPoints& in, std::size_t max_points,
                        const std::string& max_points_name,
                        pcl::PointCloud<pcl::PointNormal>& cloud, bool& has_normals,
                        std::string& error);

} // namespace pcl_consensus
