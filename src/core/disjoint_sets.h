/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace pcl_consensus {

/** \brief Union-find over [0, n) with path halving, in one flat array: the components of
 * the report (faces joined by edges, a vertex's link) and of the tiled repair (cracks
 * that re-mesh together). find() and unite() are amortised near O(1); 4 bytes per
 * element. Not thread-safe (find() compresses paths).
 */
class DisjointSets
{
public:
  /** \brief n singleton classes (keeps the allocation). */
  void reset(std::size_t n)
  {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), std::uint32_t(0));
  }

  /** \brief The representative of \a x's class. */
  std::uint32_t find(std::uint32_t x)
  {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }

  /** \brief Joins the classes of \a a and \a b (a's root becomes the root). */
  void unite(std::uint32_t a, std::uint32_t b)
  {
    a = find(a);
    b = find(b);
    if (a != b)
      parent_[b] = a;
  }

  /** \brief Number of classes among [0, n). O(n). */
  std::size_t countRoots()
  {
    std::size_t roots = 0;
    for (std::uint32_t i = 0; i < parent_.size(); ++i)
      roots += find(i) == i;
    return roots;
  }

  std::size_t size() const { return parent_.size(); }

private:
  std::vector<std::uint32_t> parent_;
};

} // namespace pcl_consensus
