/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/denoise.h"
#include "pipeline/mls_projection.h"

#include "cloud_generators.h"

#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;

/** Positions agree with PCL's to this fraction of the radius (float rounding of sums
 * taken in another order: observed ≤ 3e-6 on the 362k scans, 0 here). */
constexpr double kPositionTolerance = 1e-5;
/** Normals agree to this angle, degrees. */
constexpr double kAngleTolerance = 1e-3;

/** A sphere of radius 1 with Gaussian noise along the normal (σ = 0.3 × spacing), plus
 * the fallbacks: a lone point and a pair (fewer than 3 neighbours: kept) and a cluster
 * of 4 (3–5 neighbours: projected onto their plane). */
Cloud::Ptr
noisySphereWithStrays(std::size_t n, std::uint32_t seed)
{
  Cloud::Ptr cloud = test::evenSphere(n, 1.f, 0.f, seed);
  const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3 * spacing);
  for (auto& p : *cloud)
    p.getVector3fMap() += static_cast<float>(noise(rng)) * p.getNormalVector3fMap();
  cloud->push_back(test::makePoint(-5.f, -5.f, -5.f, 0.f, 0.f, 1.f));
  cloud->push_back(test::makePoint(5.f, -5.f, 5.f, 0.f, 0.f, 1.f));
  cloud->push_back(test::makePoint(5.f, -5.f, 5.001f, 0.f, 0.f, 1.f));
  const float s = static_cast<float>(0.3 * spacing);
  cloud->push_back(test::makePoint(5.f, 5.f, 5.f, 0.f, 0.f, 1.f));
  cloud->push_back(test::makePoint(5.f + s, 5.f, 5.f + 0.1f * s, 0.f, 0.f, 1.f));
  cloud->push_back(test::makePoint(5.f, 5.f + s, 5.f - 0.2f * s, 0.f, 0.f, 1.f));
  cloud->push_back(test::makePoint(5.f + s, 5.f + s, 5.f + 0.3f * s, 0.f, 0.f, 1.f));
  return cloud;
}

/** An open noisy height field (boundary points have one-sided neighbourhoods). */
Cloud::Ptr
noisyPatch(std::uint32_t seed)
{
  Cloud::Ptr cloud = test::openPatch(1.f, 0.02f, 0.08f, 0.3f, seed);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.006);
  for (auto& p : *cloud)
    p.z += static_cast<float>(noise(rng));
  return cloud;
}

/** pcl::MovingLeastSquares as projectMovingLeastSquares used it (order 2, SIMPLE,
 * normals, one thread), in input order; points PCL drops keep their input values. */
Cloud
pclProjection(const Cloud::Ptr& cloud, double radius, int order)
{
  pcl::MovingLeastSquares<pcl::PointNormal, pcl::PointNormal> mls;
  mls.setInputCloud(cloud);
  mls.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(
    new pcl::search::KdTree<pcl::PointNormal>(false)));
  mls.setSearchRadius(radius);
  mls.setPolynomialOrder(order);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(1);
  Cloud projected;
  mls.process(projected);
  Cloud out = *cloud;
  const auto& corr = mls.getCorrespondingIndices()->indices;
  EXPECT_EQ(corr.size(), projected.size());
  for (std::size_t j = 0; j < projected.size(); ++j) {
    auto& q = out[static_cast<std::size_t>(corr[j])];
    q.getVector3fMap() = projected[j].getVector3fMap();
    q.getNormalVector3fMap() = projected[j].getNormalVector3fMap();
  }
  return out;
}

struct Deviation
{
  double position = 0.0; ///< max |a − b| / radius
  double angle = 0.0;    ///< max normal angle, degrees, up to sign
};

Deviation
maxDeviation(const Cloud& a, const Cloud& b, double radius)
{
  Deviation d;
  EXPECT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    d.position = std::max(
      d.position,
      (a[i].getVector3fMap() - b[i].getVector3fMap()).cast<double>().norm() / radius);
    const Eigen::Vector3d na = a[i].getNormalVector3fMap().cast<double>().normalized();
    const Eigen::Vector3d nb = b[i].getNormalVector3fMap().cast<double>().normalized();
    d.angle = std::max(d.angle, std::atan2(na.cross(nb).norm(), std::abs(na.dot(nb)))
                                  * 180.0 / M_PI);
  }
  return d;
}

Cloud
ours(const Cloud& cloud, double radius, unsigned threads, std::vector<MlsFit>* fits,
     bool orient = false)
{
  MlsProjection mls;
  mls.setSearchRadius(radius);
  mls.setNumberOfThreads(threads);
  mls.setOrientLikeInput(orient);
  Cloud out;
  EXPECT_TRUE(mls.project(cloud, out, fits));
  return out;
}

TEST(MlsProjection, MatchesPclOnNoisySphereWithFallbacks)
{
  const Cloud::Ptr cloud = noisySphereWithStrays(20000, 11);
  const double radius = 2.5 * medianNeighbourSpacing(*cloud);
  ASSERT_GT(radius, 0.0);
  std::vector<MlsFit> fits;
  const Cloud mine = ours(*cloud, radius, 2, &fits);
  const Cloud reference = pclProjection(cloud, radius, 2);
  const Deviation d = maxDeviation(mine, reference, radius);
  EXPECT_LT(d.position, kPositionTolerance);
  EXPECT_LT(d.angle, kAngleTolerance);
  // The strays: lone point and pair kept as they were, the 4-cluster on its plane.
  const std::size_t n = cloud->size();
  for (std::size_t i = n - 7; i < n - 4; ++i) {
    EXPECT_EQ(fits[i], MlsFit::kept);
    EXPECT_EQ(0, std::memcmp(&mine[i], &(*cloud)[i], sizeof(pcl::PointNormal)));
  }
  for (std::size_t i = n - 4; i < n; ++i)
    EXPECT_EQ(fits[i], MlsFit::plane);
  EXPECT_EQ(std::count(fits.begin(), fits.end(), MlsFit::polynomial),
            static_cast<std::ptrdiff_t>(n - 7));
  // The projection removes most of the noise: mean | |p| − 1 | drops.
  double before = 0.0, after = 0.0;
  for (std::size_t i = 0; i < n - 7; ++i) {
    before += std::abs((*cloud)[i].getVector3fMap().norm() - 1.0);
    after += std::abs(mine[i].getVector3fMap().norm() - 1.0);
  }
  EXPECT_LT(after, 0.5 * before);
}

TEST(MlsProjection, MatchesPclOnNoisyOpenPatch)
{
  const Cloud::Ptr cloud = noisyPatch(5);
  const double radius = 2.5 * medianNeighbourSpacing(*cloud);
  const Cloud mine = ours(*cloud, radius, 2, nullptr);
  const Deviation d = maxDeviation(mine, pclProjection(cloud, radius, 2), radius);
  EXPECT_LT(d.position, kPositionTolerance);
  EXPECT_LT(d.angle, kAngleTolerance);
}

// The tolerances above are tight enough to catch a wrong polynomial order or a wrong
// weight: each such variant of PCL's own computation is far outside them.
TEST(MlsProjection, ToleranceSeparatesWrongOrderAndWeight)
{
  const Cloud::Ptr cloud = noisyPatch(5);
  const double radius = 2.5 * medianNeighbourSpacing(*cloud);
  const Cloud order2 = pclProjection(cloud, radius, 2);
  const Deviation order1 = maxDeviation(pclProjection(cloud, radius, 1), order2, radius);
  EXPECT_GT(order1.position, 100.0 * kPositionTolerance);
  EXPECT_GT(order1.angle, 100.0 * kAngleTolerance);
  // PCL's fit with uniform weights, and with a Gaussian of the wrong width (r²/2 instead
  // of r²), on every 10th point.
  pcl::search::KdTree<pcl::PointNormal> tree(false);
  tree.setInputCloud(cloud);
  pcl::Indices idx;
  std::vector<float> d2;
  const double r2 = radius * radius;
  const std::function<double(double)> weights[2]
    = {[](double) { return 1.0; }, [r2](double sq) { return std::exp(-2.0 * sq / r2); }};
  double deviation[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < cloud->size(); i += 10) {
    tree.radiusSearch(static_cast<pcl::index_t>(i), radius, idx, d2);
    for (int variant = 0; variant < 2; ++variant) {
      pcl::MLSResult r;
      r.computeMLSSurface(*cloud, static_cast<pcl::index_t>(i), idx, radius, 2,
                          weights[variant]);
      const auto proj = r.projectQueryPoint(pcl::MLSResult::SIMPLE, 6);
      deviation[variant] = std::max(
        deviation[variant],
        (proj.point - order2[i].getVector3fMap().cast<double>()).norm() / radius);
    }
  }
  EXPECT_GT(deviation[0], 100.0 * kPositionTolerance);
  EXPECT_GT(deviation[1], 100.0 * kPositionTolerance);
}

TEST(MlsProjection, ThreadCountDoesNotChangeTheOutput)
{
  const Cloud::Ptr cloud = noisySphereWithStrays(30000, 3);
  const double radius = 2.5 * medianNeighbourSpacing(*cloud);
  std::vector<MlsFit> f1, f2, f3;
  const Cloud one = ours(*cloud, radius, 1, &f1, true);
  const Cloud two = ours(*cloud, radius, 2, &f2, true);
  const Cloud three = ours(*cloud, radius, 3, &f3, true);
  ASSERT_EQ(one.size(), cloud->size());
  EXPECT_EQ(0,
            std::memcmp(one.data(), two.data(), one.size() * sizeof(pcl::PointNormal)));
  EXPECT_EQ(0,
            std::memcmp(one.data(), three.data(), one.size() * sizeof(pcl::PointNormal)));
  EXPECT_EQ(f1, f2);
  EXPECT_EQ(f1, f3);
}

TEST(MlsProjection, NormalsAreUnitAndOrientedLikeTheInput)
{
  Cloud::Ptr cloud = noisyPatch(9);
  // Half the input normals point down: each output normal follows its own input's side.
  for (std::size_t i = 0; i < cloud->size(); i += 2)
    (*cloud)[i].getNormalVector3fMap() *= -1.f;
  const double radius = 2.5 * medianNeighbourSpacing(*cloud);
  const Cloud out = ours(*cloud, radius, 2, nullptr, true);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Eigen::Vector3f n = out[i].getNormalVector3fMap();
    EXPECT_NEAR(n.norm(), 1.f, 1e-5f);
    EXPECT_GT(n.dot((*cloud)[i].getNormalVector3fMap()), 0.5f) << i;
  }
}

TEST(MlsProjection, NonFinitePointsAreKeptAndNeverNeighbours)
{
  const Cloud::Ptr clean = noisyPatch(4);
  const double radius = 2.5 * medianNeighbourSpacing(*clean);
  Cloud dirty;
  pcl::PointNormal bad = (*clean)[0];
  bad.x = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t i = 0; i < clean->size(); ++i) {
    dirty.push_back((*clean)[i]);
    if (i % 100 == 0)
      dirty.push_back(bad);
  }
  dirty.is_dense = false;
  std::vector<MlsFit> fits;
  const Cloud a = ours(*clean, radius, 2, nullptr);
  const Cloud b = ours(dirty, radius, 2, &fits);
  std::size_t j = 0;
  for (std::size_t i = 0; i < clean->size(); ++i, ++j) {
    EXPECT_EQ(0, std::memcmp(&a[i], &b[j], sizeof(pcl::PointNormal))) << i;
    if (i % 100 == 0) {
      ++j;
      EXPECT_EQ(fits[j], MlsFit::kept);
      EXPECT_TRUE(std::isnan(b[j].x));
    }
  }
}

TEST(MlsProjection, ErrorPaths)
{
  MlsProjection mls;
  Cloud out;
  out.push_back(test::makePoint(0.f, 0.f, 0.f, 0.f, 0.f, 1.f));
  const Cloud::Ptr sphere = noisySphereWithStrays(2000, 1);
  // No radius, radius ≤ 0 or not finite: false, output empty.
  for (const double r : {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
                         std::numeric_limits<double>::infinity()}) {
    mls.setSearchRadius(r);
    EXPECT_FALSE(mls.project(*sphere, out));
    EXPECT_TRUE(out.empty());
    out.push_back((*sphere)[0]);
  }
  // Empty input.
  mls.setSearchRadius(0.1);
  EXPECT_FALSE(mls.project(Cloud(), out));
  EXPECT_TRUE(out.empty());
  // All points at one place: every neighbourhood is degenerate, every point is kept.
  Cloud same;
  for (int i = 0; i < 50; ++i)
    same.push_back(test::makePoint(1.f, 2.f, 3.f, 0.f, 1.f, 0.f));
  std::vector<MlsFit> fits;
  ASSERT_TRUE(mls.project(same, out, &fits));
  ASSERT_EQ(out.size(), same.size());
  EXPECT_EQ(0,
            std::memcmp(out.data(), same.data(), same.size() * sizeof(pcl::PointNormal)));
  EXPECT_EQ(std::count(fits.begin(), fits.end(), MlsFit::kept), 50);
  // In place (input and output the same cloud) gives what a separate output gives.
  Cloud in_place = *sphere;
  const Cloud separate = ours(*sphere, 0.1, 2, nullptr, true);
  mls.setNumberOfThreads(2);
  ASSERT_TRUE(mls.project(in_place, in_place));
  EXPECT_EQ(0, std::memcmp(in_place.data(), separate.data(),
                           separate.size() * sizeof(pcl::PointNormal)));
}

} // namespace
