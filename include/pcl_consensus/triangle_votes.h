/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace pcl_consensus {

/** \brief One distinct oriented triangle and its vote count f (docs/design.md §4.2). */
struct VotedTriangle
{
  Triangle triangle;       ///< canonical form
  std::uint32_t votes = 0; ///< f, the number of samples that contain it
};

/** \brief The vote table of consensus meshing (docs/design.md §4.2).
 *
 * f(t) is the number of samples that contain the oriented triangle t; a sample counts a
 * triangle once however often it lists it, and degenerate triples are never counted.
 * Storage is a flat open-addressing hash table (linear probing, load ≤ 0.5) of canonical
 * keys: 20 bytes per slot (key, count, and the last sample that voted, which makes a
 * sample's repeats free to skip), 2–4 slots per distinct triangle, no node allocation.
 *
 * Thread use: the table is not internally synchronised. Build one table per thread and
 * merge() them; because the candidate order depends only on the counts and the keys,
 * merging in any order gives exactly the table one thread would have built.
 */
class TriangleVotes
{
public:
  using Ptr = std::shared_ptr<TriangleVotes>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const TriangleVotes>; ///< shared pointer to const

  /** \brief An empty table, no samples. */
  TriangleVotes() = default;

  /** \brief Count one sample mesh: O(m) expected hash work for m triangles (repeats
   * within the sample are skipped through the slot's sample stamp, no sort).
   * \param[in] sample the sample's triangles, any rotation; degenerate ones are skipped
   */
  void addSample(const Triangles& sample);

  /** \brief Add every count of \a other to this table (and its sample count). O(|other|).
   * \param[in] other the table to add
   */
  void merge(const TriangleVotes& other);

  /** \brief merge() that takes \a other over, without rehashing its keys, when this
   * table is empty and has no samples (the first of the per-thread tables of a vote);
   * otherwise merge(other). \a other is left valid and unspecified.
   * \param[in,out] other the table to add (taken over when possible) */
  void merge(TriangleVotes&& other);

  /** \brief f(t) for t in any rotation; 0 when unseen or degenerate.
   * \param[in] t the triangle, any rotation
   * \return f(t) */
  std::uint32_t getVotes(const Triangle& t) const;

  /** \brief f̄(t) = f(t) / max f, in [0, 1]; 0 for an empty table.
   * \param[in] t the triangle, any rotation
   * \return f̄(t) */
  float getFrequency(const Triangle& t) const;

  /** \brief Number of distinct oriented triangles seen.
   * \return the count of distinct triangles */
  std::size_t size() const { return size_; }

  /** \brief Whether no triangle was seen. \return true for an empty table */
  bool empty() const { return size_ == 0; }

  /** \brief Number of samples added (directly or through merge).
   * \return the sample count */
  std::uint32_t getNumberOfSamples() const { return samples_; }

  /** \brief max f over the table; 0 when empty.
   * \return the largest vote count */
  std::uint32_t getMaxVotes() const { return max_votes_; }

  /** \brief All distinct triangles in the deterministic candidate order of §4.2:
   * descending f, ties by canonical key ascending. O(n log n), sorted on up to
   * \a threads threads (default 1, 0 = all; one inside a parallel region): chunks of at
   * least 64 Ki candidates each, then merged. The order is strict (keys are unique), so
   * the result does not depend on the thread count.
   * \param[in] threads sort threads (default 1, 0 = all)
   * \return the candidates, canonical, in candidate order
   */
  std::vector<VotedTriangle> getCandidates(unsigned threads = 1) const;

  /** \brief Threshold mesh M_r = {t : f(t) > r} (r in votes), in candidate order.
   * \param[in] r the vote threshold
   * \return the triangles with more than \a r votes */
  Triangles getThresholdMesh(double r) const;

  /** \brief Threshold mesh on the normalised frequency: {t : f̄(t) > r}, r in [0, 1].
   * \param[in] r the frequency threshold, in [0, 1]
   * \return the triangles whose f̄ exceeds \a r */
  Triangles getThresholdMeshNormalized(double r) const;

  /** \brief Remove every vote and sample. */
  void clear();

private:
  /** \brief Add \a count votes to canonical, non-degenerate key \a key. */
  void addVotes(const Triangle& key, std::uint32_t count);

  std::size_t findSlot(const Triangle& key) const;

  void grow();

  std::vector<Triangle> keys_;        ///< open-addressing slots; empty slots hold kEmpty
  std::vector<std::uint32_t> counts_; ///< parallel to keys_
  /// parallel to keys_: the addSample() call (stamp_) that last voted for the slot; 0
  /// for votes that came through merge(), which no later addSample() call matches
  std::vector<std::uint32_t> stamps_;
  std::uint32_t stamp_ = 0; ///< addSample() calls so far (the next one's stamp is +1)
  std::size_t size_ = 0;
  std::uint32_t samples_ = 0;
  std::uint32_t max_votes_ = 0;
};

} // namespace pcl_consensus
