/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Normal estimation and orientation (normal_orientation.h): MST propagation on a sphere
 * with randomly flipped normals and on a torus, estimation from scratch, viewpoint and
 * reference orientation, several components, invalid normals, error paths.
 */
#include "pipeline/normal_orientation.h"

#include "cloud_generators.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

namespace {

using pcl_consensus::test::Cloud;

/** Fraction of points whose normal points away from \a centre_of(point). */
template <typename Centre>
double
outwardFraction(const Cloud& cloud, Centre centre_of)
{
  std::size_t out = 0;
  for (const pcl::PointNormal& p : cloud) {
    const Eigen::Vector3f d = p.getVector3fMap() - centre_of(p);
    out += d.dot(p.getNormalVector3fMap()) > 0.f ? 1 : 0;
  }
  return static_cast<double>(out) / static_cast<double>(cloud.size());
}

Eigen::Vector3f
origin(const pcl::PointNormal&)
{
  return Eigen::Vector3f::Zero();
}

/** The closest point of the torus's core circle (radius R in the xy plane). */
Eigen::Vector3f
torusCore(const pcl::PointNormal& p, float R)
{
  const Eigen::Vector2f xy(p.x, p.y);
  const Eigen::Vector2f c = xy.normalized() * R;
  return Eigen::Vector3f(c.x(), c.y(), 0.f);
}

void
flipRandomly(Cloud& cloud, std::uint32_t seed)
{
  std::mt19937 rng(seed);
  std::bernoulli_distribution coin(0.5);
  for (pcl::PointNormal& p : cloud)
    if (coin(rng))
      p.getNormalVector3fMap() *= -1.f;
}

void
clearNormals(Cloud& cloud)
{
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (pcl::PointNormal& p : cloud)
    p.normal_x = p.normal_y = p.normal_z = nan;
}

void
expectUnit(const Cloud& cloud)
{
  for (const pcl::PointNormal& p : cloud)
    ASSERT_NEAR(p.getNormalVector3fMap().norm(), 1.f, 1e-5f);
}

TEST(OrientNormalsByPropagation, SphereWithRandomFlips)
{
  Cloud::Ptr cloud = pcl_consensus::test::evenSphere(8000, 1.f, 0.3f);
  flipRandomly(*cloud, 7);
  ASSERT_LT(outwardFraction(*cloud, origin), 0.6);
  pcl_consensus::OrientationStats stats;
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(*cloud, 10, &stats));
  EXPECT_GE(outwardFraction(*cloud, origin), 0.995);
  EXPECT_EQ(stats.components, 1u);
  EXPECT_EQ(stats.skipped, 0u);
  EXPECT_GT(stats.flipped, 3000u);
}

TEST(OrientNormalsByPropagation, EstimatedSphereNormals)
{
  Cloud::Ptr cloud = pcl_consensus::test::evenSphere(6000, 2.f, 0.3f);
  clearNormals(*cloud);
  ASSERT_TRUE(pcl_consensus::estimateNormals(*cloud, 16));
  EXPECT_EQ(pcl_consensus::countInvalidNormals(*cloud), 0u);
  expectUnit(*cloud);
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(*cloud, 10));
  EXPECT_GE(outwardFraction(*cloud, origin), 0.995);
  expectUnit(*cloud);
}

TEST(OrientNormalsByPropagation, EstimatedTorusNormals)
{
  const float R = 1.f;
  Cloud::Ptr cloud = pcl_consensus::test::torus(160, 48, R, 0.35f);
  clearNormals(*cloud);
  ASSERT_TRUE(pcl_consensus::estimateNormals(*cloud, 16));
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(*cloud, 10));
  EXPECT_GE(
    outwardFraction(*cloud, [R](const pcl::PointNormal& p) { return torusCore(p, R); }),
    0.995);
  expectUnit(*cloud);
}

TEST(OrientNormalsByPropagation, TorusWithRandomFlips)
{
  const float R = 1.f;
  Cloud::Ptr cloud = pcl_consensus::test::torus(160, 48, R, 0.35f);
  flipRandomly(*cloud, 11);
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(*cloud, 10));
  EXPECT_GE(
    outwardFraction(*cloud, [R](const pcl::PointNormal& p) { return torusCore(p, R); }),
    0.995);
}

TEST(OrientNormalsByPropagation, EachComponentIsSeededOutward)
{
  // Two spheres far apart: two components of the k-NN graph, each with its own seed.
  Cloud::Ptr a = pcl_consensus::test::evenSphere(3000, 1.f, 0.2f, 1);
  Cloud::Ptr b = pcl_consensus::test::evenSphere(2000, 0.5f, 0.2f, 2);
  for (pcl::PointNormal& p : *b)
    p.x += 10.f;
  Cloud cloud = *a;
  cloud += *b;
  flipRandomly(cloud, 3);
  pcl_consensus::OrientationStats stats;
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(cloud, 8, &stats));
  EXPECT_EQ(stats.components, 2u);
  const auto centre = [](const pcl::PointNormal& p) {
    return p.x > 5.f ? Eigen::Vector3f(10.f, 0.f, 0.f) : Eigen::Vector3f::Zero();
  };
  EXPECT_GE(outwardFraction(cloud, centre), 0.995);
}

TEST(OrientNormalsByPropagation, InvalidNormalsAreSkipped)
{
  Cloud::Ptr cloud = pcl_consensus::test::evenSphere(2000, 1.f, 0.2f);
  flipRandomly(*cloud, 5);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  (*cloud)[10].normal_x = nan;
  (*cloud)[20].getNormalVector3fMap().setZero();
  pcl_consensus::OrientationStats stats;
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(*cloud, 10, &stats));
  EXPECT_EQ(stats.skipped, 2u);
  EXPECT_TRUE(std::isnan((*cloud)[10].normal_x));
  EXPECT_EQ((*cloud)[20].getNormalVector3fMap().norm(), 0.f);
  std::size_t out = 0;
  for (std::size_t i = 0; i < cloud->size(); ++i)
    out += (*cloud)[i].getVector3fMap().dot((*cloud)[i].getNormalVector3fMap()) > 0.f;
  EXPECT_GE(out, 1990u);
}

TEST(OrientNormalsByPropagation, TrivialAndBadInput)
{
  Cloud empty;
  EXPECT_TRUE(pcl_consensus::orientNormalsByPropagation(empty, 10));
  Cloud one;
  one.push_back(pcl_consensus::test::makePoint(0, 0, 0, 0, 0, -1));
  ASSERT_TRUE(pcl_consensus::orientNormalsByPropagation(one, 10));
  EXPECT_GT(one[0].normal_z, 0.f); // a lone seed is made to point up
  Cloud::Ptr cloud = pcl_consensus::test::evenSphere(100);
  const Cloud before = *cloud;
  EXPECT_FALSE(pcl_consensus::orientNormalsByPropagation(*cloud, 0));
  for (std::size_t i = 0; i < cloud->size(); ++i)
    EXPECT_EQ((*cloud)[i].normal_x, before[i].normal_x);
}

TEST(EstimateNormals, ErrorPathsLeaveNormalsAlone)
{
  Cloud two;
  two.push_back(pcl_consensus::test::makePoint(0, 0, 0, 0, 0, 1));
  two.push_back(pcl_consensus::test::makePoint(1, 0, 0, 0, 0, 1));
  EXPECT_FALSE(pcl_consensus::estimateNormals(two, 16));
  EXPECT_EQ(two[0].normal_z, 1.f);
  Cloud::Ptr cloud = pcl_consensus::test::evenSphere(100);
  EXPECT_FALSE(pcl_consensus::estimateNormals(*cloud, 2));
}

TEST(EstimateNormals, DegenerateNeighbourhoodsGiveNaN)
{
  // Collinear points: no plane, so PCL returns NaN normals; they count as invalid.
  Cloud line;
  for (int i = 0; i < 20; ++i)
    line.push_back(
      pcl_consensus::test::makePoint(0.1f * static_cast<float>(i), 0, 0, 0, 0, 1));
  ASSERT_TRUE(pcl_consensus::estimateNormals(line, 5));
  EXPECT_EQ(pcl_consensus::countInvalidNormals(line), line.size());
}

TEST(OrientNormalsTowardViewpoint, RangeImage)
{
  Cloud::Ptr patch = pcl_consensus::test::openPatch(1.f, 0.05f);
  flipRandomly(*patch, 9);
  pcl_consensus::orientNormalsTowardViewpoint(*patch, Eigen::Vector3f(0.5f, 0.5f, 3.f));
  for (const pcl::PointNormal& p : *patch)
    EXPECT_GT(p.normal_z, 0.f);
}

TEST(OrientNormalsLike, FollowsTheReference)
{
  Cloud::Ptr reference = pcl_consensus::test::evenSphere(500);
  Cloud cloud = *reference;
  flipRandomly(cloud, 4);
  const std::size_t flipped = pcl_consensus::orientNormalsLike(cloud, *reference);
  EXPECT_GT(flipped, 100u);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    EXPECT_GT(cloud[i].getNormalVector3fMap().dot((*reference)[i].getNormalVector3fMap()),
              0.f);
  Cloud smaller;
  EXPECT_EQ(pcl_consensus::orientNormalsLike(smaller, *reference), 0u);
}

TEST(NormalizeNormals, UnitLengthAndInvalidCount)
{
  Cloud cloud;
  cloud.push_back(pcl_consensus::test::makePoint(0, 0, 0, 0, 0, 1));
  cloud[0].normal_z = 3.f;
  cloud.push_back(cloud[0]);
  cloud[1].normal_z = 0.f;
  cloud.push_back(cloud[0]);
  cloud[2].normal_y = std::numeric_limits<float>::infinity();
  EXPECT_EQ(pcl_consensus::countInvalidNormals(cloud), 2u);
  EXPECT_EQ(pcl_consensus::normalizeNormals(cloud), 2u);
  EXPECT_FLOAT_EQ(cloud[0].normal_z, 1.f);
  EXPECT_TRUE(std::isnan(cloud[1].normal_x));
  EXPECT_TRUE(std::isnan(cloud[2].normal_x));
}

} // namespace

namespace pcl_consensus {
namespace {

TEST(OrientNormalsTowardViewpoints, EachRangeFacesItsScanner)
{
  // A plane z = 0 seen from above (points 0..49) and from below (50..99).
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (int i = 0; i < 100; ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = Eigen::Vector3f(0.01f * (i % 50), 0.f, 0.f);
    p.getNormalVector3fMap() = Eigen::Vector3f(0.f, 0.f, i % 3 ? 1.f : -1.f);
    cloud.push_back(p);
  }
  std::vector<ScanPosition> scans(2);
  scans[0].position = Eigen::Vector3f(0.f, 0.f, 2.f);
  scans[0].has_range = true;
  scans[0].first = 0;
  scans[0].last = 49;
  scans[1].position = Eigen::Vector3f(0.f, 0.f, -2.f);
  scans[1].has_range = true;
  scans[1].first = 50;
  scans[1].last = 99;
  EXPECT_EQ(orientNormalsTowardViewpoints(cloud, scans), 100u);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(cloud[i].normal_z, i < 50 ? 1.f : -1.f) << i;
  // Without ranges: the position that sees a point most densely (the nearer one here).
  scans[0].has_range = scans[1].has_range = false;
  scans[1].position = Eigen::Vector3f(0.f, 0.f, -0.5f);
  orientNormalsTowardViewpoints(cloud, scans);
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(cloud[i].normal_z, -1.f) << i;
}

TEST(ReadScanPositions, ParsesPositionsAndRangesAndRejectsBadLines)
{
  const std::string path = ::testing::TempDir() + "/scan_positions.txt";
  {
    std::ofstream out(path);
    out << "# positions\n1 2 3\n\n4.5 -5 6 10 20\n";
  }
  std::vector<ScanPosition> scans;
  std::string error;
  ASSERT_TRUE(readScanPositions(path, scans, error)) << error;
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].position, Eigen::Vector3f(1.f, 2.f, 3.f));
  EXPECT_FALSE(scans[0].has_range);
  EXPECT_TRUE(scans[1].has_range);
  EXPECT_EQ(scans[1].first, 10u);
  EXPECT_EQ(scans[1].last, 20u);
  for (const char* bad :
       {"1 2\n", "1 2 3 5\n", "1 2 3 9 4\n", "1 2 3 4 5 6\n", "# none\n"}) {
    {
      std::ofstream out(path);
      out << bad;
    }
    EXPECT_FALSE(readScanPositions(path, scans, error)) << bad;
    EXPECT_NE(error.find(path), std::string::npos) << error;
  }
  EXPECT_FALSE(readScanPositions(path + ".missing", scans, error));
}

TEST(OrientNormalsGlobally, ClosedBoxFacesOutAcrossItsCreases)
{
  // A cube's six faces, half of the normals reversed at random: the 90° creases
  // defeat plain n_i·n_j propagation, the fold agreement and the rays do not.
  pcl::PointCloud<pcl::PointNormal> cloud, truth;
  std::uint32_t state = 7;
  for (int a = 0; a < 3; ++a)
    for (const float side : {-1.f, 1.f})
      for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j) {
          pcl::PointNormal p;
          Eigen::Vector3f v;
          v[a] = side;
          v[(a + 1) % 3] = -1.f + 0.1f * i;
          v[(a + 2) % 3] = -1.f + 0.1f * j;
          p.getVector3fMap() = v;
          Eigen::Vector3f n = Eigen::Vector3f::Zero();
          n[a] = side;
          p.getNormalVector3fMap() = n;
          truth.push_back(p);
          state = state * 1664525u + 1013904223u;
          if (state >> 31)
            p.getNormalVector3fMap() = -n;
          cloud.push_back(p);
        }
  GlobalOrientationStats stats;
  ASSERT_TRUE(orientNormalsGlobally(cloud, {}, &stats));
  EXPECT_EQ(stats.scene, "outside");
  std::size_t right = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    right += cloud[i].getNormalVector3fMap().dot(truth[i].getNormalVector3fMap()) > 0.f;
  EXPECT_EQ(right, cloud.size());
  GlobalOrientationOptions bad;
  bad.k = 0;
  EXPECT_FALSE(orientNormalsGlobally(cloud, bad));
}

} // namespace
} // namespace pcl_consensus
