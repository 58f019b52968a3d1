/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/layer_detection.h"
#include "core/geometry.h"
#include "core/parallel.h"

#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace pcl_consensus {

namespace {

/** Median of the non-negative entries of \a v (reordered in a copy); the mean of the two
 * middle values of an even count; 0 when there is none. O(n). */
double
medianOf(const std::vector<double>& values)
{
  std::vector<double> v;
  v.reserve(values.size());
  for (const double x : values)
    if (x >= 0.0)
      v.push_back(x);
  if (v.empty())
    return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  double m = v[mid];
  if (v.size() % 2 == 0)
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + mid));
  return m;
}

/** One sampled neighbourhood. */
struct Measure
{
  double offset = -1.0;   ///< |centre − quadric of the others| along the normal
  double spacing = -1.0;  ///< sqrt(π R² / k), R the tangential radius
  double flatness = -1.0; ///< sqrt(λ0 / λ1) of the wider neighbourhood's PCA
};

/** sqrt(λ0 / λ1) of the PCA of \a found (-1 when degenerate). O(k). */
double
flatnessOf(const std::vector<Eigen::Vector3f>& points, const pcl::Indices& found)
{
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  geometry::neighbourhoodScatter(points, found, mean, cov);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov, Eigen::EigenvaluesOnly);
  if (!(eig.eigenvalues()(1) > 0.0))
    return -1.0;
  return std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / eig.eigenvalues()(1));
}

/** Measures the neighbourhood \a found (indices into \a points, \a centre among them):
 * PCA frame at the centroid; a quadric height field h(u, v) = a u² + b uv + c v² + d u +
 * e v + f fitted by least squares to every neighbour but the centre (so the centre's own
 * offset does not pull the fit towards it, and curvature up to second order is not
 * counted); the centre's distance to it along the normal. False when degenerate
 * (coincident or collinear points). O(k) plus a 6×6 solve. */
bool
measureNeighbourhood(const std::vector<Eigen::Vector3f>& points,
                     const pcl::Indices& found, std::size_t centre, Measure& out)
{
  const std::size_t k = found.size();
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  geometry::neighbourhoodScatter(points, found, mean, cov);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d n = eig.eigenvectors().col(0), t1 = eig.eigenvectors().col(1),
                        t2 = eig.eigenvectors().col(2);
  if (!(eig.eigenvalues()(1) > 0.0))
    return false;
  double r2 = 0.0;
  for (const pcl::index_t j : found) {
    const Eigen::Vector3d q = points[j].cast<double>() - mean;
    r2 = std::max(r2, q.dot(t1) * q.dot(t1) + q.dot(t2) * q.dot(t2));
  }
  const double r = std::sqrt(r2); // > 0 since λ1 > 0
  // Normal equations in units of r (well conditioned for any cloud scale).
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  auto row = [&](const Eigen::Vector3f& p, double& h) {
    const Eigen::Vector3d q = p.cast<double>() - mean;
    const double u = q.dot(t1) / r, v = q.dot(t2) / r;
    h = q.dot(n);
    Vec6 a;
    a << u * u, u * v, v * v, u, v, 1.0;
    return a;
  };
  Eigen::Matrix<double, 6, 6> m = Eigen::Matrix<double, 6, 6>::Zero();
  Vec6 rhs = Vec6::Zero();
  for (const pcl::index_t j : found) {
    if (static_cast<std::size_t>(j) == centre)
      continue;
    double h;
    const Vec6 a = row(points[j], h);
    m.noalias() += a * a.transpose();
    rhs += h * a;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(m);
  if (ldlt.info() != Eigen::Success)
    return false;
  const Vec6 x = ldlt.solve(rhs);
  double h;
  const Vec6 a = row(points[centre], h);
  out.offset = std::abs(h - a.dot(x));
  out.spacing = r * std::sqrt(M_PI / static_cast<double>(k));
  return std::isfinite(out.offset) && out.spacing > 0.0;
}

} // namespace

bool
detectLayers(const std::vector<Eigen::Vector3f>& points, LayerStats& stats,
             const LayerDetectionOptions& options)
{
  stats = LayerStats();
  if (options.neighbours < 10 || options.samples == 0 || !(options.threshold >= 0.0)
      || !(options.max_flatness > 0.0)) {
    PCL_ERROR("[pcl_consensus::detectLayers] Need neighbours >= 10, samples >= 1, a "
              "threshold >= 0 and a max flatness > 0 (got %u, %zu, %g, %g).\n",
              options.neighbours, options.samples, options.threshold,
              options.max_flatness);
    return false;
  }
  if (points.size() <= options.neighbours) {
    PCL_ERROR("[pcl_consensus::detectLayers] %zu points: need more than %u.\n",
              points.size(), options.neighbours);
    return false;
  }
  try {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].allFinite()) {
        PCL_ERROR("[pcl_consensus::detectLayers] point %zu is not finite.\n", i);
        return false;
      }
      (*cloud)[i].getVector3fMap() = points[i];
    }
    pcl::KdTreeFLANN<pcl::PointXYZ> tree(false); // neighbour order is irrelevant
    tree.setInputCloud(cloud);
    const std::size_t n = points.size();
    const std::size_t n_samples = std::min(options.samples, n);
    std::vector<Measure> measures(n_samples);
    const int k = static_cast<int>(options.neighbours);
    const int k_wide = static_cast<int>(std::min<std::size_t>(4 * options.neighbours, n));
    const int nthreads = threadCount(options.threads, n_samples / 64 + 1);
#pragma omp parallel num_threads(nthreads)
    {
      pcl::Indices found;
      std::vector<float> d2;
#pragma omp for schedule(dynamic, 64)
      for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(n_samples); ++s) {
        const std::size_t i = static_cast<std::size_t>(s) * n / n_samples;
        Measure m;
        if (tree.nearestKSearch((*cloud)[i], k, found, d2) == k
            && std::find(found.begin(), found.end(), static_cast<pcl::index_t>(i))
                 != found.end()
            && measureNeighbourhood(points, found, i, m)) {
          // The wider neighbourhood: a stack of sheets looks flatter there, a volume
          // does not.
          if (tree.nearestKSearch((*cloud)[i], k_wide, found, d2) > 0)
            m.flatness = flatnessOf(points, found);
          measures[s] = m;
        }
      }
    }
    // The median |offset| of a normal distribution is 0.6745 σ: dividing by it makes the
    // thickness the σ of Gaussian noise that would give the same median offset.
    constexpr double kMadToSigma = 1.0 / 0.6745;
    std::size_t volumetric = 0;
    for (const Measure& m : measures)
      if (m.spacing > 0.0) {
        ++stats.sampled_points;
        volumetric += m.flatness > options.max_flatness;
      }
    if (stats.sampled_points == 0) {
      PCL_ERROR("[pcl_consensus::detectLayers] no measurable neighbourhood (all points "
                "coincident or collinear).\n");
      return false;
    }
    stats.volumetric_fraction
      = static_cast<double>(volumetric) / static_cast<double>(stats.sampled_points);
    stats.volumetric = 2 * volumetric > stats.sampled_points;
    // Only sheet neighbourhoods vote on the thickness: crowns of trees or a noise shell
    // among them say nothing about layers (all of them when no sheet is left).
    const bool all = volumetric == stats.sampled_points;
    std::vector<double> offset(n_samples, -1.0), spacing(n_samples, -1.0),
      ratio(n_samples, -1.0), flatness(n_samples, -1.0); // -1: left out of the median
    for (std::size_t s = 0; s < n_samples; ++s) {
      const Measure& m = measures[s];
      if (!(m.spacing > 0.0))
        continue;
      flatness[s] = m.flatness;
      if (!all && m.flatness > options.max_flatness)
        continue;
      offset[s] = m.offset * kMadToSigma;
      spacing[s] = m.spacing;
      ratio[s] = m.offset * kMadToSigma / m.spacing;
    }
    stats.thickness = medianOf(offset);
    stats.spacing = medianOf(spacing);
    stats.ratio = medianOf(ratio);
    stats.flatness = medianOf(flatness);
    stats.layered = stats.ratio > options.threshold && !stats.volumetric;
  } catch (...) { // bad_alloc: never throw across the API
    stats = LayerStats();
    PCL_ERROR("[pcl_consensus::detectLayers] out of memory.\n");
    return false;
  }
  return true;
}

} // namespace pcl_consensus

#ifndef PCL_NO_PRECOMPILE
#include "pipeline/impl/layer_detection.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#define PCL_INSTANTIATE_detectLayers(T)                                                  \
  template bool pcl_consensus::detectLayers<T>(                                          \
    const pcl::PointCloud<T>&, pcl_consensus::LayerStats&,                               \
    const pcl_consensus::LayerDetectionOptions&);
PCL_INSTANTIATE(detectLayers, (pcl::PointXYZ)(pcl::PointNormal)(pcl::PointXYZRGBNormal)(
                                pcl::PointXYZINormal))
#endif
