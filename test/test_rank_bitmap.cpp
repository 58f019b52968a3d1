/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/rank_bitmap.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

using pcl_consensus::RankBitmap;

TEST(RankBitmap, EmptyAndSingle)
{
  RankBitmap b(10);
  EXPECT_EQ(b.first(), RankBitmap::npos);
  b.insert(7);
  EXPECT_TRUE(b.contains(7));
  EXPECT_EQ(b.first(), 7u);
  b.erase(7);
  EXPECT_EQ(b.first(), RankBitmap::npos);
  RankBitmap zero(0);
  EXPECT_EQ(zero.first(), RankBitmap::npos);
}

TEST(RankBitmap, MatchesStdSetOnRandomOperations)
{
  for (std::size_t n : {1u, 63u, 64u, 65u, 4096u, 300000u}) {
    RankBitmap b(n);
    std::set<std::size_t> ref;
    std::mt19937 rng(static_cast<unsigned>(n));
    std::uniform_int_distribution<std::size_t> d(0, n - 1);
    for (int op = 0; op < 20000; ++op) {
      const std::size_t i = d(rng);
      if (rng() % 3 == 0) {
        b.erase(i);
        ref.erase(i);
      } else {
        b.insert(i);
        ref.insert(i);
      }
      ASSERT_EQ(b.first(), ref.empty() ? RankBitmap::npos : *ref.begin());
      ASSERT_EQ(b.contains(i), ref.count(i) == 1);
    }
  }
}
