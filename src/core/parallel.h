/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstddef>

namespace pcl_consensus {

/** \brief The OpenMP team size for \a requested threads (0 = all cores) over \a tasks
 * independent tasks: at least 1, at most one per task and at most 4 per core.
 *
 * Requests beyond that buy nothing and an absurd one (a million, UINT_MAX) would make
 * the runtime try to start that many threads or, cast to int, ask for a negative team;
 * the results of every parallel loop here do not depend on the team size, so clamping
 * changes nothing but the time. O(1).
 */
inline int
threadCount(unsigned requested, std::size_t tasks)
{
  const std::size_t cores = static_cast<std::size_t>(std::max(1, omp_get_num_procs()));
  std::size_t n = requested == 0
                    ? static_cast<std::size_t>(std::max(1, omp_get_max_threads()))
                    : requested;
  n = std::min({n, 4 * cores, std::max<std::size_t>(1, tasks)});
  return static_cast<int>(n);
}

} // namespace pcl_consensus
