/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/point_cloud2.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>

namespace pcl_consensus_ros {
namespace {

using sensor_msgs::PointField;

/** Bytes of a PointField datatype, 0 when unknown. */
std::size_t
datatypeSize(std::uint8_t datatype)
{
  switch (datatype) {
    case PointField::INT8:
    case PointField::UINT8:
      return 1;
    case PointField::INT16:
    case PointField::UINT16:
      return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32:
      return 4;
    case PointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

/** A field we read: its offset and datatype (datatype 0 = absent). */
struct FieldReader
{
  std::size_t offset = 0;
  std::uint8_t datatype = 0;

  bool present() const { return datatype != 0; }

  /** The value at \a point (little-endian, checked in bounds by the caller). */
  float read(const std::uint8_t* point) const
  {
    const std::uint8_t* p = point + offset;
    switch (datatype) {
      case PointField::INT8: {
        std::int8_t v;
        std::memcpy(&v, p, 1);
        return v;
      }
      case PointField::UINT8:
        return *p;
      case PointField::INT16: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case PointField::UINT16: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case PointField::INT32: {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        return static_cast<float>(v);
      }
      case PointField::UINT32: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return static_cast<float>(v);
      }
      case PointField::FLOAT32: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
      default: {
        double v;
        std::memcpy(&v, p, 8);
        return static_cast<float>(v);
      }
    }
  }
};

} // namespace

bool
fromPointCloud2(const sensor_msgs::PointCloud2& msg, std::size_t max_points,
                const Eigen::Vector3f* sensor_origin, pcl_consensus::PipelineInput& input,
                std::string& error)
{
  if (msg.is_bigendian) {
    error = "big-endian PointCloud2 (is_bigendian set) is not supported";
    return false;
  }
  // Every field is checked, also the ones we skip: a datatype or extent outside the
  // point means the sender's layout is not what it says.
  FieldReader fields[6];
  static const char* const names[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (const PointField& f : msg.fields) {
    const std::size_t size = datatypeSize(f.datatype);
    if (size == 0) {
      error = "field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype);
      return false;
    }
    const std::uint64_t count = f.count == 0 ? 1 : f.count; // PCL reads count 0 as 1
    const std::uint64_t end = std::uint64_t(f.offset) + count * size;
    if (end > msg.point_step) {
      error = "field '" + f.name + "' (offset " + std::to_string(f.offset) + ", "
              + std::to_string(count * size) + " bytes) does not fit in point_step "
              + std::to_string(msg.point_step);
      return false;
    }
    for (int i = 0; i < 6; ++i)
      if (f.name == names[i]) {
        fields[i].offset = f.offset;
        fields[i].datatype = f.datatype;
      }
  }
  for (int i = 0; i < 3; ++i)
    if (!fields[i].present()) {
      error = std::string("no '") + names[i] + "' field (x, y and z are required)";
      return false;
    }
  const bool has_normals
    = fields[3].present() && fields[4].present() && fields[5].present();

  // 32-bit factors: the 64-bit products cannot overflow, but the point count must fit
  // the pipeline's 32-bit vertex indices (and a 32-bit size_t).
  const std::uint64_t points = std::uint64_t(msg.width) * msg.height;
  const std::uint64_t row_bytes = std::uint64_t(msg.width) * msg.point_step;
  const std::uint64_t data_bytes = std::uint64_t(msg.row_step) * msg.height;
  if (points > std::numeric_limits<std::uint32_t>::max()) {
    error = "width × height (" + std::to_string(msg.width) + " × "
            + std::to_string(msg.height) + ") overflows 32-bit point indices";
    return false;
  }
  if (msg.row_step < row_bytes) {
    error = "row_step " + std::to_string(msg.row_step) + " is smaller than width × "
            + "point_step = " + std::to_string(row_bytes);
    return false;
  }
  if (data_bytes != msg.data.size()) {
    error = "data holds " + std::to_string(msg.data.size())
            + " bytes, row_step × height = " + std::to_string(data_bytes);
    return false;
  }
  if (points < 3) {
    error = "the cloud has " + std::to_string(points) + " points (3 needed)";
    return false;
  }
  if (max_points != 0 && points > max_points) {
    error = "the cloud has " + std::to_string(points)
            + " points, more than ~max_points = " + std::to_string(max_points);
    return false;
  }

  try {
    pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
    cloud->resize(static_cast<std::size_t>(points));
    cloud->width = msg.width;
    cloud->height = msg.height;
    std::size_t finite = 0;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint32_t row = 0; row < msg.height; ++row) {
      const std::uint8_t* base = msg.data.data() + std::size_t(row) * msg.row_step;
      for (std::uint32_t col = 0; col < msg.width; ++col) {
        const std::uint8_t* p = base + std::size_t(col) * msg.point_step;
        pcl::PointNormal& q = (*cloud)[std::size_t(row) * msg.width + col];
        q.x = fields[0].read(p);
        q.y = fields[1].read(p);
        q.z = fields[2].read(p);
        if (has_normals) {
          q.normal_x = fields[3].read(p);
          q.normal_y = fields[4].read(p);
          q.normal_z = fields[5].read(p);
        } else
          q.normal_x = q.normal_y = q.normal_z = nan;
        q.curvature = 0.0f;
        if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z))
          ++finite;
      }
    }
    if (finite < 3) {
      error = finite == 0
                ? "all " + std::to_string(points) + " points are NaN or infinite"
                : "only " + std::to_string(finite) + " of " + std::to_string(points)
                    + " points are finite (3 needed)";
      return false;
    }
    cloud->is_dense = finite == points;
    input.cloud = cloud;
    input.has_normals = has_normals;
    input.has_sensor_origin = true; // the frame's origin unless the caller knows better
    input.sensor_origin = sensor_origin ? *sensor_origin : Eigen::Vector3f::Zero();
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory for " + std::to_string(points) + " points";
    return false;
  }
}

} // namespace pcl_consensus_ros
