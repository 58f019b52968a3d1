/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/progress.h>
#include <pcl_consensus/triangle.h>
#include <pcl_consensus/triangle_filter.h>
#include <pcl_consensus/triangle_votes.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief How components are started (docs/design.md §4.5). */
enum class SeedMode
{
  /** A candidate must share an edge with M; when none can, the best candidate whose three
   * vertices are all unused seeds a new component (default). */
  Grow,
  /** Any addable candidate is taken, connected or not (the paper's first variant). */
  Islands
};

/** \brief What a candidate's score is (docs/design.md §4.8). Candidates are taken in
 * descending score, ties by canonical key ascending.
 */
enum class ScoreMode
{
  Frequency,            ///< f, the vote count (default)
  Quality,              ///< the quality function only (e.g. radius ratio in [0, 1])
  FrequencyTimesQuality ///< f̄ · quality (paper §5.3)
};

/** \brief What one extraction did. */
struct ExtractionStats
{
  std::size_t candidates = 0; ///< candidates considered (after min votes, constraints)
  std::size_t below_min_votes = 0;   ///< candidates dropped by setMinVotes()
  std::size_t added = 0;             ///< candidates added to M (seeds and pairs included)
  std::size_t seeds = 0;             ///< of those, component seeds (grow mode)
  std::size_t pairs = 0;             ///< gap-crossing pairs added (two triangles each)
  std::size_t closing_pairs = 0;     ///< closing pairs added (two triangles each, §4.6)
  std::size_t holes_filled = 0;      ///< boundary loops closed by hole filling (§4.9)
  std::size_t fill_triangles = 0;    ///< triangles hole filling added (score 0)
  std::size_t discarded = 0;         ///< found incompatible with M (topology)
  std::size_t filtered = 0;          ///< vetoed by the TriangleFilter
  std::size_t skipped = 0;           ///< left at the end, never addable
  std::size_t constraints_added = 0; ///< constraints accepted into M (§4.7)
  /// Constraints degenerate or incompatible, skipped
  std::size_t constraints_rejected = 0;
};

/** \brief Greedy consensus extraction (docs/design.md §4.3–§4.8): from voted candidate
 * triangles to a manifold, consistently oriented triangle mesh. Indices only, not
 * templated.
 *
 * Semantics are those of the paper's restart loop: walk the candidates in order, add the
 * first addable one, restart from the top. The implementation is event-driven and gives
 * exactly the same mesh: a candidate's state depends only on the fans of its three
 * vertices, so after each addition only the candidates incident to the changed vertices
 * are re-tested, and the addable ones sit in a bitmap ordered by rank, whose first set
 * bit is the reference's "first addable". Cost O(C log C) to sort plus O(Σ deg) re-tests.
 */
class ConsensusExtractor
{
public:
  using Ptr = std::shared_ptr<ConsensusExtractor>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const ConsensusExtractor>; ///< shared pointer to const
  /** \brief Quality of a triangle in [0, 1] (needs positions, so it is supplied). */
  using QualityFunction = std::function<float(const Triangle&)>;

  /** \brief An extractor with the defaults of each setter. */
  ConsensusExtractor() = default;

  /** \brief Seeding mode; default SeedMode::Grow.
   * \param[in] mode how components are started */
  void setSeedMode(SeedMode mode) { seed_mode_ = mode; }
  /** \brief The seeding mode. \return the mode, SeedMode::Grow by default */
  SeedMode getSeedMode() const { return seed_mode_; }

  /** \brief Gap-crossing pair extraction (§4.6); default true.
   * \param[in] enabled true to add gap-crossing pairs */
  void setPairExtraction(bool enabled) { pairs_ = enabled; }
  /** \brief Whether pairs are extracted. \return the setting, default true */
  bool getPairExtraction() const { return pairs_; }

  /** \brief Closing pairs (docs/design.md §4.6): when nothing is addable, before a new
   * component is seeded, join two sheets at the best-ranked candidate that has any pair
   * partner across its gap (no window). Closes the one-triangle-wide slits left where
   * two growth fronts meet; only with pair extraction on. Default true.
   * \param[in] enabled true to add closing pairs
   */
  void setClosingPairs(bool enabled) { closing_pairs_ = enabled; }
  /** \brief Whether closing pairs are added. \return the setting, default true */
  bool getClosingPairs() const { return closing_pairs_; }

  /** \brief Hole filling (docs/design.md §4.9): after the greedy extraction, every
   * boundary loop of M with at most \a max_edges edges is closed with new triangles over
   * its vertices by ear clipping (each ear addable and accepted by the filter; best
   * fill quality first), score 0. These are not candidates: no sample proposed them.
   * Default 16: such a loop is at most ~16/π ≈ 5 edge lengths across, well inside any
   * sampler's neighbourhood (a tangent-Delaunay map of k = 200 points spans ~8 spacings
   * in radius), so it is a defect of the extraction (the last gap between fronts, where
   * no sample voted a fitting triangle), not a hole in the data; only loops of large
   * components are filled (see §4.9); not with constraints (a part of a bigger mesh).
   * 0, 1 or 2: off.
   * \param[in] max_edges the largest loop closed, in edges; <= 2 turns it off
   */
  void setHoleFilling(std::size_t max_edges) { hole_filling_ = max_edges; }
  /** \brief The hole-filling limit. \return the largest loop closed, in edges (default
   * 16; <= 2: off) */
  std::size_t getHoleFilling() const { return hole_filling_; }

  /** \brief Quality in [0, 1] ranking the ears of hole filling (e.g. the radius ratio;
   * ConsensusReconstruction supplies it over its input, 0 for an ear facing against
   * the vertex normals); an ear of quality ≤ 0 is never added. Default none: every ear
   * may be added, in loop order from the loop's smallest vertex.
   * \param[in] f the ear quality, in [0, 1]; an empty function for none
   */
  void setFillQualityFunction(QualityFunction f) { fill_quality_ = std::move(f); }
  /** \brief The ear quality of hole filling. \return the function, empty by default */
  const QualityFunction& getFillQualityFunction() const { return fill_quality_; }

  /** \brief Pair partner window: a partner t_j needs score(t_j) ≥ window · score(t_k);
   * default 0.9, in (0, 1].
   * \param[in] window the score ratio a partner needs, in (0, 1]
   */
  void setPairWindow(float window) { pair_window_ = window; }
  /** \brief The pair partner window. \return the ratio, default 0.9 */
  float getPairWindow() const { return pair_window_; }

  /** \brief Threads of extract()'s set-up and hole filling; default 1, 0 = all. With
   * more than one (and not inside a parallel region), the incidence lists and the
   * repeated-key check are built on a second thread while the filter's reset() runs on
   * the calling thread, and hole filling finds M's boundary edges on the threads. The
   * greedy loop itself is serial, and the mesh does not depend on this setting.
   * \param[in] threads the thread count, 0 = all hardware threads
   */
  void setNumberOfThreads(unsigned threads) { threads_ = threads; }
  /** \brief Threads of the set-up and hole filling. \return the count, default 1 (0 =
   * all) */
  unsigned getNumberOfThreads() const { return threads_; }

  /** \brief Candidates with fewer votes are ignored; default 1 (keep all).
   * \param[in] votes the least vote count a candidate needs (0 and 1 keep all) */
  void setMinVotes(std::uint32_t votes) { min_votes_ = votes; }
  /** \brief The vote threshold. \return the least vote count kept, default 1 */
  std::uint32_t getMinVotes() const { return min_votes_; }

  /** \brief Score used to order candidates; default ScoreMode::Frequency. The other modes
   * need setQualityFunction().
   * \param[in] mode what a candidate's score is
   */
  void setScoreMode(ScoreMode mode) { score_mode_ = mode; }
  /** \brief The score mode. \return the mode, ScoreMode::Frequency by default */
  ScoreMode getScoreMode() const { return score_mode_; }

  /** \brief Triangle quality in [0, 1] for the Quality score modes; default none.
   * \param[in] f the triangle quality, in [0, 1]; an empty function for none */
  void setQualityFunction(QualityFunction f) { quality_ = std::move(f); }

  /** \brief Triangles added first, in order, exactly as given (§4.7); default none.
   * Degenerate or incompatible ones are reported (PCL_WARN) and skipped.
   * \param[in] constraints the triangles to add first (copied); empty for none
   */
  void setConstraints(const Triangles& constraints) { constraints_ = constraints; }
  /** \brief The constraints. \return the triangles given, empty by default */
  const Triangles& getConstraints() const { return constraints_; }

  /** \brief Geometric (or any) veto on additions, e.g. TriangleClashFilter; default none.
   * \param[in] filter the veto; null for none
   */
  void setFilter(const TriangleFilter::Ptr& filter) { filter_ = filter; }
  /** \brief The veto on additions. \return the filter, null by default */
  TriangleFilter::Ptr getFilter() const { return filter_; }

  /** \brief Polled every 4096 steps of the greedy loop, which also reports
   * "extraction" progress (faces added of 2 × vertices, the faces of a closed mesh; the
   * last event says done); default none. A
   * stop makes extract() return false, with empty outputs, after a PCL_ERROR.
   * \param[in] control the stop request and progress sink; null for none */
  void setRunControl(const RunControl::Ptr& control) { control_ = control; }
  /** \brief The run control. \return the control, null by default */
  const RunControl::Ptr& getRunControl() const { return control_; }

  /** \brief Extract the consensus mesh of \a candidates (any order, any rotation; they
   * are canonicalised, de-duplicated by summing votes, and sorted by score).
   * \param[in] candidates the voted triangles (indices and vote counts)
   * \param[out] triangles the mesh: accepted constraints first, then additions in order,
   * then the hole-filling triangles
   * \param[out] scores one score per output triangle (constraints: their candidate's
   * score, 0 if not a candidate)
   * \return true on success; false, after a PCL_ERROR and with empty outputs, on invalid
   * settings (a pair window outside (0, 1], a score mode without its quality
   * function) or a stop.
   */
  bool extract(const std::vector<VotedTriangle>& candidates, Triangles& triangles,
               std::vector<float>& scores);

  /** \brief Same, with the candidates of a vote table.
   * \param[in] votes the vote table whose triangles are the candidates
   * \param[out] triangles the mesh, as for the candidate form
   * \param[out] scores one score per output triangle
   * \return false, after a PCL_ERROR and with empty outputs, on invalid settings or a
   * stop */
  bool extract(const TriangleVotes& votes, Triangles& triangles,
               std::vector<float>& scores);

  /** \brief Statistics of the last extract().
   * \return the counts, all 0 before the first extract() */
  const ExtractionStats& getStats() const { return stats_; }

  /** \brief Constraints rejected by the last extract(), in the order given.
   * \return the rejected constraints, empty when all were accepted */
  const Triangles& getRejectedConstraints() const { return rejected_constraints_; }

  /** \brief Class name for messages. \return "ConsensusExtractor" */
  std::string getClassName() const { return "ConsensusExtractor"; }

private:
  /** \brief Ranked candidates (score descending, key ascending) of \a input, with their
   * scores and vote counts; with \a presorted the input is trusted to be canonical and
   * in candidate order.
   */
  void rankCandidates(const std::vector<VotedTriangle>& input, bool presorted,
                      std::vector<Triangle>& tris, std::vector<float>& scores,
                      std::vector<std::uint32_t>& votes);

  SeedMode seed_mode_ = SeedMode::Grow;
  bool pairs_ = true;
  bool closing_pairs_ = true;
  std::size_t hole_filling_ = 16;
  QualityFunction fill_quality_;
  float pair_window_ = 0.9f;
  std::uint32_t min_votes_ = 1;
  ScoreMode score_mode_ = ScoreMode::Frequency;
  unsigned threads_ = 1;
  QualityFunction quality_;
  Triangles constraints_;
  TriangleFilter::Ptr filter_;
  RunControl::Ptr control_;
  ExtractionStats stats_;
  Triangles rejected_constraints_;
};

} // namespace pcl_consensus
