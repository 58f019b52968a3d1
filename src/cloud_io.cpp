/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/cloud_io.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/common/io.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/vtk_lib_io.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

namespace pcl_consensus {

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

/** PCL prints its own messages for files it cannot parse; we report one line instead. */
class QuietPcl
{
public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel())
  {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(level_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

private:
  pcl::console::VERBOSITY_LEVEL level_;
};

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

bool
readWholeFile(const std::string& path, std::string& text, std::string& error)
{
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) {
    error = "cannot read " + path;
    return false;
  }
  text.resize(static_cast<std::size_t>(size));
  in.seekg(0, std::ios::beg);
  if (size > 0 && !in.read(&text[0], size)) {
    error = "cannot read " + path;
    return false;
  }
  return true;
}

/** Whether every element count in \a path's PLY header fits in the file (an element takes
 * at least one byte). PCL's reader allocates what the header claims before reading, so a
 * corrupt count (4e9 vertices in a small file) would ask for gigabytes. True when the
 * header cannot be found: PCL then reports the parse error itself. */
bool
plyCountsFitFile(const std::string& path, std::string& error)
{
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  std::string line;
  for (int lines = 0; lines < 10000 && std::getline(in, line); ++lines) {
    if (line.rfind("end_header", 0) == 0)
      break;
    std::istringstream words(line);
    std::string keyword, name;
    unsigned long long count = 0;
    if (words >> keyword >> name >> count && keyword == "element"
        && count > static_cast<unsigned long long>(std::max<std::streamoff>(size, 0))) {
      error = path + ": PLY header claims " + std::to_string(count) + " " + name
              + " elements, more than the file's " + std::to_string(size) + " bytes";
      return false;
    }
  }
  return true;
}

/** The same for a PCD header: PCL's readHeader() allocates WIDTH × HEIGHT (POINTS)
 * points up front. A point takes at least one byte, except in binary_compressed data,
 * whose LZF blocks are allowed a generous 1:4096. */
bool
pcdCountsFitFile(const std::string& path, std::string& error)
{
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const auto size
    = static_cast<unsigned long long>(std::max<std::streamoff>(in.tellg(), 0));
  in.seekg(0, std::ios::beg);
  unsigned long long width = 1, height = 1, points = 0;
  std::string line;
  for (int lines = 0; lines < 1000 && std::getline(in, line); ++lines) {
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "WIDTH")
      words >> width;
    else if (keyword == "HEIGHT")
      words >> height;
    else if (keyword == "POINTS")
      words >> points;
    else if (keyword == "DATA") {
      std::string mode;
      words >> mode;
      const unsigned long long limit = mode == "binary_compressed" ? size * 4096 : size;
      const unsigned long long claimed = std::max(
        points, height != 0 && width > limit / height ? limit + 1 : width * height);
      if (claimed > limit) {
        error = path + ": PCD header claims more points than the file's "
                + std::to_string(size) + " bytes can hold";
        return false;
      }
      break;
    }
  }
  return true;
}

// ---------------------------------------------------------------- text tokenizing
/** A cursor over a text buffer; tokens are separated by spaces/tabs/CR, lines by LF. */
struct TextCursor
{
  const char* p;
  const char* end;
  std::size_t line = 1;

  bool atEnd() const { return p >= end; }
  void skipBlanks()
  {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
      ++p;
  }
  bool atLineEnd()
  {
    skipBlanks();
    return p >= end || *p == '\n';
  }
  void nextLine()
  {
    while (p < end && *p != '\n')
      ++p;
    if (p < end) {
      ++p;
      ++line;
    }
  }
  /** Parses one real; "nan", "inf" are accepted (from_chars does). */
  bool readFloat(float& v)
  {
    skipBlanks();
    if (p < end && *p == '+')
      ++p;
    const std::from_chars_result r = std::from_chars(p, end, v);
    if (r.ec == std::errc::result_out_of_range) {
      // Over/underflow of float: keep the sign, saturate (a huge value is then
      // non-finite).
      double d = 0.0;
      const std::from_chars_result rd = std::from_chars(p, end, d);
      if (rd.ec != std::errc())
        return false;
      v = static_cast<float>(d);
      p = rd.ptr;
      return true;
    }
    if (r.ec != std::errc())
      return false;
    p = r.ptr;
    return true;
  }
  bool readLong(long long& v)
  {
    skipBlanks();
    if (p < end && *p == '+')
      ++p;
    const std::from_chars_result r = std::from_chars(p, end, v);
    if (r.ec != std::errc())
      return false;
    p = r.ptr;
    return true;
  }
  /** The next whitespace-delimited token on this line (empty at line end). */
  std::string readWord()
  {
    skipBlanks();
    const char* b = p;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n')
      ++p;
    return std::string(b, p);
  }
};

std::string
where(const std::string& path, std::size_t line)
{
  return path + ":" + std::to_string(line);
}

// ---------------------------------------------------------------- XYZ / PWN
bool
readXyz(const std::string& path, std::vector<Eigen::Vector3f>& pos,
        std::vector<Eigen::Vector3f>& nrm, bool& has_normals, std::string& error)
{
  std::string text;
  if (!readWholeFile(path, text, error))
    return false;
  TextCursor c{text.data(), text.data() + text.size()};
  int columns = 0;
  float v[6];
  for (; !c.atEnd(); c.nextLine()) {
    if (c.atLineEnd() || *c.p == '#')
      continue;
    int n = 0;
    while (!c.atLineEnd()) {
      if (n == 6 || !c.readFloat(v[n])) {
        error = where(path, c.line) + ": expected 3 or 6 numbers (x y z [nx ny nz])";
        return false;
      }
      ++n;
    }
    if (columns == 0) {
      if (n != 3 && n != 6) {
        error
          = where(path, c.line) + ": expected 3 or 6 numbers, found " + std::to_string(n);
        return false;
      }
      columns = n;
    } else if (n != columns) {
      error = where(path, c.line) + ": " + std::to_string(n) + " numbers, expected "
              + std::to_string(columns) + " as on the first line";
      return false;
    }
    pos.emplace_back(v[0], v[1], v[2]);
    if (columns == 6)
      nrm.emplace_back(v[3], v[4], v[5]);
  }
  has_normals = columns == 6;
  return true;
}

// ---------------------------------------------------------------- OBJ
bool
readObj(const std::string& path, std::vector<Eigen::Vector3f>& pos,
        std::vector<pcl::Vertices>* polygons, std::string& error)
{
  std::string text;
  if (!readWholeFile(path, text, error))
    return false;
  TextCursor c{text.data(), text.data() + text.size()};
  for (; !c.atEnd(); c.nextLine()) {
    c.skipBlanks();
    if (c.end - c.p < 2)
      continue;
    if (c.p[0] == 'v' && (c.p[1] == ' ' || c.p[1] == '\t')) {
      ++c.p;
      float x, y, z;
      if (!c.readFloat(x) || !c.readFloat(y) || !c.readFloat(z)) {
        error = where(path, c.line) + ": bad vertex line";
        return false;
      }
      pos.emplace_back(x, y, z);
    } else if (polygons && c.p[0] == 'f' && (c.p[1] == ' ' || c.p[1] == '\t')) {
      ++c.p;
      pcl::Vertices poly;
      while (!c.atLineEnd()) {
        long long idx = 0;
        if (!c.readLong(idx) || idx == 0) {
          error = where(path, c.line) + ": bad face line";
          return false;
        }
        // "a/b/c": only the position index matters; negative indices count from the end.
        while (!c.atEnd() && *c.p != ' ' && *c.p != '\t' && *c.p != '\r' && *c.p != '\n')
          ++c.p;
        const long long i = idx > 0 ? idx - 1 : static_cast<long long>(pos.size()) + idx;
        if (i < 0 || i >= static_cast<long long>(std::numeric_limits<int>::max())) {
          error = where(path, c.line) + ": face index out of range";
          return false;
        }
        poly.vertices.push_back(static_cast<pcl::index_t>(i));
      }
      polygons->push_back(std::move(poly));
    }
  }
  return true;
}

// ---------------------------------------------------------------- OFF
bool
readOff(const std::string& path, std::vector<Eigen::Vector3f>& pos,
        std::vector<Eigen::Vector3f>& nrm, bool& has_normals,
        std::vector<pcl::Vertices>* polygons, std::string& error)
{
  std::string text;
  if (!readWholeFile(path, text, error))
    return false;
  TextCursor c{text.data(), text.data() + text.size()};
  const std::string magic = c.readWord();
  // [ST][C][N][4][n]OFF: we accept the 3D variants with optional colours and normals.
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0
      || magic.find('4') != std::string::npos || magic.find('n') != std::string::npos) {
    error = path + ": not an OFF file (header '" + magic + "')";
    return false;
  }
  const bool colours = magic.find('C') != std::string::npos;
  has_normals = magic.find('N') != std::string::npos;
  const bool texture = magic.find("ST") != std::string::npos;
  // Skip comments and blank lines to the counts.
  long long nv = -1, nf = -1, ne = 0;
  for (;;) {
    if (c.atLineEnd()) {
      if (c.atEnd())
        break;
      c.nextLine();
      continue;
    }
    if (*c.p == '#') {
      c.nextLine();
      continue;
    }
    if (!c.readLong(nv) || !c.readLong(nf) || !c.readLong(ne) || nv < 0 || nf < 0) {
      error = where(path, c.line) + ": bad OFF counts line";
      return false;
    }
    break;
  }
  if (nv < 0) {
    error = path + ": OFF file has no counts line";
    return false;
  }
  // The counts are only claims: reserve no more than the rest of the file can hold (a
  // vertex takes at least 6 bytes), so a corrupt header cannot ask for gigabytes.
  pos.reserve(static_cast<std::size_t>(std::min<long long>(nv, (c.end - c.p) / 6)));
  c.nextLine();
  // Real OFF files may put several values per line; read value by value across lines.
  auto nextValue = [&c]() {
    for (;;) {
      if (c.atEnd())
        return false;
      if (c.atLineEnd() || *c.p == '#') {
        c.nextLine();
        continue;
      }
      return true;
    }
  };
  for (long long i = 0; i < nv; ++i) {
    float v[6];
    const int n = has_normals ? 6 : 3;
    for (int k = 0; k < n; ++k)
      if (!nextValue() || !c.readFloat(v[k])) {
        error = where(path, c.line) + ": bad or missing vertex " + std::to_string(i);
        return false;
      }
    pos.emplace_back(v[0], v[1], v[2]);
    if (has_normals)
      nrm.emplace_back(v[3], v[4], v[5]);
    // Colours and texture coordinates follow on the same line: skip the rest of it.
    if (colours || texture)
      c.nextLine();
  }
  if (!polygons)
    return true;
  for (long long f = 0; f < nf; ++f) {
    long long k = 0;
    if (!nextValue() || !c.readLong(k) || k < 0) {
      error = where(path, c.line) + ": bad or missing face " + std::to_string(f);
      return false;
    }
    if (k > (c.end - c.p) / 2) { // every corner takes at least two bytes
      error = where(path, c.line) + ": face " + std::to_string(f) + " claims "
              + std::to_string(k) + " corners, more than the file holds";
      return false;
    }
    pcl::Vertices poly;
    poly.vertices.resize(static_cast<std::size_t>(k));
    for (long long j = 0; j < k; ++j) {
      long long idx = 0;
      if (!c.readLong(idx) || idx < 0 || idx >= nv) {
        error = where(path, c.line) + ": bad index in face " + std::to_string(f);
        return false;
      }
      poly.vertices[static_cast<std::size_t>(j)] = static_cast<pcl::index_t>(idx);
    }
    c.nextLine(); // per-face colour, if any
    polygons->push_back(std::move(poly));
  }
  return true;
}

// ---------------------------------------------------------------- PCLPointCloud2 fields
/** Reads field values of any numeric PCL datatype as float. */
struct FieldReader
{
  int offset = -1;
  std::uint8_t datatype = 0;

  bool valid() const { return offset >= 0; }
  float read(const std::uint8_t* point) const
  {
    const std::uint8_t* p = point + offset;
    switch (datatype) {
      case pcl::PCLPointField::INT8: {
        std::int8_t v;
        std::memcpy(&v, p, 1);
        return v;
      }
      case pcl::PCLPointField::UINT8:
        return *p;
      case pcl::PCLPointField::INT16: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case pcl::PCLPointField::UINT16: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case pcl::PCLPointField::INT32: {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        return static_cast<float>(v);
      }
      case pcl::PCLPointField::UINT32: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return static_cast<float>(v);
      }
      case pcl::PCLPointField::FLOAT64: {
        double v;
        std::memcpy(&v, p, 8);
        return static_cast<float>(v);
      }
      default: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
    }
  }
};

/** Bytes read() takes for \a datatype (an unknown one is read as a 4-byte float). */
std::size_t
readSize(std::uint8_t datatype)
{
  const int size = pcl::getFieldSize(datatype);
  return size > 0 ? static_cast<std::size_t>(size) : 4;
}

/** The field \a name; \a fits is false when it lies (partly) outside a point, which a
 * malformed header can declare (e.g. a PCD SIZE that disagrees with its TYPE): reading
 * it would run past the point data. */
FieldReader
findField(const pcl::PCLPointCloud2& cloud, const char* name, bool& fits)
{
  for (const pcl::PCLPointField& f : cloud.fields)
    if (f.name == name) {
      fits = fits
             && static_cast<std::size_t>(f.offset) + readSize(f.datatype)
                  <= static_cast<std::size_t>(cloud.point_step);
      return FieldReader{static_cast<int>(f.offset), f.datatype};
    }
  return {};
}

/** Positions (and normals when all three fields exist) of a PCLPointCloud2. */
bool
fromCloud2(const pcl::PCLPointCloud2& c2, const std::string& path,
           std::vector<Eigen::Vector3f>& pos, std::vector<Eigen::Vector3f>& nrm,
           bool& has_normals, std::string& error)
{
  bool fits = true;
  const FieldReader fx = findField(c2, "x", fits), fy = findField(c2, "y", fits),
                    fz = findField(c2, "z", fits);
  if (!fx.valid() || !fy.valid() || !fz.valid()) {
    error = path + ": no x, y, z fields";
    return false;
  }
  const FieldReader nx = findField(c2, "normal_x", fits),
                    ny = findField(c2, "normal_y", fits),
                    nz = findField(c2, "normal_z", fits);
  if (!fits) {
    error = path + ": a field lies outside the point size (malformed header)";
    return false;
  }
  has_normals = nx.valid() && ny.valid() && nz.valid();
  const std::size_t n = static_cast<std::size_t>(c2.width) * c2.height;
  if (c2.data.size() < n * c2.point_step) {
    error = path + ": truncated point data";
    return false;
  }
  pos.resize(n);
  if (has_normals)
    nrm.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = c2.data.data() + i * c2.point_step;
    pos[i] = Eigen::Vector3f(fx.read(p), fy.read(p), fz.read(p));
    if (has_normals)
      nrm[i] = Eigen::Vector3f(nx.read(p), ny.read(p), nz.read(p));
  }
  return true;
}

bool
readCloudImpl(const std::string& path, pcl::PointCloud<pcl::PointNormal>& cloud,
              CloudReadInfo& info)
{
  std::vector<Eigen::Vector3f> pos, nrm;
  bool has_normals = false;
  info.format = fileFormatFromPath(path);
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) {
      info.error = "cannot open " + path;
      return false;
    }
  }
  switch (info.format) {
    case FileFormat::Pcd:
    case FileFormat::Ply: {
      pcl::PCLPointCloud2 c2;
      Eigen::Vector4f origin = Eigen::Vector4f::Zero();
      Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
      int rc = -1;
      {
        QuietPcl quiet;
        if (info.format == FileFormat::Pcd) {
          // PCL 1.13's PCDReader::read crashes on a file without a valid header, so the
          // header is checked first.
          pcl::PCDReader reader;
          pcl::PCLPointCloud2 header;
          int version = 0, data_type = 0;
          unsigned int data_idx = 0;
          rc = pcdCountsFitFile(path, info.error) ? reader.readHeader(
                 path, header, origin, orientation, version, data_type, data_idx)
                                                  : -2;
          if (rc >= 0 && (header.fields.empty() || header.point_step == 0))
            rc = -1;
          if (rc >= 0)
            rc = reader.read(path, c2, origin, orientation, version);
        } else
          rc = plyCountsFitFile(path, info.error)
                 ? pcl::io::loadPLYFile(path, c2, origin, orientation)
                 : -2;
      }
      if (rc == -2) // the header check said why
        return false;
      if (rc < 0) {
        info.error = "cannot parse " + path + " as "
                     + (info.format == FileFormat::Pcd ? "PCD" : "PLY");
        return false;
      }
      if (!fromCloud2(c2, path, pos, nrm, has_normals, info.error))
        return false;
      info.organized = c2.height > 1;
      if (info.format == FileFormat::Pcd || info.organized) {
        info.sensor_origin = origin.head<3>();
        info.has_sensor_origin = info.organized || !origin.head<3>().isZero();
      }
      break;
    }
    case FileFormat::Xyz:
      if (!readXyz(path, pos, nrm, has_normals, info.error))
        return false;
      break;
    case FileFormat::Obj:
      if (!readObj(path, pos, nullptr, info.error))
        return false;
      break;
    case FileFormat::Off:
      if (!readOff(path, pos, nrm, has_normals, nullptr, info.error))
        return false;
      break;
    default:
      info.error = path
                   + ": unsupported input format (expected .pcd, .ply, .xyz, .pwn, "
                     ".obj or .off)";
      return false;
  }
  info.points_in_file = pos.size();
  info.has_normals = has_normals;
  cloud.clear();
  cloud.reserve(pos.size());
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!pos[i].allFinite()) {
      ++info.dropped_non_finite;
      continue;
    }
    pcl::PointNormal p;
    p.getVector3fMap() = pos[i];
    if (has_normals) {
      p.getNormalVector3fMap() = nrm[i];
      if (!nrm[i].allFinite() || nrm[i].squaredNorm() == 0.f)
        ++info.invalid_normals;
    } else
      p.normal_x = p.normal_y = p.normal_z = kNaN;
    p.curvature = 0.f;
    cloud.push_back(p);
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
  cloud.sensor_origin_.head<3>() = info.sensor_origin;
  cloud.sensor_origin_[3] = 0.f;
  if (cloud.empty()) {
    info.error = path + ": no point with finite coordinates";
    return false;
  }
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

bool
hostIsLittleEndian()
{
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

/** Writes \a buf to the file in chunks, flushing every ~8 MB so memory stays bounded. */
class ChunkedFile
{
public:
  explicit ChunkedFile(const std::string& path) : out_(std::fopen(path.c_str(), "wb"))
  {
    buf_.reserve(kChunk + 4096);
  }
  ~ChunkedFile()
  {
    if (out_)
      std::fclose(out_);
  }
  ChunkedFile(const ChunkedFile&) = delete;
  ChunkedFile& operator=(const ChunkedFile&) = delete;

  bool isOpen() const { return out_ != nullptr; }
  std::string& buffer() { return buf_; }
  void maybeFlush()
  {
    if (buf_.size() >= kChunk)
      flush();
  }
  void flush()
  {
    if (!buf_.empty() && out_
        && std::fwrite(buf_.data(), 1, buf_.size(), out_) != buf_.size())
      failed_ = true;
    buf_.clear();
  }
  bool close()
  {
    flush();
    if (!out_)
      return false;
    const bool ok = std::fclose(out_) == 0 && !failed_;
    out_ = nullptr;
    return ok;
  }

private:
  static constexpr std::size_t kChunk = 8u << 20;
  std::FILE* out_;
  std::string buf_;
  bool failed_ = false;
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
    << (o.ascii                ? "ascii"
        : hostIsLittleEndian() ? "binary_little_endian"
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
          CloudReadInfo& info)
{
  info = CloudReadInfo();
  bool ok = false;
  try {
    ok = readCloudImpl(path, cloud, info);
  } catch (const std::exception& e) {
    info.error = path + ": " + e.what();
  }
  if (!ok) {
    cloud.clear();
    if (info.error.empty())
      info.error = "cannot read " + path;
  }
  return ok;
}

bool
readMeshFile(const std::string& path, std::vector<Eigen::Vector3f>& positions,
             std::vector<pcl::Vertices>& polygons, std::string& error)
{
  positions.clear();
  polygons.clear();
  error.clear();
  bool ok = false;
  try {
    {
      std::ifstream probe(path, std::ios::binary);
      if (!probe) {
        error = "cannot open " + path;
        return false;
      }
    }
    std::vector<Eigen::Vector3f> normals;
    bool has_normals = false;
    switch (fileFormatFromPath(path)) {
      case FileFormat::Obj:
        ok = readObj(path, positions, &polygons, error);
        break;
      case FileFormat::Off:
        ok = readOff(path, positions, normals, has_normals, &polygons, error);
        break;
      case FileFormat::Ply:
      case FileFormat::Vtk: {
        pcl::PolygonMesh mesh;
        int rc = -1;
        {
          QuietPcl quiet;
          if (fileFormatFromPath(path) == FileFormat::Ply)
            rc = plyCountsFitFile(path, error) ? pcl::io::loadPLYFile(path, mesh) : -2;
          else
            rc = pcl::io::loadPolygonFileVTK(path, mesh) > 0 ? 0 : -1;
        }
        if (rc == -2)
          break;
        if (rc < 0) {
          error = "cannot parse " + path + " as a mesh";
          break;
        }
        ok = fromCloud2(mesh.cloud, path, positions, normals, has_normals, error);
        polygons.swap(mesh.polygons);
        break;
      }
      default:
        error = path + ": unsupported mesh format (expected .ply, .obj, .off or .vtk)";
        break;
    }
    // Indices beyond the vertices (possible in OBJ and PCL's readers) are an error here.
    if (ok)
      for (const pcl::Vertices& poly : polygons)
        for (const pcl::index_t v : poly.vertices)
          if (v < 0 || static_cast<std::size_t>(v) >= positions.size()) {
            error = path + ": face index " + std::to_string(v) + " out of range";
            ok = false;
            break;
          }
  } catch (const std::exception& e) {
    error = path + ": " + e.what();
    ok = false;
  }
  if (!ok) {
    positions.clear();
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
    ChunkedFile file(path);
    if (!file.isOpen()) {
      error = "cannot create " + path + ": " + std::strerror(errno);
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
      error = "cannot write " + path + " (disk full?)";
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
