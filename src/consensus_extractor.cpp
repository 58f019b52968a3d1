/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/consensus_extractor.h>
#include <pcl_consensus/manifold_builder.h>
#include <pcl_consensus/rank_bitmap.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace pcl_consensus {

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;

enum State : std::uint8_t
{
  kNotYet,
  kAddable,
  kDiscarded,
  kAdded
};

bool
byKey(const VotedTriangle& a, const VotedTriangle& b)
{
  return a.triangle < b.triangle;
}

/** Canonicalise, drop degenerate triples, merge repeated keys by summing votes. */
std::vector<VotedTriangle>
normaliseCandidates(const std::vector<VotedTriangle>& input)
{
  std::vector<VotedTriangle> c;
  c.reserve(input.size());
  for (const VotedTriangle& v : input)
    if (!v.triangle.isDegenerate())
      c.push_back({v.triangle.canonical(), v.votes});
  std::sort(c.begin(), c.end(), byKey);
  std::size_t w = 0;
  for (std::size_t r = 0; r < c.size(); ++r) {
    if (w > 0 && c[w - 1].triangle == c[r].triangle)
      c[w - 1].votes += c[r].votes;
    else
      c[w++] = c[r];
  }
  c.resize(w);
  return c;
}

/** Everything one extraction needs; lives for one extract() call. */
class Run
{
public:
  Run(const ConsensusExtractor& cfg, ExtractionStats& stats) : cfg_(cfg), stats_(stats) {}

  /** Ranked candidates (score descending, key ascending) over vertices [0, nv). */
  void init(std::vector<Triangle>&& tris, std::vector<float>&& scores, std::size_t nv)
  {
    tris_ = std::move(tris);
    score_ = std::move(scores);
    const std::size_t n = tris_.size();
    state_.assign(n, kNotYet);
    addable_.reset(n);
    builder_.reset(nv);
    grow_ = cfg_.getSeedMode() == SeedMode::Grow;
    filter_ = cfg_.getFilter().get();
    // Incidence lists (CSR), each in rank order because ranks are visited in order.
    offset_.assign(nv + 1, 0);
    for (const Triangle& t : tris_)
      for (VertexIndex v : t.v)
        ++offset_[v + 1];
    for (std::size_t v = 0; v < nv; ++v)
      offset_[v + 1] += offset_[v];
    length_.assign(nv, 0);
    ids_.resize(offset_[nv]);
    for (std::uint32_t i = 0; i < n; ++i)
      for (VertexIndex v : tris_[i].v)
        ids_[offset_[v] + length_[v]++] = i;
  }

  /** §4.7: constraints first, exactly as given. A constraint that would only make a
   * bow-tie now (its neighbours come later in the list) is retried after the others, so a
   * valid constraint mesh is accepted in any order.
   */
  void addConstraints(const Triangles& constraints, std::vector<std::size_t>& rejected)
  {
    std::vector<std::size_t> pending;
    for (std::size_t i = 0; i < constraints.size(); ++i)
      pending.push_back(i);
    for (bool progress = true; progress && !pending.empty();) {
      progress = false;
      std::vector<std::size_t> later;
      for (std::size_t i : pending) {
        const Triangle& t = constraints[i];
        const Classification c = builder_.classify(t);
        if (c.status == AddStatus::Addable) {
          builder_.add(t);
          if (filter_)
            filter_->insert(t);
          ++stats_.constraints_added;
          progress = true;
        } else if (c.status == AddStatus::Incompatible)
          rejected.push_back(i);
        else
          later.push_back(i);
      }
      pending.swap(later);
    }
    rejected.insert(rejected.end(), pending.begin(), pending.end());
    std::sort(rejected.begin(), rejected.end());
    stats_.constraints_rejected = rejected.size();
  }

  /** The greedy loop of §4.4–§4.6, event-driven. */
  void extract()
  {
    for (std::uint32_t i = 0; i < tris_.size(); ++i)
      update(i);
    std::size_t top = 0, seed = 0;
    for (;;) {
      // t_k: the best remaining (not added, not discarded) candidate.
      while (top < tris_.size() && !live(top))
        ++top;
      if (top == tris_.size())
        break;
      std::size_t choice = RankBitmap::npos;
      bool is_seed = false;
      if (state_[top] == kAddable)
        choice = top;
      else {
        if (cfg_.getPairExtraction() && tryPair(top))
          continue;
        choice = addable_.first();
        if (choice == RankBitmap::npos && grow_) {
          choice = nextSeed(seed);
          is_seed = true;
        }
        if (choice == RankBitmap::npos)
          break;
      }
      if (filter_ && !filter_->accept(&tris_[choice], 1)) {
        ++stats_.filtered;
        discard(choice);
        continue;
      }
      builder_.add(tris_[choice]);
      added(choice);
      stats_.seeds += is_seed;
      for (VertexIndex v : tris_[choice].v)
        retest(v);
    }
    for (std::size_t i = top; i < tris_.size(); ++i)
      stats_.skipped += live(i);
  }

  const std::vector<std::uint32_t>& order() const { return order_; }

  const ManifoldBuilder& builder() const { return builder_; }

  float score(std::size_t rank) const { return score_[rank]; }

  /** Scores of the first \a nc triangles of \a mesh (the constraints): the score of the
   * same oriented candidate, 0 when there is none. O(C) expected.
   */
  void constraintScores(const Triangles& mesh, std::size_t nc,
                        std::vector<float>& scores) const
  {
    if (nc == 0)
      return;
    std::unordered_map<Triangle, std::size_t> where;
    for (std::size_t i = 0; i < nc; ++i)
      where.emplace(mesh[i].canonical(), i);
    for (std::size_t r = 0; r < tris_.size(); ++r) {
      const auto it = where.find(tris_[r]);
      if (it != where.end())
        scores[it->second] = score_[r];
    }
  }

private:
  bool live(std::size_t i) const { return state_[i] <= kAddable; }

  void discard(std::size_t i)
  {
    state_[i] = kDiscarded;
    addable_.erase(i);
  }

  void added(std::size_t i)
  {
    state_[i] = kAdded;
    addable_.erase(i);
    order_.push_back(static_cast<std::uint32_t>(i));
    ++stats_.added;
    if (filter_)
      filter_->insert(tris_[i]);
  }

  /** Re-derive candidate i's state from M. */
  void update(std::size_t i)
  {
    const Classification c = builder_.classify(tris_[i]);
    if (c.status == AddStatus::Incompatible) {
      ++stats_.discarded;
      discard(i);
    } else if (c.status == AddStatus::Addable && (c.shares_edge || !grow_)) {
      state_[i] = kAddable;
      addable_.insert(i);
    } else {
      state_[i] = kNotYet;
      addable_.erase(i);
    }
  }

  /** Vertex v's fan changed: only its candidates can change state. Compacts the list. */
  void retest(VertexIndex v)
  {
    std::uint32_t* ids = ids_.data() + offset_[v];
    const std::uint32_t n = length_[v];
    if (builder_.isInterior(v)) { // every remaining candidate at v is incompatible now
      for (std::uint32_t r = 0; r < n; ++r)
        if (live(ids[r])) {
          ++stats_.discarded;
          discard(ids[r]);
        }
      length_[v] = 0;
      return;
    }
    std::uint32_t w = 0;
    for (std::uint32_t r = 0; r < n; ++r) {
      const std::uint32_t i = ids[r];
      if (!live(i))
        continue;
      ids[w++] = i;
      update(i);
    }
    length_[v] = w;
  }

  /** Grow mode: the best live candidate whose three vertices are unused. Vertex use only
   * grows, so the cursor never moves back: O(C) over the whole run.
   */
  std::size_t nextSeed(std::size_t& cursor) const
  {
    for (; cursor < tris_.size(); ++cursor) {
      const Triangle& t = tris_[cursor];
      if (live(cursor) && !builder_.isUsed(t.v[0]) && !builder_.isUsed(t.v[1])
          && !builder_.isUsed(t.v[2]))
        return cursor;
    }
    return RankBitmap::npos;
  }

  /** §4.6: t_k (rank k) is not addable; if only one vertex c blocks it, look for the best
   * partner t_j across the gap at c and add the pair when its mean score beats the best
   * addable candidate. Returns true when the pair was added. O(|candidates at c|).
   */
  bool tryPair(std::size_t k)
  {
    const Triangle& tk = tris_[k];
    const Classification c = builder_.classify(tk);
    if (c.fan_failures != 1)
      return false;
    const VertexIndex cv = c.fan_failure_vertex;
    const int s = tk.v[0] == cv ? 0 : (tk.v[1] == cv ? 1 : 2);
    const VertexIndex x = tk.v[(s + 1) % 3], y = tk.v[(s + 2) % 3];
    const float need = cfg_.getPairWindow() * score_[k];
    const std::uint32_t* ids = ids_.data() + offset_[cv];
    std::size_t j = RankBitmap::npos;
    for (std::uint32_t r = 0; r < length_[cv]; ++r) {
      const std::uint32_t i = ids[r];
      if (i == k || !live(i))
        continue;
      if (score_[i] < need)
        break; // ranks are in descending score
      const Triangle& t = tris_[i];
      if (!t.contains(x) && !t.contains(y))
        continue;
      if (!builder_.canAddPair(tk, t))
        continue;
      const Triangle both[2] = {tk, t};
      if (filter_ && !filter_->accept(both, 2))
        continue;
      j = i;
      break;
    }
    if (j == RankBitmap::npos)
      return false;
    const std::size_t n = addable_.first();
    if (n != RankBitmap::npos
        && !((static_cast<double>(score_[k]) + score_[j]) / 2.0 > score_[n]))
      return false;
    builder_.addPair(tk, tris_[j]);
    added(k);
    added(j);
    ++stats_.pairs;
    for (const std::size_t i : {k, j})
      for (VertexIndex v : tris_[i].v)
        retest(v);
    return true;
  }

  const ConsensusExtractor& cfg_;
  ExtractionStats& stats_;
  bool grow_ = true;
  TriangleFilter* filter_ = nullptr;
  std::vector<Triangle> tris_;
  std::vector<float> score_;
  std::vector<std::uint8_t> state_;
  RankBitmap addable_;
  ManifoldBuilder builder_;
  std::vector<std::uint32_t> offset_, length_, ids_;
  std::vector<std::uint32_t> order_; ///< ranks in the order they were added
};

} // namespace

bool
ConsensusExtractor::extract(const TriangleVotes& votes, Triangles& triangles,
                            std::vector<float>& scores)
{
  return extract(votes.getCandidates(), triangles, scores);
}

bool
ConsensusExtractor::extract(const std::vector<VotedTriangle>& input, Triangles& triangles,
                            std::vector<float>& scores)
{
  triangles.clear();
  scores.clear();
  stats_ = ExtractionStats{};
  rejected_constraints_.clear();
  if (!(pair_window_ > 0.0f && pair_window_ <= 1.0f)) {
    PCL_ERROR("[pcl_consensus::ConsensusExtractor::extract] pair window %g is not in "
              "(0, 1].\n",
              static_cast<double>(pair_window_));
    return false;
  }
  if (score_mode_ != ScoreMode::Frequency && !quality_) {
    PCL_ERROR("[pcl_consensus::ConsensusExtractor::extract] the score mode needs a "
              "quality function (setQualityFunction).\n");
    return false;
  }

  // Candidates: normalised, min-vote filtered, scored, ranked. O(C log C).
  std::vector<VotedTriangle> cands = normaliseCandidates(input);
  std::uint32_t max_votes = 0;
  for (const VotedTriangle& c : cands)
    max_votes = std::max(max_votes, c.votes);
  struct Ranked
  {
    Triangle t;
    float score;
  };
  std::vector<Ranked> ranked;
  ranked.reserve(cands.size());
  for (const VotedTriangle& c : cands) {
    if (c.votes < min_votes_) {
      ++stats_.below_min_votes;
      continue;
    }
    float s = static_cast<float>(c.votes);
    if (score_mode_ != ScoreMode::Frequency) {
      float q = quality_(c.triangle);
      if (!std::isfinite(q))
        q = 0.0f;
      s = score_mode_ == ScoreMode::Quality
            ? q
            : static_cast<float>(c.votes) / static_cast<float>(max_votes) * q;
    }
    ranked.push_back({c.triangle, s});
  }
  cands.clear();
  cands.shrink_to_fit();
  // Keys are unique, so (score desc, key asc) is a strict order: the sort is
  // deterministic.
  std::sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) {
    return a.score != b.score ? a.score > b.score : a.t < b.t;
  });
  stats_.candidates = ranked.size();

  // Vertex range: indices are used directly (flat per-vertex arrays of max index + 1).
  std::size_t nv = 0;
  for (const Ranked& r : ranked)
    nv = std::max<std::size_t>(nv, std::max({r.t.v[0], r.t.v[1], r.t.v[2]}) + 1);
  for (const Triangle& t : constraints_)
    nv = std::max<std::size_t>(nv, std::max({t.v[0], t.v[1], t.v[2]}) + std::size_t{1});

  std::vector<Triangle> tris(ranked.size());
  std::vector<float> rank_score(ranked.size());
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    tris[i] = ranked[i].t;
    rank_score[i] = ranked[i].score;
  }
  ranked.clear();
  ranked.shrink_to_fit();

  Run run(*this, stats_);
  run.init(std::move(tris), std::move(rank_score), nv);
  if (filter_)
    filter_->reset(input);
  std::vector<std::size_t> rejected;
  run.addConstraints(constraints_, rejected);
  for (std::size_t i : rejected)
    rejected_constraints_.push_back(constraints_[i]);
  if (!rejected.empty())
    PCL_WARN("[pcl_consensus::ConsensusExtractor::extract] %zu of %zu constraint "
             "triangles were degenerate or incompatible and were skipped.\n",
             rejected.size(), constraints_.size());
  run.extract();

  // Output: constraints first (their candidate's score, 0 if none), then additions.
  triangles = run.builder().getTriangles();
  scores.assign(triangles.size(), 0.0f);
  const std::size_t nc = stats_.constraints_added;
  run.constraintScores(triangles, nc, scores);
  for (std::size_t i = 0; i < run.order().size(); ++i)
    scores[nc + i] = run.score(run.order()[i]);
  return true;
}

} // namespace pcl_consensus
