/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/ball_pivoting.h>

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

/** Squared distance from \a q to the box [lo, hi] (0 inside). */
inline float
boxDistance2(const Eigen::Vector3f& q, const Eigen::Vector3f& lo,
             const Eigen::Vector3f& hi)
{
  return (lo - q).cwiseMax(q - hi).cwiseMax(0.f).squaredNorm();
}
} // namespace

void
BallPivotingIndex::build(const std::vector<Eigen::Vector3f>& points,
                         const std::vector<Eigen::Vector3f>& normals,
                         const std::vector<VertexIndex>& cloud_indices)
{
  const std::size_t n = points.size();
  nodes_.clear();
  spacing_.clear();
  scale_.clear();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  if (n > 0) {
    nodes_.reserve(2 * (n / kLeafSize + 1));
    buildNode(order, 0, static_cast<std::uint32_t>(n), points);
  }
  // Store the points in leaf order so a query touches contiguous memory.
  points_.resize(n);
  normals_.resize(n);
  cloud_indices_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    points_[i] = points[order[i]];
    normals_[i] = normals[order[i]];
    cloud_indices_[i] = cloud_indices[order[i]];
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

std::uint32_t
BallPivotingIndex::buildNode(std::vector<std::uint32_t>& order, std::uint32_t begin,
                             std::uint32_t end,
                             const std::vector<Eigen::Vector3f>& points)
{
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3f lo = points[order[begin]], hi = lo;
  for (std::uint32_t i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(points[order[i]]);
    hi = hi.cwiseMax(points[order[i]]);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (end - begin <= kLeafSize) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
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
  const std::uint32_t left = buildNode(order, begin, mid, points);
  const std::uint32_t right = buildNode(order, mid, end, points);
  nodes_[id].begin = left;
  nodes_[id].end = right;
  nodes_[id].leaf = false;
  return id;
}

void
BallPivotingIndex::radiusSearch(const Eigen::Vector3f& center, float radius,
                                std::vector<std::uint32_t>& out) const
{
  out.clear();
  if (nodes_.empty())
    return;
  searchFrom(0, center, radius, out);
}

void
BallPivotingIndex::radiusSearch(std::uint32_t hint, const Eigen::Vector3f& center,
                                float radius, std::vector<std::uint32_t>& out) const
{
  out.clear();
  if (nodes_.empty())
    return;
  std::uint32_t root = hint < leaf_of_.size() ? leaf_of_[hint] : 0;
  // In double with a relative margin far above the float rounding of the distance test:
  // a point outside the cell is then surely farther than radius from center, so the
  // subtree holds every point the full search would return.
  const double reach = static_cast<double>(radius) * (1.0 + 1e-4);
  while (root != 0) {
    const Cell& cell = cells_[root];
    bool inside = true;
    for (int k = 0; k < 3 && inside; ++k) {
      const double c = center[k];
      inside = c - reach > cell.lo[k] && c + reach < cell.hi[k];
    }
    if (inside)
      break;
    root = cell.parent;
  }
  searchFrom(root, center, radius, out);
}

void
BallPivotingIndex::searchFrom(std::uint32_t root, const Eigen::Vector3f& center,
                              float radius, std::vector<std::uint32_t>& out) const
{
  const float r2 = radius * radius;
  std::array<std::uint32_t, kMaxStack> stack;
  int top = 0;
  stack[top++] = root;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    // Box pruning is much tighter than split planes for thin surface samples.
    if (boxDistance2(center, node.lo, node.hi) > r2)
      continue;
    if (node.leaf) {
      for (std::uint32_t i = node.begin; i < node.end; ++i)
        if ((points_[i] - center).squaredNorm() <= r2)
          out.push_back(i);
      continue;
    }
    // Right pushed first so the left subtree is visited first: a fixed order.
    stack[top++] = node.end;
    stack[top++] = node.begin;
  }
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
  struct Entry
  {
    std::uint32_t node;
    float box_d2;
  };
  std::array<Entry, kMaxStack> stack;
  int top = 0;
  stack[top++] = {0, 0.f};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.box_d2 > out[k - 1])
      continue;
    const Node& node = nodes_[e.node];
    if (node.leaf) {
      for (std::uint32_t j = node.begin; j < node.end; ++j) {
        if (j == i)
          continue;
        const float d2 = (points_[j] - q).squaredNorm();
        if (d2 < out[k - 1]) {
          auto pos = std::upper_bound(out.begin(), out.end(), d2);
          std::copy_backward(pos, out.end() - 1, out.end());
          *pos = d2;
        }
      }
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
