/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/outlier_points.h"

#include <pcl_consensus/neighbour_graph.h>
#include <pcl_consensus/parallel.h>

#include <Eigen/Eigenvalues>

#include <algorithm>

namespace pcl_consensus {

std::size_t
findNonSurfacePoints(const std::vector<Eigen::Vector3f>& points, unsigned k,
                     unsigned threads, std::vector<std::uint8_t>& outlier)
{
  outlier.assign(points.size(), 0);
  if (k == 0 || points.size() <= k)
    return 0;
  NeighbourGraph graph;
  if (!graph.build(points, k, threads))
    return 0;
  const auto n = static_cast<std::int64_t>(points.size());
  std::vector<float> spread(points.size(), 0.f);
  const int nt = threadCount(threads, points.size());
#pragma omp parallel for schedule(static) num_threads(nt)
  for (std::int64_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::uint32_t>(i);
    const std::size_t degree = graph.degree(u);
    if (degree == 0) {
      outlier[i] = 1;
      continue;
    }
    Eigen::Vector3d mean = points[i].cast<double>();
    for (const std::uint32_t* j = graph.begin(u); j != graph.end(u); ++j)
      mean += points[*j].cast<double>();
    mean /= static_cast<double>(degree + 1);
    Eigen::Matrix3d cov
      = (points[i].cast<double>() - mean) * (points[i].cast<double>() - mean).transpose();
    double sum = 0.0;
    for (std::size_t e = 0; e < degree; ++e) {
      const Eigen::Vector3d d = points[*(graph.begin(u) + e)].cast<double>() - mean;
      cov += d * d.transpose();
      sum += graph.lengths(u)[e];
    }
    spread[i] = static_cast<float>(sum / static_cast<double>(degree));
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov, Eigen::EigenvaluesOnly);
    const Eigen::Vector3d l = eig.eigenvalues(); // ascending
    if (l[2] > 0.0 && l[1] < 0.005 * l[2])
      outlier[i] = 1;
  }
  std::vector<float> sorted(spread);
  const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  const float limit = 10.f * *mid;
  std::size_t count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (*mid > 0.f && spread[i] > limit)
      outlier[i] = 1;
    count += outlier[i];
  }
  return count;
}

} // namespace pcl_consensus
