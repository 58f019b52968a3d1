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

#include <condition_variable>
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
