/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * PLY reader (readers.h): header, then the elements in file order. Every count is
 * checked against the bytes left before anything is reserved, so a corrupt header can
 * neither allocate nor loop beyond the file's size.
 */
#include "readers.h"
#include "scalar.h"
#include "text_cursor.h"

#include <limits>

namespace pcl_consensus {
namespace io {

bool
plyScalar(const std::string& name, Scalar& t)
{
  static const struct
  {
    const char* a;
    const char* b;
    Scalar t;
  } kTypes[]
    = {{"char", "int8", Scalar::Int8},        {"uchar", "uint8", Scalar::UInt8},
       {"short", "int16", Scalar::Int16},     {"ushort", "uint16", Scalar::UInt16},
       {"int", "int32", Scalar::Int32},       {"uint", "uint32", Scalar::UInt32},
       {"float", "float32", Scalar::Float32}, {"double", "float64", Scalar::Float64}};
  for (const auto& k : kTypes)
    if (name == k.a || name == k.b) {
      t = k.t;
      return true;
    }
  return false;
}

namespace {

enum class Encoding
{
  Ascii,
  LittleEndian,
  BigEndian
};

struct Property
{
  std::string name;
  Scalar type = Scalar::Float32; // a list's item type
  bool list = false;
  Scalar count_type = Scalar::UInt8;
};

struct Element
{
  std::string name;
  unsigned long long count = 0;
  std::vector<Property> props;
};

struct PlyHeader
{
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  const char* data = nullptr; // first byte after "end_header\n"
};

bool
parsePlyHeader(const std::string& path, const std::string& bytes, PlyHeader& h,
               std::string& error)
{
  TextCursor c(bytes.data(), bytes.data() + bytes.size());
  if (c.readWord() != "ply" || !c.atLineEnd()) {
    error = path + ": not a PLY file (no 'ply' magic line)";
    return false;
  }
  bool have_format = false;
  for (c.nextLine(); !c.atEnd(); c.nextLine()) {
    const std::size_t line = c.line;
    const std::string key = c.readWord();
    auto bad = [&](const std::string& why) {
      error = where(path, line) + ": PLY header: " + why;
      return false;
    };
    if (key == "comment" || key == "obj_info" || key.empty())
      continue;
    if (key == "format") {
      const std::string enc = c.readWord(), version = c.readWord();
      if (enc == "ascii")
        h.encoding = Encoding::Ascii;
      else if (enc == "binary_little_endian")
        h.encoding = Encoding::LittleEndian;
      else if (enc == "binary_big_endian")
        h.encoding = Encoding::BigEndian;
      else
        return bad("unknown format '" + enc + "'");
      if (version != "1.0")
        return bad("unsupported version '" + version + "'");
      have_format = true;
    } else if (key == "element") {
      Element e;
      e.name = c.readWord();
      long long count = -1;
      if (e.name.empty() || !c.readLong(count) || count < 0)
        return bad("bad element line");
      e.count = static_cast<unsigned long long>(count);
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty())
        return bad("property before any element");
      Property p;
      std::string type = c.readWord();
      if (type == "list") {
        p.list = true;
        if (!plyScalar(c.readWord(), p.count_type) || isFloating(p.count_type))
          return bad("bad list count type");
        type = c.readWord();
      }
      if (!plyScalar(type, p.type))
        return bad("unknown property type '" + type + "'");
      p.name = c.readWord();
      if (p.name.empty())
        return bad("property without a name");
      h.elements.back().props.push_back(std::move(p));
    } else if (key == "end_header") {
      if (!have_format)
        return bad("no format line");
      c.nextLine();
      h.data = c.p;
      return true;
    } else
      return bad("unknown keyword '" + key + "'");
  }
  error = path + ": PLY header has no end_header line";
  return false;
}

/** Which property of the vertex element feeds which output value. */
struct VertexRoles
{
  int index[6] = {-1, -1, -1, -1, -1, -1}; // x y z nx ny nz
  bool normals() const { return index[3] >= 0 && index[4] >= 0 && index[5] >= 0; }
};

bool
findRoles(const Element& e, VertexRoles& r)
{
  static const char* const kNames[6][2]
    = {{"x", "x"},         {"y", "y"},         {"z", "z"},
       {"nx", "normal_x"}, {"ny", "normal_y"}, {"nz", "normal_z"}};
  for (int i = 0; i < static_cast<int>(e.props.size()); ++i)
    for (int k = 0; k < 6; ++k)
      if (!e.props[i].list
          && (e.props[i].name == kNames[k][0] || e.props[i].name == kNames[k][1]))
        r.index[k] = i;
  return r.index[0] >= 0 && r.index[1] >= 0 && r.index[2] >= 0;
}

/** The face element's index list, or -1. */
int
faceList(const Element& e)
{
  for (int i = 0; i < static_cast<int>(e.props.size()); ++i)
    if (e.props[i].list
        && (e.props[i].name == "vertex_indices" || e.props[i].name == "vertex_index"))
      return i;
  return -1;
}

/** Reads the elements of a binary file. */
class BinaryBody
{
public:
  BinaryBody(const std::string& path, const PlyHeader& h, const std::string& bytes) :
    path_(path), swap_((h.encoding == Encoding::BigEndian) == hostIsLittleEndian()),
    p_(reinterpret_cast<const unsigned char*>(h.data)),
    end_(reinterpret_cast<const unsigned char*>(bytes.data() + bytes.size()))
  {}

  bool element(const Element& e, const VertexRoles* roles, int face_list, RawCloud& out,
               std::string& error)
  {
    std::size_t min_size = 0;
    bool fixed = true;
    for (const Property& p : e.props) {
      min_size += scalarSize(p.list ? p.count_type : p.type);
      fixed = fixed && !p.list;
    }
    if (min_size == 0)
      return true; // no properties: nothing stored, whatever the count
    if (e.count > left() / min_size)
      return truncated(e, 0, error);
    if (roles) {
      out.positions.reserve(e.count);
      if (roles->normals())
        out.normals.reserve(e.count);
    }
    if (face_list >= 0)
      out.polygons.reserve(e.count);
    if (fixed)
      return fixedElement(e, roles, min_size, out);
    for (unsigned long long i = 0; i < e.count; ++i) {
      float v[6] = {0, 0, 0, 0, 0, 0};
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const Property& p = e.props[k];
        if (!p.list) {
          const std::size_t s = scalarSize(p.type);
          if (left() < s)
            return truncated(e, i, error);
          if (roles)
            for (int r = 0; r < 6; ++r)
              if (roles->index[r] == k)
                v[r] = loadFloat(p_, p.type, swap_);
          p_ += s;
          continue;
        }
        long long n = 0;
        const std::size_t cs = scalarSize(p.count_type), is = scalarSize(p.type);
        if (left() < cs || !loadInteger(p_, p.count_type, swap_, n) || n < 0)
          return bad(e, i, "bad list count", error);
        p_ += cs;
        if (static_cast<unsigned long long>(n) > left() / is)
          return truncated(e, i, error);
        if (k == face_list) {
          pcl::Vertices poly;
          poly.vertices.resize(static_cast<std::size_t>(n));
          for (long long j = 0; j < n; ++j, p_ += is) {
            long long idx = 0;
            if (!loadInteger(p_, p.type, swap_, idx) || idx < 0
                || idx > std::numeric_limits<pcl::index_t>::max())
              return bad(e, i, "bad vertex index", error);
            poly.vertices[static_cast<std::size_t>(j)] = static_cast<pcl::index_t>(idx);
          }
          out.polygons.push_back(std::move(poly));
        } else
          p_ += static_cast<std::size_t>(n) * is;
      }
      if (roles)
        out.add(v, roles->normals());
    }
    return true;
  }

private:
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

  /** Elements without lists: a fixed stride, checked once. O(count) */
  bool fixedElement(const Element& e, const VertexRoles* roles, std::size_t stride,
                    RawCloud& out)
  {
    if (!roles) {
      p_ += e.count * stride;
      return true;
    }
    std::size_t offset[6] = {0, 0, 0, 0, 0, 0};
    Scalar type[6] = {};
    const int used = roles->normals() ? 6 : 3;
    for (int r = 0; r < used; ++r) {
      std::size_t o = 0;
      for (int k = 0; k < roles->index[r]; ++k)
        o += scalarSize(e.props[k].type);
      offset[r] = o;
      type[r] = e.props[roles->index[r]].type;
    }
    for (unsigned long long i = 0; i < e.count; ++i, p_ += stride) {
      float v[6];
      for (int r = 0; r < used; ++r)
        v[r] = loadFloat(p_ + offset[r], type[r], swap_);
      out.add(v, roles->normals());
    }
    return true;
  }

  bool bad(const Element& e, unsigned long long i, const char* why, std::string& error)
  {
    error = path_ + ": PLY " + e.name + " " + std::to_string(i) + ": " + why;
    return false;
  }
  bool truncated(const Element& e, unsigned long long i, std::string& error)
  {
    error = path_ + ": PLY data ends inside " + e.name + " " + std::to_string(i) + " of "
            + std::to_string(e.count) + " (truncated file?)";
    return false;
  }

  const std::string& path_;
  bool swap_;
  const unsigned char* p_;
  const unsigned char* end_;
};

/** Reads the elements of an ASCII file: values separated by any white space (an element
 * per line is what writers do, but nothing depends on it). */
class AsciiBody
{
public:
  AsciiBody(const std::string& path, const PlyHeader& h, const std::string& bytes,
            std::size_t header_lines) :
    path_(path),
    c_(h.data, bytes.data() + bytes.size())
  {
    c_.line = header_lines;
  }

  bool element(const Element& e, const VertexRoles* roles, int face_list, RawCloud& out,
               std::string& error)
  {
    if (e.props.empty())
      return true;
    // A value takes at least two bytes ("0 "), the last one may take one.
    if (e.count > static_cast<unsigned long long>(c_.end - c_.p) / 2 + 1)
      return bad(e, 0, "more elements claimed than the file holds", error);
    if (roles) {
      out.positions.reserve(e.count);
      if (roles->normals())
        out.normals.reserve(e.count);
    }
    for (unsigned long long i = 0; i < e.count; ++i) {
      float v[6] = {0, 0, 0, 0, 0, 0};
      for (int k = 0; k < static_cast<int>(e.props.size()); ++k) {
        const Property& p = e.props[k];
        c_.skipSpace();
        if (!p.list) {
          float f = 0.f;
          double d = 0.0;
          const bool ok = p.type == Scalar::Float32 ? c_.readFloat(f) : c_.readDouble(d);
          if (!ok || !c_.atTokenEnd())
            return bad(e, i, "expected a number", error);
          if (p.type != Scalar::Float32)
            f = static_cast<float>(d);
          if (roles)
            for (int r = 0; r < 6; ++r)
              if (roles->index[r] == k)
                v[r] = f;
          continue;
        }
        long long n = 0;
        if (!c_.readLong(n) || n < 0 || !c_.atTokenEnd())
          return bad(e, i, "bad list count", error);
        if (n > (c_.end - c_.p) / 2)
          return bad(e, i, "list longer than the file", error);
        pcl::Vertices poly;
        if (k == face_list)
          poly.vertices.resize(static_cast<std::size_t>(n));
        for (long long j = 0; j < n; ++j) {
          c_.skipSpace();
          if (k == face_list) {
            long long idx = 0;
            if (!c_.readLong(idx) || idx < 0 || !c_.atTokenEnd()
                || idx > std::numeric_limits<pcl::index_t>::max())
              return bad(e, i, "bad vertex index", error);
            poly.vertices[static_cast<std::size_t>(j)] = static_cast<pcl::index_t>(idx);
          } else {
            double d;
            if (!c_.readDouble(d) || !c_.atTokenEnd())
              return bad(e, i, "expected a number", error);
          }
        }
        if (k == face_list)
          out.polygons.push_back(std::move(poly));
      }
      if (roles)
        out.add(v, roles->normals());
    }
    return true;
  }

private:
  bool bad(const Element& e, unsigned long long i, const char* why, std::string& error)
  {
    error = where(path_, c_.line) + ": PLY " + e.name + " " + std::to_string(i) + ": "
            + (c_.atEnd() ? "file ends early (truncated?)" : why);
    return false;
  }

  const std::string& path_;
  TextCursor c_;
};

} // namespace

bool
readPly(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
        std::string& error)
{
  PlyHeader h;
  if (!parsePlyHeader(path, bytes, h, error))
    return false;
  int vertex = -1;
  for (int i = 0; i < static_cast<int>(h.elements.size()); ++i)
    if (h.elements[i].name == "vertex") {
      if (vertex >= 0) {
        error = path + ": PLY header has two vertex elements";
        return false;
      }
      vertex = i;
    }
  VertexRoles roles;
  if (vertex < 0 || !findRoles(h.elements[vertex], roles)) {
    error = path + ": PLY file has no vertex x, y, z properties";
    return false;
  }
  if (h.elements[vertex].count
      > static_cast<unsigned long long>(std::numeric_limits<pcl::index_t>::max())) {
    error = path + ": PLY file has more vertices than 32-bit indices can address";
    return false;
  }
  std::size_t header_lines = 1;
  for (const char* q = bytes.data(); q < h.data; ++q)
    header_lines += *q == '\n';
  BinaryBody binary(path, h, bytes);
  AsciiBody ascii(path, h, bytes, header_lines);
  bool have_faces = false;
  for (int i = 0; i < static_cast<int>(h.elements.size()); ++i) {
    const Element& e = h.elements[i];
    const int face_list = faces && !have_faces && e.name == "face" ? faceList(e) : -1;
    const VertexRoles* r = i == vertex ? &roles : nullptr;
    const bool ok = h.encoding == Encoding::Ascii
                      ? ascii.element(e, r, face_list, out, error)
                      : binary.element(e, r, face_list, out, error);
    if (!ok)
      return false;
    have_faces = have_faces || face_list >= 0;
    // Nothing after what was asked for is read: trailing elements cost nothing.
    if (i >= vertex && (!faces || have_faces))
      break;
  }
  return true;
}

} // namespace io
} // namespace pcl_consensus
