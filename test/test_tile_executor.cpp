/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * TileExecutor: the balance, and the contract TiledConsensusReconstruction relies on,
 * checked without MPI by an executor whose "processes" are threads of this test.
 */
#include <pcl_consensus/tile_executor.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include "cloud_generators.h"

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

using namespace pcl_consensus;

TEST(TileExecutor, LargestFirstBreaksTiesByIndex)
{
  EXPECT_EQ(largestFirst({5, 9, 2, 9, 3}), (std::vector<std::uint32_t>{1, 3, 0, 4, 2}));
  EXPECT_TRUE(largestFirst({}).empty());
}

TEST(TileExecutor, BalanceIsLargestFirstToTheLeastLoaded)
{
  // 9 -> 0, 7 -> 1, 5 -> 1 (7 < 9), 3 -> 0 (9 < 12), 2 -> 0 (12 = 12: the lower part).
  EXPECT_EQ(balanceLargestFirst({5, 9, 2, 7, 3}, 2), (std::vector<int>{1, 0, 0, 1, 0}));
  EXPECT_EQ(balanceLargestFirst({5, 9, 2}, 1), (std::vector<int>{0, 0, 0}));
  // More parts than jobs: one job each, the rest idle.
  EXPECT_EQ(balanceLargestFirst({1, 2}, 4), (std::vector<int>{1, 0}));
  // Loads carried over: one job per call still goes round the parts.
  std::vector<std::size_t> loads;
  std::vector<int> parts;
  for (int call = 0; call < 3; ++call)
    parts.push_back(balanceLargestFirst({4}, 2, &loads)[0]);
  EXPECT_EQ(parts, (std::vector<int>{0, 1, 0}));
  EXPECT_EQ(loads, (std::vector<std::size_t>{8, 4}));
}

namespace {

/** The jobs of a tiled run over \a size threads of one process, each running its own
 * TiledConsensusReconstruction: share() posts this thread's results on a board and
 * waits until every thread has (a generation barrier), as an all-gather would. */
class ThreadBoard
{
public:
  explicit ThreadBoard(int size) : size_(size) {}
  int size() const { return size_; }

  void post(const std::vector<std::uint32_t>& mine, const std::vector<Triangles>& tris,
            const std::vector<std::vector<float>>& scores)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::uint32_t j : mine)
      posted_.push_back({j, tris[j], scores[j]});
  }
  void take(std::vector<Triangles>& tris, std::vector<std::vector<float>>& scores)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Posted& p : posted_) {
      tris[p.job] = p.tris;
      scores[p.job] = p.scores;
    }
  }
  void wait()
  {
    std::unique_lock<std::mutex> lock(mutex_);
    const std::size_t generation = generation_;
    if (++arrived_ == size_) {
      arrived_ = 0;
      ++generation_;
      cv_.notify_all();
    } else
      cv_.wait(lock, [&] { return generation_ != generation; });
  }
  void clear()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    posted_.clear();
  }

private:
  struct Posted
  {
    std::uint32_t job;
    Triangles tris;
    std::vector<float> scores;
  };
  int size_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Posted> posted_;
  int arrived_ = 0;
  std::size_t generation_ = 0;
};

class ThreadTileExecutor : public TileExecutor
{
public:
  ThreadTileExecutor(ThreadBoard& board, int rank) : board_(board), rank_(rank) {}

  std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) override
  {
    const std::vector<int> part = balanceLargestFirst(weights, board_.size(), &loads_);
    std::vector<std::uint32_t> mine;
    for (const std::uint32_t j : largestFirst(weights))
      if (part[j] == rank_)
        mine.push_back(j);
    (calls_ == 0 ? cells_ : stitches_) += mine.size();
    ++calls_;
    return mine;
  }
  void share(const std::vector<std::uint32_t>& mine, std::vector<Triangles>& tris,
             std::vector<std::vector<float>>& scores) override
  {
    board_.post(mine, tris, scores);
    board_.wait(); // every thread posted
    board_.take(tris, scores);
    board_.wait(); // every thread took
    if (rank_ == 0)
      board_.clear();
    board_.wait(); // cleared before the next post
  }
  bool finishesRun() const override { return rank_ == 0; }
  std::string getClassName() const override { return "ThreadTileExecutor"; }

  std::size_t cells_ = 0, stitches_ = 0;

private:
  ThreadBoard& board_;
  int rank_;
  int calls_ = 0;
  std::vector<std::size_t> loads_;
};

/** Shipped jobs between threads standing in for processes: the root's dispatch() posts
 * each other "process" its batch (TileJob: points and constraints only), serve() there
 * meshes it and posts the results back, share() maps them to input indices. */
struct ShipMail
{
  struct Batch
  {
    TileJobKind kind = TileJobKind::Cell;
    std::vector<TileJob> jobs;
    bool end = false;
  };
  struct Reply
  {
    int from = 0;
    std::vector<TileJobResult> results;
  };
  explicit ShipMail(int size) : inbox(static_cast<std::size_t>(size)) {}
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::deque<Batch>> inbox;
  std::deque<Reply> replies;
};

class ThreadShipExecutor : public TileExecutor
{
public:
  ThreadShipExecutor(ShipMail& mail, int rank) : mail_(mail), rank_(rank) {}

  std::vector<std::uint32_t> assign(const std::vector<std::size_t>& weights) override
  {
    weights_ = weights;
    part_ = balanceLargestFirst(weights, size(), &loads_);
    std::vector<std::uint32_t> mine;
    for (const std::uint32_t j : largestFirst(weights))
      if (part_[j] == rank_)
        mine.push_back(j);
    return mine;
  }
  void dispatch(TileJobKind kind, const std::vector<std::uint32_t>& slots,
                const TileJobMaker& make) override
  {
    sent_.assign(static_cast<std::size_t>(size()), {});
    for (int r = 1; r < size(); ++r) {
      ShipMail::Batch batch;
      batch.kind = kind;
      for (const std::uint32_t j : largestFirst(weights_))
        if (part_[j] == r) {
          TileJob job;
          job.slot = slots.empty() ? j : slots[j];
          make(job.slot, job);
          sent_[r].emplace_back(job.slot, job.global);
          job.global.clear(); // a serving process never sees input indices
          batch.jobs.push_back(std::move(job));
        }
      if (batch.jobs.empty())
        continue;
      std::lock_guard<std::mutex> lock(mail_.mutex);
      mail_.inbox[r].push_back(std::move(batch));
      mail_.cv.notify_all();
    }
  }
  void share(const std::vector<std::uint32_t>&, std::vector<Triangles>& tris,
             std::vector<std::vector<float>>& scores) override
  {
    std::size_t waiting = 0;
    for (const auto& s : sent_)
      waiting += s.empty() ? 0 : 1;
    for (; waiting > 0; --waiting) {
      std::unique_lock<std::mutex> lock(mail_.mutex);
      mail_.cv.wait(lock, [&] { return !mail_.replies.empty(); });
      const ShipMail::Reply reply = std::move(mail_.replies.front());
      mail_.replies.pop_front();
      lock.unlock();
      const auto& sent = sent_[static_cast<std::size_t>(reply.from)];
      ASSERT_EQ(reply.results.size(), sent.size());
      for (std::size_t k = 0; k < sent.size(); ++k) {
        Triangles& out = tris[sent[k].first];
        out.clear();
        for (const Triangle& t : reply.results[k].tris)
          out.push_back(
            {sent[k].second[t.v[0]], sent[k].second[t.v[1]], sent[k].second[t.v[2]]});
        scores[sent[k].first] = reply.results[k].scores;
      }
    }
    sent_.clear();
  }
  bool finishesRun() const override { return rank_ == 0; }
  bool servesJobs() const override { return rank_ != 0; }
  int serve(const TileJobSolver& solve, const std::function<bool()>&) override
  {
    for (;;) {
      std::unique_lock<std::mutex> lock(mail_.mutex);
      mail_.cv.wait(lock, [&] { return !mail_.inbox[rank_].empty(); });
      ShipMail::Batch batch = std::move(mail_.inbox[rank_].front());
      mail_.inbox[rank_].pop_front();
      lock.unlock();
      if (batch.end)
        return 0;
      (batch.kind == TileJobKind::Cell ? cells_ : stitches_) += batch.jobs.size();
      std::size_t points = 0;
      for (const TileJob& job : batch.jobs)
        points += job.count;
      max_batch_points_ = std::max(max_batch_points_, points);
      ShipMail::Reply reply;
      reply.from = rank_;
      solve(batch.kind, batch.jobs, reply.results);
      lock.lock();
      mail_.replies.push_back(std::move(reply));
      mail_.cv.notify_all();
    }
  }
  void endJobs(int) override
  {
    if (rank_ != 0 || ended_)
      return;
    ended_ = true;
    std::lock_guard<std::mutex> lock(mail_.mutex);
    for (int r = 1; r < size(); ++r) {
      ShipMail::Batch end;
      end.end = true;
      mail_.inbox[r].push_back(std::move(end));
    }
    mail_.cv.notify_all();
  }
  std::string getClassName() const override { return "ThreadShipExecutor"; }

  std::size_t cells_ = 0, stitches_ = 0, max_batch_points_ = 0;

private:
  int size() const { return static_cast<int>(mail_.inbox.size()); }
  ShipMail& mail_;
  int rank_;
  bool ended_ = false;
  std::vector<std::size_t> weights_, loads_;
  std::vector<int> part_;
  std::vector<std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>>> sent_;
};

/** A local executor that remembers what fail() was told. */
class RecordingExecutor : public LocalTileExecutor
{
public:
  void fail(const std::string& reason) override { reason_ = reason; }
  std::string reason_;
};

} // namespace

TEST(TileExecutor, SpreadRunGivesTheLocalMeshOnTheFinishingProcess)
{
  const auto cloud = pcl_consensus::test::torus(160, 60);
  const auto configure = [&cloud](TiledConsensusReconstruction<pcl::PointNormal>& t) {
    t.setInputCloud(cloud);
    t.setTargetPointsPerCell(1500);
    t.setNumberOfThreads(1);
  };
  TiledConsensusReconstruction<pcl::PointNormal> local;
  configure(local);
  pcl::PolygonMesh local_mesh;
  local.reconstruct(local_mesh);
  ASSERT_GE(local.getCells().size(), 8u);
  ASSERT_FALSE(local.getTriangles().empty());

  for (const int size : {2, 3}) {
    ThreadBoard board(size);
    std::vector<std::shared_ptr<ThreadTileExecutor>> executors;
    std::vector<TiledConsensusReconstruction<pcl::PointNormal>> runs(
      static_cast<std::size_t>(size));
    std::vector<pcl::PolygonMesh> meshes(static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r) {
      executors.push_back(std::make_shared<ThreadTileExecutor>(board, r));
      configure(runs[r]);
      runs[r].setExecutor(executors.back());
    }
    std::vector<std::thread> threads;
    for (int r = 0; r < size; ++r)
      threads.emplace_back([&, r] { runs[r].reconstruct(meshes[r]); });
    for (std::thread& t : threads)
      t.join();
    EXPECT_EQ(runs[0].getTriangles(), local.getTriangles()) << size << " processes";
    EXPECT_EQ(runs[0].getFaceScores(), local.getFaceScores());
    EXPECT_EQ(runs[0].getTriangleOrigins(), local.getTriangleOrigins());
    EXPECT_EQ(meshes[0].polygons.size(), local_mesh.polygons.size());
    std::size_t cells = 0, stitches = 0;
    for (int r = 0; r < size; ++r) {
      EXPECT_GT(executors[r]->cells_, 0u) << "process " << r << " meshed no cell";
      cells += executors[r]->cells_;
      stitches += executors[r]->stitches_;
      if (r > 0) { // the others end after the stitches, with no polygon
        EXPECT_TRUE(runs[r].getTriangles().empty());
        EXPECT_TRUE(meshes[r].polygons.empty());
      }
    }
    EXPECT_EQ(cells, local.getCells().size()); // every cell ran exactly once
    EXPECT_EQ(stitches, local.getFaces().size());
  }
}

TEST(TileExecutor, ShippedJobsGiveTheLocalMeshWithoutTheInputElsewhere)
{
  const auto cloud = pcl_consensus::test::torus(160, 60);
  const auto configure = [](TiledConsensusReconstruction<pcl::PointNormal>& t) {
    t.setTargetPointsPerCell(1500);
    t.setNumberOfThreads(2);
  };
  TiledConsensusReconstruction<pcl::PointNormal> local;
  configure(local);
  local.setInputCloud(cloud);
  pcl::PolygonMesh local_mesh;
  local.reconstruct(local_mesh);
  ASSERT_GE(local.getCells().size(), 8u);
  ASSERT_FALSE(local.getTriangles().empty());

  for (const int size : {2, 3}) {
    ShipMail mail(size);
    std::vector<std::shared_ptr<ThreadShipExecutor>> executors;
    std::vector<TiledConsensusReconstruction<pcl::PointNormal>> runs(
      static_cast<std::size_t>(size));
    std::vector<pcl::PolygonMesh> meshes(static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r) {
      executors.push_back(std::make_shared<ThreadShipExecutor>(mail, r));
      configure(runs[r]);
      // Only the root holds the input; the serving processes get an empty cloud.
      runs[r].setInputCloud(r == 0 ? cloud
                                   : pcl::PointCloud<pcl::PointNormal>::Ptr(
                                     new pcl::PointCloud<pcl::PointNormal>));
      runs[r].setExecutor(executors.back());
    }
    std::vector<std::thread> threads;
    for (int r = 0; r < size; ++r)
      threads.emplace_back([&, r] { runs[r].reconstruct(meshes[r]); });
    for (std::thread& t : threads)
      t.join();
    EXPECT_EQ(runs[0].getTriangles(), local.getTriangles()) << size << " processes";
    EXPECT_EQ(runs[0].getFaceScores(), local.getFaceScores());
    EXPECT_EQ(runs[0].getTriangleOrigins(), local.getTriangleOrigins());
    std::size_t shipped_cells = 0, shipped_stitches = 0;
    for (int r = 1; r < size; ++r) {
      EXPECT_GT(executors[r]->cells_, 0u) << "process " << r << " meshed no cell";
      // A serving process holds one batch at a time, its jobs' points only (its cells;
      // one class's bands and their constraint vertices), not the whole cloud.
      EXPECT_LT(executors[r]->max_batch_points_, cloud->size() * 7 / 10)
        << "process " << r << " of " << size;
      EXPECT_TRUE(runs[r].getTriangles().empty());
      EXPECT_TRUE(meshes[r].polygons.empty());
      shipped_cells += executors[r]->cells_;
      shipped_stitches += executors[r]->stitches_;
    }
    EXPECT_LT(shipped_cells, local.getCells().size()); // the root meshed some too
    EXPECT_GT(shipped_stitches, 0u);
  }
}

TEST(TileExecutor, AFailingCellIsToldToTheExecutor)
{
  const auto cloud = pcl_consensus::test::evenSphere(6000);
  TiledConsensusReconstruction<pcl::PointNormal> t;
  t.setInputCloud(cloud);
  t.setTargetPointsPerCell(1500);
  const auto executor = std::make_shared<RecordingExecutor>();
  t.setExecutor(executor);
  t.setCellFactory([]() -> ConsensusReconstruction<pcl::PointNormal>::Ptr {
    throw std::runtime_error("cell exploded");
  });
  pcl::PolygonMesh mesh;
  t.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  EXPECT_TRUE(t.getTriangles().empty());
  EXPECT_EQ(executor->reason_, "cell exploded");
}
