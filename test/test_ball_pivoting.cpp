/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include "samplers/ball_pivoting_index.h"
#include <pcl_consensus/ball_pivoting.h>

#include "../examples/variable_density_cloud.h"
#include "cloud_generators.h"
#include "mesh_checks.h"

#include <pcl/io/ply_io.h>

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <set>
#include <string>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;

/** |a − b|² as BallPivotingIndex's searches compute it in float, dx² + (dy² + dz²):
 * Eigen's squaredNorm of a Vector3f on x86-64; Eigen with NEON sums (dx² + dy²) + dz², so
 * the brute-force references spell the order out (docs/platforms.md). */
float
indexDistance2(const Eigen::Vector3f& a, const Eigen::Vector3f& b)
{
  const Eigen::Vector3f d = a - b;
  return d.x() * d.x() + (d.y() * d.y() + d.z() * d.z());
}

Triangles
runBpa(const Cloud::ConstPtr& cloud, const std::vector<double>& radii)
{
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  bpa.setRadii(radii);
  Triangles tris;
  EXPECT_TRUE(bpa.reconstructTriangles(tris));
  return tris;
}

/** The guarantees of the issue, checked independently: manifold, oriented, no bow-tie,
 * agreeing with the normals, circumradius ≤ ball radius, empty balls.
 */
void
expectValidBpaMesh(const Cloud::ConstPtr& cloud, const Triangles& tris,
                   const std::vector<double>& radii)
{
  ASSERT_FALSE(tris.empty());
  const auto topo = test::countTopology(tris);
  EXPECT_EQ(topo.degenerate_faces, 0u);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_GE(test::normalAgreement(*cloud, tris), 0.999);
  const auto balls = test::checkBalls<pcl::PointNormal>(cloud, tris, radii);
  EXPECT_EQ(balls.circumradius_too_big, 0u);
  EXPECT_EQ(balls.ball_not_empty, 0u);
  for (const Triangle& t : tris)
    for (int k = 0; k < 3; ++k)
      ASSERT_LT(t[k], cloud->size());
}

double
coverage(const Cloud& cloud, const Triangles& tris)
{
  std::set<VertexIndex> used;
  for (const Triangle& t : tris)
    used.insert(t.v.begin(), t.v.end());
  return static_cast<double>(used.size()) / static_cast<double>(cloud.size());
}

TEST(BallPivoting, EvenSphereIsClosed)
{
  const std::size_t n = 3000;
  auto cloud = test::evenSphere(n);
  const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
  const std::vector<double> radii{1.2 * spacing};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  const auto topo = test::countTopology(tris);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.vertices_used, n);
  EXPECT_EQ(topo.euler, 2); // a closed genus-0 surface
  EXPECT_EQ(tris.size(), 2 * n - 4);
}

TEST(BallPivoting, PointsUnderAClosedFanAreNotAddedLater)
{
  // A closed sphere plus a small dense patch just beneath its surface (a second,
  // misregistered layer). The larger second radius must not mesh the patch or touch the
  // closed surface: the sphere stays closed and the patch points stay unused.
  const std::size_t n = 3000;
  auto cloud = test::evenSphere(n);
  const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
  auto cap = test::evenSphere(20000, 0.97f, 0.f, 5);
  for (const auto& p : *cap)
    if (p.z > 0.985f * 0.97f)
      cloud->push_back(p);
  ASSERT_GT(cloud->size(), n + 20);
  const std::vector<double> radii{1.2 * spacing, 2.5 * spacing};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  const auto topo = test::countTopology(tris);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.euler, 2);
  for (const Triangle& t : tris)
    for (int k = 0; k < 3; ++k)
      EXPECT_LT(t[k], n) << "a point under the closed surface was meshed";
}

TEST(BallPivoting, InwardNormalsFlipTheOrientation)
{
  // Inward normals flip every triangle: the ball rolls on the inside.
  auto cloud = test::evenSphere(2000, 1.f, 0.2f, 7);
  for (auto& p : *cloud) {
    p.normal_x = -p.normal_x;
    p.normal_y = -p.normal_y;
    p.normal_z = -p.normal_z;
  }
  const double spacing = std::sqrt(4.0 * M_PI / 2000.0);
  const std::vector<double> radii{1.5 * spacing};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  EXPECT_GT(coverage(*cloud, tris), 0.99);
}

TEST(BallPivoting, Torus)
{
  auto cloud = test::torus(150, 50);
  const std::vector<double> radii{0.05};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  EXPECT_GT(coverage(*cloud, tris), 0.99);
}

TEST(BallPivoting, OpenPatch)
{
  auto cloud = test::openPatch(1.f, 0.02f);
  const std::vector<double> radii{0.025};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  const auto topo = test::countTopology(tris);
  EXPECT_GT(coverage(*cloud, tris), 0.99);
  EXPECT_GT(topo.boundary_edges, 0u); // an open patch keeps its border
  EXPECT_EQ(topo.euler, 1);           // one disc: no holes, no handles
}

TEST(BallPivoting, VariableDensityMultiRadiusCoversMore)
{
  auto cloud = test::variableDensityStrip(0.01f);
  const std::vector<double> small{0.012};
  const std::vector<double> multi{0.012, 0.025, 0.05, 0.1, 0.15};
  const Triangles t_small = runBpa(cloud, small);
  const Triangles t_multi = runBpa(cloud, multi);
  expectValidBpaMesh(cloud, t_small, small);
  expectValidBpaMesh(cloud, t_multi, multi);
  const double c_small = coverage(*cloud, t_small), c_multi = coverage(*cloud, t_multi);
  EXPECT_GT(c_multi, c_small + 0.05);
  EXPECT_GT(c_multi, 0.98);
  // The small ball's mesh is kept: multi-radius only adds to it.
  EXPECT_GE(t_multi.size(), t_small.size());
}

TEST(BallPivoting, OverlappingLayersAreNotStacked)
{
  // Two registrations of one patch, 0.2 spacing apart (like merged scans): the covered
  // layer must not get a second sheet on top of the first.
  auto a = test::openPatch(1.f, 0.02f, 0.05f, 0.3f, 11);
  auto b = test::openPatch(1.f, 0.02f, 0.05f, 0.3f, 12);
  Cloud::Ptr both(new Cloud(*a));
  for (auto p : *b) {
    p.z += 0.004f;
    both->push_back(p);
  }
  const std::vector<double> radii{0.025, 0.04};
  const Triangles single = runBpa(a, radii);
  const Triangles layered = runBpa(both, radii);
  expectValidBpaMesh(both, layered, radii);
  EXPECT_LT(static_cast<double>(layered.size()),
            1.3 * static_cast<double>(single.size()));
}

TEST(BallPivoting, RadiusOrderDoesNotMatter)
{
  auto cloud = test::variableDensityStrip(0.02f, 1.f, 0.2f);
  const Triangles a = runBpa(cloud, {0.025, 0.1, 0.05});
  const Triangles b = runBpa(cloud, {0.1, 0.05, 0.025, 0.05});
  EXPECT_EQ(a, b);
}

Cloud::Ptr
loadBunny()
{
  const std::string dir = PCL_CONSENSUS_TEST_DATA_DIR;
  if (!std::filesystem::is_directory(dir))
    return nullptr;
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPLYFile(dir + "/bunny_34834_normals.ply", *cloud) != 0)
    return nullptr;
  return cloud;
}

TEST(BallPivoting, Bunny)
{
  if (!std::filesystem::is_directory(PCL_CONSENSUS_TEST_DATA_DIR))
    GTEST_SKIP() << "shared test data folder " << PCL_CONSENSUS_TEST_DATA_DIR
                 << " is missing";
  auto cloud = loadBunny();
  ASSERT_TRUE(cloud) << "cannot read bunny_34834_normals.ply";
  ASSERT_EQ(cloud->size(), 34834u);
  const std::vector<double> single{0.0015};
  const std::vector<double> multi{0.0015, 0.003, 0.006};
  const Triangles t_single = runBpa(cloud, single);
  const Triangles t_multi = runBpa(cloud, multi);
  expectValidBpaMesh(cloud, t_single, single);
  expectValidBpaMesh(cloud, t_multi, multi);
  EXPECT_GT(coverage(*cloud, t_single), 0.999);
  EXPECT_GT(coverage(*cloud, t_multi), coverage(*cloud, t_single));
}

TEST(BallPivoting, PolygonMeshAndPointsForms)
{
  auto cloud = test::openPatch(0.5f, 0.02f);
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  bpa.setRadius(0.025);
  pcl::PolygonMesh mesh;
  bpa.reconstruct(mesh);
  ASSERT_FALSE(mesh.polygons.empty());
  EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, cloud->size());
  Cloud points;
  std::vector<pcl::Vertices> polygons;
  bpa.reconstruct(points, polygons);
  ASSERT_EQ(points.size(), cloud->size());
  EXPECT_EQ(points[5].x, (*cloud)[5].x);
  ASSERT_EQ(polygons.size(), mesh.polygons.size());
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    ASSERT_EQ(polygons[i].vertices.size(), 3u);
    EXPECT_EQ(polygons[i].vertices, mesh.polygons[i].vertices);
  }
  // Re-running the same object gives the same mesh.
  pcl::PolygonMesh again;
  bpa.reconstruct(again);
  ASSERT_EQ(again.polygons.size(), mesh.polygons.size());
  for (std::size_t i = 0; i < again.polygons.size(); ++i)
    EXPECT_EQ(again.polygons[i].vertices, mesh.polygons[i].vertices);
}

TEST(BallPivoting, IndicesRestrictTheInput)
{
  auto cloud = test::openPatch(1.f, 0.02f);
  pcl::IndicesPtr half(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if ((*cloud)[i].x < 0.5f)
      half->push_back(static_cast<int>(i));
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  bpa.setIndices(half);
  bpa.setRadius(0.025);
  Triangles tris;
  ASSERT_TRUE(bpa.reconstructTriangles(tris));
  ASSERT_FALSE(tris.empty());
  const std::set<int> allowed(half->begin(), half->end());
  for (const Triangle& t : tris)
    for (int k = 0; k < 3; ++k)
      EXPECT_TRUE(allowed.count(static_cast<int>(t[k])));
  // Balls are empty of the indexed points only, so check topology here.
  const auto topo = test::countTopology(tris);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
}

TEST(BallPivoting, ErrorPathsGiveEmptyOutput)
{
  BallPivoting<pcl::PointNormal> bpa;
  pcl::PolygonMesh mesh;
  Triangles tris;
  // No input at all.
  bpa.setRadius(0.1);
  bpa.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  Cloud points;
  std::vector<pcl::Vertices> polygons;
  bpa.reconstruct(points, polygons);
  EXPECT_TRUE(polygons.empty());
  // Empty cloud.
  bpa.setInputCloud(Cloud::Ptr(new Cloud));
  bpa.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  // Bad radii.
  auto cloud = test::openPatch(0.3f, 0.02f);
  bpa.setInputCloud(cloud);
  for (double r : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    bpa.setRadius(r);
    bpa.reconstruct(mesh);
    EXPECT_TRUE(mesh.polygons.empty()) << r;
    EXPECT_EQ(mesh.cloud.data.size(), 0u) << r;
    EXPECT_FALSE(bpa.reconstructTriangles(tris)) << r;
    EXPECT_TRUE(tris.empty());
  }
  bpa.setRadii({});
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  bpa.setRadii({0.03, -1.0});
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  // Bad normal angle.
  bpa.setRadius(0.03);
  bpa.setMaxNormalAngle(0.0);
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  bpa.setMaxNormalAngle(M_PI / 2);
  EXPECT_TRUE(bpa.reconstructTriangles(tris));
  EXPECT_FALSE(tris.empty());
  // Missing normals: zero, then NaN.
  Cloud::Ptr no_normals(new Cloud(*cloud));
  for (auto& p : *no_normals)
    p.normal_x = p.normal_y = p.normal_z = 0.f;
  bpa.setInputCloud(no_normals);
  bpa.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  for (auto& p : *no_normals)
    p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(bpa.reconstructTriangles(tris));
  EXPECT_TRUE(tris.empty());
  // The plain function rejects bad radii too.
  BallPivotingIndex index;
  buildBallPivotingIndex(*cloud, nullptr, index);
  EXPECT_FALSE(ballPivot(index, {}, BallPivotingOptions(), tris));
  EXPECT_FALSE(
    ballPivot(index, {0.05, 0.02}, BallPivotingOptions(), tris)); // not ascending
  EXPECT_TRUE(ballPivot(index, {0.03}, BallPivotingOptions(), tris));
}

TEST(BallPivoting, DuplicatePointsKeepTheMeshValid)
{
  auto patch = test::openPatch(0.5f, 0.02f);
  Cloud::Ptr cloud(new Cloud);
  for (const auto& p : *patch)
    for (int copy = 0; copy < 3; ++copy)
      cloud->push_back(p);
  const Triangles tris = runBpa(cloud, {0.025});
  expectValidBpaMesh(cloud, tris, {0.025});
  // Every position is meshed (by one of its copies).
  std::set<std::size_t> positions;
  for (const Triangle& t : tris)
    for (int k = 0; k < 3; ++k)
      positions.insert(t[k] / 3);
  EXPECT_GT(static_cast<double>(positions.size()),
            0.99 * static_cast<double>(patch->size()));
}

TEST(BallPivoting, NanPointsAreSkipped)
{
  auto cloud = test::openPatch(0.5f, 0.02f);
  (*cloud)[3].x = std::numeric_limits<float>::quiet_NaN();
  (*cloud)[10].normal_z = std::numeric_limits<float>::quiet_NaN();
  const Triangles tris = runBpa(cloud, {0.025});
  ASSERT_FALSE(tris.empty());
  for (const Triangle& t : tris) {
    EXPECT_FALSE(t.contains(3));
    EXPECT_FALSE(t.contains(10));
  }
}

TEST(BallPivoting, PlainFunctionIsThreadSafeOnASharedIndex)
{
  auto cloud = test::torus(100, 40);
  BallPivotingIndex index;
  buildBallPivotingIndex(*cloud, nullptr, index);
  const std::vector<std::vector<double>> runs{{0.05}, {0.06}, {0.05, 0.08}, {0.07}};
  std::vector<Triangles> serial(runs.size()), parallel(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i)
    ASSERT_TRUE(ballPivot(index, runs[i], BallPivotingOptions(), serial[i]));
#pragma omp parallel for num_threads(2) schedule(dynamic, 1)
  for (int i = 0; i < static_cast<int>(runs.size()); ++i)
    ballPivot(index, runs[static_cast<std::size_t>(i)], BallPivotingOptions(),
              parallel[static_cast<std::size_t>(i)]);
  for (std::size_t i = 0; i < runs.size(); ++i)
    EXPECT_EQ(serial[i], parallel[i]);
}

template <typename PointT>
void
runOtherPointType()
{
  auto src = test::evenSphere(1000);
  typename pcl::PointCloud<PointT>::Ptr cloud(new pcl::PointCloud<PointT>);
  for (const auto& p : *src) {
    PointT q;
    q.getVector3fMap() = p.getVector3fMap();
    q.getNormalVector3fMap() = p.getNormalVector3fMap();
    cloud->push_back(q);
  }
  BallPivoting<PointT> bpa;
  bpa.setInputCloud(cloud);
  bpa.setRadius(1.2 * std::sqrt(4.0 * M_PI / 1000.0));
  pcl::PolygonMesh mesh;
  bpa.reconstruct(mesh);
  EXPECT_EQ(mesh.polygons.size(), 2u * 1000u - 4u);
}

TEST(BallPivoting, OtherPointTypes)
{
  runOtherPointType<pcl::PointXYZRGBNormal>();
  runOtherPointType<pcl::PointXYZINormal>();
}

TEST(BallPivotingIndex, RadiusSearchMatchesBruteForce)
{
  auto cloud = test::torus(60, 20);
  BallPivotingIndex index;
  buildBallPivotingIndex(*cloud, nullptr, index);
  ASSERT_EQ(index.size(), cloud->size());
  std::vector<std::uint32_t> found;
  for (std::uint32_t q = 0; q < index.size(); q += 37) {
    index.radiusSearch(index.point(q), 0.15f, found);
    std::set<VertexIndex> got;
    for (auto i : found)
      got.insert(index.cloudIndex(i));
    std::set<VertexIndex> want;
    for (std::size_t i = 0; i < cloud->size(); ++i)
      if (((*cloud)[i].getVector3fMap() - index.point(q)).squaredNorm() <= 0.15f * 0.15f)
        want.insert(static_cast<VertexIndex>(i));
    EXPECT_EQ(got, want);
    std::vector<float> knn;
    index.nearestDistances(q, 4, knn);
    ASSERT_EQ(knn.size(), 4u);
    std::vector<float> all;
    for (std::size_t i = 0; i < cloud->size(); ++i)
      if (i != index.cloudIndex(q))
        all.push_back(((*cloud)[i].getVector3fMap() - index.point(q)).norm());
    std::sort(all.begin(), all.end());
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(knn[static_cast<std::size_t>(k)], all[static_cast<std::size_t>(k)],
                  1e-6);
  }
}

// The k-NN search starts at the point's own leaf and climbs; its distances must be
// exactly those of a brute force (same float arithmetic), for k below, at and above the
// leaf size, on a cloud with stacked duplicates and a 100:1 density jump.
TEST(BallPivotingIndex, NearestDistancesEqualBruteForceExactly)
{
  Cloud::Ptr cloud(new Cloud);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 3000; ++i) {
    pcl::PointNormal p;
    const bool dense = i % 2 == 0;
    p.x = dense ? 0.1f * u(rng) : u(rng);
    p.y = dense ? 0.1f * u(rng) : u(rng);
    p.z = 0.01f * u(rng);
    p.normal_x = p.normal_y = 0.f;
    p.normal_z = 1.f;
    cloud->push_back(p);
    if (i % 97 == 0)
      for (int d = 0; d < 20; ++d) // a stack of duplicates, larger than a leaf
        cloud->push_back(p);
  }
  BallPivotingIndex index;
  buildBallPivotingIndex(*cloud, nullptr, index);
  ASSERT_EQ(index.size(), cloud->size());
  std::vector<float> knn, all;
  for (unsigned k : {1u, 6u, 12u, 13u, 40u}) {
    for (std::uint32_t q = 0; q < index.size(); q += 7) {
      index.nearestDistances(q, k, knn);
      all.clear();
      for (std::uint32_t j = 0; j < index.size(); ++j)
        if (j != q)
          all.push_back(indexDistance2(index.point(j), index.point(q)));
      std::sort(all.begin(), all.end());
      ASSERT_EQ(knn.size(), k);
      for (unsigned m = 0; m < k; ++m)
        ASSERT_EQ(knn[m], std::sqrt(all[m])) << "k " << k << " point " << q;
    }
  }
}

} // namespace

namespace {

/** Jittered grid of spacing \a s over [0, size]², normals +z. */
Cloud::Ptr
denseGrid(float size, float s)
{
  return test::openPatch(size, s, 0.f, 0.3f, 7);
}

} // namespace

TEST(BallPivotingIndex, HintedSearchReturnsWhatTheFullSearchReturns)
{
  // Three kinds of input: a torus, a 100:1 variable-density cloud with noise, and a
  // regular grid with duplicated points, whose coordinates tie at every split and whose
  // queries (centred on grid points, radius one step) put points exactly on the sphere
  // and on cell bounds. For every query the hinted search must give the same indices in
  // the same order, with the query's own point as hint, a neighbour's, or a far one.
  std::vector<Cloud::Ptr> clouds;
  clouds.push_back(test::torus(60, 20));
  clouds.emplace_back(new Cloud(
    examples::variableDensityCloud(20000, examples::DensityLayout::regions, 0.5)));
  Cloud::Ptr grid(new Cloud);
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      for (int dup = 0; dup < 1 + ((i + j) % 7 == 0); ++dup) {
        pcl::PointNormal p;
        p.getVector3fMap() = Eigen::Vector3f(0.01f * i, 0.01f * j, 0.f);
        p.getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
        grid->push_back(p);
      }
  clouds.push_back(grid);
  std::vector<std::uint32_t> full, hinted, buffer;
  std::size_t compared = 0, nonempty = 0;
  for (const auto& cloud : clouds) {
    BallPivotingIndex index;
    buildBallPivotingIndex(*cloud, nullptr, index);
    ASSERT_EQ(index.size(), cloud->size());
    const auto n = static_cast<std::uint32_t>(index.size());
    for (std::uint32_t q = 0; q < n; q += 13) {
      for (float radius : {0.f, 0.002f, 0.01f, 0.03f, 0.1f, 0.5f, 10.f}) {
        const Eigen::Vector3f c = index.point(q);
        index.radiusSearch(c, radius, full);
        for (std::uint32_t hint : {q, (q + 1) % n, (q + n / 2) % n, n + 5}) {
          index.radiusSearch(hint, c, radius, hinted);
          ASSERT_EQ(hinted, full) << "q " << q << " r " << radius << " hint " << hint;
          // The same query into one buffer shared by every query (it only grows).
          const std::size_t got = index.radiusSearchInto(hint, c, radius, buffer);
          ASSERT_EQ(std::vector<std::uint32_t>(buffer.begin(), buffer.begin() + got),
                    full);
          ++compared;
          nonempty += !full.empty();
        }
      }
    }
  }
  EXPECT_GT(compared, 10000u);
  EXPECT_GT(nonempty, compared / 2);
  // An empty index answers nothing, whatever the hint.
  BallPivotingIndex empty;
  empty.radiusSearch(3u, Eigen::Vector3f::Zero(), 1.f, hinted);
  EXPECT_TRUE(hinted.empty());
}

TEST(BallPivotingIndex, RadiusSearchEqualsTheScalarFloatTest)
{
  // The 4-wide leaf scan and box test must return exactly the points the plain float
  // test (p - c).squaredNorm() <= r² accepts, ascending. Adversarial input: integer grid
  // points whose distances to integer centres are exact, with radii that put many of
  // them exactly on the sphere (3-4-5 triangles) and one float ulp inside or outside it;
  // duplicates; the same shapes scaled to huge (1e15: squares near 1e32) and tiny (1e-21:
  // squares in the denormal range) coordinates; odd leaf sizes.
  std::vector<std::uint32_t> got, want, hinted;
  std::size_t compared = 0, on_sphere = 0;
  for (float scale : {1.f, 1e15f, 1e-21f}) {
    Cloud cloud;
    for (int i = -6; i <= 6; ++i)
      for (int j = -6; j <= 6; ++j)
        for (int k = -2; k <= 2; ++k)
          for (int dup = 0; dup < 1 + ((i * 7 + j * 3 + k) % 5 == 0); ++dup) {
            pcl::PointNormal p;
            p.getVector3fMap() = scale * Eigen::Vector3f(i, j, 0.5f * k);
            p.getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
            cloud.push_back(p);
          }
    BallPivotingIndex index;
    buildBallPivotingIndex(cloud, nullptr, index);
    ASSERT_EQ(index.size(), cloud.size());
    const auto n = static_cast<std::uint32_t>(index.size());
    for (std::uint32_t q = 0; q < n; q += 7) {
      for (float unit_r : {0.f, 1.f, 2.f, 5.f, 5.5f, 13.f}) {
        const float base = scale * unit_r;
        for (float radius :
             {base, std::nextafter(base, 0.f), std::nextafter(base, 1e30f)}) {
          const Eigen::Vector3f c = index.point(q);
          const float r2 = radius * radius;
          want.clear();
          for (std::uint32_t i = 0; i < n; ++i) {
            const float d2 = indexDistance2(index.point(i), c);
            if (d2 <= r2)
              want.push_back(i);
            on_sphere += d2 == r2 && r2 > 0.f;
          }
          index.radiusSearch(c, radius, got);
          ASSERT_EQ(got, want) << "scale " << scale << " q " << q << " r " << radius;
          index.radiusSearch(q, c, radius, hinted);
          ASSERT_EQ(hinted, want) << "scale " << scale << " q " << q << " r " << radius;
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(on_sphere, 1000u); // the boundary case is exercised
  // Random float coordinates, radii within a few ulps of a point's distance: there the
  // order of the float sum decides (the test fails for (x² + y²) + z²).
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  Cloud cloud;
  for (int i = 0; i < 3000; ++i) {
    pcl::PointNormal p;
    p.getVector3fMap() = Eigen::Vector3f(unit(rng), unit(rng), 0.2f * unit(rng));
    p.getNormalVector3fMap() = Eigen::Vector3f::UnitZ();
    cloud.push_back(p);
  }
  BallPivotingIndex index;
  buildBallPivotingIndex(cloud, nullptr, index);
  const auto n = static_cast<std::uint32_t>(index.size());
  std::size_t order_matters = 0;
  for (int t = 0; t < 400; ++t) {
    const Eigen::Vector3f c(0.5f * unit(rng), 0.5f * unit(rng), 0.1f * unit(rng));
    const std::uint32_t j = static_cast<std::uint32_t>(t * 7) % n;
    float radius = std::sqrt(indexDistance2(index.point(j), c));
    for (int step = -3; step <= 3; ++step) {
      const float rs = step < 0 ? std::nextafter(radius, 0.f) : radius;
      radius = rs;
      const float r2 = radius * radius;
      want.clear();
      for (std::uint32_t i = 0; i < n; ++i) {
        const Eigen::Vector3f d = index.point(i) - c;
        const float d2 = indexDistance2(index.point(i), c);
        if (d2 <= r2)
          want.push_back(i);
        order_matters
          += (d2 <= r2) != ((d.x() * d.x() + d.y() * d.y()) + d.z() * d.z() <= r2);
      }
      index.radiusSearch(c, radius, got);
      ASSERT_EQ(got, want) << "t " << t << " r " << radius;
      index.radiusSearch(j, c, radius, hinted);
      ASSERT_EQ(hinted, want) << "t " << t << " r " << radius;
      if (step >= 0)
        radius = std::nextafter(radius, 2.f);
    }
  }
  EXPECT_GT(order_matters, 10u);
}

TEST(BallPivotingIndex, ParallelBuildIsTheSerialTree)
{
  // Above 2^15 points the halves of large nodes are built as tasks: the tree must be the
  // serial one, which shows in the leaf order of the points and in the order every
  // query returns them (the traversal order of the tree).
  for (std::size_t n : {40000u, 70001u}) {
    Cloud::Ptr cloud(new Cloud(
      examples::variableDensityCloud(n, examples::DensityLayout::regions, 0.5)));
    BallPivotingIndex one, two;
    buildBallPivotingIndex(*cloud, nullptr, one, nullptr, nullptr, 1);
    buildBallPivotingIndex(*cloud, nullptr, two, nullptr, nullptr, 2);
    ASSERT_EQ(one.size(), two.size());
    for (std::uint32_t i = 0; i < one.size(); ++i) {
      ASSERT_EQ(one.cloudIndex(i), two.cloudIndex(i)) << i;
      ASSERT_EQ(one.point(i), two.point(i)) << i;
      ASSERT_EQ(one.normal(i), two.normal(i)) << i;
      for (int a = 0; a < 3; ++a) // the search arrays hold the same floats
        ASSERT_EQ(two.coordinate(a, i), two.point(i)[a]) << i;
    }
    std::vector<std::uint32_t> a, b;
    std::mt19937 rng(3);
    std::uniform_int_distribution<std::uint32_t> pick(0, one.size() - 1);
    std::size_t returned = 0;
    for (int q = 0; q < 2000; ++q) {
      const std::uint32_t i = pick(rng);
      const float radius = 0.002f * static_cast<float>(q % 20 + 1);
      one.radiusSearch(one.point(i), radius, a);
      two.radiusSearch(two.point(i), radius, b);
      ASSERT_EQ(a, b) << q;
      one.radiusSearch(i, one.point(i), radius, a);
      two.radiusSearch(i, two.point(i), radius, b);
      ASSERT_EQ(a, b) << q;
      returned += a.size();
    }
    EXPECT_GT(returned, 20000u);
  }
}

TEST(BallPivotingIndex, SpacingAndScaleDoNotDependOnTheThreadCount)
{
  Cloud::Ptr cloud(new Cloud(
    examples::variableDensityCloud(20000, examples::DensityLayout::regions, 0.5)));
  BallPivotingIndex one, two;
  buildBallPivotingIndex(*cloud, nullptr, one);
  buildBallPivotingIndex(*cloud, nullptr, two);
  one.computeSpacing(6, 1);
  two.computeSpacing(6, 2);
  one.computeScale(1);
  two.computeScale(2);
  ASSERT_TRUE(one.hasScale() && two.hasScale());
  EXPECT_EQ(one.referenceSpacing(), two.referenceSpacing());
  std::size_t distinct_scales = 0;
  for (std::uint32_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(one.spacing(i), two.spacing(i)) << i;
    ASSERT_EQ(one.scale(i), two.scale(i)) << i;
    distinct_scales += one.scale(i) != one.scale(0);
  }
  EXPECT_GT(distinct_scales, one.size() / 2); // the scales follow the density
}

TEST(BallPivoting, LargeBallOnADenseGridStaysValid)
{
  // A ball 6 spacings wide: the pivot reads only the points near the ball's path, which
  // must still give the exact first hit (every ball empty, manifold, oriented).
  auto cloud = denseGrid(0.3f, 0.005f);
  const std::vector<double> radii{0.03};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  EXPECT_GT(coverage(*cloud, tris), 0.95);
}

TEST(BallPivoting, OverfullPivotsAreCountedAndWarned)
{
  auto cloud = denseGrid(0.3f, 0.005f); // 3,721 points
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  EXPECT_EQ(bpa.getOverfullPivots(), 0u);
  Triangles tris;
  // r = 0.006: a 2r query holds ~20 points, far below the bound.
  bpa.setRadius(0.006);
  ASSERT_TRUE(bpa.reconstructTriangles(tris));
  EXPECT_EQ(bpa.getOverfullPivots(), 0u);
  EXPECT_GT(bpa.getStats().pivots, 0u);
  EXPECT_GT(bpa.getStats().seed_attempts, 0u);
  // r = 0.06 (12 spacings): a seed's 2r query holds ~1,800 points > 1,024.
  bpa.setRadius(0.06);
  ASSERT_TRUE(bpa.reconstructTriangles(tris));
  EXPECT_GT(bpa.getOverfullPivots(), 0u);
  EXPECT_LE(bpa.getOverfullPivots(),
            bpa.getStats().pivots + bpa.getStats().seed_attempts);
  // The cap at 3 spacings removes them: no ball is larger than 3 × the 6-NN distance.
  bpa.setMaxSpacingRatio(3.0);
  ASSERT_TRUE(bpa.reconstructTriangles(tris));
  EXPECT_EQ(bpa.getOverfullPivots(), 0u);
  EXPECT_GT(coverage(*cloud, tris), 0.95);
}

TEST(BallPivoting, SpacingCapBoundsEveryTriangle)
{
  // Two regions 100:1 in density; one large radius chosen for the sparse side.
  auto cloud = test::variableDensityStrip(0.005f, 1.f, 0.2f);
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(cloud);
  bpa.setRadius(0.06);
  bpa.setMaxSpacingRatio(2.0);
  Triangles capped;
  ASSERT_TRUE(bpa.reconstructTriangles(capped));
  const auto topo = test::countTopology(capped);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_GE(test::normalAgreement(*cloud, capped), 0.999);
  // A triangle's circumradius is at most its ball's radius: r, and 2 × the largest 6-NN
  // distance of the points that ball rested on (the seed, or the pivoted edge and its
  // old apex). Along this strip the spacing changes by < 2× between neighbours, so at the
  // dense end every circumradius stays within 2 · 2 × the triangle's own largest spacing
  // — far below r = 0.06, which the plain algorithm would use there.
  BallPivotingIndex index;
  buildBallPivotingIndex(*cloud, nullptr, index);
  index.computeSpacing(6);
  std::vector<float> sp(cloud->size(), 0.f);
  for (std::uint32_t i = 0; i < index.size(); ++i)
    sp[index.cloudIndex(i)] = index.spacing(i);
  std::size_t small_in_dense = 0, dense = 0;
  for (const Triangle& t : capped) {
    const Eigen::Vector3f a = (*cloud)[t[0]].getVector3fMap(),
                          b = (*cloud)[t[1]].getVector3fMap(),
                          c = (*cloud)[t[2]].getVector3fMap();
    const double R = geometry::circumradius(a, b, c);
    EXPECT_LE(R, 0.06 * (1.0 + 1e-6));
    if (a.x() < 0.2f && b.x() < 0.2f && c.x() < 0.2f) { // the dense end
      ++dense;
      const float s = std::max({sp[t[0]], sp[t[1]], sp[t[2]]});
      small_in_dense += R <= 2.0 * 2.0 * s; // allowing the neighbour's spacing
    }
  }
  ASSERT_GT(dense, 100u);
  EXPECT_EQ(small_in_dense, dense);
  // Off, the same radius bridges the dense end with triangles up to r.
  bpa.setMaxSpacingRatio(0.0);
  Triangles plain;
  ASSERT_TRUE(bpa.reconstructTriangles(plain));
  EXPECT_GE(coverage(*cloud, capped), coverage(*cloud, plain) - 0.02);
}

TEST(BallPivoting, ScanLinesAreSeededAcrossLines)
{
  // Lines 8 spacings apart, dense along them: a seed's natural neighbours on the next
  // line are ~16th-20th nearest, inside the seed candidate bound.
  using pcl_consensus::examples::DensityLayout;
  Cloud::Ptr cloud(
    new Cloud(examples::variableDensityCloud(4000, DensityLayout::scan_lines)));
  const double s = std::sqrt(1.0 / (8.0 * 4000.0));
  const std::vector<double> radii{5.0 * s};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  EXPECT_GT(coverage(*cloud, tris), 0.9);
}

TEST(BallPivoting, SeedWhoseBackBallIsFullIsStillFound)
{
  // v, a, b and a point p under them: p lies inside the ball through v, a, b on the back
  // side but not in the one on the front (the +z normals' side). The seed's pre-test of a
  // pair rejects it only when both balls hold a point, so (v, a, b) must be found, once,
  // facing +z.
  auto cloud = std::make_shared<Cloud>();
  auto add = [&](float x, float y, float z) {
    pcl::PointNormal p;
    p.x = x;
    p.y = y;
    p.z = z;
    p.normal_x = 0.f;
    p.normal_y = 0.f;
    p.normal_z = 1.f;
    cloud->push_back(p);
  };
  add(0.f, 0.f, 0.f);
  add(1.f, 0.f, 0.f);
  add(0.f, 1.f, 0.f);
  add(0.3f, 0.3f, -0.5f);
  const Triangles tris = runBpa(cloud, {1.0});
  std::size_t found = 0;
  for (const Triangle& t : tris)
    found += t.canonical() == Triangle(0, 1, 2);
  EXPECT_EQ(found, 1u);
  expectValidBpaMesh(cloud, tris, {1.0});
}

TEST(BallPivoting, NoisyVariableDensityIsValidAndDeterministic)
{
  // Noise of half the local spacing along the normals: most seeds fail (the case the
  // seed shortcuts are for), and every kept triangle must still have an empty ball.
  auto cloud = std::make_shared<Cloud>(
    examples::variableDensityCloud(20000, examples::DensityLayout::regions, 0.5));
  const std::vector<double> radii{0.01, 0.02};
  const Triangles tris = runBpa(cloud, radii);
  expectValidBpaMesh(cloud, tris, radii);
  EXPECT_GT(coverage(*cloud, tris), 0.5);
  EXPECT_EQ(runBpa(cloud, radii), tris);
}

TEST(BallPivotingIndex, ScaleIsOneOnEvenInputAndFollowsTheDensity)
{
  // Even: every smoothed spacing is the median's, within the jitter.
  auto even = test::openPatch(0.6f, 0.01f, 0.f);
  BallPivotingIndex index;
  buildBallPivotingIndex(*even, nullptr, index);
  index.computeScale();
  EXPECT_FALSE(index.hasScale()); // needs the spacings first
  EXPECT_EQ(index.scale(0), 1.f);
  index.computeSpacing(6);
  index.computeScale();
  ASSERT_TRUE(index.hasScale());
  EXPECT_NEAR(index.referenceSpacing(), std::sqrt(2.f) * 0.01f, 0.004f);
  std::size_t near_one = 0;
  for (std::uint32_t i = 0; i < index.size(); ++i)
    near_one += std::abs(index.scale(i) - 1.f) < 0.2f;
  EXPECT_GT(near_one, index.size() * 95 / 100);
  // Along a strip whose spacing grows 10× the scale grows with it, smoothly: between
  // x = 0.1 and x = 0.9 the spacing grows 10^0.8 = 6.3×.
  auto strip = test::variableDensityStrip(0.005f, 1.f, 0.2f);
  buildBallPivotingIndex(*strip, nullptr, index);
  index.computeSpacing(6);
  index.computeScale();
  ASSERT_TRUE(index.hasScale());
  double near_lo = 0.0, near_hi = 0.0;
  std::size_t n_lo = 0, n_hi = 0;
  for (std::uint32_t i = 0; i < index.size(); ++i) {
    const Eigen::Vector3f& p = index.point(i);
    if (p.y() < 0.03f || p.y() > 0.17f)
      continue; // away from the strip's long borders
    if (std::abs(p.x() - 0.1f) < 0.03f) {
      near_lo += index.scale(i);
      ++n_lo;
    } else if (std::abs(p.x() - 0.9f) < 0.05f) {
      near_hi += index.scale(i);
      ++n_hi;
    }
  }
  ASSERT_GT(n_lo, 10u);
  ASSERT_GT(n_hi, 3u);
  const double ratio = (near_hi / n_hi) / (near_lo / n_lo);
  EXPECT_GT(ratio, 4.0);
  EXPECT_LT(ratio, 9.0);
  // Rebuilding drops the scales with the spacings.
  buildBallPivotingIndex(*even, nullptr, index);
  EXPECT_FALSE(index.hasScale());
}

TEST(BallPivoting, BallsScaledWithTheSpacingMeshBothEndsOfAStrip)
{
  // Spacing 0.005 → 0.05 along x. One pass at r = 1.2 × the median smoothed spacing:
  // absolute, the ball is too small for the sparse end; scaled, every part gets a ball
  // sized to its own spacing, so the whole strip is meshed, and the output keeps every
  // guarantee (manifold, oriented, the same on every run).
  auto cloud = test::variableDensityStrip(0.005f, 1.f, 0.2f);
  BallPivotingIndex index;
  buildBallPivotingIndex(*cloud, nullptr, index);
  index.computeSpacing(6);
  index.computeScale();
  ASSERT_TRUE(index.hasScale());
  const double r = 1.2 * index.referenceSpacing();
  BallPivotingOptions options;
  Triangles plain, scaled, again;
  ASSERT_TRUE(ballPivot(index, {r}, options, plain));
  options.scale_with_spacing = true;
  BallPivotingStats stats;
  ASSERT_TRUE(ballPivot(index, {r}, options, scaled, &stats));
  ASSERT_TRUE(ballPivot(index, {r}, options, again));
  EXPECT_EQ(scaled, again);
  const auto topo = test::countTopology(scaled);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_GE(test::normalAgreement(*cloud, scaled), 0.999);
  EXPECT_GT(coverage(*cloud, scaled), 0.97);
  EXPECT_GT(coverage(*cloud, scaled), coverage(*cloud, plain) + 0.05);
  EXPECT_EQ(stats.overfull, 0u);
  // Without scales in the index the option is ignored: the plain pass.
  buildBallPivotingIndex(*cloud, nullptr, index);
  ASSERT_TRUE(ballPivot(index, {r}, options, again));
  EXPECT_EQ(again, plain);
}
