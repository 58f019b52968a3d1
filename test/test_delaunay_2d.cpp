/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/delaunay_2d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

using namespace pcl_consensus;
using delaunay_predicates::inCircle;
using delaunay_predicates::orient;

namespace {

using P = std::array<std::int64_t, 2>;
__extension__ typedef __int128 Int128;

Int128
cross(const P& o, const P& a, const P& b)
{
  return Int128(a[0] - o[0]) * (b[1] - o[1]) - Int128(a[1] - o[1]) * (b[0] - o[0]);
}

/** Twice the area of the convex hull of the distinct points (monotone chain, exact). */
Int128
hullArea2(std::vector<P> pts)
{
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3)
    return 0;
  std::vector<P> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0)
      --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0)
      --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  Int128 a = 0;
  for (std::size_t i = 0; i < h.size(); ++i)
    a += cross(h[0], h[i], h[(i + 1) % h.size()]);
  return a;
}

/** Brute-force validation of a Delaunay triangulation of the snapped points: every face
 * CCW, no distinct point strictly inside any circumcircle (the empty-circle property),
 * every directed edge used once, faces tile the convex hull (area sum = hull area), and
 * every distinct point is a vertex. */
void
checkDelaunay(const Delaunay2D& d, std::size_t n, const char* what)
{
  SCOPED_TRACE(what);
  std::vector<P> s(n);
  for (std::size_t i = 0; i < n; ++i)
    s[i] = d.getSnapped(i);
  const auto& faces = d.getTriangles();
  std::set<std::pair<std::uint32_t, std::uint32_t>> directed;
  std::set<std::uint32_t> used;
  Int128 area = 0;
  for (const auto& f : faces) {
    const P &a = s[f[0]], &b = s[f[1]], &c = s[f[2]];
    ASSERT_GT(orient(a[0], a[1], b[0], b[1], c[0], c[1]), 0);
    area += cross(a, b, c);
    for (int e = 0; e < 3; ++e) {
      ASSERT_TRUE(directed.insert({f[e], f[(e + 1) % 3]}).second) << "edge used twice";
      used.insert(f[e]);
    }
    for (std::size_t q = 0; q < n; ++q)
      ASSERT_LE(inCircle(a[0], a[1], b[0], b[1], c[0], c[1], s[q][0], s[q][1]), 0)
        << "point " << q << " inside a circumcircle";
  }
  EXPECT_TRUE(area == hullArea2(s)) << "faces do not tile the hull";
  if (!faces.empty())
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t rep = d.getDuplicateOf()[i];
      EXPECT_TRUE(rep == i ? used.count(static_cast<std::uint32_t>(i)) == 1
                           : used.count(static_cast<std::uint32_t>(i)) == 0)
        << "point " << i;
      EXPECT_TRUE(s[rep] == s[i]);
    }
}

} // namespace

TEST(DelaunayPredicates, ExactOnNearDegenerateInput)
{
  const std::int64_t B = delaunay_predicates::kCoordinateBound - 1;
  EXPECT_EQ(orient(0, 0, B, B, B - 1, B - 1), 0);
  EXPECT_EQ(orient(-B, -B, B, B, B - 1, B), 1);
  EXPECT_EQ(orient(-B, -B, B, B, B, B - 1), -1);
  // Cocircular at the coordinate bound: (±B, 0), (0, ±B).
  EXPECT_EQ(inCircle(B, 0, 0, B, -B, 0, 0, -B), 0);
  EXPECT_EQ(inCircle(B, 0, 0, B, -B, 0, 0, -B + 1), 1);
  EXPECT_EQ(inCircle(B, 0, 0, B, -B, 0, 0, -B - 1), -1);
  EXPECT_EQ(inCircle(B, 0, 0, B, -B, 0, B, B), -1);
}

TEST(Delaunay2D, RandomPointsAreDelaunay)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const std::size_t n : {3u, 10u, 50u, 300u}) {
    std::vector<Eigen::Vector2d> pts(n);
    for (auto& p : pts)
      p = {u(rng), u(rng)};
    Delaunay2D d;
    ASSERT_TRUE(d.triangulate(pts));
    checkDelaunay(d, n, "random");
    EXPECT_EQ(d.getNumberOfDuplicates(), 0u);
    EXPECT_GE(d.getTriangles().size(), 1u);
  }
}

TEST(Delaunay2D, CocircularGridIsExactAndValid)
{
  // A 15 × 15 integer grid: every unit square is cocircular. Power-of-two snapping keeps
  // it exact, so the predicates see true degeneracies.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j)
      pts.emplace_back(i - 7, j - 7);
  Delaunay2D d;
  ASSERT_TRUE(d.triangulate(pts));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_DOUBLE_EQ(static_cast<double>(d.getSnapped(i)[0]), pts[i].x() * d.getScale());
    EXPECT_DOUBLE_EQ(static_cast<double>(d.getSnapped(i)[1]), pts[i].y() * d.getScale());
  }
  checkDelaunay(d, pts.size(), "grid");
  EXPECT_EQ(d.getTriangles().size(), 2u * 14u * 14u);
}

TEST(Delaunay2D, PointsOnOneCircleAndItsCentre)
{
  // All integer points of x² + y² = 5525² (many Pythagorean pairs), shuffled.
  std::vector<Eigen::Vector2d> pts;
  const long R = 5525;
  for (long x = -R; x <= R; ++x) {
    const long y2 = R * R - x * x;
    const long y = std::lround(std::sqrt(static_cast<double>(y2)));
    if (y * y == y2) {
      pts.emplace_back(x, y);
      if (y != 0)
        pts.emplace_back(x, -y);
    }
  }
  ASSERT_GT(pts.size(), 50u);
  std::mt19937 rng(3);
  std::shuffle(pts.begin(), pts.end(), rng);
  const std::size_t on_circle = pts.size();
  Delaunay2D d;
  ASSERT_TRUE(d.triangulate(pts));
  checkDelaunay(d, pts.size(), "circle");
  EXPECT_EQ(d.getTriangles().size(), on_circle - 2);
  pts.emplace_back(0, 0); // the centre: every triangle then has it as a vertex
  ASSERT_TRUE(d.triangulate(pts));
  checkDelaunay(d, pts.size(), "circle + centre");
  EXPECT_EQ(d.getTriangles().size(), on_circle);
}

TEST(Delaunay2D, CollinearInput)
{
  Delaunay2D d;
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 20; ++i)
    line.emplace_back(0.125 * i, 0.0625 * i); // exactly representable: truly collinear
  ASSERT_TRUE(d.triangulate(line));
  EXPECT_TRUE(d.getTriangles().empty());
  // The line plus one point off it: a fan, no zero-area triangle.
  line.emplace_back(0.3, 1.0);
  ASSERT_TRUE(d.triangulate(line));
  checkDelaunay(d, line.size(), "line + apex");
  EXPECT_EQ(d.getTriangles().size(), 19u);
  // Collinear points first, apex in the middle of the order, points on hull edges.
  std::vector<Eigen::Vector2d> sq;
  for (int i = 0; i <= 8; ++i) {
    sq.emplace_back(i, 0);
    sq.emplace_back(i, 8);
    sq.emplace_back(0, i);
    sq.emplace_back(8, i);
  }
  sq.emplace_back(4, 4);
  ASSERT_TRUE(d.triangulate(sq));
  checkDelaunay(d, sq.size(), "square boundary");
  EXPECT_EQ(d.getNumberOfDuplicates(), 4u); // the corners were given twice
}

TEST(Delaunay2D, DuplicatesAndTinyInputs)
{
  Delaunay2D d;
  std::vector<Eigen::Vector2d> pts
    = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {0.25, 0.25}, {0, 0}};
  ASSERT_TRUE(d.triangulate(pts));
  checkDelaunay(d, pts.size(), "duplicates");
  EXPECT_EQ(d.getNumberOfDuplicates(), 2u);
  EXPECT_EQ(d.getDuplicateOf()[3], 1u);
  EXPECT_EQ(d.getDuplicateOf()[5], 0u);
  for (std::size_t n = 0; n < 3; ++n) {
    std::vector<Eigen::Vector2d> few(pts.begin(), pts.begin() + static_cast<long>(n));
    ASSERT_TRUE(d.triangulate(few));
    EXPECT_TRUE(d.getTriangles().empty());
  }
  std::vector<Eigen::Vector2d> same(5, Eigen::Vector2d(0.5, 0.5));
  ASSERT_TRUE(d.triangulate(same));
  EXPECT_TRUE(d.getTriangles().empty());
  EXPECT_EQ(d.getNumberOfDuplicates(), 4u);
}

TEST(Delaunay2D, RejectsNonFinite)
{
  Delaunay2D d;
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {1, 0}, {0, 1}};
  pts[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(d.triangulate(pts));
  EXPECT_TRUE(d.getTriangles().empty());
  pts[1].x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(d.triangulate(pts));
}

TEST(Delaunay2D, NearlyCocircularPerturbedAndReused)
{
  // Grid points perturbed by ~1e-12: snapping makes many of them exactly cocircular
  // again or barely not; the result must stay a valid Delaunay triangulation. Reusing
  // the same object across sizes must not leak state.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1e-12, 1e-12);
  Delaunay2D d;
  for (int round = 0; round < 3; ++round) {
    std::vector<Eigen::Vector2d> pts;
    const int m = 6 + 4 * round;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        pts.emplace_back(0.1 * i + u(rng), 0.1 * j + u(rng));
    std::shuffle(pts.begin(), pts.end(), rng);
    ASSERT_TRUE(d.triangulate(pts));
    checkDelaunay(d, pts.size(), "perturbed grid");
  }
}

TEST(Delaunay2D, LocationHintsChangeNothing)
{
  // Hints only choose where the walk starts: same triangles with good, bad or no hints.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j)
      pts.emplace_back(i, j); // cocircular: the result would show a different cavity
  for (int i = 0; i < 100; ++i)
    pts.emplace_back(11 * (u(rng) + 1) / 2, 11 * (u(rng) + 1) / 2);
  std::vector<std::uint32_t> good(pts.size(), 0), bad(pts.size(), 0);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    good[i] = static_cast<std::uint32_t>(i - 1);
    bad[i] = static_cast<std::uint32_t>(rng() % i);
  }
  Delaunay2D a, b, c;
  ASSERT_TRUE(a.triangulate(pts.data(), pts.size()));
  ASSERT_TRUE(b.triangulate(pts.data(), pts.size(), good.data()));
  ASSERT_TRUE(c.triangulate(pts.data(), pts.size(), bad.data()));
  checkDelaunay(a, pts.size(), "no hints");
  auto sorted = [](std::vector<Delaunay2D::Face> f) {
    for (auto& t : f)
      std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    std::sort(f.begin(), f.end());
    return f;
  };
  EXPECT_EQ(sorted(a.getTriangles()), sorted(b.getTriangles()));
  EXPECT_EQ(sorted(a.getTriangles()), sorted(c.getTriangles()));
}
