/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/mesh_sampler.h>
#include <pcl_consensus/parallel.h>

#include <omp.h>

namespace pcl_consensus {

template <typename PointT>
bool
MeshSampler<PointT>::vote(TriangleVotes& votes, unsigned threads)
{
  if (!prepare())
    return false;
  const std::size_t n = getNumberOfSamples();
  const int nthreads = threadCount(threads, n);
  // One table per thread; merged below in thread order. The candidate order depends only
  // on counts and keys, so the result is the same for any thread count.
  std::vector<TriangleVotes> local(static_cast<std::size_t>(nthreads));
#pragma omp parallel num_threads(nthreads)
  {
    Triangles sample;
    TriangleVotes& mine = local[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t i = 0; i < static_cast<std::ptrdiff_t>(n); ++i) {
      generateSample(static_cast<std::size_t>(i), sample);
      mine.addSample(sample);
    }
  }
  for (const TriangleVotes& t : local)
    votes.merge(t);
  return true;
}

} // namespace pcl_consensus
