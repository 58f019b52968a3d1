/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/disjoint_sets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

using pcl_consensus::DisjointSets;

TEST(DisjointSets, ClassesEqualAReferenceLabellingOnRandomUnions)
{
  // Reference: relabel every member of b's class when a and b join (O(n) per union).
  std::mt19937 rng(5);
  for (const std::size_t n : {std::size_t(1), std::size_t(7), std::size_t(300)}) {
    DisjointSets sets;
    sets.reset(n);
    EXPECT_EQ(sets.size(), n);
    EXPECT_EQ(sets.countRoots(), n);
    std::vector<std::size_t> label(n);
    for (std::size_t i = 0; i < n; ++i)
      label[i] = i;
    std::uniform_int_distribution<std::uint32_t> pick(0,
                                                      static_cast<std::uint32_t>(n - 1));
    for (std::size_t u = 0; u < n / 2; ++u) {
      const std::uint32_t a = pick(rng), b = pick(rng);
      sets.unite(a, b);
      const std::size_t from = label[b], to = label[a];
      for (std::size_t& l : label)
        if (l == from)
          l = to;
    }
    std::vector<std::size_t> distinct(label);
    std::sort(distinct.begin(), distinct.end());
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    EXPECT_EQ(sets.countRoots(), distinct.size());
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = 0; j < n; ++j)
        ASSERT_EQ(sets.find(i) == sets.find(j), label[i] == label[j]) << i << ", " << j;
  }
}

TEST(DisjointSets, ResetStartsOverAndUniteKeepsTheFirstRoot)
{
  DisjointSets sets;
  sets.reset(4);
  sets.unite(2, 3);
  EXPECT_EQ(sets.find(3), 2u);
  sets.unite(2, 2); // a class with itself: nothing changes
  EXPECT_EQ(sets.countRoots(), 3u);
  sets.reset(4);
  EXPECT_EQ(sets.countRoots(), 4u);
  EXPECT_EQ(sets.find(3), 3u);
}
