/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/atomic_file.h>
#include <pcl_consensus/cloud_io.h>

#include "readers.h"
#include "scalar.h"
#include "text_cursor.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <sstream>

namespace pcl_consensus {

namespace {

const float kNoNormal = std::numeric_limits<float>::quiet_NaN();

std::string
lowerExtension(const std::string& path)
{
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return {};
  std::string ext = path.substr(dot + 1);
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

/** Face indices beyond the vertices (OBJ's negative ones, any corrupt file) are an
 * error naming the face. O(total face size). */
bool
checkFaceIndices(const std::string& path, const io::RawCloud& raw, std::string& error)
{
  for (std::size_t f = 0; f < raw.polygons.size(); ++f)
    for (const pcl::index_t v : raw.polygons[f].vertices)
      if (v < 0 || static_cast<std::size_t>(v) >= raw.positions.size()) {
        error = path + ": face " + std::to_string(f) + " index " + std::to_string(v)
                + " out of range";
        return false;
      }
  return true;
}

/** Reads \a path with the reader of \a format into \a raw (\a faces: also the faces). */
bool
readRaw(const std::string& path, FileFormat format, bool faces, io::RawCloud& raw,
        std::string& error)
{
  std::string bytes;
  if (!io::readWholeFile(path, bytes, error))
    return false;
  switch (format) {
    case FileFormat::Pcd:
      return io::readPcd(path, bytes, raw, error);
    case FileFormat::Ply:
      return io::readPly(path, bytes, faces, raw, error);
    case FileFormat::Xyz:
      return io::readXyz(path, bytes, raw, error);
    case FileFormat::Obj:
      return io::readObj(path, bytes, faces, raw, error);
    case FileFormat::Off:
      return io::readOff(path, bytes, faces, raw, error);
    case FileFormat::Vtk:
      return io::readVtk(path, bytes, faces, raw, error);
    default:
      return false;
  }
}

bool
readCloudImpl(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
              CloudReadInfo& info, bool keep_non_finite,
              std::vector<pcl::Vertices>* polygons)
{
  info.format = fileFormatFromPath(path);
  if (info.format == FileFormat::Unknown) {
    info.error = path
                 + ": unsupported input format (expected .pcd, .ply, .xyz, .pwn, .obj, "
                   ".off or .vtk)";
    return false;
  }
  io::RawCloud raw;
  const bool faces
    = polygons && info.format != FileFormat::Pcd && info.format != FileFormat::Xyz;
  if (!readRaw(path, info.format, faces, raw, info.error)
      || !checkFaceIndices(path, raw, info.error))
    return false;
  const std::vector<Eigen::Vector3f>& pos = raw.positions;
  const bool has_normals = !raw.normals.empty();
  info.organized = raw.height > 1;
  if (info.format == FileFormat::Pcd) {
    info.sensor_origin = raw.origin;
    info.has_sensor_origin = info.organized || raw.viewpoint_given;
  }
  info.points_in_file = pos.size();
  info.has_normals = has_normals;
  cloud.clear();
  cloud.reserve(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!pos[i].allFinite()) {
      ++info.dropped_non_finite;
      if (!keep_non_finite)
        continue;
    }
    pcl::PointNormal p;
    p.getVector3fMap() = pos[i];
    if (has_normals) {
      const Eigen::Vector3f& n = raw.normals[i];
      p.getNormalVector3fMap() = n;
      if (!n.allFinite() || n.squaredNorm() == 0.f)
        ++info.invalid_normals;
    } else
      p.normal_x = p.normal_y = p.normal_z = kNoNormal;
    p.curvature = 0.f;
    cloud.push_back(p);
  }
  const bool lattice
    = keep_non_finite && raw.height > 1 && cloud.size() % raw.height == 0;
  cloud.height = lattice ? raw.height : 1;
  cloud.width = static_cast<std::uint32_t>(cloud.size() / cloud.height);
  cloud.is_dense = !keep_non_finite || info.dropped_non_finite == 0;
  cloud.sensor_origin_.head<3>() = info.sensor_origin;
  cloud.sensor_origin_[3] = 0.f;
  if (info.dropped_non_finite == info.points_in_file) {
    info.error = path + ": no point with finite coordinates";
    return false;
  }
  if (polygons)
    polygons->swap(raw.polygons);
  return true;
}

// ---------------------------------------------------------------- writing
/** Appends numbers to a text buffer without locale or stream overhead. */
class TextOut
{
public:
  explicit TextOut(std::string& buffer) : buf_(buffer) {}
  TextOut& operator<<(float v)
  {
    char tmp[32];
    const std::to_chars_result r = std::to_chars(tmp, tmp + sizeof(tmp), v);
    buf_.append(tmp, r.ptr);
    return *this;
  }
  TextOut& operator<<(std::uint32_t v)
  {
    char tmp[16];
    const std::to_chars_result r = std::to_chars(tmp, tmp + sizeof(tmp), v);
    buf_.append(tmp, r.ptr);
    return *this;
  }
  TextOut& operator<<(int v) { return *this << static_cast<std::uint32_t>(v); }
  TextOut& operator<<(char c)
  {
    buf_.push_back(c);
    return *this;
  }
  TextOut& operator<<(const char* s)
  {
    buf_.append(s);
    return *this;
  }

private:
  std::string& buf_;
};

/** Text formats get 0 for a non-finite normal component: several readers (VTK's, some
 * OBJ loaders) reject "nan". Binary PLY keeps the NaN. */
float
textNormal(float v)
{
  return std::isfinite(v) ? v : 0.f;
}

template <typename T>
void
appendBinary(std::string& buf, const T& v)
{
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));
  buf.append(bytes, sizeof(T));
}

/** Writes \a buf to an AtomicFile in chunks, flushing every ~8 MB so memory stays
 * bounded; the target appears only at close(), complete. */
class ChunkedFile
{
public:
  ChunkedFile(const std::string& path, const std::atomic<bool>* cancel) :
    file_(path), cancel_(cancel)
  {
    buf_.reserve(kChunk + 4096);
  }

  bool isOpen() const { return file_.isOpen(); }
  const std::string& error() const { return file_.error(); }
  std::string& buffer() { return buf_; }
  void maybeFlush()
  {
    if (buf_.size() >= kChunk)
      flush();
  }
  void flush()
  {
    if (cancel_ && cancel_->load())
      file_.discard(); // commit() then fails, the target untouched
    if (!buf_.empty())
      file_.write(buf_.data(), buf_.size());
    buf_.clear();
  }
  bool close()
  {
    flush();
    return file_.commit(cancel_);
  }

private:
  static constexpr std::size_t kChunk = 8u << 20;
  AtomicFile file_;
  const std::atomic<bool>* cancel_;
  std::string buf_;
};

void
faceColor(const MeshWriteOptions& o, std::size_t f, unsigned char rgb[3])
{
  valueToColor((*o.face_values)[f], rgb);
}

void
writePly(ChunkedFile& file, const pcl::PointCloud<pcl::PointNormal>& cloud,
         const Triangles& tris, const MeshWriteOptions& o)
{
  std::string& b = file.buffer();
  const bool values = o.face_values != nullptr;
  const bool colors = values && o.face_colors;
  std::ostringstream h;
  h << "ply\nformat "
    << (o.ascii                    ? "ascii"
        : io::hostIsLittleEndian() ? "binary_little_endian"
                                   : "binary_big_endian")
    << " 1.0\ncomment pcl_consensus\nelement vertex " << cloud.size()
    << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (o.normals)
    h << "property float nx\nproperty float ny\nproperty float nz\n";
  h << "element face " << tris.size() << "\nproperty list uchar int vertex_indices\n";
  if (values)
    h << "property float " << o.face_value_name << '\n';
  if (colors)
    h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  h << "end_header\n";
  b += h.str();
  TextOut t(b);
  for (const pcl::PointNormal& p : cloud) {
    if (o.ascii) {
      t << p.x << ' ' << p.y << ' ' << p.z;
      if (o.normals)
        t << ' ' << textNormal(p.normal_x) << ' ' << textNormal(p.normal_y) << ' '
          << textNormal(p.normal_z);
      t << '\n';
    } else {
      appendBinary(b, p.x);
      appendBinary(b, p.y);
      appendBinary(b, p.z);
      if (o.normals) {
        appendBinary(b, p.normal_x);
        appendBinary(b, p.normal_y);
        appendBinary(b, p.normal_z);
      }
    }
    file.maybeFlush();
  }
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const Triangle& tri = tris[f];
    unsigned char rgb[3] = {0, 0, 0};
    if (colors)
      faceColor(o, f, rgb);
    if (o.ascii) {
      t << "3 " << tri.v[0] << ' ' << tri.v[1] << ' ' << tri.v[2];
      if (values)
        t << ' ' << (*o.face_values)[f];
      if (colors)
        t << ' ' << static_cast<std::uint32_t>(rgb[0]) << ' '
          << static_cast<std::uint32_t>(rgb[1]) << ' '
          << static_cast<std::uint32_t>(rgb[2]);
      t << '\n';
    } else {
      b.push_back(3);
      for (int k = 0; k < 3; ++k)
        appendBinary(b, static_cast<std::int32_t>(tri.v[k]));
      if (values)
        appendBinary(b, (*o.face_values)[f]);
      if (colors)
        b.append(reinterpret_cast<const char*>(rgb), 3);
    }
    file.maybeFlush();
  }
}

void
writeObj(ChunkedFile& file, const pcl::PointCloud<pcl::PointNormal>& cloud,
         const Triangles& tris, const MeshWriteOptions& o)
{
  std::string& b = file.buffer();
  TextOut t(b);
  t << "# pcl_consensus\n";
  for (const pcl::PointNormal& p : cloud) {
    t << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
    file.maybeFlush();
  }
  if (o.normals)
    for (const pcl::PointNormal& p : cloud) {
      t << "vn " << textNormal(p.normal_x) << ' ' << textNormal(p.normal_y) << ' '
        << textNormal(p.normal_z) << '\n';
      file.maybeFlush();
    }
  for (const Triangle& tri : tris) {
    t << 'f';
    for (int k = 0; k < 3; ++k) {
      t << ' ' << (tri.v[k] + 1);
      if (o.normals)
        t << "//" << (tri.v[k] + 1);
    }
    t << '\n';
    file.maybeFlush();
  }
}

void
writeOff(ChunkedFile& file, const pcl::PointCloud<pcl::PointNormal>& cloud,
         const Triangles& tris, const MeshWriteOptions& o)
{
  std::string& b = file.buffer();
  TextOut t(b);
  const bool colors = o.face_values && o.face_colors;
  t << "OFF\n"
    << static_cast<std::uint32_t>(cloud.size()) << ' '
    << static_cast<std::uint32_t>(tris.size()) << " 0\n";
  for (const pcl::PointNormal& p : cloud) {
    t << p.x << ' ' << p.y << ' ' << p.z << '\n';
    file.maybeFlush();
  }
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const Triangle& tri = tris[f];
    t << "3 " << tri.v[0] << ' ' << tri.v[1] << ' ' << tri.v[2];
    if (colors) {
      unsigned char rgb[3];
      faceColor(o, f, rgb);
      t << ' ' << static_cast<std::uint32_t>(rgb[0]) << ' '
        << static_cast<std::uint32_t>(rgb[1]) << ' '
        << static_cast<std::uint32_t>(rgb[2]);
    }
    t << '\n';
    file.maybeFlush();
  }
}

void
writeVtk(ChunkedFile& file, const pcl::PointCloud<pcl::PointNormal>& cloud,
         const Triangles& tris, const MeshWriteOptions& o)
{
  std::string& b = file.buffer();
  TextOut t(b);
  const auto n = static_cast<std::uint32_t>(cloud.size());
  const auto nf = static_cast<std::uint32_t>(tris.size());
  t << "# vtk DataFile Version 3.0\npcl_consensus mesh\nASCII\nDATASET POLYDATA\nPOINTS "
    << n << " float\n";
  for (const pcl::PointNormal& p : cloud) {
    t << p.x << ' ' << p.y << ' ' << p.z << '\n';
    file.maybeFlush();
  }
  t << "POLYGONS " << nf << ' ' << nf * 4 << '\n';
  for (const Triangle& tri : tris) {
    t << "3 " << tri.v[0] << ' ' << tri.v[1] << ' ' << tri.v[2] << '\n';
    file.maybeFlush();
  }
  if (o.normals) {
    t << "POINT_DATA " << n << "\nNORMALS normals float\n";
    for (const pcl::PointNormal& p : cloud) {
      t << textNormal(p.normal_x) << ' ' << textNormal(p.normal_y) << ' '
        << textNormal(p.normal_z) << '\n';
      file.maybeFlush();
    }
  }
  if (o.face_values) {
    t << "CELL_DATA " << nf << "\nSCALARS " << o.face_value_name.c_str()
      << " float 1\nLOOKUP_TABLE default\n";
    for (float v : *o.face_values) {
      t << v << '\n';
      file.maybeFlush();
    }
    if (o.face_colors) {
      t << "COLOR_SCALARS colors 3\n";
      for (std::size_t f = 0; f < tris.size(); ++f) {
        unsigned char rgb[3];
        faceColor(o, f, rgb);
        t << rgb[0] / 255.f << ' ' << rgb[1] / 255.f << ' ' << rgb[2] / 255.f << '\n';
        file.maybeFlush();
      }
    }
  }
}

} // namespace

FileFormat
fileFormatFromPath(const std::string& path)
{
  const std::string ext = lowerExtension(path);
  if (ext == "pcd")
    return FileFormat::Pcd;
  if (ext == "ply")
    return FileFormat::Ply;
  if (ext == "xyz" || ext == "pwn")
    return FileFormat::Xyz;
  if (ext == "obj")
    return FileFormat::Obj;
  if (ext == "off")
    return FileFormat::Off;
  if (ext == "vtk")
    return FileFormat::Vtk;
  return FileFormat::Unknown;
}

bool
readCloud(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
          CloudReadInfo& info, bool keep_non_finite, std::vector<pcl::Vertices>* polygons)
{
  info = CloudReadInfo();
  bool ok = false;
  try {
    if (polygons)
      polygons->clear();
    ok = readCloudImpl(path, cloud, info, keep_non_finite, polygons);
  } catch (const std::exception& e) {
    info.error = path + ": " + e.what();
  }
  if (!ok) {
    cloud.clear();
    if (polygons)
      polygons->clear();
    if (info.error.empty())
      info.error = "cannot read " + path;
  }
  return ok;
}

bool
readMeshFile(const std::string& path, std::vector<Eigen::Vector3f>& positions,
             std::vector<pcl::Vertices>& polygons, std::string& error)
{
  std::vector<Eigen::Vector3f> normals;
  return readMeshFile(path, positions, normals, polygons, error);
}

bool
readMeshFile(const std::string& path, std::vector<Eigen::Vector3f>& positions,
             std::vector<Eigen::Vector3f>& normals, std::vector<pcl::Vertices>& polygons,
             std::string& error)
{
  positions.clear();
  normals.clear();
  polygons.clear();
  error.clear();
  bool ok = false;
  try {
    const FileFormat format = fileFormatFromPath(path);
    io::RawCloud raw;
    if (format == FileFormat::Pcd || format == FileFormat::Xyz
        || format == FileFormat::Unknown)
      error = path + ": unsupported mesh format (expected .ply, .obj, .off or .vtk)";
    else
      ok = readRaw(path, format, true, raw, error);
    ok = ok && checkFaceIndices(path, raw, error);
    if (ok) {
      positions.swap(raw.positions);
      normals.swap(raw.normals);
      polygons.swap(raw.polygons);
    }
  } catch (const std::exception& e) { // std::bad_alloc of a file too big for memory
    error = path + ": " + e.what();
    ok = false;
  }
  if (!ok) {
    positions.clear();
    normals.clear();
    polygons.clear();
    if (error.empty())
      error = "cannot read " + path;
  }
  return ok;
}

bool
writeMesh(const std::string& path, const pcl::PointCloud<pcl::PointNormal>& cloud,
          const Triangles& triangles, const MeshWriteOptions& options, std::string& error)
{
  error.clear();
  const FileFormat format = fileFormatFromPath(path);
  if (format != FileFormat::Ply && format != FileFormat::Obj && format != FileFormat::Off
      && format != FileFormat::Vtk) {
    error = path + ": unsupported output format (expected .ply, .obj, .off or .vtk)";
    return false;
  }
  if (options.face_values && options.face_values->size() != triangles.size()) {
    error = path + ": " + std::to_string(options.face_values->size())
            + " face values for " + std::to_string(triangles.size()) + " faces";
    return false;
  }
  for (const Triangle& t : triangles)
    if (t.v[0] >= cloud.size() || t.v[1] >= cloud.size() || t.v[2] >= cloud.size()) {
      error = path + ": a face indexes a point outside the cloud";
      return false;
    }
  try {
    ChunkedFile file(path, options.cancel);
    if (!file.isOpen()) {
      error = file.error();
      return false;
    }
    switch (format) {
      case FileFormat::Ply:
        writePly(file, cloud, triangles, options);
        break;
      case FileFormat::Obj:
        writeObj(file, cloud, triangles, options);
        break;
      case FileFormat::Off:
        writeOff(file, cloud, triangles, options);
        break;
      default:
        writeVtk(file, cloud, triangles, options);
        break;
    }
    if (!file.close()) {
      error = options.cancel && options.cancel->load() ? "cancelled writing " + path
                                                       : file.error();
      return false;
    }
  } catch (const std::exception& e) {
    error = path + ": " + e.what();
    return false;
  }
  return true;
}

void
valueToColor(float value, unsigned char rgb[3])
{
  if (!std::isfinite(value)) {
    rgb[0] = rgb[1] = rgb[2] = 128;
    return;
  }
  const float v = std::min(1.f, std::max(0.f, value));
  // Hue 0° (red) → 240° (blue) in four 60° segments, full saturation and value.
  const float h = v * 4.f;
  const int segment = std::min(3, static_cast<int>(h));
  const float f = h - static_cast<float>(segment);
  const auto u8
    = [](float x) { return static_cast<unsigned char>(std::lround(x * 255.f)); };
  switch (segment) {
    case 0: // red → yellow
      rgb[0] = 255, rgb[1] = u8(f), rgb[2] = 0;
      break;
    case 1: // yellow → green
      rgb[0] = u8(1.f - f), rgb[1] = 255, rgb[2] = 0;
      break;
    case 2: // green → cyan
      rgb[0] = 0, rgb[1] = 255, rgb[2] = u8(f);
      break;
    default: // cyan → blue
      rgb[0] = 0, rgb[1] = u8(1.f - f), rgb[2] = 255;
      break;
  }
}

} // namespace pcl_consensus
