/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/consensus_reconstruction.h>

#include "cloud_generators.h"
#include "mesh_checks.h"

#include <pcl/conversions.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <limits>

using namespace pcl_consensus;
using pcl_consensus::test::countTopology;

namespace {

Triangles
toTriangles(const std::vector<pcl::Vertices>& polygons)
{
  Triangles t;
  for (const pcl::Vertices& p : polygons) {
    EXPECT_EQ(p.vertices.size(), 3u);
    t.push_back({static_cast<VertexIndex>(p.vertices[0]),
                 static_cast<VertexIndex>(p.vertices[1]),
                 static_cast<VertexIndex>(p.vertices[2])});
  }
  return t;
}

std::size_t
usedVertices(const Triangles& t)
{
  std::vector<bool> used;
  std::size_t n = 0;
  for (const Triangle& f : t)
    for (VertexIndex v : f.v) {
      if (v >= used.size())
        used.resize(v + 1, false);
      n += !used[v];
      used[v] = true;
    }
  return n;
}

} // namespace

TEST(ConsensusReconstruction, SphereIsAnOrientedManifoldCoveringThePoints)
{
  const auto cloud = pcl_consensus::test::evenSphere(3000);
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, cloud->size());
  const Triangles t = toTriangles(mesh.polygons);
  ASSERT_FALSE(t.empty());
  const auto topo = countTopology(t);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_GE(static_cast<double>(usedVertices(t)), 0.99 * cloud->size());
  EXPECT_GE(pcl_consensus::test::normalAgreement(*cloud, t), 0.999);
  for (const Triangle& f : t)
    for (VertexIndex v : f.v)
      ASSERT_LT(v, cloud->size());
  EXPECT_EQ(cr.getFaceScores().size(), t.size());
  EXPECT_EQ(cr.getTriangles(), t);
  EXPECT_GE(cr.getVotes().size(), t.size());
  EXPECT_GT(cr.getVotes().getNumberOfSamples(), 1u);
  EXPECT_EQ(cr.getExtractionStats().added, t.size());
  ASSERT_EQ(cr.getStageSeconds().size(), 2u);
  EXPECT_EQ(cr.getStageSeconds()[0].first, "sampling");
}

TEST(ConsensusReconstruction, SameResultForAnyThreadCountAndOnReRun)
{
  const auto cloud = pcl_consensus::test::torus(60, 24);
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setInputCloud(cloud);
  std::vector<Triangles> results;
  for (unsigned threads : {1u, 2u, 0u, 2u}) {
    cr.setNumberOfThreads(threads);
    pcl::PolygonMesh mesh;
    cr.reconstruct(mesh);
    results.push_back(toTriangles(mesh.polygons));
  }
  ASSERT_FALSE(results[0].empty());
  for (const Triangles& r : results)
    EXPECT_EQ(r, results[0]);
}

TEST(ConsensusReconstruction, PointsOverloadReturnsTheInputUnchanged)
{
  const auto cloud = pcl_consensus::test::openPatch();
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setInputCloud(cloud);
  pcl::PointCloud<pcl::PointNormal> points;
  std::vector<pcl::Vertices> polygons;
  cr.reconstruct(points, polygons);
  ASSERT_EQ(points.size(), cloud->size());
  for (std::size_t i = 0; i < points.size(); i += 97)
    EXPECT_EQ(points[i].getVector3fMap(), (*cloud)[i].getVector3fMap());
  const Triangles t = toTriangles(polygons);
  EXPECT_GT(t.size(), cloud->size()); // an open patch: about two faces per point
  EXPECT_EQ(countTopology(t).same_direction_pairs, 0u);
  EXPECT_EQ(countTopology(t).nonmanifold_vertices, 0u);
}

TEST(ConsensusReconstruction, ConstraintsAreKept)
{
  const auto cloud = pcl_consensus::test::openPatch();
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setInputCloud(cloud);
  pcl::PolygonMesh first;
  cr.reconstruct(first);
  // Take every 10th face as a constraint, reversed where it does not matter: use them
  // as they are, and check each one is in the new result exactly.
  const Triangles all = toTriangles(first.polygons);
  Triangles constraints;
  for (std::size_t i = 0; i < all.size(); i += 10)
    constraints.push_back(all[i]);
  cr.setConstraints(constraints);
  pcl::PolygonMesh second;
  cr.reconstruct(second);
  const Triangles t = toTriangles(second.polygons);
  ASSERT_GE(t.size(), constraints.size());
  for (std::size_t i = 0; i < constraints.size(); ++i)
    EXPECT_EQ(t[i], constraints[i]);
  EXPECT_EQ(cr.getExtractionStats().constraints_rejected, 0u);
}

TEST(ConsensusReconstruction, OtherPointTypes)
{
  const auto base = pcl_consensus::test::evenSphere(1500);
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr rgb(
    new pcl::PointCloud<pcl::PointXYZRGBNormal>);
  pcl::PointCloud<pcl::PointXYZINormal>::Ptr inten(
    new pcl::PointCloud<pcl::PointXYZINormal>);
  for (const pcl::PointNormal& p : *base) {
    pcl::PointXYZRGBNormal a;
    a.getVector3fMap() = p.getVector3fMap();
    a.getNormalVector3fMap() = p.getNormalVector3fMap();
    rgb->push_back(a);
    pcl::PointXYZINormal b;
    b.getVector3fMap() = p.getVector3fMap();
    b.getNormalVector3fMap() = p.getNormalVector3fMap();
    inten->push_back(b);
  }
  ConsensusReconstruction<pcl::PointXYZRGBNormal> a;
  a.setInputCloud(rgb);
  pcl::PolygonMesh ma;
  a.reconstruct(ma);
  ConsensusReconstruction<pcl::PointXYZINormal> b;
  b.setInputCloud(inten);
  pcl::PolygonMesh mb;
  b.reconstruct(mb);
  ConsensusReconstruction<pcl::PointNormal> c;
  c.setInputCloud(base);
  pcl::PolygonMesh mc;
  c.reconstruct(mc);
  EXPECT_FALSE(mc.polygons.empty());
  EXPECT_EQ(toTriangles(ma.polygons), toTriangles(mc.polygons));
  EXPECT_EQ(toTriangles(mb.polygons), toTriangles(mc.polygons));
}

TEST(ConsensusReconstruction, BadInputGivesAnEmptyMesh)
{
  ConsensusReconstruction<pcl::PointNormal> cr;
  pcl::PolygonMesh mesh;
  cr.setInputCloud(
    pcl::PointCloud<pcl::PointNormal>::Ptr(new pcl::PointCloud<pcl::PointNormal>));
  cr.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());

  // Normals that are all NaN: the sampler refuses, the output is empty.
  auto cloud = pcl_consensus::test::evenSphere(500);
  for (pcl::PointNormal& p : *cloud)
    p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
  cr.setInputCloud(cloud);
  cr.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  EXPECT_TRUE(cr.getTriangles().empty());

  // A null sampler is reported, not dereferenced.
  cr.setInputCloud(pcl_consensus::test::evenSphere(500));
  cr.addSampler(nullptr);
  cr.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
}
