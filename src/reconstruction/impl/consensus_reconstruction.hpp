/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "core/geometry.h"
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/export.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <exception>

namespace pcl_consensus {

template <typename PointNT> ConsensusReconstruction<PointNT>::ConsensusReconstruction()
{
  // The samplers build their own search structures; the base class's k-d tree would be
  // built and never used.
  check_tree_ = false;
}

template <typename PointNT>
void
ConsensusReconstruction<PointNT>::setRadiusRatioQuality()
{
  // The cloud is read at extraction time: a tiled cell's reconstruction meshes its own
  // local cloud, set after this call.
  extractor_.setQualityFunction([this](const Triangle& t) {
    const pcl::PointCloud<PointNT>& c = *input_;
    const Eigen::Vector3f a = c[t.v[0]].getVector3fMap();
    const Eigen::Vector3f b = c[t.v[1]].getVector3fMap();
    const Eigen::Vector3f d = c[t.v[2]].getVector3fMap();
    return static_cast<float>(geometry::radiusRatio(a, b, d));
  });
}

template <typename PointNT>
typename ConsensusReconstruction<PointNT>::SamplerPtr
ConsensusReconstruction<PointNT>::makeDefaultSampler()
{
  return std::make_shared<TangentDelaunaySampler<PointNT>>();
}

template <typename PointNT>
bool
ConsensusReconstruction<PointNT>::run()
{
  try {
    return runStages();
  } catch (const std::exception& e) {
    // Out of memory on a huge cloud, or a sampler's own failure: report, leave no
    // half-made result behind.
    PCL_ERROR("[pcl_consensus::%s::reconstruct] %s; no mesh.\n", getClassName().c_str(),
              e.what());
  }
  extractor_.setFilter(TriangleFilter::Ptr());
  clearResults();
  return false;
}

template <typename PointNT>
void
ConsensusReconstruction<PointNT>::clearResults()
{
  votes_.clear();
  triangles_.clear();
  scores_.clear();
  stage_seconds_.clear();
}

template <typename PointNT>
bool
ConsensusReconstruction<PointNT>::runStages()
{
  clearResults();
  if (!input_ || input_->empty()) {
    PCL_ERROR("[pcl_consensus::%s::reconstruct] the input cloud is empty.\n",
              getClassName().c_str());
    return false;
  }
  std::vector<SamplerPtr> samplers = samplers_;
  if (samplers.empty())
    samplers.push_back(makeDefaultSampler());

  pcl::StopWatch watch;
  for (const SamplerPtr& sampler : samplers) {
    if (!sampler) {
      PCL_ERROR("[pcl_consensus::%s::reconstruct] a sampler is null.\n",
                getClassName().c_str());
      return false;
    }
    // The object may be shared by reconstructions running at once (MeshSampler).
    if (!sampler->voteOn(input_, indices_, votes_, threads_, control_.get())) {
      votes_.clear();
      if (stopRequested(control_.get())) {
        PCL_ERROR("[pcl_consensus::%s::reconstruct] cancelled.\n",
                  getClassName().c_str());
        return false;
      }
      PCL_ERROR("[pcl_consensus::%s::reconstruct] sampler %s failed; no mesh.\n",
                getClassName().c_str(), sampler->getClassName().c_str());
      votes_.clear();
      return false;
    }
  }
  stage_seconds_.emplace_back("sampling", watch.getTimeSeconds());

  watch.reset();
  std::vector<VotedTriangle> candidates = votes_.getCandidates(threads_);
  // A sampler must only index the input cloud; anything else is dropped, not trusted.
  const std::size_t n = input_->size();
  const auto out_of_range = [n](const VotedTriangle& c) {
    return c.triangle.v[0] >= n || c.triangle.v[1] >= n || c.triangle.v[2] >= n;
  };
  const auto bad = std::remove_if(candidates.begin(), candidates.end(), out_of_range);
  if (bad != candidates.end()) {
    PCL_WARN("[pcl_consensus::%s::reconstruct] dropped %zu candidates indexing points "
             "outside the input cloud.\n",
             getClassName().c_str(), static_cast<std::size_t>(candidates.end() - bad));
    candidates.erase(bad, candidates.end());
  }
  // The clash filter tests the candidates on the reconstruction's threads (its clash
  // table, built before the serial greedy loop); the mesh does not depend on it.
  TriangleClashFilter::Ptr clash;
  if (clash_rejection_) {
    clash = std::make_shared<TriangleClashFilter>(*input_);
    clash->setThreads(threads_);
  }
  extractor_.setFilter(clash);
  extractor_.setRunControl(control_);
  const unsigned extractor_threads = extractor_.getNumberOfThreads();
  extractor_.setNumberOfThreads(threads_);
  // Hole filling (§4.9) takes the best-shaped ear first and none that faces against the
  // vertex normals or has an edge longer than kFillEdges × the candidates' mean edge (a
  // hole bounded by long edges is one of the data, however few its edges); unless the
  // caller set a rule. O(C) for the mean.
  const PointCloud& cloud = *input_;
  double edge_sum = 0.0;
  for (const VotedTriangle& c : candidates)
    for (int k = 0; k < 3; ++k)
      edge_sum += (cloud[c.triangle.v[k]].getVector3fMap()
                   - cloud[c.triangle.v[(k + 1) % 3]].getVector3fMap())
                    .norm();
  constexpr double kFillEdges = 3.0;
  const double mean_edge
    = candidates.empty() ? 0.0 : edge_sum / (3.0 * candidates.size());
  const float max_edge2
    = static_cast<float>(kFillEdges * kFillEdges * mean_edge * mean_edge);
  const bool own_fill_quality = !extractor_.getFillQualityFunction();
  if (own_fill_quality)
    extractor_.setFillQualityFunction([&cloud, max_edge2](const Triangle& t) {
      const Eigen::Vector3f a = cloud[t.v[0]].getVector3fMap();
      const Eigen::Vector3f b = cloud[t.v[1]].getVector3fMap();
      const Eigen::Vector3f c = cloud[t.v[2]].getVector3fMap();
      const Eigen::Vector3f n = cloud[t.v[0]].getNormalVector3fMap()
                                + cloud[t.v[1]].getNormalVector3fMap()
                                + cloud[t.v[2]].getNormalVector3fMap();
      if (!((b - a).cross(c - a).dot(n) > 0.f) || (b - a).squaredNorm() > max_edge2
          || (c - b).squaredNorm() > max_edge2 || (a - c).squaredNorm() > max_edge2)
        return 0.0f;
      return static_cast<float>(geometry::radiusRatio(a, b, c));
    });
  // Filled ears are triangles no sampler proposed: only the clash filter can tell that
  // one crosses the mesh, so without it (clash rejection off, as for the grid sampler,
  // whose own triangles cannot cross) holes stay open.
  const std::size_t hole_filling = extractor_.getHoleFilling();
  if (!clash_rejection_)
    extractor_.setHoleFilling(0);
  const bool ok = extractor_.extract(candidates, triangles_, scores_);
  extractor_.setHoleFilling(hole_filling);
  extractor_.setNumberOfThreads(extractor_threads);
  if (own_fill_quality)
    extractor_.setFillQualityFunction(ConsensusExtractor::QualityFunction());
  extractor_.setRunControl(RunControl::Ptr());
  extractor_.setFilter(TriangleFilter::Ptr());
  stage_seconds_.emplace_back("extraction", watch.getTimeSeconds());
  return ok;
}

template <typename PointNT>
void
ConsensusReconstruction<PointNT>::performReconstruction(pcl::PolygonMesh& output)
{
  // The base class has already copied the input cloud into output.cloud.
  output.polygons.clear();
  if (run())
    trianglesToPolygons(triangles_, output.polygons);
}

template <typename PointNT>
void
ConsensusReconstruction<PointNT>::performReconstruction(
  PointCloud& points, std::vector<pcl::Vertices>& polygons)
{
  points = *input_;
  polygons.clear();
  if (run())
    trianglesToPolygons(triangles_, polygons);
}

} // namespace pcl_consensus

#define PCL_INSTANTIATE_ConsensusReconstruction(T)                                       \
  template class PCL_CONSENSUS_EXPORTS pcl_consensus::ConsensusReconstruction<T>;
