/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/point_cloud2.h>

#include "io/scalar.h" // internal: src/io/scalar.h

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>

namespace pcl_consensus_ros {
namespace {

using sensor_msgs::PointField;

/** The scalar of a PointField datatype (the module's one binary-scalar reader,
 * src/io/scalar.h); false when unknown. */
bool
datatypeScalar(std::uint8_t datatype, pcl_consensus::io::Scalar& scalar)
{
  using pcl_consensus::io::Scalar;
  switch (datatype) {
    case PointField::INT8:
      scalar = Scalar::Int8;
      return true;
    case PointField::UINT8:
      scalar = Scalar::UInt8;
      return true;
    case PointField::INT16:
      scalar = Scalar::Int16;
      return true;
    case PointField::UINT16:
      scalar = Scalar::UInt16;
      return true;
    case PointField::INT32:
      scalar = Scalar::Int32;
      return true;
    case PointField::UINT32:
      scalar = Scalar::UInt32;
      return true;
    case PointField::FLOAT32:
      scalar = Scalar::Float32;
      return true;
    case PointField::FLOAT64:
      scalar = Scalar::Float64;
      return true;
    default:
      return false;
  }
}

/** A field we read: its offset and scalar type. */
struct FieldReader
{
  std::size_t offset = 0;
  pcl_consensus::io::Scalar scalar = pcl_consensus::io::Scalar::Float32;
  bool present = false;

  /** The value at \a point (little-endian, checked in bounds by the caller); exact for
   * float32 and every integer type of a PointField. */
  float read(const std::uint8_t* point) const
  {
    return static_cast<float>(pcl_consensus::io::loadReal(point + offset, scalar, false));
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
    pcl_consensus::io::Scalar scalar;
    if (!datatypeScalar(f.datatype, scalar)) {
      error = "field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype);
      return false;
    }
    const std::uint64_t count = f.count == 0 ? 1 : f.count; // PCL reads count 0 as 1
    const std::uint64_t size = pcl_consensus::io::scalarSize(scalar);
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
        fields[i].scalar = scalar;
        fields[i].present = true;
      }
  }
  for (int i = 0; i < 3; ++i)
    if (!fields[i].present) {
      error = std::string("no '") + names[i] + "' field (x, y and z are required)";
      return false;
    }
  const bool has_normals = fields[3].present && fields[4].present && fields[5].present;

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
