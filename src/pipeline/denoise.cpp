/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/denoise.h"
#include "pipeline/mls_projection.h"
#include "pipeline/normal_orientation.h"

#include "point_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace pcl_consensus {

double
medianNeighbourSpacing(const pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k,
                       std::size_t max_samples)
{
  if (cloud.size() <= k || k == 0)
    return 0.0;
  // A uniform grid of about one cell per point over the bounding box: exact k-th
  // neighbours like a kd-tree's (same float distances), but an O(n) build, which was
  // most of this function's cost (~0.1 s of FLANN build on 362k points for 5000 queries).
  Eigen::Array3d lo = Eigen::Array3d::Constant(std::numeric_limits<double>::max());
  Eigen::Array3d hi = -lo;
  std::size_t finite = 0;
  for (const auto& p : cloud)
    if (PointGrid::finitePoint(p)) {
      lo = lo.min(p.getArray3fMap().cast<double>());
      hi = hi.max(p.getArray3fMap().cast<double>());
      ++finite;
    }
  if (finite <= k)
    return 0.0;
  const double longest = (hi - lo).maxCoeff();
  const double volume = (hi - lo).prod();
  const double cell
    = std::max(std::cbrt(volume / static_cast<double>(finite)), 1e-6 * longest);
  PointGrid grid;
  grid.build(cloud, cell > 0.0 ? cell : 1.0);
  const std::size_t stride
    = std::max<std::size_t>(1, cloud.size() / std::max<std::size_t>(1, max_samples));
  std::vector<float> d;
  std::vector<float> heap;
  for (std::size_t i = 0; i < cloud.size(); i += stride) {
    if (!PointGrid::finitePoint(cloud[i]))
      continue;
    const float d2 = grid.kthSquaredDistance(cloud[i].getArray3fMap(), k + 1, heap);
    if (d2 >= 0.f)
      d.push_back(std::sqrt(d2));
  }
  if (d.empty())
    return 0.0;
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

bool
projectMovingLeastSquares(pcl::PointCloud<pcl::PointNormal>::Ptr& cloud, double radius,
                          unsigned threads, MlsResult& result)
{
  using Cloud = pcl::PointCloud<pcl::PointNormal>;
  result = MlsResult();
  result.radius = radius > 0.0 ? radius : 2.5 * medianNeighbourSpacing(*cloud);
  if (!(result.radius > 0.0))
    return false;
  MlsProjection mls;
  mls.setSearchRadius(result.radius);
  mls.setNumberOfThreads(threads);
  Cloud::Ptr out(new Cloud);
  std::vector<MlsFit> fits;
  if (!mls.project(*cloud, *out, &fits))
    return false;
  result.moved = static_cast<std::size_t>(
    std::count_if(fits.begin(), fits.end(), [](MlsFit f) { return f != MlsFit::kept; }));
  normalizeNormals(*out);
  cloud = out;
  return true;
}

} // namespace pcl_consensus
