/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/pipeline.h>

#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <string>

namespace pcl_consensus_ros {

/** \brief Translates a sensor_msgs/PointCloud2 into a pipeline input
 * (docs/notes/ros-node.md).
 *
 * Every field layout is read: x, y, z (required) and normal_x/y/z (used when all three
 * are there) of any of the eight PointField datatypes, at any offset, with any padding
 * and other fields (rgb, intensity, ...) skipped. An organized cloud (height > 1) keeps
 * its width × height and its NaN pixels: the pipeline drops them and keeps the input
 * order, so mesh vertex i is the i-th finite point. The sensor origin is always known:
 * the origin of the cloud's frame, or \a sensor_origin when the caller gives one (the
 * node's ~sensor_origin).
 *
 * The message is checked before any byte is read or any memory allocated: missing x/y/z,
 * an unknown datatype, a field past point_step, row_step < width × point_step,
 * data.size() != row_step × height, width × height overflowing the 32-bit point
 * indices, the big-endian flag, more than \a max_points points (0 = no limit), fewer than
 * 3 finite points (all NaN, 0–2 points).
 *
 * \return false with one line in \a error naming the problem, and \a input untouched.
 * Never throws (bad_alloc is an error). Cost: O(width × height) time and one
 * pcl::PointNormal (48 bytes) per point.
 */
bool fromPointCloud2(const sensor_msgs::PointCloud2& msg, std::size_t max_points,
                     const Eigen::Vector3f* sensor_origin,
                     pcl_consensus::PipelineInput& input, std::string& error);

} // namespace pcl_consensus_ros
