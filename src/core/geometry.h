/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace pcl_consensus {

/** \brief Geometry helpers of the module: the one place for triangle measures and the
 * triangle–triangle intersection / clash tests (docs/design.md §4.3 last point, §9).
 *
 * Everything is computed in double precision; inputs may be float (scan data) or double.
 * The tests translate the six points to a local origin and scale them by the pair's size
 * before any arithmetic, so clouds with large offsets (LiDAR in UTM coordinates, 1e6 m)
 * lose nothing but the float rounding they already carry.
 */
namespace geometry {

/** \brief Relative distance tolerance of the intersection tests (dimensionless).
 *
 * Two closed triangles count as touching (hence intersecting) when they are closer than
 * about τ = kIntersectionTolerance · L, L the larger of the two triangles' bounding-box
 * extents (longest box side). 1e-9 is far above double rounding of the scaled problem
 * (~1e-15) and far below float input resolution (~6e-8 relative): exact contacts of the
 * input (shared coordinates, a vertex on a face) are caught, real gaps never are. The
 * same τ decides when a triangle is flat: its height over its longest edge is ≤ τ (then
 * it is treated as that segment, or as a point when the longest edge is ≤ τ too).
 */
constexpr double kIntersectionTolerance = 1e-9;

/** \brief Default fold angle of the clash test, in radians (1 degree). See
 * classifyClash(). */
constexpr double kDefaultFoldAngle = 0.017453292519943295;

/** \brief Area vector (b−a)×(c−a) / 2 of triangle (a,b,c): its length is the area, its
 * direction the right-hand normal. */
Eigen::Vector3d triangleAreaVector(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c);

/** \brief Unit right-hand normal of (a,b,c); the zero vector when the area is 0. */
Eigen::Vector3d triangleNormal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c);

/** \brief Area of (a,b,c), ≥ 0. */
double triangleArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c);

/** \brief Circumcenter of (a,b,c) (in its plane).
 * \return false, leaving \a center untouched, when the triangle has zero area. */
bool circumcenter(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  const Eigen::Vector3d& c, Eigen::Vector3d& center);

/** \brief Circumradius R = l0·l1·l2 / (4A); +infinity when the area is 0. */
double circumradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& c);

/** \brief Inradius r = 2A / perimeter; 0 for a degenerate triangle. */
double inradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                const Eigen::Vector3d& c);

/** \brief Radius ratio 2r/R in [0, 1]: 1 for equilateral, 0 for degenerate
 * (docs/design.md §9). Computed as 16A² / (perimeter · l0·l1·l2), which never divides by
 * a zero area. */
double radiusRatio(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c);

/** \brief Mean ratio 4√3·A / (l0² + l1² + l2²) in [0, 1]: 1 for equilateral, 0 for
 * degenerate (docs/design.md §9). */
double meanRatio(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c);

/** \brief Do the closed triangles (p0,p1,p2) and (q0,q1,q2) intersect?
 *
 * For triangles that share no vertex (index-wise); touching at a point or along a
 * segment counts as intersecting. Coplanar pairs, flat (degenerate) triangles, segments
 * and points are all handled.
 *
 * Method: bounding-box rejection, then the separating axis theorem on the exact axis set
 * of two triangles (2 normals, 9 edge×edge, 12 in-plane edge normals n×e); a candidate
 * axis separates only when the projected gap exceeds τ·|axis| (see
 * kIntersectionTolerance), so a zero or noisy axis can never wrongly separate. A flat
 * triangle is replaced by its longest edge; two flat ones are compared by the
 * segment–segment distance (≤ τ intersects). Cost: a box test, then usually the two
 * plane axes (~40 flops, no sqrt); the full 23 axes (~600 flops) only for close pairs.
 * Non-finite input returns true (conservatively a contact).
 * Every intersecting pair returns true; pairs closer than about τ may return true too.
 */
bool trianglesIntersect(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& p2, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                        double relative_tolerance = kIntersectionTolerance);

/** \brief How two mesh triangles clash (classifyClash()). */
enum class ClashType : std::uint8_t
{
  None = 0,            ///< no clash
  Intersection,        ///< no shared vertex, the closed triangles intersect (or touch)
  SharedVertexOverlap, ///< one shared vertex, they also meet elsewhere (or fold over it)
  Fold,     ///< shared edge, both on the same side at a dihedral ≤ fold angle
  Duplicate ///< same three vertices (either orientation)
};

/** \brief Do index triangles \a s and \a t (vertex positions given alongside) clash?
 *
 * A clash is a geometric overlap that a mesh must not have (docs/design.md §4.3, §9
 * "faces intersecting another face"); shared vertices are known from the indices:
 * - no shared vertex: trianglesIntersect() (touching counts);
 * - one shared vertex v: they meet anywhere other than at v. Exactly: the edge opposite v
 *   of one meets the other triangle (closed), for either of the two (this covers
 *   coplanar pairs too). Nearly coplanar pairs (angle between the planes ≤ fold angle,
 *   both non-flat) are instead projected onto their mean plane and clash when their
 *   wedges at v overlap: with float scan data two layers folded over a common vertex are
 *   not reliably separable in 3D, and such a pair is a stacked sheet whatever the sign of
 *   its 1e-7 gap;
 * - shared edge (a,b): two triangles whose planes both contain line ab can only meet
 *   beyond ab when they lie on the same side of it in one plane, so the test is the fold:
 *   the angle φ between the two third vertices' offsets perpendicular to ab is ≤ the
 *   fold angle (φ = π is a flat continuation, φ = 0 lies on top). Exactly coplanar
 *   same-side pairs always overlap; a small positive φ is kept as a clash because with
 *   float data it is a measurement-noise fold, not a real fin, and its sign of
 *   separation is meaningless. A third vertex within τ of line ab (flat triangle) gives
 *   no clash: such a triangle lies on the edge line and meets the other only on ab;
 * - three shared vertices: Duplicate.
 * Index-degenerate triangles (a repeated index) and a shared edge of length ≤ τ yield
 * None. The result does not depend on the order of \a s and \a t (they are ordered by
 * canonical key first), so counts built on it are order independent.
 * Non-finite coordinates are a (conservative) clash. Thread-safe. Cost: ~50–150 ns.
 * \param[in] fold_angle radians, clamped to [0, π/2]; default kDefaultFoldAngle (1°).
 *            0 makes the shared-vertex and shared-edge tests exact (up to τ, and an
 *            angular tolerance of 1e-9 rad).
 */
ClashType classifyClash(const Triangle& s, const Eigen::Vector3d& s0,
                        const Eigen::Vector3d& s1, const Eigen::Vector3d& s2,
                        const Triangle& t, const Eigen::Vector3d& t0,
                        const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
                        double fold_angle = kDefaultFoldAngle);

/** \brief classifyClash() with positions looked up in \a positions. Returns None when an
 * index is out of range (callers validate; this is an inner-loop function). */
ClashType classifyClash(const Triangle& s, const Triangle& t,
                        const std::vector<Eigen::Vector3f>& positions,
                        double fold_angle = kDefaultFoldAngle);

/** \brief classifyClash(s, t, positions, fold_angle) != ClashType::None. */
inline bool
trianglesClash(const Triangle& s, const Triangle& t,
               const std::vector<Eigen::Vector3f>& positions,
               double fold_angle = kDefaultFoldAngle)
{
  return classifyClash(s, t, positions, fold_angle) != ClashType::None;
}

/** \brief Centroid and centred scatter matrix Σ (p − c)(p − c)ᵀ of the points
 * points[i], i in \a indices (a k-NN neighbourhood), in double precision: the local PCA
 * (eigenvectors in ascending order: normal, then tangent axes). \a indices must be
 * non-empty and in range. O(k). */
void neighbourhoodScatter(const std::vector<Eigen::Vector3f>& points,
                          const pcl::Indices& indices, Eigen::Vector3d& centroid,
                          Eigen::Matrix3d& scatter);

/** \brief The indices of \a points in Morton (Z-curve) order: 21 bits per axis over
 * their bounding box, ties by index. Points close in space come close in the order, so a
 * sweep in it keeps its working set in cache. O(n log n). */
std::vector<std::uint32_t> mortonOrder(const std::vector<Eigen::Vector3f>& points);

// ---------------------------------------------------------------- float overloads
// Templates that only match Eigen::Vector3f exactly, so that calls with Eigen expressions
// (p + q, p.cast<double>()) resolve to the double versions without ambiguity.

/** \brief Exact float → double conversion of a position. */
inline Eigen::Vector3d
toDouble(const Eigen::Vector3f& p)
{
  return p.cast<double>();
}

/** \brief Enables an overload for Eigen::Vector3f arguments only. */
template <typename T>
using EnableIfVector3f = std::enable_if_t<std::is_same<T, Eigen::Vector3f>::value, int>;

template <typename T, EnableIfVector3f<T> = 0>
inline Eigen::Vector3d
triangleNormal(const T& a, const T& b, const T& c)
{
  return triangleNormal(toDouble(a), toDouble(b), toDouble(c));
}

template <typename T, EnableIfVector3f<T> = 0>
inline double
triangleArea(const T& a, const T& b, const T& c)
{
  return triangleArea(toDouble(a), toDouble(b), toDouble(c));
}

template <typename T, EnableIfVector3f<T> = 0>
inline bool
circumcenter(const T& a, const T& b, const T& c, Eigen::Vector3d& center)
{
  return circumcenter(toDouble(a), toDouble(b), toDouble(c), center);
}

template <typename T, EnableIfVector3f<T> = 0>
inline double
circumradius(const T& a, const T& b, const T& c)
{
  return circumradius(toDouble(a), toDouble(b), toDouble(c));
}

template <typename T, EnableIfVector3f<T> = 0>
inline double
inradius(const T& a, const T& b, const T& c)
{
  return inradius(toDouble(a), toDouble(b), toDouble(c));
}

template <typename T, EnableIfVector3f<T> = 0>
inline double
radiusRatio(const T& a, const T& b, const T& c)
{
  return radiusRatio(toDouble(a), toDouble(b), toDouble(c));
}

template <typename T, EnableIfVector3f<T> = 0>
inline double
meanRatio(const T& a, const T& b, const T& c)
{
  return meanRatio(toDouble(a), toDouble(b), toDouble(c));
}

template <typename T, EnableIfVector3f<T> = 0>
inline bool
trianglesIntersect(const T& p0, const T& p1, const T& p2, const T& q0, const T& q1,
                   const T& q2, double relative_tolerance = kIntersectionTolerance)
{
  return trianglesIntersect(toDouble(p0), toDouble(p1), toDouble(p2), toDouble(q0),
                            toDouble(q1), toDouble(q2), relative_tolerance);
}

/** \brief Hash key of the grid cell (of size \a h) holding \a p, shifted by (dx, dy, dz)
 * cells: for hash grids over points (a 3×3×3 neighbourhood is the 27 shifts). Keys of
 * distinct cells may collide; callers compare positions. */
inline std::int64_t
gridCellKey(const Eigen::Vector3f& p, double h, int dx = 0, int dy = 0, int dz = 0)
{
  const std::int64_t x = static_cast<std::int64_t>(std::floor(p.x() / h)) + dx;
  const std::int64_t y = static_cast<std::int64_t>(std::floor(p.y() / h)) + dy;
  const std::int64_t z = static_cast<std::int64_t>(std::floor(p.z() / h)) + dz;
  return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
}

} // namespace geometry
} // namespace pcl_consensus
