/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (not installed): the non-template core of TangentDelaunaySampler.
 */
#pragma once

#include "samplers/delaunay_2d.h"
#include "samplers/exponential_map.h"
#include "samplers/neighbour_graph.h"
#include <pcl_consensus/progress.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace pcl_consensus {

namespace detail {

/** \brief The non-template part of TangentDelaunaySampler: the point set as flat arrays,
 * its graph, and the per-seed meshing. Thread-safe after build(): every call of
 * meshSeed() takes a scratch set (map + Delaunay + buffers) from a pool, so concurrent
 * seeds share nothing mutable and steady-state seeds allocate nothing.
 *
 * Internally the points are stored in Morton (Z-curve) order of their positions, so
 * that graph neighbours are close in memory: the Dijkstra state and positions a map
 * touches then sit in a few cache lines instead of one miss per neighbour (scan files
 * list points scan line by scan line, far from any spatial order). The interface speaks
 * only the caller's point numbers.
 */
class TangentDelaunayCore
{
public:
  /** \brief Take the point set (finite, unit normals; the template checks) and build
   * the graph. False when the graph cannot be built. */
  bool build(std::vector<Eigen::Vector3f>&& points,
             std::vector<Eigen::Vector3f>&& normals,
             const TangentDelaunayOptions& options);

  /** \brief The local mesh of \a seed: triangles over point numbers (the order given to
   * build()), counter-clockwise in the seed's tangent plane, i.e. facing n_s. */
  void meshSeed(std::uint32_t seed, Triangles& out) const;

  /** \brief The seed cover (TangentDelaunayOptions::seed_cover = m ≥ 1): point numbers
   * of seeds such that every point is a seed or among the first cover_fraction · k
   * points of the Dijkstra order of at least m seeds whose normal is within
   * cover_normal_angle of its own. Greedy in Morton order,
   * sequential, so the same for any thread count. Cost: one Dijkstra of β·k points per
   * seed (~2.2·n·m/(β·k) seeds), a few percent of the sampling. Polls \a control
   * (may be null) every 1024 seeds: false, with \a seeds incomplete, when it was
   * stopped. */
  bool selectSeeds(std::vector<std::uint32_t>& seeds,
                   const RunControl* control = nullptr) const;

  std::size_t size() const { return points_.size(); }
  void clear();

private:
  struct Scratch
  {
    ExponentialMap map;
    Delaunay2D delaunay;
    std::vector<Eigen::Vector2d> u;     ///< coordinates of the points inside α·d_max
    std::vector<std::uint32_t> point;   ///< their graph vertices
    std::vector<std::uint32_t> near;    ///< location hints (compacted parents)
    std::vector<std::uint32_t> compact; ///< map position -> compacted position
  };
  std::unique_ptr<Scratch> acquire() const;
  void release(std::unique_ptr<Scratch> scratch) const;

  TangentDelaunayOptions options_;
  std::vector<Eigen::Vector3f> points_, normals_; ///< Morton order
  std::vector<std::uint32_t> external_;           ///< Morton position -> point number
  std::vector<std::uint32_t> internal_;           ///< point number -> Morton position
  NeighbourGraph graph_;
  double cos_max_normal_angle_ = 0.0;
  mutable std::mutex pool_mutex_;
  mutable std::vector<std::unique_ptr<Scratch>> pool_;
};

} // namespace detail

} // namespace pcl_consensus
