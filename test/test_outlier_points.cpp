/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * findNonSurfacePoints (src/pipeline/outlier_points.h): a ring of returns and stray
 * points are not surface; a plane, a sphere and a strip two points wide are.
 */
#include "pipeline/outlier_points.h"

#include <gtest/gtest.h>

#include <cmath>

namespace pcl_consensus {
namespace {

TEST(OutlierPoints, RingsAndStrayPointsAreNotSurface)
{
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 60; ++i) // a plane, spacing 0.01
    for (int j = 0; j < 60; ++j)
      points.emplace_back(0.01f * i, 0.01f * j, 0.f);
  for (int i = 0; i < 80; ++i) // a strip two points wide
    for (int j = 0; j < 2; ++j)
      points.emplace_back(0.01f * i, 1.f + 0.01f * j, 0.3f);
  const std::size_t surface = points.size();
  for (int i = 0; i < 400; ++i) { // a 0.12 ring of returns, spacing ~0.0019
    const float a = 2.f * float(M_PI) * i / 400.f;
    points.emplace_back(2.f + 0.12f * std::cos(a), 0.12f * std::sin(a), 1.f);
  }
  points.emplace_back(5.f, 5.f, 5.f); // stray returns
  points.emplace_back(-4.f, 3.f, 2.f);
  std::vector<std::uint8_t> outlier;
  EXPECT_EQ(findNonSurfacePoints(points, 16, 0, outlier), points.size() - surface);
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_EQ(outlier[i], i < surface ? 0 : 1) << i;
  std::vector<Eigen::Vector3f> few(points.begin(), points.begin() + 5);
  EXPECT_EQ(findNonSurfacePoints(few, 16, 0, outlier), 0u);
  EXPECT_EQ(outlier.size(), 5u);
}

} // namespace
} // namespace pcl_consensus
