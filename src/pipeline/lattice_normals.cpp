/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "lattice_normals.h"

#include "core/parallel.h"

#include <cmath>

namespace pcl_consensus {

bool
PointLattice::build(std::uint32_t w, std::uint32_t h,
                    const std::vector<std::uint32_t>& pixel_of_point)
{
  width = w;
  height = h;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  point_of_pixel.assign(pixels, kNone);
  for (std::size_t i = 0; i < pixel_of_point.size(); ++i) {
    const std::uint32_t p = pixel_of_point[i];
    if (p >= pixels || point_of_pixel[p] != kNone)
      return false;
    point_of_pixel[p] = static_cast<std::uint32_t>(i);
  }
  return true;
}

std::size_t
latticeNormals(pcl::PointCloud<pcl::PointNormal>& cloud, const PointLattice& lattice,
               const std::vector<std::uint32_t>& pixel_of_point,
               const Eigen::Vector3f& viewpoint, unsigned threads)
{
  const std::size_t n = cloud.size();
  const std::uint32_t w = lattice.width, h = lattice.height;
  const std::uint32_t* pop = lattice.point_of_pixel.data();
  std::size_t from_tangents = 0;
  const int team = threadCount(threads, n / 16384);
#pragma omp parallel for num_threads(team) schedule(static) reduction(+ : from_tangents)
  for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(n); ++si) {
    const auto i = static_cast<std::size_t>(si);
    pcl::PointNormal& pt = cloud[i];
    const Eigen::Vector3f x = pt.getVector3fMap();
    const float range = (x - viewpoint).norm();
    const std::uint32_t p = pixel_of_point[i];
    const auto r = static_cast<std::int64_t>(p / w), c = static_cast<std::int64_t>(p % w);
    // The neighbour at (r + dr, c + dc) when it is on the same surface, else null.
    const auto at = [&](std::int64_t dr, std::int64_t dc) -> const pcl::PointNormal* {
      const std::int64_t rr = r + dr, cc = c + dc;
      if (rr < 0 || cc < 0 || rr >= static_cast<std::int64_t>(h)
          || cc >= static_cast<std::int64_t>(w))
        return nullptr;
      const std::uint32_t q = pop[static_cast<std::size_t>(rr) * w + cc];
      if (q == PointLattice::kNone)
        return nullptr;
      const pcl::PointNormal& y = cloud[q];
      const float d = static_cast<float>(std::abs(dr) + std::abs(dc));
      const float dr_range = (y.getVector3fMap() - viewpoint).norm() - range;
      return std::abs(dr_range) <= kJumpPerPixel * d * range ? &y : nullptr;
    };
    // Tangent along (dr, dc): central over ±2, else ±1, else one side.
    const auto tangent = [&](std::int64_t dr, std::int64_t dc, Eigen::Vector3f& t) {
      for (const std::int64_t d : {2, 1}) {
        const pcl::PointNormal *a = at(-d * dr, -d * dc), *b = at(d * dr, d * dc);
        if (a && b) {
          t = b->getVector3fMap() - a->getVector3fMap();
          return true;
        }
      }
      if (const pcl::PointNormal* b = at(dr, dc)) {
        t = b->getVector3fMap() - x;
        return true;
      }
      if (const pcl::PointNormal* a = at(-dr, -dc)) {
        t = x - a->getVector3fMap();
        return true;
      }
      return false;
    };
    Eigen::Vector3f tc, tr;
    Eigen::Vector3f normal = viewpoint - x;
    bool ok = false;
    if (tangent(0, 1, tc) && tangent(1, 0, tr)) {
      const Eigen::Vector3f m = tc.cross(tr);
      if (m.squaredNorm() > 0.0f && m.allFinite()) {
        normal = m.dot(viewpoint - x) < 0.0f ? Eigen::Vector3f(-m) : m;
        ok = true;
      }
    }
    const float len = normal.norm();
    if (len > 0.0f)
      normal /= len;
    pt.getNormalVector3fMap() = normal;
    from_tangents += ok ? 1 : 0;
  }
  return from_tangents;
}

} // namespace pcl_consensus
