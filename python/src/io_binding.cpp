/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Files and the report: read_cloud, read_mesh, write_mesh (cloud_io.h, the library's own
 * checked readers and atomic writer) and mesh_report (mesh_report.h).
 */
#include "arrays.h"
#include "bindings.h"

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mesh_report.h>

#include <limits>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace python {

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

/** Positions or normals of \a cloud as float32 (N, 3), or (H, W, 3) when organized. */
py::array_t<float>
cloudArray(const Cloud& cloud, bool normals)
{
  std::vector<float> out(cloud.size() * 3);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const pcl::PointNormal& p = cloud[i];
    out[3 * i] = normals ? p.normal_x : p.x;
    out[3 * i + 1] = normals ? p.normal_y : p.y;
    out[3 * i + 2] = normals ? p.normal_z : p.z;
  }
  if (cloud.height > 1)
    return ownedArray(std::move(out), {static_cast<py::ssize_t>(cloud.height),
                                       static_cast<py::ssize_t>(cloud.width), 3});
  return ownedArray(std::move(out), {static_cast<py::ssize_t>(cloud.size()), 3});
}

/** Polygons fanned into triangles (v0, vi, vi+1), as the report and meshcheck do. */
Triangles
fanned(const std::vector<pcl::Vertices>& polygons)
{
  Triangles out;
  for (const pcl::Vertices& p : polygons)
    for (std::size_t i = 1; i + 1 < p.vertices.size(); ++i)
      out.emplace_back(p.vertices[0], p.vertices[i], p.vertices[i + 1]);
  return out;
}

py::array_t<std::int32_t>
facesArray(const Triangles& triangles)
{
  std::vector<std::int32_t> f = faceIndices(triangles, nullptr);
  const auto n = static_cast<py::ssize_t>(f.size() / 3);
  return ownedArray(std::move(f), {n, 3});
}

} // namespace

void
bindIo(py::module_& m)
{
  m.def(
    "read_cloud",
    [](const std::string& path, bool keep_non_finite) {
      Cloud cloud;
      CloudReadInfo info;
      bool ok = false;
      {
        py::gil_scoped_release release;
        ok = readCloud(path, cloud, info, keep_non_finite);
      }
      if (!ok)
        throw py::value_error(info.error);
      py::dict d;
      d["points_in_file"] = info.points_in_file;
      d["dropped_non_finite"] = info.dropped_non_finite;
      d["has_normals"] = info.has_normals;
      d["invalid_normals"] = info.invalid_normals;
      d["organized"] = info.organized;
      d["sensor_origin"]
        = info.has_sensor_origin ? py::object(py::make_tuple(
            info.sensor_origin.x(), info.sensor_origin.y(), info.sensor_origin.z()))
                                 : py::object(py::none());
      return py::make_tuple(cloudArray(cloud, false),
                            info.has_normals ? py::object(cloudArray(cloud, true))
                                             : py::object(py::none()),
                            d);
    },
    py::arg("path"), py::arg("keep_non_finite") = false, R"doc(
Reads a point cloud (PCD, PLY, XYZ/PWN, or the vertices of an OBJ/OFF/VTK mesh) with the
library's checked readers: (points, normals or None, info). points and normals are
float32 (N, 3) in file order; with keep_non_finite every point is kept and an organized
file comes back (H, W, 3) with its NaN pixels (what pcl_consensus_mesh meshes). Raises
ValueError with the reader's one-line message.)doc");

  m.def(
    "read_mesh",
    [](const std::string& path) {
      std::vector<Eigen::Vector3f> positions;
      std::vector<pcl::Vertices> polygons;
      std::string error;
      bool ok = false;
      {
        py::gil_scoped_release release;
        ok = readMeshFile(path, positions, polygons, error);
      }
      if (!ok)
        throw py::value_error(error);
      std::vector<float> p(positions.size() * 3);
      for (std::size_t i = 0; i < positions.size(); ++i)
        for (int k = 0; k < 3; ++k)
          p[3 * i + k] = positions[i][k];
      return py::make_tuple(
        ownedArray(std::move(p), {static_cast<py::ssize_t>(positions.size()), 3}),
        facesArray(fanned(polygons)));
    },
    py::arg("path"), R"doc(
Reads a triangle mesh (PLY, OBJ, OFF, VTK): (vertices float32 (V, 3), faces int32
(F, 3)); polygons are fanned. Raises ValueError with the reader's message.)doc");

  m.def(
    "write_mesh",
    [](const std::string& path, const py::object& points, const py::object& faces,
       const py::object& normals, bool ascii) {
      const PointArray p = checkPointArray(points, "points");
      std::optional<PointArray> n;
      if (!normals.is_none())
        n = checkPointArray(normals, "normals");
      if (n && n->size() != p.size())
        throw py::value_error("normals must have the shape of points");
      Cloud cloud;
      copyInto(p, n ? &*n : nullptr, cloud);
      const Triangles tris = toTriangles(faces, cloud.size(), "faces");
      MeshWriteOptions wo;
      wo.ascii = ascii;
      wo.normals = n.has_value();
      std::string error;
      bool ok = false;
      {
        py::gil_scoped_release release;
        ok = writeMesh(path, cloud, tris, wo, error);
      }
      if (!ok)
        throw py::value_error(error);
    },
    py::arg("path"), py::arg("points"), py::arg("faces"), py::arg("normals") = py::none(),
    py::arg("ascii") = false, R"doc(
Writes a mesh (format by the extension: PLY binary or ascii, OBJ, OFF, VTK) atomically:
complete or not at all. Every point is written, used or not. ValueError on failure.)doc");

  m.def(
    "mesh_report",
    [](const py::object& points, const py::object& faces, const py::object& normals,
       bool intersections, bool roughness) {
      const PointArray p = checkPointArray(points, "points");
      std::optional<PointArray> n;
      if (!normals.is_none())
        n = checkPointArray(normals, "normals");
      if (n && n->size() != p.size())
        throw py::value_error("normals must have the shape of points");
      Cloud cloud;
      copyInto(p, n ? &*n : nullptr, cloud);
      cloud.width = static_cast<std::uint32_t>(cloud.size());
      cloud.height = 1;
      const Triangles tris = toTriangles(faces, cloud.size(), "faces");
      std::vector<pcl::Vertices> polygons(tris.size());
      for (std::size_t i = 0; i < tris.size(); ++i)
        polygons[i].vertices.assign(tris[i].v.begin(), tris[i].v.end());
      MeshReportOptions options;
      options.compute_intersections = intersections;
      options.compute_roughness = roughness;
      MeshReport report;
      {
        py::gil_scoped_release release;
        computeMeshReport(cloud, polygons, report, options);
      }
      return py::module_::import("json").attr("loads")(toJson(report, 0));
    },
    py::arg("points"), py::arg("faces"), py::arg("normals") = py::none(),
    py::arg("intersections") = true, py::arg("roughness") = true, R"doc(
The mesh report of any triangle mesh (the measures pcl_consensus_report prints, the
names meshcheck.py uses) as a dict: points, vertices_used, vertex_coverage, faces,
boundary_edges, nonmanifold_edges, nonmanifold_vertices, boundary_loops, components,
faces_intersecting (intersections=True; the costly part), quality {...}, roughness
{...} (roughness=True), ... normals (optional) give faces_agree_with_normals.)doc");
}

} // namespace python
} // namespace pcl_consensus
