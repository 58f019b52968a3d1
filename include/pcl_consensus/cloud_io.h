/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/PolygonMesh.h>
#include <pcl/Vertices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <atomic>
#include <cstddef>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief File formats of readCloud(), readMeshFile() and writeMesh(), chosen by the file
 * name's extension (case-insensitive). */
enum class FileFormat
{
  Unknown, ///< an extension none of the others has
  Pcd,     ///< .pcd (PCL; read only)
  Ply,     ///< .ply (read and write)
  Xyz,     ///< .xyz or .pwn: one point per line, `x y z [nx ny nz]` (read only)
  Obj,     ///< .obj (read and write)
  Off,     ///< .off (read and write; also COFF/NOFF/CNOFF headers)
  Vtk      ///< .vtk, legacy POLYDATA (read and write)
};

/** \brief The format named by \a path's extension, FileFormat::Unknown otherwise.
 * \param[in] path a file name
 * \return the format of its extension (case-insensitive) */
FileFormat fileFormatFromPath(const std::string& path);

/** \brief What readCloud() found. */
struct CloudReadInfo
{
  FileFormat format = FileFormat::Unknown; ///< the format read (from the extension)
  std::size_t points_in_file = 0;          ///< points (or mesh vertices) the file holds
  /** Points dropped because a coordinate is NaN or infinite (e.g. an organized Kinect
   * frame's invalid pixels). The cloud keeps the others in file order. */
  std::size_t dropped_non_finite = 0;
  bool has_normals = false; ///< the file has normal fields (normal_x.. / nx ny nz)
  /** Of the kept points, those whose normal is non-finite or zero (0 without normals). */
  std::size_t invalid_normals = 0;
  bool organized = false; ///< the file's cloud was organized (height > 1)
  /** The sensor position when the file has one: a PCD whose VIEWPOINT is not PCL's
   * default 0 0 0 1 0 0 0 (a rotation alone: the sensor at the origin), or any organized
   * cloud (a depth image, seen from its origin). */
  bool has_sensor_origin = false;
  /// That position, when has_sensor_origin
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();
  std::string error; ///< why reading failed; empty on success
};

/** \brief Reads a point cloud from \a path: PCD, PLY, XYZ/PWN, or the vertices of an
 * OBJ/OFF/VTK mesh (faces are ignored).
 *
 * Output vertex order: the file's point order with the dropped points removed (a point is
 * dropped when x, y or z is NaN/Inf); the cloud is unorganized (height 1) and dense.
 * With \a keep_non_finite every point is kept, in file order, and an organized file
 * stays organized (width × height, not dense): MeshingPipeline drops the invalid points
 * itself and keeps the lattice (info.dropped_non_finite still counts them).
 * With \a polygons, a mesh file's faces are returned too (indices into the file's
 * vertices, i.e. into \a cloud only with \a keep_non_finite; checked in range), empty
 * for point formats.
 * Normals are copied when the file has them (PLY `nx ny nz` or `normal_x..`, PCD
 * `normal_x..`, XYZ/PWN six columns, NOFF, VTK POINT_DATA NORMALS), else set to NaN; they
 * are not normalised or checked here (see info.invalid_normals). XYZ/PWN: blank lines and
 * lines starting with
 * `#` are skipped; every other line must have the column count of the first (3 or 6).
 *
 * \param[in] path the file; its extension picks the reader
 * \param[out] cloud the points (replaced)
 * \param[out] info what the file held, and the error on failure
 * \param[in] keep_non_finite keep every point and the organization (default false)
 * \param[out] polygons a mesh file's faces; may be null (default)
 * \return true on success; false, with info.error set (one line naming the file and the
 * problem) and \a cloud empty, when the file cannot be read, has an unknown extension or
 * holds no point. Never throws. Cost: the file is read into memory once and parsed in one
 * pass.
 *
 * The readers are this module's own (src/io/), not PCL's or VTK's: every count a header
 * claims is checked against the bytes really there before anything is allocated, and
 * any malformed input gives an error, never a crash (fuzzed: fuzz/fuzz_cloud_io).
 * Supported: PLY ascii / binary little- and big-endian with any scalar types; PCD
 * ascii / binary / binary_compressed; legacy VTK POLYDATA ASCII / BINARY (classic and
 * 5.1 cell layouts).
 */
bool readCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
               CloudReadInfo& info, bool keep_non_finite = false,
               std::vector<pcl::Vertices>* polygons = nullptr);

/** \brief Reads a triangle mesh (PLY, OBJ, OFF, VTK): vertex positions and polygons (any
 * size; the caller fans them; VTK triangle strips come as triangles). Vertex normals are
 * not read.
 * \param[in] path the mesh file; its extension picks the reader
 * \param[out] positions the vertex positions, in file order (replaced)
 * \param[out] polygons the faces, indices into \a positions
 * \param[out] error the reason on failure
 * \return true on success; false with \a error set (one line) and both outputs empty when
 * the file cannot be read or a face index is out of range. Never throws. Same readers as
 * readCloud().
 */
bool readMeshFile(const std::string& path, std::vector<Eigen::Vector3f>& positions,
                  std::vector<pcl::Vertices>& polygons, std::string& error);

/** \brief readMeshFile() that also returns the vertex normals: one per position when the
 * file has them (PLY nx ny nz / normal_x.., NOFF, VTK POINT_DATA NORMALS), else empty.
 * \param[in] path the mesh file; its extension picks the reader
 * \param[out] positions the vertex positions, in file order (replaced)
 * \param[out] normals one normal per position, or empty
 * \param[out] polygons the faces, indices into \a positions
 * \param[out] error the reason on failure
 * \return true on success; false with \a error set and the outputs empty */
bool readMeshFile(const std::string& path, std::vector<Eigen::Vector3f>& positions,
                  std::vector<Eigen::Vector3f>& normals,
                  std::vector<pcl::Vertices>& polygons, std::string& error);

/** \brief Options of writeMesh(). */
struct MeshWriteOptions
{
  /** PLY only: ASCII instead of binary little-endian (default false: binary). */
  bool ascii = false;
  /** Write the vertex normals (PLY nx ny nz, OBJ vn, VTK NORMALS). Default true. */
  bool normals = true;
  /** One value per face, or nullptr (default). PLY: `property float <face_value_name>`;
   * VTK: a CELL_DATA scalar; OBJ and OFF cannot store it. */
  const std::vector<float>* face_values = nullptr;
  /// PLY property name of face_values (default "quality")
  std::string face_value_name = "quality";
  /** With face_values: also write per-face colours from the values, red = 0 → blue = 1
   * (valueToColor()). PLY `red green blue` face properties, OFF per-face RGB, VTK
   * COLOR_SCALARS; OBJ has no face colours. Default false. */
  bool face_colors = false;
  /** Checked at every 8 MB chunk and before the file replaces \a path: when true, the
   * write stops, \a path is left as it was and the error is "cancelled ...". Default
   * none (e.g. a flag a SIGINT handler sets). */
  const std::atomic<bool>* cancel = nullptr;
};

/** \brief Writes the mesh (\a cloud's points, \a triangles indexing them) to \a path in
 * the format of its extension: PLY (own writer, since PCL's has no face properties),
 * OBJ, OFF or legacy ASCII VTK. Every point is written, used or not, so vertex i of the
 * file is point i of \a cloud.
 * \param[in] path the file written (replaced only when complete)
 * \param[in] cloud the vertices and their normals
 * \param[in] triangles the faces, indices into \a cloud
 * \param[in] options format details, face values and cancellation
 * \param[out] error the reason on failure
 * \return true on success; false with \a error set (file and problem) on an unknown
 * extension, a face index out of range, a face_values size mismatch or an I/O failure.
 * Never throws. Cost: one buffered pass, ~50 MB/s ASCII and disk speed binary. Text
 * formats write 0 for a non-finite normal component (binary PLY keeps NaN).
 */
bool writeMesh(const std::string& path, const pcl::PointCloud<pcl::PointNormal>& cloud,
               const Triangles& triangles, const MeshWriteOptions& options,
               std::string& error);

/** \brief The colour of \a value in [0, 1] (clamped; NaN gives grey): hue from red (0)
 * through yellow, green and cyan to blue (1), full saturation.
 * \param[in] value the value, in [0, 1]
 * \param[out] rgb red, green and blue, 0–255 */
void valueToColor(float value, unsigned char rgb[3]);

} // namespace pcl_consensus
