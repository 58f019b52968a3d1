/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/triangle_votes.h>

#include <gtest/gtest.h>

#include <map>
#include <random>

using namespace pcl_consensus;

TEST(TriangleVotes, SampleCountsATriangleOnce)
{
  TriangleVotes votes;
  votes.addSample({{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {3, 3, 4}});
  votes.addSample({{0, 1, 2}});
  EXPECT_EQ(votes.getNumberOfSamples(), 2u);
  EXPECT_EQ(votes.size(), 2u); // (0,1,2) and its opposite (0,2,1); degenerate dropped
  EXPECT_EQ(votes.getVotes({2, 0, 1}), 2u);
  EXPECT_EQ(votes.getVotes({1, 0, 2}), 1u);
  EXPECT_EQ(votes.getVotes({3, 3, 4}), 0u);
  EXPECT_EQ(votes.getVotes({5, 6, 7}), 0u);
  EXPECT_EQ(votes.getMaxVotes(), 2u);
  EXPECT_FLOAT_EQ(votes.getFrequency({0, 1, 2}), 1.0f);
  EXPECT_FLOAT_EQ(votes.getFrequency({0, 2, 1}), 0.5f);
}

TEST(TriangleVotes, CandidateOrderIsVotesDescendingThenKey)
{
  TriangleVotes votes;
  votes.addSample({{5, 6, 7}, {1, 2, 3}, {9, 4, 8}});
  votes.addSample({{5, 6, 7}, {9, 4, 8}});
  votes.addSample({{8, 9, 4}});
  const auto c = votes.getCandidates();
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].triangle, Triangle(4, 8, 9));
  EXPECT_EQ(c[0].votes, 3u);
  EXPECT_EQ(c[1].triangle, Triangle(5, 6, 7));
  EXPECT_EQ(c[2].triangle, Triangle(1, 2, 3));
  EXPECT_EQ(votes.getThresholdMesh(1.0), Triangles({{4, 8, 9}, {5, 6, 7}}));
  EXPECT_EQ(votes.getThresholdMesh(2.0), Triangles({{4, 8, 9}}));
  EXPECT_EQ(votes.getThresholdMeshNormalized(0.5), Triangles({{4, 8, 9}, {5, 6, 7}}));
  votes.clear();
  EXPECT_TRUE(votes.empty());
  EXPECT_TRUE(votes.getCandidates().empty());
}

// A slow reference: std::map over canonical keys, a set per sample.
static std::map<Triangle, std::uint32_t>
referenceCounts(const std::vector<Triangles>& samples)
{
  std::map<Triangle, std::uint32_t> counts;
  for (const Triangles& s : samples) {
    std::map<Triangle, bool> once;
    for (const Triangle& t : s)
      if (!t.isDegenerate())
        once[t.canonical()] = true;
    for (const auto& kv : once)
      ++counts[kv.first];
  }
  return counts;
}

TEST(TriangleVotes, MergedThreadTablesEqualOneTableAndTheReference)
{
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint32_t> vert(0, 40); // small range: many repeats
  std::vector<Triangles> samples(60);
  for (Triangles& s : samples) {
    s.resize(400);
    for (Triangle& t : s)
      t = Triangle(vert(rng), vert(rng), vert(rng));
  }
  TriangleVotes one;
  for (const Triangles& s : samples)
    one.addSample(s);
  // "Threads": 4 tables over an interleaved split, merged in two different orders.
  std::vector<TriangleVotes> local(4);
  for (std::size_t i = 0; i < samples.size(); ++i)
    local[(i * 7) % 4].addSample(samples[i]);
  TriangleVotes forward, backward, moved;
  for (int i = 0; i < 4; ++i)
    forward.merge(local[i]);
  for (int i = 3; i >= 0; --i)
    backward.merge(local[i]);
  // As vote() merges: the first table taken over, the others merged; then one more
  // sample, whose stamps must not collide with those the taken-over table kept.
  std::vector<TriangleVotes> copies = local;
  for (TriangleVotes& t : copies)
    moved.merge(std::move(t));
  Triangles last = samples.front();
  last.insert(last.end(), samples.front().begin(), samples.front().end()); // repeats
  moved.addSample(last);
  TriangleVotes extra = forward;
  extra.addSample(samples.front());
  const auto ce = extra.getCandidates(), cmv = moved.getCandidates();
  ASSERT_EQ(cmv.size(), ce.size());
  for (std::size_t i = 0; i < ce.size(); ++i) {
    ASSERT_EQ(cmv[i].triangle, ce[i].triangle);
    ASSERT_EQ(cmv[i].votes, ce[i].votes);
  }
  EXPECT_EQ(moved.getNumberOfSamples(), extra.getNumberOfSamples());
  EXPECT_EQ(moved.getMaxVotes(), extra.getMaxVotes());
  // Into a table that already holds votes, the move is a plain merge.
  TriangleVotes twice = forward, twice_moved = forward;
  TriangleVotes other = local[1];
  twice.merge(local[1]);
  twice_moved.merge(std::move(other));
  EXPECT_EQ(twice.getCandidates().size(), twice_moved.getCandidates().size());
  EXPECT_EQ(twice.getNumberOfSamples(), twice_moved.getNumberOfSamples());
  for (const Triangles& s : samples)
    for (const Triangle& t : s)
      ASSERT_EQ(twice.getVotes(t), twice_moved.getVotes(t));

  const auto ref = referenceCounts(samples);
  const auto c = one.getCandidates();
  ASSERT_EQ(c.size(), ref.size());
  for (const VotedTriangle& v : c)
    EXPECT_EQ(ref.at(v.triangle), v.votes);
  for (std::size_t i = 1; i < c.size(); ++i)
    EXPECT_TRUE(c[i - 1].votes > c[i].votes
                || (c[i - 1].votes == c[i].votes && c[i - 1].triangle < c[i].triangle));

  for (const TriangleVotes* m : {&forward, &backward}) {
    const auto cm = m->getCandidates();
    ASSERT_EQ(cm.size(), c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_EQ(cm[i].triangle, c[i].triangle);
      EXPECT_EQ(cm[i].votes, c[i].votes);
    }
    EXPECT_EQ(m->getNumberOfSamples(), one.getNumberOfSamples());
    EXPECT_EQ(m->getMaxVotes(), one.getMaxVotes());
  }
}

TEST(TriangleVotes, CandidatesOnThreadsEqualTheSerialOrder)
{
  // > 2 × 64 Ki distinct triangles, so that two or more threads really split the sort.
  std::mt19937 rng(7);
  std::uniform_int_distribution<VertexIndex> vertex(0, 5000);
  TriangleVotes votes;
  for (int s = 0; s < 6; ++s) {
    Triangles sample;
    for (int i = 0; i < 60000; ++i)
      sample.push_back({vertex(rng), vertex(rng), vertex(rng)});
    votes.addSample(sample);
  }
  ASSERT_GT(votes.size(), 3u * 65536u);
  const std::vector<VotedTriangle> serial = votes.getCandidates();
  ASSERT_EQ(serial.size(), votes.size());
  for (std::size_t i = 1; i < serial.size(); ++i)
    ASSERT_TRUE(serial[i - 1].votes > serial[i].votes
                || (serial[i - 1].votes == serial[i].votes
                    && serial[i - 1].triangle < serial[i].triangle))
      << i;
  for (const unsigned threads : {2u, 3u, 0u}) {
    const std::vector<VotedTriangle> parallel = votes.getCandidates(threads);
    ASSERT_EQ(parallel.size(), serial.size()) << threads;
    for (std::size_t i = 0; i < serial.size(); ++i) {
      ASSERT_EQ(parallel[i].triangle, serial[i].triangle) << threads << " " << i;
      ASSERT_EQ(parallel[i].votes, serial[i].votes) << threads << " " << i;
    }
  }
}

TEST(TriangleVotes, LargeIndicesAndGrowth)
{
  TriangleVotes votes;
  Triangles s;
  const std::uint32_t big = 4000000000u;
  for (std::uint32_t i = 0; i < 100000; ++i)
    s.push_back({big - i, i, big - 2 * i - 1});
  votes.addSample(s);
  votes.addSample(s);
  EXPECT_EQ(votes.size(), 100000u);
  for (std::uint32_t i = 0; i < 100000; i += 997)
    EXPECT_EQ(votes.getVotes({i, big - 2 * i - 1, big - i}), 2u);
}

// Samples added after a merge, into a table that grows in the middle of a sample whose
// repeats straddle the growth: each sample still counts a triangle once (the per-slot
// sample stamps survive growth, and merged votes never look like the current sample's).
TEST(TriangleVotes, SamplesAfterMergeAndAcrossGrowthCountOnce)
{
  std::mt19937 rng(11);
  std::vector<Triangles> samples(12);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    // Sample k: 3000 distinct triangles, then each of them again in another rotation
    // (the second half of a table's first sample lands after its growth at 512 keys).
    std::uniform_int_distribution<std::uint32_t> vert(
      0, 60 + 40 * static_cast<std::uint32_t>(k));
    Triangles& s = samples[k];
    for (int i = 0; i < 3000; ++i)
      s.emplace_back(vert(rng), vert(rng), vert(rng));
    for (int i = 0; i < 3000; ++i)
      s.emplace_back(s[i].v[1], s[i].v[2], s[i].v[0]);
  }
  TriangleVotes a, b;
  for (std::size_t k = 0; k < 4; ++k)
    a.addSample(samples[k]);
  for (std::size_t k = 4; k < 8; ++k)
    b.addSample(samples[k]);
  TriangleVotes merged;
  merged.addSample(samples[8]); // stamp 1 in merged, as a's and b's first samples
  merged.merge(a);
  merged.merge(b);
  for (std::size_t k = 9; k < samples.size(); ++k)
    merged.addSample(samples[k]);
  std::vector<Triangles> order(samples.begin() + 8, samples.begin() + 9);
  order.insert(order.end(), samples.begin(), samples.begin() + 8);
  order.insert(order.end(), samples.begin() + 9, samples.end());
  const auto ref = referenceCounts(order);
  const auto c = merged.getCandidates();
  ASSERT_EQ(c.size(), ref.size());
  std::uint32_t max_votes = 0;
  for (const VotedTriangle& v : c) {
    EXPECT_EQ(ref.at(v.triangle), v.votes);
    max_votes = std::max(max_votes, v.votes);
  }
  EXPECT_EQ(merged.getMaxVotes(), max_votes);
  EXPECT_EQ(merged.getNumberOfSamples(), 12u);
}
