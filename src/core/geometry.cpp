/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include "clash_kernel.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_consensus {
namespace geometry {

namespace {

using V = Eigen::Vector3d;

/** What a (scaled) triangle is once the tolerance is applied. */
enum class Shape
{
  Triangle,
  Segment,
  Point
};

/** Classify triangle p under tolerance tol (absolute, in the scaled frame). A Segment is
 * returned as its longest edge (s0, s1): the third vertex is within tol of it and, the
 * edge being the longest, projects inside it. A Point is returned as s0 = s1 = p[0].
 */
Shape
classifyShape(const V (&p)[3], double tol, V& s0, V& s1)
{
  const V e[3] = {p[1] - p[0], p[2] - p[1], p[0] - p[2]};
  const double l2[3] = {e[0].squaredNorm(), e[1].squaredNorm(), e[2].squaredNorm()};
  const int k = (l2[0] >= l2[1] && l2[0] >= l2[2]) ? 0 : (l2[1] >= l2[2] ? 1 : 2);
  const double tol2 = tol * tol;
  if (l2[k] <= tol2) {
    s0 = s1 = p[0];
    return Shape::Point;
  }
  // |e_k × e_{k+1}| = 2A = lmax · height over the longest edge (squared: no sqrt).
  if (e[k].cross(e[(k + 1) % 3]).squaredNorm() <= tol2 * l2[k]) {
    s0 = p[k];
    s1 = p[(k + 1) % 3];
    return Shape::Segment;
  }
  return Shape::Triangle;
}

/** tan of min(angle, just below π/2), cached per thread: the fold angle is a parameter
 * that rarely changes, and tan costs as much as the rest of a shared-edge test. */
inline double
cachedTan(double angle)
{
  thread_local double last_angle = -1.0, last_tan = 0.0;
  if (angle != last_angle) {
    last_angle = angle;
    last_tan = std::tan(std::min(angle, 1.5707963267948966 - 1e-12));
  }
  return last_tan;
}

/** Does \a axis separate the two point triples by more than tol·|axis|? Sound for any
 * axis (a gap along any direction bounds the distance from below), so zero or noisy
 * cross products can only fail to separate, never separate wrongly. */
inline bool
separates(const V& axis, const V (&p)[3], const V (&q)[3], double tol)
{
  const double p0 = axis.dot(p[0]), p1 = axis.dot(p[1]), p2 = axis.dot(p[2]);
  const double q0 = axis.dot(q[0]), q1 = axis.dot(q[1]), q2 = axis.dot(q[2]);
  const double pmin = std::min(p0, std::min(p1, p2)),
               pmax = std::max(p0, std::max(p1, p2));
  const double qmin = std::min(q0, std::min(q1, q2)),
               qmax = std::max(q0, std::max(q1, q2));
  const double gap = std::max(qmin - pmax, pmin - qmax);
  // gap > tol·|axis|, squared to avoid a sqrt per axis.
  return gap > 0.0 && gap * gap > tol * tol * axis.squaredNorm();
}

/** Separating axis test of two closed triangles, at least one of them non-flat (then the
 * axis set below is complete: the faces of their Minkowski difference). A flat one is
 * passed as its longest edge {s0, s1, s1} (\a p_edges = 1) or a point {s0, s0, s0} (0),
 * a proper triangle with 3. The caller has tested the two plane normals already.
 *
 * Cost: the full set is the two normals, the 9 edge cross products and the 12 in-plane
 * edge normals. Only the axes that can separate are tested, and the likely ones first
 * — the result is the same for any order (false iff some axis separates): a flat shape's
 * normal is exactly zero, so are its zero edges and their products, and its third edge
 * is exactly the negated first (negation is exact, so the axis separates iff the first
 * does). For the shared-vertex test (an edge against a triangle) that leaves 7 axes of
 * 21; the in-plane normals of the triangle's edges, which separate a fan's neighbours,
 * come first. */
bool
satIntersect(const V (&p)[3], int p_edges, const V (&q)[3], int q_edges, double tol,
             const V* p_normal = nullptr, const V* q_normal = nullptr)
{
  const V e[3] = {p[1] - p[0], p[2] - p[1], p[0] - p[2]};
  const V f[3] = {q[1] - q[0], q[2] - q[1], q[0] - q[2]};
  // The in-plane normals of a triangle (normal n): of its own three edges, then of the
  // other shape's edges.
  const auto inPlaneSeparates
    = [&](const V& n, const V(&own)[3], const V(&other)[3], int other_edges) {
        for (int i = 0; i < 3; ++i)
          if (separates(n.cross(own[i]), p, q, tol))
            return true;
        for (int i = 0; i < other_edges; ++i)
          if (separates(n.cross(other[i]), p, q, tol))
            return true;
        return false;
      };
  // The normals (when the caller has them: the same value, f[0] being q[1] − q[0]).
  if (q_edges == 3
      && inPlaneSeparates(q_normal ? *q_normal : V(f[0].cross(q[2] - q[0])), f, e,
                          p_edges))
    return false;
  if (p_edges == 3
      && inPlaneSeparates(p_normal ? *p_normal : V(e[0].cross(p[2] - p[0])), e, f,
                          q_edges))
    return false;
  for (int i = 0; i < p_edges; ++i)
    for (int j = 0; j < q_edges; ++j)
      if (separates(e[i].cross(f[j]), p, q, tol))
        return false;
  return true;
}

inline double
clamp01(double x)
{
  return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

/** Squared distance between segments [p1,q1] and [p2,q2] (Ericson, Real-Time Collision
 * Detection §5.1.9); either may be a point. */
double
segmentSegmentDistance2(const V& p1, const V& q1, const V& p2, const V& q2)
{
  const V d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = std::numeric_limits<double>::min();
  double s = 0.0, t = 0.0;
  if (a <= eps && e <= eps)
    return r.squaredNorm();
  if (a <= eps) {
    t = clamp01(f / e);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = clamp01(-c / a);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 0.0 ? clamp01((b * f - c * e) / denom) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = clamp01(-c / a);
      } else if (t > 1.0) {
        t = 1.0;
        s = clamp01((b - c) / a);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).squaredNorm();
}

/** Closed-set intersection of two scaled triples (triangles, flat or not), tolerance tol
 * absolute in the scaled frame. */
bool
closedSetsIntersect(const V (&p)[3], const V (&q)[3], double tol)
{
  // The two plane axes first: sound for any shape, and they reject most pairs cheaply.
  const V np = (p[1] - p[0]).cross(p[2] - p[0]);
  if (separates(np, p, q, tol))
    return false;
  const V nq = (q[1] - q[0]).cross(q[2] - q[0]);
  if (separates(nq, p, q, tol))
    return false;
  V a0, a1, b0, b1;
  const Shape sp = classifyShape(p, tol, a0, a1);
  const Shape sq = classifyShape(q, tol, b0, b1);
  if (sp == Shape::Triangle || sq == Shape::Triangle) {
    // A flat triangle is its longest edge (documented semantics of the tolerance).
    const V ps[3] = {a0, a1, a1};
    const V qs[3] = {b0, b1, b1};
    const auto edges
      = [](Shape s) { return s == Shape::Triangle ? 3 : (s == Shape::Segment ? 1 : 0); };
    return satIntersect(sp == Shape::Triangle ? p : ps, edges(sp),
                        sq == Shape::Triangle ? q : qs, edges(sq), tol, &np, &nq);
  }
  return segmentSegmentDistance2(a0, a1, b0, b1) <= tol * tol;
}

/** closedSetsIntersect({a, b, b}, t, tol) for a triangle t = {0, c, d} whose area vector
 * c × d the caller has computed as \a n: the edge opposite the shared vertex against the
 * other triangle (sharedVertexClash(), ~5 per candidate of a growing mesh). The same
 * tests on the same values, less what cannot change the result: the edge's own plane
 * axis (exactly zero, never separates), t's normal (recomputed bit for bit as n: c − 0
 * is c), and the shape of {a, b, b} — its longest edge is b − a (the others are 0 and
 * a − b, of the same length), so it is a point when that edge is within tol, else the
 * segment ab. ~35% fewer instructions per call. */
bool
edgeMeetsTriangleAtOrigin(const V& a, const V& b, const V (&t)[3], const V& n, double tol)
{
  const V ab[3] = {a, b, b};
  if (separates(n, ab, t, tol))
    return false;
  const bool point = (b - a).squaredNorm() <= tol * tol;
  V t0, t1;
  if (classifyShape(t, tol, t0, t1) == Shape::Triangle) {
    // t's normal is n bit for bit (c − 0 is c): passed, not recomputed.
    if (!point)
      return satIntersect(ab, 1, t, 3, tol, nullptr, &n);
    const V aa[3] = {a, a, a};
    return satIntersect(aa, 0, t, 3, tol, nullptr, &n);
  }
  return segmentSegmentDistance2(a, point ? a : b, t0, t1) <= tol * tol;
}

/** Is direction x inside the closed wedge from p to q (counter-clockwise about n, angle
 * < π), with an angular tolerance tol (as a sine)? All in 3D: the 2D cross product in the
 * plane ⊥ n is the triple product with n; squared comparisons, no sqrt. Given as its
 * parts, shared by the four tests of a pair: s1 = (p×x)·n, s2 = (x×q)·n, k = tol²·|n|²
 * and the squared norms x2, p2, q2 (the expression tol·tol·|n|²·|x|²·|p|² evaluates left
 * to right, so k·x2·p2 is that value bit for bit). */
inline bool
inWedge(double s1, double s2, double k, double x2, double p2, double q2)
{
  const double tol2n2x2 = k * x2;
  return (s1 >= 0.0 || s1 * s1 <= tol2n2x2 * p2)
         && (s2 >= 0.0 || s2 * s2 <= tol2n2x2 * q2);
}

/** One shared vertex: A = (v,a,b), B = (v,c,d), offsets already relative to v and scaled
 * so that the larger box extent is 1. */
ClashType
sharedVertexClash(const V& a, const V& b, const V& c, const V& d, double tol,
                  double tan_fold)
{
  const V zero = V::Zero();
  const V n1 = a.cross(b), n2 = c.cross(d);
  const double a2 = a.squaredNorm(), b2 = b.squaredNorm(), c2 = c.squaredNorm(),
               d2 = d.squaredNorm();
  // Is (0, x, y), of area vector n, flat (classifyShape() != Triangle)? On the squared
  // norms just computed.
  const auto flat = [tol](double x2, double y2, const V& x, const V& y, const V& n) {
    const double l2 = std::max(x2, std::max(y2, (y - x).squaredNorm()));
    return n.squaredNorm() <= tol * tol * l2;
  };
  if (!flat(a2, b2, a, b, n1) && !flat(c2, d2, c, d, n2)) {
    // Angle between the (unoriented) planes ≤ fold angle (+ tol), without atan2:
    // |n1×n2| ≤ tan(angle)·|n1·n2|.
    const double cosine = n1.dot(n2);
    const double t = tan_fold;
    if (n1.cross(n2).squaredNorm() <= t * t * cosine * cosine) {
      // Nearly coplanar: overlap of the two wedges at v seen along the mean normal.
      const double l1 = n1.norm(), l2 = n2.norm();
      const V m = n1 * l2 + (cosine < 0.0 ? -l1 : l1) * n2;
      const bool swap_ab = n1.dot(m) < 0.0, swap_cd = n2.dot(m) < 0.0;
      const V& pa = swap_ab ? b : a;
      const V& pb = swap_ab ? a : b;
      const V& pc = swap_cd ? d : c;
      const V& pd = swap_cd ? c : d;
      const double pa2 = swap_ab ? b2 : a2, pb2 = swap_ab ? a2 : b2;
      const double pc2 = swap_cd ? d2 : c2, pd2 = swap_cd ? c2 : d2;
      // Two closed arcs shorter than π meet iff one contains an endpoint of the other:
      // inWedge(pc; pa, pb), (pd; pa, pb), (pa; pc, pd), (pb; pc, pd). Their eight
      // triple products are four and their negations (x×y = −(y×x) and the dot of a
      // negated vector are exact negations in floating point).
      const double k = tol * tol * m.squaredNorm();
      const double ac = pa.cross(pc).dot(m), cb = pc.cross(pb).dot(m);
      if (inWedge(ac, cb, k, pc2, pa2, pb2))
        return ClashType::SharedVertexOverlap;
      const double ad = pa.cross(pd).dot(m), db = pd.cross(pb).dot(m);
      const bool overlap = inWedge(ad, db, k, pd2, pa2, pb2)
                           || inWedge(-ac, ad, k, pa2, pc2, pd2)
                           || inWedge(cb, -db, k, pb2, pc2, pd2);
      return overlap ? ClashType::SharedVertexOverlap : ClashType::None;
    }
  }
  // Exact: T1 ∩ T2 ≠ {v} iff the edge opposite v of one meets the other (closed sets).
  // Every vertex of the convex set T1 ∩ T2 other than v is a vertex of one triangle
  // inside the other or an edge crossing; crossings of two edges through v other than at
  // v imply collinear overlap, which again puts a vertex inside the other triangle.
  const V t1[3] = {zero, a, b}, t2[3] = {zero, c, d};
  if (edgeMeetsTriangleAtOrigin(a, b, t2, n2, tol)
      || edgeMeetsTriangleAtOrigin(c, d, t1, n1, tol))
    return ClashType::SharedVertexOverlap;
  return ClashType::None;
}

} // namespace

Eigen::Vector3d
triangleAreaVector(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c)
{
  return 0.5 * (b - a).cross(c - a);
}

Eigen::Vector3d
triangleNormal(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
               const Eigen::Vector3d& c)
{
  const V n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0.0 ? V(n / len) : V(V::Zero());
}

double
triangleArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  return triangleAreaVector(a, b, c).norm();
}

bool
circumcenter(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             Eigen::Vector3d& center)
{
  const V u = b - a, v = c - a;
  const V w = u.cross(v);
  const double w2 = w.squaredNorm();
  if (!(w2 > 0.0))
    return false;
  center = a + (u.squaredNorm() * v - v.squaredNorm() * u).cross(w) / (2.0 * w2);
  return true;
}

double
circumradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const double area = triangleArea(a, b, c);
  if (!(area > 0.0))
    return std::numeric_limits<double>::infinity();
  return (b - a).norm() * (c - b).norm() * (a - c).norm() / (4.0 * area);
}

double
inradius(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const double perimeter = (b - a).norm() + (c - b).norm() + (a - c).norm();
  if (!(perimeter > 0.0))
    return 0.0;
  return 2.0 * triangleArea(a, b, c) / perimeter;
}

double
radiusRatio(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const double l0 = (b - a).norm(), l1 = (c - b).norm(), l2 = (a - c).norm();
  const double denom = (l0 + l1 + l2) * l0 * l1 * l2;
  if (!(denom > 0.0))
    return 0.0;
  const double area2 = triangleAreaVector(a, b, c).squaredNorm();
  return clamp01(16.0 * area2 / denom);
}

double
meanRatio(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const double sum
    = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  if (!(sum > 0.0))
    return 0.0;
  return clamp01(4.0 * std::sqrt(3.0) * triangleArea(a, b, c) / sum);
}

namespace {

/** trianglesIntersect() after its finite check, on the boxes (lo, hi) and extents of the
 * two triangles; \a boxes_near: the caller knows the box rejection passes. */
bool
intersectFinite(const V (&pp)[3], const V& lo_p, const V& hi_p, double extent_p,
                const V (&pq)[3], const V& lo_q, const V& hi_q, double extent_q,
                double rel, bool boxes_near)
{
  const double extent = std::max(extent_p, extent_q);
  if (!boxes_near) {
    const double tau = rel * extent;
    for (int k = 0; k < 3; ++k)
      if (lo_q[k] - hi_p[k] > tau || lo_p[k] - hi_q[k] > tau)
        return false;
  }
  if (!(extent > 0.0)) // two coincident points
    return true;
  const double inv = 1.0 / extent;
  const V o = lo_p.cwiseMin(lo_q);
  const V p[3] = {(pp[0] - o) * inv, (pp[1] - o) * inv, (pp[2] - o) * inv};
  const V q[3] = {(pq[0] - o) * inv, (pq[1] - o) * inv, (pq[2] - o) * inv};
  return closedSetsIntersect(p, q, rel);
}

/** The box corners and extent of a triangle, as trianglesIntersect() computes them. */
inline void
boxOf(const V& a, const V& b, const V& c, V& lo, V& hi, double& extent)
{
  lo = a.cwiseMin(b).cwiseMin(c);
  hi = a.cwiseMax(b).cwiseMax(c);
  extent = (hi - lo).maxCoeff();
}

} // namespace

bool
trianglesIntersect(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                   const Eigen::Vector3d& p2, const Eigen::Vector3d& q0,
                   const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                   double relative_tolerance)
{
  const double rel = relative_tolerance > 0.0 ? relative_tolerance : 0.0;
  if (!(p0.allFinite() && p1.allFinite() && p2.allFinite() && q0.allFinite()
        && q1.allFinite() && q2.allFinite()))
    return true; // non-finite input: conservatively a contact
  V lo_p, hi_p, lo_q, hi_q;
  double extent_p, extent_q;
  boxOf(p0, p1, p2, lo_p, hi_p, extent_p);
  boxOf(q0, q1, q2, lo_q, hi_q, extent_q);
  const V pp[3] = {p0, p1, p2}, pq[3] = {q0, q1, q2};
  return intersectFinite(pp, lo_p, hi_p, extent_p, pq, lo_q, hi_q, extent_q, rel, false);
}

namespace detail {

double
foldTangent(double fold_angle)
{
  fold_angle = std::min(std::max(fold_angle, 0.0), 1.5707963267948966 /* π/2 */);
  return std::tan(
    std::min(fold_angle + kIntersectionTolerance, 1.5707963267948966 - 1e-12));
}

ClashType
classifyOrdered(const ClashOperand& oa, const ClashOperand& ob, bool boxes_near,
                double tan_fold)
{
  const Triangle& A = oa.t;
  const Triangle& B = ob.t;
  const V(&pa)[3] = oa.p;
  const V(&pb)[3] = ob.p;
  int in_b[3]; // for each vertex of A, its position in B or -1
  int shared = 0;
  for (int i = 0; i < 3; ++i) {
    in_b[i] = -1;
    for (int j = 0; j < 3; ++j)
      if (A[i] == B[j])
        in_b[i] = j;
    shared += in_b[i] >= 0;
  }
  if (shared == 0)
    return intersectFinite(pa, oa.lo, oa.hi, oa.extent, pb, ob.lo, ob.hi, ob.extent,
                           kIntersectionTolerance, boxes_near)
             ? ClashType::Intersection
             : ClashType::None;
  if (shared == 3)
    return ClashType::Duplicate;

  // Shared vertices: work relative to one of them (A's copy), scaled by the larger box
  // extent so that the tolerance is relative as in trianglesIntersect().
  const double extent = std::max(oa.extent, ob.extent);
  if (!(extent > 0.0))
    return ClashType::None; // every vertex at one position: they meet only there
  const double inv = 1.0 / extent;
  const double tol = kIntersectionTolerance;

  if (shared == 1) {
    int i = 0;
    while (in_b[i] < 0)
      ++i;
    const int j = in_b[i];
    const V& v = pa[i];
    const V a = (pa[(i + 1) % 3] - v) * inv, b = (pa[(i + 2) % 3] - v) * inv;
    const V c = (pb[(j + 1) % 3] - v) * inv, d = (pb[(j + 2) % 3] - v) * inv;
    return sharedVertexClash(a, b, c, d, tol, tan_fold);
  }

  // shared == 2: A = (a, b, c) with edge a-b shared, B's third vertex d.
  int k = 0;
  while (in_b[k] >= 0)
    ++k;
  int m = 0;
  while (B[m] == A[0] || B[m] == A[1] || B[m] == A[2])
    ++m;
  const V& a = pa[(k + 1) % 3];
  const V e = (pa[(k + 2) % 3] - a) * inv;
  const double len = e.norm();
  if (len <= tol)
    return ClashType::None; // zero-length shared edge: no fold direction
  const V ehat = e / len;
  V u = (pa[k] - a) * inv;
  V w = (pb[m] - a) * inv;
  u -= u.dot(ehat) * ehat;
  w -= w.dot(ehat) * ehat;
  if (u.squaredNorm() <= tol * tol || w.squaredNorm() <= tol * tol)
    return ClashType::None; // a flat triangle on the edge line meets the other on ab only
  // φ = angle(u, w) ≤ fold angle (+ tol) ⇔ u·w > 0 and |u×w| ≤ tan(fold)·(u·w).
  const double dot = u.dot(w);
  const double tf = tan_fold;
  return dot > 0.0 && u.cross(w).squaredNorm() <= tf * tf * dot * dot ? ClashType::Fold
                                                                      : ClashType::None;
}

} // namespace detail

ClashType
classifyClash(const Triangle& s, const Eigen::Vector3d& s0, const Eigen::Vector3d& s1,
              const Eigen::Vector3d& s2, const Triangle& t, const Eigen::Vector3d& t0,
              const Eigen::Vector3d& t1, const Eigen::Vector3d& t2, double fold_angle)
{
  if (s.isDegenerate() || t.isDegenerate())
    return ClashType::None;
  fold_angle = std::min(std::max(fold_angle, 0.0), 1.5707963267948966 /* π/2 */);
  // Order the pair by canonical key so that the result never depends on argument order.
  const bool swap = t.canonical() < s.canonical();
  detail::ClashOperand a, b;
  a.t = swap ? t : s;
  b.t = swap ? s : t;
  a.p[0] = swap ? t0 : s0;
  a.p[1] = swap ? t1 : s1;
  a.p[2] = swap ? t2 : s2;
  b.p[0] = swap ? s0 : t0;
  b.p[1] = swap ? s1 : t1;
  b.p[2] = swap ? s2 : t2;
  if (!(s0.allFinite() && s1.allFinite() && s2.allFinite() && t0.allFinite()
        && t1.allFinite() && t2.allFinite())) {
    // Conservative: a duplicate is still one, any other pair a contact.
    int shared = 0;
    for (int i = 0; i < 3; ++i)
      shared += b.t.contains(a.t[i]);
    return shared == 0
             ? ClashType::Intersection
             : (shared == 1 ? ClashType::SharedVertexOverlap
                            : (shared == 2 ? ClashType::Fold : ClashType::Duplicate));
  }
  boxOf(a.p[0], a.p[1], a.p[2], a.lo, a.hi, a.extent);
  boxOf(b.p[0], b.p[1], b.p[2], b.lo, b.hi, b.extent);
  return detail::classifyOrdered(a, b, false,
                                 cachedTan(fold_angle + kIntersectionTolerance));
}

ClashType
classifyClash(const Triangle& s, const Triangle& t,
              const std::vector<Eigen::Vector3f>& positions, double fold_angle)
{
  const std::size_t n = positions.size();
  for (int i = 0; i < 3; ++i)
    if (s[i] >= n || t[i] >= n)
      return ClashType::None;
  return classifyClash(s, positions[s[0]].cast<double>(), positions[s[1]].cast<double>(),
                       positions[s[2]].cast<double>(), t, positions[t[0]].cast<double>(),
                       positions[t[1]].cast<double>(), positions[t[2]].cast<double>(),
                       fold_angle);
}

void
neighbourhoodScatter(const std::vector<Eigen::Vector3f>& points,
                     const pcl::Indices& indices, Eigen::Vector3d& centroid,
                     Eigen::Matrix3d& scatter)
{
  centroid.setZero();
  for (const pcl::index_t j : indices)
    centroid += points[j].cast<double>();
  centroid /= static_cast<double>(indices.size());
  scatter.setZero();
  for (const pcl::index_t j : indices) {
    const Eigen::Vector3d q = points[j].cast<double>() - centroid;
    scatter.noalias() += q * q.transpose();
  }
}

std::vector<std::uint32_t>
mortonOrder(const std::vector<Eigen::Vector3f>& points)
{
  const std::size_t n = points.size();
  if (n == 0)
    return {};
  Eigen::Vector3f lo = points[0], hi = points[0];
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f extent = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-30f));
  const auto spread = [](std::uint64_t x) { // 21 bits -> every third bit of 63
    x &= 0x1FFFFF;
    x = (x | x << 32) & 0x1F00000000FFFFull;
    x = (x | x << 16) & 0x1F0000FF0000FFull;
    x = (x | x << 8) & 0x100F00F00F00F00Full;
    x = (x | x << 4) & 0x10C30C30C30C30C3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
  };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f q = (points[i] - lo).cwiseQuotient(extent) * 2097151.f;
    const auto c = [&](int a) {
      return static_cast<std::uint64_t>(std::min(2097151.f, std::max(0.f, q[a])));
    };
    keys[i] = {spread(c(0)) | spread(c(1)) << 1 | spread(c(2)) << 2,
               static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> order(n);
  for (std::size_t j = 0; j < n; ++j)
    order[j] = keys[j].second;
  return order;
}

} // namespace geometry
} // namespace pcl_consensus
