/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Concurrent use (issue 17 item 4): two objects of every reconstruction class meshing in
 * two std::threads at once, and one sampler object of every sampler class shared by two
 * reconstructions running at once, give exactly the results of sequential runs
 * (MeshSampler::voteOn(): a run that finds the sampler in use meshes with a copy of its
 * settings). test/tsan/shared_sampler_probe.cpp is the ThreadSanitizer check.
 */
#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_list_sampler.h>
#include <pcl_consensus/organized_grid_sampler.h>
#include <pcl_consensus/pipeline.h>
#include <pcl_consensus/reconstruction_sampler.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include "cloud_generators.h"

#include <pcl/console/print.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <thread>

using namespace pcl_consensus;
using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Sampler = MeshSampler<pcl::PointNormal>;
using Run = std::function<Triangles(const Cloud::Ptr&)>;

namespace {

/** Meshes \a a and \a b with \a run one after the other, then at once in two threads
 * (twice, so that the runs overlap in different stages); the concurrent results must
 * equal the sequential ones exactly. */
void
expectConcurrentEqualsSequential(const Run& run, const Cloud::Ptr& a, const Cloud::Ptr& b)
{
  const Triangles ra = run(a), rb = run(b);
  ASSERT_FALSE(ra.empty());
  ASSERT_FALSE(rb.empty());
  for (int round = 0; round < 2; ++round) {
    SCOPED_TRACE(round);
    Triangles ca, cb;
    std::thread ta([&] { ca = run(a); });
    std::thread tb([&] { cb = run(round == 0 ? b : a); });
    ta.join();
    tb.join();
    EXPECT_EQ(ca, ra);
    EXPECT_EQ(cb, round == 0 ? rb : ra);
  }
}

/** Meshes \a c with \a r (a consensus class, already configured). */
template <typename Reconstruction>
Triangles
trianglesOf(Reconstruction& r, const Cloud::Ptr& c)
{
  r.setInputCloud(c);
  Cloud points;
  std::vector<pcl::Vertices> polygons;
  r.reconstruct(points, polygons);
  return r.getTriangles();
}

/** A ConsensusReconstruction (2 threads) over \a c with \a samplers (none: default). */
Triangles
consensus(const Cloud::Ptr& c, const std::vector<Sampler::Ptr>& samplers)
{
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setSamplers(samplers);
  cr.setNumberOfThreads(2);
  return trianglesOf(cr, c);
}

/** A W×H depth frame seen from the origin (all pixels valid, normals facing it): a
 * wavy wall at depth 2 with phase \a phase. */
Cloud::Ptr
depthFrame(std::uint32_t w, std::uint32_t h, float phase)
{
  Cloud::Ptr cloud(new Cloud);
  cloud->width = w;
  cloud->height = h;
  cloud->resize(static_cast<std::size_t>(w) * h);
  const float f = 100.f;
  for (std::uint32_t v = 0; v < h; ++v)
    for (std::uint32_t u = 0; u < w; ++u) {
      const float x = (static_cast<float>(u) - 0.5f * w) / f;
      const float y = (static_cast<float>(v) - 0.5f * h) / f;
      const float z = 2.f + 0.1f * std::sin(6.f * x + phase) * std::cos(5.f * y);
      (*cloud)[v * w + u] = test::makePoint(x * z, y * z, z, 0.f, 0.f, -1.f);
    }
  return cloud;
}

/** Quiet while a test runs (the GP3 sweep warns about rejected samples). */
struct Quiet
{
  pcl::console::VERBOSITY_LEVEL saved = pcl::console::getVerbosityLevel();
  Quiet() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
  ~Quiet() { pcl::console::setVerbosityLevel(saved); }
};

} // namespace

/** Two objects, each its own default sampler (TangentDelaunaySampler). */
TEST(ConcurrentUse, ConsensusReconstructionsInTwoThreads)
{
  expectConcurrentEqualsSequential([](const Cloud::Ptr& c) { return consensus(c, {}); },
                                   test::evenSphere(2500, 1.f, 0.1f, 3),
                                   test::torus(50, 20));
}

/** One sampler object of each point-cloud sampler class shared by both reconstructions
 * (different clouds): exact sequential results. */
TEST(ConcurrentUse, OneSamplerSharedByTwoReconstructions)
{
  Quiet quiet;
  const Cloud::Ptr a = test::evenSphere(2000, 1.f, 0.1f, 3), b = test::torus(45, 18);
  auto tsd = std::make_shared<TangentDelaunaySampler<pcl::PointNormal>>();
  tsd->setK(60);
  auto bpa = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
  bpa->setNumberOfRadii(4);
  GreedyProjectionSweepOptions gp3;
  gp3.radius_steps = 2;
  gp3.mu_steps = 1;
  auto sweep = makeGreedyProjectionSweep<pcl::PointNormal>(gp3);
  const std::vector<std::pair<const char*, Sampler::Ptr>> shared
    = {{"tangent Delaunay", tsd}, {"ball pivoting", bpa}, {"GP3 sweep", sweep}};
  for (const auto& s : shared) {
    SCOPED_TRACE(s.first);
    expectConcurrentEqualsSequential(
      [&s](const Cloud::Ptr& c) { return consensus(c, {s.second}); }, a, b);
    // The object holds the run state of one of the runs (the one that found it free).
    EXPECT_TRUE(s.second->getInputCloud() == a || s.second->getInputCloud() == b);
  }
  // Used by one reconstruction at a time, the object itself is run: its getters
  // describe the last run, as after prepare() (what bench_ball_pivoting reads).
  consensus(b, {bpa});
  BallPivotingSampler<pcl::PointNormal> alone;
  alone.setNumberOfRadii(4);
  alone.setInputCloud(b);
  ASSERT_TRUE(alone.prepare());
  EXPECT_EQ(bpa->getInputCloud(), b);
  EXPECT_EQ(bpa->getSampleRadii(), alone.getSampleRadii());
  // Both samplers of one reconstruction shared too (they vote into one table).
  expectConcurrentEqualsSequential(
    [&](const Cloud::Ptr& c) {
      return consensus(c, {tsd, bpa});
    },
    a, b);
}

/** The image-lattice sampler: the lattice is a setting, so the shared object serves
 * frames of one sensor (same lattice, different depths). */
TEST(ConcurrentUse, OneOrganizedGridSamplerSharedByTwoReconstructions)
{
  const Cloud::Ptr fa = depthFrame(80, 60, 0.f), fb = depthFrame(80, 60, 1.3f);
  Cloud::Ptr a(new Cloud), b(new Cloud);
  std::vector<std::uint32_t> pixels, pixels_b;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(*fa, *a, pixels));
  ASSERT_TRUE(finitePointsOfOrganizedCloud(*fb, *b, pixels_b));
  ASSERT_EQ(pixels, pixels_b);
  auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
  grid->setLattice(80, 60, pixels);
  expectConcurrentEqualsSequential(
    [&grid](const Cloud::Ptr& c) { return consensus(c, {grid}); }, a, b);
  EXPECT_TRUE(grid->getInputCloud() == a || grid->getInputCloud() == b);
}

/** Given meshes: one MeshListSampler shared by reconstructions of two clouds with the
 * same number of points (the meshes index either). */
TEST(ConcurrentUse, OneMeshListSamplerSharedByTwoReconstructions)
{
  const Cloud::Ptr a = test::evenSphere(3000), b = test::evenSphere(3000, 1.f, 0.2f, 7);
  std::vector<Triangles> meshes;
  for (double r : {0.08, 0.11}) {
    BallPivoting<pcl::PointNormal> bp;
    bp.setRadius(r);
    bp.setInputCloud(a);
    Triangles t;
    ASSERT_TRUE(bp.reconstructTriangles(t));
    meshes.push_back(t);
  }
  auto list = std::make_shared<MeshListSampler<pcl::PointNormal>>(meshes);
  expectConcurrentEqualsSequential(
    [&list](const Cloud::Ptr& c) { return consensus(c, {list}); }, a, b);
  EXPECT_EQ(list->getMeshes(), meshes);
}

/** The tiled class: two objects at once, and one whose cell factory hands the same
 * sampler object to every cell (cells run in parallel inside each run too). */
TEST(ConcurrentUse, TiledReconstructionsInTwoThreads)
{
  const Cloud::Ptr a = test::evenSphere(3000, 1.f, 0.1f, 3), b = test::torus(60, 24);
  auto shared = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
  for (const bool share : {false, true}) {
    SCOPED_TRACE(share ? "one sampler for every cell" : "default cells");
    expectConcurrentEqualsSequential(
      [&](const Cloud::Ptr& c) {
        TiledConsensusReconstruction<pcl::PointNormal> t;
        t.setTargetPointsPerCell(1000);
        t.setNumberOfThreads(2);
        if (share)
          t.setCellFactory([shared] {
            auto cell = std::make_shared<ConsensusReconstruction<pcl::PointNormal>>();
            cell->addSampler(shared);
            return cell;
          });
        return trianglesOf(t, c);
      },
      a, b);
  }
}

TEST(ConcurrentUse, BallPivotingInTwoThreads)
{
  expectConcurrentEqualsSequential(
    [](const Cloud::Ptr& c) {
      BallPivoting<pcl::PointNormal> r;
      r.setRadii({0.05, 0.08});
      r.setInputCloud(c);
      Triangles t;
      r.reconstructTriangles(t);
      return t;
    },
    test::evenSphere(5000, 1.f, 0.1f, 3), test::torus(80, 30));
}

/** The pcl::SurfaceReconstruction interface every class shares (GuardedReconstruction:
 * reconstruct(PolygonMesh)) used through a base pointer, two objects at once. */
TEST(ConcurrentUse, GuardedReconstructionInterfaceInTwoThreads)
{
  for (int kind = 0; kind < 3; ++kind) {
    SCOPED_TRACE(kind);
    expectConcurrentEqualsSequential(
      [kind](const Cloud::Ptr& c) {
        std::shared_ptr<GuardedReconstruction<pcl::PointNormal>> r;
        if (kind == 0)
          r = std::make_shared<ConsensusReconstruction<pcl::PointNormal>>();
        else if (kind == 1) {
          auto t = std::make_shared<TiledConsensusReconstruction<pcl::PointNormal>>();
          t->setTargetPointsPerCell(1000);
          r = t;
        } else {
          auto b = std::make_shared<BallPivoting<pcl::PointNormal>>();
          b->setRadii({0.05, 0.08});
          r = b;
        }
        r->setInputCloud(c);
        pcl::PolygonMesh mesh;
        r->reconstruct(mesh);
        Triangles t;
        for (const pcl::Vertices& p : mesh.polygons)
          t.push_back({static_cast<VertexIndex>(p.vertices[0]),
                       static_cast<VertexIndex>(p.vertices[1]),
                       static_cast<VertexIndex>(p.vertices[2])});
        return t;
      },
      test::evenSphere(2000, 1.f, 0.1f, 3), test::torus(45, 18));
  }
}

/** Two pipelines (each method) meshing in two threads; one PipelineOptions shared. */
TEST(ConcurrentUse, MeshingPipelinesInTwoThreads)
{
  Quiet quiet;
  for (MeshingMethod m :
       {MeshingMethod::Consensus, MeshingMethod::Tiled, MeshingMethod::Bpa}) {
    SCOPED_TRACE(toString(m));
    PipelineOptions o;
    o.method = m;
    o.threads = 2;
    if (m == MeshingMethod::Tiled)
      o.tile_points = 1200;
    expectConcurrentEqualsSequential(
      [&o](const Cloud::Ptr& c) {
        PipelineInput in;
        in.cloud = c;
        in.has_normals = true;
        in.name = "test cloud";
        PipelineResult r;
        MeshingPipeline(o).run(in, r);
        return r.triangles;
      },
      test::evenSphere(2500, 1.f, 0.1f, 3), test::torus(50, 20));
  }
}

/** A sampler class written without cloneSettings() is run in place, one run at a time:
 * no two runs are ever inside its prepare() or samples at once, and the results are
 * still the sequential ones. */
namespace {
class InPlaceSampler : public MeshSampler<pcl::PointNormal>
{
public:
  bool prepare() override
  {
    enter();
    n_ = input_ ? input_->size() : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    leave();
    return n_ >= 3;
  }
  std::size_t getNumberOfSamples() const override { return n_ / 3; }
  void generateSample(std::size_t i, Triangles& out) const override
  {
    out.assign(1, Triangle{static_cast<VertexIndex>(3 * i),
                           static_cast<VertexIndex>(3 * i + 1),
                           static_cast<VertexIndex>(3 * i + 2)});
  }
  std::string getClassName() const override { return "InPlaceSampler"; }

  std::atomic<int> inside{0}, most{0};

private:
  void enter()
  {
    const int now = ++inside;
    int m = most.load();
    while (now > m && !most.compare_exchange_weak(m, now)) {
    }
  }
  void leave() { --inside; }
  std::size_t n_ = 0;
};
} // namespace

TEST(ConcurrentUse, SamplerWithoutCloneSettingsRunsOneAtATime)
{
  auto s = std::make_shared<InPlaceSampler>();
  EXPECT_FALSE(s->cloneSettings());
  const Cloud::Ptr a = test::evenSphere(300), b = test::evenSphere(600);
  auto votes = [&s](const Cloud::Ptr& c) {
    TriangleVotes v;
    EXPECT_TRUE(s->voteOn(c, nullptr, v, 2));
    return v.getNumberOfSamples();
  };
  const std::size_t va = votes(a), vb = votes(b);
  EXPECT_EQ(va, 100u);
  EXPECT_EQ(vb, 200u);
  std::size_t ca = 0, cb = 0;
  std::thread ta([&] {
    for (int i = 0; i < 5; ++i)
      ca += votes(a);
  });
  std::thread tb([&] {
    for (int i = 0; i < 5; ++i)
      cb += votes(b);
  });
  ta.join();
  tb.join();
  EXPECT_EQ(ca, 5 * va);
  EXPECT_EQ(cb, 5 * vb);
  EXPECT_EQ(s->most.load(), 1);
}

/** A sampler with cloneSettings(): a run that finds the object busy does not wait but
 * runs on a copy, so two runs overlap (both inside prepare() at once), each with its own
 * state, and their votes are still their own. */
namespace {
std::atomic<int> g_inside{0}, g_most{0};
class CopyingSampler : public MeshSampler<pcl::PointNormal>
{
public:
  bool prepare() override
  {
    const int now = ++g_inside;
    int m = g_most.load();
    while (now > m && !g_most.compare_exchange_weak(m, now)) {
    }
    run_->n = input_ ? input_->size() : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(200)); // let the other start
    --g_inside;
    return run_->n >= 3;
  }
  std::size_t getNumberOfSamples() const override { return run_->n / 3; }
  void generateSample(std::size_t i, Triangles& out) const override
  {
    out.assign(1, Triangle{static_cast<VertexIndex>(3 * i),
                           static_cast<VertexIndex>(3 * i + 1),
                           static_cast<VertexIndex>(3 * i + 2)});
  }
  std::string getClassName() const override { return "CopyingSampler"; }
  Ptr cloneSettings() const override { return copySettings(*this); }

private:
  struct Run
  {
    std::size_t n = 0;
  };
  SamplerRunState<Run> run_;
};
} // namespace

TEST(ConcurrentUse, SamplerWithCloneSettingsRunsConcurrentlyOnACopy)
{
  auto s = std::make_shared<CopyingSampler>();
  const Cloud::Ptr a = test::evenSphere(300), b = test::evenSphere(600);
  TriangleVotes va, vb;
  std::thread ta([&] { EXPECT_TRUE(s->voteOn(a, nullptr, va, 1)); });
  std::thread tb([&] { EXPECT_TRUE(s->voteOn(b, nullptr, vb, 1)); });
  ta.join();
  tb.join();
  EXPECT_EQ(g_most.load(), 2); // overlapped: the second did not wait for the first
  EXPECT_EQ(va.getNumberOfSamples(), 100u);
  EXPECT_EQ(vb.getNumberOfSamples(), 200u);
  // The object holds the state of the run that found it free.
  EXPECT_TRUE(s->getInputCloud() == a || s->getInputCloud() == b);
  EXPECT_EQ(s->getNumberOfSamples(), s->getInputCloud()->size() / 3);
}

/** cloneSettings() copies every setting and no run state. */
TEST(ConcurrentUse, CloneSettingsCopiesSettingsNotState)
{
  const Cloud::Ptr c = test::evenSphere(2000);
  BallPivotingSampler<pcl::PointNormal> bpa;
  bpa.setRadii({0.09, 0.12});
  bpa.setInputCloud(c);
  ASSERT_TRUE(bpa.prepare());
  const auto copy = bpa.cloneSettings();
  ASSERT_TRUE(copy);
  EXPECT_FALSE(copy->getInputCloud());       // input and indices belong to a run
  EXPECT_EQ(copy->getNumberOfSamples(), 0u); // the prepared index was not copied
  copy->setInputCloud(c);
  ASSERT_TRUE(copy->prepare());
  auto& b = static_cast<BallPivotingSampler<pcl::PointNormal>&>(*copy);
  EXPECT_EQ(b.getSampleRadii(), bpa.getSampleRadii());
  Triangles t0, t1;
  bpa.generateSample(1, t0);
  b.generateSample(1, t1);
  EXPECT_EQ(t0, t1);

  TangentDelaunaySampler<pcl::PointNormal> tsd;
  tsd.setK(40);
  tsd.setSeedStride(7);
  const auto tcopy = tsd.cloneSettings();
  auto& t = static_cast<TangentDelaunaySampler<pcl::PointNormal>&>(*tcopy);
  EXPECT_EQ(t.getK(), 40u);
  EXPECT_EQ(t.getSeedStride(), 7u);
}
