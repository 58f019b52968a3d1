/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * MeshListSampler (given meshes as samples) and the matching that feeds it
 * (mesh_matching.h: other tools' meshes re-indexed onto the cloud).
 */
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_list_sampler.h>
#include <pcl_consensus/mesh_matching.h>
#include <pcl_consensus/triangle_votes.h>

#include "cloud_generators.h"

#include <gtest/gtest.h>

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;
using pcl_consensus::test::makePoint;

namespace {

/** A 3 × 3 grid of points on z = 0 (normals +z) and its 8 counter-clockwise triangles. */
Cloud::Ptr
grid()
{
  Cloud::Ptr c(new Cloud);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x)
      c->push_back(makePoint(float(x), float(y), 0.f, 0.f, 0.f, 1.f));
  return c;
}

Triangles
gridTriangles()
{
  Triangles t;
  for (VertexIndex y = 0; y < 2; ++y)
    for (VertexIndex x = 0; x < 2; ++x) {
      const VertexIndex a = 3 * y + x;
      t.emplace_back(a, a + 1, a + 4);
      t.emplace_back(a, a + 4, a + 3);
    }
  return t;
}

MeshGeometry
geometryOf(const Cloud& cloud, const Triangles& t, const char* name)
{
  MeshGeometry g;
  g.name = name;
  for (const auto& p : cloud)
    g.positions.push_back(p.getVector3fMap());
  trianglesToPolygons(t, g.polygons);
  return g;
}

} // namespace

TEST(MeshListSampler, SamplesAreTheMeshesAsGiven)
{
  const Triangles a = gridTriangles();
  const Triangles b(a.begin(), a.begin() + 3);
  MeshListSampler<pcl::PointNormal> s({a, b});
  s.setInputCloud(grid());
  ASSERT_TRUE(s.prepare());
  ASSERT_EQ(s.getNumberOfSamples(), 2u);
  Triangles out;
  s.generateSample(1, out);
  EXPECT_EQ(out, b);
  TriangleVotes votes;
  ASSERT_TRUE(s.vote(votes, 2));
  EXPECT_EQ(votes.getNumberOfSamples(), 2u);
  EXPECT_EQ(votes.size(), a.size());
  EXPECT_EQ(votes.getVotes(a[0]), 2u);
  EXPECT_EQ(votes.getVotes(a[5]), 1u);
}

TEST(MeshListSampler, RejectsIndicesOutsideTheCloud)
{
  MeshListSampler<pcl::PointNormal> s({{Triangle(0, 1, 9)}});
  s.setInputCloud(grid());
  EXPECT_FALSE(s.prepare());
  MeshListSampler<pcl::PointNormal> no_input({gridTriangles()});
  EXPECT_FALSE(no_input.prepare());
}

TEST(MeshListSampler, ConsensusOfTheGivenMeshesKeepsWhatTheyShare)
{
  const Triangles full = gridTriangles();
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(std::make_shared<MeshListSampler<pcl::PointNormal>>(
    std::vector<Triangles>{full, full, Triangles(full.begin(), full.begin() + 4)}));
  cr.setInputCloud(grid());
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  EXPECT_EQ(mesh.polygons.size(), full.size());
  for (std::size_t i = 0; i < cr.getFaceScores().size(); ++i)
    EXPECT_GE(cr.getFaceScores()[i], 2.f);
}

TEST(MeshMatching, VerticesMatchWithinToleranceOnly)
{
  const Cloud::Ptr cloud = grid();
  MeshGeometry g = geometryOf(*cloud, gridTriangles(), "m.ply");
  // Reorder the mesh's own vertices (a tool writes them in its order): reverse them.
  std::reverse(g.positions.begin(), g.positions.end());
  for (pcl::Vertices& p : g.polygons)
    for (auto& v : p.vertices)
      v = 8 - v;
  // Vertex 4 (the centre, index 4 either way) moves by 1e-6 × diagonal: still matched;
  // vertex 0 of the reversed list (cloud point 8) moves by 1e-3: unmatched.
  const float diag = std::sqrt(8.f);
  g.positions[4].x() += 1e-6f * diag;
  g.positions[0].x() += 1e-3f * diag;
  // A quad collapsing two corners onto one point is degenerate.
  pcl::Vertices quad;
  quad.vertices = {6, 6, 5, 3};
  g.polygons.push_back(quad);
  MatchedMeshes m;
  std::string error;
  ASSERT_TRUE(matchMeshesToCloud({g}, *cloud, m, error)) << error;
  ASSERT_EQ(m.meshes.size(), 1u);
  EXPECT_NEAR(m.tolerance, 1e-5 * diag, 1e-9);
  EXPECT_EQ(m.triangles_in, 10u);
  EXPECT_EQ(m.vertices_unmatched, 1u);
  EXPECT_EQ(m.dropped_unmatched, 2u);  // (4,5,8) and (4,8,7): cloud point 8 is unmatched
  EXPECT_EQ(m.dropped_degenerate, 1u); // the quad's fan (6,6,5) -> (2,2,3)
  Triangles expected;
  for (const Triangle& t : gridTriangles())
    if (!t.contains(8))
      expected.push_back(t);
  expected.emplace_back(2, 3, 5); // the quad's fan (6,5,3) mapped through v -> 8 - v
  EXPECT_EQ(m.meshes[0], expected);
}

TEST(MeshMatching, ReversedMeshesAreFlippedAndBadFacesAreErrors)
{
  const Cloud::Ptr cloud = grid();
  Triangles reversed = gridTriangles();
  for (Triangle& t : reversed)
    t = t.flipped();
  MatchedMeshes m;
  std::string error;
  ASSERT_TRUE(matchMeshesToCloud(
    {geometryOf(*cloud, gridTriangles(), "a"), geometryOf(*cloud, reversed, "b")}, *cloud,
    m, error));
  orientMeshesLikeNormals(*cloud, m);
  EXPECT_EQ(m.flipped_meshes, 1u);
  EXPECT_EQ(m.meshes[1], gridTriangles()); // flipping (a,c,b) back gives (a,b,c)

  MeshGeometry bad = geometryOf(*cloud, gridTriangles(), "bad.off");
  bad.polygons[2].vertices[1] = -1;
  EXPECT_FALSE(matchMeshesToCloud({bad}, *cloud, m, error));
  EXPECT_EQ(error, "bad.off: a face indexes vertex -1 of 9");
  EXPECT_TRUE(m.meshes.empty());
}
