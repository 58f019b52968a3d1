/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "core/parallel.h"
#include <pcl_consensus/mesh_sampler.h>

#include <omp.h>

#include <exception>

namespace pcl_consensus {

template <typename PointT>
bool
MeshSampler<PointT>::vote(TriangleVotes& votes, unsigned threads,
                          const RunControl* control)
{
  prepare_threads_ = static_cast<unsigned>(threadCount(threads, std::size_t{1} << 20));
  prepare_control_ = control;
  const bool prepared = !stopRequested(control) && prepare();
  prepare_control_ = nullptr;
  if (!prepared)
    return false;
  const std::size_t n = getNumberOfSamples();
  const int nthreads = threadCount(threads, n);
  const std::string name = control ? getClassName() : std::string();
  if (control)
    control->progress("sampling", 0, n, name);
  // One table per thread; merged below in thread order. The candidate order depends only
  // on counts and keys, so the result is the same for any thread count.
  std::vector<TriangleVotes> local(static_cast<std::size_t>(nthreads));
  std::size_t done = 0;
  std::exception_ptr error;
#pragma omp parallel num_threads(nthreads)
  {
    Triangles sample;
    TriangleVotes& mine = local[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
      // An exception must not leave an OpenMP region (std::terminate): keep the first,
      // skip the rest, rethrow below.
      bool skip = stopRequested(control);
#pragma omp critical(pcl_consensus_vote_error)
      skip = skip || error;
      if (skip)
        continue;
      try {
        generateSample(static_cast<std::size_t>(i), sample, control);
        mine.addSample(sample);
      } catch (...) {
#pragma omp critical(pcl_consensus_vote_error)
        if (!error)
          error = std::current_exception();
      }
      if (control) {
        // Serialised so that the reported counts rise monotonically.
#pragma omp critical(pcl_consensus_vote_progress)
        control->progress("sampling", ++done, n, name);
      }
    }
  }
  if (error)
    std::rethrow_exception(error);
  if (stopRequested(control))
    return false;
  // The first table is taken over when votes is empty (no rehash of its keys: ~600k
  // for a thread's half of a depth frame's BPA sweep), the rest merged into it.
  for (TriangleVotes& t : local)
    votes.merge(std::move(t));
  return true;
}

template <typename PointT>
bool
MeshSampler<PointT>::voteOn(const PointCloudConstPtr& cloud,
                            const pcl::IndicesConstPtr& indices, TriangleVotes& votes,
                            unsigned threads, const RunControl* control)
{
  std::unique_lock<std::mutex> lock(in_place_, std::try_to_lock);
  if (!lock.owns_lock()) {
    // In use by another run: a copy of the settings (which in-place runs never write),
    // or wait when the class has none.
    if (const Ptr copy = cloneSettings()) {
      copy->setInputCloud(cloud);
      copy->setIndices(indices);
      return copy->vote(votes, threads, control);
    }
    lock.lock();
  }
  setInputCloud(cloud);
  setIndices(indices);
  return vote(votes, threads, control);
}

} // namespace pcl_consensus
