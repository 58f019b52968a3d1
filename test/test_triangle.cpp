/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/triangle.h>

#include <gtest/gtest.h>

#include <random>
#include <unordered_set>

using pcl_consensus::Triangle;

TEST(Triangle, RotationsShareOneCanonicalForm)
{
  const Triangle t(7, 3, 9);
  EXPECT_EQ(t.canonical(), Triangle(3, 9, 7));
  EXPECT_EQ(Triangle(3, 9, 7).canonical(), Triangle(3, 9, 7));
  EXPECT_EQ(Triangle(9, 7, 3).canonical(), Triangle(3, 9, 7));
  EXPECT_TRUE(t.sameOriented(Triangle(9, 7, 3)));
}

TEST(Triangle, OppositeOrientationIsADifferentKey)
{
  const Triangle t(1, 2, 3);
  EXPECT_NE(t.canonical(), t.flipped().canonical());
  EXPECT_EQ(t.flipped().canonical(), Triangle(1, 3, 2));
  EXPECT_FALSE(t.sameOriented(t.flipped()));
}

TEST(Triangle, Degenerate)
{
  EXPECT_TRUE(Triangle(1, 1, 2).isDegenerate());
  EXPECT_TRUE(Triangle(1, 2, 1).isDegenerate());
  EXPECT_TRUE(Triangle(2, 1, 1).isDegenerate());
  EXPECT_FALSE(Triangle(0, 1, 2).isDegenerate());
}

TEST(Triangle, DirectedEdges)
{
  const Triangle t(4, 5, 6);
  EXPECT_TRUE(t.hasDirectedEdge(4, 5));
  EXPECT_TRUE(t.hasDirectedEdge(5, 6));
  EXPECT_TRUE(t.hasDirectedEdge(6, 4));
  EXPECT_FALSE(t.hasDirectedEdge(5, 4));
  EXPECT_FALSE(t.hasDirectedEdge(4, 6));
  EXPECT_TRUE(t.contains(6));
  EXPECT_FALSE(t.contains(7));
}

TEST(Triangle, CanonicalOrderAndHashOnRandomTriples)
{
  std::mt19937 rng(42);
  std::uniform_int_distribution<std::uint32_t> d(0, 50);
  std::unordered_set<Triangle> seen;
  for (int i = 0; i < 2000; ++i) {
    const Triangle t(d(rng), d(rng), d(rng));
    if (t.isDegenerate())
      continue;
    const Triangle c = t.canonical();
    EXPECT_LT(c[0], c[1]);
    EXPECT_LT(c[0], c[2]);
    EXPECT_EQ(c, Triangle(t[1], t[2], t[0]).canonical());
    EXPECT_EQ(c, Triangle(t[2], t[0], t[1]).canonical());
    seen.insert(c);
    EXPECT_EQ(seen.count(Triangle(t[2], t[0], t[1]).canonical()), 1u);
  }
}
