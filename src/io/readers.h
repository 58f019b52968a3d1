/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (not installed): the file readers behind readCloud() and readMeshFile()
 * (cloud_io.h). Each parses a whole file held in memory, checks every count against the
 * bytes that are really there before it allocates or reads, and answers with a filled
 * RawCloud or a one-line error naming the file. They are ours rather than PCL's or VTK's
 * because those trust their headers (a corrupt count allocates gigabytes, a malformed
 * file crashes them), and an input loader must survive anything (fuzz/fuzz_cloud_io).
 */
#pragma once

#include <pcl/Vertices.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace io {

/** \brief What a reader found: points in file order, optional normals and faces. */
struct RawCloud
{
  std::vector<Eigen::Vector3f> positions;
  /** One per position when the file has normals, else empty. */
  std::vector<Eigen::Vector3f> normals;
  /** The faces (any size), filled only when the reader is asked for them. Indices are
   * as in the file: readMeshFile() checks they are in range. */
  std::vector<pcl::Vertices> polygons;
  /** Rows of an organized cloud (a PCD with HEIGHT > 1), else 1. */
  std::uint32_t height = 1;
  /** A PCD's VIEWPOINT translation (zero otherwise). */
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  /** A PCD's VIEWPOINT differs from PCL's default 0 0 0 1 0 0 0: a sensor pose was
   * recorded (at the origin when only the rotation differs). */
  bool viewpoint_given = false;

  /** Appends the point v[0..2] and, when \a with_normal, its normal v[3..5]. */
  void add(const float v[6], bool with_normal)
  {
    positions.emplace_back(v[0], v[1], v[2]);
    if (with_normal)
      normals.emplace_back(v[3], v[4], v[5]);
  }
};

/** PLY: ascii, binary_little_endian and binary_big_endian 1.0; every PLY scalar type.
 * Vertex x y z and, when all three exist, nx ny nz (or normal_x normal_y normal_z); face
 * lists named vertex_indices or vertex_index; other elements and properties are skipped.
 * Cost: one pass; binary vertex data without lists is read with a fixed stride. */
bool readPly(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
             std::string& error);

/** PCD v0.5–0.7: ascii, binary and binary_compressed (LZF, field-major) data; fields of
 * type F (4, 8 bytes), I and U (1, 2, 4, 8 bytes), any COUNT; x y z and normal_x normal_y
 * normal_z are read (the first value of a COUNT > 1 field), WIDTH × HEIGHT must equal
 * POINTS. Binary data is in the little-endian order PCL writes on every platform we
 * build for. Cost: one pass (+ one decompression). */
bool readPcd(const std::string& path, const std::string& bytes, RawCloud& out,
             std::string& error);

/** Legacy VTK (versions 1.0–5.1), DATASET POLYDATA, ASCII or BINARY (big-endian): POINTS,
 * POLYGONS and TRIANGLE_STRIPS (split into triangles) in the classic `n size` layout or
 * 5.1's OFFSETS/CONNECTIVITY, POINT_DATA NORMALS; VERTICES, LINES and the other
 * attributes (SCALARS, COLOR_SCALARS, VECTORS, TEXTURE_COORDINATES, TENSORS, FIELD) are
 * skipped. Cost: one pass. */
bool readVtk(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
             std::string& error);

/** Decodes an LZF stream (liblzf's format, used by PCD binary_compressed) of \a in_size
 * bytes into exactly \a out_size bytes; false for a malformed stream (a back-reference
 * before the start, a run past either end) or another decoded length. O(out_size). */
bool lzfDecode(const unsigned char* in, std::size_t in_size, unsigned char* out,
               std::size_t out_size);

/** XYZ / PWN: `x y z [nx ny nz]` per line; blank lines and `#` lines skipped; every other
 * line has the column count (3 or 6) of the first. */
bool readXyz(const std::string& path, const std::string& bytes, RawCloud& out,
             std::string& error);

/** Wavefront OBJ: `v` lines and, with \a faces, `f` lines (`a/b/c` corners; negative
 * indices count back from the last vertex). */
bool readObj(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
             std::string& error);

/** OFF with optional C / N / ST prefixes (colours and texture coordinates skipped,
 * NOFF normals read); values may wrap across lines, `#` comments allowed. */
bool readOff(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
             std::string& error);

} // namespace io
} // namespace pcl_consensus
