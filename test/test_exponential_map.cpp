/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/exponential_map.h"
#include "samplers/neighbour_graph.h"

#include "cloud_generators.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace pcl_consensus;

namespace {

struct Surface
{
  std::vector<Eigen::Vector3f> points, normals;
  NeighbourGraph graph;
  void build(unsigned k = 10) { ASSERT_TRUE(graph.build(points, k)); }
};

/** Jittered m × m grid of spacing h in the plane through \a origin spanned by the
 * rotation \a R of the xy plane; normal R·z. */
Surface
plane(int m, double h, const Eigen::Matrix3d& R, const Eigen::Vector3d& origin,
      std::uint32_t seed = 5)
{
  Surface s;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> j(-0.3, 0.3);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      const Eigen::Vector3d p(h * (a - m / 2 + j(rng)), h * (b - m / 2 + j(rng)), 0.0);
      s.points.push_back((origin + R * p).cast<float>());
      s.normals.push_back((R * Eigen::Vector3d::UnitZ()).cast<float>());
    }
  return s;
}

std::uint32_t
closestTo(const Surface& s, const Eigen::Vector3f& x)
{
  std::uint32_t best = 0;
  for (std::uint32_t i = 1; i < s.points.size(); ++i)
    if ((s.points[i] - x).squaredNorm() < (s.points[best] - x).squaredNorm())
      best = i;
  return best;
}

/** Largest relative error of |u_i − u_j| against \a dist(i, j) over all pairs of mapped
 * points farther apart than \a min_dist. */
template <typename Dist>
double
maxPairError(const ExponentialMap& map, Dist dist, double min_dist)
{
  double worst = 0.0;
  const auto& u = map.getCoordinates();
  const auto& idx = map.getIndices();
  for (std::size_t i = 0; i < u.size(); ++i)
    for (std::size_t j = i + 1; j < u.size(); ++j) {
      const double ref = dist(idx[i], idx[j]);
      if (ref < min_dist)
        continue;
      worst = std::max(worst, std::abs((u[i] - u[j]).norm() - ref) / ref);
    }
  return worst;
}

const Eigen::Matrix3d kTilt
  = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();

} // namespace

TEST(NeighbourGraph, SymmetricSortedAndConnected)
{
  Surface s = plane(20, 0.01, kTilt, Eigen::Vector3d(5, -3, 2));
  s.build(6);
  const NeighbourGraph& g = s.graph;
  ASSERT_EQ(g.size(), s.points.size());
  for (std::uint32_t i = 0; i < g.size(); ++i) {
    EXPECT_GE(g.degree(i), 6u);
    for (const std::uint32_t* j = g.begin(i); j != g.end(i); ++j) {
      EXPECT_NE(*j, i);
      if (j + 1 != g.end(i)) {
        EXPECT_LT(*j, *(j + 1));
      }
      EXPECT_TRUE(std::binary_search(g.begin(*j), g.end(*j), i)) << "not symmetric";
    }
  }
  EXPECT_NEAR(g.getMedianEdgeLength(), 0.01, 0.004);
  NeighbourGraph bad;
  EXPECT_FALSE(bad.build({}, 5));
  EXPECT_FALSE(bad.build(s.points, 0));
  EXPECT_EQ(bad.size(), 0u);
}

TEST(ExponentialMap, PlaneIsAnExactIsometry)
{
  Surface s = plane(40, 0.01, kTilt, Eigen::Vector3d(5, -3, 2));
  s.build();
  ExponentialMap map;
  map.setSurface(&s.graph, &s.points, &s.normals);
  map.setMaxPoints(200);
  const std::uint32_t seed = closestTo(s, Eigen::Vector3d(5, -3, 2).cast<float>());
  ASSERT_TRUE(map.compute(seed));
  ASSERT_EQ(map.size(), 200u);
  EXPECT_EQ(map.getIndices()[0], seed);
  EXPECT_EQ(map.getCoordinates()[0], Eigen::Vector2d::Zero());
  EXPECT_EQ(map.getNumberRescaled(), 0u);
  // Pairwise distances equal the 3D ones up to float input rounding.
  const auto euclid = [&](std::uint32_t i, std::uint32_t j) {
    return (s.points[i] - s.points[j]).cast<double>().norm();
  };
  EXPECT_LT(maxPairError(map, euclid, 0.005), 1e-4);
  // Orientation: CCW in u is CCW around the normal.
  const Eigen::Vector3d n = kTilt * Eigen::Vector3d::UnitZ();
  const auto& u = map.getCoordinates();
  const auto& idx = map.getIndices();
  for (std::size_t i = 1; i + 1 < map.size(); i += 7) {
    const Eigen::Vector2d a = u[i] - u[0], b = u[i + 1] - u[0];
    const Eigen::Vector3d A = (s.points[idx[i]] - s.points[seed]).cast<double>();
    const Eigen::Vector3d B = (s.points[idx[i + 1]] - s.points[seed]).cast<double>();
    const double c2 = a.x() * b.y() - a.y() * b.x();
    if (std::abs(c2) > 1e-7) {
      EXPECT_EQ(c2 > 0, A.cross(B).dot(n) > 0);
    }
  }
  // Distances are non-decreasing (Dijkstra order) and bound |u| from above.
  for (std::size_t i = 1; i < map.size(); ++i) {
    EXPECT_LE(map.getDistances()[i - 1], map.getDistances()[i]);
    EXPECT_LE(u[i].norm(), map.getDistances()[i] * (1 + 1e-6));
    EXPECT_LT(map.getParents()[i], i);
  }
}

TEST(ExponentialMap, CylinderIsNearlyIsometric)
{
  // Developable: the map should match the unrolled cylinder (R·θ, z).
  Surface s;
  const double R = 1.0, h = 0.02;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> j(-0.3, 0.3);
  std::vector<Eigen::Vector2d> unrolled;
  for (int a = -40; a <= 40; ++a)
    for (int b = -40; b <= 40; ++b) {
      const double th = h * (a + j(rng)) / R, z = h * (b + j(rng));
      s.points.emplace_back(static_cast<float>(R * std::cos(th)),
                            static_cast<float>(R * std::sin(th)), static_cast<float>(z));
      s.normals.emplace_back(static_cast<float>(std::cos(th)),
                             static_cast<float>(std::sin(th)), 0.f);
      unrolled.emplace_back(R * th, z);
    }
  s.build();
  const std::uint32_t seed = closestTo(s, Eigen::Vector3f(1, 0, 0));
  ExponentialMap map;
  map.setSurface(&s.graph, &s.points, &s.normals);
  map.setMaxPoints(400);
  ASSERT_TRUE(map.compute(seed));
  ASSERT_EQ(map.size(), 400u);
  const auto geodesic = [&](std::uint32_t i, std::uint32_t k) {
    return (unrolled[i] - unrolled[k]).norm();
  };
  const double err = maxPairError(map, geodesic, 3 * h);
  RecordProperty("max_pair_error", std::to_string(err));
  EXPECT_LT(err, 2e-3); // measured 1.2e-4
  EXPECT_EQ(map.getNumberRescaled(), 0u);
}

TEST(ExponentialMap, SphereDistortionGrowsWithRadius)
{
  const auto cloud = pcl_consensus::test::evenSphere(20000, 1.f, 0.2f, 4);
  Surface s;
  for (const auto& p : *cloud) {
    s.points.push_back(p.getVector3fMap());
    s.normals.push_back(p.getNormalVector3fMap());
  }
  s.build();
  ExponentialMap map;
  map.setSurface(&s.graph, &s.points, &s.normals);
  double previous = -1.0;
  for (const std::size_t k : {100u, 400u, 1600u}) {
    map.setMaxPoints(k);
    ASSERT_TRUE(map.compute(123));
    const auto& u = map.getCoordinates();
    const auto& idx = map.getIndices();
    // Stretch of the graph edges between mapped points, and radial error against the
    // true geodesic distance (the log map preserves it).
    double stretch = 0.0, radial = 0.0, rho = 0.0;
    std::size_t edges = 0;
    std::vector<int> pos(s.points.size(), -1);
    for (std::size_t i = 0; i < idx.size(); ++i)
      pos[idx[i]] = static_cast<int>(i);
    const Eigen::Vector3d xs = s.points[idx[0]].cast<double>();
    for (std::size_t i = 0; i < idx.size(); ++i) {
      const Eigen::Vector3d xi = s.points[idx[i]].cast<double>();
      const double g = std::acos(std::min(1.0, xi.dot(xs)));
      rho = std::max(rho, g);
      if (g > 0.05)
        radial = std::max(radial, std::abs(u[i].norm() - g) / g);
      for (const std::uint32_t* q = s.graph.begin(idx[i]); q != s.graph.end(idx[i]); ++q)
        if (pos[*q] > static_cast<int>(i)) {
          const double l = (xi - s.points[*q].cast<double>()).norm();
          stretch
            += std::abs((u[i] - u[static_cast<std::size_t>(pos[*q])]).norm() / l - 1);
          ++edges;
        }
    }
    stretch /= static_cast<double>(edges);
    RecordProperty("k" + std::to_string(k), "rho " + std::to_string(rho) + " stretch "
                                              + std::to_string(stretch) + " radial "
                                              + std::to_string(radial));
    // Tangential stretch of the true log map at radius ρ is ρ / sin ρ − 1 ≈ ρ²/6; the
    // mean over all edges stays below it.
    EXPECT_LT(stretch, rho / std::sin(rho) - 1.0 + 0.01) << "k " << k;
    EXPECT_LT(radial, 0.005) << "k " << k; // measured ≤ 1.1e-3
    EXPECT_GT(stretch, previous) << "k " << k;
    previous = stretch;
  }
  // The 1600-point patch (ρ ≈ 0.58) is visibly distorted (measured stretch 0.0009,
  // 0.0035, 0.0143 for k = 100, 400, 1600: ∝ ρ², as the log map's).
  EXPECT_GT(previous, 0.01);
}

TEST(ExponentialMap, DuplicatesAndFlippedNormalsAreHarmless)
{
  Surface s = plane(30, 0.01, kTilt, Eigen::Vector3d::Zero());
  const std::size_t base = s.points.size();
  for (std::size_t i = 0; i < base; i += 5) { // every fifth point twice
    s.points.push_back(s.points[i]);
    s.normals.push_back(s.normals[i]);
  }
  for (std::size_t i = 3; i < base; i += 10) // 10% of the normals flipped
    s.normals[i] = -s.normals[i];
  s.build(12);
  ExponentialMap map;
  map.setSurface(&s.graph, &s.points, &s.normals);
  map.setMaxPoints(300);
  ASSERT_TRUE(map.compute(closestTo(s, Eigen::Vector3f::Zero())));
  EXPECT_GT(map.getNumberDuplicates(), 0u);
  const auto euclid = [&](std::uint32_t i, std::uint32_t j) {
    return (s.points[i] - s.points[j]).cast<double>().norm();
  };
  EXPECT_LT(maxPairError(map, euclid, 0.005), 1e-4);
  // Duplicates share their u exactly.
  const auto& idx = map.getIndices();
  for (std::size_t i = 0; i < idx.size(); ++i)
    for (std::size_t j = 0; j < idx.size(); ++j)
      if (i != j && s.points[idx[i]] == s.points[idx[j]]) {
        EXPECT_EQ(map.getCoordinates()[i], map.getCoordinates()[j]);
      }
}

TEST(ExponentialMap, DistortionGuardRescalesToTheGraphDistance)
{
  Surface s = plane(30, 0.01, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  s.build();
  ExponentialMap map;
  map.setSurface(&s.graph, &s.points, &s.normals);
  map.setDistortionBounds(0.995, 1.0); // graph paths zig-zag: many |u| < 0.995 d
  ASSERT_TRUE(map.compute(closestTo(s, Eigen::Vector3f::Zero())));
  EXPECT_GT(map.getNumberRescaled(), 0u);
  for (std::size_t i = 1; i < map.size(); ++i) {
    const double r = map.getCoordinates()[i].norm(), d = map.getDistances()[i];
    EXPECT_TRUE(std::abs(r - d) <= 1e-9 * d
                || (r >= 0.995 * d * (1 - 1e-12) && r <= d * (1 + 1e-12)))
      << i;
  }
}

TEST(ExponentialMap, SmallComponentsBadSeedsAndDeterminism)
{
  Surface s = plane(8, 0.01, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  Surface far = plane(20, 0.01, Eigen::Matrix3d::Identity(), Eigen::Vector3d(10, 0, 0));
  s.points.insert(s.points.end(), far.points.begin(), far.points.end());
  s.normals.insert(s.normals.end(), far.normals.begin(), far.normals.end());
  s.build(6);
  ExponentialMap map;
  EXPECT_FALSE(map.compute(0)); // no surface
  map.setSurface(&s.graph, &s.points, &s.normals);
  ASSERT_TRUE(map.compute(0));
  EXPECT_EQ(map.size(), 64u); // the 8 × 8 component only
  EXPECT_FALSE(map.compute(static_cast<std::uint32_t>(s.points.size())));
  EXPECT_EQ(map.size(), 0u);
  map.setMaxPoints(1);
  ASSERT_TRUE(map.compute(70));
  ASSERT_EQ(map.size(), 1u);
  map.setMaxPoints(200);
  ASSERT_TRUE(map.compute(200));
  const auto first = map.getCoordinates();
  const auto first_idx = map.getIndices();
  ASSERT_TRUE(map.compute(70));
  ASSERT_TRUE(map.compute(200));
  EXPECT_EQ(map.getIndices(), first_idx);
  EXPECT_EQ(map.getCoordinates(), first);
  // A zero normal at the seed is refused.
  s.normals[5] = Eigen::Vector3f::Zero();
  EXPECT_FALSE(map.compute(5));
}

/** The queue (a decrease-key heap) must give exactly the Dijkstra freezing order with
 * ties broken by index, the same distances and the parents of the first strict
 * improvement: compared with a plain std::set Dijkstra on a grid without jitter, where
 * many points are at exactly the same graph distance. */
TEST(ExponentialMap, FreezingOrderIsDijkstraWithTiesByIndex)
{
  Surface s;
  const int m = 30;
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      s.points.emplace_back(0.01f * static_cast<float>(a), 0.01f * static_cast<float>(b),
                            0.f);
      s.normals.emplace_back(0.f, 0.f, 1.f);
    }
  s.build(8);
  ExponentialMap map;
  map.setSurface(&s.graph, &s.points, &s.normals);
  const std::size_t n = s.points.size();
  std::size_t ties = 0;
  for (const std::uint32_t seed : {0u, 17u, 465u, 899u}) {
    for (const std::size_t k : {std::size_t(1), std::size_t(50), std::size_t(200), n}) {
      map.setMaxPoints(k);
      ASSERT_TRUE(map.compute(seed));
      // Reference: tentative distances and parents, an ordered set of (distance, index).
      std::vector<double> dist(n, std::numeric_limits<double>::infinity());
      std::vector<std::uint32_t> parent(n, seed), slot(n, 0);
      std::vector<char> frozen(n, 0);
      std::set<std::pair<double, std::uint32_t>> open{{0.0, seed}};
      dist[seed] = 0.0;
      std::vector<std::uint32_t> order;
      std::vector<double> order_dist;
      std::vector<std::uint32_t> order_parent;
      while (!open.empty() && order.size() < k) {
        const auto [d, v] = *open.begin();
        open.erase(open.begin());
        frozen[v] = 1;
        slot[v] = static_cast<std::uint32_t>(order.size());
        order_parent.push_back(order.empty() ? 0u : slot[parent[v]]);
        order.push_back(v);
        order_dist.push_back(d);
        const float* len = s.graph.lengths(v);
        for (const std::uint32_t* w = s.graph.begin(v); w != s.graph.end(v); ++w, ++len) {
          const double nd = d + static_cast<double>(*len);
          if (frozen[*w] || !(nd < dist[*w]))
            continue;
          open.erase({dist[*w], *w});
          dist[*w] = nd;
          parent[*w] = v;
          open.insert({nd, *w});
        }
      }
      EXPECT_EQ(map.getIndices(), order) << "seed " << seed << " k " << k;
      EXPECT_EQ(map.getDistances(), order_dist) << "seed " << seed << " k " << k;
      EXPECT_EQ(map.getParents(), order_parent) << "seed " << seed << " k " << k;
      for (std::size_t i = 1; i < order_dist.size(); ++i)
        ties += order_dist[i] == order_dist[i - 1];
      EXPECT_TRUE(map.computeDistances(seed));
      EXPECT_EQ(map.getIndices(), order);
    }
  }
  EXPECT_GT(ties, 100u); // the grid does exercise the index tie-break
}
