/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace pcl_consensus {

/** \brief Exact 2D predicates on snapped integer coordinates (Delaunay2D). */
namespace delaunay_predicates {

/** \brief Coordinates must satisfy |x|, |y| ≤ kCoordinateBound for the predicates below
 * to be exact: orientation then needs 60 bits (int64), in-circle 121 bits (int128). */
constexpr std::int64_t kCoordinateBound = std::int64_t(1) << 28;

/** \brief Sign of the orientation of (a, b, c): +1 counter-clockwise, −1 clockwise, 0
 * collinear. Exact. */
inline int
orient(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by,
       std::int64_t cx, std::int64_t cy)
{
  const std::int64_t det = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  return (det > 0) - (det < 0);
}

/** \brief +1 when d lies strictly inside the circle through a, b, c (given
 * counter-clockwise), −1 strictly outside, 0 on it. Exact (128-bit arithmetic). */
int inCircle(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by,
             std::int64_t cx, std::int64_t cy, std::int64_t dx, std::int64_t dy);

} // namespace delaunay_predicates

/** \brief Small robust 2D Delaunay triangulation (docs/design.md §5.2), for the few
 * hundred points of one tangent-space neighbourhood.
 *
 * Robustness by exact arithmetic on snapped coordinates: the input is multiplied by a
 * power of two s (chosen so the largest |coordinate| becomes < 2^28) and rounded to
 * integers; orientation and in-circle are then exact in 64/128-bit integers (no
 * filters, no expansions: ~2 ns and ~5 ns). Multiplying by a power of two is exact, so
 * input that already has ≤ 28 significant bits relative to its extent (grids,
 * Pythagorean cocircular sets) is triangulated with no perturbation at all; otherwise
 * each point moves by ≤ 2^-29 of the extent (~2e-9), two orders of magnitude below the
 * float resolution of the 3D input the tangent sampler maps. The result is the exact
 * Delaunay triangulation of the snapped points, so it is always a valid triangulation
 * of their convex hull (no flipped or overlapping triangles) whatever the degeneracies:
 * cocircular sets get one of their valid Delaunay triangulations, collinear points on
 * the hull become hull vertices (no zero-area triangle is ever output), and fully
 * collinear input gives no triangle. Points that snap onto an earlier point are
 * duplicates: skipped (getDuplicateOf()).
 *
 * Algorithm: Bowyer–Watson insertion in the given order with "ghost" triangles at the
 * infinite vertex (no super-triangle, so the hull is exact): visibility walk from a
 * triangle at the hinted nearby point (or the last created one), cavity of triangles
 * whose open circumdisk holds the point (a ghost's is the open outer half-plane of its
 * edge plus the open edge), star retriangulation. Expected O(n^1.5) for the walk on
 * unordered input, ~27 µs for 200 points inserted in geodesic order. Buffers are reused
 * across calls: after the first call of a given size, triangulate() does not allocate.
 * Not thread-safe; one object per thread.
 *
 * Why this and not Boost.Polygon's Voronoi (also robust): that one needs integer input
 * too, builds a full Voronoi diagram and gives no control over allocation; here the
 * whole triangulation of a 200-point neighbourhood costs ~27 µs with no allocation, and
 * the exact predicates are 20 lines that the tests check against brute force.
 */
class Delaunay2D
{
public:
  using Face = std::array<std::uint32_t, 3>;

  /** \brief Triangulate \a n points. Returns false (no triangles) when a coordinate is
   * not finite or n ≥ 2^31; true otherwise, also when no triangle exists (fewer than
   * three distinct points, all collinear).
   * \param[in] near optional, n entries: for each point i > 0 an earlier point
   *            near[i] < i close to it (e.g. the exponential map's Dijkstra parent); the
   *            point location walk then starts next to it (~1–2 steps instead of
   *            O(√n)). Only the speed depends on it, never the result. */
  bool triangulate(const Eigen::Vector2d* points, std::size_t n,
                   const std::uint32_t* near = nullptr);
  bool triangulate(const std::vector<Eigen::Vector2d>& points)
  {
    return triangulate(points.data(), points.size());
  }

  /** \brief The triangles of the last call, counter-clockwise, indexing the input. */
  const std::vector<Face>& getTriangles() const { return faces_; }

  /** \brief Snapped integer coordinates of input point \a i (x·s, y·s rounded). */
  std::array<std::int64_t, 2> getSnapped(std::size_t i) const { return {sx_[i], sy_[i]}; }

  /** \brief The power of two s the input was multiplied by before rounding. */
  double getScale() const { return scale_; }

  /** \brief For each input point: itself, or the earlier point it coincides with after
   * snapping (then it is in no triangle). */
  const std::vector<std::uint32_t>& getDuplicateOf() const { return duplicate_of_; }

  /** \brief Number of duplicates skipped by the last call. */
  std::size_t getNumberOfDuplicates() const { return duplicates_; }

private:
  static constexpr std::int32_t kInfinite = -1;
  /** v[0] of a slot on the free list (a dead triangle not yet reused); no vertex index
   * or kInfinite can take this value. */
  static constexpr std::int32_t kFreeSlot = std::numeric_limits<std::int32_t>::min();
  struct Tri
  {
    std::int32_t v[3];  ///< counter-clockwise; one may be kInfinite (a ghost)
    std::int32_t nb[3]; ///< nb[i]: the triangle across the edge opposite v[i]
  };
  struct BoundaryEdge
  {
    std::int32_t u, w;    ///< edge u -> w of a dead triangle (the cavity on its left)
    std::int32_t outside; ///< live triangle across it
    int outside_edge;     ///< index of the shared edge in that triangle
  };

  bool conflicts(std::int32_t t, std::int32_t p) const;
  std::int32_t locate(std::int32_t p, std::int32_t start, std::int32_t& duplicate) const;
  void insert(std::int32_t p, std::int32_t start);
  std::int32_t newTri();

  std::vector<std::int64_t> sx_, sy_;
  std::vector<Tri> tris_;
  std::vector<std::int32_t> free_;
  std::vector<std::uint32_t> conflict_mark_, tested_mark_;
  std::uint32_t mark_ = 0;
  std::vector<std::int32_t> stack_;
  std::vector<BoundaryEdge> boundary_;
  std::vector<std::int32_t> created_, start_of_;
  std::vector<std::uint32_t> duplicate_of_;
  std::vector<std::int32_t> vertex_tri_; ///< a recent real triangle at each vertex (hint)
  std::vector<Face> faces_;
  std::int32_t last_ = -1; ///< a live real triangle to start walks from
  double scale_ = 1.0;
  std::size_t duplicates_ = 0;
};

} // namespace pcl_consensus
