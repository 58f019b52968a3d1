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

#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Bytes this rank moved, counted by the algorithm's volume: a broadcast counts
 * size × (ranks − 1) sent at the root and size received elsewhere, an all-gather its
 * own block × (ranks − 1) sent and the others' blocks received (the MPI library's tree
 * or ring may route them differently, the totals are what crosses the network). */
struct MpiTraffic
{
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
};

/** \brief TileExecutor over the ranks of an MPI communicator: every rank calls
 * TiledConsensusReconstruction::reconstruct() on the same cloud (same options); the
 * cells, then the faces of each colour class, are dealt out by balanceLargestFirst()
 * over their point counts, each rank meshes its own with OpenMP, and an all-gather
 * gives every rank every result before the next class. The root rank finishes the run
 * (repairs, assembly, zipping) and gets the mesh, the same bytes as a one-process run;
 * the others get no polygon.
 *
 * Memory per rank: the whole cloud (every rank reads or receives it: broadcastCloud())
 * and every cell's triangles (the stitches read their neighbours'), plus its cells in
 * flight; so ranks divide the time of the cells and stitches, not the whole-cloud
 * arrays (docs/notes/h-mpi.md). MPI must be initialised (MPI_THREAD_FUNNELED is enough:
 * all MPI calls come from the thread that calls reconstruct()); the executor must be
 * destroyed before MPI_Finalize.
 */
class MpiTileExecutor : public TileExecutor
{
public:
  using Ptr = std::shared_ptr<MpiTileExecutor>;
  using ConstPtr = std::shared_ptr<const MpiTileExecutor>;

  /** \brief Works on a duplicate of \a comm (MPI_Comm_dup, collective), so its messages
   * never meet the caller's; \a root finishes the run. */
  explicit MpiTileExecutor(MPI_Comm comm = MPI_COMM_WORLD, int root = 0);
  ~MpiTileExecutor() override;
  MpiTileExecutor(const MpiTileExecutor&) = delete;
  MpiTileExecutor& operator=(const MpiTileExecutor&) = delete;

  std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) override;
  void share(const std::vector<std::uint32_t>& mine, std::vector<Triangles>& tris,
             std::vector<std::vector<float>>& scores) override;
  bool finishesRun() const override { return rank_ == root_; }

  /** \brief Prints one line "<prefix>: rank R of N: <reason>" on stderr, then
   * MPI_Abort(comm, abort code): the other ranks wait in share() for this rank's jobs,
   * and plain MPI cannot tell them, so the whole job ends (mpirun exits non-zero). */
  void fail(const std::string& reason) override;

  std::string getClassName() const override { return "MpiTileExecutor"; }

  int getRank() const { return rank_; }
  int getSize() const { return size_; }
  MPI_Comm getCommunicator() const { return comm_; }

  /** \brief Exit code given to MPI_Abort by fail(); default 4 (pcl_consensus_mesh's "no
   * mesh"). */
  void setAbortCode(int code) { abort_code_ = code; }
  /** \brief What fail()'s line starts with; default "pcl_consensus". */
  void setMessagePrefix(const std::string& prefix) { prefix_ = prefix; }

  /** \brief Bytes moved by share() so far. */
  const MpiTraffic& getTraffic() const { return traffic_; }

  /** \brief Per assign() call (the cells first, then one per colour class): this rank's
   * jobs and the sum of their weights (points). */
  const std::vector<std::pair<std::size_t, std::size_t>>& getAssigned() const
  {
    return assigned_;
  }

private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0;
  int size_ = 1;
  int root_ = 0;
  int abort_code_ = 4;
  std::string prefix_ = "pcl_consensus";
  MpiTraffic traffic_;
  std::vector<std::pair<std::size_t, std::size_t>> assigned_;
  std::vector<std::size_t> loads_; ///< per rank: the weight assigned so far
};

/** \brief MPI_Bcast of \a size bytes of any size, in pieces of at most 1 GiB (MPI counts
 * are int). Collective; adds to \a traffic when given. */
void broadcastBytes(void* data, std::uint64_t size, int root, MPI_Comm comm,
                    MpiTraffic* traffic = nullptr);

/** \brief Broadcasts \a cloud (points, width, height, is_dense) from \a root: the
 * others' clouds are replaced. The points are sent as their bytes (PCL point types are
 * trivially copyable), so every rank holds the same bits. Collective. O(n) bytes. */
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
