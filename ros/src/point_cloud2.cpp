/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/point_cloud2.h>

#include <pcl_consensus/packed_points.h>

#include <new>

namespace pcl_consensus_ros {

bool
fromPointCloud2(const sensor_msgs::PointCloud2& msg, std::size_t max_points,
                const Eigen::Vector3f* sensor_origin, pcl_consensus::PipelineInput& input,
                std::string& error)
{
  // The message's layout, translated field for field (PointField's datatype codes are
  // the library's); every check and the unpacking are the library's (packed_points.h).
  pcl_consensus::PackedPoints packed;
  packed.data = msg.data.data();
  packed.size = msg.data.size();
  packed.width = msg.width;
  packed.height = msg.height;
  packed.point_step = msg.point_step;
  packed.row_step = msg.row_step;
  packed.is_bigendian = msg.is_bigendian;
  try {
    packed.fields.reserve(msg.fields.size());
    for (const sensor_msgs::PointField& f : msg.fields)
      packed.fields.push_back({f.name, f.offset, f.datatype, f.count});
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
    bool has_normals = false;
    if (!pcl_consensus::unpackPointNormals(packed, max_points, "~max_points", *cloud,
                                           has_normals, error))
      return false;
    input.cloud = cloud;
    input.has_normals = has_normals;
    input.has_sensor_origin = true; // the frame's origin unless the caller knows better
    input.sensor_origin = sensor_origin ? *sensor_origin : Eigen::Vector3f::Zero();
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory for " + std::to_string(msg.fields.size()) + " fields";
    return false;
  }
}

} // namespace pcl_consensus_ros
