/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Legacy VTK POLYDATA reader (readers.h). Keyword lines are text in both encodings;
 * BINARY data blocks (big-endian) start right after their keyword line.
 */
#include "readers.h"
#include "scalar.h"
#include "text_cursor.h"

#include <cctype>
#include <limits>

namespace pcl_consensus {
namespace io {
namespace {

bool
vtkScalar(std::string name, Scalar& t)
{
  for (char& ch : name)
    ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  static const struct
  {
    const char* name;
    Scalar t;
  } kTypes[] = {{"char", Scalar::Int8},
                {"unsigned_char", Scalar::UInt8},
                {"short", Scalar::Int16},
                {"unsigned_short", Scalar::UInt16},
                {"int", Scalar::Int32},
                {"unsigned_int", Scalar::UInt32},
                {"vtkidtype", Scalar::Int32},
                // VTK writes its 64-bit types (and long, on LP64) as 8 bytes.
                {"long", Scalar::Int64},
                {"unsigned_long", Scalar::UInt64},
                {"vtktypeint64", Scalar::Int64},
                {"vtktypeuint64", Scalar::UInt64},
                {"float", Scalar::Float32},
                {"double", Scalar::Float64}};
  for (const auto& k : kTypes)
    if (name == k.name) {
      t = k.t;
      return true;
    }
  return false;
}

std::string
upper(std::string s)
{
  for (char& ch : s)
    ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

class VtkParser
{
public:
  VtkParser(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
            std::string& error) :
    path_(path),
    c_(bytes.data(), bytes.data() + bytes.size()), faces_(faces), out_(out), error_(error)
  {}

  bool parse()
  {
    if (!startsWith("# vtk"))
      return fail("not a legacy VTK file (no '# vtk DataFile' line)");
    c_.nextLine(); // the version
    c_.nextLine(); // the title
    const std::string encoding = upper(c_.readWord());
    if (encoding != "ASCII" && encoding != "BINARY")
      return fail("expected ASCII or BINARY, found '" + encoding + "'");
    binary_ = encoding == "BINARY";
    c_.nextLine();
    c_.skipSpace();
    if (upper(c_.readWord()) != "DATASET")
      return fail("expected a DATASET line");
    const std::string type = upper(c_.readWord());
    if (type != "POLYDATA")
      return fail("only DATASET POLYDATA is read (found '" + type + "')");
    c_.nextLine();
    bool have_points = false;
    for (;;) {
      c_.skipSpace();
      if (c_.atEnd())
        break;
      const std::string key = upper(c_.readWord());
      if (key == "POINTS") {
        if (have_points)
          return fail("two POINTS sections");
        have_points = true;
        if (!points())
          return false;
      } else if (key == "POLYGONS" || key == "TRIANGLE_STRIPS" || key == "VERTICES"
                 || key == "LINES") {
        if (!cells(key))
          return false;
      } else if (key == "POINT_DATA" || key == "CELL_DATA") {
        long long n = -1;
        // A count beyond the file's size cannot be backed by data (and would overflow
        // the size arithmetic below).
        if (!c_.readLong(n) || n < 0 || static_cast<unsigned long long>(n) > left())
          return fail("bad " + key + " count");
        attribute_count_ = static_cast<unsigned long long>(n);
        point_data_ = key == "POINT_DATA";
        c_.nextLine();
      } else if (key == "METADATA") {
        // Ends at the first blank line (VTK 5.1 writers).
        for (c_.nextLine(); !c_.atEnd() && !c_.atLineEnd(); c_.nextLine()) {
        }
      } else if (!attribute(key))
        return false;
    }
    if (!have_points)
      return fail("no POINTS section");
    if (!out_.normals.empty() && out_.normals.size() != out_.positions.size())
      out_.normals.clear(); // NORMALS of another point count: not this mesh's
    return true;
  }

private:
  bool startsWith(const char* s) const
  {
    const char* p = c_.p;
    for (; *s; ++s, ++p)
      if (p >= c_.end || std::tolower(static_cast<unsigned char>(*p)) != *s)
        return false;
    return true;
  }
  bool fail(const std::string& why)
  {
    error_ = where(path_, c_.line) + ": VTK: " + why;
    return false;
  }
  std::size_t left() const { return static_cast<std::size_t>(c_.end - c_.p); }

  /** Reads \a n reals of type \a t; \a sink(i, value) gets each (skip(): none kept).
   * Checks the claim against the bytes left first. O(n) */
  template <typename Sink> bool values(unsigned long long n, Scalar t, Sink sink)
  {
    if (binary_) {
      const std::size_t s = scalarSize(t);
      if (n > left() / s)
        return fail("data ends inside a block of " + std::to_string(n) + " values");
      const auto* p = reinterpret_cast<const unsigned char*>(c_.p);
      const bool swap = hostIsLittleEndian();
      for (unsigned long long i = 0; i < n; ++i, p += s)
        if (!sink(i, loadReal(p, t, swap)))
          return false;
      c_.p = reinterpret_cast<const char*>(p);
      return true;
    }
    if (n > left() / 2 + 1)
      return fail("claims " + std::to_string(n) + " values, more than the file holds");
    for (unsigned long long i = 0; i < n; ++i) {
      c_.skipSpace();
      double d = 0.0;
      float f = 0.f;
      bool ok;
      if (t == Scalar::Float32) {
        ok = c_.readFloat(f);
        d = f;
      } else
        ok = c_.readDouble(d);
      if (!ok || !c_.atTokenEnd())
        return fail(c_.atEnd() ? "file ends inside a data block" : "expected a number");
      if (!sink(i, d))
        return false;
    }
    return true;
  }
  bool skip(unsigned long long n, Scalar t)
  {
    return values(n, t, [](unsigned long long, double) { return true; });
  }

  bool points()
  {
    long long n = -1;
    Scalar t;
    if (!c_.readLong(n) || n < 0 || !vtkScalar(c_.readWord(), t))
      return fail("bad POINTS line");
    if (n > std::numeric_limits<pcl::index_t>::max())
      return fail("more points than 32-bit indices can address");
    c_.nextLine();
    const auto count = static_cast<unsigned long long>(n);
    if (count > left() / (binary_ ? 3 * scalarSize(t) : 6) + 1)
      return fail("POINTS claims more points than the file holds");
    return vectors(count, t, out_.positions);
  }

  /** \a n 3-vectors of type \a t into \a v (resized to n). */
  bool vectors(unsigned long long n, Scalar t, std::vector<Eigen::Vector3f>& v)
  {
    v.resize(n);
    float* dst = v.empty() ? nullptr : v[0].data();
    return values(3 * n, t, [dst](unsigned long long i, double x) {
      dst[i] = static_cast<float>(x);
      return true;
    });
  }

  /** One cell section, classic (`n size`, then n × [k, i0 .. ik-1]) or 5.1 (`n_offsets
   * n_connectivity`, then OFFSETS and CONNECTIVITY arrays). Polygons and strips are
   * kept when faces are asked for; everything else is skipped. */
  bool cells(const std::string& key)
  {
    long long n = -1, size = -1;
    if (!c_.readLong(n) || !c_.readLong(size) || n < 0 || size < 0)
      return fail("bad " + key + " line");
    c_.nextLine();
    const bool keep = faces_ && (key == "POLYGONS" || key == "TRIANGLE_STRIPS");
    std::vector<long long> offsets, connectivity;
    const char* mark = c_.p;
    const std::size_t mark_line = c_.line;
    c_.skipSpace();
    if (upper(c_.readWord()) == "OFFSETS") { // VTK 5.1
      if (!array(static_cast<unsigned long long>(n), offsets))
        return false;
      c_.skipSpace();
      if (upper(c_.readWord()) != "CONNECTIVITY")
        return fail("OFFSETS without CONNECTIVITY");
      if (!array(static_cast<unsigned long long>(size), connectivity))
        return false;
    } else {
      c_.p = mark;
      c_.line = mark_line;
      std::vector<long long> flat;
      if (!keep)
        return skip(static_cast<unsigned long long>(size), Scalar::Int32);
      if (!integers(static_cast<unsigned long long>(size), Scalar::Int32, flat))
        return false;
      // Split [k, i0 .. ik-1] records into offsets + connectivity.
      offsets.push_back(0);
      std::size_t at = 0;
      while (offsets.size() <= static_cast<std::size_t>(n)) {
        if (at >= flat.size() || flat[at] < 0
            || static_cast<unsigned long long>(flat[at]) > flat.size() - at - 1)
          return fail(key + " records do not match their size");
        const std::size_t k = static_cast<std::size_t>(flat[at]);
        connectivity.insert(connectivity.end(), flat.begin() + at + 1,
                            flat.begin() + at + 1 + k);
        at += k + 1;
        offsets.push_back(static_cast<long long>(connectivity.size()));
      }
      if (offsets.size() != static_cast<std::size_t>(n) + 1 || at != flat.size())
        return fail(key + " records do not match their size");
    }
    if (!keep)
      return true;
    return addCells(key == "TRIANGLE_STRIPS", offsets, connectivity);
  }

  /** `OFFSETS type` / `CONNECTIVITY type` line then \a n integers. */
  bool array(unsigned long long n, std::vector<long long>& v)
  {
    Scalar t;
    if (!vtkScalar(c_.readWord(), t) || isFloating(t))
      return fail("bad OFFSETS/CONNECTIVITY type");
    c_.nextLine();
    return integers(n, t, v);
  }
  /** \a n integers of type \a t, exactly (not through a double: 64-bit ids). */
  bool integers(unsigned long long n, Scalar t, std::vector<long long>& v)
  {
    if (n > left() / (binary_ ? scalarSize(t) : 2) + 1)
      return fail("claims " + std::to_string(n) + " values, more than the file holds");
    v.resize(n);
    const bool swap = hostIsLittleEndian();
    for (unsigned long long i = 0; i < n; ++i) {
      if (binary_) {
        const std::size_t s = scalarSize(t);
        const auto* p = reinterpret_cast<const unsigned char*>(c_.p);
        if (left() < s)
          return fail("data ends inside a block of " + std::to_string(n) + " values");
        if (!loadInteger(p, t, swap, v[i]))
          return fail("bad integer");
        c_.p += s;
        continue;
      }
      c_.skipSpace();
      if (!c_.readLong(v[i]) || !c_.atTokenEnd())
        return fail(c_.atEnd() ? "file ends inside a data block" : "expected an integer");
    }
    return true;
  }

  bool addCells(bool strips, const std::vector<long long>& offsets,
                const std::vector<long long>& conn)
  {
    for (std::size_t c = 0; c + 1 < offsets.size(); ++c) {
      const long long b = offsets[c], e = offsets[c + 1];
      if (b < 0 || e < b || static_cast<std::size_t>(e) > conn.size())
        return fail("cell offsets out of order or out of range");
      for (long long j = b; j < e; ++j)
        if (conn[j] < 0 || conn[j] > std::numeric_limits<pcl::index_t>::max())
          return fail("bad point index " + std::to_string(conn[j]));
      if (!strips) {
        pcl::Vertices poly;
        for (long long j = b; j < e; ++j)
          poly.vertices.push_back(static_cast<pcl::index_t>(conn[j]));
        out_.polygons.push_back(std::move(poly));
        continue;
      }
      // A strip a b c d ... is triangles (a b c), (c b d), ... : every second one
      // flipped so that all keep the strip's orientation.
      for (long long j = b; j + 2 < e; ++j) {
        pcl::Vertices tri;
        const bool odd = (j - b) % 2 == 1;
        tri.vertices = {static_cast<pcl::index_t>(conn[odd ? j + 1 : j]),
                        static_cast<pcl::index_t>(conn[odd ? j : j + 1]),
                        static_cast<pcl::index_t>(conn[j + 2])};
        out_.polygons.push_back(std::move(tri));
      }
    }
    return true;
  }

  /** A POINT_DATA / CELL_DATA attribute: NORMALS of the points are kept, the rest is
   * skipped by its declared size. */
  bool attribute(const std::string& key)
  {
    const unsigned long long n = attribute_count_;
    Scalar t = Scalar::Float32;
    if (key == "NORMALS" || key == "VECTORS" || key == "TENSORS") {
      c_.readWord(); // name
      if (!vtkScalar(c_.readWord(), t))
        return fail("bad " + key + " type");
      c_.nextLine();
      const unsigned long long per = key == "TENSORS" ? 9 : 3;
      if (key == "NORMALS" && point_data_ && n == out_.positions.size())
        return vectors(n, t, out_.normals);
      return skip(per * n, t);
    }
    if (key == "SCALARS") {
      c_.readWord();
      if (!vtkScalar(c_.readWord(), t))
        return fail("bad SCALARS type");
      long long components = 1;
      if (!c_.atLineEnd()
          && (!c_.readLong(components) || components < 1 || components > 4))
        return fail("bad SCALARS component count");
      c_.nextLine();
      const char* mark = c_.p;
      const std::size_t mark_line = c_.line;
      c_.skipSpace();
      if (upper(c_.readWord()) == "LOOKUP_TABLE")
        c_.nextLine();
      else {
        c_.p = mark;
        c_.line = mark_line;
      }
      return skip(n * static_cast<unsigned long long>(components), t);
    }
    if (key == "COLOR_SCALARS" || key == "LOOKUP_TABLE" || key == "TEXTURE_COORDINATES") {
      c_.readWord();
      long long m = -1;
      if (!c_.readLong(m) || m < 0 || m > 1 << 20)
        return fail("bad " + key + " line");
      // Colours are unsigned bytes in BINARY files and reals in [0, 1] in ASCII ones.
      t = binary_ ? Scalar::UInt8 : Scalar::Float32;
      if (key == "TEXTURE_COORDINATES" && !vtkScalar(c_.readWord(), t))
        return fail("bad TEXTURE_COORDINATES type");
      c_.nextLine();
      const unsigned long long count = key == "LOOKUP_TABLE"
                                         ? 4ULL * static_cast<unsigned long long>(m)
                                         : n * static_cast<unsigned long long>(m);
      return skip(count, t);
    }
    if (key == "FIELD") {
      c_.readWord();
      long long arrays = -1;
      if (!c_.readLong(arrays) || arrays < 0)
        return fail("bad FIELD line");
      c_.nextLine();
      for (long long a = 0; a < arrays; ++a) {
        c_.skipSpace();
        c_.readWord();
        long long comps = -1, tuples = -1;
        if (!c_.readLong(comps) || !c_.readLong(tuples) || comps < 0 || tuples < 0
            || comps > 1 << 20 || !vtkScalar(c_.readWord(), t))
          return fail("bad FIELD array line");
        c_.nextLine();
        if (static_cast<unsigned long long>(tuples) > left()
            || !skip(static_cast<unsigned long long>(comps)
                       * static_cast<unsigned long long>(tuples),
                     t))
          return fail("FIELD array larger than the file");
      }
      return true;
    }
    return fail("unknown section '" + key + "'");
  }

  const std::string& path_;
  TextCursor c_;
  bool faces_;
  RawCloud& out_;
  std::string& error_;
  bool binary_ = false;
  bool point_data_ = true;
  unsigned long long attribute_count_ = 0;
};

} // namespace

bool
readVtk(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
        std::string& error)
{
  return VtkParser(path, bytes, faces, out, error).parse();
}

} // namespace io
} // namespace pcl_consensus
