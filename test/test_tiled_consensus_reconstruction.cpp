/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include "cloud_generators.h"
#include "mesh_checks.h"
#include "shared_data.h"

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <random>

using namespace pcl_consensus;
using pcl_consensus::test::countTopology;

namespace {
std::size_t
used(const Triangles& t, std::size_t n)
{
  std::vector<bool> u(n, false);
  std::size_t k = 0;
  for (const Triangle& f : t)
    for (VertexIndex v : f.v)
      if (!u[v]) {
        u[v] = true;
        ++k;
      }
  return k;
}
std::size_t
clashingFaces(const pcl::PointCloud<pcl::PointNormal>& cloud, const Triangles& tris)
{
  std::vector<Eigen::Vector3f> positions;
  for (const auto& p : cloud)
    positions.push_back(p.getVector3fMap());
  return countClashingFaces(positions, tris);
}
/** Boundary edges whose midpoint passes \a where. */
template <typename Where>
std::size_t
boundaryEdgesWhere(const Triangles& tris, const pcl::PointCloud<pcl::PointNormal>& cloud,
                   Where where)
{
  std::map<std::pair<VertexIndex, VertexIndex>, int> edges;
  for (const Triangle& f : tris)
    for (int k = 0; k < 3; ++k)
      ++edges[{std::min(f.v[k], f.v[(k + 1) % 3]), std::max(f.v[k], f.v[(k + 1) % 3])}];
  std::size_t n = 0;
  for (const auto& e : edges)
    n += e.second == 1
         && where(Eigen::Vector3f(0.5f
                                  * (cloud[e.first.first].getVector3fMap()
                                     + cloud[e.first.second].getVector3fMap())));
  return n;
}
/** Boundary edges whose midpoint lies in some band: cracks the stitching left. */
std::size_t
bandBoundaryEdges(const TiledConsensusReconstruction<pcl::PointNormal>& t,
                  const pcl::PointCloud<pcl::PointNormal>& cloud)
{
  std::map<std::pair<VertexIndex, VertexIndex>, int> edges;
  for (const Triangle& f : t.getTriangles())
    for (int k = 0; k < 3; ++k)
      ++edges[{std::min(f.v[k], f.v[(k + 1) % 3]), std::max(f.v[k], f.v[(k + 1) % 3])}];
  std::size_t n = 0;
  for (const auto& e : edges) {
    if (e.second != 1)
      continue;
    const Eigen::Vector3f m = 0.5f
                              * (cloud[e.first.first].getVector3fMap()
                                 + cloud[e.first.second].getVector3fMap());
    for (const TileFace& f : t.getFaces())
      if (inTileBand(f, m, f.width)) {
        ++n;
        break;
      }
  }
  return n;
}
} // namespace

TEST(TiledConsensusReconstruction, SlabsCloseASphereExactly)
{
  const auto cloud = pcl_consensus::test::evenSphere(12000);
  TiledConsensusReconstruction<pcl::PointNormal> t;
  t.setInputCloud(cloud);
  t.setTilingMode(TilingMode::Slabs);
  t.setTargetPointsPerCell(3000);
  pcl::PolygonMesh mesh;
  t.reconstruct(mesh);
  EXPECT_EQ(t.getCells().size(), 4u);
  const auto topo = countTopology(t.getTriangles());
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  // No crack along the three cut planes: closed, every point used, Euler 2.
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(used(t.getTriangles(), cloud->size()), cloud->size());
  EXPECT_EQ(topo.euler, 2);
  EXPECT_EQ(mesh.polygons.size(), t.getTriangles().size());
  EXPECT_EQ(t.getFaceScores().size(), t.getTriangles().size());
  EXPECT_EQ(t.getTriangleOrigins().size(), t.getTriangles().size());
}

TEST(TiledConsensusReconstruction, OctreeIsGloballyManifoldAndThreadIndependent)
{
  const auto cloud = pcl_consensus::test::torus(160, 60);
  std::vector<Triangles> results;
  for (unsigned threads : {1u, 2u}) {
    TiledConsensusReconstruction<pcl::PointNormal> t;
    t.setInputCloud(cloud);
    t.setTargetPointsPerCell(1500);
    t.setNumberOfThreads(threads);
    pcl::PolygonMesh mesh;
    t.reconstruct(mesh);
    EXPECT_GE(t.getCells().size(), 8u);
    results.push_back(t.getTriangles());
    const auto topo = countTopology(t.getTriangles());
    EXPECT_EQ(topo.same_direction_pairs, 0u);
    EXPECT_EQ(topo.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.nonmanifold_vertices, 0u);
    EXPECT_GE(static_cast<double>(used(t.getTriangles(), cloud->size())),
              0.995 * cloud->size());
    EXPECT_GE(pcl_consensus::test::normalAgreement(*cloud, t.getTriangles()), 0.999);
    EXPECT_EQ(bandBoundaryEdges(t, *cloud), 0u); // no crack along the cell faces
  }
  EXPECT_EQ(results[0], results[1]);
}

TEST(TiledConsensusReconstruction, CrossingBandsCloseASphere)
{
  // A 2×2 grid: two cut planes cross at the poles, where stitches meet stitches.
  const auto cloud = pcl_consensus::test::evenSphere(20000);
  TiledConsensusReconstruction<pcl::PointNormal> t;
  t.setInputCloud(cloud);
  t.setTilingMode(TilingMode::Grid);
  t.setGridDivisions(Eigen::Vector3i(2, 2, 1));
  pcl::PolygonMesh mesh;
  t.reconstruct(mesh);
  const auto topo = countTopology(t.getTriangles());
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.euler, 2);
  EXPECT_EQ(bandBoundaryEdges(t, *cloud), 0u);
}

/** A unit sphere of \a n points with radial noise (σ = \a noise spacings) and normals
 * tilted by the same noise: scanner-like data whose ball-pivoting meshes have holes. */
pcl::PointCloud<pcl::PointNormal>::Ptr
noisySphere(std::size_t n, float noise, std::uint32_t seed)
{
  auto cloud = pcl_consensus::test::evenSphere(n, 1.f, 0.5f, seed);
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  const float spacing = std::sqrt(4.f * static_cast<float>(M_PI) / static_cast<float>(n));
  for (auto& p : *cloud) {
    const Eigen::Vector3f dir = p.getVector3fMap().normalized();
    p.getVector3fMap() = dir * (1.f + noise * spacing * g(rng));
    const Eigen::Vector3f tilt(g(rng), g(rng), g(rng));
    p.getNormalVector3fMap() = (dir + noise * tilt).normalized();
  }
  return cloud;
}

TEST(TiledConsensusReconstruction, NoisyCellsZipIntoOneSheet)
{
  // Noisy data: the stitches alone leave every cell its own component (no candidate
  // pair crosses the band's crack); zipping joins them, manifold and oriented.
  const auto cloud = noisySphere(30000, 0.3f, 4);
  std::size_t largest[2];
  for (const bool zip : {false, true}) {
    TiledConsensusReconstruction<pcl::PointNormal> t;
    t.setInputCloud(cloud);
    t.setTargetPointsPerCell(4000);
    t.setSeamZipping(zip);
    pcl::PolygonMesh mesh;
    t.reconstruct(mesh);
    ASSERT_GE(t.getCells().size(), 8u);
    const auto topo = countTopology(t.getTriangles());
    EXPECT_EQ(topo.same_direction_pairs, 0u) << zip;
    EXPECT_EQ(topo.nonmanifold_edges, 0u) << zip;
    EXPECT_EQ(topo.nonmanifold_vertices, 0u) << zip;
    EXPECT_GE(pcl_consensus::test::normalAgreement(*cloud, t.getTriangles()), 0.99);
    largest[zip] = pcl_consensus::test::largestComponentFaces(t.getTriangles());
    std::cout << "[ NOTE     ] zip " << zip << ": largest component " << largest[zip]
              << " of " << t.getTriangles().size() << " faces, boundary edges "
              << topo.boundary_edges << "\n";
    if (zip) {
      EXPECT_GE(static_cast<double>(largest[1]), 0.97 * t.getTriangles().size());
    }
  }
  EXPECT_LT(largest[0], largest[1]);
}

TEST(TiledConsensusReconstruction, BadSettingsGiveAnEmptyMesh)
{
  const auto cloud = pcl_consensus::test::evenSphere(2000);
  TiledConsensusReconstruction<pcl::PointNormal> t;
  t.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  t.setBandWidth(0.0);
  t.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  t.setBandWidth(0.075);
  t.setTargetPointsPerCell(3);
  t.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  t.setTargetPointsPerCell(500);
  t.reconstruct(mesh);
  EXPECT_FALSE(mesh.polygons.empty());
}

TEST(TiledConsensusReconstruction, DefaultCellsMeshACleanSheetInOnePiece)
{
  // A clean open sheet cut into cells: with the defaults (tangent-Delaunay cells) the
  // stitches and the zipper leave one piece, manifold, oriented, free of clashes, the
  // same for any thread count.
  const auto cloud = pcl_consensus::test::openPatch(1.f, 0.01f); // 101 × 101 points
  std::vector<Triangles> results;
  for (unsigned threads : {1u, 2u, 4u}) {
    TiledConsensusReconstruction<pcl::PointNormal> t;
    t.setInputCloud(cloud);
    t.setTargetPointsPerCell(1500);
    t.setNumberOfThreads(threads);
    pcl::PolygonMesh mesh;
    t.reconstruct(mesh);
    ASSERT_GE(t.getCells().size(), 8u);
    const Triangles& tris = t.getTriangles();
    results.push_back(tris);
    const auto topo = countTopology(tris);
    EXPECT_EQ(topo.same_direction_pairs, 0u);
    EXPECT_EQ(topo.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.nonmanifold_vertices, 0u);
    EXPECT_EQ(pcl_consensus::test::largestComponentFaces(tris), tris.size());
    EXPECT_EQ(clashingFaces(*cloud, tris), 0u);
    EXPECT_GE(static_cast<double>(used(tris, cloud->size())), 0.995 * cloud->size());
    EXPECT_GE(pcl_consensus::test::normalAgreement(*cloud, tris), 0.999);
    // Away from the sheet's own border only a few small holes stay open: the octree
    // also cuts the sheet along z = 0, whose band then holds most of it, and where the
    // x faces' doubled bands end inside it three 5-edge holes are left (15 edges; the
    // stitches run without the extraction's hole filling, docs/design.md §4.9).
    const auto inner = [](const Eigen::Vector3f& m) {
      return m.x() > 0.03f && m.x() < 0.97f && m.y() > 0.03f && m.y() < 0.97f;
    };
    EXPECT_EQ(boundaryEdgesWhere(tris, *cloud, inner), 0u);
    EXPECT_GT(boundaryEdgesWhere(tris, *cloud, [](const auto&) { return true; }), 0u);
  }
  EXPECT_EQ(results[0], results[1]);
  EXPECT_EQ(results[0], results[2]);
}

TEST(TiledConsensusReconstruction, ClosersOfBandHolesNeverCrossTheMesh)
{
  // Tangent-Delaunay cells on the shared multi-scan data: a crop of the scans, several
  // cells. A band's three-edge closer over a fold of a cell's mesh crossed it (4
  // intersecting faces on the whole scans) before the closers passed the clash filter.
  const std::string xz
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/bunny_scans_362272_normals.ply.xz";
  pcl::PointCloud<pcl::PointNormal> scans;
  const pcl_consensus::test::XzRead read = pcl_consensus::test::readXzCloud(xz, scans);
  if (!read.skip.empty())
    GTEST_SKIP() << read.skip;
  ASSERT_TRUE(read.ok) << read.error;
  // A 6 cm box of the back of the head, several scans deep (37k points), where the
  // closer crossed on the whole scans.
  const Eigen::Vector3f centre(-0.0247f, 0.0952f, 0.0444f);
  auto crop = std::make_shared<pcl::PointCloud<pcl::PointNormal>>();
  for (const auto& p : scans)
    if (((p.getVector3fMap() - centre).array().abs() < 0.03f).all())
      crop->push_back(p);
  std::cout << "[ NOTE     ] crop " << crop->size() << " points\n";
  TiledConsensusReconstruction<pcl::PointNormal> t;
  t.setInputCloud(crop);
  t.setTargetPointsPerCell(6000);
  pcl::PolygonMesh mesh;
  t.reconstruct(mesh);
  ASSERT_GE(t.getCells().size(), 4u);
  const Triangles& tris = t.getTriangles();
  const auto topo = countTopology(tris);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_EQ(clashingFaces(*crop, tris), 0u);
  EXPECT_GE(static_cast<double>(used(tris, crop->size())), 0.99 * crop->size());
}
