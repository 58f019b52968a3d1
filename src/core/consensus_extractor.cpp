/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "rank_bitmap.h"
#include <pcl_consensus/consensus_extractor.h>
#include <pcl_consensus/manifold_builder.h>

#include "core/parallel.h"

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <system_error>
#include <thread>
#include <unordered_map>

namespace pcl_consensus {

namespace {

/** Hole filling closes a loop of L edges only on a component of ≥ this × L² faces. */
constexpr std::size_t kFillFaceFactor = 4;

/** Candidate states; the first three are "live". */
enum State : std::uint8_t
{
  kNotYet,    ///< classified: not addable now
  kAddable,   ///< classified: addable now
  kDirty,     ///< a vertex changed since it was classified
  kDiscarded, ///< incompatible or vetoed by the filter, forever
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

/** Canonical, non-degenerate and strictly in candidate order (votes descending, key
 * ascending)? Then keys are unique within each vote count. O(C).
 */
bool
isCandidateOrdered(const std::vector<VotedTriangle>& c)
{
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Triangle& t = c[i].triangle;
    if (t.isDegenerate() || !(t == t.canonical()))
      return false;
    if (i > 0
        && !(c[i - 1].votes > c[i].votes
             || (c[i - 1].votes == c[i].votes && c[i - 1].triangle < t)))
      return false;
  }
  return true;
}

/** Everything one extraction needs; lives for one extract() call.
 *
 * Laziness keeps it fast and exact. A candidate's state depends only on the fans of its
 * three vertices, so when a face is added its incident candidates are merely marked
 * dirty (O(1) each); a dirty candidate is classified only when the reference algorithm
 * would look at it: when it is the best pending rank, the best remaining candidate, or a
 * pair partner. `pending_` holds the ranks that are addable or dirty, so its smallest
 * clean-addable member, found by classifying dirty ranks in order, is exactly the
 * reference's "first addable candidate".
 */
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
    class_.assign(n, Classification{});
    pending_.reset(n);
    builder_.reset(nv);
    grow_ = cfg_.getSeedMode() == SeedMode::Grow;
    closing_ = cfg_.getPairExtraction() && cfg_.getClosingPairs();
    // Nothing is known about closing pairs yet: every candidate may have one.
    unknown_.reset(closing_ ? n : 0);
    for (std::size_t i = 0; closing_ && i < n; ++i)
      unknown_.insert(i);
    touched_.clear();
    touched_flag_.assign(closing_ ? nv : 0, 0);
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

  /** §4.7: constraints first, in order, exactly as given. A constraint may leave a vertex
   * with several fans (a subset of a manifold mesh has such bow-ties); only degenerate or
   * incompatible ones are rejected. O(1) each.
   */
  void addConstraints(const Triangles& constraints, std::vector<std::size_t>& rejected)
  {
    for (std::size_t i = 0; i < constraints.size(); ++i) {
      const Triangle& t = constraints[i];
      const bool in_range = t.v[0] < builder_.getNumberOfVertices()
                            && t.v[1] < builder_.getNumberOfVertices()
                            && t.v[2] < builder_.getNumberOfVertices();
      if (in_range && builder_.addConstraint(t)) {
        if (filter_)
          filter_->insert(t);
        ++stats_.constraints_added;
      } else
        rejected.push_back(i);
    }
    stats_.constraints_rejected = rejected.size();
  }

  /** The greedy loop of §4.4–§4.6. False when stopped by the run control. */
  bool extract()
  {
    const std::size_t n = tris_.size();
    const RunControl* control = cfg_.getRunControl().get();
    std::size_t steps = 0, reported = 0;
    // Initial states. Empty M: every candidate is addable in islands mode and none in
    // grow mode (no edge to share), no classification needed. After constraints: all
    // dirty.
    for (std::size_t i = 0; i < n; ++i)
      if (builder_.size() > 0)
        markDirty(i);
      else {
        class_[i].status = AddStatus::Addable; // what classify() says against empty M
        if (!grow_) {
          state_[i] = kAddable;
          pending_.insert(i);
        }
      }
    std::size_t top = 0, seed = 0;
    for (;;) {
      // t_k: the best remaining (not added, not incompatible) candidate.
      for (; top < n; ++top) {
        if (state_[top] == kDirty)
          update(top);
        if (live(top))
          break;
      }
      if (top == n)
        break;
      // Progress and the stop request: a relaxed load every 4096 steps (~1 ms).
      if (control && (++steps & 4095u) == 0) {
        if (control->stopRequested())
          return false;
        // Faces added of the ~2V a closed surface over the V vertices has (the ranks
        // themselves advance too unevenly to tell the time left); kept below the total,
        // which only the end reports.
        const std::size_t faces = std::min(builder_.size(), expectedFaces() - 1);
        if (faces > reported)
          control->progress("extraction", reported = faces, expectedFaces());
      }
      std::size_t choice = RankBitmap::npos;
      bool is_seed = false;
      if (state_[top] == kAddable)
        choice = top;
      else {
        if (cfg_.getPairExtraction() && tryPair(top))
          continue;
        choice = firstAddable();
        if (choice == RankBitmap::npos && closing_ && tryClosingPair())
          continue;
        if (choice == RankBitmap::npos && grow_) {
          choice = nextSeed(seed);
          is_seed = true;
        }
        if (choice == RankBitmap::npos)
          break;
      }
      const auto choice_id = static_cast<std::uint32_t>(choice);
      if (filter_ && !filter_->acceptCandidates(&tris_[choice], &choice_id, 1)) {
        ++stats_.filtered;
        discard(choice);
        continue;
      }
      builder_.add(tris_[choice]);
      added(choice);
      stats_.seeds += is_seed;
      for (VertexIndex v : tris_[choice].v)
        touch(v);
    }
    // Settle the dirty leftovers so the statistics are those of the reference.
    for (std::size_t i = top; i < n; ++i) {
      if (state_[i] == kDirty)
        update(i);
      stats_.skipped += live(i);
    }
    return true;
  }

  const std::vector<std::uint32_t>& order() const { return order_; }
  const std::vector<Triangle>& candidates() const { return tris_; }

  /** §4.9 hole filling: every boundary loop of M with 3..max_edges edges is closed by
   * ear clipping. A loop v_0 -> v_1 -> ... (the boundary half-edges of M's faces) gets
   * ears (v_{i+1}, v_i, v_{i-1}), which hold the twins of the loop's edges: the fan of
   * v_i closes, its neighbours' fans extend, and the last ear closes three. Each step
   * takes the best ear (fill quality, then loop order) that ManifoldBuilder finds
   * addable and the filter accepts; a loop with no such ear stays as far as it got.
   * Vertices with several fans (constraints), and loops through a vertex no candidate
   * uses, are left alone. Only a loop of a component
   * with at least kFillFaceFactor · L² faces is filled: a patch (nearly planar or not)
   * whose whole boundary is L edges long holds about L²/(4π) / 0.43 ≈ 0.19 L² triangles
   * of mean edge length (isoperimetric bound), so this keeps a small separate patch from
   * being closed into a two-sided pillow, with a margin of 20×; a loop that short on a
   * component that large is a hole in it. O(F α) to find the loops and components,
   * O(L²) per loop of L edges.
   */
  void fillHoles(std::size_t max_edges)
  {
    if (max_edges < 3)
      return;
    const ConsensusExtractor::QualityFunction& quality = cfg_.getFillQualityFunction();
    const std::size_t nv = builder_.getNumberOfVertices();
    constexpr VertexIndex kNone = ~VertexIndex{0};
    std::vector<VertexIndex> next(nv, kNone);
    const Triangles& faces = builder_.getTriangles();
    const std::size_t nf = faces.size();
    // Which face edges have no twin: read-only tests of M (a cache miss or two each),
    // split over the threads; the writes below stay in face order.
    std::vector<std::uint8_t> open(nf, 0);
    const int team
      = omp_in_parallel() ? 1 : threadCount(cfg_.getNumberOfThreads(), nf / 16384);
#pragma omp parallel for num_threads(team) schedule(static)
    for (std::ptrdiff_t sf = 0; sf < static_cast<std::ptrdiff_t>(nf); ++sf) {
      const auto f = static_cast<std::size_t>(sf);
      std::uint8_t bits = 0;
      for (int k = 0; k < 3; ++k)
        if (!builder_.hasDirectedEdge(faces[f].v[(k + 1) % 3], faces[f].v[k]))
          bits = static_cast<std::uint8_t>(bits | (1u << k));
      open[f] = bits;
    }
    for (std::size_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k)
        if ((open[f] >> k) & 1u) {
          const VertexIndex a = faces[f].v[k], b = faces[f].v[(k + 1) % 3];
          next[a] = next[a] == kNone ? b : kNone - 1; // kNone - 1: several (bow-tie)
        }
    // Components over vertices (with one fan per vertex, vertex-connected faces share
    // edges) and their face counts.
    std::vector<VertexIndex> root(nv);
    for (VertexIndex v = 0; v < nv; ++v)
      root[v] = v;
    const auto find = [&root](VertexIndex v) {
      while (root[v] != v)
        v = root[v] = root[root[v]];
      return v;
    };
    for (const Triangle& t : faces)
      for (int k = 1; k < 3; ++k) {
        const VertexIndex a = find(t.v[0]), b = find(t.v[k]);
        if (a != b)
          root[std::max(a, b)] = std::min(a, b);
      }
    std::vector<std::uint32_t> component_faces(nv, 0);
    for (const Triangle& t : faces)
      ++component_faces[find(t.v[0])];
    std::vector<VertexIndex> loop;
    std::vector<float> ear_quality;
    for (VertexIndex start = 0; start < nv; ++start) {
      if (next[start] >= kNone - 1)
        continue;
      // Walk the loop once, from its smallest vertex (the first one met), marking it.
      loop.clear();
      bool simple = true;
      for (VertexIndex v = start; next[v] != kNone;) {
        // A vertex no candidate uses belongs to the constraints only: with constraints
        // (a part of a bigger mesh, such as the triangles around a tiling band) a loop
        // through it can be the part's outer border, not a hole.
        if (next[v] == kNone - 1 || builder_.getNumberOfFans(v) != 1
            || offset_[v + 1] == offset_[v]) {
          simple = false;
          break;
        }
        loop.push_back(v);
        const VertexIndex w = next[v];
        next[v] = kNone;
        v = w;
        if (loop.size() > nv)
          break;
      }
      for (const VertexIndex v : loop)
        next[v] = kNone; // visited
      if (!simple || loop.size() < 3 || loop.size() > max_edges
          || component_faces[find(loop[0])] < kFillFaceFactor * loop.size() * loop.size())
        continue;
      if (fillLoop(loop, quality, ear_quality))
        ++stats_.holes_filled;
    }
  }

  /** Fills added by fillHoles(), after the order() additions. */
  std::size_t fillCount() const
  {
    return fills_;
  }

  /** The unit of extraction progress: faces of a closed mesh over the vertices (≥ 2). */
  std::size_t expectedFaces() const
  {
    return std::max<std::size_t>(2, 2 * builder_.getNumberOfVertices());
  }

  const ManifoldBuilder& builder() const
  {
    return builder_;
  }

  float score(std::size_t rank) const
  {
    return score_[rank];
  }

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

  /** Does a canonical key occur twice? Equal keys share their smallest vertex v, so only
   * the pairs (v1, v2) of the candidates starting at v are compared. O(C log k).
   */
  bool hasRepeatedKeys() const
  {
    std::vector<std::uint64_t> keys;
    for (std::size_t v = 0; v + 1 < offset_.size(); ++v) {
      keys.clear();
      for (std::uint32_t r = offset_[v]; r < offset_[v] + length_[v]; ++r) {
        const Triangle& t = tris_[ids_[r]];
        if (t.v[0] == v)
          keys.push_back((static_cast<std::uint64_t>(t.v[1]) << 32) | t.v[2]);
      }
      std::sort(keys.begin(), keys.end());
      if (std::adjacent_find(keys.begin(), keys.end()) != keys.end())
        return true;
    }
    return false;
  }

private:
  /** Ear clipping of one boundary loop (see fillHoles()); true when it closed. */
  bool fillLoop(std::vector<VertexIndex>& loop,
                const ConsensusExtractor::QualityFunction& quality,
                std::vector<float>& ear_quality)
  {
    while (loop.size() >= 3) {
      const std::size_t n = loop.size();
      // Without a quality every ear may be tried (loop order); with one, an ear of
      // quality ≤ 0 (or not finite) never is: the caller's veto (e.g. against normals).
      ear_quality.assign(n, 1.0f);
      if (quality)
        for (std::size_t i = 0; i < n; ++i) {
          const float q = quality(ear(loop, i));
          ear_quality[i] = std::isfinite(q) && q > 0.0f ? q : -1.0f;
        }
      std::size_t chosen = n;
      for (;;) {
        // Best untried ear: highest quality, ties in loop order.
        std::size_t best = n;
        for (std::size_t i = 0; i < n; ++i)
          if (ear_quality[i] >= 0.0f && (best == n || ear_quality[i] > ear_quality[best]))
            best = i;
        if (best == n)
          break;
        const Triangle t = ear(loop, best);
        ear_quality[best] = -1.0f; // tried
        const Classification c = builder_.classify(t);
        if (c.status != AddStatus::Addable || (filter_ && !filter_->accept(&t, 1)))
          continue;
        builder_.add(t);
        if (filter_)
          filter_->insert(t);
        ++fills_;
        ++stats_.fill_triangles;
        chosen = best;
        break;
      }
      if (chosen == n)
        return false;
      if (n == 3)
        return true;
      loop.erase(loop.begin() + static_cast<long>(chosen));
    }
    return false;
  }

  /** The ear at loop position i: (v_{i+1}, v_i, v_{i-1}). */
  static Triangle ear(const std::vector<VertexIndex>& loop, std::size_t i)
  {
    const std::size_t n = loop.size();
    return Triangle(loop[(i + 1) % n], loop[i], loop[(i + n - 1) % n]);
  }

  /** Not added and not known to be incompatible (dirty candidates count as live). */
  bool live(std::size_t i) const
  {
    return state_[i] <= kDirty;
  }

  void discard(std::size_t i)
  {
    state_[i] = kDiscarded;
    pending_.erase(i);
    if (closing_)
      unknown_.erase(i);
  }

  void markDirty(std::size_t i)
  {
    state_[i] = kDirty;
    pending_.insert(i);
  }

  void added(std::size_t i)
  {
    state_[i] = kAdded;
    pending_.erase(i);
    if (closing_)
      unknown_.erase(i);
    order_.push_back(static_cast<std::uint32_t>(i));
    ++stats_.added;
    if (filter_)
      filter_->insertCandidate(tris_[i], static_cast<std::uint32_t>(i));
  }

  /** Classify candidate i against M. O(deg) of its three vertices. */
  void update(std::size_t i)
  {
    const Classification c = builder_.classify(tris_[i]);
    class_[i] = c;
    if (c.status == AddStatus::Incompatible) {
      ++stats_.discarded;
      discard(i);
    } else if (c.status == AddStatus::Addable && (c.shares_edge || !grow_)) {
      state_[i] = kAddable;
      pending_.insert(i);
    } else {
      state_[i] = kNotYet;
      pending_.erase(i);
    }
  }

  /** builder_.classify(tris_[i]) for a live candidate, from class_ when it is clean. A
   * candidate's classification depends only on the fans of its three vertices, and every
   * change of those marks it dirty (touch()), so a clean candidate's class_ entry (set by
   * its last update(), or the empty-M value before any face) is the current one. Saves
   * ~1.2 classifications per added face on a BPA sweep (pairs and closing pairs re-asked
   * them). */
  Classification classification(std::size_t i) const
  {
    if (state_[i] == kNotYet || state_[i] == kAddable)
      return class_[i];
    return builder_.classify(tris_[i]);
  }

  /** The smallest addable rank: classify dirty pending ranks in order until one is. */
  std::size_t firstAddable()
  {
    for (std::size_t i = pending_.first(); i != RankBitmap::npos; i = pending_.first()) {
      if (state_[i] == kDirty)
        update(i);
      if (state_[i] == kAddable)
        return i;
    }
    return RankBitmap::npos;
  }

  /** Vertex v's fan changed: its live candidates become dirty; dead ones are compacted
   * out of its list. A closed fan makes all of them incompatible at once.
   */
  void touch(VertexIndex v)
  {
    std::uint32_t* ids = ids_.data() + offset_[v];
    const std::uint32_t n = length_[v];
    const bool interior = builder_.isInterior(v);
    if (closing_ && !interior && !touched_flag_[v]) {
      touched_flag_[v] = 1;
      touched_.push_back(v);
    }
    std::uint32_t w = 0;
    for (std::uint32_t r = 0; r < n; ++r) {
      const std::uint32_t i = ids[r];
      if (!live(i))
        continue;
      if (interior) {
        ++stats_.discarded;
        discard(i);
        continue;
      }
      ids[w++] = i;
      markDirty(i);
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
        return cursor; // all vertices unused: compatible even if still marked dirty
    }
    return RankBitmap::npos;
  }

  /** §4.6: t_k (rank k) is not addable; if only one vertex c blocks it, look for the best
   * partner t_j across the gap at c and add the pair when its mean score beats the best
   * addable candidate. Returns true when the pair was added. O(|candidates at c|).
   */
  bool tryPair(std::size_t k)
  {
    const Classification c = classification(k);
    if (c.fan_failures != 1)
      return false;
    const std::size_t j = pairPartner(k, c.fan_failure_vertex, cfg_.getPairWindow());
    if (j == RankBitmap::npos)
      return false;
    const std::size_t n = firstAddable();
    if (n != RankBitmap::npos
        && !((static_cast<double>(score_[k]) + score_[j]) / 2.0 > score_[n]))
      return false;
    addPair(k, j);
    ++stats_.pairs;
    return true;
  }

  /** The best live partner of t_k (not addable: one bow-tie vertex \a cv) across the
   * gap at cv: a candidate at cv sharing the edge (cv, x) or (cv, y) of t_k, with score
   * ≥ window · score(t_k), that ManifoldBuilder and the filter accept together with t_k.
   * npos when there is none. O(|candidates at cv|).
   */
  std::size_t pairPartner(std::size_t k, VertexIndex cv, float window)
  {
    const Triangle tk = tris_[k];
    const int s = tk.v[0] == cv ? 0 : (tk.v[1] == cv ? 1 : 2);
    const VertexIndex x = tk.v[(s + 1) % 3], y = tk.v[(s + 2) % 3];
    const float need = window * score_[k];
    const std::uint32_t* ids = ids_.data() + offset_[cv];
    for (std::uint32_t r = 0; r < length_[cv]; ++r) {
      const std::uint32_t i = ids[r];
      if (i == k || !live(i))
        continue;
      if (score_[i] < need)
        break; // ranks are in descending score
      const Triangle& t = tris_[i];
      if (!t.contains(x) && !t.contains(y))
        continue;
      if (state_[i] == kDirty) {
        update(i);
        if (!live(i))
          continue;
      }
      if (!builder_.canAddPair(tk, t))
        continue;
      const Triangle both[2] = {tk, t};
      const std::uint32_t both_ids[2]
        = {static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(i)};
      if (filter_ && !filter_->acceptCandidates(both, both_ids, 2))
        continue;
      return i;
    }
    return RankBitmap::npos;
  }

  void addPair(std::size_t k, std::size_t j)
  {
    builder_.addPair(tris_[k], tris_[j]);
    added(k);
    added(j);
    for (const std::size_t i : {k, j})
      for (VertexIndex v : tris_[i].v)
        touch(v);
  }

  /** §4.6 closing pairs: nothing is addable, so join two sheets where the best-ranked
   * live candidate with one bow-tie vertex has any partner (no window) across the gap.
   * That is where two fronts of one growth met (a slit one triangle wide), or a front
   * met another component. Exact and lazy: `unknown_` holds every live candidate whose
   * pair test may have changed since it last failed. A test depends on the fans of t_k's
   * vertices and of its partners' (candidates sharing two vertices with t_k); so the
   * candidates within two steps of a vertex touched since the last call are re-queued
   * (the touched vertices are mostly interior by then, with empty lists). Partners only
   * die and the filter only rejects more as M grows, so a failed test stays failed
   * otherwise. Cost O(Σ deg²) over the open touched vertices plus one test per queued
   * candidate.
   */
  bool tryClosingPair()
  {
    for (const VertexIndex v : touched_) {
      touched_flag_[v] = 0;
      const std::uint32_t* ids = ids_.data() + offset_[v];
      for (std::uint32_t r = 0; r < length_[v]; ++r) {
        if (!live(ids[r]))
          continue;
        for (const VertexIndex p : tris_[ids[r]].v) {
          const std::uint32_t* near = ids_.data() + offset_[p];
          for (std::uint32_t q = 0; q < length_[p]; ++q)
            if (live(near[q]))
              unknown_.insert(near[q]);
        }
      }
    }
    touched_.clear();
    for (std::size_t k = unknown_.first(); k != RankBitmap::npos; k = unknown_.first()) {
      unknown_.erase(k);
      if (state_[k] == kDirty)
        update(k);
      if (!live(k))
        continue;
      const Classification c = classification(k);
      if (c.status != AddStatus::NotYet || c.fan_failures != 1)
        continue;
      const std::size_t j = pairPartner(k, c.fan_failure_vertex, 0.0f);
      if (j == RankBitmap::npos)
        continue;
      addPair(k, j);
      ++stats_.closing_pairs;
      return true;
    }
    return false;
  }

  const ConsensusExtractor& cfg_;
  ExtractionStats& stats_;
  bool grow_ = true;
  TriangleFilter* filter_ = nullptr;
  std::vector<Triangle> tris_;
  std::vector<float> score_;
  std::vector<std::uint8_t> state_;
  std::vector<Classification> class_; ///< of each clean candidate (classification())
  RankBitmap pending_;                ///< ranks that are addable or dirty
  bool closing_ = false;              ///< closing pairs on
  RankBitmap unknown_; ///< closing: live ranks whose pair test may succeed now
  std::vector<VertexIndex> touched_;       ///< closing: open vertices touched since
  std::vector<std::uint8_t> touched_flag_; ///< closing: in touched_
  ManifoldBuilder builder_;
  std::vector<std::uint32_t> offset_, length_, ids_;
  std::vector<std::uint32_t> order_; ///< ranks in the order they were added
  std::size_t fills_ = 0;            ///< hole-filling triangles after them
};

/** Number of vertices the flat per-vertex arrays need: max index + 1. */
std::size_t
vertexCount(const std::vector<Triangle>& tris)
{
  std::size_t nv = 0;
  for (const Triangle& t : tris)
    nv = std::max<std::size_t>(nv, std::max({t.v[0], t.v[1], t.v[2]}) + std::size_t{1});
  return nv;
}

} // namespace

void
ConsensusExtractor::rankCandidates(const std::vector<VotedTriangle>& input,
                                   bool presorted, std::vector<Triangle>& tris,
                                   std::vector<float>& scores,
                                   std::vector<std::uint32_t>& votes)
{
  tris.clear();
  scores.clear();
  votes.clear();
  stats_.below_min_votes = 0;
  if (presorted) { // already canonical, unique (checked later) and ranked by votes
    tris.reserve(input.size());
    scores.reserve(input.size());
    votes.reserve(input.size());
    for (const VotedTriangle& c : input) {
      if (c.votes < min_votes_) {
        ++stats_.below_min_votes;
        continue;
      }
      tris.push_back(c.triangle);
      scores.push_back(static_cast<float>(c.votes));
      votes.push_back(c.votes);
    }
    stats_.candidates = tris.size();
    return;
  }
  // Normalise, filter, score, rank. O(C log C).
  const std::vector<VotedTriangle> cands = normaliseCandidates(input);
  std::uint32_t max_votes = 0;
  for (const VotedTriangle& c : cands)
    max_votes = std::max(max_votes, c.votes);
  struct Ranked
  {
    Triangle t;
    float score;
    std::uint32_t votes;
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
    ranked.push_back({c.triangle, s, c.votes});
  }
  // Keys are unique, so (score desc, key asc) is a strict order: deterministic.
  std::sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) {
    return a.score != b.score ? a.score > b.score : a.t < b.t;
  });
  tris.resize(ranked.size());
  scores.resize(ranked.size());
  votes.resize(ranked.size());
  for (std::size_t i = 0; i < ranked.size(); ++i) {
    tris[i] = ranked[i].t;
    scores[i] = ranked[i].score;
    votes[i] = ranked[i].votes;
  }
  stats_.candidates = tris.size();
}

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

  // Candidates ranked by score. Input that is already canonical and in candidate order
  // (TriangleVotes::getCandidates()) skips the O(C log C) normalisation and sort, unless
  // the incidence lists reveal a repeated key, in which case the general path runs.
  const bool presorted = score_mode_ == ScoreMode::Frequency && isCandidateOrdered(input);
  std::vector<Triangle> tris;
  std::vector<float> rank_score;
  std::vector<std::uint32_t> rank_votes;
  rankCandidates(input, presorted, tris, rank_score, rank_votes);
  // The filter gets the ranked candidates, so that the ids the run passes it are ranks.
  std::vector<VotedTriangle> voted;
  const auto rankedForFilter = [&](const std::vector<Triangle>& ranked) {
    voted.resize(ranked.size());
    for (std::size_t i = 0; i < ranked.size(); ++i)
      voted[i] = {ranked[i], rank_votes[i]};
  };
  if (filter_)
    rankedForFilter(tris);
  Run run(*this, stats_);
  std::size_t nv = std::max(vertexCount(tris), vertexCount(constraints_));
  bool repeated = false;
  const auto setUp = [&] {
    run.init(std::move(tris), std::move(rank_score), nv);
    repeated = presorted && run.hasRepeatedKeys();
  };
  // The run's set-up (incidence lists, repeated keys: ~40 ms per million candidates) and
  // the filter's reset() (its grid, or the clash table on its own threads) touch
  // disjoint data: with threads, the first runs on a second thread meanwhile. The filter
  // stays on the calling thread (a caller's filter may not expect another one).
  std::thread helper;
  std::exception_ptr error;
  if (filter_ && !omp_in_parallel() && threadCount(threads_, 2) > 1) {
    try {
      helper = std::thread([&] {
        try {
          setUp();
        } catch (...) {
          error = std::current_exception();
        }
      });
    } catch (const std::system_error&) {
      // No thread to be had: the serial path below.
    }
  }
  if (helper.joinable()) {
    try {
      filter_->reset(voted);
    } catch (...) {
      helper.join();
      throw;
    }
    helper.join();
    if (error)
      std::rethrow_exception(error);
  } else {
    setUp();
    if (filter_ && !repeated)
      filter_->reset(voted);
  }
  if (repeated) { // not in candidate order after all: the general path, reset again
    rankCandidates(input, false, tris, rank_score, rank_votes);
    nv = std::max(vertexCount(tris), vertexCount(constraints_));
    run.init(std::move(tris), std::move(rank_score), nv);
    if (filter_) {
      rankedForFilter(run.candidates());
      filter_->reset(voted);
    }
  }
  std::vector<std::size_t> rejected;
  run.addConstraints(constraints_, rejected);
  for (std::size_t i : rejected)
    rejected_constraints_.push_back(constraints_[i]);
  if (!rejected.empty())
    PCL_WARN("[pcl_consensus::ConsensusExtractor::extract] %zu of %zu constraint "
             "triangles were degenerate or incompatible and were skipped.\n",
             rejected.size(), constraints_.size());
  if (control_)
    control_->progress("extraction", 0, run.expectedFaces());
  if (!run.extract()) {
    PCL_ERROR("[pcl_consensus::ConsensusExtractor::extract] cancelled.\n");
    stats_ = ExtractionStats{};
    return false;
  }
  // With constraints the mesh is a part of a bigger one (a tiling band), whose clash
  // filter does not see the triangles beyond the part: no new triangles there.
  if (constraints_.empty())
    run.fillHoles(hole_filling_);
  if (control_)
    control_->progress("extraction", run.expectedFaces(), run.expectedFaces());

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
