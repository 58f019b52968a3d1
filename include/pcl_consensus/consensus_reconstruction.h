/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/consensus_extractor.h>
#include <pcl_consensus/guarded_reconstruction.h>
#include <pcl_consensus/mesh_sampler.h>
#include <pcl_consensus/triangle_votes.h>

#include <pcl/PolygonMesh.h>
#include <pcl/Vertices.h>
#include <pcl/surface/reconstruction.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Consensus meshing as a PCL reconstruction class (docs/design.md §3, §6).
 *
 * Runs every sampler over the input cloud (each sample mesh votes for its triangles),
 * then extracts the manifold, consistently oriented mesh the samples agree on most
 * (ConsensusExtractor). The output mesh's cloud is the input cloud; polygons index it.
 * Used like any PCL mesher:
 * \code
 * pcl_consensus::ConsensusReconstruction<pcl::PointNormal> cr;
 * cr.setInputCloud(cloud_with_normals);
 * pcl::PolygonMesh mesh;
 * cr.reconstruct(mesh);
 * \endcode
 * Normals must be oriented consistently (the samplers use them to orient triangles).
 * With no sampler set, a TangentDelaunaySampler with its defaults is used. Re-running the
 * same object is supported; results are identical for any thread count.
 */
template <typename PointNT>
class ConsensusReconstruction : public GuardedReconstruction<PointNT>
{
public:
  using Ptr = std::shared_ptr<ConsensusReconstruction<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const ConsensusReconstruction<PointNT>>;
  using Sampler = MeshSampler<PointNT>;        ///< the sampler interface
  using SamplerPtr = typename Sampler::Ptr;    ///< shared pointer to a sampler
  using PointCloud = pcl::PointCloud<PointNT>; ///< the input cloud type

  using GuardedReconstruction<PointNT>::reconstruct;

  /** \brief No sampler set (the default sampler is used), clash rejection on, all
   * threads. */
  ConsensusReconstruction();

  /** \brief Add a source of sample meshes; all samplers vote into one table. Default:
   * none set, meaning one TangentDelaunaySampler with its defaults (docs/design.md §12:
   * it covers, joins and smooths best of the samplers on real scans). The samplers run
   * through MeshSampler::voteOn(): one object may serve several reconstructions
   * running at once (a run finding it in use meshes with a copy of its settings).
   * \param[in] sampler the sampler, shared (not copied); null is rejected by
   * reconstruct()
   */
  void addSampler(const SamplerPtr& sampler) { samplers_.push_back(sampler); }
  /** \brief Replace the samplers (see addSampler()).
   * \param[in] samplers the samplers; empty for the default one */
  void setSamplers(const std::vector<SamplerPtr>& samplers) { samplers_ = samplers; }

  /** \brief A new sampler of the default kind (TangentDelaunaySampler, its defaults):
   * what a run with no sampler set uses.
   * \return the new sampler, without input */
  static SamplerPtr makeDefaultSampler();
  /** \brief The samplers added. \return them, empty by default (the default sampler is
   * not listed) */
  const std::vector<SamplerPtr>& getSamplers() const { return samplers_; }

  /** \brief The extraction settings (seed mode, pairs, min votes, score, constraints).
   * \return the extractor, to read or change its settings */
  ConsensusExtractor& getExtractor() { return extractor_; }
  /** \brief The extraction settings, read-only. \return the extractor */
  const ConsensusExtractor& getExtractor() const { return extractor_; }

  /** \brief Makes the extractor's quality (ScoreMode::Quality and VotesQuality) the
   * radius ratio 2·r_in / r_circ of each candidate over this reconstruction's input
   * cloud, as read when the extraction runs — what the app's `--score quality` uses.
   * Replaces any quality function set before. */
  void setRadiusRatioQuality();

  /** \brief Constraint triangles (input-cloud indices), added first and kept exactly
   * (docs/design.md §4.7). Default none.
   * \param[in] constraints the triangles, copied; empty for none
   */
  void setConstraints(const Triangles& constraints)
  {
    extractor_.setConstraints(constraints);
  }

  /** \brief Reject candidates that intersect the mesh built so far (docs/design.md §4.3,
   * last point). Default true: real multi-scan data otherwise stacks intersecting sheets.
   * \param[in] enabled true to reject intersecting candidates
   */
  void setClashRejection(bool enabled) { clash_rejection_ = enabled; }
  /** \brief Whether clashing candidates are rejected. \return the setting, default true
   */
  bool getClashRejection() const { return clash_rejection_; }

  /** \brief Threads for the samplers (0 = all, the default).
   * \param[in] threads the thread count, 0 = all hardware threads */
  void setNumberOfThreads(unsigned threads) { threads_ = threads; }
  /** \brief Threads for the samplers. \return the count, default 0 (all) */
  unsigned getNumberOfThreads() const { return threads_; }

  /** \brief Progress ("sampling": samples per sampler, "extraction": candidates) and
   * the stop request, polled before every sample, inside BPA samples and every 4096
   * extraction steps; default none. A stopped run gives no polygon after a PCL_ERROR
   * "... cancelled". The samplers get it per vote() call.
   * \param[in] control the progress sink and stop request; null for none */
  void setRunControl(const RunControl::Ptr& control) { control_ = control; }
  /** \brief The run control. \return it, null by default */
  const RunControl::Ptr& getRunControl() const { return control_; }

  /** \brief The vote table of the last run.
   * \return the votes of every sampler; empty before the first run */
  const TriangleVotes& getVotes() const { return votes_; }

  /** \brief One consensus score per output polygon of the last run (votes by default).
   * \return the scores, parallel to the polygons; empty before the first run */
  const std::vector<float>& getFaceScores() const { return scores_; }

  /** \brief The triangles of the last run (same order as the polygons).
   * \return the triangles, indices into the input cloud */
  const Triangles& getTriangles() const { return triangles_; }

  /** \brief Statistics of the last extraction.
   * \return the extractor's counts, all 0 before the first run */
  const ExtractionStats& getExtractionStats() const { return extractor_.getStats(); }

  /** \brief Wall-clock seconds of each stage of the last run ("sampling", "extraction").
   * \return (stage name, seconds) pairs in stage order
   */
  const std::vector<std::pair<std::string, double>>& getStageSeconds() const
  {
    return stage_seconds_;
  }

protected:
  /** \brief Class name for PCL's messages. \return "ConsensusReconstruction" */
  std::string getClassName() const override { return "ConsensusReconstruction"; }

  /** \brief The mesh form of reconstruct() (PCL's hook; input checked by the guard).
   * \param[out] output the mesh, the input cloud as its vertices; empty on failure */
  void performReconstruction(pcl::PolygonMesh& output) override;

  /** \brief The (points, polygons) form of reconstruct() (PCL's hook).
   * \param[out] points the input points, unchanged
   * \param[out] polygons the triangles, indices into \a points; empty on failure */
  void performReconstruction(PointCloud& points,
                             std::vector<pcl::Vertices>& polygons) override;

  using pcl::SurfaceReconstruction<PointNT>::input_;
  using pcl::SurfaceReconstruction<PointNT>::indices_;
  using pcl::SurfaceReconstruction<PointNT>::check_tree_;

private:
  /** \brief Sample, vote, extract; fills triangles_ and scores_. False after a PCL_ERROR,
   * with empty results; no exception escapes (the PCL API reports errors, it does not
   * throw).
   */
  bool run();

  /** \brief The stages of run(); may throw (std::bad_alloc from a sampler). */
  bool runStages();

  /** \brief Empty votes, triangles, scores and stage times (no stale last run). */
  void clearResults() override;

  std::vector<SamplerPtr> samplers_;
  ConsensusExtractor extractor_;
  bool clash_rejection_ = true;
  unsigned threads_ = 0;
  RunControl::Ptr control_;
  TriangleVotes votes_;
  Triangles triangles_;
  std::vector<float> scores_;
  std::vector<std::pair<std::string, double>> stage_seconds_;
};

} // namespace pcl_consensus
