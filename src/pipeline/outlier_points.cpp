/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/outlier_points.h"

#include "core/parallel.h"
#include "samplers/neighbour_graph.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <vector>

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
#pragma omp parallel num_threads(nt)
  {
    std::vector<float> lengths; // one buffer per thread
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      const auto u = static_cast<std::uint32_t>(i);
      const std::size_t degree = graph.degree(u);
      if (degree == 0) {
        outlier[i] = 1;
        continue;
      }
      // Robust to the long edges symmetrisation adds toward stray points: the point's
      // own median edge is its spread, and only edges within 3x it shape the covariance.
      lengths.assign(graph.lengths(u), graph.lengths(u) + degree);
      std::nth_element(lengths.begin(), lengths.begin() + degree / 2, lengths.end());
      const float median = lengths[degree / 2];
      spread[i] = median;
      Eigen::Vector3d mean = points[i].cast<double>();
      std::size_t used = 1;
      for (std::size_t e = 0; e < degree; ++e)
        if (graph.lengths(u)[e] <= 3.f * median) {
          mean += points[*(graph.begin(u) + e)].cast<double>();
          ++used;
        }
      mean /= static_cast<double>(used);
      Eigen::Matrix3d cov = (points[i].cast<double>() - mean)
                            * (points[i].cast<double>() - mean).transpose();
      for (std::size_t e = 0; e < degree; ++e)
        if (graph.lengths(u)[e] <= 3.f * median) {
          const Eigen::Vector3d d = points[*(graph.begin(u) + e)].cast<double>() - mean;
          cov += d * d.transpose();
        }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov, Eigen::EigenvaluesOnly);
      const Eigen::Vector3d l = eig.eigenvalues(); // ascending
      if (l[2] > 0.0 && l[1] < 0.005 * l[2])
        outlier[i] = 1;
    }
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
