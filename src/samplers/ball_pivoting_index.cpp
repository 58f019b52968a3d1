/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/ball_pivoting_index.h"

#include "samplers/ball_pivoting_index_kernels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>

namespace pcl_consensus {

namespace {
// Small leaves keep the number of distance tests near the number of hits.
constexpr std::uint32_t kLeafSize = 12;
// A median-split tree over 2^32 points is 32 levels deep; a query's stack holds at most
// two entries per level.
constexpr int kMaxStack = 96;

// A subtree of at most this many points is scanned with the 4-wide distance test instead
// of being descended: below it a box test (and its often mispredicted branch) costs
// about what scanning the points it might prune costs.
constexpr std::uint32_t kScanLimit = 48;

// Subtrees above this many points are built as separate OpenMP tasks (below it a task
// costs more than it saves).
constexpr std::uint32_t kParallelBuild = 1u << 15;

/** Nodes of a subtree over \a m points, from build()'s (size, nodes) list; a leaf when
 * \a m is not listed (only sizes up to kLeafSize can be missing: every split lists its
 * halves). O(depth). */
inline std::uint32_t
subtreeNodes(const std::vector<std::pair<std::uint32_t, std::uint32_t>>& sizes,
             std::uint32_t m)
{
  for (const auto& s : sizes)
    if (s.first == m)
      return s.second;
  return 1u;
}

/** Squared distance from \a q to the box [lo, hi] (0 inside), summed x² + (y² + z²):
 * Eigen's order for a Vector3f on x86-64, spelled out because Eigen with NEON sums
 * (x² + y²) + z², and the searches must prune alike on every platform. */
inline float
boxDistance2(const Eigen::Vector3f& q, const Eigen::Vector3f& lo,
             const Eigen::Vector3f& hi)
{
  const Eigen::Vector3f t = (lo - q).cwiseMax(q - hi).cwiseMax(0.f);
  return t.x() * t.x() + (t.y() * t.y() + t.z() * t.z());
}

/** Index of the lowest set bit of \a mask (not 0). */
inline unsigned
lowestBit(unsigned mask)
{
#if defined(__GNUC__)
  return static_cast<unsigned>(__builtin_ctz(mask));
#else
  unsigned b = 0;
  while (!(mask >> b & 1u))
    ++b;
  return b;
#endif
}

/** A float <= \a x (\a sign -1) or >= \a x (\a sign +1), within a few float ulps of
 * it: \a x moved outward by more than one float ulp (relative 2^-22, absolute 1e-30 for
 * the denormal range), then rounded to the nearest float, which moves it back by at most
 * half an ulp. */
inline float
bpaFloatOutward(double x, double sign)
{
  return static_cast<float>(x + sign * (std::abs(x) * 0x1p-22 + 1e-30));
}
} // namespace

void
BallPivotingIndex::build(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<Eigen::Vector3f>& normals,
                         const std::vector<VertexIndex>& cloud_indices, unsigned threads)
{
  const std::size_t n = points.size();
  nodes_.clear();
  spacing_.clear();
  scale_.clear();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  const int team = static_cast<int>(std::max(1u, threads));
  if (n > 0) {
    // The tree's shape depends on the sizes alone (halves of floor and ceil size), and
    // the sizes on one level differ by at most one, so the nodes of a subtree of each
    // size are known before it is built: every node's id (preorder, as a serial build
    // numbers them) is fixed up front and subtrees can be built side by side.
    // (subtree size, its number of nodes), level by level from the root's.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> sizes;
    std::vector<std::uint32_t> level{static_cast<std::uint32_t>(n)}, next;
    while (!level.empty()) {
      next.clear();
      for (std::uint32_t m : level) {
        sizes.emplace_back(m, 0u);
        if (m > kLeafSize) {
          next.push_back(m / 2);
          next.push_back(m - m / 2);
        }
      }
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      level.swap(next);
    }
    for (std::size_t i = sizes.size(); i-- > 0;) {
      const std::uint32_t m = sizes[i].first;
      sizes[i].second = m <= kLeafSize ? 1u
                                       : 1u + subtreeNodes(sizes, m / 2)
                                           + subtreeNodes(sizes, m - m / 2);
    }
    nodes_.resize(subtreeNodes(sizes, static_cast<std::uint32_t>(n)));
#pragma omp parallel num_threads(team) if (team > 1 && n > kParallelBuild)
#pragma omp single
    buildNode(order, 0, static_cast<std::uint32_t>(n), 0, points, sizes);
  }
  // Store the points in leaf order so a query touches contiguous memory; coordinates
  // also as three arrays (the 4-wide distance test loads 4 x, 4 y, 4 z), with 3 floats
  // of padding so the last 4-wide load stays inside the array.
  points_.resize(n);
  normals_.resize(n);
  cloud_indices_.resize(n);
  for (auto* soa : {&xs_, &ys_, &zs_})
    soa->assign(n + 3, 0.f);
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for num_threads(team)                                               \
  schedule(static) if (team > 1 && n > kParallelBuild)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    points_[i] = points[order[i]];
    normals_[i] = normals[order[i]];
    cloud_indices_[i] = cloud_indices[order[i]];
    xs_[i] = points_[i].x();
    ys_[i] = points_[i].y();
    zs_[i] = points_[i].z();
  }
  buildCells();
}

void
BallPivotingIndex::buildCells()
{
  cells_.assign(nodes_.size(), Cell());
  leaf_of_.assign(points_.size(), 0);
  if (nodes_.empty())
    return;
  // Point span of every subtree: children come after their parent, so a pass in
  // reverse id order sees both children first.
  for (std::size_t id = nodes_.size(); id-- > 0;) {
    Node& node = nodes_[id];
    node.first = node.leaf ? node.begin : nodes_[node.begin].first;
    node.last = node.leaf ? node.end : nodes_[node.end].last;
  }
  const float inf = std::numeric_limits<float>::infinity();
  cells_[0].lo.setConstant(-inf);
  cells_[0].hi.setConstant(inf);
  // Nodes are stored parent first, so one pass in id order sees every parent's cell
  // before its children. A child's cell is its parent's, cut at its sibling's box on the
  // split axis (the axis buildNode() chose: the widest side of the node's box); every
  // point of the sibling lies on the far side of that bound or on it.
  for (std::uint32_t id = 0; id < nodes_.size(); ++id) {
    const Node& node = nodes_[id];
    if (node.leaf) {
      for (std::uint32_t i = node.begin; i < node.end; ++i)
        leaf_of_[i] = id;
      continue;
    }
    int axis = 0;
    (node.hi - node.lo).maxCoeff(&axis);
    Cell& left = cells_[node.begin];
    Cell& right = cells_[node.end];
    left = cells_[id];
    right = cells_[id];
    left.parent = right.parent = id;
    left.hi[axis] = nodes_[node.end].lo[axis];
    right.lo[axis] = nodes_[node.begin].hi[axis];
  }
}

void
BallPivotingIndex::buildNode(
  std::vector<std::uint32_t>& order, std::uint32_t begin, std::uint32_t end,
  std::uint32_t id, const std::vector<Eigen::Vector3f>& points,
  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& sizes)
{
  Node& node = nodes_[id];
  Eigen::Vector3f lo = points[order[begin]], hi = lo;
  for (std::uint32_t i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(points[order[i]]);
    hi = hi.cwiseMax(points[order[i]]);
  }
  node.lo = lo;
  node.hi = hi;
  if (end - begin <= kLeafSize) {
    node.begin = begin;
    node.end = end;
    node.leaf = true;
    return;
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  // Ties broken by index so the tree (and every query order) is the same on any platform.
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) {
                     const float pa = points[a][axis], pb = points[b][axis];
                     return pa < pb || (pa == pb && a < b);
                   });
  node.begin = id + 1;
  node.end = id + 1 + subtreeNodes(sizes, mid - begin);
  node.leaf = false;
  // Disjoint ranges of order and nodes_: the halves of a large node are independent
  // tasks (their writes are joined by the parallel region's end).
  const std::uint32_t left = node.begin, right = node.end;
#pragma omp task if (end - begin > kParallelBuild) default(shared)                       \
  firstprivate(begin, mid, left)
  buildNode(order, begin, mid, left, points, sizes);
  buildNode(order, mid, end, right, points, sizes);
}

void
BallPivotingIndex::radiusSearch(const Eigen::Vector3f& center, float radius,
                                std::vector<std::uint32_t>& out) const
{
  if (nodes_.empty()) {
    out.clear();
    return;
  }
  out.resize(searchFrom(0, center, radius, out)); // overwrites out
}

void
BallPivotingIndex::radiusSearch(std::uint32_t hint, const Eigen::Vector3f& center,
                                float radius, std::vector<std::uint32_t>& out) const
{
  if (nodes_.empty()) {
    out.clear();
    return;
  }
  out.resize(searchFrom(climb(hint, center, radius), center, radius, out));
}

std::size_t
BallPivotingIndex::radiusSearchInto(std::uint32_t hint, const Eigen::Vector3f& center,
                                    float radius,
                                    std::vector<std::uint32_t>& buffer) const
{
  return nodes_.empty() ? 0
                        : searchFrom(climb(hint, center, radius), center, radius, buffer);
}

std::uint32_t
BallPivotingIndex::climb(std::uint32_t hint, const Eigen::Vector3f& center,
                         float radius) const
{
  std::uint32_t root = hint < leaf_of_.size() ? leaf_of_[hint] : 0;
  // The ball's extent in double with a relative margin far above the float rounding of
  // the distance test: a point outside a cell that holds it is then surely farther than
  // radius from center, so that subtree holds every point the full search would return.
  // The extent is rounded outward to float once (bpaFloatOutward), so each step of the
  // climb is one 4-wide float comparison: lo_q > lo implies center - reach > lo (and hi_q
  // < hi likewise); a cell bound equal to the rounded extent only climbs one level more,
  // which returns the same points.
  const double reach = static_cast<double>(radius) * (1.0 + 1e-4);
  const float lo_q[3]
    = {bpaFloatOutward(center[0] - reach, -1.0), bpaFloatOutward(center[1] - reach, -1.0),
       bpaFloatOutward(center[2] - reach, -1.0)};
  const float hi_q[3]
    = {bpaFloatOutward(center[0] + reach, 1.0), bpaFloatOutward(center[1] + reach, 1.0),
       bpaFloatOutward(center[2] + reach, 1.0)};
  while (root != 0) {
    const Cell& cell = cells_[root];
    if (detail::bpaBoxHolds(lo_q, hi_q, cell.lo.data(), cell.hi.data()))
      break;
    root = cell.parent;
  }
  return root;
}

std::size_t
BallPivotingIndex::searchFrom(std::uint32_t root, const Eigen::Vector3f& center,
                              float radius, std::vector<std::uint32_t>& out) const
{
  const float r2 = radius * radius;
  const detail::BpaQuery4 q(center.x(), center.y(), center.z());
  const float *xs = xs_.data(), *ys = ys_.data(), *zs = zs_.data();
  // out is a write buffer here: every 4-wide test stores all 4 indices and advances the
  // count by the number inside (no branch per point); out has room for a whole span
  // before it is scanned, and the caller cuts it to the count (or keeps it as a buffer).
  // Its old elements are just overwritten.
  std::size_t count = 0;
  if (out.size() < 64)
    out.resize(64);
  std::uint32_t* dst = out.data();
  std::array<std::uint32_t, kMaxStack> stack;
  int top = 0;
  stack[top++] = root;
  while (top > 0) {
    const std::uint32_t id = stack[--top];
    const Node& node = nodes_[id];
    // Box pruning is much tighter than split planes for thin surface samples.
    if (detail::bpaBoxOutside(q, node.lo.data(), node.hi.data(), r2))
      continue;
    const std::uint32_t begin = node.first, end = node.last;
    if (!node.leaf && end - begin > kScanLimit) {
      // Right pushed first so the left subtree is visited first: a fixed order.
      stack[top++] = node.end;
      stack[top++] = node.begin;
      continue;
    }
    if (count + (end - begin) + 4 > out.size()) {
      out.resize(2 * (count + (end - begin) + 4));
      dst = out.data();
    }
    // (p - center).squaredNorm() <= r2 for 4 points at a time: the same float
    // operations in the same order as Eigen's squaredNorm of a 3-vector, x² + (y² + z²),
    // so the same points, ascending. The padding of xs_/ys_/zs_ keeps the last load
    // inside the arrays; lanes past end are masked off.
    for (std::uint32_t i = begin; i < end; i += 4) {
      unsigned mask = detail::bpaInside4(xs, ys, zs, i, q, r2);
      if (end - i < 4)
        mask &= (1u << (end - i)) - 1u;
      dst[count] = i;
      count += mask & 1u;
      dst[count] = i + 1;
      count += (mask >> 1) & 1u;
      dst[count] = i + 2;
      count += (mask >> 2) & 1u;
      dst[count] = i + 3;
      count += mask >> 3;
    }
  }
  return count;
}

void
BallPivotingIndex::computeSpacing(unsigned k, unsigned threads)
{
  spacing_.assign(points_.size(), 0.f);
  scale_.clear(); // scales are derived from the spacings
  spacing_k_ = k;
  const auto n = static_cast<std::ptrdiff_t>(points_.size());
  const int team = static_cast<int>(std::max(1u, threads));
  std::exception_ptr error;
  // Each point's entry depends on the read-only tree alone: any thread count gives the
  // same array. An exception (bad_alloc) must not leave the parallel region.
#pragma omp parallel num_threads(team)
  {
    std::vector<float> d;
#pragma omp for schedule(static, 1024)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      try {
        nearestDistances(static_cast<std::uint32_t>(i), k, d);
        spacing_[i] = d.empty() ? 0.f : d.back();
      } catch (...) {
#pragma omp critical(pcl_consensus_bpa_index_error)
        if (!error)
          error = std::current_exception();
      }
    }
  }
  if (error) {
    spacing_.clear();
    std::rethrow_exception(error);
  }
}

void
BallPivotingIndex::computeScale(unsigned threads)
{
  scale_.clear();
  reference_spacing_ = 0.f;
  if (!hasSpacing())
    return;
  std::vector<float> smooth(points_.size(), 0.f);
  const auto n = static_cast<std::ptrdiff_t>(points_.size());
  const int team = static_cast<int>(std::max(1u, threads));
  std::exception_ptr error;
#pragma omp parallel num_threads(team)
  {
    std::vector<std::uint32_t> near;
    std::vector<float> local;
#pragma omp for schedule(static, 1024)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      if (!(spacing_[i] > 0.f))
        continue;
      try {
        radiusSearch(static_cast<std::uint32_t>(i), points_[i], 2.f * spacing_[i], near);
        local.clear();
        for (std::uint32_t j : near)
          if (spacing_[j] > 0.f)
            local.push_back(spacing_[j]);
      } catch (...) {
#pragma omp critical(pcl_consensus_bpa_index_error)
        if (!error)
          error = std::current_exception();
        continue;
      }
      if (local.empty())
        continue;
      const auto mid = local.begin() + static_cast<std::ptrdiff_t>(local.size() / 2);
      std::nth_element(local.begin(), mid, local.end());
      smooth[i] = *mid;
    }
  }
  if (error)
    std::rethrow_exception(error);
  std::vector<float> values;
  for (float s : smooth)
    if (s > 0.f)
      values.push_back(s);
  if (values.empty())
    return;
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  reference_spacing_ = *mid;
  scale_.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i)
    scale_[i] = smooth[i] > 0.f ? smooth[i] / reference_spacing_ : 1.f;
}

void
BallPivotingIndex::nearestDistances(std::uint32_t i, unsigned k,
                                    std::vector<float>& out) const
{
  out.clear();
  if (points_.size() < 2)
    return;
  k = static_cast<unsigned>(std::min<std::size_t>(k, points_.size() - 1));
  if (k == 0)
    return;
  // Sorted list of the k best squared distances; k is small (the sampler uses ~6).
  out.assign(k, std::numeric_limits<float>::infinity());
  const Eigen::Vector3f& q = points_[i];
  const auto offerValue = [&](float d2) {
    if (d2 < out[k - 1]) {
      auto pos = std::upper_bound(out.begin(), out.end(), d2);
      std::copy_backward(pos, out.end() - 1, out.end());
      *pos = d2;
    }
  };
  // Offers the points [first, last) but i, 4 at a time (bpaCloser4): dx² + (dy² + dz²)
  // in float is Eigen's squaredNorm of a Vector3f bit for bit, so these are the values a
  // plain loop would offer; lanes past last are masked off.
  const detail::BpaQuery4 q4(q.x(), q.y(), q.z());
  const auto scan = [&](std::uint32_t first, std::uint32_t last) {
    for (std::uint32_t j = first; j < last; j += 4) {
      float lane[4];
      unsigned mask
        = detail::bpaCloser4(xs_.data(), ys_.data(), zs_.data(), j, q4, out[k - 1], lane);
      if (last - j < 4)
        mask &= (1u << (last - j)) - 1u;
      if (mask == 0)
        continue;
      for (; mask != 0; mask &= mask - 1) {
        const unsigned b = lowestBit(mask);
        if (j + b != i)
          offerValue(lane[b]);
      }
    }
  };
  // Start near i, as the hinted radiusSearch() does: the points of i's own leaf bound
  // the k-th distance, and the first cell up from that leaf that holds the ball of that
  // bound holds every point that can be nearer, so the search descends only there (from
  // the root when the leaf holds fewer than k others). The search offers the leaf's
  // points again, so the list restarts: the same distances, computed the same way.
  std::uint32_t root = 0;
  const Node& own = nodes_[leaf_of_[i]];
  scan(own.begin, own.end);
  const float bound2 = out[k - 1];
  if (bound2 < std::numeric_limits<float>::infinity())
    root = climb(i, q, std::sqrt(bound2));
  out.assign(k, std::numeric_limits<float>::infinity());
  struct Entry
  {
    std::uint32_t node;
    float box_d2;
  };
  std::array<Entry, kMaxStack> stack;
  int top = 0;
  stack[top++] = {root, 0.f};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.box_d2 > out[k - 1] || e.box_d2 > bound2)
      continue;
    const Node& node = nodes_[e.node];
    const std::uint32_t first = node.first, last = node.last;
    if (node.leaf || last - first <= kScanLimit) { // scanned, as in searchFrom()
      scan(first, last);
      continue;
    }
    const Node& l = nodes_[node.begin];
    const Node& r = nodes_[node.end];
    const float dl = boxDistance2(q, l.lo, l.hi), dr = boxDistance2(q, r.lo, r.hi);
    // Nearer child on top of the stack: visited first, so the far one is often pruned.
    if (dl <= dr) {
      stack[top++] = {node.end, dr};
      stack[top++] = {node.begin, dl};
    } else {
      stack[top++] = {node.begin, dl};
      stack[top++] = {node.end, dr};
    }
  }
  for (float& d : out)
    d = std::sqrt(d);
}

} // namespace pcl_consensus
