/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * libFuzzer target: bytes -> a triangle soup over a few vertices, constraints and
 * extractor options -> ConsensusExtractor. Aborts when the output breaks an invariant of
 * docs/design.md §4: manifold (≤ 2 faces an edge, one fan a vertex), consistently
 * oriented, accepted constraints first and as given, counts consistent, and the same mesh
 * as the slow reference implementation of the tests.
 *
 * Input layout: [options][vertex count][constraint count][pair window] then 4 bytes a
 * triangle (a, b, c modulo the vertex count, votes 1..8); the first triangles are the
 * constraints.
 */
#include <pcl_consensus/consensus_extractor.h>

#include "consensus_reference.h"

#include <pcl/console/print.h>

#include "fuzz_check.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>

using namespace pcl_consensus;
using pcl_consensus::fuzz::require;

namespace {

float
quality(const Triangle& t)
{
  const Triangle c = t.canonical();
  return static_cast<float>((c.v[0] * 7 + c.v[1] * 13 + c.v[2] * 29) % 10) / 10.0f;
}

} // namespace

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 4)
    return 0;
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  const std::uint8_t options = data[0];
  const VertexIndex vertices = 3 + data[1] % 30;
  const std::size_t constraint_count = data[2] % 8;
  ConsensusExtractor ex;
  ex.setSeedMode(options & 1 ? SeedMode::Islands : SeedMode::Grow);
  ex.setPairExtraction(options & 2);
  ex.setMinVotes(1 + ((options >> 2) & 3));
  const int score = (options >> 4) % 3;
  ex.setScoreMode(score == 0   ? ScoreMode::Frequency
                  : score == 1 ? ScoreMode::Quality
                               : ScoreMode::FrequencyTimesQuality);
  ex.setQualityFunction(quality);
  ex.setPairWindow(0.5f + 0.5f * static_cast<float>(data[3]) / 255.f); // (0.5, 1]

  std::vector<VotedTriangle> soup;
  Triangles constraints;
  for (std::size_t i = 4; i + 4 <= size; i += 4) {
    const Triangle t(data[i] % vertices, data[i + 1] % vertices, data[i + 2] % vertices);
    if (constraints.size() < constraint_count)
      constraints.push_back(t);
    else
      soup.push_back({t, 1u + data[i + 3] % 8u});
  }
  ex.setConstraints(constraints);
  ex.setHoleFilling(0); // new triangles, not candidates: the reference has none

  Triangles out;
  std::vector<float> scores;
  require(ex.extract(soup, out, scores), "extract() failed on valid settings");
  const ExtractionStats& st = ex.getStats();
  require(scores.size() == out.size(), "one score per triangle");
  require(st.constraints_added + st.constraints_rejected == constraints.size(),
          "every constraint is added or rejected");
  require(ex.getRejectedConstraints().size() == st.constraints_rejected,
          "rejected list matches the count");
  require(st.constraints_added <= out.size(), "accepted constraints are in the output");
  require(out.size() == st.constraints_added + st.added, "added count");
  for (const Triangle& t : out)
    for (VertexIndex v : t.v)
      require(v < vertices, "output vertex in range");

  // Accepted constraints come first, exactly as given, in the given order.
  const Triangles accepted(out.begin(),
                           out.begin() + static_cast<long>(st.constraints_added));
  std::size_t next = 0;
  for (const Triangle& c : constraints)
    if (next < accepted.size() && accepted[next] == c)
      ++next;
  require(next == accepted.size(), "accepted constraints are a subsequence, as given");

  // Every other triangle is a candidate with enough votes.
  std::map<Triangle, std::uint32_t> votes;
  for (const VotedTriangle& v : soup)
    if (!v.triangle.isDegenerate())
      votes[v.triangle.canonical()] += v.votes;
  for (std::size_t i = accepted.size(); i < out.size(); ++i) {
    const auto it = votes.find(out[i].canonical());
    require(it != votes.end(), "an added triangle is a candidate");
    require(it->second >= ex.getMinVotes(), "an added triangle has the minimum votes");
  }

  // Manifold, oriented, no bow-tie (except where the constraints themselves make one).
  const std::string problem = test::checkMesh(out, accepted);
  if (!problem.empty()) {
    std::fprintf(stderr, "fuzz_extractor: %s\n", problem.c_str());
    std::abort();
  }

  // The slow reference of the restart semantics gives the same mesh.
  test::ReferenceExtractor reference(ex);
  std::vector<float> ref_scores;
  const Triangles slow
    = reference.run(test::rankCandidates(soup, ex, quality), ref_scores);
  require(slow == out, "same mesh as the reference extractor");
  require(ref_scores == scores, "same scores as the reference extractor");
  return 0;
}
