/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "point_grid.h" // internal header, src/pipeline

#include "cloud_generators.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;

float
squaredDistance(const pcl::PointNormal& p, const Eigen::Array3f& q)
{
  const float dx = p.x - q[0], dy = p.y - q[1], dz = p.z - q[2];
  return dx * dx + dy * dy + dz * dz;
}

/** A noisy sphere with a far outlier (forces coarser cells), a NaN point and an exact
 * duplicate. */
Cloud
testCloud(std::uint32_t seed)
{
  Cloud cloud = *test::evenSphere(3000, 1.f, 0.5f, seed);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.02f);
  for (auto& p : cloud)
    p.getVector3fMap() += noise(rng) * p.getNormalVector3fMap();
  cloud.push_back(test::makePoint(300.f, -200.f, 100.f, 0.f, 0.f, 1.f));
  pcl::PointNormal bad = cloud[0];
  bad.y = std::numeric_limits<float>::quiet_NaN();
  cloud.push_back(bad);
  cloud.push_back(cloud[10]);
  cloud.is_dense = false;
  return cloud;
}

TEST(PointGrid, RadiusSearchFindsExactlyThePointsWithinTheRadius)
{
  const Cloud cloud = testCloud(2);
  for (const double r : {0.01, 0.08, 0.3}) {
    PointGrid grid;
    grid.build(cloud, r);
    EXPECT_EQ(grid.points().size(), cloud.size() - 1); // the NaN point is not indexed
    EXPECT_GE(grid.cellEdge(), r);
    const float r2 = static_cast<float>(r * r);
    std::vector<Eigen::Vector3f> found;
    for (std::size_t i = 0; i < cloud.size(); i += 7) {
      if (!PointGrid::finitePoint(cloud[i]))
        continue;
      const Eigen::Array3f q = cloud[i].getArray3fMap();
      grid.radiusSearch(q, static_cast<float>(r) * 1.00001f, r2, found);
      std::vector<Eigen::Vector3f> expected;
      for (const auto& p : cloud)
        if (PointGrid::finitePoint(p) && squaredDistance(p, q) < r2)
          expected.push_back(p.getVector3fMap());
      const auto less = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
        return std::lexicographical_compare(a.data(), a.data() + 3, b.data(),
                                            b.data() + 3);
      };
      std::sort(found.begin(), found.end(), less);
      std::sort(expected.begin(), expected.end(), less);
      EXPECT_EQ(found, expected) << "point " << i << " radius " << r;
    }
  }
}

TEST(PointGrid, KthSquaredDistanceIsExact)
{
  const Cloud cloud = testCloud(3);
  std::vector<float> heap, all;
  for (const double cell : {0.005, 0.05, 0.5}) {
    PointGrid grid;
    grid.build(cloud, cell);
    for (const unsigned k : {1u, 2u, 7u, 25u})
      for (std::size_t i = 0; i < cloud.size(); i += 11) {
        if (!PointGrid::finitePoint(cloud[i]))
          continue;
        const Eigen::Array3f q = cloud[i].getArray3fMap();
        all.clear();
        for (const auto& p : cloud)
          if (PointGrid::finitePoint(p))
            all.push_back(squaredDistance(p, q));
        std::nth_element(all.begin(), all.begin() + (k - 1), all.end());
        EXPECT_EQ(grid.kthSquaredDistance(q, k, heap), all[k - 1])
          << "point " << i << " k " << k << " cell " << cell;
      }
    // The outlier's neighbours are all far: rings until the grid is covered.
    const Eigen::Array3f far = cloud[3000].getArray3fMap();
    EXPECT_GT(grid.kthSquaredDistance(far, 2, heap), 1e4f);
    EXPECT_EQ(grid.kthSquaredDistance(far, static_cast<unsigned>(cloud.size()), heap),
              -1.f);
  }
}

TEST(PointGrid, EmptyAndDegenerateClouds)
{
  PointGrid grid;
  std::vector<Eigen::Vector3f> found;
  std::vector<float> heap;
  grid.build(Cloud(), 1.0);
  EXPECT_TRUE(grid.points().empty());
  grid.radiusSearch(Eigen::Array3f::Zero(), 1.f, 1.f, found);
  EXPECT_TRUE(found.empty());
  EXPECT_EQ(grid.kthSquaredDistance(Eigen::Array3f::Zero(), 1, heap), -1.f);
  // All at one place: one cell, every point at distance 0.
  Cloud same;
  for (int i = 0; i < 10; ++i)
    same.push_back(test::makePoint(1.f, 1.f, 1.f, 0.f, 0.f, 1.f));
  grid.build(same, 0.1);
  grid.radiusSearch(Eigen::Array3f(1.f, 1.f, 1.f), 0.1f, 0.01f, found);
  EXPECT_EQ(found.size(), 10u);
  EXPECT_EQ(grid.kthSquaredDistance(Eigen::Array3f(1.f, 1.f, 1.f), 10, heap), 0.f);
  EXPECT_EQ(grid.kthSquaredDistance(Eigen::Array3f(1.f, 1.f, 1.f), 11, heap), -1.f);
}

} // namespace
