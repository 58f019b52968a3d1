/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The tiled reconstruction over MPI (library pcl_consensus_mpi, built when CMake finds
 * MPI; the core library never links MPI). Plain MPI C API, Open MPI 4.1 / MPICH.
 */
#pragma once

#include <pcl_consensus/tile_executor.h>

#include <pcl/point_cloud.h>

#include <mpi.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Bytes this rank moved, counted by the algorithm's volume: a point-to-point
 * message its size at both ends, a broadcast size × (ranks − 1) sent at the root and
 * size received elsewhere (the MPI library's tree may route it differently, the totals
 * are what crosses the network). */
struct MpiTraffic
{
  std::uint64_t sent = 0;     ///< bytes sent
  std::uint64_t received = 0; ///< bytes received
};

/** \brief Per rank: the jobs it meshed and their weights (what assign() balances: a
 * cell's points; a stitch's, the points of the face's two cells), and the seconds it
 * spent meshing them. */
struct MpiJobCounts
{
  std::size_t cells = 0;         ///< cells meshed
  std::size_t cell_points = 0;   ///< their points
  std::size_t stitches = 0;      ///< stitches meshed
  std::size_t stitch_points = 0; ///< their weights (the points of each face's two cells)
  double busy_seconds = 0.0;     ///< serving ranks: in the solver; the root: not counted
};

/** \brief TileExecutor over the ranks of an MPI communicator that ships the jobs: only
 * the root rank holds the input and runs the tiled stages; every rank calls
 * TiledConsensusReconstruction::reconstruct(), the others (servesJobs()) with any cloud,
 * even empty, and mesh what the root sends them.
 *
 * The cells, then the faces of each colour class, are dealt out by balanceLargestFirst()
 * over their point counts (the root included); the root builds every other rank's jobs
 * (TileJob: the cell's points, or the doubled band's points, the constraint triangles
 * around it and the cells' dropped triangles in it, with the constraints' outer vertices)
 * and sends each rank its batch in one message, meshes its own, then receives the
 * others' triangles and maps them to input indices. The root then finishes the run
 * (repairs, assembly, zipping) and gets the mesh, the same bytes as a one-process run.
 *
 * Memory: a serving rank holds one batch at a time: its cells' points (48 B/point for
 * PointNormal, n / ranks points) and their meshes, then one colour class's bands; the
 * root holds the whole input, every mesh and the tail's arrays, as one process would,
 * plus the batch it is sending. Traffic: the root sends each cell's points once and
 * every band's points and constraints once; a rank sends back only its triangles.
 *
 * MPI must be initialised (MPI_THREAD_FUNNELED is enough: all MPI calls come from the
 * thread that calls reconstruct()); one run per executor; the executor must be destroyed
 * before MPI_Finalize (on the root its destructor calls endJobs()). Waiting ranks poll
 * with short sleeps, so that they leave the cores to the working ones. */
class MpiTileExecutor : public TileExecutor
{
public:
  using Ptr = std::shared_ptr<MpiTileExecutor>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const MpiTileExecutor>; ///< shared pointer to const

  /** \brief Works on a duplicate of \a comm (MPI_Comm_dup, collective), so its messages
   * never meet the caller's; \a root finishes the run.
   * \param[in] comm the ranks of the run (default MPI_COMM_WORLD)
   * \param[in] root the rank that holds the input and gets the mesh (default 0) */
  explicit MpiTileExecutor(MPI_Comm comm = MPI_COMM_WORLD, int root = 0);
  /** \brief On the root, ends the jobs (endJobs()); frees the duplicate communicator. */
  ~MpiTileExecutor() override;
  MpiTileExecutor(const MpiTileExecutor&) = delete;
  MpiTileExecutor& operator=(const MpiTileExecutor&) = delete;

  /** \brief Root: its own jobs (the others' are sent by dispatch()).
   * \param[in] weights the cost of every job of the stage (points)
   * \return the jobs this rank runs, in running order */
  std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) override;
  void dispatch(TileJobKind kind, const std::vector<std::uint32_t>& slots,
                const TileJobMaker& make) override;
  /** \brief Root: the other ranks' triangles of this stage, in input indices.
   * \param[in] mine the jobs this rank ran
   * \param[in,out] tris one mesh per job; the other ranks' slots are filled
   * \param[in,out] scores one score list per job, parallel to \a tris */
  void share(const std::vector<std::uint32_t>& mine, std::vector<Triangles>& tris,
             std::vector<std::vector<float>>& scores) override;
  bool finishesRun() const override { return rank_ == root_; }
  bool servesJobs() const override { return rank_ != root_; }
  int serve(const TileJobSolver& solve, const std::function<bool()>& stop) override;
  void endJobs(int code = 0) override;

  /** \brief Prints one line "<prefix>: rank R of N: <reason>" on stderr, then
   * MPI_Abort(comm, abort code): the other ranks wait for this rank's jobs, and plain
   * MPI cannot tell them, so the whole job ends (mpirun exits non-zero).
   * \param[in] reason the failure, printed in the line */
  void fail(const std::string& reason) override;

  std::string getClassName() const override { return "MpiTileExecutor"; }

  /** \brief This process's rank. \return the rank in the communicator */
  int getRank() const { return rank_; }
  /** \brief The number of ranks. \return the communicator's size */
  int getSize() const { return size_; }
  /** \brief The executor's own communicator. \return the duplicate of the one given */
  MPI_Comm getCommunicator() const { return comm_; }

  /** \brief Exit code given to MPI_Abort by fail(); default 4 (pcl_consensus_mesh's "no
   * mesh").
   * \param[in] code the exit code */
  void setAbortCode(int code) { abort_code_ = code; }
  /** \brief What fail()'s line starts with; default "pcl_consensus".
   * \param[in] prefix the line's first word, e.g. the program name */
  void setMessagePrefix(const std::string& prefix) { prefix_ = prefix; }

  /** \brief Bytes this rank sent and received in jobs and results so far.
   * \return the counts since construction */
  const MpiTraffic& getTraffic() const { return traffic_; }

  /** \brief The jobs this rank meshed so far.
   * \return the counts since construction */
  const MpiJobCounts& getJobCounts() const { return counts_; }

  /** \brief A serving rank: the code endJobs() sent (0 until then).
   * \return the code, 0 until endJobs() arrives */
  int getEndCode() const { return end_code_; }

  /** \brief Whether any job was dealt out yet (the root: assign() was called; the
   * others: a batch arrived).
   * \return true once jobs were dealt out */
  bool started() const { return started_; }

private:
  void sendBuffer(const std::vector<std::uint8_t>& buffer, int dest, int tag);
  void receiveBuffer(std::vector<std::uint8_t>& buffer, int source, int tag);

  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  int size_ = 1;
  int root_ = 0;
  int abort_code_ = 4;
  bool started_ = false;
  bool ended_ = false;
  int end_code_ = 0;
  std::string prefix_ = "pcl_consensus";
  MpiTraffic traffic_;
  MpiJobCounts counts_;
  std::vector<std::size_t> loads_;   ///< per rank: the weight assigned so far
  std::vector<int> part_;            ///< the last assign(): the rank of every job
  std::vector<std::size_t> weights_; ///< the last assign()'s weights
  /** Per rank: the (slot, local -> input map) of the jobs sent in this stage. */
  std::vector<std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>>> pending_;
};

/** \brief MPI_Ibarrier polled with short sleeps: the ranks that wait leave the cores to
 * those still working (Open MPI's blocking calls spin). Collective.
 * \param[in] comm the communicator */
void quietBarrier(MPI_Comm comm);

/** \brief MPI_Bcast of \a size bytes of any size, in pieces of at most 1 GiB (MPI counts
 * are int). Collective; adds to \a traffic when given.
 * \param[in,out] data the bytes: sent at \a root, received elsewhere
 * \param[in] size their count
 * \param[in] root the sending rank
 * \param[in] comm the communicator
 * \param[in,out] traffic the counts to add to; may be null (default) */
void broadcastBytes(void* data, std::uint64_t size, int root, MPI_Comm comm,
                    MpiTraffic* traffic = nullptr);

/** \brief Broadcasts \a cloud (points, width, height, is_dense) from \a root: the
 * others' clouds are replaced. The points are sent as their bytes (PCL point types are
 * trivially copyable), so every rank holds the same bits. Collective. O(n) bytes.
 * \tparam PointT a trivially copyable point type
 * \param[in,out] cloud sent at \a root, replaced elsewhere
 * \param[in] root the sending rank
 * \param[in] comm the communicator
 * \param[in,out] traffic the counts to add to; may be null (default) */
template <typename PointT>
void
broadcastCloud(pcl::PointCloud<PointT>& cloud, int root, MPI_Comm comm,
               MpiTraffic* traffic = nullptr)
{
  static_assert(std::is_trivially_copyable<PointT>::value,
                "broadcastCloud sends the points' bytes");
  std::uint64_t header[4]
    = {cloud.size(), cloud.width, cloud.height, cloud.is_dense ? 1u : 0u};
  broadcastBytes(header, sizeof(header), root, comm, traffic);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank != root) {
    cloud.resize(static_cast<std::size_t>(header[0]));
    cloud.width = static_cast<std::uint32_t>(header[1]);
    cloud.height = static_cast<std::uint32_t>(header[2]);
    cloud.is_dense = header[3] != 0;
  }
  broadcastBytes(cloud.data(), header[0] * sizeof(PointT), root, comm, traffic);
}

} // namespace pcl_consensus
