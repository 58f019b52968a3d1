/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The line-oriented text formats: XYZ/PWN, OBJ and OFF (readers.h), and readWholeFile().
 */
#include "readers.h"
#include "text_cursor.h"

#include <algorithm>
#include <fstream>
#include <limits>

namespace pcl_consensus {
namespace io {

bool
readWholeFile(const std::string& path, std::string& bytes, std::string& error)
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
  bytes.resize(static_cast<std::size_t>(size));
  in.seekg(0, std::ios::beg);
  if (size > 0 && !in.read(&bytes[0], size)) {
    error = "cannot read " + path;
    return false;
  }
  return true;
}

// ---------------------------------------------------------------- XYZ / PWN
bool
readXyz(const std::string& path, const std::string& bytes, RawCloud& out,
        std::string& error)
{
  TextCursor c(bytes.data(), bytes.data() + bytes.size());
  int columns = 0;
  float v[6];
  for (; !c.atEnd(); c.nextLine()) {
    if (c.atLineEnd() || *c.p == '#')
      continue;
    int n = 0;
    while (!c.atLineEnd()) {
      if (n == 6 || !c.readFloat(v[n]) || !c.atTokenEnd()) {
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
    out.add(v, columns == 6);
  }
  return true;
}

// ---------------------------------------------------------------- OBJ
bool
readObj(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
        std::string& error)
{
  TextCursor c(bytes.data(), bytes.data() + bytes.size());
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
      out.positions.emplace_back(x, y, z);
    } else if (faces && c.p[0] == 'f' && (c.p[1] == ' ' || c.p[1] == '\t')) {
      ++c.p;
      pcl::Vertices poly;
      while (!c.atLineEnd()) {
        long long idx = 0;
        if (!c.readLong(idx) || idx == 0) {
          error = where(path, c.line) + ": bad face line";
          return false;
        }
        // "a/b/c": only the position index matters; negative indices count from the end.
        while (!c.atTokenEnd())
          ++c.p;
        const long long i
          = idx > 0 ? idx - 1 : static_cast<long long>(out.positions.size()) + idx;
        if (i < 0 || i >= static_cast<long long>(std::numeric_limits<int>::max())) {
          error = where(path, c.line) + ": face index out of range";
          return false;
        }
        poly.vertices.push_back(static_cast<pcl::index_t>(i));
      }
      out.polygons.push_back(std::move(poly));
    }
  }
  return true;
}

// ---------------------------------------------------------------- OFF
bool
readOff(const std::string& path, const std::string& bytes, bool faces, RawCloud& out,
        std::string& error)
{
  TextCursor c(bytes.data(), bytes.data() + bytes.size());
  const std::string magic = c.readWord();
  // [ST][C][N][4][n]OFF: we accept the 3D variants with optional colours and normals.
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0
      || magic.find('4') != std::string::npos || magic.find('n') != std::string::npos) {
    error = path + ": not an OFF file (header '" + magic + "')";
    return false;
  }
  const bool colours = magic.find('C') != std::string::npos;
  const bool has_normals = magic.find('N') != std::string::npos;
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
  out.positions.reserve(
    static_cast<std::size_t>(std::min<long long>(nv, (c.end - c.p) / 6)));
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
    out.add(v, has_normals);
    // Colours and texture coordinates follow on the same line: skip the rest of it.
    if (colours || texture)
      c.nextLine();
  }
  if (!faces)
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
    out.polygons.push_back(std::move(poly));
  }
  return true;
}

} // namespace io
} // namespace pcl_consensus
