/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * BM_Extract: greedy consensus extraction on a synthetic soup of ≥ 2 M candidates over a
 * 450×450 grid (202,500 vertices): ten conflicting triangulations (random diagonals,
 * 10% flipped orientation) plus 150k noise triangles per sample between grid neighbours.
 * Items processed = candidates. Single thread: the extractor is sequential by nature.
 */
#include <pcl_consensus/consensus_extractor.h>
#include <pcl_consensus/triangle_votes.h>

#include "consensus_reference.h" // the soup generators the tests use

#include <benchmark/benchmark.h>

#include <random>

using namespace pcl_consensus;

namespace {

const std::vector<VotedTriangle>&
soup()
{
  static const std::vector<VotedTriangle> candidates = [] {
    const int w = 450;
    std::mt19937 rng(2024);
    std::uniform_int_distribution<int> cell(0, w - 1), step(-2, 2);
    auto id = [w](int i, int j) { return static_cast<VertexIndex>(i * w + j); };
    TriangleVotes votes;
    for (int s = 0; s < 10; ++s) {
      Triangles t = test::gridTriangulation(w, w, rng, 0.1);
      for (int n = 0; n < 150000; ++n) {
        const int i = cell(rng), j = cell(rng);
        auto clampi = [w](int x) { return std::min(std::max(x, 0), w - 1); };
        t.push_back({id(i, j), id(clampi(i + step(rng)), clampi(j + step(rng))),
                     id(clampi(i + step(rng)), clampi(j + step(rng)))});
      }
      votes.addSample(t);
    }
    return votes.getCandidates();
  }();
  return candidates;
}

void
BM_Extract(benchmark::State& state)
{
  const std::vector<VotedTriangle>& c = soup();
  ConsensusExtractor ex;
  ex.setPairExtraction(state.range(0) != 0);
  Triangles out;
  std::vector<float> scores;
  for (auto _ : state) {
    ex.extract(c, out, scores);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations())
                          * static_cast<std::int64_t>(c.size()));
  state.counters["candidates"] = static_cast<double>(c.size());
  state.counters["faces"] = static_cast<double>(out.size());
  state.counters["pairs"] = static_cast<double>(ex.getStats().pairs);
}
BENCHMARK(BM_Extract)->Arg(1)->Arg(0)->ArgName("pairs")->Unit(benchmark::kMillisecond);

} // namespace

BENCHMARK_MAIN();
