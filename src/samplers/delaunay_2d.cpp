/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/delaunay_2d.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_consensus {

namespace delaunay_predicates {

__extension__ typedef __int128 Int128; // GCC/Clang; -Wpedantic-clean

namespace {

/** inCircle(), inlined into the cavity search (~9 tests per inserted point): the call
 * cost ~15% of a test. */
inline int
delaunayInCircleSign(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by,
                     std::int64_t cx, std::int64_t cy, std::int64_t dx, std::int64_t dy)
{
  // Differences ≤ 2^29, lifts and 2x2 minors ≤ 2^59 (int64), products ≤ 2^118, the sum
  // ≤ 2^120: exact in 128 bits.
  const std::int64_t adx = ax - dx, ady = ay - dy;
  const std::int64_t bdx = bx - dx, bdy = by - dy;
  const std::int64_t cdx = cx - dx, cdy = cy - dy;
  const std::int64_t alift = adx * adx + ady * ady;
  const std::int64_t blift = bdx * bdx + bdy * bdy;
  const std::int64_t clift = cdx * cdx + cdy * cdy;
  const Int128 det = Int128(alift) * (bdx * cdy - cdx * bdy)
                     + Int128(blift) * (cdx * ady - adx * cdy)
                     + Int128(clift) * (adx * bdy - bdx * ady);
  return (det > 0) - (det < 0);
}

/** std::llround(x) for finite |x| < 2^62, inline (the libm call was ~3% of a
 * triangulation): truncate, then the remainder x − t is exact (Sterbenz for |x| ≥ 1,
 * t = 0 below) and decides the rounding, halves away from zero as llround. */
inline std::int64_t
delaunayRoundHalfAway(double x)
{
  const auto t = static_cast<std::int64_t>(x);
  const double f = x - static_cast<double>(t);
  return f >= 0.5 ? t + 1 : (f <= -0.5 ? t - 1 : t);
}

} // namespace

int
inCircle(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by,
         std::int64_t cx, std::int64_t cy, std::int64_t dx, std::int64_t dy)
{
  return delaunayInCircleSign(ax, ay, bx, by, cx, cy, dx, dy);
}

} // namespace delaunay_predicates

using delaunay_predicates::delaunayInCircleSign;
using delaunay_predicates::delaunayRoundHalfAway;
using delaunay_predicates::inCircle;
using delaunay_predicates::orient;

std::int32_t
Delaunay2D::newTri()
{
  if (!free_.empty()) {
    const std::int32_t t = free_.back();
    free_.pop_back();
    return t;
  }
  tris_.push_back(Tri{});
  conflict_mark_.push_back(0);
  tested_mark_.push_back(0);
  return static_cast<std::int32_t>(tris_.size() - 1);
}

bool
Delaunay2D::conflicts(std::int32_t t, std::int32_t p) const
{
  const Tri& tr = tris_[static_cast<std::size_t>(t)];
  const std::int64_t px = sx_[static_cast<std::size_t>(p)];
  const std::int64_t py = sy_[static_cast<std::size_t>(p)];
  for (int i = 0; i < 3; ++i)
    if (tr.v[i] == kInfinite) {
      // Ghost (a, b, ∞): its "circumdisk" is the open half-plane left of a -> b (outside
      // the hull) plus the open edge ab.
      const auto a = static_cast<std::size_t>(tr.v[(i + 1) % 3]);
      const auto b = static_cast<std::size_t>(tr.v[(i + 2) % 3]);
      const int o = orient(sx_[a], sy_[a], sx_[b], sy_[b], px, py);
      if (o != 0)
        return o > 0;
      // Collinear: strictly between a and b?
      const std::int64_t d1
        = (px - sx_[a]) * (sx_[b] - sx_[a]) + (py - sy_[a]) * (sy_[b] - sy_[a]);
      const std::int64_t d2
        = (px - sx_[b]) * (sx_[a] - sx_[b]) + (py - sy_[b]) * (sy_[a] - sy_[b]);
      return d1 > 0 && d2 > 0;
    }
  const auto a = static_cast<std::size_t>(tr.v[0]);
  const auto b = static_cast<std::size_t>(tr.v[1]);
  const auto c = static_cast<std::size_t>(tr.v[2]);
  return delaunayInCircleSign(sx_[a], sy_[a], sx_[b], sy_[b], sx_[c], sy_[c], px, py) > 0;
}

std::int32_t
Delaunay2D::locate(std::int32_t p, std::int32_t start, std::int32_t& duplicate) const
{
  duplicate = -1;
  const std::int64_t px = sx_[static_cast<std::size_t>(p)];
  const std::int64_t py = sy_[static_cast<std::size_t>(p)];
  std::int32_t cur = start;
  // Visibility walk; it terminates on a Delaunay triangulation (Edelsbrunner), the cap
  // is a safety net only.
  const std::size_t cap = 4 * tris_.size() + 16;
  for (std::size_t step = 0; step < cap; ++step) {
    const Tri& t = tris_[static_cast<std::size_t>(cur)];
    int exit_edge = -1;
    for (int e = 0; e < 3; ++e) {
      const auto a = static_cast<std::size_t>(t.v[(e + 1) % 3]);
      const auto b = static_cast<std::size_t>(t.v[(e + 2) % 3]);
      if (orient(sx_[a], sy_[a], sx_[b], sy_[b], px, py) < 0) {
        exit_edge = e;
        break;
      }
    }
    if (exit_edge < 0) {
      for (int e = 0; e < 3; ++e) {
        const auto a = static_cast<std::size_t>(t.v[e]);
        if (sx_[a] == px && sy_[a] == py)
          duplicate = t.v[e];
      }
      return cur;
    }
    const std::int32_t next = t.nb[exit_edge];
    const Tri& n = tris_[static_cast<std::size_t>(next)];
    if (n.v[0] == kInfinite || n.v[1] == kInfinite || n.v[2] == kInfinite)
      return next; // p is strictly outside the hull edge: that ghost conflicts
    cur = next;
  }
  // Not reached on valid input; scan everything rather than fail.
  for (std::size_t t = 0; t < tris_.size(); ++t) {
    if (tris_[t].v[0] == kFreeSlot)
      continue;
    for (int e = 0; e < 3; ++e) {
      const std::int32_t a = tris_[t].v[e];
      if (a != kInfinite && sx_[static_cast<std::size_t>(a)] == px
          && sy_[static_cast<std::size_t>(a)] == py) {
        duplicate = a;
        return static_cast<std::int32_t>(t);
      }
    }
  }
  for (std::size_t t = 0; t < tris_.size(); ++t)
    if (tris_[t].v[0] != kFreeSlot && conflicts(static_cast<std::int32_t>(t), p))
      return static_cast<std::int32_t>(t);
  return -1;
}

void
Delaunay2D::insert(std::int32_t p, std::int32_t start)
{
  // Cavity: the connected set of triangles in conflict with p, grown from start.
  if (++mark_ == 0) {
    std::fill(conflict_mark_.begin(), conflict_mark_.end(), 0u);
    std::fill(tested_mark_.begin(), tested_mark_.end(), 0u);
    mark_ = 1;
  }
  stack_.clear();
  boundary_.clear();
  stack_.push_back(start);
  conflict_mark_[static_cast<std::size_t>(start)] = mark_;
  tested_mark_[static_cast<std::size_t>(start)] = mark_;
  while (!stack_.empty()) {
    const std::int32_t t = stack_.back();
    stack_.pop_back();
    free_.push_back(t); // reused only after the new triangles are linked, see below
    for (int e = 0; e < 3; ++e) {
      const std::int32_t nb = tris_[static_cast<std::size_t>(t)].nb[e];
      const auto nbs = static_cast<std::size_t>(nb);
      if (conflict_mark_[nbs] == mark_)
        continue;
      if (tested_mark_[nbs] != mark_) {
        tested_mark_[nbs] = mark_;
        if (conflicts(nb, p)) {
          conflict_mark_[nbs] = mark_;
          stack_.push_back(nb);
          continue;
        }
      }
      const Tri& tt = tris_[static_cast<std::size_t>(t)];
      const Tri& on = tris_[nbs];
      int oe = 0;
      while (on.nb[oe] != t)
        ++oe;
      boundary_.push_back({tt.v[(e + 1) % 3], tt.v[(e + 2) % 3], nb, oe});
    }
  }
  // The dead triangles are now on free_: reuse them for the new ones (a cavity of m
  // triangles has m + 2 boundary edges, so two more are created).
  created_.clear();
  const std::size_t sentinel_slot = sx_.size(); // start_of_ index of ∞
  for (const BoundaryEdge& be : boundary_) {
    const std::int32_t t = newTri();
    Tri& nt = tris_[static_cast<std::size_t>(t)];
    nt.v[0] = be.u;
    nt.v[1] = be.w;
    nt.v[2] = p;
    nt.nb[2] = be.outside;
    tris_[static_cast<std::size_t>(be.outside)].nb[be.outside_edge] = t;
    start_of_[be.u == kInfinite ? sentinel_slot : static_cast<std::size_t>(be.u)] = t;
    created_.push_back(t);
  }
  // Link the fan: (u, w, p) meets (w, x, p) across w–p.
  for (const std::int32_t t : created_) {
    Tri& nt = tris_[static_cast<std::size_t>(t)];
    const std::int32_t w = nt.v[1];
    const std::int32_t next
      = start_of_[w == kInfinite ? sentinel_slot : static_cast<std::size_t>(w)];
    nt.nb[0] = next;
    tris_[static_cast<std::size_t>(next)].nb[1] = t;
    if (nt.v[0] != kInfinite && nt.v[1] != kInfinite) {
      last_ = t;
      vertex_tri_[static_cast<std::size_t>(nt.v[0])] = t;
      vertex_tri_[static_cast<std::size_t>(nt.v[1])] = t;
      vertex_tri_[static_cast<std::size_t>(p)] = t;
    }
  }
  // Leftover dead triangles (none in a valid cavity) are marked free.
  for (std::size_t i = 0; i < free_.size(); ++i)
    tris_[static_cast<std::size_t>(free_[i])].v[0] = kFreeSlot;
}

bool
Delaunay2D::triangulate(const Eigen::Vector2d* points, std::size_t n,
                        const std::uint32_t* near)
{
  faces_.clear();
  tris_.clear();
  free_.clear();
  conflict_mark_.clear();
  tested_mark_.clear();
  mark_ = 0;
  duplicates_ = 0;
  last_ = -1;
  sx_.resize(n);
  sy_.resize(n);
  duplicate_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    duplicate_of_[i] = static_cast<std::uint32_t>(i);
  if (n >= (std::size_t(1) << 31))
    return false;
  double extent = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(points[i].x()) || !std::isfinite(points[i].y()))
      return false;
    extent = std::max(extent, std::max(std::abs(points[i].x()), std::abs(points[i].y())));
  }
  if (n < 3 || extent == 0.0) {
    if (n >= 2)
      for (std::size_t i = 1; i < n; ++i)
        if (extent == 0.0) {
          duplicate_of_[i] = 0;
          ++duplicates_;
        }
    return true;
  }
  // extent = m·2^e with m in [0.5, 1): s = 2^(28 − e) maps it to m·2^28 < 2^28, exactly.
  int e = 0;
  std::frexp(extent, &e);
  scale_ = std::ldexp(1.0, 28 - e);
  for (std::size_t i = 0; i < n; ++i) {
    sx_[i] = delaunayRoundHalfAway(points[i].x() * scale_);
    sy_[i] = delaunayRoundHalfAway(points[i].y() * scale_);
  }
  start_of_.resize(n + 1);
  vertex_tri_.assign(n, -1);

  // First triangle: point 0, the first point distinct from it, the first point off
  // their line. Points skipped on the way are inserted afterwards like any other.
  std::size_t i1 = 1;
  while (i1 < n && sx_[i1] == sx_[0] && sy_[i1] == sy_[0])
    ++i1;
  std::size_t i2 = i1 + 1;
  while (i2 < n && orient(sx_[0], sy_[0], sx_[i1], sy_[i1], sx_[i2], sy_[i2]) == 0)
    ++i2;
  if (i2 >= n) {
    // Fully collinear: no triangle. Still report duplicates.
    for (std::size_t i = 1; i < n; ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (duplicate_of_[j] == j && sx_[i] == sx_[j] && sy_[i] == sy_[j]) {
          duplicate_of_[i] = static_cast<std::uint32_t>(j);
          ++duplicates_;
          break;
        }
    return true;
  }
  std::int32_t a = 0, b = static_cast<std::int32_t>(i1),
               c = static_cast<std::int32_t>(i2);
  if (orient(sx_[0], sy_[0], sx_[i1], sy_[i1], sx_[i2], sy_[i2]) < 0)
    std::swap(b, c);
  const std::int32_t r = newTri(), g0 = newTri(), g1 = newTri(), g2 = newTri();
  tris_[static_cast<std::size_t>(r)] = {{a, b, c}, {g0, g1, g2}};
  tris_[static_cast<std::size_t>(g0)] = {{c, b, kInfinite}, {g2, g1, r}};
  tris_[static_cast<std::size_t>(g1)] = {{a, c, kInfinite}, {g0, g2, r}};
  tris_[static_cast<std::size_t>(g2)] = {{b, a, kInfinite}, {g1, g0, r}};
  last_ = r;
  vertex_tri_[static_cast<std::size_t>(a)] = vertex_tri_[static_cast<std::size_t>(b)]
    = vertex_tri_[static_cast<std::size_t>(c)] = r;

  for (std::size_t i = 1; i < n; ++i) {
    if (i == i1 || i == i2)
      continue;
    const auto p = static_cast<std::int32_t>(i);
    // Start next to the hinted earlier point when its recorded triangle is still a live
    // real triangle at it (slots are reused, so check), else at the last one created.
    std::int32_t start = last_;
    if (near && near[i] < i) {
      const std::int32_t h = vertex_tri_[near[i]];
      if (h >= 0) {
        const Tri& ht = tris_[static_cast<std::size_t>(h)];
        const auto q = static_cast<std::int32_t>(near[i]);
        if ((ht.v[0] == q || ht.v[1] == q || ht.v[2] == q) && ht.v[0] != kInfinite
            && ht.v[1] != kInfinite && ht.v[2] != kInfinite && ht.v[0] != kFreeSlot)
          start = h;
      }
    }
    std::int32_t dup = -1;
    const std::int32_t t = locate(p, start, dup);
    if (dup >= 0 || t < 0) {
      duplicate_of_[i] = static_cast<std::uint32_t>(dup >= 0 ? dup : 0);
      ++duplicates_;
      continue;
    }
    insert(p, t);
  }
  faces_.reserve(tris_.size());
  for (const Tri& t : tris_) {
    if (t.v[0] == kFreeSlot || t.v[0] == kInfinite || t.v[1] == kInfinite
        || t.v[2] == kInfinite)
      continue;
    faces_.push_back({static_cast<std::uint32_t>(t.v[0]),
                      static_cast<std::uint32_t>(t.v[1]),
                      static_cast<std::uint32_t>(t.v[2])});
  }
  return true;
}

} // namespace pcl_consensus
