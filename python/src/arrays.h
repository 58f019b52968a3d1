/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * NumPy in and out (docs/python.md): point arrays into pcl::PointCloud<pcl::PointNormal>
 * and index/value vectors out as arrays that own them (no copy).
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace python {

namespace py = pybind11;

/** \brief A float32/float64 array of shape (N, 3) or (H, W, 3), any strides, checked
 * with the GIL held; its values are read later (possibly without the GIL) by
 * copyInto(). Holds a reference to the array, so the memory stays valid. */
struct PointArray
{
  py::array array; ///< the checked array (keeps it alive)
  const char* data = nullptr;
  bool is_double = false;
  std::size_t rows = 0; ///< N, or H
  std::size_t cols = 1; ///< 1, or W
  std::ptrdiff_t stride[3]
    = {0, 0, 0}; ///< bytes per step of each axis (1 unused for N×3)
  bool organized = false;

  std::size_t size() const { return rows * cols; }
};

/** \brief Checks \a object (what: "points", "normals") as a point array: TypeError when
 * it is not a real floating array (lists and tuples are converted first), ValueError for
 * a wrong shape. O(1) for an array (no copy). */
PointArray checkPointArray(const py::handle& object, const char* what);

/** \brief Copies \a points (and \a normals when not null: same shape) into \a cloud
 * (width × height for organized input), reading the arrays through their strides: one
 * pass, no intermediate copy. Without normals the normal fields are NaN. Needs no GIL. */
void copyInto(const PointArray& points, const PointArray* normals,
              pcl::PointCloud<pcl::PointNormal>& cloud);

/** \brief A NumPy array that owns \a values (moved, no copy), of shape \a shape. */
template <typename T>
py::array_t<T>
ownedArray(std::vector<T>&& values, const std::vector<py::ssize_t>& shape)
{
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free_when_done(owned,
                             [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

/** \brief Triangles as an int32 (F, 3) array, each index mapped through \a map when not
 * null (mesh vertex -> input point). */
std::vector<std::int32_t> faceIndices(const Triangles& triangles,
                                      const std::vector<std::uint32_t>* map);

/** \brief An integer (F, 3) array (any integer dtype, any strides) as triangles; each
 * index checked in [0, \a points) (ValueError naming \a what otherwise). */
Triangles toTriangles(const py::handle& object, std::size_t points, const char* what);

} // namespace python
} // namespace pcl_consensus
