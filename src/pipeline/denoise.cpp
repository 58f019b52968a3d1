/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/denoise.h>
#include <pcl_consensus/mls_projection.h>
#include <pcl_consensus/normal_orientation.h>

#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace pcl_consensus {

double
medianNeighbourSpacing(const pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k,
                       std::size_t max_samples)
{
  if (cloud.size() <= k || k == 0)
    return 0.0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    (*xyz)[i].getVector3fMap() = cloud[i].getVector3fMap();
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);
  const std::size_t stride
    = std::max<std::size_t>(1, cloud.size() / std::max<std::size_t>(1, max_samples));
  std::vector<float> d;
  pcl::Indices idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < cloud.size(); i += stride)
    if (tree.nearestKSearch((*xyz)[i], static_cast<int>(k + 1), idx, d2)
        == static_cast<int>(k + 1))
      d.push_back(std::sqrt(d2[k]));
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
