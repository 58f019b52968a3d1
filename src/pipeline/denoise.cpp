/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/denoise.h>
#include <pcl_consensus/normal_orientation.h>

#include <pcl/common/point_tests.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <omp.h>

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
  pcl::MovingLeastSquares<pcl::PointNormal, pcl::PointNormal> mls;
  mls.setInputCloud(cloud);
  mls.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(
    new pcl::search::KdTree<pcl::PointNormal>(false)));
  mls.setSearchRadius(result.radius);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(threads == 0 ? static_cast<unsigned>(omp_get_max_threads())
                                      : threads);
  Cloud projected;
  mls.process(projected);
  const pcl::PointIndicesPtr corr = mls.getCorrespondingIndices();
  Cloud::Ptr out(new Cloud(*cloud));
  if (corr && corr->indices.size() == projected.size())
    for (std::size_t j = 0; j < projected.size(); ++j) {
      const auto i = static_cast<std::size_t>(corr->indices[j]);
      const pcl::PointNormal& p = projected[j];
      if (i >= out->size() || !pcl::isFinite(p))
        continue;
      pcl::PointNormal& q = (*out)[i];
      const Eigen::Vector3f n = p.getNormalVector3fMap();
      q.getVector3fMap() = p.getVector3fMap();
      if (n.allFinite() && n.squaredNorm() > 0.f)
        q.getNormalVector3fMap()
          = n.dot((*cloud)[i].getNormalVector3fMap()) < 0.f ? -n : n;
      ++result.moved;
    }
  normalizeNormals(*out);
  cloud = out;
  return true;
}

} // namespace pcl_consensus
