/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief The two kinds of jobs of a tiled run: a cell, or the stitch of one face. */
enum class TileJobKind : std::uint32_t
{
  Cell = 0,  ///< mesh one cell of the tiling
  Stitch = 1 ///< re-mesh the band around one face between two cells
};

/** \brief One region to mesh, self-contained, so that it can run in another process:
 * a local cloud (its points' bytes: PCL point types are trivially copyable), of which the
 * first \a region points are meshed and the rest only carry constraints, the
 * constraints and the meshes that vote beside the samplers, in local indices. \a global
 * maps local to input indices; it stays with the process that built the job. */
struct TileJob
{
  std::uint32_t slot = 0;           ///< the cell or face index
  std::uint32_t region = 0;         ///< points [0, region) are meshed
  std::uint32_t count = 0;          ///< points in the local cloud
  std::vector<std::uint8_t> points; ///< count points' bytes
  Triangles constraints;        ///< triangles the job's mesh must keep (local indices)
  std::vector<Triangles> given; ///< meshes that vote beside the samplers (local indices)
  std::vector<std::uint32_t> global; ///< local -> input index (not sent)
};

/** \brief What a job made, in the job's local indices. */
struct TileJobResult
{
  Triangles tris;            ///< the job's mesh, local indices
  std::vector<float> scores; ///< the consensus score of each of \a tris, same order
};

/** \brief Builds the job of one slot (a cell or face index) into \a job. */
using TileJobMaker = std::function<void(std::uint32_t slot, TileJob& job)>;
/** \brief Meshes a batch of jobs of one kind (OpenMP inside); results[k] for jobs[k]. */
using TileJobSolver
  = std::function<void(TileJobKind kind, const std::vector<TileJob>& jobs,
                       std::vector<TileJobResult>& results)>;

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
 *
 * Two ways to spread the jobs. Replicated: every process holds the whole input, runs
 * reconstruct() and its own jobs, and share() brings the others' results (dispatch() does
 * nothing). Shipped (MpiTileExecutor): only the finishing process holds the input; after
 * assign() it calls dispatch(), which builds every other process's jobs (TileJob: the
 * job's points and constraints only) and sends them; those processes servesJobs(): their
 * reconstruct() calls serve(), which meshes what arrives until endJobs(); share() then
 * brings their results back, mapped to input indices.
 */
class TileExecutor
{
public:
  using Ptr = std::shared_ptr<TileExecutor>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const TileExecutor>; ///< shared pointer to const

  /** \brief Virtual: executors are held through TileExecutor::Ptr. */
  virtual ~TileExecutor() = default;

  /** \brief The jobs this process runs, in the order to run them, among
   * weights.size() jobs of the given costs (points). Collective.
   * \param[in] weights the cost of every job of the stage (its point count)
   * \return the indices of this process's jobs, in running order */
  virtual std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) = 0;

  /** \brief After this process ran \a mine (what assign() gave, as indices into \a tris),
   * fills every other job's \a tris and \a scores slot with what its process made.
   * Collective.
   * \param[in] mine the jobs this process ran
   * \param[in,out] tris one mesh per job, input indices; the others' slots are filled
   * \param[in,out] scores one score list per job, parallel to \a tris */
  virtual void share(const std::vector<std::uint32_t>& mine, std::vector<Triangles>& tris,
                     std::vector<std::vector<float>>& scores)
    = 0;

  /** \brief Whether this process finishes the run (repair passes, assembly, seam
   * zipping: sequential, over the whole mesh) and gets the triangles; the others end
   * after the last stitch class with none.
   * \return true on the process that gets the mesh */
  virtual bool finishesRun() const = 0;

  /** \brief After assign(): builds (\a make, sequentially, on this thread) and sends the
   * jobs assign() gave other processes; job k of the assign() call is slot \a slots[k]
   * (the identity when \a slots is empty); default: nothing (replicated executors).
   * \param[in] kind whether the jobs are cells or stitches
   * \param[in] slots the slot of each job of the assign() call; empty for the identity
   * \param[in] make builds the job of one slot */
  virtual void dispatch(TileJobKind kind, const std::vector<std::uint32_t>& slots,
                        const TileJobMaker& make)
  {
    (void)kind;
    (void)slots;
    (void)make;
  }

  /** \brief Whether this process only meshes jobs shipped to it (serve()) instead of
   * running the tiled stages over an input; default false.
   * \return true on a serving process */
  virtual bool servesJobs() const { return false; }

  /** \brief On a process that servesJobs(): meshes every batch that arrives with
   * \a solve and sends the results back, until endJobs() on the finishing process;
   * returns the code given there (0: the jobs are done), 130 when \a stop says so.
   * Default: 0 at once.
   * \param[in] solve meshes one batch of jobs
   * \param[in] stop polled while waiting for a batch; true ends serving with 130
   * \return the finishing process's endJobs() code, or 130 on a stop */
  virtual int serve(const TileJobSolver& solve, const std::function<bool()>& stop)
  {
    (void)solve;
    (void)stop;
    return 0;
  }

  /** \brief On the finishing process: no more jobs, the serving processes' serve()
   * returns \a code. Once per run (later calls do nothing); default: nothing.
   * \param[in] code what serve() returns on the serving processes; 0 (default) = done */
  virtual void endJobs(int code = 0) { (void)code; }

  /** \brief This process's job failed (\a reason: the exception's message) while the
   * other processes may be waiting in share(). The caller rethrows after it; default:
   * nothing.
   * \param[in] reason the failure, for the other processes' messages */
  virtual void fail(const std::string& reason) { (void)reason; }

  /** \brief Class name for messages. \return e.g. "LocalTileExecutor" */
  virtual std::string getClassName() const = 0;
};

/** \brief Every job in this process, largest first (the OpenMP dynamic schedule then
 * balances the tail); nothing to share. */
class LocalTileExecutor : public TileExecutor
{
public:
  using Ptr = std::shared_ptr<LocalTileExecutor>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const LocalTileExecutor>; ///< shared pointer to const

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
 * O(J log J + J · parts).
 * \param[in] weights the cost of every job
 * \param[in] parts the number of processes, >= 1
 * \param[in,out] loads every part's weight so far (parts entries); may be null (default)
 * \return the part (0 to parts - 1) of every job */
std::vector<int> balanceLargestFirst(const std::vector<std::size_t>& weights, int parts,
                                     std::vector<std::size_t>* loads = nullptr);

/** \brief The jobs by decreasing weight, ties by index (the order jobs run in).
 * \param[in] weights the cost of every job
 * \return the job indices in that order */
std::vector<std::uint32_t> largestFirst(const std::vector<std::size_t>& weights);

} // namespace pcl_consensus
