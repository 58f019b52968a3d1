/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/consensus_extractor.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include "cloud_generators.h"
#include "consensus_reference.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>

using namespace pcl_consensus;
using namespace pcl_consensus::test;

namespace {

/** Rejects triangles whose vertex sum is divisible by 13: a pure, permanent veto. */
class SumFilter : public TriangleFilter
{
public:
  void reset(const std::vector<VotedTriangle>&) override {}
  bool accept(const Triangle* t, std::size_t n) override
  {
    for (std::size_t i = 0; i < n; ++i)
      if ((t[i].v[0] + t[i].v[1] + t[i].v[2]) % 13 == 0)
        return false;
    return true;
  }
  void insert(const Triangle&) override {}
  std::string getClassName() const override { return "SumFilter"; }
};

/** Depends on M, monotonically: rejects t when M holds a vertex-disjoint face whose
 * vertex sum matches t's modulo 17 (stands in for a geometric clash).
 */
class HistoryFilter : public TriangleFilter
{
public:
  void reset(const std::vector<VotedTriangle>&) override { m_.clear(); }
  bool accept(const Triangle* t, std::size_t n) override
  {
    for (std::size_t i = 0; i < n; ++i)
      for (const Triangle& f : m_)
        if (!f.contains(t[i].v[0]) && !f.contains(t[i].v[1]) && !f.contains(t[i].v[2])
            && (f.v[0] + f.v[1] + f.v[2]) % 17
                 == (t[i].v[0] + t[i].v[1] + t[i].v[2]) % 17)
          return false;
    return true;
  }
  void insert(const Triangle& t) override { m_.push_back(t); }
  std::string getClassName() const override { return "HistoryFilter"; }

private:
  Triangles m_;
};

float
fakeQuality(const Triangle& t)
{
  const Triangle c = t.canonical();
  return static_cast<float>((c.v[0] * 7 + c.v[1] * 13 + c.v[2] * 29) % 10) / 10.0f;
}

/** A non-orientable strip: n quads, the last one glued with a half twist. */
Triangles
moebius(VertexIndex n, VertexIndex base)
{
  Triangles out;
  for (VertexIndex i = 0; i < n; ++i) {
    VertexIndex a = base + i, b = base + (i + 1) % n, c = base + n + (i + 1) % n,
                d = base + n + i;
    if (i + 1 == n)
      std::swap(b, c); // the twist
    out.push_back({a, b, c});
    out.push_back({a, c, d});
  }
  return out;
}

/** A seeded soup: several triangulations of one surface, noise and adversarial parts. */
std::vector<VotedTriangle>
randomSoup(unsigned seed, Triangles* constraints)
{
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, 9);
  const int kind = pick(rng) % 3;
  const int samples = 2 + pick(rng) % 5;
  TriangleVotes votes;
  VertexIndex nv = 0;
  Triangles base;
  for (int s = 0; s < samples; ++s) {
    Triangles t;
    const double flips = 0.05 * (pick(rng) % 3);
    if (kind == 0) {
      t = gridTriangulation(5 + static_cast<int>(seed % 3),
                            4 + static_cast<int>(seed % 2), rng, flips);
      nv = static_cast<VertexIndex>((5 + seed % 3) * (4 + seed % 2));
    } else if (kind == 1) {
      t = sphereTriangulation(2 + static_cast<int>(seed % 3),
                              4 + static_cast<int>(seed % 3), rng, flips);
      nv = static_cast<VertexIndex>(2 + (2 + seed % 3) * (4 + seed % 3));
    } else {
      t = gridTriangulation(4, 4, rng, flips);
      const Triangles m = moebius(5, 16);
      t.insert(t.end(), m.begin(), m.end());
      nv = 26;
    }
    if (s == 0)
      base = t;
    const Triangles noise = noiseTriangles(4 + pick(rng), nv, 5, rng);
    t.insert(t.end(), noise.begin(), noise.end());
    votes.addSample(t);
  }
  // Adversarial extras: a fan of conflicting triangles around one vertex, a bow-tie pair,
  // both orientations of one triangle, a degenerate triple.
  Triangles extra;
  const VertexIndex hub = static_cast<VertexIndex>(seed % nv);
  for (VertexIndex i = 0; i + 1 < 8 && i + 1 < nv; ++i)
    if (i != hub && i + 1 != hub)
      extra.push_back({hub, i, i + 1});
  if (nv > 6) {
    extra.push_back({0, 1, 2});
    extra.push_back({0, 2, 1});
    extra.push_back({3, 4, 5});
    extra.push_back({3, 6, 5});
  }
  extra.push_back({1, 1, 2});
  votes.addSample(extra);
  std::vector<VotedTriangle> c = votes.getCandidates();
  // Repeated keys in the input must be summed by the extractor.
  if (!c.empty() && seed % 2)
    c.push_back({c.back().triangle, 1});
  if (constraints) {
    constraints->clear();
    for (std::size_t i = 0; i < base.size(); i += 7)
      constraints->push_back(base[i]);
    constraints->push_back({0, 0, 1});
  }
  return c;
}

struct Mode
{
  SeedMode seeds;
  bool pairs;
  std::uint32_t min_votes;
  ScoreMode score;
  int filter; // 0 none, 1 SumFilter, 2 HistoryFilter
  bool constraints;
  float window;
  bool closing = true; // closing pairs (§4.6)
};

std::string
describe(const Mode& m)
{
  return std::string(m.seeds == SeedMode::Grow ? "grow" : "islands")
         + (m.pairs ? " pairs" : " nopairs") + " min=" + std::to_string(m.min_votes)
         + " score=" + std::to_string(static_cast<int>(m.score))
         + " filter=" + std::to_string(m.filter) + (m.constraints ? " constraints" : "")
         + " window=" + std::to_string(m.window) + (m.closing ? " closing" : "");
}

/** Totals over a test's soups: proof that the soups exercise every branch. */
ExtractionStats g_total;

void
compareWithReference(unsigned seed, const Mode& mode)
{
  Triangles constraints;
  const std::vector<VotedTriangle> soup = randomSoup(seed, &constraints);
  ConsensusExtractor ex;
  // Every other soup with the set-up on two threads (the filter's reset() beside it).
  ex.setNumberOfThreads(seed % 2 == 0 ? 2 : 1);
  ex.setSeedMode(mode.seeds);
  ex.setPairExtraction(mode.pairs);
  ex.setPairWindow(mode.window);
  ex.setClosingPairs(mode.closing);
  ex.setHoleFilling(0); // a stage after the restart loop; tested on its own
  ex.setMinVotes(mode.min_votes);
  ex.setScoreMode(mode.score);
  if (mode.score != ScoreMode::Frequency)
    ex.setQualityFunction(fakeQuality);
  if (mode.constraints)
    ex.setConstraints(constraints);
  if (mode.filter == 1)
    ex.setFilter(std::make_shared<SumFilter>());
  else if (mode.filter == 2)
    ex.setFilter(std::make_shared<HistoryFilter>());

  Triangles fast;
  std::vector<float> fast_scores;
  ASSERT_TRUE(ex.extract(soup, fast, fast_scores));

  ReferenceExtractor ref(ex);
  std::vector<float> ref_scores;
  const Triangles slow = ref.run(rankCandidates(soup, ex, fakeQuality), ref_scores);

  const std::string what = "seed " + std::to_string(seed) + ", " + describe(mode);
  ASSERT_EQ(fast.size(), slow.size()) << what;
  for (std::size_t i = 0; i < fast.size(); ++i) {
    ASSERT_EQ(fast[i], slow[i]) << what << ", triangle " << i;
    ASSERT_EQ(fast_scores[i], ref_scores[i]) << what << ", score " << i;
  }
  Triangles accepted(fast.begin(),
                     fast.begin() + static_cast<long>(ex.getStats().constraints_added));
  EXPECT_EQ(checkMesh(fast, accepted), "") << what;
  if (mode.constraints) {
    EXPECT_EQ(ex.getStats().constraints_added + ex.getStats().constraints_rejected,
              constraints.size());
    EXPECT_GE(ex.getRejectedConstraints().size(), 1u) << what; // the degenerate one
  }
  const ExtractionStats& st = ex.getStats();
  g_total.pairs += st.pairs;
  g_total.closing_pairs += st.closing_pairs;
  g_total.seeds += st.seeds;
  g_total.filtered += st.filtered;
  g_total.discarded += st.discarded;
  g_total.skipped += st.skipped;
  g_total.constraints_added += st.constraints_added;
  g_total.below_min_votes += st.below_min_votes;
  EXPECT_EQ(st.added + st.constraints_added, fast.size()) << what;
  EXPECT_LE(st.added + st.discarded + st.filtered + st.skipped, st.candidates) << what;
}

} // namespace

TEST(ConsensusExtractor, EqualsReferenceOnRandomSoupsInEveryMode)
{
  const std::vector<Mode> modes = {
    {SeedMode::Grow, true, 1, ScoreMode::Frequency, 0, false, 0.9f},
    {SeedMode::Grow, false, 1, ScoreMode::Frequency, 0, false, 0.9f},
    {SeedMode::Islands, true, 1, ScoreMode::Frequency, 0, false, 0.9f},
    {SeedMode::Islands, false, 1, ScoreMode::Frequency, 0, false, 0.9f},
    {SeedMode::Grow, true, 2, ScoreMode::Frequency, 0, false, 0.9f},
    {SeedMode::Grow, true, 1, ScoreMode::Quality, 0, false, 0.5f},
    {SeedMode::Islands, true, 1, ScoreMode::FrequencyTimesQuality, 0, false, 0.7f},
    {SeedMode::Grow, true, 1, ScoreMode::Frequency, 1, false, 0.9f},
    {SeedMode::Grow, true, 1, ScoreMode::Frequency, 2, false, 0.9f},
    {SeedMode::Islands, true, 1, ScoreMode::Frequency, 2, true, 0.9f},
    {SeedMode::Grow, true, 1, ScoreMode::Frequency, 0, true, 0.9f},
    {SeedMode::Grow, true, 1, ScoreMode::Frequency, 0, false, 0.3f},
    {SeedMode::Grow, true, 1, ScoreMode::Frequency, 0, false, 0.9f, false},
    {SeedMode::Islands, true, 1, ScoreMode::Frequency, 2, true, 0.9f, false},
  };
  g_total = ExtractionStats{};
  for (unsigned seed = 1; seed <= 300; ++seed)
    compareWithReference(seed, modes[seed % modes.size()]);
  // The soups must reach every branch of the algorithm, or the equality proves little.
  EXPECT_GT(g_total.pairs, 10u);
  EXPECT_GT(g_total.closing_pairs, 10u);
  EXPECT_GT(g_total.seeds, 150u);
  EXPECT_GT(g_total.filtered, 10u);
  EXPECT_GT(g_total.discarded, 1000u);
  EXPECT_GT(g_total.skipped, 100u);
  EXPECT_GT(g_total.constraints_added, 50u);
  EXPECT_GT(g_total.below_min_votes, 10u);
  std::printf("totals: pairs %zu closing pairs %zu seeds %zu filtered %zu discarded %zu "
              "skipped %zu\n",
              g_total.pairs, g_total.closing_pairs, g_total.seeds, g_total.filtered,
              g_total.discarded, g_total.skipped);
}

TEST(ConsensusExtractor, EveryModeOnTheSameSoups)
{
  for (unsigned seed = 1000; seed < 1030; ++seed)
    for (SeedMode s : {SeedMode::Grow, SeedMode::Islands})
      for (bool pairs : {false, true})
        for (bool closing : {false, true})
          compareWithReference(
            seed, {s, pairs, 1, ScoreMode::Frequency, 0, false, 0.9f, closing});
}

// ------------------------------------------------------------------ pair rule (§4.6)

namespace {
/** T0 seeds the mesh; t_k = (2,3,4) is a bow-tie at vertex 2 across a gap that t_j =
 * (2,1,3) closes; t_n = (1,0,5) is an unrelated addable neighbour.
 */
Triangles
pairScenario(std::uint32_t votes_j, std::uint32_t votes_n, bool pairs)
{
  const std::vector<VotedTriangle> c
    = {{{0, 1, 2}, 200}, {{2, 3, 4}, 100}, {{2, 1, 3}, votes_j}, {{1, 0, 5}, votes_n}};
  ConsensusExtractor ex;
  ex.setPairExtraction(pairs);
  Triangles out;
  std::vector<float> scores;
  EXPECT_TRUE(ex.extract(c, out, scores));
  EXPECT_EQ(checkMesh(out), "");
  for (Triangle& t : out)
    t = t.canonical();
  return out;
}
} // namespace

TEST(ConsensusExtractor, PairWinsWhenItsMeanBeatsTheBestAddable)
{
  // mean(100, 90) = 95 > 94: t_k and t_j go in before t_n.
  EXPECT_EQ(pairScenario(90, 94, true),
            Triangles({{0, 1, 2}, {2, 3, 4}, {1, 3, 2}, {0, 5, 1}}));
}

TEST(ConsensusExtractor, PairLosesToABetterAddable)
{
  // mean(100, 90) = 95 < 96: t_n first, then the pair (95 > t_j's own 90).
  EXPECT_EQ(pairScenario(90, 96, true),
            Triangles({{0, 1, 2}, {0, 5, 1}, {2, 3, 4}, {1, 3, 2}}));
}

TEST(ConsensusExtractor, PairOutsideTheWindowIsPlainGreedy)
{
  // 89 < 0.9·100: no partner; plain greedy adds t_n, t_j, then t_k becomes addable.
  EXPECT_EQ(pairScenario(89, 94, true),
            Triangles({{0, 1, 2}, {0, 5, 1}, {1, 3, 2}, {2, 3, 4}}));
  EXPECT_EQ(pairScenario(90, 94, false),
            Triangles({{0, 1, 2}, {0, 5, 1}, {1, 3, 2}, {2, 3, 4}}));
}

TEST(ConsensusExtractor, PairWhereNeitherTriangleIsAddableAlone)
{
  // Vertex 0 has the fan (0,1,2)+(0,2,3) (first 1, last 3); (4,6,5) is an island. t_k =
  // (0,4,5) is a bow-tie at 0 only; t_j = (0,3,4) bridges the gap at 0 but alone is a
  // bow-tie at 4. Together they are manifold: only the pair rule can add them.
  const std::vector<VotedTriangle> c = {
    {{0, 1, 2}, 50}, {{0, 2, 3}, 50}, {{4, 6, 5}, 45}, {{0, 4, 5}, 40}, {{0, 3, 4}, 39}};
  ConsensusExtractor ex;
  ex.setSeedMode(SeedMode::Islands);
  Triangles out;
  std::vector<float> scores;
  ASSERT_TRUE(ex.extract(c, out, scores));
  EXPECT_EQ(checkMesh(out), "");
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {0, 2, 3}, {4, 6, 5}, {0, 4, 5}, {0, 3, 4}}));
  EXPECT_EQ(ex.getStats().pairs, 1u);
  EXPECT_EQ(scores, std::vector<float>({50, 50, 45, 40, 39}));
  ex.setPairExtraction(false);
  ASSERT_TRUE(ex.extract(c, out, scores));
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(ex.getStats().skipped, 2u);
}

// ------------------------------------------------------------------ seeds and modes
// (§4.5)

TEST(ConsensusExtractor, GrowModeSeedsEveryComponent)
{
  std::mt19937 rng(3);
  Triangles a = gridTriangulation(4, 4, rng, 0.0);
  Triangles b = gridTriangulation(4, 4, rng, 0.0);
  for (Triangle& t : b)
    t = Triangle(t.v[0] + 100, t.v[1] + 100, t.v[2] + 100);
  TriangleVotes votes;
  Triangles both = a;
  both.insert(both.end(), b.begin(), b.end());
  votes.addSample(both);
  votes.addSample(b);
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> scores;
  ASSERT_TRUE(ex.extract(votes, out, scores));
  EXPECT_EQ(out.size(), a.size() + b.size());
  EXPECT_EQ(ex.getStats().seeds, 2u);
  EXPECT_EQ(checkMesh(out), "");
  // The better-voted component comes first.
  EXPECT_GE(out.front().v[0], 100u);
}

TEST(ConsensusExtractor, GrowAndIslandsDifferOnDisconnectedStarts)
{
  // Islands takes the isolated (5,6,7) as soon as it is best; grow takes it only when the
  // first component cannot grow any more.
  const std::vector<VotedTriangle> c = {{{0, 1, 2}, 10}, {{5, 6, 7}, 9}, {{1, 0, 3}, 8}};
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> s;
  ASSERT_TRUE(ex.extract(c, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {0, 3, 1}, {5, 6, 7}}));
  ex.setSeedMode(SeedMode::Islands);
  ASSERT_TRUE(ex.extract(c, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {5, 6, 7}, {0, 3, 1}}));
}

TEST(ConsensusExtractor, OppositeOrientationsKeepTheBetterOne)
{
  const std::vector<VotedTriangle> c = {{{0, 2, 1}, 3}, {{0, 1, 2}, 5}, {{2, 1, 3}, 4}};
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> s;
  ASSERT_TRUE(ex.extract(c, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {1, 3, 2}}));
  EXPECT_EQ(ex.getStats().discarded, 1u);
}

TEST(ConsensusExtractor, MinVotesDropsRareCandidates)
{
  const std::vector<VotedTriangle> c = {{{0, 1, 2}, 5}, {{1, 0, 3}, 1}};
  ConsensusExtractor ex;
  ex.setMinVotes(2);
  Triangles out;
  std::vector<float> s;
  ASSERT_TRUE(ex.extract(c, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}}));
  EXPECT_EQ(ex.getStats().below_min_votes, 1u);
}

// ------------------------------------------------------------------ constraints (§4.7)

TEST(ConsensusExtractor, ConstraintsComeFirstExactlyAsGiven)
{
  // Constraints listed so that the second alone would be a bow-tie at 0 until the third
  // arrives; (0,1,2) reversed is incompatible with the first one.
  const Triangles constraints
    = {{1, 2, 0}, {0, 4, 5}, {0, 2, 1}, {0, 3, 4}, {2, 3, 0}, {7, 7, 8}};
  const std::vector<VotedTriangle> c = {{{0, 1, 2}, 9}, {{1, 0, 6}, 8}, {{0, 5, 6}, 7}};
  ConsensusExtractor ex;
  ex.setConstraints(constraints);
  Triangles out;
  std::vector<float> s;
  ASSERT_TRUE(ex.extract(c, out, s));
  EXPECT_EQ(ex.getStats().constraints_added, 4u);
  EXPECT_EQ(ex.getRejectedConstraints(), Triangles({{0, 2, 1}, {7, 7, 8}}));
  EXPECT_EQ(checkMesh(out, {{1, 2, 0}, {0, 4, 5}, {0, 3, 4}, {2, 3, 0}}), "");
  EXPECT_EQ(out[0], Triangle(1, 2, 0)); // as given, not canonicalised
  EXPECT_EQ(s[0], 9.0f);                // the candidate's score
  // (0,1,2) is the constraint itself; (1,0,6) and (0,5,6) close vertex 0's fan.
  EXPECT_EQ(out.size(), 6u);
  EXPECT_TRUE(ReferenceExtractor(ex).compatible({9, 10, 11}));
}

// ------------------------------------------------------------------ errors and stats

TEST(ConsensusExtractor, InvalidSettingsGiveAnErrorAndEmptyOutput)
{
  const std::vector<VotedTriangle> c = {{{0, 1, 2}, 1}};
  Triangles out = {{4, 5, 6}};
  std::vector<float> s = {1.0f};
  ConsensusExtractor ex;
  ex.setPairWindow(0.0f);
  EXPECT_FALSE(ex.extract(c, out, s));
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(s.empty());
  ex.setPairWindow(std::nanf(""));
  EXPECT_FALSE(ex.extract(c, out, s));
  ex.setPairWindow(0.9f);
  ex.setScoreMode(ScoreMode::Quality);
  EXPECT_FALSE(ex.extract(c, out, s));
  ex.setQualityFunction(fakeQuality);
  EXPECT_TRUE(ex.extract(c, out, s));
  EXPECT_EQ(out.size(), 1u);
}

TEST(ConsensusExtractor, EmptyAndDegenerateInput)
{
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> s;
  EXPECT_TRUE(ex.extract(std::vector<VotedTriangle>{}, out, s));
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(
    ex.extract(std::vector<VotedTriangle>{{{3, 3, 3}, 4}, {{1, 2, 1}, 2}}, out, s));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(ex.getStats().candidates, 0u);
}

TEST(ConsensusExtractor, ClosedSphereFromNoisyVotes)
{
  std::mt19937 rng(11);
  TriangleVotes votes;
  const Triangles truth = sphereTriangulation(6, 10, rng, 0.0);
  for (int s = 0; s < 5; ++s) {
    Triangles t = truth;
    for (Triangle& f : t)
      if (rng() % 10 == 0)
        f = f.flipped();
    const Triangles noise = noiseTriangles(30, 62, 4, rng);
    t.insert(t.end(), noise.begin(), noise.end());
    votes.addSample(t);
  }
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> s;
  ASSERT_TRUE(ex.extract(votes, out, s));
  EXPECT_EQ(checkMesh(out), "");
  // Closed: every directed edge has its twin.
  for (const Triangle& f : out)
    for (int i = 0; i < 3; ++i)
      EXPECT_EQ(directedCount(out, f.v[(i + 1) % 3], f.v[i]), 1);
  EXPECT_EQ(out.size(), truth.size());
}

TEST(ConsensusExtractor, RepeatedKeysAreSummedEvenInCandidateOrder)
{
  // In candidate order (votes descending) but (0,1,2) appears twice, once rotated: the
  // votes add up to 6 and beat (3,4,5)'s 5; (2,1,6) then grows from it.
  const std::vector<VotedTriangle> unordered
    = {{{0, 1, 2}, 4}, {{3, 4, 5}, 4}, {{1, 2, 0}, 2}, {{1, 6, 2}, 1}};
  const std::vector<VotedTriangle> presorted
    = {{{0, 1, 2}, 5}, {{3, 4, 5}, 4}, {{1, 6, 2}, 2}, {{0, 1, 2}, 1}};
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> s;
  ASSERT_TRUE(ex.extract(presorted, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {1, 6, 2}, {3, 4, 5}}));
  EXPECT_EQ(s, std::vector<float>({6, 2, 4}));
  EXPECT_EQ(ex.getStats().candidates, 3u);
  ASSERT_TRUE(ex.extract(unordered, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {1, 6, 2}, {3, 4, 5}}));
  EXPECT_EQ(s, std::vector<float>({6, 1, 4})); // grow mode: the neighbour before the seed
  // With a filter and two threads the filter is reset beside the repeated-key check,
  // then again for the re-ranked candidates: the same mesh.
  ex.setNumberOfThreads(2);
  ex.setFilter(std::make_shared<HistoryFilter>());
  ASSERT_TRUE(ex.extract(presorted, out, s));
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {1, 6, 2}, {3, 4, 5}}));
  EXPECT_EQ(s, std::vector<float>({6, 2, 4}));
  EXPECT_EQ(ex.getStats().candidates, 3u);
}

// ------------------------------------------------------------------ closing pairs (§4.6)

TEST(ConsensusExtractor, ClosingPairJoinsAGapTheBestCandidateBlocks)
{
  // The gap of PairWhereNeitherTriangleIsAddableAlone, but the best live candidate is
  // the blocker (1,8,7): a bow-tie at 1 with no partner, forever. The restart loop tries
  // a pair only there, so without closing pairs the gap stays open; the closing step
  // finds (0,4,5) + (0,3,4) further down the ranking.
  const std::vector<VotedTriangle> c
    = {{{0, 1, 2}, 50}, {{0, 2, 3}, 50}, {{4, 6, 5}, 45},
       {{1, 8, 7}, 42}, {{0, 4, 5}, 40}, {{0, 3, 4}, 20}};
  ConsensusExtractor ex;
  ex.setSeedMode(SeedMode::Islands);
  Triangles out;
  std::vector<float> scores;
  ex.setClosingPairs(false);
  ASSERT_TRUE(ex.extract(c, out, scores));
  EXPECT_EQ(out.size(), 3u);
  EXPECT_EQ(ex.getStats().pairs + ex.getStats().closing_pairs, 0u);
  ex.setClosingPairs(true);
  ASSERT_TRUE(ex.extract(c, out, scores));
  EXPECT_EQ(checkMesh(out), "");
  EXPECT_EQ(out, Triangles({{0, 1, 2}, {0, 2, 3}, {4, 6, 5}, {0, 4, 5}, {0, 3, 4}}));
  EXPECT_EQ(ex.getStats().closing_pairs, 1u);
  EXPECT_EQ(ex.getStats().pairs, 0u);
  EXPECT_EQ(scores, std::vector<float>({50, 50, 45, 40, 20}));
  // Closing pairs belong to pair extraction: off with it.
  ex.setPairExtraction(false);
  ASSERT_TRUE(ex.extract(c, out, scores));
  EXPECT_EQ(out.size(), 3u);
}

namespace {
/** Boundary half-edges of \a mesh (those without a twin). */
std::size_t
boundaryEdges(const Triangles& mesh)
{
  std::set<std::pair<VertexIndex, VertexIndex>> he;
  for (const Triangle& t : mesh)
    for (int i = 0; i < 3; ++i)
      he.insert({t.v[i], t.v[(i + 1) % 3]});
  std::size_t n = 0;
  for (const auto& e : he)
    n += he.count({e.second, e.first}) == 0;
  return n;
}
} // namespace

TEST(ConsensusExtractor, ClosingPairsAndHoleFillingCloseTheSlitsWhereFrontsMeet)
{
  // Tangent-Delaunay votes of a jittered closed sphere from a seed cover: the growth
  // meets itself (and other fronts) along lines where the local meshes disagree. Without
  // the two stages those lines stay one-triangle-wide slits; with them the sphere
  // closes, still manifold and oriented.
  std::size_t open_without = 0;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    // Radial noise of ±0.25 spacing: the local meshes disagree where they overlap.
    const Cloud::Ptr cloud = evenSphere(3000, 1.f, 0.4f, seed);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> noise(-0.25f * 0.065f, 0.25f * 0.065f);
    for (pcl::PointNormal& p : *cloud)
      p.getVector3fMap() *= 1.f + noise(rng);
    TangentDelaunaySampler<pcl::PointNormal> sampler;
    sampler.setSeedCover(2);
    sampler.setInputCloud(cloud);
    TriangleVotes votes;
    ASSERT_TRUE(sampler.vote(votes, 1, nullptr));
    ConsensusExtractor ex;
    Triangles out;
    std::vector<float> scores;
    ex.setFilter(std::make_shared<TriangleClashFilter>(*cloud));
    ex.setClosingPairs(false);
    ex.setHoleFilling(0);
    ASSERT_TRUE(ex.extract(votes, out, scores));
    EXPECT_EQ(checkMesh(out), "");
    const std::size_t before = boundaryEdges(out);
    open_without += before > 0;
    ex.setFilter(std::make_shared<TriangleClashFilter>(*cloud));
    ex.setClosingPairs(true);
    ex.setHoleFilling(16);
    const auto& c = *cloud;
    ex.setFillQualityFunction([&c](const Triangle& t) {
      const Eigen::Vector3f a = c[t.v[0]].getVector3fMap();
      const Eigen::Vector3f b = c[t.v[1]].getVector3fMap();
      const Eigen::Vector3f d = c[t.v[2]].getVector3fMap();
      return static_cast<float>(geometry::radiusRatio(a, b, d));
    });
    ASSERT_TRUE(ex.extract(votes, out, scores));
    const std::string what = "seed " + std::to_string(seed);
    EXPECT_EQ(checkMesh(out), "") << what;
    EXPECT_EQ(boundaryEdges(out), 0u) << what << ", " << before << " before";
    EXPECT_EQ(out.size(), 2 * cloud->size() - 4) << what; // closed genus 0: F = 2V - 4
    std::vector<Eigen::Vector3f> positions;
    for (const pcl::PointNormal& p : *cloud)
      positions.push_back(p.getVector3fMap());
    EXPECT_EQ(countClashingFaces(positions, out), 0u) << what;
    std::printf(
      "seed %u: boundary edges %zu -> %zu, closing pairs %zu, holes filled %zu\n", seed,
      before, boundaryEdges(out), ex.getStats().closing_pairs,
      ex.getStats().holes_filled);
  }
  std::printf("open without the stages: %zu of 4\n", open_without);
}

TEST(ConsensusExtractor, ClosingPairsCloseTheSeamWhereTwoCapsMeet)
{
  // A closed UV sphere whose two caps are given (constraints, as the meshes of two
  // tiling cells around a band are); the candidates are the ring of quads between ring 3
  // and ring 4 (5-9 votes, random diagonals) and four blockers (40 votes: bow-ties at a
  // ring-3 vertex toward two extra vertices, never addable, never paired, never seeds).
  // Every ring triangle is a bow-tie at its apex until a pair starts the zip, and the
  // restart loop tries a pair only at the best live candidate, a blocker: the ring stays
  // a slit one triangle wide (as on the shared scans: 18,134 boundary edges in 2 loops).
  // Closing pairs start the zip and the sphere closes.
  const int rings = 8, cols = 12;
  const auto ring
    = [cols](VertexIndex v) { return v < 2 ? -1 : static_cast<int>(v - 2) / cols; };
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    const Triangles sphere = sphereTriangulation(rings, cols, rng, 0.0);
    std::vector<VotedTriangle> soup;
    Triangles caps;
    for (const Triangle& t : sphere) {
      bool r3 = false, r4 = false;
      for (const VertexIndex v : t.v) {
        r3 = r3 || ring(v) == 3;
        r4 = r4 || ring(v) == 4;
      }
      if (r3 && r4)
        soup.push_back({t, 5u + static_cast<std::uint32_t>(rng() % 5)});
      else
        caps.push_back(t);
    }
    const VertexIndex extra = static_cast<VertexIndex>(2 + rings * cols);
    for (VertexIndex k = 0; k < 4; ++k)
      soup.push_back({{static_cast<VertexIndex>(2 + 3 * cols + 3 * k), extra + 2 * k,
                       extra + 2 * k + 1},
                      40u});
    ConsensusExtractor ex;
    ex.setConstraints(caps);
    Triangles out;
    std::vector<float> scores;
    ex.setClosingPairs(false);
    ASSERT_TRUE(ex.extract(soup, out, scores));
    const std::string what = "seed " + std::to_string(seed);
    EXPECT_EQ(checkMesh(out, caps), "") << what;
    EXPECT_EQ(boundaryEdges(out), static_cast<std::size_t>(2 * cols)) << what; // the slit
    ex.setClosingPairs(true);
    ASSERT_TRUE(ex.extract(soup, out, scores));
    EXPECT_EQ(checkMesh(out, caps), "") << what;
    EXPECT_EQ(boundaryEdges(out), 0u) << what;
    EXPECT_EQ(out.size(), sphere.size()) << what;
    EXPECT_EQ(ex.getStats().closing_pairs, 1u) << what;  // one pair, then the zip
    EXPECT_EQ(ex.getStats().fill_triangles, 0u) << what; // voted triangles only
  }
}

// ------------------------------------------------------------------ hole filling (§4.9)

TEST(ConsensusExtractor, HoleFillingClosesSmallHolesOfLargeComponentsOnly)
{
  std::mt19937 rng(5);
  const int rings = 16, cols = 24;
  const Triangles sphere = sphereTriangulation(rings, cols, rng, 0.0);
  // No sample voted the faces around vertex h: a hole bounded by h's link.
  const VertexIndex h = 2 + 7 * cols + 5;
  std::vector<VotedTriangle> soup;
  std::size_t around = 0;
  for (const Triangle& t : sphere)
    if (t.contains(h))
      ++around;
    else
      soup.push_back({t, 10});
  // A small separate patch (2x2 quads, boundary 8 edges): its own boundary, never filled.
  const Triangles patch = gridTriangulation(3, 3, rng, 0.0);
  for (const Triangle& t : patch)
    soup.push_back({{t.v[0] + 1000, t.v[1] + 1000, t.v[2] + 1000}, 5});
  ConsensusExtractor ex;
  Triangles out;
  std::vector<float> scores;
  ex.setHoleFilling(0);
  ASSERT_TRUE(ex.extract(soup, out, scores));
  const std::size_t open_edges = boundaryEdges(out);
  EXPECT_EQ(open_edges, around + 8); // the link of h and the patch's boundary
  ex.setHoleFilling(16);
  ASSERT_TRUE(ex.extract(soup, out, scores));
  EXPECT_EQ(checkMesh(out), "");
  EXPECT_EQ(boundaryEdges(out), 8u); // only the patch stays open
  EXPECT_EQ(ex.getStats().holes_filled, 1u);
  EXPECT_EQ(ex.getStats().fill_triangles, around - 2); // L - 2 ears for a loop of L
  EXPECT_EQ(out.size(), sphere.size() - around + patch.size() + around - 2);
  // Fill triangles come last, with score 0.
  for (std::size_t i = out.size() - (around - 2); i < out.size(); ++i)
    EXPECT_EQ(scores[i], 0.0f);
  // A limit below the hole's length leaves it open.
  ex.setHoleFilling(around - 1);
  ASSERT_TRUE(ex.extract(soup, out, scores));
  EXPECT_EQ(boundaryEdges(out), open_edges);
  // The filter's veto is respected: one that accepts only voted triangles fills nothing.
  class VotedOnly : public TriangleFilter
  {
  public:
    void reset(const std::vector<VotedTriangle>& c) override
    {
      for (const VotedTriangle& v : c)
        voted_.insert(v.triangle.canonical());
    }
    bool accept(const Triangle* t, std::size_t n) override
    {
      for (std::size_t i = 0; i < n; ++i)
        if (voted_.count(t[i].canonical()) == 0)
          return false;
      return true;
    }
    void insert(const Triangle&) override {}
    std::string getClassName() const override { return "VotedOnly"; }

  private:
    std::set<Triangle> voted_;
  };
  ex.setFilter(std::make_shared<VotedOnly>());
  ex.setHoleFilling(16);
  ASSERT_TRUE(ex.extract(soup, out, scores));
  EXPECT_EQ(boundaryEdges(out), open_edges);
  EXPECT_EQ(ex.getStats().fill_triangles, 0u);
}
