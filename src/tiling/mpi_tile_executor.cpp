/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * MpiTileExecutor: the jobs of a tiled run over MPI ranks (compiled into
 * pcl_consensus_mpi only when MPI is found).
 */
#include <pcl_consensus/mpi_tile_executor.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace pcl_consensus {

MpiTileExecutor::MpiTileExecutor(MPI_Comm comm, int root) : root_(root)
{
  MPI_Comm_dup(comm, &comm_);
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

MpiTileExecutor::~MpiTileExecutor()
{
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && comm_ != MPI_COMM_NULL)
    MPI_Comm_free(&comm_);
}

std::vector<std::uint32_t>
MpiTileExecutor::assign(const std::vector<std::size_t>& weights)
{
  // Every rank computes the same balance from the same weights: no message needed.
  // Loads carry over from call to call: the classes of a few stitches each are spread
  // over the ranks as a whole.
  const std::vector<int> part = balanceLargestFirst(weights, size_, &loads_);
  std::vector<std::uint32_t> mine;
  std::size_t weight = 0;
  for (const std::uint32_t j : largestFirst(weights))
    if (part[j] == rank_) {
      mine.push_back(j);
      weight += weights[j];
    }
  assigned_.emplace_back(mine.size(), weight);
  return mine;
}

void
MpiTileExecutor::share(const std::vector<std::uint32_t>& mine,
                       std::vector<Triangles>& tris,
                       std::vector<std::vector<float>>& scores)
{
  // One block per rank of 32-bit words: per job its index, its triangle count n, 3n
  // vertex indices and n scores (bit copies: every rank gets the same bits).
  static_assert(sizeof(Triangle) == 3 * sizeof(std::uint32_t), "packed triangles");
  std::vector<std::uint32_t> block;
  for (const std::uint32_t j : mine) {
    const std::size_t n = tris[j].size();
    block.push_back(j);
    block.push_back(static_cast<std::uint32_t>(n));
    const std::size_t at = block.size();
    block.resize(at + 4 * n);
    std::memcpy(block.data() + at, tris[j].data(), n * sizeof(Triangle));
    std::memcpy(block.data() + at + 3 * n, scores[j].data(), n * sizeof(float));
  }
  if (block.size() > static_cast<std::size_t>(INT_MAX))
    throw std::length_error("a rank's share of the tiled mesh exceeds 8 GiB");
  const int count = static_cast<int>(block.size());
  std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(counts.size());
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_);
  std::uint64_t total = 0;
  for (std::size_t r = 0; r < counts.size(); ++r) {
    if (total > static_cast<std::uint64_t>(INT_MAX))
      throw std::length_error("the tiled mesh exchanged at once exceeds 8 GiB");
    offsets[r] = static_cast<int>(total);
    total += static_cast<std::uint64_t>(counts[r]);
  }
  std::vector<std::uint32_t> all(static_cast<std::size_t>(total));
  MPI_Allgatherv(block.data(), count, MPI_UINT32_T, all.data(), counts.data(),
                 offsets.data(), MPI_UINT32_T, comm_);
  traffic_.sent += 4ull * static_cast<std::uint64_t>(count) * (size_ - 1);
  traffic_.received += 4ull * (total - static_cast<std::uint64_t>(count));
  for (int r = 0; r < size_; ++r) {
    if (r == rank_)
      continue;
    std::size_t at = static_cast<std::size_t>(offsets[r]);
    const std::size_t end = at + static_cast<std::size_t>(counts[r]);
    while (at < end) {
      const std::uint32_t j = all[at];
      const std::size_t n = all[at + 1];
      at += 2;
      tris[j].resize(n);
      scores[j].resize(n);
      std::memcpy(static_cast<void*>(tris[j].data()), all.data() + at,
                  n * sizeof(Triangle));
      std::memcpy(scores[j].data(), all.data() + at + 3 * n, n * sizeof(float));
      at += 4 * n;
    }
  }
}

void
MpiTileExecutor::fail(const std::string& reason)
{
  std::fprintf(stderr, "%s: rank %d of %d: %s\n", prefix_.c_str(), rank_, size_,
               reason.c_str());
  std::fflush(stderr);
  MPI_Abort(comm_, abort_code_);
}

void
broadcastBytes(void* data, std::uint64_t size, int root, MPI_Comm comm,
               MpiTraffic* traffic)
{
  constexpr std::uint64_t kPiece = 1ull << 30;
  char* bytes = static_cast<char*>(data);
  for (std::uint64_t at = 0; at < size; at += kPiece) {
    const int n = static_cast<int>(std::min(kPiece, size - at));
    MPI_Bcast(bytes + at, n, MPI_BYTE, root, comm);
  }
  if (!traffic)
    return;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  if (rank == root)
    traffic->sent += size * static_cast<std::uint64_t>(ranks - 1);
  else
    traffic->received += size;
}

} // namespace pcl_consensus
