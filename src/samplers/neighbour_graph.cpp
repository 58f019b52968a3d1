/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/neighbour_graph.h>
#include <pcl_consensus/parallel.h>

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
    // One slot per (point, neighbour): each pair stored as (min, max) so that the
    // symmetrisation is one sort + unique.
    std::vector<std::uint64_t> pairs(n * kk, std::numeric_limits<std::uint64_t>::max());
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
          const std::uint64_t a
            = std::min<std::uint32_t>(i, static_cast<std::uint32_t>(j));
          const std::uint64_t b
            = std::max<std::uint32_t>(i, static_cast<std::uint32_t>(j));
          pairs[static_cast<std::size_t>(i) * kk + slot++] = (a << 32) | b;
        }
      }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    while (!pairs.empty() && pairs.back() == std::numeric_limits<std::uint64_t>::max())
      pairs.pop_back();

    offsets_.assign(n + 1, 0);
    for (const std::uint64_t p : pairs) {
      ++offsets_[(p >> 32) + 1];
      ++offsets_[(p & 0xFFFFFFFFu) + 1];
    }
    for (std::size_t i = 0; i < n; ++i)
      offsets_[i + 1] += offsets_[i];
    adjacency_.resize(offsets_[n]);
    std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
    // Each list is then sorted by index below (determinism does not depend on it, the
    // fill order is already fixed, but sorted lists make neighbour loops cache-friendly).
    for (const std::uint64_t p : pairs) {
      const auto a = static_cast<std::uint32_t>(p >> 32);
      const auto b = static_cast<std::uint32_t>(p & 0xFFFFFFFFu);
      adjacency_[fill[a]++] = b;
      adjacency_[fill[b]++] = a;
    }
    for (std::size_t i = 0; i < n; ++i)
      std::sort(adjacency_.begin() + offsets_[i], adjacency_.begin() + offsets_[i + 1]);
    lengths_.resize(adjacency_.size());
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t e = offsets_[i]; e < offsets_[i + 1]; ++e)
        lengths_[e] = (points[adjacency_[e]] - points[i]).norm();

    std::vector<float> lengths(pairs.size());
    for (std::size_t e = 0; e < pairs.size(); ++e)
      lengths[e] = (points[pairs[e] >> 32] - points[pairs[e] & 0xFFFFFFFFu]).norm();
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
