/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief Where the independent jobs of a tiled run execute (docs/design.md §7): the
 * cells, and the stitches of one colour class. TiledConsensusReconstruction asks
 * assign() which jobs to run here, runs them (OpenMP inside the process), then calls
 * share() so that every job's triangles are present before the next stage.
 *
 * LocalTileExecutor (the default) runs every job in this process. MpiTileExecutor
 * (mpi_tile_executor.h, library pcl_consensus_mpi, built when MPI is found) spreads them
 * over the ranks of a communicator. Every process of a run makes the same calls in the
 * same order with the same arguments (assign() and share() are collective), so a job's
 * result does not depend on where it ran: the mesh is the same for any executor.
 */
class TileExecutor
{
public:
  using Ptr = std::shared_ptr<TileExecutor>;
  using ConstPtr = std::shared_ptr<const TileExecutor>;

  virtual ~TileExecutor() = default;

  /** \brief The jobs this process runs, in the order to run them, among
   * weights.size() jobs of the given costs (points). Collective. */
  virtual std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) = 0;

  /** \brief After this process ran \a mine (what assign() gave, as indices into \a tris),
   * fills every other job's \a tris and \a scores slot with what its process made.
   * Collective. */
  virtual void share(const std::vector<std::uint32_t>& mine, std::vector<Triangles>& tris,
                     std::vector<std::vector<float>>& scores)
    = 0;

  /** \brief Whether this process finishes the run (repair passes, assembly, seam
   * zipping: sequential, over the whole mesh) and gets the triangles; the others end
   * after the last stitch class with none. */
  virtual bool finishesRun() const = 0;

  /** \brief This process's job failed (\a reason: the exception's message) while the
   * other processes may be waiting in share(). The caller rethrows after it; default:
   * nothing. */
  virtual void fail(const std::string& reason) { (void)reason; }

  virtual std::string getClassName() const = 0;
};

/** \brief Every job in this process, largest first (the OpenMP dynamic schedule then
 * balances the tail); nothing to share. */
class LocalTileExecutor : public TileExecutor
{
public:
  using Ptr = std::shared_ptr<LocalTileExecutor>;
  using ConstPtr = std::shared_ptr<const LocalTileExecutor>;

  std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) override;
  void share(const std::vector<std::uint32_t>&, std::vector<Triangles>&,
             std::vector<std::vector<float>>&) override
  {}
  bool finishesRun() const override { return true; }
  std::string getClassName() const override { return "LocalTileExecutor"; }
};

/** \brief Deterministic balance of jobs over \a parts processes: jobs by decreasing
 * weight (ties: lower index first), each to the part with the least weight so far
 * (ties: lower part) — the LPT rule, within 4/3 of the best makespan. \a loads, when
 * given, holds every part's weight from earlier calls and is updated (so that classes of
 * one stitch each do not all land on part 0). Returns the part of every job.
 * O(J log J + J · parts). */
std::vector<int> balanceLargestFirst(const std::vector<std::size_t>& weights, int parts,
                                     std::vector<std::size_t>* loads = nullptr);

/** \brief The jobs by decreasing weight, ties by index (the order jobs run in). */
std::vector<std::uint32_t> largestFirst(const std::vector<std::size_t>& weights);

} // namespace pcl_consensus
