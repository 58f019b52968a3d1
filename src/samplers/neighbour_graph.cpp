/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/neighbour_graph.h"
#include "core/parallel.h"

#include "samplers/float_order.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <omp.h>

#include <algorithm>
#include <limits>
#include <new>

namespace pcl_consensus {

void
NeighbourGraph::clear()
{
  offsets_.clear();
  adjacency_.clear();
  lengths_.clear();
  median_edge_ = 0.0;
}

bool
NeighbourGraph::build(const std::vector<Eigen::Vector3f>& points, unsigned k,
                      unsigned threads)
{
  clear();
  const std::size_t n = points.size();
  if (n == 0 || k == 0 || n >= std::numeric_limits<std::uint32_t>::max())
    return false;
  try {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(n);
    for (std::size_t i = 0; i < n; ++i)
      (*cloud)[i].getVector3fMap() = points[i];
    pcl::KdTreeFLANN<pcl::PointXYZ> tree(false); // unsorted is fine: we sort below
    tree.setInputCloud(cloud);

    const unsigned kk = static_cast<unsigned>(std::min<std::size_t>(k, n - 1));
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    // One slot per (point, neighbour), kNone when the search found fewer.
    std::vector<std::uint32_t> knn(n * kk, kNone);
    const int nthreads = threadCount(threads, n);
#pragma omp parallel num_threads(nthreads)
    {
      pcl::Indices found;
      std::vector<float> d2;
#pragma omp for schedule(static)
      for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(n); ++s) {
        const auto i = static_cast<std::uint32_t>(s);
        if (kk == 0
            || tree.nearestKSearch((*cloud)[i], static_cast<int>(kk + 1), found, d2) <= 0)
          continue;
        // Drop i itself (not necessarily first when it has exact duplicates), keep kk.
        std::size_t slot = 0;
        for (const pcl::index_t j : found) {
          if (static_cast<std::uint32_t>(j) == i || slot == kk)
            continue;
          knn[static_cast<std::size_t>(i) * kk + slot++] = static_cast<std::uint32_t>(j);
        }
      }
    }
    // Symmetrise without a global sort: every directed edge i -> j goes into both lists
    // (bucketed by a counting pass), then each short list is sorted and deduplicated
    // (an edge found from both ends appears twice). O(n·k) plus n sorts of ~1.4·k, in
    // parallel; the lists do not depend on the thread count.
    std::vector<std::uint32_t> start(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t s = 0; s < kk; ++s) {
        const std::uint32_t j = knn[i * kk + s];
        if (j == kNone)
          continue;
        ++start[i + 1];
        ++start[static_cast<std::size_t>(j) + 1];
      }
    for (std::size_t i = 0; i < n; ++i)
      start[i + 1] += start[i];
    std::vector<std::uint32_t> both(start[n]);
    {
      std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t s = 0; s < kk; ++s) {
          const std::uint32_t j = knn[i * kk + s];
          if (j == kNone)
            continue;
          both[fill[i]++] = j;
          both[fill[j]++] = static_cast<std::uint32_t>(i);
        }
    }
    knn = std::vector<std::uint32_t>(); // free before the final arrays
    offsets_.assign(n + 1, 0);
#pragma omp parallel for num_threads(nthreads) schedule(static)
    for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(n); ++s) {
      const auto b = both.begin() + start[static_cast<std::size_t>(s)];
      const auto e = both.begin() + start[static_cast<std::size_t>(s) + 1];
      std::sort(b, e);
      offsets_[static_cast<std::size_t>(s) + 1]
        = static_cast<std::uint32_t>(std::unique(b, e) - b);
    }
    for (std::size_t i = 0; i < n; ++i)
      offsets_[i + 1] += offsets_[i];
    adjacency_.resize(offsets_[n]);
    lengths_.resize(offsets_[n]);
    std::vector<float> lengths; // one per undirected edge, for the median
    lengths.reserve(offsets_[n] / 2);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t degree = offsets_[i + 1] - offsets_[i];
      for (std::size_t d = 0; d < degree; ++d) {
        const std::uint32_t j = both[start[i] + d];
        const std::size_t e = offsets_[i] + d;
        adjacency_[e] = j;
        lengths_[e] = detail::norm3f(points[j] - points[i]);
        if (j > i)
          lengths.push_back(lengths_[e]);
      }
    }
    if (!lengths.empty()) {
      auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
      std::nth_element(lengths.begin(), mid, lengths.end());
      median_edge_ = *mid;
    }
  } catch (const std::bad_alloc&) {
    clear();
    return false;
  }
  return true;
}

} // namespace pcl_consensus
