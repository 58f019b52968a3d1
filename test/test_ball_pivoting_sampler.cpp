/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/ball_pivoting_sampler.h>

#include "../examples/variable_density_cloud.h"
#include "cloud_generators.h"
#include "mesh_checks.h"

#include <gtest/gtest.h>

#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;
using Sampler = BallPivotingSampler<pcl::PointNormal>;

TEST(BallPivotingSampler, DerivedRadiiFollowTheRule)
{
  auto cloud = test::openPatch(1.f, 0.02f, 0.f, 0.f); // exact grid, spacing 0.02
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setNumberOfRadii(5);
  ASSERT_TRUE(sampler.prepare());
  // Stored largest first (the costliest sample is dispatched first).
  std::vector<double> radii = sampler.getSampleRadii();
  ASSERT_EQ(radii.size(), 5u);
  ASSERT_EQ(sampler.getNumberOfSamples(), 5u);
  EXPECT_FALSE(sampler.getScalesWithSpacing()); // even: automatic keeps absolute radii
  EXPECT_LT(sampler.getScaleSpread(), 1.5);
  EXPECT_GT(radii.front(), radii.back());
  std::reverse(radii.begin(), radii.end());
  // 6th-neighbour distance on a grid of spacing s: s√2 inside (4 at s, 4 at s√2), 2s on
  // the border rows, which hold ~8% of the points here (> 1%).
  EXPECT_NEAR(radii.front(), 0.75 * std::sqrt(2.0) * 0.02, 1e-5);
  EXPECT_NEAR(radii.back(), 0.04, 1e-5);
  for (std::size_t i = 1; i < radii.size(); ++i) {
    EXPECT_GT(radii[i], radii[i - 1]);
    // Geometric spacing (default): constant ratio.
    EXPECT_NEAR(radii[i] / radii[i - 1], radii[1] / radii[0], 1e-9);
  }
}

TEST(BallPivotingSampler, SpacingsAreDenserAtSmallRadii)
{
  const auto lin = Sampler::spreadRadii(1.0, 5.0, 5, Sampler::Spacing::linear);
  const auto geo = Sampler::spreadRadii(1.0, 5.0, 5, Sampler::Spacing::geometric);
  const auto quad = Sampler::spreadRadii(1.0, 5.0, 5, Sampler::Spacing::quadratic);
  EXPECT_DOUBLE_EQ(lin[1] - lin[0], lin[4] - lin[3]);
  for (const auto* r : {&lin, &geo, &quad}) {
    EXPECT_DOUBLE_EQ(r->front(), 1.0);
    EXPECT_NEAR(r->back(), 5.0, 1e-12);
  }
  EXPECT_LT(geo[1] - geo[0], geo[4] - geo[3]);
  EXPECT_LT(quad[1] - quad[0], quad[4] - quad[3]);
  EXPECT_EQ(Sampler::spreadRadii(2.0, 3.0, 1, Sampler::Spacing::linear),
            std::vector<double>{2.0});
}

TEST(BallPivotingSampler, ExplicitRadiiAndRange)
{
  auto cloud = test::openPatch(0.5f, 0.02f);
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setRadiusRange(0.02, 0.04);
  sampler.setNumberOfRadii(3);
  sampler.setSpacing(Sampler::Spacing::linear);
  ASSERT_TRUE(sampler.prepare());
  EXPECT_EQ(sampler.getSampleRadii(), (std::vector<double>{0.04, 0.03, 0.02}));
  sampler.setRadii({0.05, 0.025});
  ASSERT_TRUE(sampler.prepare());
  EXPECT_EQ(sampler.getSampleRadii(), (std::vector<double>{0.05, 0.025}));
  // Each sample is exactly a single-radius BallPivoting run.
  Triangles sample, direct;
  sampler.generateSample(1, sample);
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  bpa.setRadius(0.025);
  ASSERT_TRUE(bpa.reconstructTriangles(direct));
  EXPECT_EQ(sample, direct);
  sampler.generateSample(7, sample); // out of range: empty
  EXPECT_TRUE(sample.empty());
}

TEST(BallPivotingSampler, SamplesAreValidMeshes)
{
  auto cloud = test::torus(100, 36);
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setNumberOfRadii(4);
  ASSERT_TRUE(sampler.prepare());
  Triangles sample;
  for (std::size_t i = 0; i < sampler.getNumberOfSamples(); ++i) {
    sampler.generateSample(i, sample);
    ASSERT_FALSE(sample.empty()) << "radius " << sampler.getSampleRadii()[i];
    const auto topo = test::countTopology(sample);
    EXPECT_EQ(topo.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.same_direction_pairs, 0u);
    EXPECT_EQ(topo.nonmanifold_vertices, 0u);
    EXPECT_GE(test::normalAgreement(*cloud, sample), 0.999);
  }
}

TEST(BallPivotingSampler, SameVotesForOneAndTwoThreads)
{
  auto cloud = test::variableDensityStrip(0.015f, 1.f, 0.25f);
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setNumberOfRadii(6);
  TriangleVotes one, two;
  ASSERT_TRUE(sampler.vote(one, 1));
  ASSERT_TRUE(sampler.vote(two, 2));
  EXPECT_EQ(one.getNumberOfSamples(), 6u);
  EXPECT_EQ(two.getNumberOfSamples(), 6u);
  ASSERT_GT(one.size(), 0u);
  const auto a = one.getCandidates(), b = two.getCandidates();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].triangle, b[i].triangle);
    EXPECT_EQ(a[i].votes, b[i].votes);
  }
  // Consecutive radii agree on most triangles: some get several votes.
  EXPECT_GT(one.getMaxVotes(), 1u);
}

TEST(BallPivotingSampler, IndicesAreRespected)
{
  auto cloud = test::openPatch(1.f, 0.02f);
  pcl::IndicesPtr some(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if ((*cloud)[i].y > 0.5f)
      some->push_back(static_cast<int>(i));
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setIndices(some);
  sampler.setNumberOfRadii(2);
  ASSERT_TRUE(sampler.prepare());
  Triangles sample;
  sampler.generateSample(0, sample);
  ASSERT_FALSE(sample.empty());
  for (const Triangle& t : sample)
    for (int k = 0; k < 3; ++k)
      EXPECT_GT((*cloud)[t[k]].y, 0.5f);
}

TEST(BallPivotingSampler, BadInputFailsPrepare)
{
  Sampler sampler;
  EXPECT_FALSE(sampler.prepare()); // no input
  sampler.setInputCloud(Cloud::Ptr(new Cloud));
  EXPECT_FALSE(sampler.prepare()); // empty
  TriangleVotes votes;
  EXPECT_FALSE(sampler.vote(votes, 1));
  EXPECT_EQ(votes.size(), 0u);
  auto cloud = test::openPatch(0.3f, 0.02f);
  sampler.setInputCloud(cloud);
  sampler.setRadii({0.02, std::numeric_limits<double>::quiet_NaN()});
  EXPECT_FALSE(sampler.prepare());
  sampler.setRadii({});
  sampler.setRadiusRange(0.05, 0.01);
  EXPECT_FALSE(sampler.prepare());
  sampler.setRadiusRange(0.0, 0.0);
  sampler.setNumberOfRadii(0);
  EXPECT_FALSE(sampler.prepare());
  sampler.setNumberOfRadii(3);
  sampler.setPercentiles(0.9, 0.1);
  EXPECT_FALSE(sampler.prepare());
  sampler.setPercentiles(0.01, 0.99);
  EXPECT_TRUE(sampler.prepare());
  Cloud::Ptr no_normals(new Cloud(*cloud));
  for (auto& p : *no_normals)
    p.normal_x = p.normal_y = p.normal_z = 0.f;
  sampler.setInputCloud(no_normals);
  EXPECT_FALSE(sampler.prepare());
  EXPECT_EQ(sampler.getNumberOfSamples(), 0u);
}

} // namespace

namespace {

/** Vertices used by any triangle of \a votes, as a fraction of \a n. */
double
voteCoverage(const TriangleVotes& votes, std::size_t n)
{
  std::vector<char> used(n, 0);
  for (const auto& c : votes.getCandidates())
    for (int k = 0; k < 3; ++k)
      used[c.triangle[k]] = 1;
  return static_cast<double>(std::count(used.begin(), used.end(), 1))
         / static_cast<double>(n);
}

} // namespace

TEST(BallPivotingSampler, VariableDensityCloudIsMeshedValidlyAndDeterministically)
{
  // Two halves 100:1 in density (with noise along the normal): the derived radii reach
  // into the sparse half, beyond the dense half's spacing; the spacing cap keeps those
  // balls at 3 spacings there.
  using pcl_consensus::examples::DensityLayout;
  Cloud::Ptr cloud(
    new Cloud(examples::variableDensityCloud(20000, DensityLayout::regions, 0.05)));
  Sampler sampler;
  sampler.setInputCloud(cloud);
  EXPECT_EQ(sampler.getMaxSpacingRatio(), Sampler::kDefaultMaxSpacingRatio);
  sampler.setNumberOfRadii(6);
  TriangleVotes one, two;
  ASSERT_TRUE(sampler.vote(one, 1));
  ASSERT_TRUE(sampler.vote(two, 2));
  const auto a = one.getCandidates(), b = two.getCandidates();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].triangle, b[i].triangle);
    ASSERT_EQ(a[i].votes, b[i].votes);
  }
  EXPECT_EQ(sampler.getOverfullPivots(), 0u);
  const auto& radii = sampler.getSampleRadii();
  // Wider than an even sampling's range (~1.7): it reaches into the sparse half.
  ASSERT_GT(radii.front() / radii.back(), 2.0); // largest first
  for (std::size_t i = 0; i < sampler.getNumberOfSamples(); ++i) {
    Triangles sample;
    sampler.generateSample(i, sample);
    ASSERT_FALSE(sample.empty());
    const auto topo = test::countTopology(sample);
    EXPECT_EQ(topo.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.same_direction_pairs, 0u);
    EXPECT_EQ(topo.nonmanifold_vertices, 0u);
    EXPECT_GE(test::normalAgreement(*cloud, sample), 0.999);
  }
  EXPECT_GT(voteCoverage(one, cloud->size()), 0.98);
}

TEST(BallPivotingSampler, SpacingCapChangesNothingOnEvenInput)
{
  // On an even sampling the derived radii stay within ~1.5 spacings: the cap at 3 never
  // binds, so the samples are those of the plain algorithm.
  auto cloud = test::openPatch(1.f, 0.02f);
  Sampler capped, plain;
  capped.setInputCloud(cloud);
  plain.setInputCloud(cloud);
  plain.setMaxSpacingRatio(0.0);
  capped.setNumberOfRadii(4);
  plain.setNumberOfRadii(4);
  ASSERT_TRUE(capped.prepare());
  ASSERT_TRUE(plain.prepare());
  ASSERT_EQ(capped.getSampleRadii(), plain.getSampleRadii());
  for (std::size_t i = 0; i < 4; ++i) {
    Triangles x, y;
    capped.generateSample(i, x);
    plain.generateSample(i, y);
    ASSERT_FALSE(x.empty());
    EXPECT_EQ(x, y);
  }
}

TEST(BallPivotingSampler, OverfullPivotsAreCounted)
{
  // A radius 12× the spacing with the cap off: the seeds' 2r queries hold > 1,024 points.
  auto cloud = test::openPatch(0.3f, 0.005f);
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setRadii({0.06});
  sampler.setMaxSpacingRatio(0.0);
  TriangleVotes votes;
  ASSERT_TRUE(sampler.vote(votes, 2));
  const std::size_t overfull = sampler.getOverfullPivots();
  EXPECT_GT(overfull, 0u);
  ASSERT_TRUE(
    sampler.vote(votes, 1)); // prepare() resets; the count does not depend on threads
  EXPECT_EQ(sampler.getOverfullPivots(), overfull);
  // With the default cap the same radius stays at 3 spacings: none.
  sampler.setMaxSpacingRatio(Sampler::kDefaultMaxSpacingRatio);
  ASSERT_TRUE(sampler.vote(votes, 2));
  EXPECT_EQ(sampler.getOverfullPivots(), 0u);
  sampler.setMaxSpacingRatio(-1.0);
  EXPECT_FALSE(sampler.prepare());
}

TEST(BallPivotingSampler, ScaledSweepOnVariableDensityIsValidAndDeterministic)
{
  // Spacing 0.005 → 0.05 along the strip: the smoothed spacing spreads far beyond
  // kAutomaticScaleSpread, so the default (automatic) scales every ball with it.
  auto cloud = test::variableDensityStrip(0.005f, 1.f, 0.2f);
  Sampler sampler;
  sampler.setInputCloud(cloud);
  sampler.setNumberOfRadii(5);
  EXPECT_EQ(sampler.getRadiusScaling(), Sampler::RadiusScaling::automatic);
  TriangleVotes one, two;
  ASSERT_TRUE(sampler.vote(one, 1));
  EXPECT_GT(sampler.getScaleSpread(), Sampler::kAutomaticScaleSpread);
  ASSERT_TRUE(sampler.getScalesWithSpacing());
  ASSERT_TRUE(sampler.vote(two, 2));
  const auto a = one.getCandidates(), b = two.getCandidates();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].triangle, b[i].triangle);
    ASSERT_EQ(a[i].votes, b[i].votes);
  }
  EXPECT_EQ(sampler.getOverfullPivots(), 0u);
  // Every sample, even the one of the smallest ball, meshes the whole strip: each part
  // gets a ball sized to its own spacing.
  Sampler absolute;
  absolute.setInputCloud(cloud);
  absolute.setNumberOfRadii(5);
  absolute.setRadiusScaling(Sampler::RadiusScaling::absolute);
  ASSERT_TRUE(absolute.prepare());
  EXPECT_FALSE(absolute.getScalesWithSpacing());
  Triangles smallest_absolute;
  absolute.generateSample(absolute.getNumberOfSamples() - 1, smallest_absolute);
  for (std::size_t i = 0; i < sampler.getNumberOfSamples(); ++i) {
    Triangles sample;
    sampler.generateSample(i, sample);
    const auto topo = test::countTopology(sample);
    EXPECT_EQ(topo.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.same_direction_pairs, 0u);
    EXPECT_EQ(topo.nonmanifold_vertices, 0u);
    EXPECT_GE(test::normalAgreement(*cloud, sample), 0.999);
    TriangleVotes v;
    v.addSample(sample);
    EXPECT_GT(voteCoverage(v, cloud->size()), 0.95) << "sample " << i;
    if (i + 1 == sampler.getNumberOfSamples()) {
      TriangleVotes w;
      w.addSample(smallest_absolute);
      EXPECT_GT(voteCoverage(v, cloud->size()), voteCoverage(w, cloud->size()) + 0.05);
    }
  }
  EXPECT_GT(voteCoverage(one, cloud->size()), 0.98);
  // Explicit radii are cloud units: automatic keeps them absolute.
  sampler.setRadii({0.02});
  ASSERT_TRUE(sampler.prepare());
  EXPECT_FALSE(sampler.getScalesWithSpacing());
  sampler.setRadiusScaling(Sampler::RadiusScaling::local);
  ASSERT_TRUE(sampler.prepare());
  EXPECT_TRUE(sampler.getScalesWithSpacing());
}

TEST(BallPivotingSampler, BunnySweepKeepsAbsoluteRadiiAndItsCoverage)
{
  const std::string dir = PCL_CONSENSUS_TEST_DATA_DIR;
  if (!std::filesystem::is_directory(dir))
    GTEST_SKIP() << "shared test data folder " << dir << " is missing";
  Cloud::Ptr cloud(new Cloud);
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/bunny_34834_normals.ply", *cloud), 0);
  // The bunny is evenly sampled (spread ~1.3): automatic keeps the plain sweep, sample
  // for sample, so its figures are those of the absolute sweep.
  Sampler sampler, absolute;
  sampler.setInputCloud(cloud);
  absolute.setInputCloud(cloud);
  absolute.setRadiusScaling(Sampler::RadiusScaling::absolute);
  TriangleVotes votes;
  ASSERT_TRUE(sampler.vote(votes, 2));
  ASSERT_TRUE(absolute.prepare());
  EXPECT_FALSE(sampler.getScalesWithSpacing());
  EXPECT_LT(sampler.getScaleSpread(), Sampler::kAutomaticScaleSpread);
  ASSERT_EQ(sampler.getSampleRadii(), absolute.getSampleRadii());
  Triangles x, y;
  sampler.generateSample(0, x);
  absolute.generateSample(0, y);
  EXPECT_EQ(x, y);
  EXPECT_GT(voteCoverage(votes, cloud->size()), 0.999);
}
