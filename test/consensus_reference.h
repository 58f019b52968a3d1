/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Test support: an independent mesh checker, a slow and obviously-correct reference of
 * the greedy restart semantics (docs/design.md §4.4–§4.7) that shares no code with
 * ManifoldBuilder or ConsensusExtractor, and seeded generators of voted triangle soups.
 */
#pragma once

#include <pcl_consensus/consensus_extractor.h>
#include <pcl_consensus/triangle_votes.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace test {

// ------------------------------------------------------------------ brute-force topology

/** Number of faces of \a faces with the directed edge a->b. O(|faces|). */
inline int
directedCount(const Triangles& faces, VertexIndex a, VertexIndex b)
{
  int n = 0;
  for (const Triangle& f : faces)
    n += f.hasDirectedEdge(a, b);
  return n;
}

/** The link of \a v as components: each a node set and whether it is a cycle. */
struct LinkComponent
{
  std::set<VertexIndex> nodes;
  bool cycle = true;
};

inline std::vector<LinkComponent>
linkGraph(const Triangles& faces, VertexIndex v)
{
  std::map<VertexIndex, std::vector<VertexIndex>> adj;
  for (const Triangle& f : faces)
    for (int i = 0; i < 3; ++i)
      if (f.v[i] == v) {
        adj[f.v[(i + 1) % 3]].push_back(f.v[(i + 2) % 3]);
        adj[f.v[(i + 2) % 3]].push_back(f.v[(i + 1) % 3]);
      }
  std::vector<LinkComponent> comps;
  std::set<VertexIndex> seen;
  for (const auto& kv : adj) {
    if (seen.count(kv.first))
      continue;
    comps.emplace_back();
    std::vector<VertexIndex> stack{kv.first};
    while (!stack.empty()) {
      const VertexIndex x = stack.back();
      stack.pop_back();
      if (!seen.insert(x).second)
        continue;
      comps.back().nodes.insert(x);
      comps.back().cycle = comps.back().cycle && adj[x].size() == 2;
      for (VertexIndex y : adj[x])
        stack.push_back(y);
    }
  }
  return comps;
}

/** Independent output check: every undirected edge has ≤ 2 faces, opposite directions
 * when 2; no face twice (either orientation); every vertex's faces form one fan; every
 * constraint is present with its orientation. Returns "" or the first problem found.
 */
inline std::string
checkMesh(const Triangles& faces, const Triangles& required = {})
{
  std::map<std::pair<VertexIndex, VertexIndex>, int> directed;
  std::set<std::vector<VertexIndex>> vertex_sets;
  std::set<VertexIndex> vertices;
  for (const Triangle& f : faces) {
    if (f.isDegenerate())
      return "degenerate face";
    std::vector<VertexIndex> s(f.v.begin(), f.v.end());
    std::sort(s.begin(), s.end());
    if (!vertex_sets.insert(s).second)
      return "a face appears twice";
    for (int i = 0; i < 3; ++i) {
      if (++directed[{f.v[i], f.v[(i + 1) % 3]}] > 1)
        return "same-direction half-edge pair";
      vertices.insert(f.v[i]);
    }
  }
  // With unique directed edges, an undirected edge has at most two faces. A vertex where
  // the required faces alone form several fans may keep several (never a closed one
  // beside others); every other vertex has exactly one fan.
  for (VertexIndex v : vertices) {
    const std::vector<LinkComponent> comps = linkGraph(faces, v);
    if (comps.size() == 1)
      continue;
    if (linkGraph(required, v).size() < 2)
      return "vertex " + std::to_string(v) + " has more than one fan";
    for (const LinkComponent& c : comps)
      if (c.cycle)
        return "vertex " + std::to_string(v) + " has a closed fan beside another";
  }
  for (const Triangle& c : required) {
    bool found = false;
    for (const Triangle& f : faces)
      found = found || f.sameOriented(c);
    if (!found)
      return "a constraint is missing";
  }
  return "";
}

// ------------------------------------------------------------------ reference extractor

/** A candidate as the reference sees it: ranked list entries. */
struct RefCandidate
{
  Triangle t;
  float score;
};

/** The slow reference of the restart semantics. Every query is a scan of M. */
class ReferenceExtractor
{
public:
  ReferenceExtractor(const ConsensusExtractor& cfg) : cfg_(cfg) {}

  bool grow() const { return cfg_.getSeedMode() == SeedMode::Grow; }

  /** §4.3 "incompatible": an edge of t interior in M, a vertex of t interior, an edge of
   * t in M with the same direction, or t in M with either orientation.
   */
  bool compatible(const Triangle& t) const
  {
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = t.v[i], b = t.v[(i + 1) % 3];
      if (directedCount(m_, a, b) > 0)
        return false;
      if (directedCount(m_, a, b) + directedCount(m_, b, a) >= 2)
        return false;
      const std::vector<LinkComponent> link = linkGraph(m_, a);
      if (link.size() == 1 && link[0].cycle)
        return false; // interior vertex
    }
    for (const Triangle& f : m_)
      if (f.contains(t.v[0]) && f.contains(t.v[1]) && f.contains(t.v[2]))
        return false;
    return true;
  }

  /** Vertices of \a extra whose fans M ∪ extra would break: a new separate fan (unless
   * \a allow_new, for constraints), or a closed fan beside another one.
   */
  int fanFailures(const Triangles& extra, VertexIndex* which = nullptr,
                  bool allow_new = false) const
  {
    Triangles all = m_;
    all.insert(all.end(), extra.begin(), extra.end());
    std::set<VertexIndex> vs;
    for (const Triangle& t : extra)
      vs.insert(t.v.begin(), t.v.end());
    int n = 0;
    for (VertexIndex v : vs) {
      const std::vector<LinkComponent> before = linkGraph(m_, v);
      const std::vector<LinkComponent> after = linkGraph(all, v);
      bool fail = false;
      for (const LinkComponent& c : after)
        fail = fail || (c.cycle && after.size() > 1);
      if (!allow_new) {
        if (before.empty())
          fail = fail || after.size() != 1;
        else
          for (const LinkComponent& c : after) {
            bool old = false;
            for (const LinkComponent& b : before)
              for (VertexIndex x : c.nodes)
                old = old || b.nodes.count(x) > 0;
            fail = fail || !old;
          }
      }
      if (fail) {
        ++n;
        if (which)
          *which = v;
      }
    }
    return n;
  }

  bool sharesEdge(const Triangle& t) const
  {
    for (int i = 0; i < 3; ++i) {
      const VertexIndex a = t.v[i], b = t.v[(i + 1) % 3];
      if (directedCount(m_, a, b) + directedCount(m_, b, a) > 0)
        return true;
    }
    return false;
  }

  bool used(VertexIndex v) const
  {
    for (const Triangle& f : m_)
      if (f.contains(v))
        return true;
    return false;
  }

  bool inM(const Triangle& t) const
  {
    for (const Triangle& f : m_)
      if (f.sameOriented(t))
        return true;
    return false;
  }

  bool addable(std::size_t r) const
  {
    const Triangle& t = cands_[r].t;
    return !filtered_[r] && !inM(t) && compatible(t) && fanFailures({t}) == 0
           && (!grow() || sharesEdge(t));
  }

  std::size_t firstAddable() const
  {
    for (std::size_t r = 0; r < cands_.size(); ++r)
      if (addable(r))
        return r;
    return npos;
  }

  bool pairValid(const Triangle& a, const Triangle& b) const
  {
    if (!compatible(a) || !compatible(b))
      return false;
    if (a.contains(b.v[0]) && a.contains(b.v[1]) && a.contains(b.v[2]))
      return false;
    for (int i = 0; i < 3; ++i)
      if (a.hasDirectedEdge(b.v[i], b.v[(i + 1) % 3]))
        return false;
    return fanFailures({a, b}) == 0;
  }

  void insert(const Triangle& t)
  {
    m_.push_back(t);
    if (cfg_.getFilter())
      cfg_.getFilter()->insert(t);
  }

  /** Candidates must already be ranked (score desc, key asc), constraints as given. */
  Triangles run(const std::vector<RefCandidate>& cands, std::vector<float>& scores_out)
  {
    cands_ = cands;
    filtered_.assign(cands.size(), false);
    m_.clear();
    std::vector<float> scores;
    if (cfg_.getFilter())
      cfg_.getFilter()->reset({});
    // Constraints in order: kept when compatible, even if they start a further fan.
    for (const Triangle& c : cfg_.getConstraints()) {
      if (c.isDegenerate() || inM(c) || !compatible(c) || fanFailures({c}, nullptr, true))
        continue;
      insert(c);
      float s = 0.0f;
      for (const RefCandidate& rc : cands)
        if (rc.t.sameOriented(c))
          s = rc.score;
      scores.push_back(s);
    }
    const float window = cfg_.getPairWindow();
    TriangleFilter* filter = cfg_.getFilter().get();
    for (;;) {
      std::size_t k = npos;
      for (std::size_t r = 0; r < cands.size() && k == npos; ++r)
        if (!filtered_[r] && !inM(cands[r].t) && compatible(cands[r].t))
          k = r;
      if (k == npos)
        break;
      std::size_t choice = npos;
      if (addable(k))
        choice = k;
      else {
        VertexIndex c = 0;
        const Triangle tk = cands[k].t;
        if (cfg_.getPairExtraction() && fanFailures({tk}, &c) == 1) {
          const int s = tk.v[0] == c ? 0 : (tk.v[1] == c ? 1 : 2);
          const VertexIndex x = tk.v[(s + 1) % 3], y = tk.v[(s + 2) % 3];
          std::size_t j = npos;
          for (std::size_t r = 0; r < cands.size() && j == npos; ++r) {
            const Triangle& t = cands[r].t;
            if (r == k || filtered_[r] || inM(t) || !compatible(t))
              continue;
            if (!(cands[r].score >= window * cands[k].score))
              continue;
            if (!t.contains(c) || (!t.contains(x) && !t.contains(y)))
              continue;
            if (!pairValid(tk, t))
              continue;
            const Triangle both[2] = {tk, t};
            if (filter && !filter->accept(both, 2))
              continue;
            j = r;
          }
          if (j != npos) {
            const std::size_t n = firstAddable();
            if (n == npos
                || (static_cast<double>(cands[k].score) + cands[j].score) / 2.0
                     > cands[n].score) {
              insert(tk);
              insert(cands[j].t);
              scores.push_back(cands[k].score);
              scores.push_back(cands[j].score);
              continue;
            }
          }
        }
        choice = firstAddable();
        if (choice == npos && cfg_.getPairExtraction() && cfg_.getClosingPairs()
            && closingPair(scores))
          continue;
        if (choice == npos && grow())
          for (std::size_t r = 0; r < cands.size() && choice == npos; ++r) {
            const Triangle& t = cands[r].t;
            if (!filtered_[r] && !used(t.v[0]) && !used(t.v[1]) && !used(t.v[2]))
              choice = r;
          }
        if (choice == npos)
          break;
      }
      if (filter && !filter->accept(&cands[choice].t, 1)) {
        filtered_[choice] = true;
        continue;
      }
      insert(cands[choice].t);
      scores.push_back(cands[choice].score);
    }
    scores_out = scores;
    return m_;
  }

  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

private:
  /** §4.6 closing pairs: the best-ranked live candidate with one bow-tie vertex c that
   * has a partner (any score) at c sharing an edge with it: both are added.
   */
  bool closingPair(std::vector<float>& scores)
  {
    TriangleFilter* filter = cfg_.getFilter().get();
    for (std::size_t k = 0; k < cands_.size(); ++k) {
      const Triangle tk = cands_[k].t;
      if (filtered_[k] || inM(tk) || !compatible(tk))
        continue;
      VertexIndex c = 0;
      if (fanFailures({tk}, &c) != 1)
        continue;
      const int s = tk.v[0] == c ? 0 : (tk.v[1] == c ? 1 : 2);
      const VertexIndex x = tk.v[(s + 1) % 3], y = tk.v[(s + 2) % 3];
      for (std::size_t r = 0; r < cands_.size(); ++r) {
        const Triangle& t = cands_[r].t;
        if (r == k || filtered_[r] || inM(t) || !compatible(t))
          continue;
        if (!t.contains(c) || (!t.contains(x) && !t.contains(y)))
          continue;
        if (!pairValid(tk, t))
          continue;
        const Triangle both[2] = {tk, t};
        if (filter && !filter->accept(both, 2))
          continue;
        insert(tk);
        insert(t);
        scores.push_back(cands_[k].score);
        scores.push_back(cands_[r].score);
        return true;
      }
    }
    return false;
  }

  const ConsensusExtractor& cfg_;
  std::vector<RefCandidate> cands_;
  std::vector<bool> filtered_;
  Triangles m_;
};

/** Rank voted candidates as the extractor documents it: canonical, degenerate dropped,
 * repeats summed, min votes, score, then (score desc, key asc).
 */
inline std::vector<RefCandidate>
rankCandidates(const std::vector<VotedTriangle>& input, const ConsensusExtractor& cfg,
               const ConsensusExtractor::QualityFunction& quality = {})
{
  std::map<Triangle, std::uint32_t> votes;
  for (const VotedTriangle& v : input)
    if (!v.triangle.isDegenerate())
      votes[v.triangle.canonical()] += v.votes;
  std::uint32_t max_votes = 0;
  for (const auto& kv : votes)
    max_votes = std::max(max_votes, kv.second);
  std::vector<RefCandidate> out;
  for (const auto& kv : votes) {
    if (kv.second < cfg.getMinVotes())
      continue;
    float s = static_cast<float>(kv.second);
    if (cfg.getScoreMode() == ScoreMode::Quality)
      s = quality(kv.first);
    else if (cfg.getScoreMode() == ScoreMode::FrequencyTimesQuality)
      s = static_cast<float>(kv.second) / static_cast<float>(max_votes)
          * quality(kv.first);
    out.push_back({kv.first, s});
  }
  std::stable_sort(
    out.begin(), out.end(),
    [](const RefCandidate& a, const RefCandidate& b) { return a.score > b.score; });
  return out;
}

// ------------------------------------------------------------------ soup generators

/** Two CCW triangles for the CCW quad (a,b,c,d), split along a-c or along b-d. */
inline void
appendQuad(Triangles& out, VertexIndex a, VertexIndex b, VertexIndex c, VertexIndex d,
           bool along_ac)
{
  if (along_ac) {
    out.push_back({a, b, c});
    out.push_back({a, c, d});
  } else {
    out.push_back({a, b, d});
    out.push_back({b, c, d});
  }
}

/** Reverse each triangle with probability \a p. */
inline void
flipSome(Triangles& tris, std::mt19937& rng, double p)
{
  std::bernoulli_distribution flip(p);
  for (Triangle& t : tris)
    if (flip(rng))
      t = t.flipped();
}

/** Two triangles per cell of a W×H grid, CCW in the plane, random diagonals. */
inline Triangles
gridTriangulation(int w, int h, std::mt19937& rng, double flip_probability)
{
  Triangles out;
  std::bernoulli_distribution diag(0.5);
  auto id = [w](int i, int j) { return static_cast<VertexIndex>(i * w + j); };
  for (int i = 0; i + 1 < h; ++i)
    for (int j = 0; j + 1 < w; ++j)
      appendQuad(out, id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j), diag(rng));
  flipSome(out, rng, flip_probability);
  return out;
}

/** A closed UV sphere: poles 0 and 1 + R·C ring vertices, random quad diagonals. */
inline Triangles
sphereTriangulation(int rings, int cols, std::mt19937& rng, double flip_probability)
{
  Triangles out;
  std::bernoulli_distribution diag(0.5);
  auto id = [cols](int r, int c) {
    return static_cast<VertexIndex>(2 + r * cols + (c % cols));
  };
  for (int c = 0; c < cols; ++c) {
    out.push_back({0, id(0, c), id(0, c + 1)});
    out.push_back({1, id(rings - 1, c + 1), id(rings - 1, c)});
  }
  for (int r = 0; r + 1 < rings; ++r)
    for (int c = 0; c < cols; ++c)
      appendQuad(out, id(r, c), id(r + 1, c), id(r + 1, c + 1), id(r, c + 1), diag(rng));
  flipSome(out, rng, flip_probability);
  return out;
}

/** Random triangles over vertex indices near each other (index distance ≤ spread). */
inline Triangles
noiseTriangles(int count, VertexIndex num_vertices, VertexIndex spread, std::mt19937& rng)
{
  Triangles out;
  std::uniform_int_distribution<VertexIndex> base(0, num_vertices - 1);
  std::uniform_int_distribution<int> off(-static_cast<int>(spread),
                                         static_cast<int>(spread));
  auto clampv = [num_vertices](long x) {
    return static_cast<VertexIndex>(
      std::min<long>(std::max<long>(x, 0), num_vertices - 1));
  };
  for (int i = 0; i < count; ++i) {
    const long a = base(rng);
    out.push_back({clampv(a), clampv(a + off(rng)), clampv(a + off(rng))});
  }
  return out;
}

} // namespace test
} // namespace pcl_consensus
