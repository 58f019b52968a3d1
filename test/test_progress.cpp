/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * RunControl (progress.h): progress sequences, cancellation from another thread at
 * random points of every method.
 */
#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/pipeline.h>
#include <pcl_consensus/progress.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include "cloud_generators.h"

#include <pcl/console/print.h>

#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <map>
#include <random>
#include <thread>

using namespace pcl_consensus;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

namespace {

PipelineInput
inputOf(const Cloud::Ptr& cloud)
{
  PipelineInput in;
  in.cloud = cloud;
  in.has_normals = true;
  in.name = "test cloud";
  return in;
}

PipelineOptions
optionsFor(MeshingMethod method, unsigned threads)
{
  PipelineOptions o;
  o.method = method;
  o.threads = threads;
  if (method == MeshingMethod::Tiled)
    o.tile_points = 2500;
  return o;
}

/** Per stage (by stage_index): the events are monotone, end at total, and the stages
 * come in order with one first event (done 0) each. */
void
expectWellFormed(const std::vector<ProgressEvent>& events, std::size_t stage_count)
{
  ASSERT_FALSE(events.empty());
  std::map<std::size_t, std::vector<ProgressEvent>> by_stage;
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].stage_count, stage_count);
    EXPECT_LE(events[i].done, events[i].total) << events[i].stage;
    if (i > 0) {
      EXPECT_GE(events[i].stage_index, events[i - 1].stage_index);
    }
    by_stage[events[i].stage_index].push_back(events[i]);
  }
  EXPECT_EQ(by_stage.size(), stage_count);
  for (const auto& s : by_stage) {
    const std::vector<ProgressEvent>& ev = s.second;
    EXPECT_EQ(ev.front().done, 0u) << ev.front().stage;
    EXPECT_EQ(ev.back().done, ev.back().total) << ev.back().stage;
    for (std::size_t i = 1; i < ev.size(); ++i) {
      EXPECT_EQ(ev[i].stage, ev[0].stage);
      EXPECT_GE(ev[i].done, ev[i - 1].done) << ev[i].stage << " event " << i;
      EXPECT_GE(ev[i].total, ev[i - 1].total) << ev[i].stage;
    }
  }
}

std::vector<std::string>
stageNames(const std::vector<ProgressEvent>& events)
{
  std::vector<std::string> names;
  for (const ProgressEvent& e : events)
    if (names.empty() || names.back() != e.stage)
      names.push_back(e.stage);
  return names;
}

} // namespace

TEST(RunControl, StopIsSharedWithChildrenAndTheFlag)
{
  RunControl c;
  EXPECT_FALSE(c.stopRequested());
  RunControl::Ptr child = c.child();
  child->requestStop();
  EXPECT_TRUE(c.stopRequested());
  c.reset();
  EXPECT_FALSE(child->stopRequested());
  std::atomic<bool> flag{false};
  c.setStopFlag(&flag);
  EXPECT_FALSE(c.stopRequested());
  flag = true;
  EXPECT_TRUE(c.stopRequested());
  EXPECT_FALSE(stopRequested(nullptr));
  // An empty stage is done at once.
  std::vector<ProgressEvent> ev;
  c.setProgressCallback([&ev](const ProgressEvent& e) { ev.push_back(e); });
  c.progress("x", 0, 0);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].done, ev[0].total);
}

TEST(RunControl, PipelineProgressIsWellFormedAndSameStagesForOneAndTwoThreads)
{
  const Cloud::Ptr cloud = test::evenSphere(6000);
  for (MeshingMethod m :
       {MeshingMethod::Consensus, MeshingMethod::Bpa, MeshingMethod::Tiled}) {
    std::vector<std::vector<std::string>> names;
    for (unsigned threads : {1u, 2u}) {
      MeshingPipeline p(optionsFor(m, threads));
      std::vector<ProgressEvent> events;
      p.setProgressCallback([&events](const ProgressEvent& e) { events.push_back(e); });
      PipelineResult r;
      ASSERT_TRUE(p.run(inputOf(cloud), r)) << r.error;
      SCOPED_TRACE(toString(m));
      expectWellFormed(events, p.stageCount(inputOf(cloud)));
      names.push_back(stageNames(events));
    }
    EXPECT_EQ(names[0], names[1]);
  }
}

TEST(RunControl, SamplingAndExtractionReportInsideTheStage)
{
  MeshingPipeline p(optionsFor(MeshingMethod::Consensus, 2));
  std::map<std::string, std::size_t> steps, totals;
  p.setProgressCallback([&](const ProgressEvent& e) {
    steps[e.stage] += e.done > 0 && e.done < e.total;
    totals[e.stage] = e.total;
  });
  PipelineResult r;
  ASSERT_TRUE(p.run(inputOf(test::evenSphere(10000)), r)) << r.error;
  // One event per sample between the first and the last; extraction every 4096 steps.
  EXPECT_GT(totals["sampling"], 1u);
  EXPECT_EQ(steps["sampling"], totals["sampling"] - 1);
  EXPECT_EQ(totals["extraction"], 2u * 10000u); // faces of a closed mesh over 10000
  EXPECT_GT(steps["extraction"], 0u);
  // Two samplers: the second's samples continue the first's count.
  PipelineOptions both = optionsFor(MeshingMethod::Consensus, 2);
  both.sampler = SamplerKind::Both;
  MeshingPipeline pb(both);
  std::vector<ProgressEvent> events;
  pb.setProgressCallback([&events](const ProgressEvent& e) { events.push_back(e); });
  ASSERT_TRUE(pb.run(inputOf(test::evenSphere(3000)), r)) << r.error;
  expectWellFormed(events, pb.stageCount(inputOf(test::evenSphere(3000))));
}

TEST(RunControl, StopBeforeTheRunCancelsIt)
{
  MeshingPipeline p(optionsFor(MeshingMethod::Consensus, 2));
  p.requestStop();
  PipelineResult r;
  EXPECT_FALSE(p.run(inputOf(test::evenSphere(2000)), r));
  EXPECT_EQ(r.status, PipelineStatus::Cancelled);
  EXPECT_EQ(r.error, "cancelled");
  EXPECT_TRUE(r.triangles.empty());
  p.getRunControl()->reset();
  EXPECT_TRUE(p.run(inputOf(test::evenSphere(2000)), r)) << r.error;
}

/** Cancels from another thread after a random delay within a run's duration: the
 * result is either the complete reference (the stop came after the last poll) or
 * nothing; the cancelled share and the stop-to-return latency are printed. */
TEST(RunControl, CancelAtRandomPointsOfEveryMethodGivesNothingOrEverything)
{
  pcl::console::VERBOSITY_LEVEL saved = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  const Cloud::Ptr cloud = test::evenSphere(12000, 1.f, 0.2f, 7);
  std::mt19937 rng(17);
  for (MeshingMethod m :
       {MeshingMethod::Consensus, MeshingMethod::Bpa, MeshingMethod::Tiled}) {
    SCOPED_TRACE(toString(m));
    MeshingPipeline p(optionsFor(m, 2));
    p.setReportLevel(ReportLevel::None);
    PipelineResult ref;
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(p.run(inputOf(cloud), ref)) << ref.error;
    const double run_ms
      = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
          .count();
    std::size_t cancelled = 0;
    double worst_ms = 0.0;
    const int trials = 5;
    for (int k = 0; k < trials; ++k) {
      p.getRunControl()->reset();
      const double delay = std::uniform_real_distribution<double>(0.0, 0.9 * run_ms)(rng);
      std::chrono::steady_clock::time_point stop_at;
      std::thread stopper([&p, delay, &stop_at] {
        std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay));
        stop_at = std::chrono::steady_clock::now();
        p.requestStop();
      });
      PipelineResult r;
      const bool ok = p.run(inputOf(cloud), r);
      const auto returned = std::chrono::steady_clock::now();
      stopper.join();
      if (ok) {
        EXPECT_EQ(r.triangles, ref.triangles);
        continue;
      }
      ++cancelled;
      EXPECT_EQ(r.status, PipelineStatus::Cancelled) << r.error;
      EXPECT_EQ(r.error, "cancelled");
      EXPECT_TRUE(r.triangles.empty());
      EXPECT_TRUE(r.scores.empty());
      worst_ms = std::max(
        worst_ms, std::chrono::duration<double, std::milli>(returned - stop_at).count());
    }
    std::cout << "[ figure   ] " << toString(m) << ": run " << run_ms << " ms, "
              << cancelled << " of " << trials << " cancelled, worst stop-to-return "
              << worst_ms << " ms\n";
  }
  pcl::console::setVerbosityLevel(saved);
}

/** The classes themselves (not through the pipeline) stop with an empty result. */
TEST(RunControl, ClassesStoppedGiveEmptyResults)
{
  pcl::console::VERBOSITY_LEVEL saved = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  const Cloud::Ptr cloud = test::evenSphere(4000);
  auto control = std::make_shared<RunControl>();
  control->requestStop();
  std::vector<pcl::Vertices> polygons;
  Cloud points;
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setInputCloud(cloud);
  cr.setRunControl(control);
  cr.reconstruct(points, polygons);
  EXPECT_TRUE(polygons.empty());
  EXPECT_TRUE(cr.getTriangles().empty());
  TiledConsensusReconstruction<pcl::PointNormal> tiled;
  tiled.setInputCloud(cloud);
  tiled.setTargetPointsPerCell(1000);
  tiled.setRunControl(control);
  tiled.reconstruct(points, polygons);
  EXPECT_TRUE(polygons.empty());
  EXPECT_TRUE(tiled.getTriangles().empty());
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  bpa.setRadius(0.1);
  bpa.setRunControl(control);
  Triangles t;
  EXPECT_FALSE(bpa.reconstructTriangles(t));
  EXPECT_TRUE(t.empty());
  // The extractor alone: stopped before its first 4096 steps end.
  ConsensusReconstruction<pcl::PointNormal> ref;
  ref.setInputCloud(cloud);
  ref.reconstruct(points, polygons);
  ConsensusExtractor ex;
  ex.setRunControl(control);
  Triangles out;
  std::vector<float> scores;
  ASSERT_GT(ref.getVotes().size(), 4096u);
  EXPECT_FALSE(ex.extract(ref.getVotes(), out, scores));
  EXPECT_TRUE(out.empty());
  pcl::console::setVerbosityLevel(saved);
}

// Concurrent use of every class (issue 17 item 4): test_concurrent_use.cpp.
