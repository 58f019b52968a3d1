/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/triangle_clash_filter.h"
#include "clash_kernel.h"
#include "core/parallel.h"

#include <pcl/console/print.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <memory>

namespace pcl_consensus {

namespace {

/** Cell coordinate of a scaled value, clamped so that no cloud can overflow int64. */
inline std::int64_t
toCell(double v)
{
  constexpr double lim = 1e18;
  if (!(v > -lim))
    return static_cast<std::int64_t>(-lim);
  if (!(v < lim))
    return static_cast<std::int64_t>(lim);
  return static_cast<std::int64_t>(std::floor(v));
}

inline std::size_t
hashCell(std::int64_t x, std::int64_t y, std::int64_t z)
{
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full;
  h ^= static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return static_cast<std::size_t>(h);
}

inline bool
finite3(const Eigen::Vector3f& p)
{
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

/** Mean edge length of the (valid) triangles, visiting at most ~2^20 of them at an even
 * stride so that reset() stays cheap on multi-million candidate sets. 0 if none. */
template <typename Get>
double
meanEdgeLength(std::size_t count, Get get, const std::vector<Eigen::Vector3f>& positions)
{
  const std::size_t stride = count / (std::size_t(1) << 20) + 1;
  double sum = 0.0;
  std::size_t edges = 0;
  const std::size_t n = positions.size();
  for (std::size_t i = 0; i < count; i += stride) {
    const Triangle& t = get(i);
    if (t[0] >= n || t[1] >= n || t[2] >= n || t.isDegenerate())
      continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& a = positions[t[k]];
      const Eigen::Vector3f& b = positions[t[(k + 1) % 3]];
      if (!finite3(a) || !finite3(b))
        continue;
      sum += (b.cast<double>() - a.cast<double>()).norm();
      ++edges;
    }
  }
  return edges > 0 ? sum / static_cast<double>(edges) : 0.0;
}

/** Longest side of \a b in double, as geometry::trianglesIntersect() computes it from the
 * triangle's (float) vertices: the box corners are those vertices' coordinates. */
inline double
clashBoxExtent(const TriangleBox& b)
{
  double e = 0.0;
  for (int k = 0; k < 3; ++k)
    e = std::max(e, static_cast<double>(b.max[k]) - static_cast<double>(b.min[k]));
  return e;
}

/** True when the boxes are apart by more than τ = kIntersectionTolerance · the larger
 * extent along some axis: exactly the box rejection that geometry::trianglesIntersect()
 * starts with (same double arithmetic, symmetric in the two), so classifyClash() would
 * return None for such a pair — boxes that far apart cannot share a vertex, and two
 * triangles sharing none clash only by intersecting. ~10 flops, against ~50 for the
 * set-up of classifyClash() before it reaches the same test. */
inline bool
clashBoxesApart(const TriangleBox& a, double extent_a, const TriangleBox& b,
                double extent_b)
{
  const double tau = geometry::kIntersectionTolerance * std::max(extent_a, extent_b);
  for (int k = 0; k < 3; ++k)
    if (static_cast<double>(b.min[k]) - static_cast<double>(a.max[k]) > tau
        || static_cast<double>(a.min[k]) - static_cast<double>(b.max[k]) > tau)
      return true;
  return false;
}

/** The operand of a pair test for \a t, from what the callers keep per triangle: its box
 * (float, exact) and that box's double extent (clashBoxExtent()). */
inline geometry::detail::ClashOperand
clashOperand(const Triangle& t, const TriangleBox& box, double extent,
             const std::vector<Eigen::Vector3f>& positions)
{
  geometry::detail::ClashOperand o;
  o.t = t;
  for (int i = 0; i < 3; ++i)
    o.p[i] = positions[t[i]].cast<double>();
  o.lo = Eigen::Vector3d(box.min[0], box.min[1], box.min[2]);
  o.hi = Eigen::Vector3d(box.max[0], box.max[1], box.max[2]);
  o.extent = extent;
  return o;
}

/** geometry::classifyClash(a.t, b.t, positions, fold angle) for two operands with
 * in-range indices and finite positions whose boxes are not apart (clashBoxesApart()),
 * \a tan_fold = geometry::detail::foldTangent(fold angle): the same result, without
 * the per-pair validation, conversions and box measures. */
inline geometry::ClashType
clashOfNear(const geometry::detail::ClashOperand& a, const Triangle& a_key,
            const geometry::detail::ClashOperand& b, double tan_fold)
{
  if (a.t.isDegenerate() || b.t.isDegenerate())
    return geometry::ClashType::None;
  // classifyClash() orders the pair by canonical key.
  return b.t.canonical() < a_key
           ? geometry::detail::classifyOrdered(b, a, true, tan_fold)
           : geometry::detail::classifyOrdered(a, b, true, tan_fold);
}

/** Calls visit(thread, i, j) for every pair i < j of \a grid's ids whose boxes share a
 * cell and are not apart (clashBoxesApart()), unless skip(i, j); ids with ok[i] == 0 are
 * not queried (they must not be in the grid). The ids are split over \a nthreads threads
 * in dynamic chunks; the grid is only read, each thread with its own query stamps, so
 * visit() runs concurrently (thread in [0, nthreads)). O(Σ ids listed per query).
 */
template <typename Skip, typename Visit>
void
forEachNearPair(const TriangleBoxGrid& grid, const std::vector<TriangleBox>& boxes,
                const std::vector<double>& extents, const std::vector<std::uint8_t>& ok,
                int nthreads, Skip skip, Visit visit)
{
  const auto n = static_cast<std::ptrdiff_t>(boxes.size());
  std::exception_ptr error; // no exception may leave the OpenMP region: keep the first
#pragma omp parallel num_threads(nthreads)
  {
    TriangleBoxGrid::QueryStamps stamps;
    std::vector<std::uint32_t> near;
    const int thread = omp_get_thread_num();
#pragma omp for schedule(dynamic, 1024)
    for (std::ptrdiff_t si = 0; si < n; ++si) {
      const auto i = static_cast<std::uint32_t>(si);
      if (!ok[i])
        continue;
      try { // the stamps, the query list and visit() may allocate
        grid.query(boxes[i], near, stamps);
        for (const std::uint32_t j : near)
          if (j > i && !skip(i, j)
              && !clashBoxesApart(boxes[i], extents[i], boxes[j], extents[j]))
            visit(thread, i, j);
      } catch (...) {
#pragma omp critical(pcl_consensus_near_pairs_error)
        if (!error)
          error = std::current_exception();
      }
    }
  }
  if (error)
    std::rethrow_exception(error);
}

/** Number of distinct in-range vertices of \a candidates. O(C + n). */
std::size_t
usedVertices(const std::vector<VotedTriangle>& candidates, std::size_t n)
{
  std::vector<std::uint8_t> used(n, 0);
  std::size_t count = 0;
  for (const VotedTriangle& c : candidates)
    for (const VertexIndex v : c.triangle.v)
      if (v < n && !used[v]) {
        used[v] = 1;
        ++count;
      }
  return count;
}

} // namespace

// ---------------------------------------------------------------- TriangleBox

TriangleBox
TriangleBox::of(const Triangle& t, const std::vector<Eigen::Vector3f>& positions)
{
  TriangleBox box;
  const Eigen::Vector3f& a = positions[t[0]];
  const Eigen::Vector3f& b = positions[t[1]];
  const Eigen::Vector3f& c = positions[t[2]];
  for (int k = 0; k < 3; ++k) {
    box.min[k] = std::min(a[k], std::min(b[k], c[k]));
    box.max[k] = std::max(a[k], std::max(b[k], c[k]));
  }
  return box;
}

float
TriangleBox::extent() const
{
  return std::max(max[0] - min[0], std::max(max[1] - min[1], max[2] - min[2]));
}

// ---------------------------------------------------------------- TriangleBoxGrid

void
TriangleBoxGrid::reset(double cell_size, const Eigen::Vector3d& origin)
{
  if (!(cell_size > 0.0) || !std::isfinite(cell_size))
    cell_size = 1.0;
  cell_size_ = cell_size;
  inv_cell_ = 1.0 / cell_size;
  origin_ = origin.allFinite() ? origin : Eigen::Vector3d::Zero();
  if (table_.empty())
    table_.resize(1024);
  for (Cell& c : table_)
    c.head = kNone;
  used_ = 0;
  entries_.clear();
  large_.clear();
  ids_.clear();
  std::fill(stamps_.stamp.begin(), stamps_.stamp.end(), 0u);
  stamps_.current = 0;
  max_id_ = 0;
}

bool
TriangleBoxGrid::cellRange(const TriangleBox& box, std::int64_t lo[3],
                           std::int64_t hi[3]) const
{
  // Grown by 4·rel·extent: two boxes within the clash tolerance τ = rel·max(extents)
  // then overlap, with a factor 4 to spare for the rounding of the scaled coordinates.
  const double margin = 4.0 * geometry::kIntersectionTolerance * box.extent();
  double cells = 1.0;
  for (int k = 0; k < 3; ++k) {
    lo[k] = toCell(((static_cast<double>(box.min[k]) - origin_[k]) - margin) * inv_cell_);
    hi[k] = toCell(((static_cast<double>(box.max[k]) - origin_[k]) + margin) * inv_cell_);
    cells *= static_cast<double>(hi[k] - lo[k]) + 1.0;
  }
  return cells <= static_cast<double>(max_cells_);
}

std::size_t
TriangleBoxGrid::findSlot(std::int64_t x, std::int64_t y, std::int64_t z) const
{
  assert(!table_.empty() && (table_.size() & (table_.size() - 1)) == 0);
  const std::size_t mask = table_.size() - 1;
  std::size_t i = hashCell(x, y, z) & mask;
  while (table_[i].head != kNone
         && !(table_[i].x == x && table_[i].y == y && table_[i].z == z))
    i = (i + 1) & mask;
  return i;
}

void
TriangleBoxGrid::growTable()
{
  std::vector<Cell> old;
  old.swap(table_);
  table_.assign(old.size() * 2, Cell{0, 0, 0, kNone});
  for (const Cell& c : old)
    if (c.head != kNone)
      table_[findSlot(c.x, c.y, c.z)] = c;
}

void
TriangleBoxGrid::insert(std::uint32_t id, const TriangleBox& box)
{
  assert(id != kNone);
  ids_.push_back(id);
  max_id_ = std::max(max_id_, id + 1);
  std::int64_t lo[3], hi[3];
  if (!cellRange(box, lo, hi)) {
    large_.push_back(id);
    return;
  }
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const std::size_t slot = findSlot(x, y, z);
        Cell& cell = table_[slot];
        if (cell.head == kNone) {
          cell.x = x;
          cell.y = y;
          cell.z = z;
          ++used_;
        }
        entries_.push_back({id, cell.head});
        cell.head = static_cast<std::uint32_t>(entries_.size() - 1);
        if (2 * used_ > table_.size())
          growTable(); // load ≤ 0.5 keeps probes short
      }
}

inline void
TriangleBoxGrid::mark(std::uint32_t id, std::vector<std::uint32_t>& out,
                      QueryStamps& stamps)
{
  if (stamps.stamp[id] != stamps.current) {
    stamps.stamp[id] = stamps.current;
    out.push_back(id);
  }
}

void
TriangleBoxGrid::query(const TriangleBox& box, std::vector<std::uint32_t>& out)
{
  query(box, out, stamps_);
}

void
TriangleBoxGrid::query(const TriangleBox& box, std::vector<std::uint32_t>& out,
                       QueryStamps& stamps) const
{
  out.clear();
  if (ids_.empty())
    return;
  if (stamps.stamp.size() < max_id_)
    stamps.stamp.resize(max_id_, 0u);
  if (++stamps.current == 0) { // wrapped after 2^32 queries: restart the stamps
    std::fill(stamps.stamp.begin(), stamps.stamp.end(), 0u);
    stamps.current = 1;
  }
  for (const std::uint32_t id : large_)
    mark(id, out, stamps);
  std::int64_t lo[3], hi[3];
  if (!cellRange(box, lo, hi)) {
    for (const std::uint32_t id : ids_)
      mark(id, out, stamps);
    return;
  }
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const Cell& cell = table_[findSlot(x, y, z)];
        for (std::uint32_t e = cell.head; e != kNone; e = entries_[e].next)
          mark(entries_[e].id, out, stamps);
      }
}

// ---------------------------------------------------------------- TriangleClashFilter

TriangleClashFilter::TriangleClashFilter(std::vector<Eigen::Vector3f> positions) :
  positions_(std::move(positions)), tan_fold_(geometry::detail::foldTangent(fold_angle_))
{
  finite_.resize(positions_.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(std::numeric_limits<double>::lowest());
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    finite_[i] = finite3(positions_[i]) ? 1 : 0;
    if (finite_[i]) {
      lo = lo.cwiseMin(positions_[i].cast<double>());
      hi = hi.cwiseMax(positions_[i].cast<double>());
    }
  }
  if (lo.x() <= hi.x()) {
    origin_ = lo;
    const double extent = (hi - lo).maxCoeff();
    fallback_cell_ = extent > 0.0 ? extent / 64.0 : 1.0;
  }
  grid_.reset(fallback_cell_, origin_);
}

void
TriangleClashFilter::setFoldAngle(double radians)
{
  if (!(radians >= 0.0) || radians > 1.5707963267948966) {
    PCL_WARN(
      "[pcl_consensus::%s::setFoldAngle] fold angle %g outside [0, pi/2], clamped.\n",
      getClassName().c_str(), radians);
    radians = radians > 0.0 ? 1.5707963267948966 : 0.0;
  }
  fold_angle_ = radians;
  tan_fold_ = geometry::detail::foldTangent(fold_angle_);
}

bool
TriangleClashFilter::valid(const Triangle& t) const
{
  const std::size_t n = positions_.size();
  return t[0] < n && t[1] < n && t[2] < n && finite_[t[0]] && finite_[t[1]]
         && finite_[t[2]];
}

void
TriangleClashFilter::warnInvalid(const Triangle& t, const char* where)
{
  if (warned_)
    return;
  warned_ = true;
  PCL_WARN("[pcl_consensus::%s::%s] triangle (%u, %u, %u) has an index out of range "
           "(%zu positions) or a non-finite position; rejected (reported once).\n",
           getClassName().c_str(), where, t[0], t[1], t[2], positions_.size());
}

void
TriangleClashFilter::reset(const std::vector<VotedTriangle>& candidates)
{
  mesh_.clear();
  mesh_boxes_.clear();
  pair_tests_ = 0;
  rejections_ = 0;
  last_clash_ = geometry::ClashType::None;
  warned_ = false;
  double cell = cell_size_;
  if (!(cell > 0.0)) {
    const double mean = meanEdgeLength(
      candidates.size(),
      [&](std::size_t i) -> const Triangle& { return candidates[i].triangle; },
      positions_);
    cell = mean > 0.0 ? cell_size_factor_ * mean : fallback_cell_;
  }
  grid_.reset(cell, origin_);
  foreign_ = 0;
  // The table when there is more than one thread to run it on (not inside a parallel
  // region, a tile's cell, where the team would be one thread), and when it pays (see
  // setMaxTableCandidatesPerFace()): it tests every candidate against all candidates, the
  // lazy filter only the ones the extraction reaches (at most its faces, ~2 per vertex)
  // against M.
  table_ = threadCount(threads_, std::numeric_limits<std::size_t>::max()) > 1
           && !omp_in_parallel() && candidates.size() < std::size_t(kNoId)
           && static_cast<double>(candidates.size())
                <= table_ratio_ * 2.0
                     * static_cast<double>(usedVertices(candidates, positions_.size()));
  if (table_) {
    buildTable(candidates, cell);
  } else {
    cands_.clear();
    partner_offset_.clear();
    partners_.clear();
    in_mesh_.clear();
  }
}

void
TriangleClashFilter::buildTable(const std::vector<VotedTriangle>& candidates, double cell)
{
  const std::size_t n = candidates.size();
  cands_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    cands_[i] = candidates[i].triangle;
  // The valid candidates in Morton order of their centroids: the grid, the boxes and the
  // sweep below live in that order (ranks are scattered over the surface, so a sweep in
  // rank order would miss the cache on nearly every neighbour).
  std::vector<std::uint32_t> ids;
  std::vector<Eigen::Vector3f> centres;
  ids.reserve(n);
  centres.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Triangle& t = cands_[i];
    if (!valid(t) || t.isDegenerate())
      continue; // never in the grid: accept() rejects it first
    ids.push_back(static_cast<std::uint32_t>(i));
    centres.push_back((positions_[t[0]] + positions_[t[1]] + positions_[t[2]]) / 3.f);
  }
  const std::vector<std::uint32_t> order = geometry::mortonOrder(centres);
  const std::size_t m = order.size();
  cand_perm_.resize(m);
  cand_tris_.resize(m);
  cand_boxes_.resize(m);
  cand_extents_.resize(m);
  cand_grid_.reset(cell, origin_);
  for (std::size_t k = 0; k < m; ++k) {
    cand_perm_[k] = ids[order[k]];
    cand_tris_[k] = cands_[cand_perm_[k]];
    cand_boxes_[k] = TriangleBox::of(cand_tris_[k], positions_);
    cand_extents_[k] = clashBoxExtent(cand_boxes_[k]);
    cand_grid_.insert(static_cast<std::uint32_t>(k), cand_boxes_[k]);
  }
  // Clashing pairs per thread (as candidate ids), then CSR in both directions, each list
  // ascending.
  const int nthreads = threadCount(threads_, m / 4096 + 1);
  std::vector<std::vector<std::uint32_t>> found(static_cast<std::size_t>(nthreads));
  std::vector<std::size_t> tests(static_cast<std::size_t>(nthreads), 0);
  const std::vector<std::uint8_t> all(m, 1);
  forEachNearPair(
    cand_grid_, cand_boxes_, cand_extents_, all, nthreads,
    [](std::uint32_t, std::uint32_t) { return false; },
    [&](int thread, std::uint32_t a, std::uint32_t b) {
      ++tests[static_cast<std::size_t>(thread)];
      const Triangle& ta = cand_tris_[a];
      if (clashOfNear(
            clashOperand(ta, cand_boxes_[a], cand_extents_[a], positions_),
            ta.canonical(),
            clashOperand(cand_tris_[b], cand_boxes_[b], cand_extents_[b], positions_),
            tan_fold_)
          != geometry::ClashType::None) {
        found[static_cast<std::size_t>(thread)].push_back(cand_perm_[a]);
        found[static_cast<std::size_t>(thread)].push_back(cand_perm_[b]);
      }
    });
  for (const std::size_t t : tests)
    pair_tests_ += t;
  partner_offset_.assign(n + 1, 0);
  for (const std::vector<std::uint32_t>& f : found)
    for (const std::uint32_t i : f)
      ++partner_offset_[i + 1];
  for (std::size_t i = 0; i < n; ++i)
    partner_offset_[i + 1] += partner_offset_[i];
  partners_.resize(partner_offset_[n]);
  std::vector<std::uint32_t> fill(partner_offset_.begin(), partner_offset_.end() - 1);
  for (const std::vector<std::uint32_t>& f : found)
    for (std::size_t k = 0; k < f.size(); k += 2) {
      partners_[fill[f[k]]++] = f[k + 1];
      partners_[fill[f[k + 1]]++] = f[k];
    }
  for (std::size_t i = 0; i < n; ++i)
    std::sort(partners_.begin() + partner_offset_[i],
              partners_.begin() + partner_offset_[i + 1]);
  in_mesh_.assign(n, 0);
}

std::uint32_t
TriangleClashFilter::tableId(const Triangle& t, std::uint32_t id) const
{
  return table_ && id < cands_.size() && cands_[id] == t ? id : kNoId;
}

template <typename BoxOf, typename ExtentOf, typename Skip>
geometry::ClashType
TriangleClashFilter::firstClash(const Triangle& t, const TriangleBox& box,
                                const std::vector<std::uint32_t>& near, BoxOf box_of,
                                ExtentOf extent_of, const Triangles& tris, Skip skip)
{
  const double extent = clashBoxExtent(box);
  // t's side of the pair tests, once (t is valid: in range, finite).
  const geometry::detail::ClashOperand own = clashOperand(t, box, extent, positions_);
  const Triangle key = t.canonical();
  for (const std::uint32_t k : near) {
    if (skip(k))
      continue;
    ++pair_tests_;
    // Most grid neighbours are rejected by their boxes (a cell holds every triangle
    // near it): test that first, exactly as classifyClash() would.
    if (clashBoxesApart(box, extent, box_of(k), extent_of(k)))
      continue;
    const geometry::ClashType c = clashOfNear(
      own, key, clashOperand(tris[k], box_of(k), extent_of(k), positions_), tan_fold_);
    if (c != geometry::ClashType::None)
      return c;
  }
  return geometry::ClashType::None;
}

geometry::ClashType
TriangleClashFilter::clashWithGrid(const Triangle& t)
{
  if (table_ && foreign_ == 0)
    return geometry::ClashType::None;
  const TriangleBox box = TriangleBox::of(t, positions_);
  grid_.query(box, near_);
  const MeshBox* boxes = mesh_boxes_.data();
  return firstClash(
    t, box, near_,
    [boxes](std::uint32_t k) -> const TriangleBox& { return boxes[k].box; },
    [boxes](std::uint32_t k) { return boxes[k].extent; }, mesh_,
    [](std::uint32_t) { return false; });
}

geometry::ClashType
TriangleClashFilter::clashWithMesh(const Triangle& t, std::uint32_t id)
{
  if (!table_)
    return clashWithGrid(t);
  if (id != kNoId) {
    // A partner in M is a clash; the table holds every clashing candidate pair.
    for (std::uint32_t k = partner_offset_[id]; k < partner_offset_[id + 1]; ++k)
      if (in_mesh_[partners_[k]])
        return geometry::classifyClash(t, cands_[partners_[k]], positions_, fold_angle_);
  } else {
    // Not a table candidate (an ear): test the table's triangles in M near it.
    const TriangleBox box = TriangleBox::of(t, positions_);
    cand_grid_.query(box, near_, cand_stamps_);
    const geometry::ClashType c = firstClash(
      t, box, near_,
      [this](std::uint32_t k) -> const TriangleBox& { return cand_boxes_[k]; },
      [this](std::uint32_t k) { return cand_extents_[k]; }, cand_tris_,
      [this](std::uint32_t k) { return !in_mesh_[cand_perm_[k]]; });
    if (c != geometry::ClashType::None)
      return c;
  }
  return clashWithGrid(t);
}

bool
TriangleClashFilter::acceptImpl(const Triangle* tris, const std::uint32_t* ids,
                                std::size_t n)
{
  last_clash_ = geometry::ClashType::None;
  if (!tris || n == 0 || n > 2) {
    PCL_ERROR("[pcl_consensus::%s::accept] expected 1 or 2 triangles, got %zu.\n",
              getClassName().c_str(), tris ? n : std::size_t(0));
    ++rejections_;
    return false;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!valid(tris[i])) {
      warnInvalid(tris[i], "accept");
      ++rejections_;
      return false;
    }
  if (n == 2) {
    ++pair_tests_;
    last_clash_ = geometry::classifyClash(tris[0], tris[1], positions_, fold_angle_);
    if (last_clash_ != geometry::ClashType::None) {
      ++rejections_;
      return false;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    last_clash_ = clashWithMesh(tris[i], ids ? tableId(tris[i], ids[i]) : kNoId);
    if (last_clash_ != geometry::ClashType::None) {
      ++rejections_;
      return false;
    }
  }
  return true;
}

bool
TriangleClashFilter::accept(const Triangle* tris, std::size_t n)
{
  return acceptImpl(tris, nullptr, n);
}

bool
TriangleClashFilter::acceptCandidates(const Triangle* tris, const std::uint32_t* ids,
                                      std::size_t n)
{
  return acceptImpl(tris, ids, n);
}

void
TriangleClashFilter::insert(const Triangle& t)
{
  insertCandidate(t, kNoId);
}

void
TriangleClashFilter::insertCandidate(const Triangle& t, std::uint32_t id)
{
  if (!valid(t)) {
    warnInvalid(t, "insert");
    return;
  }
  const TriangleBox box = TriangleBox::of(t, positions_);
  const auto index = static_cast<std::uint32_t>(mesh_.size());
  mesh_.push_back(t);
  mesh_boxes_.push_back({box, clashBoxExtent(box)});
  id = tableId(t, id);
  if (id != kNoId && !t.isDegenerate())
    in_mesh_[id] = 1;
  else {
    grid_.insert(index, box);
    foreign_ += table_;
  }
}

// ---------------------------------------------------------------- counting

namespace {

/** Valid faces for counting: in range, no repeated index, finite positions. */
std::vector<std::uint8_t>
validFaces(const std::vector<Eigen::Vector3f>& positions, const Triangles& faces,
           const char* who)
{
  std::vector<std::uint8_t> ok(faces.size(), 0);
  const std::size_t n = positions.size();
  std::size_t bad = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Triangle& t = faces[i];
    ok[i] = t[0] < n && t[1] < n && t[2] < n && !t.isDegenerate()
            && finite3(positions[t[0]]) && finite3(positions[t[1]])
            && finite3(positions[t[2]]);
    bad += !ok[i];
  }
  if (bad > 0)
    PCL_WARN("[pcl_consensus::%s] %zu of %zu faces have a repeated or out-of-range index "
             "or a non-finite position; they are skipped.\n",
             who, bad, faces.size());
  return ok;
}

std::size_t
finish(std::vector<std::uint8_t>& flags, std::vector<std::uint8_t>* clashing)
{
  const std::size_t count
    = static_cast<std::size_t>(std::count(flags.begin(), flags.end(), std::uint8_t(1)));
  if (clashing)
    clashing->swap(flags);
  return count;
}

} // namespace

std::size_t
countClashingFaces(const std::vector<Eigen::Vector3f>& positions, const Triangles& faces,
                   std::vector<std::uint8_t>* clashing, double fold_angle,
                   double cell_size, unsigned threads)
{
  const std::vector<std::uint8_t> ok = validFaces(positions, faces, "countClashingFaces");
  std::vector<std::uint8_t> flags(faces.size(), 0);
  if (faces.size() >= std::size_t(0xFFFFFFFFu)) {
    PCL_ERROR("[pcl_consensus::countClashingFaces] too many faces (%zu).\n",
              faces.size());
    return finish(flags, clashing);
  }
  // Cell size and origin from the valid faces.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  std::vector<TriangleBox> boxes(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i)
    if (ok[i]) {
      boxes[i] = TriangleBox::of(faces[i], positions);
      lo
        = lo.cwiseMin(Eigen::Vector3d(boxes[i].min[0], boxes[i].min[1], boxes[i].min[2]));
    }
  if (!(lo.x() < std::numeric_limits<double>::max()))
    return finish(flags, clashing); // no valid face
  if (!(cell_size > 0.0)) {
    const double mean = meanEdgeLength(
      faces.size(), [&](std::size_t i) -> const Triangle& { return faces[i]; },
      positions);
    cell_size = mean > 0.0 ? 2.0 * mean : 1.0;
  }
  TriangleBoxGrid grid;
  grid.reset(cell_size, lo);
  for (std::size_t i = 0; i < faces.size(); ++i)
    if (ok[i])
      grid.insert(static_cast<std::uint32_t>(i), boxes[i]);
  // Each unordered pair is tested once, from its smaller id, the faces split over the
  // threads: the grid is only read (each thread has its own query stamps). A pair whose
  // two faces are already flagged cannot change the result and is skipped; the flags
  // are relaxed atomics, so which pairs get skipped depends on the timing but the flags
  // (the OR over the clashing pairs) never do.
  std::vector<double> extents(faces.size(), 0.0);
  for (std::size_t i = 0; i < faces.size(); ++i)
    extents[i] = clashBoxExtent(boxes[i]);
  std::unique_ptr<std::atomic<std::uint8_t>[]> hit(
    new std::atomic<std::uint8_t>[faces.size()]);
  for (std::size_t i = 0; i < faces.size(); ++i)
    hit[i].store(0, std::memory_order_relaxed);
  const auto flagged
    = [&hit](std::size_t i) { return hit[i].load(std::memory_order_relaxed) != 0; };
  forEachNearPair(
    grid, boxes, extents, ok, threadCount(threads, faces.size() / 4096 + 1),
    [&](std::uint32_t i, std::uint32_t j) { return flagged(i) && flagged(j); },
    [&](int, std::uint32_t i, std::uint32_t j) {
      if (geometry::classifyClash(faces[i], faces[j], positions, fold_angle)
          != geometry::ClashType::None) {
        hit[i].store(1, std::memory_order_relaxed);
        hit[j].store(1, std::memory_order_relaxed);
      }
    });
  for (std::size_t i = 0; i < faces.size(); ++i)
    flags[i] = hit[i].load(std::memory_order_relaxed);
  return finish(flags, clashing);
}

std::size_t
countClashingFacesBruteForce(const std::vector<Eigen::Vector3f>& positions,
                             const Triangles& faces, std::vector<std::uint8_t>* clashing,
                             double fold_angle)
{
  const std::vector<std::uint8_t> ok
    = validFaces(positions, faces, "countClashingFacesBruteForce");
  std::vector<std::uint8_t> flags(faces.size(), 0);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    if (!ok[i])
      continue;
    for (std::size_t j = i + 1; j < faces.size(); ++j)
      if (ok[j]
          && geometry::classifyClash(faces[i], faces[j], positions, fold_angle)
               != geometry::ClashType::None)
        flags[i] = flags[j] = 1;
  }
  return finish(flags, clashing);
}

} // namespace pcl_consensus
