/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/denoise.h"
#include "pipeline/mls_projection.h"

#include "cloud_generators.h"

#include <pcl/kdtree/kdtree_flann.h>

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstring>
#include <random>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;

Cloud::Ptr
squareGrid(int n, float d)
{
  Cloud::Ptr cloud(new Cloud);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      cloud->push_back(test::makePoint(d * static_cast<float>(i),
                                       d * static_cast<float>(j), 0.f, 0.f, 0.f, 1.f));
  return cloud;
}

TEST(Denoise, MedianNeighbourSpacingOfAGrid)
{
  const Cloud::Ptr grid = squareGrid(40, 0.01f);
  // Interior points: 4 neighbours at d, the next 4 at d·√2.
  EXPECT_NEAR(medianNeighbourSpacing(*grid, 1), 0.01, 1e-6);
  EXPECT_NEAR(medianNeighbourSpacing(*grid, 6), 0.01 * std::sqrt(2.0), 1e-6);
  EXPECT_EQ(medianNeighbourSpacing(Cloud(), 6), 0.0);
  EXPECT_EQ(medianNeighbourSpacing(*grid, 0), 0.0);
}

/** The kd-tree computation medianNeighbourSpacing() had before its grid. */
double
spacingWithKdTree(const Cloud& cloud, unsigned k, std::size_t max_samples)
{
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : cloud)
    xyz->push_back(pcl::PointXYZ(p.x, p.y, p.z));
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  const std::size_t stride = std::max<std::size_t>(1, cloud.size() / max_samples);
  std::vector<float> d, d2;
  pcl::Indices idx;
  for (std::size_t i = 0; i < cloud.size(); i += stride)
    if (tree.nearestKSearch((*xyz)[i], static_cast<int>(k + 1), idx, d2)
        == static_cast<int>(k + 1))
      d.push_back(std::sqrt(d2[k]));
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

TEST(Denoise, MedianNeighbourSpacingEqualsTheKdTreeOne)
{
  Cloud::Ptr sphere = test::evenSphere(30000, 1.f, 0.4f, 8);
  sphere->push_back(test::makePoint(50.f, 0.f, 0.f, 0.f, 0.f, 1.f));  // far outlier
  const Cloud::Ptr patch = test::openPatch(1.f, 0.01f, 0.f, 0.3f, 2); // flat: no volume
  for (const Cloud* cloud : {sphere.get(), patch.get()})
    for (const unsigned k : {1u, 6u, 12u})
      EXPECT_EQ(medianNeighbourSpacing(*cloud, k, 2000),
                spacingWithKdTree(*cloud, k, 2000))
        << cloud->size() << " points, k " << k;
}

TEST(Denoise, ProjectionMovesOrientsAndIgnoresThreads)
{
  Cloud::Ptr cloud = test::evenSphere(20000, 1.f, 0.f, 5);
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.f, 0.005f);
  for (auto& p : *cloud)
    p.getVector3fMap() += noise(rng) * p.getNormalVector3fMap();
  cloud->push_back(test::makePoint(4.f, 4.f, 4.f, 1.f, 0.f, 0.f)); // alone: kept
  const Cloud input = *cloud;
  const double spacing = medianNeighbourSpacing(input);
  Cloud::Ptr one(new Cloud(input)), two(new Cloud(input));
  MlsResult r1, r2;
  ASSERT_TRUE(projectMovingLeastSquares(one, 0.0, 1, r1));
  ASSERT_TRUE(projectMovingLeastSquares(two, 0.0, 2, r2));
  EXPECT_DOUBLE_EQ(r1.radius, 2.5 * spacing);
  EXPECT_EQ(r1.moved, input.size() - 1);
  EXPECT_EQ(r2.moved, r1.moved);
  ASSERT_EQ(one->size(), input.size());
  EXPECT_EQ(
    0, std::memcmp(one->data(), two->data(), input.size() * sizeof(pcl::PointNormal)));
  // Same projection as MlsProjection at that radius; normals unit, on the input's side.
  MlsProjection mls;
  mls.setSearchRadius(r1.radius);
  Cloud direct;
  ASSERT_TRUE(mls.project(input, direct));
  for (std::size_t i = 0; i < input.size(); ++i) {
    EXPECT_EQ((*one)[i].getVector3fMap(), direct[i].getVector3fMap()) << i;
    const Eigen::Vector3f n = (*one)[i].getNormalVector3fMap();
    EXPECT_NEAR(n.norm(), 1.f, 1e-6f);
    EXPECT_GT(n.dot(input[i].getNormalVector3fMap()), 0.5f) << i;
  }
  EXPECT_EQ(0, std::memcmp(&one->back(), &input.back(), sizeof(pcl::PointNormal)));
  // A given radius is used as given.
  Cloud::Ptr given(new Cloud(input));
  ASSERT_TRUE(projectMovingLeastSquares(given, 0.03, 2, r1));
  EXPECT_EQ(r1.radius, 0.03);
}

TEST(Denoise, ProjectionFailsWithoutARadiusAndLeavesTheCloud)
{
  MlsResult result;
  // Empty cloud, derived or given radius.
  Cloud::Ptr empty(new Cloud);
  const Cloud* before = empty.get();
  EXPECT_FALSE(projectMovingLeastSquares(empty, 0.0, 2, result));
  EXPECT_FALSE(projectMovingLeastSquares(empty, 0.1, 2, result));
  EXPECT_EQ(empty.get(), before);
  EXPECT_TRUE(empty->empty());
  // All points at one place: no spacing, so no radius.
  Cloud::Ptr same(new Cloud);
  for (int i = 0; i < 30; ++i)
    same->push_back(test::makePoint(1.f, 1.f, 1.f, 0.f, 0.f, 1.f));
  const Cloud copy = *same;
  EXPECT_FALSE(projectMovingLeastSquares(same, -1.0, 2, result));
  ASSERT_EQ(same->size(), copy.size());
  EXPECT_EQ(
    0, std::memcmp(same->data(), copy.data(), copy.size() * sizeof(pcl::PointNormal)));
  // With a radius given they are all kept (degenerate neighbourhoods), none moved.
  ASSERT_TRUE(projectMovingLeastSquares(same, 0.5, 2, result));
  EXPECT_EQ(result.moved, 0u);
  EXPECT_EQ(
    0, std::memcmp(same->data(), copy.data(), copy.size() * sizeof(pcl::PointNormal)));
}

} // namespace
