/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/reconstruction_sampler.h>

#include <pcl/common/common.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/point_types.h>
#include <pcl/surface/gp3.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <new>

namespace pcl_consensus {

template <typename PointNT>
bool
ReconstructionSampler<PointNT>::prepare()
{
  run_->prepared = false;
  run_->points.reset();
  run_->cloud_index.clear();
  run_->spacing = 0.0;
  const char* name = "ReconstructionSampler";
  if (!input_ || input_->empty()) {
    PCL_ERROR("[pcl_consensus::%s::prepare] The input cloud is empty or not set.\n",
              name);
    return false;
  }
  if (!factory_ || samples_ < 1 || !(tolerance_ >= 0.0)) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Need a mesher factory, at least one sample "
              "and a position tolerance >= 0.\n",
              name);
    return false;
  }
  if (input_->size() >= std::numeric_limits<VertexIndex>::max()) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Too many points for 32-bit indices.\n", name);
    return false;
  }
  try {
    run_->points.reset(new pcl::PointCloud<PointNT>);
    const std::size_t n = indices_ ? indices_->size() : input_->size();
    run_->points->reserve(n);
    run_->cloud_index.reserve(n);
    std::size_t skipped = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const auto i = indices_ ? static_cast<std::size_t>((*indices_)[j]) : j;
      if (i >= input_->size()) {
        PCL_ERROR("[pcl_consensus::%s::prepare] Index %zu is outside the input cloud.\n",
                  name, i);
        run_->points.reset();
        run_->cloud_index.clear();
        return false;
      }
      const PointNT& p = (*input_)[i];
      if (!p.getVector3fMap().allFinite() || !p.getNormalVector3fMap().allFinite()) {
        ++skipped; // meshers and the k-d tree cannot use it
        continue;
      }
      run_->points->push_back(p);
      run_->cloud_index.push_back(static_cast<VertexIndex>(i));
    }
    if (run_->points->size() < 3) {
      PCL_ERROR("[pcl_consensus::%s::prepare] Fewer than 3 finite points.\n", name);
      run_->points.reset();
      run_->cloud_index.clear();
      return false;
    }
    if (skipped > 0)
      PCL_WARN("[pcl_consensus::%s::prepare] %zu non-finite points are not meshed.\n",
               name, skipped);
    run_->tree.setInputCloud(run_->points);
    // Median nearest-neighbour distance over (up to) 10,000 evenly strided points.
    std::vector<float> nn;
    pcl::Indices found;
    std::vector<float> d2;
    const std::size_t stride = std::max<std::size_t>(1, run_->points->size() / 10000);
    for (std::size_t i = 0; i < run_->points->size(); i += stride)
      if (run_->tree.nearestKSearch((*run_->points)[i], 2, found, d2) == 2)
        nn.push_back(std::sqrt(d2[1]));
    if (!nn.empty()) {
      auto mid = nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2);
      std::nth_element(nn.begin(), mid, nn.end());
      run_->spacing = *mid;
    }
    PointNT lo, hi;
    pcl::getMinMax3D(*run_->points, lo, hi);
    run_->abs_tolerance = tolerance_ * (hi.getVector3fMap() - lo.getVector3fMap()).norm();
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Out of memory.\n", name);
    run_->points.reset();
    run_->cloud_index.clear();
    return false;
  }
  run_->prepared = true;
  return true;
}

template <typename PointNT>
bool
ReconstructionSampler<PointNT>::mapVertices(const pcl::PolygonMesh& mesh,
                                            std::size_t sample,
                                            std::vector<std::uint32_t>& map) const
{
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(mesh.cloud, xyz);
  map.assign(xyz.size(), std::numeric_limits<std::uint32_t>::max());
  // The common case: the mesher returned our points unchanged.
  bool same = xyz.size() == run_->points->size();
  for (std::size_t i = 0; same && i < xyz.size(); ++i)
    same = xyz[i].getVector3fMap() == (*run_->points)[i].getVector3fMap();
  if (same) {
    for (std::size_t i = 0; i < map.size(); ++i)
      map[i] = static_cast<std::uint32_t>(i);
    return true;
  }
  // Otherwise by position; only vertices some polygon uses need to map.
  std::vector<char> used(xyz.size(), 0);
  for (const pcl::Vertices& poly : mesh.polygons)
    for (const pcl::index_t v : poly.vertices)
      if (v >= 0 && static_cast<std::size_t>(v) < used.size())
        used[static_cast<std::size_t>(v)] = 1;
  pcl::Indices found;
  std::vector<float> d2;
  PointNT q;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    if (!used[i])
      continue;
    q.getVector3fMap() = xyz[i].getVector3fMap();
    if (!q.getVector3fMap().allFinite() || run_->tree.nearestKSearch(q, 1, found, d2) != 1
        || std::sqrt(static_cast<double>(d2[0])) > run_->abs_tolerance) {
      PCL_WARN("[pcl_consensus::%s] Sample %zu rejected: its vertex %zu is not an input "
               "point (no point within %g).\n",
               getClassName().c_str(), sample, i, run_->abs_tolerance);
      return false;
    }
    map[i] = static_cast<std::uint32_t>(found[0]);
  }
  return true;
}

template <typename PointNT>
void
ReconstructionSampler<PointNT>::generateSample(std::size_t i, Triangles& out) const
{
  out.clear();
  if (!run_->prepared || i >= samples_)
    return;
  try {
    MesherPtr mesher = factory_();
    if (!mesher) {
      PCL_WARN("[pcl_consensus::%s] Sample %zu: the factory returned no mesher.\n",
               getClassName().c_str(), i);
      ++run_->rejected;
      return;
    }
    if (setter_)
      setter_(*mesher, SampleContext{i, samples_, run_->spacing});
    mesher->setInputCloud(run_->points);
    pcl::PolygonMesh mesh;
    mesher->reconstruct(mesh);
    std::vector<std::uint32_t> map;
    if (!mapVertices(mesh, i, map)) {
      ++run_->rejected;
      return;
    }
    out.reserve(mesh.polygons.size());
    for (const pcl::Vertices& poly : mesh.polygons) {
      const auto& v = poly.vertices;
      if (v.size() < 3)
        continue;
      // Fan (v0, vk, vk+1); out-of-range or unmapped corners drop the triangle.
      for (std::size_t k = 1; k + 1 < v.size(); ++k) {
        const pcl::index_t c[3] = {v[0], v[k], v[k + 1]};
        std::uint32_t m[3];
        bool ok = true;
        for (int j = 0; j < 3 && ok; ++j) {
          ok = c[j] >= 0 && static_cast<std::size_t>(c[j]) < map.size();
          m[j] = ok ? map[static_cast<std::size_t>(c[j])]
                    : std::numeric_limits<std::uint32_t>::max();
          ok = ok && m[j] != std::numeric_limits<std::uint32_t>::max();
        }
        if (!ok || m[0] == m[1] || m[1] == m[2] || m[0] == m[2])
          continue;
        if (orient_) {
          const Eigen::Vector3f a = (*run_->points)[m[0]].getVector3fMap();
          const Eigen::Vector3f nt = ((*run_->points)[m[1]].getVector3fMap() - a)
                                       .cross((*run_->points)[m[2]].getVector3fMap() - a);
          const Eigen::Vector3f nv = (*run_->points)[m[0]].getNormalVector3fMap()
                                     + (*run_->points)[m[1]].getNormalVector3fMap()
                                     + (*run_->points)[m[2]].getNormalVector3fMap();
          if (nt.dot(nv) < 0.f)
            std::swap(m[1], m[2]);
        }
        out.push_back(
          {run_->cloud_index[m[0]], run_->cloud_index[m[1]], run_->cloud_index[m[2]]});
      }
    }
  } catch (const std::exception& e) {
    PCL_WARN("[pcl_consensus::%s] Sample %zu: the mesher failed (%s).\n",
             getClassName().c_str(), i, e.what());
    out.clear();
    ++run_->rejected;
  } catch (...) {
    PCL_WARN("[pcl_consensus::%s] Sample %zu: the mesher failed.\n",
             getClassName().c_str(), i);
    out.clear();
    ++run_->rejected;
  }
}

template <typename PointNT>
typename ReconstructionSampler<PointNT>::Ptr
makeGreedyProjectionSweep(const GreedyProjectionSweepOptions& o)
{
  using Sampler = ReconstructionSampler<PointNT>;
  using GP3 = pcl::GreedyProjectionTriangulation<PointNT>;
  auto sampler = std::make_shared<Sampler>();
  const std::size_t mu_steps = std::max<std::size_t>(1, o.mu_steps);
  const std::size_t radius_steps = std::max<std::size_t>(1, o.radius_steps);
  sampler->setNumberOfSamples(mu_steps * radius_steps);
  sampler->setMesherFactory([o]() -> typename Sampler::MesherPtr {
    auto gp3 = std::make_shared<GP3>();
    gp3->setMaximumNearestNeighbors(o.max_nearest_neighbours);
    gp3->setMaximumSurfaceAngle(o.max_surface_angle);
    gp3->setMinimumAngle(o.min_angle);
    gp3->setMaximumAngle(o.max_angle);
    gp3->setNormalConsistency(o.normal_consistency);
    gp3->setConsistentVertexOrdering(true);
    return gp3;
  });
  sampler->setParameterSetter(
    [o, mu_steps, radius_steps](typename Sampler::Mesher& mesher,
                                const typename Sampler::SampleContext& ctx) {
      auto& gp3 = static_cast<GP3&>(mesher);
      const std::size_t im = ctx.index % mu_steps, ir = ctx.index / mu_steps;
      const double tm = mu_steps > 1 ? static_cast<double>(im) / (mu_steps - 1) : 0.0;
      const double tr
        = radius_steps > 1 ? static_cast<double>(ir) / (radius_steps - 1) : 0.0;
      double r0 = o.radius_min, r1 = o.radius_max;
      if (!(r0 > 0.0 && r1 >= r0)) { // derive from the spacing
        r0 = 3.0 * ctx.spacing;
        r1 = 8.0 * ctx.spacing;
      }
      gp3.setMu(o.mu_min + (o.mu_max - o.mu_min) * tm);
      gp3.setSearchRadius(r0 * std::pow(r1 / r0, tr));
    });
  return sampler;
}

} // namespace pcl_consensus

#define PCL_INSTANTIATE_ReconstructionSampler(T)                                         \
  template class pcl_consensus::ReconstructionSampler<T>;                                \
  template pcl_consensus::ReconstructionSampler<T>::Ptr                                  \
  pcl_consensus::makeGreedyProjectionSweep<T>(                                           \
    const pcl_consensus::GreedyProjectionSweepOptions&);
