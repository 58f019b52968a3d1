/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/tangent_delaunay_core.h"
#include "core/geometry.h"

#include "samplers/float_order.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <utility>

namespace pcl_consensus {
namespace detail {

void
TangentDelaunayCore::clear()
{
  points_.clear();
  normals_.clear();
  external_.clear();
  internal_.clear();
  graph_.clear();
  std::lock_guard<std::mutex> lock(pool_mutex_);
  pool_.clear();
}

bool
TangentDelaunayCore::build(std::vector<Eigen::Vector3f>&& points,
                           std::vector<Eigen::Vector3f>&& normals,
                           const TangentDelaunayOptions& options)
{
  clear();
  options_ = options;
  cos_max_normal_angle_ = std::cos(options.max_normal_angle);
  const std::size_t n = points.size();
  if (n == 0 || normals.size() != n)
    return false;
  // Morton order (geometry::mortonOrder): neighbours are near in memory.
  const std::vector<std::uint32_t> order = geometry::mortonOrder(points);
  external_.resize(n);
  internal_.resize(n);
  points_.resize(n);
  normals_.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::uint32_t i = order[j];
    external_[j] = i;
    internal_[i] = static_cast<std::uint32_t>(j);
    points_[j] = points[i];
    normals_[j] = normals[i];
  }
  points.clear();
  normals.clear();
  if (!graph_.build(points_, options.graph_neighbours)) {
    clear();
    return false;
  }
  return true;
}

std::unique_ptr<TangentDelaunayCore::Scratch>
TangentDelaunayCore::acquire() const
{
  {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    if (!pool_.empty()) {
      std::unique_ptr<Scratch> s = std::move(pool_.back());
      pool_.pop_back();
      return s;
    }
  }
  // First seed of a thread: a new set. Its buffers grow to their steady size within a
  // few seeds and are kept in the pool afterwards.
  std::unique_ptr<Scratch> s(new Scratch);
  s->map.setSurface(&graph_, &points_, &normals_);
  s->map.setMaxPoints(options_.k);
  s->map.setDistortionBounds(options_.distortion_lo, options_.distortion_hi);
  return s;
}

void
TangentDelaunayCore::release(std::unique_ptr<Scratch> scratch) const
{
  std::lock_guard<std::mutex> lock(pool_mutex_);
  pool_.push_back(std::move(scratch));
}

bool
TangentDelaunayCore::selectSeeds(std::vector<std::uint32_t>& seeds,
                                 const RunControl* control) const
{
  seeds.clear();
  const std::size_t n = points_.size();
  const std::size_t m = options_.seed_cover;
  if (n == 0 || m == 0)
    return true;
  // Cover counts in Morton order: a point becomes a seed when fewer than m earlier seeds
  // hold it among their first β·k points along the surface (for an even sampling the
  // disk of radius √β·d_max; counting points, not distance, adapts to density and to a
  // half-disk at the cloud's border). The Morton sweep keeps consecutive seeds close in
  // memory. Only this Dijkstra prefix is walked: β·k points, not k.
  const std::size_t reach = std::max<std::size_t>(
    2, static_cast<std::size_t>(std::ceil(options_.cover_fraction * options_.k)));
  // Normal guard: a seed counts only for points whose normal is within the cover
  // normal angle of its own. A map across a crease or a tight bend is distorted (the
  // bunny's base rim: 90° between side and bottom), and its triangles there lose to
  // wrong ones; so such places get seeds of their own, as with every point a seed.
  const float normal_cos = options_.cover_normal_angle >= M_PI
                             ? -2.f // off (no rounding of a dot below -1 matters)
                             : static_cast<float>(std::cos(options_.cover_normal_angle));
  std::vector<std::uint32_t> count(n, 0);
  std::unique_ptr<Scratch> scratch = acquire();
  ExponentialMap& map = scratch->map;
  map.setMaxPoints(reach);
  for (std::uint32_t p = 0; p < n; ++p) {
    if (count[p] >= m)
      continue;
    // ~1024 Dijkstras of β·k points between polls: milliseconds.
    if ((seeds.size() & 1023) == 0 && stopRequested(control)) {
      map.setMaxPoints(options_.k);
      release(std::move(scratch));
      return false;
    }
    seeds.push_back(external_[p]);
    if (!map.computeDistances(p)) {
      ++count[p];
      continue;
    }
    const Eigen::Vector3f np = normals_[p];
    for (const std::uint32_t q : map.getIndices()) // the seed first
      if (detail::dot3f(np, normals_[q]) >= normal_cos)
        ++count[q];
  }
  map.setMaxPoints(options_.k);
  release(std::move(scratch));
  return true;
}

void
TangentDelaunayCore::meshSeed(std::uint32_t seed, Triangles& out) const
{
  out.clear();
  if (seed >= points_.size())
    return;
  seed = internal_[seed];
  std::unique_ptr<Scratch> scratch;
  try {
    scratch = acquire();
    ExponentialMap& map = scratch->map;
    if (!map.compute(seed) || map.size() < 3) {
      release(std::move(scratch));
      return;
    }
    const std::vector<Eigen::Vector2d>& all_u = map.getCoordinates();
    const std::vector<std::uint32_t>& all_idx = map.getIndices();
    const std::vector<std::uint32_t>& parents = map.getParents();
    const double d_max = map.getDistances().back(); // Dijkstra order: the largest
    const double limit = options_.disk_fraction * d_max;
    const Eigen::Vector3f ns = normals_[seed];

    // Only points with |u| ≤ α·d_max can be vertices of, or lie inside the circumdisk
    // of, a kept triangle (its circumdisk is inside that radius), so the others cannot
    // change the kept triangles (up to cocircular ties): leave them out of the Delaunay
    // (a third of its cost at α = 0.8).
    std::vector<Eigen::Vector2d>& u = scratch->u;
    std::vector<std::uint32_t>& idx = scratch->point;
    std::vector<std::uint32_t>& near = scratch->near;
    std::vector<std::uint32_t>& compact = scratch->compact;
    u.clear();
    idx.clear();
    near.clear();
    compact.resize(all_u.size());
    const double limit2 = limit * limit * (1.0 + 1e-9); // never drop a boundary case
    for (std::size_t i = 0; i < all_u.size(); ++i) {
      if (all_u[i].squaredNorm() > limit2) {
        compact[i] = std::numeric_limits<std::uint32_t>::max();
        continue;
      }
      const auto c = static_cast<std::uint32_t>(u.size());
      compact[i] = c;
      const std::uint32_t p = compact[parents[i]]; // parents[i] < i (or the seed)
      near.push_back(p < c ? p : (c > 0 ? c - 1 : 0));
      u.push_back(all_u[i]);
      idx.push_back(all_idx[i]);
    }
    if (u.size() < 3) {
      release(std::move(scratch));
      return;
    }

    Delaunay2D& del = scratch->delaunay;
    del.triangulate(u.data(), u.size(), near.data());
    for (const Delaunay2D::Face& f : del.getTriangles()) {
      // The seed (map position 0, |u| = 0) is always compacted position 0.
      if (options_.star && f[0] != 0 && f[1] != 0 && f[2] != 0)
        continue;
      // Circumdisk in u (double; the snapped triangle is CCW so its area is > 0 up to
      // rounding; a near-flat one gets a huge radius and fails the test).
      const Eigen::Vector2d& a = u[f[0]];
      const Eigen::Vector2d b = u[f[1]] - a, c = u[f[2]] - a;
      const double det = 2.0 * (b.x() * c.y() - b.y() * c.x());
      if (!(det > 0.0))
        continue;
      const double b2 = b.squaredNorm(), c2 = c.squaredNorm();
      const Eigen::Vector2d off((c.y() * b2 - b.y() * c2) / det,
                                (b.x() * c2 - c.x() * b2) / det);
      const double r = off.norm();
      if ((a + off).norm() + r > limit)
        continue;
      // 3D checks: facing n_s (not folded by the map), and agreeing with the three
      // vertex normals within the max angle.
      const Eigen::Vector3f& p0 = points_[idx[f[0]]];
      const Eigen::Vector3f n = (points_[idx[f[1]]] - p0).cross(points_[idx[f[2]]] - p0);
      const float len = detail::norm3f(n);
      if (!(len > 0.f) || !(detail::dot3f(n, ns) > 0.f))
        continue;
      const float min_dot = static_cast<float>(cos_max_normal_angle_) * len;
      if (detail::dot3f(n, normals_[idx[f[0]]]) < min_dot
          || detail::dot3f(n, normals_[idx[f[1]]]) < min_dot
          || detail::dot3f(n, normals_[idx[f[2]]]) < min_dot)
        continue;
      out.push_back({external_[idx[f[0]]], external_[idx[f[1]]], external_[idx[f[2]]]});
    }
    release(std::move(scratch));
  } catch (const std::bad_alloc&) {
    out.clear(); // an empty sample; the scratch (if any) is dropped
  }
}

} // namespace detail
} // namespace pcl_consensus
