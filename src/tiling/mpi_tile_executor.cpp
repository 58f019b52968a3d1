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

#include <unistd.h>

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
  if (finalized || comm_ == MPI_COMM_NULL)
    return;
  endJobs(0); // the root: no rank may wait for jobs forever
  MPI_Comm_free(&comm_);
}

namespace {

// Message tags of the executor's own communicator (a duplicate: no other traffic).
constexpr int kMpiTagJobs = 1;
constexpr int kMpiTagResults = 2;
constexpr int kMpiTagEnd = 3;
constexpr std::uint64_t kMpiPiece = 1ull << 30; // MPI counts are int: 1 GiB pieces

/** Appends \a n bytes to \a out. */
void
mpiPut(std::vector<std::uint8_t>& out, const void* data, std::size_t n)
{
  const std::size_t at = out.size();
  out.resize(at + n);
  if (n)
    std::memcpy(out.data() + at, data, n);
}

void
mpiPutWord(std::vector<std::uint8_t>& out, std::uint64_t v)
{
  mpiPut(out, &v, sizeof(v));
}

/** Reads a message written by mpiPut, in order; throws on a short message. */
struct MpiReader
{
  const std::vector<std::uint8_t>& in;
  std::size_t at = 0;
  void get(void* data, std::size_t n)
  {
    if (n > in.size() - at)
      throw std::runtime_error("a tiled job message is truncated");
    if (n)
      std::memcpy(data, in.data() + at, n);
    at += n;
  }
  std::uint64_t word()
  {
    std::uint64_t v = 0;
    get(&v, sizeof(v));
    return v;
  }
};

/** Waits for a message from \a source (any when MPI_ANY_SOURCE) with \a tag (any when
 * MPI_ANY_TAG), polling with short sleeps; false when \a stop says so first. */
bool
mpiWaitFor(MPI_Comm comm, int source, int tag, MPI_Status& status,
           const std::function<bool()>& stop = {})
{
  int flag = 0;
  for (;;) {
    MPI_Iprobe(source, tag, comm, &flag, &status);
    if (flag)
      return true;
    if (stop && stop())
      return false;
    ::usleep(300);
  }
}

} // namespace

std::vector<std::uint32_t>
MpiTileExecutor::assign(const std::vector<std::size_t>& weights)
{
  // The root deals out every job; the balance is what the replicated executor computed,
  // so the ranks' loads carry over from class to class as before.
  started_ = true;
  weights_ = weights;
  part_ = balanceLargestFirst(weights, size_, &loads_);
  std::vector<std::uint32_t> mine;
  for (const std::uint32_t j : largestFirst(weights))
    if (part_[j] == rank_)
      mine.push_back(j);
  return mine;
}

void
MpiTileExecutor::dispatch(TileJobKind kind, const std::vector<std::uint32_t>& slots,
                          const TileJobMaker& make)
{
  // One batch per rank, in the order the rank runs them (largest first). Built and sent
  // one rank after the other, so the root holds at most one batch beyond its input.
  const std::vector<std::uint32_t> order = largestFirst(weights_);
  pending_.assign(static_cast<std::size_t>(size_), {});
  for (const std::uint32_t j : order)
    if (part_[j] == rank_) {
      (kind == TileJobKind::Cell ? counts_.cells : counts_.stitches) += 1;
      (kind == TileJobKind::Cell ? counts_.cell_points : counts_.stitch_points)
        += weights_[j];
    }
  for (int r = 0; r < size_; ++r) {
    if (r == rank_)
      continue;
    std::vector<std::uint8_t> batch;
    std::uint64_t count = 0;
    mpiPutWord(batch, static_cast<std::uint64_t>(kind));
    mpiPutWord(batch, 0); // the count, set below
    for (const std::uint32_t j : order) {
      if (part_[j] != r)
        continue;
      const std::uint32_t slot = slots.empty() ? j : slots[j];
      TileJob job;
      make(slot, job);
      // Per job: slot, weight, region, count, point bytes, constraints, given meshes
      // (their sizes, then their triangles), then the bytes.
      mpiPutWord(batch, slot);
      mpiPutWord(batch, weights_[j]);
      mpiPutWord(batch, job.region);
      mpiPutWord(batch, job.count);
      mpiPutWord(batch, job.points.size());
      mpiPutWord(batch, job.constraints.size());
      mpiPutWord(batch, job.given.size());
      for (const Triangles& g : job.given)
        mpiPutWord(batch, g.size());
      mpiPut(batch, job.points.data(), job.points.size());
      mpiPut(batch, job.constraints.data(), job.constraints.size() * sizeof(Triangle));
      for (const Triangles& g : job.given)
        mpiPut(batch, g.data(), g.size() * sizeof(Triangle));
      pending_[static_cast<std::size_t>(r)].emplace_back(slot, std::move(job.global));
      ++count;
    }
    if (count == 0)
      continue;
    std::memcpy(batch.data() + sizeof(std::uint64_t), &count, sizeof(count));
    sendBuffer(batch, r, kMpiTagJobs);
  }
}

void
MpiTileExecutor::share(const std::vector<std::uint32_t>& mine,
                       std::vector<Triangles>& tris,
                       std::vector<std::vector<float>>& scores)
{
  (void)mine;
  static_assert(sizeof(Triangle) == 3 * sizeof(std::uint32_t), "packed triangles");
  std::size_t waiting = 0;
  for (const auto& p : pending_)
    waiting += p.empty() ? 0 : 1;
  std::vector<std::uint8_t> buffer;
  while (waiting > 0) { // whichever rank is done first
    MPI_Status status;
    mpiWaitFor(comm_, MPI_ANY_SOURCE, kMpiTagResults, status);
    const int source = status.MPI_SOURCE;
    receiveBuffer(buffer, source, kMpiTagResults);
    auto& sent = pending_[static_cast<std::size_t>(source)];
    MpiReader in{buffer};
    const std::uint64_t count = in.word();
    if (count != sent.size())
      throw std::runtime_error("a rank returned the wrong number of tiled jobs");
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint64_t slot = in.word(), n = in.word();
      if (slot != sent[k].first)
        throw std::runtime_error("a rank returned tiled jobs out of order");
      const std::vector<std::uint32_t>& global = sent[k].second;
      Triangles local(static_cast<std::size_t>(n));
      std::vector<float> s(static_cast<std::size_t>(n));
      in.get(local.data(), n * sizeof(Triangle));
      in.get(s.data(), n * sizeof(float));
      Triangles& out = tris[slot];
      out.clear();
      out.reserve(local.size());
      for (const Triangle& t : local) {
        if (t.v[0] >= global.size() || t.v[1] >= global.size() || t.v[2] >= global.size())
          throw std::runtime_error("a rank returned a triangle outside its job");
        out.push_back({global[t.v[0]], global[t.v[1]], global[t.v[2]]});
      }
      scores[slot] = std::move(s);
    }
    sent.clear();
    --waiting;
  }
}

int
MpiTileExecutor::serve(const TileJobSolver& solve, const std::function<bool()>& stop)
{
  std::vector<std::uint8_t> buffer;
  for (;;) {
    MPI_Status status;
    if (!mpiWaitFor(comm_, root_, MPI_ANY_TAG, status, stop))
      return 130;
    if (status.MPI_TAG == kMpiTagEnd) {
      int code = 0;
      MPI_Recv(&code, 1, MPI_INT, root_, kMpiTagEnd, comm_, MPI_STATUS_IGNORE);
      end_code_ = code;
      return code;
    }
    started_ = true;
    receiveBuffer(buffer, root_, kMpiTagJobs);
    std::vector<TileJob> jobs;
    TileJobKind kind;
    {
      MpiReader in{buffer};
      kind = static_cast<TileJobKind>(in.word());
      jobs.resize(static_cast<std::size_t>(in.word()));
      for (TileJob& job : jobs) {
        job.slot = static_cast<std::uint32_t>(in.word());
        const std::uint64_t weight = in.word();
        job.region = static_cast<std::uint32_t>(in.word());
        job.count = static_cast<std::uint32_t>(in.word());
        job.points.resize(static_cast<std::size_t>(in.word()));
        job.constraints.resize(static_cast<std::size_t>(in.word()));
        job.given.resize(static_cast<std::size_t>(in.word()));
        for (Triangles& g : job.given)
          g.resize(static_cast<std::size_t>(in.word()));
        in.get(job.points.data(), job.points.size());
        in.get(job.constraints.data(), job.constraints.size() * sizeof(Triangle));
        for (Triangles& g : job.given)
          in.get(g.data(), g.size() * sizeof(Triangle));
        (kind == TileJobKind::Cell ? counts_.cells : counts_.stitches) += 1;
        (kind == TileJobKind::Cell ? counts_.cell_points : counts_.stitch_points)
          += static_cast<std::size_t>(weight);
      }
    }
    std::vector<std::uint8_t>().swap(buffer); // the jobs hold the bytes now
    const double start = MPI_Wtime();
    std::vector<TileJobResult> results;
    solve(kind, jobs, results);
    counts_.busy_seconds += MPI_Wtime() - start;
    std::vector<std::uint8_t> out;
    mpiPutWord(out, jobs.size());
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      mpiPutWord(out, jobs[k].slot);
      mpiPutWord(out, results[k].tris.size());
      mpiPut(out, results[k].tris.data(), results[k].tris.size() * sizeof(Triangle));
      mpiPut(out, results[k].scores.data(), results[k].scores.size() * sizeof(float));
    }
    std::vector<TileJob>().swap(jobs);
    sendBuffer(out, root_, kMpiTagResults);
  }
}

void
MpiTileExecutor::endJobs(int code)
{
  if (rank_ != root_ || ended_)
    return;
  ended_ = true;
  for (int r = 0; r < size_; ++r)
    if (r != rank_)
      MPI_Send(&code, 1, MPI_INT, r, kMpiTagEnd, comm_);
}

void
MpiTileExecutor::sendBuffer(const std::vector<std::uint8_t>& buffer, int dest, int tag)
{
  // The size, then pieces of at most 1 GiB; MPI keeps the order of one sender's
  // messages of one tag.
  const std::uint64_t size = buffer.size();
  MPI_Send(&size, 1, MPI_UINT64_T, dest, tag, comm_);
  for (std::uint64_t at = 0; at < size; at += kMpiPiece) {
    const int n = static_cast<int>(std::min(kMpiPiece, size - at));
    MPI_Send(buffer.data() + at, n, MPI_BYTE, dest, tag, comm_);
  }
  traffic_.sent += size + sizeof(size);
}

void
MpiTileExecutor::receiveBuffer(std::vector<std::uint8_t>& buffer, int source, int tag)
{
  std::uint64_t size = 0;
  MPI_Recv(&size, 1, MPI_UINT64_T, source, tag, comm_, MPI_STATUS_IGNORE);
  buffer.resize(static_cast<std::size_t>(size));
  for (std::uint64_t at = 0; at < size; at += kMpiPiece) {
    const int n = static_cast<int>(std::min(kMpiPiece, size - at));
    MPI_Recv(buffer.data() + at, n, MPI_BYTE, source, tag, comm_, MPI_STATUS_IGNORE);
  }
  traffic_.received += size + sizeof(size);
}

void
quietBarrier(MPI_Comm comm)
{
  MPI_Request request;
  MPI_Ibarrier(comm, &request);
  int done = 0;
  while (!done) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (!done)
      ::usleep(1000);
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
