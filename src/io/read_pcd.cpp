/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * PCD reader (readers.h) and the LZF decoder its binary_compressed data needs.
 */
#include "readers.h"
#include "scalar.h"
#include "text_cursor.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace pcl_consensus {
namespace io {

/** Decodes LZF (liblzf's format, which PCL writes) from \a in into exactly \a out_size
 * bytes of \a out. False when the stream is malformed: a back-reference before the start,
 * a run past either end, or a length other than out_size. O(out_size). */
bool
lzfDecode(const unsigned char* in, std::size_t in_size, unsigned char* out,
          std::size_t out_size)
{
  std::size_t i = 0, o = 0;
  while (i < in_size) {
    const unsigned int ctrl = in[i++];
    if (ctrl < 32) { // a literal run of ctrl + 1 bytes
      const std::size_t n = ctrl + 1;
      if (n > in_size - i || n > out_size - o)
        return false;
      std::memcpy(out + o, in + i, n);
      i += n;
      o += n;
      continue;
    }
    std::size_t n = ctrl >> 5; // a back-reference of n + 2 bytes
    if (n == 7) {
      if (i >= in_size)
        return false;
      n += in[i++];
    }
    if (i >= in_size)
      return false;
    const std::size_t distance = ((ctrl & 0x1f) << 8) + in[i++] + 1;
    n += 2;
    if (distance > o || n > out_size - o)
      return false;
    // Byte by byte: the source may overlap the bytes being written (a repeated pattern).
    for (std::size_t k = 0; k < n; ++k, ++o)
      out[o] = out[o - distance];
  }
  return o == out_size;
}

namespace {

struct Field
{
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0; // in a point of the row-major layout
  Scalar scalar = Scalar::Float32;
};

bool
toScalar(char type, std::size_t size, Scalar& s)
{
  if (type == 'F' && (size == 4 || size == 8)) {
    s = size == 4 ? Scalar::Float32 : Scalar::Float64;
    return true;
  }
  if (type != 'I' && type != 'U')
    return false;
  const bool u = type == 'U';
  switch (size) {
    case 1:
      s = u ? Scalar::UInt8 : Scalar::Int8;
      return true;
    case 2:
      s = u ? Scalar::UInt16 : Scalar::Int16;
      return true;
    case 4:
      s = u ? Scalar::UInt32 : Scalar::Int32;
      return true;
    case 8:
      s = u ? Scalar::UInt64 : Scalar::Int64;
      return true;
    default:
      return false;
  }
}

/** \a s is exactly one integer. */
bool
wholeNumber(const std::string& s, long long& v)
{
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

struct PcdHeader
{
  std::vector<Field> fields;
  unsigned long long width = 0, height = 1, points = 0;
  bool have_width = false, have_points = false;
  float viewpoint[7] = {0, 0, 0, 1, 0, 0, 0}; // translation, then the quaternion w x y z
  std::string data;
  std::size_t point_step = 0;
  std::size_t line = 1;       // of the first data line (ascii)
  const char* body = nullptr; // first byte after the DATA line
};

bool
parsePcdHeader(const std::string& path, const std::string& bytes, PcdHeader& h,
               std::string& error)
{
  TextCursor c(bytes.data(), bytes.data() + bytes.size());
  std::vector<std::string> sizes, types, counts;
  auto words = [&c]() {
    std::vector<std::string> w;
    for (std::string s = c.readWord(); !s.empty(); s = c.readWord())
      w.push_back(std::move(s));
    return w;
  };
  for (; !c.atEnd(); c.nextLine()) {
    const std::size_t line = c.line;
    auto bad = [&](const std::string& why) {
      error = where(path, line) + ": PCD header: " + why;
      return false;
    };
    if (c.atLineEnd() || *c.p == '#')
      continue;
    const std::string key = c.readWord();
    if (key == "VERSION")
      continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      for (std::string& n : words()) {
        Field f;
        f.name = std::move(n);
        h.fields.push_back(std::move(f));
      }
    } else if (key == "SIZE")
      sizes = words();
    else if (key == "TYPE")
      types = words();
    else if (key == "COUNT")
      counts = words();
    else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      long long v = -1;
      if (!c.readLong(v) || v < 0)
        return bad("bad " + key);
      (key == "WIDTH"    ? h.width
       : key == "HEIGHT" ? h.height
                         : h.points)
        = static_cast<unsigned long long>(v);
      h.have_width = h.have_width || key == "WIDTH";
      h.have_points = h.have_points || key == "POINTS";
    } else if (key == "VIEWPOINT") {
      for (int k = 0; k < 7; ++k) // the quaternion may be missing (PCL writes it)
        if ((k >= 3 && c.atLineEnd()) || !c.readFloat(h.viewpoint[k])) {
          if (k >= 3 && c.atLineEnd())
            break;
          return bad("bad VIEWPOINT");
        }
    } else if (key == "DATA") {
      h.data = c.readWord();
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        return bad("unknown DATA '" + h.data + "'");
      c.nextLine();
      h.body = c.p;
      h.line = c.line;
      break;
    } else if (line == 1 || (h.fields.empty() && sizes.empty()))
      return bad("not a PCD file (unknown keyword '" + key + "' before FIELDS)");
    else
      return bad("unknown keyword '" + key + "'");
  }
  if (!h.body) {
    error = path + ": not a PCD file (no DATA line)";
    return false;
  }
  const std::size_t nf = h.fields.size();
  if (nf == 0 || sizes.size() != nf || types.size() != nf
      || (!counts.empty() && counts.size() != nf)) {
    error = path + ": PCD header: FIELDS, SIZE, TYPE and COUNT disagree";
    return false;
  }
  for (std::size_t i = 0; i < nf; ++i) {
    Field& f = h.fields[i];
    long long size = 0, count = 1;
    if (!wholeNumber(sizes[i], size)
        || (!counts.empty() && !wholeNumber(counts[i], count)) || count < 1
        || count > (1 << 20) || types[i].size() != 1
        || !toScalar(types[i][0], static_cast<std::size_t>(size), f.scalar)) {
      error = path + ": PCD header: bad SIZE/TYPE/COUNT for field '" + f.name + "'";
      return false;
    }
    f.size = static_cast<std::size_t>(size);
    f.type = types[i][0];
    f.count = static_cast<std::size_t>(count);
    f.offset = h.point_step;
    h.point_step += f.size * f.count;
  }
  if (!h.have_width)
    h.width = h.points;
  if (!h.have_points)
    h.points = h.width * h.height;
  if (h.height != 0 && h.width > std::numeric_limits<std::uint32_t>::max() / h.height) {
    error = path + ": PCD header: WIDTH x HEIGHT is too large";
    return false;
  }
  if (h.width * h.height != h.points) {
    error = path + ": PCD header: WIDTH x HEIGHT (" + std::to_string(h.width) + " x "
            + std::to_string(h.height) + ") is not POINTS (" + std::to_string(h.points)
            + ")";
    return false;
  }
  return true;
}

/** Where x y z and the normal live; -1 for an absent field. */
struct Roles
{
  int field[6] = {-1, -1, -1, -1, -1, -1};
  bool normals() const { return field[3] >= 0 && field[4] >= 0 && field[5] >= 0; }
};

Roles
findRoles(const PcdHeader& h)
{
  static const char* const kNames[6]
    = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  Roles r;
  for (int i = 0; i < static_cast<int>(h.fields.size()); ++i)
    for (int k = 0; k < 6; ++k)
      if (h.fields[i].name == kNames[k])
        r.field[k] = i;
  return r;
}

bool
readAscii(const std::string& path, const std::string& bytes, const PcdHeader& h,
          const Roles& roles, RawCloud& out, std::string& error)
{
  TextCursor c(h.body, bytes.data() + bytes.size());
  c.line = h.line;
  std::size_t values = 0; // per point
  for (const Field& f : h.fields)
    values += f.count;
  const int used = roles.normals() ? 6 : 3;
  for (unsigned long long i = 0; i < h.points; c.nextLine()) {
    if (c.atEnd()) {
      error = path + ": PCD data ends after " + std::to_string(i) + " of "
              + std::to_string(h.points) + " points (truncated file?)";
      return false;
    }
    if (c.atLineEnd())
      continue;
    float v[6] = {0, 0, 0, 0, 0, 0};
    std::size_t value = 0;
    for (int k = 0; k < static_cast<int>(h.fields.size()); ++k) {
      const Field& f = h.fields[k];
      for (std::size_t j = 0; j < f.count; ++j, ++value) {
        int role = -1;
        for (int r = 0; r < used && j == 0; ++r)
          if (roles.field[r] == k)
            role = r;
        double d = 0.0;
        float x = 0.f;
        const bool ok = f.scalar == Scalar::Float32 ? c.readFloat(x) : c.readDouble(d);
        if (!ok || !c.atTokenEnd()) {
          error = where(path, c.line) + ": PCD point " + std::to_string(i) + ": expected "
                  + std::to_string(values) + " numbers";
          return false;
        }
        if (role >= 0)
          v[role] = f.scalar == Scalar::Float32 ? x : static_cast<float>(d);
      }
    }
    if (!c.atLineEnd()) {
      error = where(path, c.line) + ": PCD point " + std::to_string(i) + ": more than "
              + std::to_string(values) + " numbers";
      return false;
    }
    out.add(v, roles.normals());
    ++i;
  }
  return true;
}

/** Binary data; \a field_major: binary_compressed's layout (all x, then all y, ...). */
void
readBinary(const unsigned char* data, const PcdHeader& h, bool field_major,
           const Roles& roles, RawCloud& out)
{
  const int used = roles.normals() ? 6 : 3;
  const bool swap = !hostIsLittleEndian(); // PCD data is little-endian
  std::size_t base[6] = {0, 0, 0, 0, 0, 0}, step[6] = {0, 0, 0, 0, 0, 0};
  for (int r = 0; r < used; ++r) {
    const Field& f = h.fields[roles.field[r]];
    base[r] = field_major ? f.offset * h.points : f.offset;
    step[r] = field_major ? f.size * f.count : h.point_step;
  }
  for (unsigned long long i = 0; i < h.points; ++i) {
    float v[6];
    for (int r = 0; r < used; ++r)
      v[r]
        = loadFloat(data + base[r] + i * step[r], h.fields[roles.field[r]].scalar, swap);
    out.add(v, roles.normals());
  }
}

} // namespace

bool
readPcd(const std::string& path, const std::string& bytes, RawCloud& out,
        std::string& error)
{
  PcdHeader h;
  if (!parsePcdHeader(path, bytes, h, error))
    return false;
  const Roles roles = findRoles(h);
  if (roles.field[0] < 0 || roles.field[1] < 0 || roles.field[2] < 0) {
    error = path + ": PCD file has no x, y, z fields";
    return false;
  }
  const std::size_t left = static_cast<std::size_t>(bytes.data() + bytes.size() - h.body);
  const unsigned long long n = h.points;
  // What the data could hold at most: an ascii point takes at least two bytes, a binary
  // one point_step; LZF expands at most ~88:1 (a 3-byte back-reference gives <= 264
  // bytes). A larger claim is corrupt and is refused before anything is reserved.
  const unsigned long long capacity = h.data == "ascii" ? left / 2 + 1
                                      : h.data == "binary"
                                        ? left / h.point_step
                                        : (89ULL * left) / h.point_step;
  if (n > capacity) {
    error = path + ": PCD header claims " + std::to_string(n)
            + " points, more than the file's data can hold";
    return false;
  }
  out.height = static_cast<std::uint32_t>(h.height);
  out.origin = Eigen::Vector3f(h.viewpoint[0], h.viewpoint[1], h.viewpoint[2]);
  const float pcl_default[7] = {0, 0, 0, 1, 0, 0, 0};
  out.viewpoint_given = !std::equal(h.viewpoint, h.viewpoint + 7, pcl_default);
  out.positions.reserve(n);
  if (roles.normals())
    out.normals.reserve(n);
  if (h.data == "ascii")
    return readAscii(path, bytes, h, roles, out, error);
  const auto* body = reinterpret_cast<const unsigned char*>(h.body);
  if (h.data == "binary") { // n * point_step <= left: checked above
    readBinary(body, h, false, roles, out);
    return true;
  }
  // binary_compressed: compressed size, uncompressed size (uint32 each), LZF stream.
  std::uint32_t sizes[2] = {0, 0};
  if (left < 8) {
    error = path + ": PCD compressed data has no size header";
    return false;
  }
  for (int k = 0; k < 2; ++k)
    sizes[k] = static_cast<std::uint32_t>(
      loadReal(body + 4 * k, Scalar::UInt32, !hostIsLittleEndian()));
  const std::size_t packed = sizes[0], unpacked = sizes[1];
  if (packed > left - 8 || unpacked != n * h.point_step) {
    error = path + ": PCD compressed data sizes disagree with the header";
    return false;
  }
  std::vector<unsigned char> data(unpacked);
  if (unpacked > 0 && !lzfDecode(body + 8, packed, data.data(), unpacked)) {
    error = path + ": PCD compressed data is corrupt";
    return false;
  }
  readBinary(data.data(), h, true, roles, out);
  return true;
}

} // namespace io
} // namespace pcl_consensus
