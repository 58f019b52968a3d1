/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/packed_points.h>

#include "io/scalar.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <new>

namespace pcl_consensus {
namespace {

/** The scalar of a PointField datatype code (the module's one binary-scalar reader);
 * false when unknown. */
bool
datatypeScalar(std::uint8_t datatype, io::Scalar& scalar)
{
  static const io::Scalar kByCode[9]
    = {io::Scalar::Int8,   io::Scalar::Int8,    io::Scalar::UInt8,
       io::Scalar::Int16,  io::Scalar::UInt16,  io::Scalar::Int32,
       io::Scalar::UInt32, io::Scalar::Float32, io::Scalar::Float64};
  if (datatype < 1 || datatype > 8)
    return false;
  scalar = kByCode[datatype];
  return true;
}

/** A field we read: its offset and scalar type. */
struct FieldReader
{
  std::size_t offset = 0;
  io::Scalar scalar = io::Scalar::Float32;
  bool present = false;

  /** The value at \a point (little-endian, checked in bounds by the caller); exact for
   * float32 and every integer type of a PointField. */
  float read(const std::uint8_t* point) const
  {
    return static_cast<float>(io::loadReal(point + offset, scalar, false));
  }
};

} // namespace

bool
unpackPointNormals(const PackedPoints& in, std::size_t max_points,
                   const std::string& max_points_name,
                   pcl::PointCloud<pcl::PointNormal>& out, bool& has_normals,
                   std::string& error)
{
  if (in.is_bigendian) {
    error = "big-endian PointCloud2 (is_bigendian set) is not supported";
    return false;
  }
  // Every field is checked, also the ones we skip: a datatype or extent outside the
  // point means the sender's layout is not what it says.
  FieldReader fields[6];
  static const char* const names[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (const PackedPointField& f : in.fields) {
    io::Scalar scalar;
    if (!datatypeScalar(f.datatype, scalar)) {
      error = "field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype);
      return false;
    }
    const std::uint64_t count = f.count == 0 ? 1 : f.count; // PCL reads count 0 as 1
    const std::uint64_t size = io::scalarSize(scalar);
    const std::uint64_t end = std::uint64_t(f.offset) + count * size;
    if (end > in.point_step) {
      error = "field '" + f.name + "' (offset " + std::to_string(f.offset) + ", "
              + std::to_string(count * size) + " bytes) does not fit in point_step "
              + std::to_string(in.point_step);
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
  const bool normals = fields[3].present && fields[4].present && fields[5].present;

  // 32-bit factors: the 64-bit products cannot overflow, but the point count must fit
  // the pipeline's 32-bit vertex indices (and a 32-bit size_t).
  const std::uint64_t points = std::uint64_t(in.width) * in.height;
  const std::uint64_t row_bytes = std::uint64_t(in.width) * in.point_step;
  const std::uint64_t data_bytes = std::uint64_t(in.row_step) * in.height;
  if (points > std::numeric_limits<std::uint32_t>::max()) {
    error = "width × height (" + std::to_string(in.width) + " × "
            + std::to_string(in.height) + ") overflows 32-bit point indices";
    return false;
  }
  if (in.row_step < row_bytes) {
    error = "row_step " + std::to_string(in.row_step) + " is smaller than width × "
            + "point_step = " + std::to_string(row_bytes);
    return false;
  }
  if (data_bytes != in.size || (in.size != 0 && in.data == nullptr)) {
    error = "data holds " + std::to_string(in.size)
            + " bytes, row_step × height = " + std::to_string(data_bytes);
    return false;
  }
  if (points < 3) {
    error = "the cloud has " + std::to_string(points) + " points (3 needed)";
    return false;
  }
  if (max_points != 0 && points > max_points) {
    error = "the cloud has " + std::to_string(points) + " points, more than "
            + max_points_name + " = " + std::to_string(max_points);
    return false;
  }

  try {
    pcl::PointCloud<pcl::PointNormal> cloud;
    cloud.resize(static_cast<std::size_t>(points));
    cloud.width = in.width;
    cloud.height = in.height;
    std::size_t finite = 0;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint32_t row = 0; row < in.height; ++row) {
      const std::uint8_t* base = in.data + std::size_t(row) * in.row_step;
      for (std::uint32_t col = 0; col < in.width; ++col) {
        const std::uint8_t* p = base + std::size_t(col) * in.point_step;
        pcl::PointNormal& q = cloud[std::size_t(row) * in.width + col];
        q.x = fields[0].read(p);
        q.y = fields[1].read(p);
        q.z = fields[2].read(p);
        if (normals) {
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
    cloud.is_dense = finite == points;
    out.swap(cloud);
    has_normals = normals;
    return true;
  } catch (const std::bad_alloc&) {
    error = "out of memory for " + std::to_string(points) + " points";
    return false;
  }
}

} // namespace pcl_consensus
