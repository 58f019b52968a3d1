/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace pcl_consensus {

/** \brief Uniform grid over the finite points of a cloud (internal: MlsProjection's
 * radius search and medianNeighbourSpacing()'s k-th neighbour).
 *
 * Points are counting-sorted by cell (x fastest) into one flat array of 16-byte records,
 * so the candidates of a query are contiguous runs along x. Distances are compared in
 * float the way FLANN's L2_Simple computes them, so results equal a pcl::KdTreeFLANN
 * search's. Build: O(n + cells), serial (~10 ms for 362k points); the cell edge is
 * coarsened when the grid would have more than 4 cells per point (far outliers), which
 * only costs more candidates per query. Memory 16 bytes per point + 4 per cell.
 */
class PointGrid
{
public:
  /** One finite input point: position and input index. */
  struct Point
  {
    float x, y, z;
    std::uint32_t index;
  };

  /** \brief Index the finite points of \a cloud (< 2^32 points) with cell edge ≥ \a cell
   * (> 0). */
  void build(const pcl::PointCloud<pcl::PointNormal>& cloud, double cell)
  {
    points_.clear();
    Eigen::Array3f lo = Eigen::Array3f::Constant(std::numeric_limits<float>::max());
    Eigen::Array3f hi = -lo;
    std::size_t finite = 0;
    for (const auto& p : cloud)
      if (finitePoint(p)) {
        lo = lo.min(p.getArray3fMap());
        hi = hi.max(p.getArray3fMap());
        ++finite;
      }
    if (finite == 0)
      return;
    lo_ = lo;
    const Eigen::Array3d extent = (hi - lo).cast<double>();
    double h = cell;
    const double max_cells = 4.0 * static_cast<double>(finite) + 64.0;
    for (;;) {
      const Eigen::Array3d dims = (extent / h).floor() + 1.0;
      if (dims.prod() <= max_cells)
        break;
      h *= std::max(1.01, std::cbrt(dims.prod() / max_cells));
    }
    h_ = h;
    inv_h_ = static_cast<float>(1.0 / h);
    for (int a = 0; a < 3; ++a)
      dims_[a] = static_cast<int>(std::floor(extent[a] / h)) + 1;
    const std::size_t cells = static_cast<std::size_t>(dims_[0])
                              * static_cast<std::size_t>(dims_[1])
                              * static_cast<std::size_t>(dims_[2]);
    start_.assign(cells + 1, 0);
    std::vector<std::uint32_t> cell_of(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud[i];
      if (!finitePoint(p)) {
        cell_of[i] = std::numeric_limits<std::uint32_t>::max();
        continue;
      }
      cell_of[i] = static_cast<std::uint32_t>(cellIndex(p.getArray3fMap()));
      ++start_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c)
      start_[c + 1] += start_[c];
    points_.resize(finite);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (cell_of[i] != std::numeric_limits<std::uint32_t>::max()) {
        const auto& p = cloud[i];
        points_[fill[cell_of[i]]++] = {p.x, p.y, p.z, static_cast<std::uint32_t>(i)};
      }
  }

  /** \brief The finite points in cell order (within a cell, input order). */
  const std::vector<Point>& points() const { return points_; }

  /** \brief Cell edge used, cloud units (0 before a build with points). */
  double cellEdge() const { return points_.empty() ? 0.0 : h_; }

  /** \brief Replaces \a out by the points with squared distance to \a q below \a r2
   * (float), in a fixed order (cell order); \a radius (≥ √r2, padded by the caller for
   * rounding) bounds the cells read. No allocation once \a out has grown to the largest
   * neighbourhood. */
  void radiusSearch(const Eigen::Array3f& q, float radius, float r2,
                    std::vector<Eigen::Vector3f>& out) const
  {
    out.clear();
    if (points_.empty())
      return;
    int from[3], to[3];
    for (int a = 0; a < 3; ++a) {
      from[a] = clampCell(std::floor((q[a] - radius - lo_[a]) * inv_h_), a);
      to[a] = clampCell(std::floor((q[a] + radius - lo_[a]) * inv_h_), a);
    }
    for (int z = from[2]; z <= to[2]; ++z)
      for (int y = from[1]; y <= to[1]; ++y) {
        const Point* p = points_.data() + start_[rowStart(y, z) + from[0]];
        const Point* end = points_.data() + start_[rowStart(y, z) + to[0] + 1];
        for (; p != end; ++p) {
          const float dx = p->x - q[0], dy = p->y - q[1], dz = p->z - q[2];
          if (dx * dx + dy * dy + dz * dz < r2)
            out.emplace_back(p->x, p->y, p->z);
        }
      }
  }

  /** \brief The \a k-th smallest squared distance (float, k ≥ 1) from \a q to the points,
   * a point at q counting as the first; −1 when there are fewer than k points. Reads
   * rings of cells around q's cell until no unread cell can hold a closer point.
   * \a heap: caller's scratch (k floats). */
  float kthSquaredDistance(const Eigen::Array3f& q, unsigned k,
                           std::vector<float>& heap) const
  {
    heap.clear();
    if (k == 0 || points_.size() < k)
      return -1.f;
    int c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = clampCell(std::floor((q[a] - lo_[a]) * inv_h_), a);
    const auto visit = [&](const Point* p, const Point* end) {
      for (; p != end; ++p) {
        const float dx = p->x - q[0], dy = p->y - q[1], dz = p->z - q[2];
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (heap.size() < k) {
          heap.push_back(d2);
          std::push_heap(heap.begin(), heap.end());
        } else if (d2 < heap.front()) {
          std::pop_heap(heap.begin(), heap.end());
          heap.back() = d2;
          std::push_heap(heap.begin(), heap.end());
        }
      }
    };
    for (int ring = 0;; ++ring) {
      // Cells at Chebyshev distance `ring` from c: whole x runs on the rows at the
      // ring's y or z extremes, the two end cells on the other rows.
      for (int z = c[2] - ring; z <= c[2] + ring; ++z) {
        if (z < 0 || z >= dims_[2])
          continue;
        for (int y = c[1] - ring; y <= c[1] + ring; ++y) {
          if (y < 0 || y >= dims_[1])
            continue;
          const std::size_t row = rowStart(y, z);
          const int x0 = std::max(0, c[0] - ring),
                    x1 = std::min(dims_[0] - 1, c[0] + ring);
          if (std::abs(z - c[2]) == ring || std::abs(y - c[1]) == ring)
            visit(points_.data() + start_[row + x0],
                  points_.data() + start_[row + x1 + 1]);
          else {
            if (c[0] - ring >= 0)
              visit(points_.data() + start_[row + x0],
                    points_.data() + start_[row + x0 + 1]);
            if (c[0] + ring < dims_[0])
              visit(points_.data() + start_[row + x1],
                    points_.data() + start_[row + x1 + 1]);
          }
        }
      }
      // Every unread point lies outside the block of cells [c − ring, c + ring]; stop
      // when the k-th distance is within q's distance to the block's inner faces (less
      // a margin for float cell assignment), or when the block covers the grid.
      double bound = std::numeric_limits<double>::infinity();
      bool covers = true;
      for (int a = 0; a < 3; ++a) {
        if (c[a] - ring > 0) {
          covers = false;
          bound = std::min(bound, q[a] - (lo_[a] + (c[a] - ring) * h_));
        }
        if (c[a] + ring < dims_[a] - 1) {
          covers = false;
          bound = std::min(bound, lo_[a] + (c[a] + ring + 1) * h_ - q[a]);
        }
      }
      if (covers)
        return heap.size() == k ? heap.front() : -1.f;
      bound -= 0.01 * h_;
      if (heap.size() == k && bound > 0.0 && heap.front() <= bound * bound)
        return heap.front();
    }
  }

  static bool finitePoint(const pcl::PointNormal& p)
  {
    return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  }

private:
  int clampCell(float c, int axis) const
  {
    return c <= 0.f ? 0 : std::min(static_cast<int>(c), dims_[axis] - 1);
  }

  std::size_t rowStart(int y, int z) const
  {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims_[1])
            + static_cast<std::size_t>(y))
           * static_cast<std::size_t>(dims_[0]);
  }

  std::size_t cellIndex(const Eigen::Array3f& p) const
  {
    std::size_t c = 0;
    for (int a = 2; a >= 0; --a)
      c = c * static_cast<std::size_t>(dims_[a])
          + static_cast<std::size_t>(clampCell(std::floor((p[a] - lo_[a]) * inv_h_), a));
    return c;
  }

  std::vector<Point> points_;
  std::vector<std::uint32_t> start_; ///< first point of each cell, cells + 1 entries
  Eigen::Array3f lo_ = Eigen::Array3f::Zero();
  double h_ = 1.0;
  float inv_h_ = 1.f;
  int dims_[3] = {1, 1, 1};
};

} // namespace pcl_consensus
