/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>
#include <pcl_consensus/triangle_votes.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief A pluggable veto on triangles about to be added to the consensus mesh M.
 *
 * The consensus core is topological (indices only, docs/design.md §4.3); anything that
 * needs positions — the geometric clash test first of all — is a filter. The extractor
 * asks only about triangles it is about to add (the popped best candidate, a seed, or a
 * gap-crossing pair: acceptCandidates(); a hole-filling ear: accept()), and tells of
 * every triangle that enters M (insertCandidate(), or insert() for constraints and
 * ears). A rejection must be permanent (M only grows): a rejected candidate is
 * discarded.
 */
class TriangleFilter
{
public:
  using Ptr = std::shared_ptr<TriangleFilter>; ///< shared pointer

  /** \brief Virtual: filters are held through TriangleFilter::Ptr. */
  virtual ~TriangleFilter() = default;

  /** \brief Called once before an extraction, with M empty and the candidates to come
   * (ConsensusExtractor passes its ranked candidates: the ids of acceptCandidates() and
   * insertCandidate() index this list).
   * \param[in] candidates the ranked candidates of the extraction
   */
  virtual void reset(const std::vector<VotedTriangle>& candidates) = 0;

  /** \brief May triangles \a tris[0..n) (n is 1 or 2) be added to M together? Tests them
   * against M and, when n = 2, against each other.
   * \param[in] tris the triangles about to be added (input indices)
   * \param[in] n their count, 1 or 2
   * \return true to allow the addition; false vetoes it for good
   */
  virtual bool accept(const Triangle* tris, std::size_t n) = 0;

  /** \brief Triangle \a t has entered M.
   * \param[in] t the triangle now in M */
  virtual void insert(const Triangle& t) = 0;

  /** \brief accept() for triangles that are candidates of the last reset():
   * \a tris[i] is candidates[ids[i]] of that list. A filter may use the ids to answer
   * from work done in reset(); the answer must be that of accept(). Default: accept().
   * \param[in] tris the candidates about to be added (input indices)
   * \param[in] ids their candidate ids, one per triangle
   * \param[in] n their count, 1 or 2
   * \return what accept(tris, n) returns
   */
  virtual bool acceptCandidates(const Triangle* tris, const std::uint32_t* ids,
                                std::size_t n)
  {
    (void)ids;
    return accept(tris, n);
  }

  /** \brief insert() of candidates[id] of the last reset(). Default: insert().
   * \param[in] t the candidate now in M
   * \param[in] id its candidate id */
  virtual void insertCandidate(const Triangle& t, std::uint32_t id)
  {
    (void)id;
    insert(t);
  }

  /** \brief Class name for messages. \return e.g. "TriangleClashFilter" */
  virtual std::string getClassName() const = 0;
};

} // namespace pcl_consensus
