/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/progress.h>
#include <pcl_consensus/triangle.h>
#include <pcl_consensus/triangle_votes.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <memory>
#include <string>

namespace pcl_consensus {

/** \brief A source of sample meshes over one fixed point set (docs/design.md §3, §5).
 *
 * A sampler is given the input cloud (and optionally indices, as PCL does); after
 * prepare() succeeds it can produce sample i for every i < getNumberOfSamples().
 * Triangles index the input cloud itself, never a copy, and use only points in the
 * indices. generateSample() must be safe to call concurrently for distinct i after
 * prepare(): vote() runs samples in parallel with thread-local vote tables merged in
 * thread order, which gives the same table for any thread count (TriangleVotes::merge).
 */
template <typename PointT> class MeshSampler
{
public:
  using Ptr = std::shared_ptr<MeshSampler<PointT>>;
  using ConstPtr = std::shared_ptr<const MeshSampler<PointT>>;
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudConstPtr = typename PointCloud::ConstPtr;

  virtual ~MeshSampler() = default;

  /** \brief The point set every sample meshes. */
  virtual void setInputCloud(const PointCloudConstPtr& cloud) { input_ = cloud; }
  PointCloudConstPtr getInputCloud() const { return input_; }

  /** \brief Restrict the samples to these points (default: the whole cloud). */
  virtual void setIndices(const pcl::IndicesConstPtr& indices) { indices_ = indices; }
  pcl::IndicesConstPtr getIndices() const { return indices_; }

  /** \brief Build whatever the samples share (search structures, radii). Returns false,
   * after a PCL_ERROR, on unusable input.
   */
  virtual bool prepare() = 0;

  /** \brief Number of samples available after prepare(). */
  virtual std::size_t getNumberOfSamples() const = 0;

  /** \brief Produce sample \a i into \a out (cleared first). Thread-safe for distinct i.
   */
  virtual void generateSample(std::size_t i, Triangles& out) const = 0;

  /** \brief Same, polling \a control (may be null) inside a long sample; a sample cut
   * short by a stop may be partial (vote() then discards everything). Default: the
   * plain generateSample(), the stop then waits for the sample to end. */
  virtual void generateSample(std::size_t i, Triangles& out,
                              const RunControl* control) const
  {
    (void)control;
    generateSample(i, out);
  }

  /** \brief Class name for messages. */
  virtual std::string getClassName() const = 0;

  /** \brief prepare(), then run every sample on \a threads threads (0 = all) and add them
   * to \a votes. Returns false when prepare() fails, or when \a control (may be null)
   * asks to stop: \a votes are then left as they were. Reports "sampling" progress
   * (samples done of getNumberOfSamples(), detail getClassName()) to \a control after
   * each sample, polls the stop request before each. Rethrows, after the parallel
   * region, the first exception a sample threw (std::bad_alloc).
   */
  bool vote(TriangleVotes& votes, unsigned threads = 0,
            const RunControl* control = nullptr);

protected:
  PointCloudConstPtr input_;
  pcl::IndicesConstPtr indices_;
};

} // namespace pcl_consensus

#include <pcl_consensus/impl/mesh_sampler.hpp>
