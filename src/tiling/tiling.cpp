/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/parallel.h"
#include <pcl_consensus/tiling.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>

namespace pcl_consensus {

namespace {

void
boundingBox(const std::vector<Eigen::Vector3f>& positions,
            const std::vector<std::uint32_t>& points, Eigen::Vector3d& lo,
            Eigen::Vector3d& hi)
{
  lo.setConstant(0.0);
  hi.setConstant(0.0);
  if (points.empty())
    return;
  lo = hi = positions[points[0]].cast<double>();
  for (std::uint32_t i : points) {
    lo = lo.cwiseMin(positions[i].cast<double>());
    hi = hi.cwiseMax(positions[i].cast<double>());
  }
}

/** Depth-first octree split. A box whose points all coincide (or that is tiny) is a
 * leaf whatever its count, so the recursion ends.
 */
void
splitOctree(const std::vector<Eigen::Vector3f>& positions, TileCell cell,
            std::size_t target, int depth, std::vector<TileCell>& out)
{
  const double extent = (cell.hi - cell.lo).maxCoeff();
  if (cell.points.size() <= target || depth >= 20 || !(extent > 0.0)) {
    if (!cell.points.empty())
      out.push_back(std::move(cell));
    return;
  }
  const Eigen::Vector3d mid = 0.5 * (cell.lo + cell.hi);
  TileCell child[8];
  for (int c = 0; c < 8; ++c)
    for (int a = 0; a < 3; ++a) {
      const bool upper = (c >> a) & 1;
      child[c].lo[a] = upper ? mid[a] : cell.lo[a];
      child[c].hi[a] = upper ? cell.hi[a] : mid[a];
    }
  for (std::uint32_t i : cell.points) {
    const Eigen::Vector3d p = positions[i].cast<double>();
    const int c
      = (p.x() >= mid.x()) | ((p.y() >= mid.y()) << 1) | ((p.z() >= mid.z()) << 2);
    child[c].points.push_back(i);
  }
  cell.points.clear();
  cell.points.shrink_to_fit();
  for (TileCell& c : child)
    splitOctree(positions, std::move(c), target, depth + 1, out);
}

} // namespace

std::vector<TileCell>
computeTileCells(const std::vector<Eigen::Vector3f>& positions,
                 const std::vector<std::uint32_t>& points, TilingMode mode,
                 std::size_t target, const Eigen::Vector3i& grid)
{
  std::vector<TileCell> out;
  if (points.empty())
    return out;
  target = std::max<std::size_t>(target, 1);
  TileCell all;
  boundingBox(positions, points, all.lo, all.hi);
  if (mode == TilingMode::Octree) {
    all.points = points;
    splitOctree(positions, std::move(all), target, 0, out);
    return out;
  }
  if (mode == TilingMode::Slabs) {
    int axis = 0;
    (all.hi - all.lo).maxCoeff(&axis);
    std::vector<std::uint32_t> sorted = points;
    // Ties broken by index: a deterministic order for equal coordinates.
    std::sort(sorted.begin(), sorted.end(), [&](std::uint32_t a, std::uint32_t b) {
      const float pa = positions[a][axis], pb = positions[b][axis];
      return pa != pb ? pa < pb : a < b;
    });
    // Cut indices at equal counts, moved forward past equal coordinates so that a cut
    // always falls between two distinct values.
    const std::size_t n = sorted.size(), slabs = (n + target - 1) / target;
    std::vector<std::size_t> cuts{0};
    for (std::size_t s = 1; s < slabs; ++s) {
      std::size_t c = std::max(s * n / slabs, cuts.back() + 1);
      while (c < n && positions[sorted[c]][axis] == positions[sorted[c - 1]][axis])
        ++c;
      if (c < n)
        cuts.push_back(c);
    }
    cuts.push_back(n);
    for (std::size_t s = 0; s + 1 < cuts.size(); ++s) {
      TileCell c = all;
      if (s > 0)
        c.lo[axis] = out.back().hi[axis];
      if (s + 2 < cuts.size())
        c.hi[axis] = 0.5
                     * (static_cast<double>(positions[sorted[cuts[s + 1] - 1]][axis])
                        + positions[sorted[cuts[s + 1]]][axis]);
      c.points.assign(sorted.begin() + static_cast<long>(cuts[s]),
                      sorted.begin() + static_cast<long>(cuts[s + 1]));
      out.push_back(std::move(c));
    }
    return out;
  }
  // Grid: boundaries lo + k·(hi − lo)/n, computed once per k so neighbours share them.
  const Eigen::Vector3i n = grid.cwiseMax(Eigen::Vector3i::Ones());
  std::vector<TileCell> cells(static_cast<std::size_t>(n.prod()));
  std::vector<double> bounds[3];
  for (int a = 0; a < 3; ++a)
    for (int k = 0; k <= n[a]; ++k)
      bounds[a].push_back(k == n[a] ? all.hi[a]
                                    : all.lo[a] + (all.hi[a] - all.lo[a]) * k / n[a]);
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        TileCell& c = cells[static_cast<std::size_t>((z * n.y() + y) * n.x() + x)];
        c.lo = Eigen::Vector3d(bounds[0][x], bounds[1][y], bounds[2][z]);
        c.hi = Eigen::Vector3d(bounds[0][x + 1], bounds[1][y + 1], bounds[2][z + 1]);
      }
  for (std::uint32_t i : points) {
    int k[3];
    for (int a = 0; a < 3; ++a) {
      const auto it = std::upper_bound(bounds[a].begin() + 1, bounds[a].end() - 1,
                                       static_cast<double>(positions[i][a]));
      k[a] = static_cast<int>(it - bounds[a].begin()) - 1;
    }
    cells[static_cast<std::size_t>((k[2] * n.y() + k[1]) * n.x() + k[0])]
      .points.push_back(i);
  }
  for (TileCell& c : cells)
    if (!c.points.empty())
      out.push_back(std::move(c));
  return out;
}

std::vector<TileFace>
computeTileFaces(const std::vector<TileCell>& cells)
{
  std::vector<TileFace> faces;
  for (std::uint32_t i = 0; i < cells.size(); ++i)
    for (std::uint32_t j = i + 1; j < cells.size(); ++j)
      for (int a = 0; a < 3; ++a) {
        const TileCell& ci = cells[i];
        const TileCell& cj = cells[j];
        double coord;
        if (ci.hi[a] == cj.lo[a])
          coord = ci.hi[a];
        else if (cj.hi[a] == ci.lo[a])
          coord = ci.lo[a];
        else
          continue;
        TileFace f;
        f.i = i;
        f.j = j;
        f.axis = a;
        f.coord = coord;
        bool overlap = true;
        for (int b = 0; b < 3; ++b) {
          if (b == a) {
            f.lo[b] = f.hi[b] = coord;
            continue;
          }
          f.lo[b] = std::max(ci.lo[b], cj.lo[b]);
          f.hi[b] = std::min(ci.hi[b], cj.hi[b]);
          // Positive overlap, or both cells flat in this axis (a planar cloud).
          const bool flat = ci.lo[b] == ci.hi[b] && cj.lo[b] == cj.hi[b];
          overlap = overlap && (f.hi[b] > f.lo[b] || (flat && f.hi[b] == f.lo[b]));
        }
        if (!overlap)
          continue;
        f.size = std::min(ci.hi[a] - ci.lo[a], cj.hi[a] - cj.lo[a]);
        faces.push_back(f);
      }
  return faces;
}

bool
inTileBand(const TileFace& face, const Eigen::Vector3f& p, double half_width)
{
  for (int b = 0; b < 3; ++b) {
    const double x = p[b];
    if (b == face.axis) {
      if (!(std::abs(x - face.coord) < half_width))
        return false;
    } else if (x < face.lo[b] - half_width || x > face.hi[b] + half_width)
      return false;
  }
  return true;
}

std::vector<std::vector<std::uint32_t>>
colourTileFaces(const std::vector<TileFace>& faces)
{
  const auto overlap = [](const TileFace& a, const TileFace& b) {
    for (int k = 0; k < 3; ++k)
      if (a.hi[k] + a.width < b.lo[k] - b.width || b.hi[k] + b.width < a.lo[k] - a.width)
        return false;
    return true;
  };
  std::vector<std::uint32_t> colour(faces.size(), 0);
  std::vector<std::vector<std::uint32_t>> classes;
  std::vector<bool> taken;
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    taken.assign(classes.size() + 1, false);
    for (std::uint32_t g = 0; g < f; ++g)
      if (overlap(faces[f], faces[g]))
        taken[colour[g]] = true;
    colour[f] = static_cast<std::uint32_t>(std::find(taken.begin(), taken.end(), false)
                                           - taken.begin());
    if (colour[f] == classes.size())
      classes.emplace_back();
    classes[colour[f]].push_back(f);
  }
  return classes;
}

std::vector<std::uint32_t>
findBandCracks(const std::vector<const Triangles*>& meshes,
               const std::vector<Eigen::Vector3f>& positions,
               const std::vector<TileFace>& faces,
               const std::vector<std::uint8_t>& data_hole,
               const std::vector<std::uint8_t>& near_band, unsigned threads)
{
  // An edge whose midpoint is in a band, of half width w >= w_min, has both ends within
  // 2w of it when it is shorter than 2 w_min: with near_band (within 2w) flagged, every
  // other edge is dropped unread, and with it its twin (same ends): exact, and the sort
  // below then holds the bands' edges only instead of the whole mesh's.
  double min_width = std::numeric_limits<double>::max();
  for (const TileFace& f : faces)
    min_width = std::min(min_width, f.width);
  const bool filter = near_band.size() == positions.size() && !faces.empty();
  const float long_edge_sq = static_cast<float>(4.0 * min_width * min_width);
  // Directed edges packed as (from << 32 | to), and the same edges reversed: an edge has
  // a twin iff it is among the reversed ones, so after one sort of each (integers) the
  // boundary edges are their set difference, a linear merge (a binary search per edge
  // missed the cache ~20 times). Collected per thread in triangle order, mesh by mesh.
  std::size_t total = 0;
  for (const Triangles* tris : meshes)
    total += tris->size();
  const int nthreads = threadCount(threads, total / 65536 + 1);
  std::vector<std::vector<std::uint64_t>> parts(static_cast<std::size_t>(nthreads));
#pragma omp parallel num_threads(nthreads)
  {
    std::vector<std::uint64_t>& mine
      = parts[static_cast<std::size_t>(omp_get_thread_num())];
    for (const Triangles* tris : meshes) {
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(tris->size()); ++i) {
        const Triangle& t = (*tris)[static_cast<std::size_t>(i)];
        for (int k = 0; k < 3; ++k) {
          const VertexIndex a = t.v[k], b = t.v[(k + 1) % 3];
          if (filter && !near_band[a] && !near_band[b]
              && (positions[a] - positions[b]).squaredNorm() < long_edge_sq)
            continue;
          mine.push_back(std::uint64_t(a) << 32 | b);
        }
      }
    }
  }
  std::vector<std::uint64_t> directed;
  for (const std::vector<std::uint64_t>& part : parts)
    directed.insert(directed.end(), part.begin(), part.end());
  parts.clear();
  std::vector<std::uint64_t> reversed(directed.size());
  for (std::size_t i = 0; i < directed.size(); ++i)
    reversed[i] = directed[i] << 32 | directed[i] >> 32;
#pragma omp parallel sections num_threads(std::min(nthreads, 2))
  {
#pragma omp section
    std::sort(directed.begin(), directed.end());
#pragma omp section
    std::sort(reversed.begin(), reversed.end());
  }
  // Sets, as the result is: an edge listed twice (two faces on one side) is one edge.
  directed.erase(std::unique(directed.begin(), directed.end()), directed.end());
  reversed.erase(std::unique(reversed.begin(), reversed.end()), reversed.end());
  std::vector<std::uint64_t> boundary;
  std::set_difference(directed.begin(), directed.end(), reversed.begin(), reversed.end(),
                      std::back_inserter(boundary));
  std::vector<std::uint32_t> crack;
  for (const std::uint64_t e : boundary) {
    const VertexIndex a = static_cast<VertexIndex>(e >> 32);
    const VertexIndex b = static_cast<VertexIndex>(e & 0xFFFFFFFFu);
    if (data_hole[a] && data_hole[b])
      continue;
    const Eigen::Vector3f m = 0.5f * (positions[a] + positions[b]);
    for (const TileFace& f : faces)
      if (inTileBand(f, m, f.width)) {
        crack.push_back(a);
        crack.push_back(b);
        break;
      }
  }
  std::sort(crack.begin(), crack.end());
  crack.erase(std::unique(crack.begin(), crack.end()), crack.end());
  return crack;
}

} // namespace pcl_consensus

namespace pcl_consensus {

std::vector<std::uint32_t>
largestFanFaces(const Triangles& all)
{
  std::vector<std::uint32_t> kept(all.size());
  for (std::uint32_t f = 0; f < all.size(); ++f)
    kept[f] = f;
  for (;;) {
    // Corners sorted by vertex; faces around a vertex are joined (union-find over face
    // ids) when they share an edge at it, i.e. the next vertex of one is the previous of
    // the other.
    struct Corner
    {
      VertexIndex v, next, prev;
      std::uint32_t face;
    };
    std::vector<Corner> corners;
    corners.reserve(3 * kept.size());
    for (std::uint32_t f = 0; f < kept.size(); ++f) {
      const Triangle& t = all[kept[f]];
      for (int k = 0; k < 3; ++k)
        corners.push_back({t.v[k], t.v[(k + 1) % 3], t.v[(k + 2) % 3], f});
    }
    std::sort(corners.begin(), corners.end(), [](const Corner& a, const Corner& b) {
      return a.v != b.v ? a.v < b.v : a.face < b.face;
    });
    std::vector<bool> drop(kept.size(), false);
    std::vector<std::uint32_t> parent, size;
    for (std::size_t b = 0, e; b < corners.size(); b = e) {
      e = b;
      while (e < corners.size() && corners[e].v == corners[b].v)
        ++e;
      const std::size_t n = e - b;
      if (n < 2)
        continue;
      parent.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        parent[i] = static_cast<std::uint32_t>(i);
      const auto find = [&](std::uint32_t x) {
        while (parent[x] != x)
          x = parent[x] = parent[parent[x]];
        return x;
      };
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j)
          if (corners[b + i].next == corners[b + j].prev
              || corners[b + i].prev == corners[b + j].next)
            parent[find(static_cast<std::uint32_t>(i))]
              = find(static_cast<std::uint32_t>(j));
      size.assign(n, 0);
      std::size_t roots = 0;
      for (std::size_t i = 0; i < n; ++i)
        roots += size[find(static_cast<std::uint32_t>(i))]++ == 0;
      if (roots < 2)
        continue;
      std::uint32_t best = find(0);
      for (std::size_t i = 1; i < n; ++i) {
        const std::uint32_t r = find(static_cast<std::uint32_t>(i));
        if (size[r] > size[best])
          best = r;
      }
      for (std::size_t i = 0; i < n; ++i)
        if (find(static_cast<std::uint32_t>(i)) != best)
          drop[corners[b + i].face] = true;
    }
    std::size_t w = 0;
    for (std::size_t f = 0; f < kept.size(); ++f)
      if (!drop[f])
        kept[w++] = kept[f];
    if (w == kept.size())
      return kept;
    kept.resize(w);
  }
}

} // namespace pcl_consensus
