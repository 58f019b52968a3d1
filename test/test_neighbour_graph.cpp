/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * NeighbourGraph: the symmetrised k-NN graph against brute force on seeded clouds,
 * its promises (sorted lists, symmetry, no self-loops, edge lengths, median), exact
 * duplicates, thread-count independence and the error paths.
 */
#include "samplers/neighbour_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace pcl_consensus;

namespace {

std::vector<Eigen::Vector3f>
randomPoints(std::size_t n, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> p(n);
  for (Eigen::Vector3f& x : p)
    x = Eigen::Vector3f(u(rng), u(rng), 0.2f * u(rng)); // a thick sheet, like a scan
  return p;
}

/** Undirected edges {min, max} of the symmetrised brute-force k-NN graph (points in
 * general position: no distance ties). */
std::set<std::pair<std::uint32_t, std::uint32_t>>
bruteForceEdges(const std::vector<Eigen::Vector3f>& p, unsigned k)
{
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  const auto n = static_cast<std::uint32_t>(p.size());
  std::vector<std::pair<float, std::uint32_t>> d;
  for (std::uint32_t i = 0; i < n; ++i) {
    d.clear();
    for (std::uint32_t j = 0; j < n; ++j)
      if (j != i)
        d.push_back({(p[j] - p[i]).squaredNorm(), j});
    const std::size_t kk = std::min<std::size_t>(k, d.size());
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(kk), d.end());
    for (std::size_t e = 0; e < kk; ++e)
      edges.insert({std::min(i, d[e].second), std::max(i, d[e].second)});
  }
  return edges;
}

std::set<std::pair<std::uint32_t, std::uint32_t>>
graphEdges(const NeighbourGraph& g)
{
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (std::uint32_t i = 0; i < g.size(); ++i)
    for (const std::uint32_t* j = g.begin(i); j != g.end(i); ++j)
      edges.insert({std::min(i, *j), std::max(i, *j)});
  return edges;
}

/** Lists sorted and free of self-loops and repeats; every edge stored both ways with
 * its true length. */
void
expectWellFormed(const NeighbourGraph& g, const std::vector<Eigen::Vector3f>& p)
{
  ASSERT_EQ(g.size(), p.size());
  std::size_t directed = 0;
  for (std::uint32_t i = 0; i < g.size(); ++i) {
    ASSERT_EQ(static_cast<std::size_t>(g.end(i) - g.begin(i)), g.degree(i));
    directed += g.degree(i);
    for (const std::uint32_t* j = g.begin(i); j != g.end(i); ++j) {
      ASSERT_LT(*j, g.size());
      EXPECT_NE(*j, i) << "self-loop at " << i;
      if (j + 1 != g.end(i)) {
        EXPECT_LT(*j, *(j + 1)) << "list of " << i << " not sorted or repeats";
      }
      EXPECT_TRUE(std::binary_search(g.begin(*j), g.end(*j), i))
        << "edge " << i << "-" << *j << " not symmetric";
      const float len = g.lengths(i)[j - g.begin(i)];
      EXPECT_FLOAT_EQ(len, (p[*j] - p[i]).norm());
    }
  }
  EXPECT_EQ(directed, 2 * g.getNumberOfEdges());
}

} // namespace

TEST(NeighbourGraph, EqualsTheSymmetrisedBruteForceGraph)
{
  for (const unsigned k : {1u, 4u, 10u}) {
    const std::vector<Eigen::Vector3f> p = randomPoints(700, 11 + k);
    NeighbourGraph g;
    ASSERT_TRUE(g.build(p, k));
    expectWellFormed(g, p);
    const auto expected = bruteForceEdges(p, k);
    EXPECT_EQ(graphEdges(g), expected) << "k = " << k;
    EXPECT_EQ(g.getNumberOfEdges(), expected.size());
    // Every point keeps its own k nearest (symmetrisation only adds).
    for (std::uint32_t i = 0; i < g.size(); ++i)
      EXPECT_GE(g.degree(i), k);
    // Median: the element at size/2 of the undirected edge lengths.
    std::vector<float> len;
    for (const auto& e : expected)
      len.push_back((p[e.second] - p[e.first]).norm());
    std::nth_element(
      len.begin(), len.begin() + static_cast<std::ptrdiff_t>(len.size() / 2), len.end());
    EXPECT_DOUBLE_EQ(g.getMedianEdgeLength(), len[len.size() / 2]);
  }
}

TEST(NeighbourGraph, SameGraphForAnyThreadCount)
{
  const std::vector<Eigen::Vector3f> p = randomPoints(5000, 3);
  NeighbourGraph one, two, three;
  ASSERT_TRUE(one.build(p, 8, 1));
  ASSERT_TRUE(two.build(p, 8, 2));
  ASSERT_TRUE(three.build(p, 8, 3));
  for (const NeighbourGraph* g : {&two, &three}) {
    ASSERT_EQ(g->size(), one.size());
    ASSERT_EQ(g->getNumberOfEdges(), one.getNumberOfEdges());
    EXPECT_EQ(g->getMedianEdgeLength(), one.getMedianEdgeLength());
    for (std::uint32_t i = 0; i < one.size(); ++i) {
      ASSERT_EQ(g->degree(i), one.degree(i)) << i;
      EXPECT_TRUE(std::equal(one.begin(i), one.end(i), g->begin(i))) << i;
      EXPECT_TRUE(
        std::equal(one.lengths(i), one.lengths(i) + one.degree(i), g->lengths(i)));
    }
  }
}

TEST(NeighbourGraph, ExactDuplicatesAreNeighboursAtDistanceZero)
{
  // Every point twice (the copy at i + n): each is its twin's nearest neighbour, and a
  // point is never its own neighbour even when the k-d tree returns its twin first.
  std::vector<Eigen::Vector3f> p = randomPoints(300, 5);
  const auto n = static_cast<std::uint32_t>(p.size());
  p.insert(p.end(), p.begin(), p.end());
  NeighbourGraph g;
  ASSERT_TRUE(g.build(p, 3));
  expectWellFormed(g, p);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t* at = std::lower_bound(g.begin(i), g.end(i), i + n);
    ASSERT_TRUE(at != g.end(i) && *at == i + n) << "twin of " << i << " missing";
    EXPECT_EQ(g.lengths(i)[at - g.begin(i)], 0.f);
  }
  // A cloud of one repeated point: a complete graph of zero-length edges.
  const std::vector<Eigen::Vector3f> same(6, Eigen::Vector3f(1.f, 2.f, 3.f));
  ASSERT_TRUE(g.build(same, 10));
  expectWellFormed(g, same);
  EXPECT_EQ(g.getNumberOfEdges(), 15u);
  EXPECT_EQ(g.getMedianEdgeLength(), 0.0);
}

TEST(NeighbourGraph, KAtLeastTheCloudSizeGivesTheCompleteGraph)
{
  const std::vector<Eigen::Vector3f> p = randomPoints(9, 2);
  NeighbourGraph g;
  ASSERT_TRUE(g.build(p, 50));
  expectWellFormed(g, p);
  EXPECT_EQ(g.getNumberOfEdges(), 9u * 8u / 2u);
  // One point: no edges, still one vertex.
  ASSERT_TRUE(g.build({Eigen::Vector3f::Zero()}, 4));
  EXPECT_EQ(g.size(), 1u);
  EXPECT_EQ(g.degree(0), 0u);
  EXPECT_EQ(g.getNumberOfEdges(), 0u);
}

TEST(NeighbourGraph, ErrorPathsLeaveAnEmptyGraph)
{
  NeighbourGraph g;
  ASSERT_TRUE(g.build(randomPoints(20, 1), 3));
  EXPECT_FALSE(g.build({}, 3));
  EXPECT_EQ(g.size(), 0u);
  EXPECT_EQ(g.getNumberOfEdges(), 0u);
  EXPECT_FALSE(g.build(randomPoints(20, 1), 0));
  EXPECT_EQ(g.size(), 0u);
  EXPECT_EQ(g.getMedianEdgeLength(), 0.0);
}
