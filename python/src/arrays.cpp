/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "arrays.h"

#include <cstddef>
#include <limits>

namespace pcl_consensus {
namespace python {

namespace {

std::string
shapeText(const py::array& a)
{
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i)
    s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

template <typename T>
void
copyTyped(const PointArray& a, std::size_t offset, float* out, std::size_t out_stride)
{
  // Element (r, c, k) of an organized array, or (r, k) of an N×3 one.
  const std::ptrdiff_t s0 = a.stride[0], s1 = a.stride[1], s2 = a.stride[2];
  std::size_t i = 0;
  for (std::size_t r = 0; r < a.rows; ++r)
    for (std::size_t c = 0; c < a.cols; ++c, ++i) {
      const char* p = a.data + static_cast<std::ptrdiff_t>(r) * s0
                      + static_cast<std::ptrdiff_t>(c) * s1;
      float* o = out + i * out_stride + offset;
      o[0] = static_cast<float>(*reinterpret_cast<const T*>(p));
      o[1] = static_cast<float>(*reinterpret_cast<const T*>(p + s2));
      o[2] = static_cast<float>(*reinterpret_cast<const T*>(p + 2 * s2));
    }
}

void
copyArray(const PointArray& a, std::size_t offset, float* out, std::size_t out_stride)
{
  if (a.is_double)
    copyTyped<double>(a, offset, out, out_stride);
  else
    copyTyped<float>(a, offset, out, out_stride);
}

} // namespace

PointArray
checkPointArray(const py::handle& object, const char* what)
{
  py::array array;
  if (py::isinstance<py::array>(object))
    array = py::reinterpret_borrow<py::array>(object);
  else if (py::isinstance<py::list>(object) || py::isinstance<py::tuple>(object))
    array = py::array_t<double, py::array::forcecast>::ensure(object);
  if (!array)
    throw py::type_error(std::string(what)
                         + " must be a NumPy array of shape (N, 3) or "
                           "(H, W, 3), got "
                         + std::string(py::str(py::type::of(object))));
  const py::dtype dt = array.dtype();
  if (dt.kind() != 'f' || (dt.itemsize() != 4 && dt.itemsize() != 8))
    throw py::type_error(std::string(what) + " must be float32 or float64, got "
                         + std::string(py::str(static_cast<const py::handle&>(dt))));
  PointArray a;
  a.array = array;
  a.is_double = dt.itemsize() == 8;
  a.data = static_cast<const char*>(array.data());
  if (array.ndim() == 2 && array.shape(1) == 3) {
    a.rows = static_cast<std::size_t>(array.shape(0));
    a.cols = 1;
    a.stride[0] = array.strides(0);
    a.stride[1] = 0;
    a.stride[2] = array.strides(1);
  } else if (array.ndim() == 3 && array.shape(2) == 3) {
    a.rows = static_cast<std::size_t>(array.shape(0));
    a.cols = static_cast<std::size_t>(array.shape(1));
    a.stride[0] = array.strides(0);
    a.stride[1] = array.strides(1);
    a.stride[2] = array.strides(2);
    a.organized = true;
  } else {
    throw py::value_error(std::string(what) + " must have shape (N, 3) or (H, W, 3), got "
                          + shapeText(array));
  }
  if (a.size() > std::numeric_limits<std::uint32_t>::max() - 1u)
    throw py::value_error(std::string(what) + ": too many points ("
                          + std::to_string(a.size()) + ", at most 2^32 - 2)");
  return a;
}

void
copyInto(const PointArray& points, const PointArray* normals,
         pcl::PointCloud<pcl::PointNormal>& cloud)
{
  cloud.resize(points.size());
  cloud.width
    = static_cast<std::uint32_t>(points.organized ? points.cols : points.size());
  cloud.height = static_cast<std::uint32_t>(points.organized ? points.rows : 1);
  cloud.is_dense = false;
  constexpr std::size_t stride = sizeof(pcl::PointNormal) / sizeof(float);
  float* base = reinterpret_cast<float*>(cloud.points.data());
  copyArray(points, 0, base, stride);
  if (normals) {
    copyArray(*normals, offsetof(pcl::PointNormal, data_n) / sizeof(float), base, stride);
  } else {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (pcl::PointNormal& p : cloud.points)
      p.normal_x = p.normal_y = p.normal_z = nan;
  }
  for (pcl::PointNormal& p : cloud.points) {
    p.data[3] = 1.0f;
    p.data_n[3] = 0.0f;
    p.curvature = 0.0f;
  }
}

std::vector<std::int32_t>
faceIndices(const Triangles& triangles, const std::vector<std::uint32_t>* map)
{
  std::vector<std::int32_t> out(triangles.size() * 3);
  std::size_t i = 0;
  for (const Triangle& t : triangles)
    for (const VertexIndex v : t.v)
      out[i++] = static_cast<std::int32_t>(map ? (*map)[v] : v);
  return out;
}

Triangles
toTriangles(const py::handle& object, std::size_t points, const char* what)
{
  const py::array array = py::array::ensure(object);
  if (!array || (array.dtype().kind() != 'i' && array.dtype().kind() != 'u'))
    throw py::type_error(std::string(what) + " must be an integer array of shape (F, 3)");
  if (array.ndim() != 2 || array.shape(1) != 3)
    throw py::value_error(std::string(what) + " must have shape (F, 3), got "
                          + shapeText(array));
  const auto ints = py::array_t<std::int64_t, py::array::forcecast>::ensure(array);
  const auto view = ints.unchecked<2>();
  Triangles out(static_cast<std::size_t>(view.shape(0)));
  for (py::ssize_t f = 0; f < view.shape(0); ++f)
    for (py::ssize_t k = 0; k < 3; ++k) {
      const std::int64_t v = view(f, k);
      if (v < 0 || static_cast<std::uint64_t>(v) >= points)
        throw py::value_error(std::string(what) + ": index " + std::to_string(v)
                              + " of face " + std::to_string(f) + " is not a point (0.."
                              + std::to_string(points) + ")");
      out[static_cast<std::size_t>(f)].v[k] = static_cast<VertexIndex>(v);
    }
  return out;
}

} // namespace python
} // namespace pcl_consensus
