/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace pcl_consensus;
using namespace pcl_consensus::geometry;
using V = Eigen::Vector3d;

namespace {

bool
intersectBothWays(const V& p0, const V& p1, const V& p2, const V& q0, const V& q1,
                  const V& q2)
{
  const bool a = trianglesIntersect(p0, p1, p2, q0, q1, q2);
  const bool b = trianglesIntersect(q2, q0, q1, p1, p2, p0);
  EXPECT_EQ(a, b) << "trianglesIntersect is not symmetric";
  return a;
}

/** Positions + triangles for the clash tests. */
struct Scene
{
  std::vector<Eigen::Vector3f> p;
  VertexIndex add(float x, float y, float z)
  {
    p.emplace_back(x, y, z);
    return static_cast<VertexIndex>(p.size() - 1);
  }
  ClashType clash(const Triangle& s, const Triangle& t,
                  double fold = kDefaultFoldAngle) const
  {
    const ClashType a = classifyClash(s, t, p, fold);
    EXPECT_EQ(a, classifyClash(t, s, p, fold)) << "classifyClash is not symmetric";
    EXPECT_EQ(a, classifyClash(Triangle(s[1], s[2], s[0]), t.flipped(), p, fold))
      << "classifyClash depends on rotation/orientation";
    return a;
  }
};

} // namespace

// ---------------------------------------------------------------- measures

TEST(Geometry, MeasuresOfARightTriangle)
{
  const V a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_DOUBLE_EQ(triangleArea(a, b, c), 0.5);
  EXPECT_TRUE(triangleNormal(a, b, c).isApprox(V(0, 0, 1)));
  EXPECT_TRUE(triangleNormal(a, c, b).isApprox(V(0, 0, -1)));
  EXPECT_TRUE(triangleAreaVector(a, b, c).isApprox(V(0, 0, 0.5)));
  V center;
  ASSERT_TRUE(circumcenter(a, b, c, center));
  EXPECT_TRUE(center.isApprox(V(0.5, 0.5, 0)));
  EXPECT_NEAR(circumradius(a, b, c), std::sqrt(0.5), 1e-15);
  const double r = 1.0 / (2.0 + std::sqrt(2.0)); // 2A / perimeter
  EXPECT_NEAR(inradius(a, b, c), r, 1e-15);
  EXPECT_NEAR(radiusRatio(a, b, c), 2.0 * r / std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(meanRatio(a, b, c), 4.0 * std::sqrt(3.0) * 0.5 / 4.0, 1e-12);
}

TEST(Geometry, EquilateralHasUnitRatiosAtAnyPlaceAndScale)
{
  for (const double s : {1e-3, 1.0, 250.0})
    for (const V& o : {V(0, 0, 0), V(1e6, -2e6, 3e5)}) {
      const V a = o, b = o + s * V(1, 0, 0), c = o + s * V(0.5, std::sqrt(0.75), 0);
      EXPECT_NEAR(radiusRatio(a, b, c), 1.0, 1e-6);
      EXPECT_NEAR(meanRatio(a, b, c), 1.0, 1e-6);
      EXPECT_NEAR(circumradius(a, b, c), s / std::sqrt(3.0), 1e-6 * s);
      EXPECT_NEAR(inradius(a, b, c), s / (2.0 * std::sqrt(3.0)), 1e-6 * s);
      V center;
      ASSERT_TRUE(circumcenter(a, b, c, center));
      EXPECT_NEAR((center - a).norm(), s / std::sqrt(3.0), 1e-6 * s);
    }
  // A thin triangle scores low on both.
  EXPECT_LT(radiusRatio(V(0, 0, 0), V(1, 0, 0), V(0.5, 0.01, 0)), 0.05);
  EXPECT_LT(meanRatio(V(0, 0, 0), V(1, 0, 0), V(0.5, 0.01, 0)), 0.05);
}

TEST(Geometry, DegenerateMeasuresAreSafe)
{
  const V a(0, 0, 0), b(1, 1, 1), c(2, 2, 2);
  EXPECT_EQ(triangleArea(a, b, c), 0.0);
  EXPECT_EQ(triangleNormal(a, b, c), V::Zero());
  V center(7, 7, 7);
  EXPECT_FALSE(circumcenter(a, b, c, center));
  EXPECT_EQ(center, V(7, 7, 7));
  EXPECT_TRUE(std::isinf(circumradius(a, b, c)));
  EXPECT_EQ(radiusRatio(a, b, c), 0.0);
  EXPECT_EQ(meanRatio(a, b, c), 0.0);
  EXPECT_EQ(inradius(a, a, a), 0.0);
  EXPECT_EQ(radiusRatio(a, a, a), 0.0);
  EXPECT_EQ(meanRatio(a, a, a), 0.0);
  EXPECT_EQ(radiusRatio(a, a, b), 0.0);
}

TEST(Geometry, FloatOverloadsMatchDouble)
{
  const Eigen::Vector3f a(0.1f, 0.2f, 0.3f), b(1.5f, 0.1f, -0.2f), c(0.4f, 1.1f, 0.9f);
  const V ad = a.cast<double>(), bd = b.cast<double>(), cd = c.cast<double>();
  EXPECT_EQ(triangleArea(a, b, c), triangleArea(ad, bd, cd));
  EXPECT_EQ(radiusRatio(a, b, c), radiusRatio(ad, bd, cd));
  EXPECT_EQ(meanRatio(a, b, c), meanRatio(ad, bd, cd));
  EXPECT_EQ(inradius(a, b, c), inradius(ad, bd, cd));
  EXPECT_EQ(circumradius(a, b, c), circumradius(ad, bd, cd));
  EXPECT_EQ(triangleNormal(a, b, c), triangleNormal(ad, bd, cd));
  V c1, c2;
  EXPECT_TRUE(circumcenter(a, b, c, c1));
  EXPECT_TRUE(circumcenter(ad, bd, cd, c2));
  EXPECT_EQ(c1, c2);
  EXPECT_EQ(
    trianglesIntersect(a, b, c, Eigen::Vector3f(a + Eigen::Vector3f(0.5f, 0, 0)), b, c),
    trianglesIntersect(ad, bd, cd, ad + V(0.5, 0, 0), bd, cd));
}

// ---------------------------------------------------------------- trianglesIntersect

TEST(TrianglesIntersect, CrossingAndSeparated)
{
  const V a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  // Vertical triangle piercing the horizontal one.
  EXPECT_TRUE(
    intersectBothWays(a, b, c, V(0.5, 0.5, -1), V(0.5, 0.5, 1), V(1.5, -1, 0.2)));
  // The same lifted above the plane.
  EXPECT_FALSE(
    intersectBothWays(a, b, c, V(0.5, 0.5, 0.1), V(0.5, 0.5, 2), V(1.5, -1, 1)));
  // Crossing the plane outside the triangle.
  EXPECT_FALSE(intersectBothWays(a, b, c, V(3, 3, -1), V(3, 3, 1), V(4, 2, 0)));
  // Interlocking like two chain links: each pierces the other.
  EXPECT_TRUE(intersectBothWays(a, b, c, V(1, 0.5, -1), V(1, 0.5, 1), V(1, -1, 0)));
}

TEST(TrianglesIntersect, TouchingCounts)
{
  const V a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  // A vertex on the face.
  EXPECT_TRUE(intersectBothWays(a, b, c, V(0.5, 0.5, 0), V(0.5, 0.5, 1), V(1, 0, 1)));
  EXPECT_FALSE(intersectBothWays(a, b, c, V(0.5, 0.5, 1e-6), V(0.5, 0.5, 1), V(1, 0, 1)));
  // An edge crossing an edge at one point (skew edges).
  EXPECT_TRUE(intersectBothWays(a, b, c, V(1, -1, 1), V(1, 1, -1), V(1, -2, -1)));
  EXPECT_TRUE(intersectBothWays(a, b, c, V(1, -1, 0), V(1, 0, 0), V(1, -1, 1)));
  EXPECT_FALSE(intersectBothWays(a, b, c, V(1, -1, 0), V(1, -1e-6, 0), V(1, -1, 1)));
  // Vertex on vertex (duplicate position, different indices).
  EXPECT_TRUE(intersectBothWays(a, b, c, b, V(3, 0, 1), V(3, 1, 0)));
}

TEST(TrianglesIntersect, Coplanar)
{
  const V a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  EXPECT_TRUE(intersectBothWays(a, b, c, V(1, 1, 0), V(3, 1, 0), V(1, 3, 0))); // overlap
  EXPECT_TRUE(intersectBothWays(a, b, c, V(0.2, 0.2, 0), V(0.5, 0.2, 0),
                                V(0.2, 0.5, 0))); // containment
  EXPECT_FALSE(intersectBothWays(a, b, c, V(1.1, 1.1, 0), V(3, 1, 0), V(1, 3, 0)));
  EXPECT_TRUE(intersectBothWays(a, b, c, V(1, 1, 0), V(3, 1, 0), V(1, 3, 0))); // touch
  EXPECT_TRUE(
    intersectBothWays(a, b, c, V(2, 0, 0), V(3, 0, 0), V(3, 1, 0))); // vertex on vertex
  EXPECT_TRUE(
    intersectBothWays(a, b, c, V(0.5, 0, 0), V(1.5, 0, 0), V(1, -1, 0))); // along an edge
  EXPECT_FALSE(intersectBothWays(a, b, c, V(0.5, -1e-6, 0), V(1.5, -1e-6, 0),
                                 V(1, -1, 0))); // just below the edge
  // Parallel planes 1e-6 apart, overlapping in projection.
  EXPECT_FALSE(
    intersectBothWays(a, b, c, V(0.1, 0.1, 1e-6), V(1, 0.1, 1e-6), V(0.1, 1, 1e-6)));
}

TEST(TrianglesIntersect, DegenerateInput)
{
  const V a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  // Collinear "triangle" (a segment) piercing / above / lying in the face.
  EXPECT_TRUE(
    intersectBothWays(a, b, c, V(0.5, 0.5, -1), V(0.5, 0.5, 0), V(0.5, 0.5, 1)));
  EXPECT_FALSE(
    intersectBothWays(a, b, c, V(0.5, 0.5, 0.1), V(0.5, 0.5, 1), V(0.5, 0.5, 2)));
  EXPECT_TRUE(intersectBothWays(a, b, c, V(-1, 0.5, 0), V(0, 0.5, 0), V(3, 0.5, 0)));
  EXPECT_FALSE(intersectBothWays(a, b, c, V(-1, 3, 0), V(0, 3, 0), V(3, 3, 0)));
  // A point inside / just off the face.
  EXPECT_TRUE(intersectBothWays(a, b, c, V(0.5, 0.5, 0), V(0.5, 0.5, 0), V(0.5, 0.5, 0)));
  EXPECT_FALSE(
    intersectBothWays(a, b, c, V(0.5, 0.5, 1e-6), V(0.5, 0.5, 1e-6), V(0.5, 0.5, 1e-6)));
  // Two segments: crossing, skew apart, collinear overlapping, collinear disjoint,
  // parallel.
  const V s0(0, 0, 0), s1(1, 0, 0);
  EXPECT_TRUE(intersectBothWays(s0, s1, s1, V(0.5, -1, 0), V(0.5, 1, 0), V(0.5, 1, 0)));
  EXPECT_FALSE(
    intersectBothWays(s0, s1, s1, V(0.5, -1, 1e-6), V(0.5, 1, 1e-6), V(0.5, 1, 1e-6)));
  EXPECT_TRUE(intersectBothWays(s0, s1, s1, V(0.5, 0, 0), V(2, 0, 0), V(3, 0, 0)));
  EXPECT_FALSE(intersectBothWays(s0, s1, s1, V(1.001, 0, 0), V(2, 0, 0), V(3, 0, 0)));
  EXPECT_FALSE(intersectBothWays(s0, s1, s1, V(0, 0.1, 0), V(1, 0.1, 0), V(1, 0.1, 0)));
  // Points.
  EXPECT_TRUE(intersectBothWays(s1, s1, s1, s1, s1, s1));
  EXPECT_FALSE(intersectBothWays(s1, s1, s1, s0, s0, s0));
  EXPECT_TRUE(intersectBothWays(s0, s1, s1, V(0.25, 0, 0), V(0.25, 0, 0), V(0.25, 0, 0)));
  // Nearly degenerate sliver (height 1e-12 of length 1) crossing the face.
  EXPECT_TRUE(intersectBothWays(a, b, c, V(0.5, 0.5, -1), V(0.5, 0.5, 1),
                                V(0.5, 0.5 + 1e-12, 0.3)));
}

TEST(TrianglesIntersect, LargeCoordinateOffset)
{
  const V o(1e6, -3e6, 5e5); // UTM-like
  const V a = o, b = o + V(2, 0, 0), c = o + V(0, 2, 0);
  EXPECT_TRUE(intersectBothWays(a, b, c, o + V(0.5, 0.5, -1), o + V(0.5, 0.5, 1),
                                o + V(1.5, -1, 0)));
  EXPECT_FALSE(intersectBothWays(a, b, c, o + V(0.5, 0.5, 1e-3), o + V(0.5, 0.5, 1),
                                 o + V(1.5, -1, 1)));
}

namespace {

/** Independent reference for generic (non-coplanar, non-touching) pairs: two triangles
 * intersect iff an edge of one crosses the other. Returns -1 when too close to call. */
int
referenceIntersect(const V (&p)[3], const V (&q)[3])
{
  auto edgeCrosses = [](const V& s, const V& e, const V(&t)[3]) -> int {
    const V n = (t[1] - t[0]).cross(t[2] - t[0]).normalized();
    const double ds = n.dot(s - t[0]), de = n.dot(e - t[0]);
    if (std::abs(ds) < 1e-6 || std::abs(de) < 1e-6)
      return -1;
    if ((ds > 0) == (de > 0))
      return 0;
    const V x = s + (e - s) * (ds / (ds - de));
    int sign = 0;
    for (int i = 0; i < 3; ++i) {
      const double w = n.dot((t[(i + 1) % 3] - t[i]).cross(x - t[i]));
      if (std::abs(w) < 1e-6)
        return -1;
      if (w < 0)
        sign = 1;
    }
    return sign == 0 ? 1 : 0;
  };
  int any = 0;
  for (int i = 0; i < 3; ++i) {
    const int r1 = edgeCrosses(p[i], p[(i + 1) % 3], q);
    const int r2 = edgeCrosses(q[i], q[(i + 1) % 3], p);
    if (r1 < 0 || r2 < 0)
      return -1;
    any |= r1 | r2;
  }
  return any;
}

} // namespace

TEST(TrianglesIntersect, AgreesWithEdgeCrossingReferenceOnRandomPairs)
{
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0, hits = 0;
  for (int it = 0; it < 20000; ++it) {
    V p[3], q[3];
    for (auto& x : p)
      x = V(u(rng), u(rng), u(rng));
    const V shift(u(rng), u(rng), u(rng));
    for (auto& x : q)
      x = V(u(rng), u(rng), u(rng)) * 0.7 + shift * 0.5;
    const int ref = referenceIntersect(p, q);
    if (ref < 0)
      continue;
    ++compared;
    hits += ref;
    ASSERT_EQ(trianglesIntersect(p[0], p[1], p[2], q[0], q[1], q[2]), ref == 1)
      << "pair " << it;
    // Invariant under vertex permutations, swapping, translation and scaling.
    ASSERT_EQ(trianglesIntersect(q[1], q[0], q[2], p[2], p[1], p[0]), ref == 1);
    const V o(-1e4, 3e3, 7e2);
    ASSERT_EQ(trianglesIntersect(p[0] * 3.0 + o, p[1] * 3.0 + o, p[2] * 3.0 + o,
                                 q[0] * 3.0 + o, q[1] * 3.0 + o, q[2] * 3.0 + o),
              ref == 1);
  }
  EXPECT_GT(compared, 15000);
  EXPECT_GT(hits, 1000);
  EXPECT_LT(hits, compared - 1000);
}

TEST(TrianglesIntersect, CoplanarRandomPairsAgreeWith2DReference)
{
  // In a common (tilted) plane, coplanar pairs must match a plain 2D test: overlap iff a
  // vertex of one is inside the other or two edges cross (generic positions only).
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const V e1 = V(1, 2, 0.5).normalized();
  const V e2 = e1.cross(V(0.3, -1, 2)).normalized();
  auto orient
    = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
        return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
      };
  int compared = 0, hits = 0;
  for (int it = 0; it < 5000; ++it) {
    Eigen::Vector2d p[3], q[3];
    for (auto& x : p)
      x = Eigen::Vector2d(u(rng), u(rng));
    for (auto& x : q)
      x = Eigen::Vector2d(u(rng), u(rng)) * 0.6 + Eigen::Vector2d(0.4, 0.4);
    bool near_degenerate = false, overlap = false;
    auto inside = [&](const Eigen::Vector2d& x, const Eigen::Vector2d(&t)[3]) {
      const double o0 = orient(t[0], t[1], x), o1 = orient(t[1], t[2], x),
                   o2 = orient(t[2], t[0], x);
      near_degenerate
        |= std::abs(o0) < 1e-6 || std::abs(o1) < 1e-6 || std::abs(o2) < 1e-6;
      return (o0 > 0 && o1 > 0 && o2 > 0) || (o0 < 0 && o1 < 0 && o2 < 0);
    };
    for (int i = 0; i < 3; ++i) {
      overlap |= inside(p[i], q) || inside(q[i], p);
      for (int j = 0; j < 3; ++j) {
        const auto &a = p[i], &b = p[(i + 1) % 3], &c = q[j], &d = q[(j + 1) % 3];
        const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
                     o4 = orient(c, d, b);
        near_degenerate |= std::abs(o1) < 1e-6 || std::abs(o2) < 1e-6
                           || std::abs(o3) < 1e-6 || std::abs(o4) < 1e-6;
        overlap |= (o1 > 0) != (o2 > 0) && (o3 > 0) != (o4 > 0);
      }
    }
    if (near_degenerate)
      continue;
    ++compared;
    hits += overlap;
    auto lift = [&](const Eigen::Vector2d& x) { return V(x.x() * e1 + x.y() * e2); };
    ASSERT_EQ(trianglesIntersect(lift(p[0]), lift(p[1]), lift(p[2]), lift(q[0]),
                                 lift(q[1]), lift(q[2])),
              overlap)
      << "pair " << it;
  }
  EXPECT_GT(compared, 3000);
  EXPECT_GT(hits, 500);
  EXPECT_LT(hits, compared - 500);
}

// ---------------------------------------------------------------- classifyClash

TEST(ClassifyClash, NoSharedVertex)
{
  Scene s;
  const VertexIndex a = s.add(0, 0, 0), b = s.add(2, 0, 0), c = s.add(0, 2, 0);
  const VertexIndex d = s.add(0.5f, 0.5f, -1), e = s.add(0.5f, 0.5f, 1),
                    f = s.add(1.5f, -1, 0.2f);
  const VertexIndex g = s.add(5, 5, 5), h = s.add(6, 5, 5), i = s.add(5, 6, 5);
  const VertexIndex j = s.add(2, 0, 0); // same position as b, another index
  EXPECT_EQ(s.clash({a, b, c}, {d, e, f}), ClashType::Intersection);
  EXPECT_EQ(s.clash({a, b, c}, {g, h, i}), ClashType::None);
  EXPECT_EQ(s.clash({a, b, c}, {j, h, i}), ClashType::Intersection); // touching
  EXPECT_TRUE(trianglesClash({a, b, c}, {d, e, f}, s.p));
  EXPECT_FALSE(trianglesClash({a, b, c}, {g, h, i}, s.p));
}

TEST(ClassifyClash, SharedVertex)
{
  Scene s;
  const VertexIndex v = s.add(0, 0, 0), a = s.add(1, 0, 0), b = s.add(0, 1, 0);
  // Non-coplanar: T2's plane meets T1's along the diagonal (1,1,0), inside both wedges.
  const VertexIndex c = s.add(0.3f, 0.3f, -0.5f), d = s.add(0.3f, 0.3f, 0.5f);
  EXPECT_EQ(s.clash({v, a, b}, {v, c, d}), ClashType::SharedVertexOverlap);
  // Mirrored through v: they meet at v only.
  const VertexIndex c2 = s.add(-0.3f, -0.3f, -0.5f), d2 = s.add(-0.3f, -0.3f, 0.5f);
  EXPECT_EQ(s.clash({v, a, b}, {v, c2, d2}), ClashType::None);
  // A steep triangle standing on v without crossing T1 (its plane meets T1's plane along
  // a line outside T1's wedge).
  const VertexIndex e = s.add(-1, 0.5f, 1), f = s.add(-0.5f, -1, 1);
  EXPECT_EQ(s.clash({v, a, b}, {v, e, f}), ClashType::None);
  // Coplanar: overlapping wedges, contained wedge, disjoint wedges.
  const VertexIndex g = s.add(0.5f, 0.5f, 0), h = s.add(-0.5f, 0.5f, 0);
  EXPECT_EQ(s.clash({v, a, b}, {v, g, h}), ClashType::SharedVertexOverlap);
  EXPECT_EQ(s.clash({v, a, b}, {v, g, h}, 0.0), ClashType::SharedVertexOverlap);
  const VertexIndex i = s.add(0.5f, 0.2f, 0), j = s.add(0.2f, 0.5f, 0);
  EXPECT_EQ(s.clash({v, a, b}, {v, i, j}), ClashType::SharedVertexOverlap);
  EXPECT_EQ(s.clash({v, a, b}, {v, i, j}, 0.0), ClashType::SharedVertexOverlap);
  const VertexIndex k = s.add(-1, 0, 0), l = s.add(0, -1, 0);
  EXPECT_EQ(s.clash({v, a, b}, {v, k, l}), ClashType::None);
  EXPECT_EQ(s.clash({v, a, b}, {v, k, l}, 0.0), ClashType::None);
  // Coplanar, wedges adjacent with a gap of ~6°: no clash (a proper fan).
  const VertexIndex m = s.add(-0.1f, 1, 0), n = s.add(-1, 1, 0);
  EXPECT_EQ(s.clash({v, a, b}, {v, m, n}), ClashType::None);
  // Coplanar, touching along the ray v->b (another index at b's position): a contact.
  const VertexIndex b2 = s.add(0, 1, 0);
  EXPECT_EQ(s.clash({v, a, b}, {v, b2, n}), ClashType::SharedVertexOverlap);
}

TEST(ClassifyClash, SharedVertexNearlyCoplanarFold)
{
  Scene s;
  const VertexIndex v = s.add(0, 0, 0), a = s.add(1, 0, 0), b = s.add(0, 1, 0);
  // T2 lies ~0.8° above T1 everywhere but at v: exactly they meet at v only, but it is a
  // layer stacked on T1 within the fold angle.
  const VertexIndex c = s.add(0.9f, 0.1f, 0.01f), d = s.add(0.1f, 0.9f, 0.01f);
  EXPECT_EQ(s.clash({v, a, b}, {v, c, d}), ClashType::SharedVertexOverlap);
  EXPECT_EQ(s.clash({v, a, b}, {v, c, d}, 0.0), ClashType::None); // exact test
  // Opposite orientation makes no difference (planes are unoriented).
  EXPECT_EQ(s.clash({v, b, a}, {v, c, d}), ClashType::SharedVertexOverlap);
  // Tilted by ~8°: beyond the fold angle, and they do not intersect.
  const VertexIndex e = s.add(0.9f, 0.1f, 0.1f), f = s.add(0.1f, 0.9f, 0.1f);
  EXPECT_EQ(s.clash({v, a, b}, {v, e, f}), ClashType::None);
  EXPECT_EQ(s.clash({v, a, b}, {v, e, f}, 0.2), ClashType::SharedVertexOverlap);
  // Nearly coplanar but the wedges are disjoint: no clash.
  const VertexIndex g = s.add(-0.9f, -0.1f, 0.01f), h = s.add(-0.1f, -0.9f, 0.01f);
  EXPECT_EQ(s.clash({v, a, b}, {v, g, h}), ClashType::None);
}

TEST(ClassifyClash, SharedEdgeFold)
{
  Scene s;
  const VertexIndex a = s.add(0, 0, 0), b = s.add(1, 0, 0), c = s.add(0.5f, 1, 0);
  const Triangle t1(a, b, c);
  auto other = [&](float x, float y, float z) { return Triangle(b, a, s.add(x, y, z)); };
  const Triangle flat = other(0.5f, -1, 0);      // dihedral 180°: a flat continuation
  const Triangle steep = other(0.5f, 1, 0.5f);   // same side, 26.6°
  const Triangle right = other(0.5f, 0, 1);      // 90°
  const Triangle folded = other(0.5f, 1, 0.01f); // same side, 0.57°
  const Triangle onto = other(0.3f, 0.5f, 0);    // coplanar on top
  const Triangle on_edge = other(0.5f, 0, 0);    // flat: third vertex on the edge
  const Triangle on_line = other(2, 0, 0);       // flat: third vertex on the edge's line
  EXPECT_EQ(s.clash(t1, flat), ClashType::None);
  EXPECT_EQ(s.clash(t1, steep), ClashType::None);
  EXPECT_EQ(s.clash(t1, right), ClashType::None);
  EXPECT_EQ(s.clash(t1, folded), ClashType::Fold);
  EXPECT_EQ(s.clash(t1, folded, 0.0), ClashType::None);
  EXPECT_EQ(s.clash(t1, onto), ClashType::Fold);
  EXPECT_EQ(s.clash(t1, onto, 0.0), ClashType::Fold);
  EXPECT_EQ(s.clash(t1, on_edge), ClashType::None);
  EXPECT_EQ(s.clash(t1, on_line), ClashType::None);
  EXPECT_EQ(s.clash(t1, steep, 0.5), ClashType::Fold); // 28.6° fold angle
  // Same orientation across the edge (a topological clash) is judged the same way.
  EXPECT_EQ(s.clash(t1, folded.flipped()), ClashType::Fold);
  // Zero-length shared edge: no direction to fold about.
  const VertexIndex a2 = s.add(0, 0, 0);
  EXPECT_EQ(s.clash({a, a2, c}, {a2, a, s.add(1, 1, 0)}), ClashType::None);
}

TEST(ClassifyClash, DuplicatesDegeneratesAndBadIndices)
{
  Scene s;
  const VertexIndex a = s.add(0, 0, 0), b = s.add(1, 0, 0), c = s.add(0, 1, 0);
  EXPECT_EQ(s.clash({a, b, c}, {b, c, a}), ClashType::Duplicate);
  EXPECT_EQ(s.clash({a, b, c}, {a, c, b}), ClashType::Duplicate);
  EXPECT_EQ(classifyClash({a, a, b}, {a, b, c}, s.p), ClashType::None);
  EXPECT_EQ(classifyClash({a, b, 99}, {a, b, c}, s.p), ClashType::None);
  // Non-finite coordinates: a conservative clash, never a crash.
  const VertexIndex nan = s.add(std::nanf(""), 0, 0);
  EXPECT_NE(classifyClash({a, b, nan}, {a, c, s.add(-1, -1, 0)}, s.p), ClashType::None);
  EXPECT_TRUE(trianglesIntersect(V(0, 0, 0), V(1, 0, 0), V(std::nan(""), 0, 0),
                                 V(0, 0, 0), V(0, 1, 0), V(1, 1, 0)));
}

TEST(ClassifyClash, RandomPairsAreSymmetricAndMatchIntersectWhenDisjoint)
{
  // Random triangles over a small vertex set: every sharing pattern occurs.
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> p;
  for (int i = 0; i < 12; ++i)
    p.emplace_back(u(rng), u(rng), 0.2f * u(rng));
  std::uniform_int_distribution<VertexIndex> vi(0, 11);
  int by_type[5] = {0, 0, 0, 0, 0};
  for (int it = 0; it < 20000; ++it) {
    Triangle s(vi(rng), vi(rng), vi(rng)), t(vi(rng), vi(rng), vi(rng));
    if (s.isDegenerate() || t.isDegenerate())
      continue;
    const ClashType c = classifyClash(s, t, p);
    ASSERT_EQ(c, classifyClash(t, s, p));
    ASSERT_EQ(c, classifyClash(Triangle(s[2], s[0], s[1]), t.flipped(), p));
    ++by_type[static_cast<int>(c)];
    int shared = 0;
    for (int i = 0; i < 3; ++i)
      shared += t.contains(s[i]);
    if (shared == 0) {
      ASSERT_EQ(c == ClashType::Intersection,
                trianglesIntersect(p[s[0]], p[s[1]], p[s[2]], p[t[0]], p[t[1]], p[t[2]]));
    }
  }
  for (int k = 0; k < 5; ++k)
    EXPECT_GT(by_type[k], 0) << "no pair of type " << k;
}

TEST(Geometry, NeighbourhoodScatter)
{
  // The four corners of a 2 × 4 rectangle in z = 1, plus an unused point: centroid
  // (1, 2, 1); scatter diag(4, 16, 0) (Σ (x − 1)² = 4·1, Σ (y − 2)² = 4·4).
  const std::vector<Eigen::Vector3f> points = {
    {0.f, 0.f, 1.f}, {2.f, 0.f, 1.f}, {9.f, 9.f, 9.f}, {2.f, 4.f, 1.f}, {0.f, 4.f, 1.f}};
  V centroid;
  Eigen::Matrix3d scatter;
  neighbourhoodScatter(points, {0, 1, 3, 4}, centroid, scatter);
  EXPECT_EQ(centroid, V(1.0, 2.0, 1.0));
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  expected(0, 0) = 4.0;
  expected(1, 1) = 16.0;
  EXPECT_EQ(scatter, expected);
}
