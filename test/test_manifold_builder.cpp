/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/manifold_builder.h>

#include "consensus_reference.h"

#include <gtest/gtest.h>

using namespace pcl_consensus;
using Fan = ManifoldBuilder::Fan;

namespace {
ManifoldBuilder
meshOf(const Triangles& faces, std::size_t n = 16)
{
  ManifoldBuilder b(n);
  for (const Triangle& t : faces) {
    EXPECT_EQ(b.classify(t).status, AddStatus::Addable);
    b.add(t);
  }
  return b;
}
} // namespace

TEST(ManifoldBuilder, EmptyMeshAcceptsAnyTriangle)
{
  ManifoldBuilder b(4);
  const Classification c = b.classify({0, 1, 2});
  EXPECT_EQ(c.status, AddStatus::Addable);
  EXPECT_FALSE(c.shares_edge);
  EXPECT_EQ(b.classify({1, 1, 2}).status, AddStatus::Incompatible); // degenerate
}

TEST(ManifoldBuilder, SameDirectionEdgeIsIncompatible)
{
  const ManifoldBuilder b = meshOf({{0, 1, 2}});
  EXPECT_EQ(b.classify({0, 1, 3}).status, AddStatus::Incompatible);
  EXPECT_EQ(b.classify({3, 2, 0}).status, AddStatus::Incompatible); // has 2->0
  const Classification ok = b.classify({1, 0, 3});
  EXPECT_EQ(ok.status, AddStatus::Addable);
  EXPECT_TRUE(ok.shares_edge);
  EXPECT_TRUE(b.hasDirectedEdge(0, 1));
  EXPECT_FALSE(b.hasDirectedEdge(1, 0));
}

TEST(ManifoldBuilder, TriangleAlreadyInMeshEitherOrientation)
{
  const ManifoldBuilder b = meshOf({{0, 1, 2}});
  EXPECT_EQ(b.classify({1, 2, 0}).status, AddStatus::Incompatible);
  EXPECT_EQ(b.classify({0, 2, 1}).status, AddStatus::Incompatible); // the reverse
  EXPECT_TRUE(b.contains({2, 0, 1}));
  EXPECT_FALSE(b.contains({0, 2, 1}));
}

TEST(ManifoldBuilder, InteriorEdgeIsIncompatible)
{
  const ManifoldBuilder b = meshOf({{0, 1, 2}, {1, 0, 3}});
  // Both directions of 0-1 are taken: any third face on it clashes.
  EXPECT_EQ(b.classify({0, 1, 4}).status, AddStatus::Incompatible);
  EXPECT_EQ(b.classify({1, 0, 4}).status, AddStatus::Incompatible);
}

TEST(ManifoldBuilder, InteriorVertexIsIncompatible)
{
  const ManifoldBuilder b = meshOf({{0, 1, 2}, {0, 2, 3}, {0, 3, 1}});
  EXPECT_TRUE(b.isInterior(0));
  EXPECT_EQ(b.getFan(0), Fan::Closed);
  EXPECT_EQ(b.classify({0, 4, 5}).status, AddStatus::Incompatible);
  EXPECT_EQ(b.getFan(1), Fan::Open);
}

TEST(ManifoldBuilder, BowTieIsNotYetAddable)
{
  const ManifoldBuilder b = meshOf({{0, 1, 2}});
  const Classification c = b.classify({0, 3, 4});
  EXPECT_EQ(c.status, AddStatus::NotYet);
  EXPECT_EQ(c.fan_failures, 1);
  EXPECT_EQ(c.fan_failure_vertex, 0u);
  EXPECT_FALSE(c.shares_edge);
  // Touching two vertices of the mesh without its edge: two bow-ties.
  EXPECT_EQ(b.classify({0, 3, 1}).status, AddStatus::Addable); // via the edge 1->0
  EXPECT_EQ(b.classify({1, 3, 2}).fan_failures, 0);
  const Classification two
    = ManifoldBuilder(meshOf({{0, 1, 2}, {3, 4, 5}})).classify({0, 6, 3});
  EXPECT_EQ(two.status, AddStatus::NotYet);
  EXPECT_EQ(two.fan_failures, 2);
}

TEST(ManifoldBuilder, ExtendFrontBackAndCloseAFan)
{
  ManifoldBuilder b = meshOf({{0, 1, 2}});
  b.add({0, 2, 3}); // back: arc 2->3 after last 2
  b.add({0, 4, 1}); // front: arc 4->1 before first 1
  EXPECT_EQ(b.getFanNeighbors(0), std::vector<VertexIndex>({4, 1, 2, 3}));
  EXPECT_EQ(b.classify({0, 3, 4}).status, AddStatus::Addable); // closes the fan
  b.add({0, 3, 4});
  EXPECT_TRUE(b.isInterior(0));
  EXPECT_EQ(b.size(), 4u);
  EXPECT_EQ(pcl_consensus::test::checkMesh(b.getTriangles()), "");
}

TEST(ManifoldBuilder, PairAcrossAGap)
{
  // Fan at 0 (first 1, last 3); island (4,6,5). (0,4,5) and (0,3,4) only fit together.
  const ManifoldBuilder b = meshOf({{0, 1, 2}, {0, 2, 3}, {4, 6, 5}});
  EXPECT_EQ(b.classify({0, 4, 5}).status, AddStatus::NotYet);
  EXPECT_EQ(b.classify({0, 3, 4}).status, AddStatus::NotYet);
  EXPECT_TRUE(b.canAddPair({0, 4, 5}, {0, 3, 4}));
  EXPECT_TRUE(b.canAddPair({0, 3, 4}, {0, 4, 5}));
  EXPECT_FALSE(b.canAddPair({0, 4, 5}, {0, 5, 4})); // reverse of each other
  EXPECT_FALSE(b.canAddPair({0, 4, 5}, {0, 4, 7})); // share the direction 0->4
  EXPECT_FALSE(b.canAddPair({0, 4, 5}, {0, 7, 4})); // gap at 0 still open
  ManifoldBuilder c = b;
  c.addPair({0, 4, 5}, {0, 3, 4});
  EXPECT_EQ(pcl_consensus::test::checkMesh(c.getTriangles()), "");
  EXPECT_EQ(c.getFanNeighbors(0), std::vector<VertexIndex>({1, 2, 3, 4, 5}));
}

TEST(ManifoldBuilder, AgreesWithBruteForceOnRandomAdditions)
{
  // Random triangles are offered; the builder's verdict must match a brute-force check of
  // M ∪ {t}, and what it accepts must stay a valid mesh.
  std::mt19937 rng(5);
  std::uniform_int_distribution<VertexIndex> d(0, 11);
  for (int round = 0; round < 40; ++round) {
    ManifoldBuilder b(12);
    pcl_consensus::ConsensusExtractor cfg;
    cfg.setSeedMode(SeedMode::Islands);
    for (int i = 0; i < 300; ++i) {
      const Triangle t(d(rng), d(rng), d(rng));
      if (t.isDegenerate())
        continue;
      const Classification c = b.classify(t);
      Triangles with = b.getTriangles();
      with.push_back(t);
      const bool valid = pcl_consensus::test::checkMesh(with).empty();
      ASSERT_EQ(c.status == AddStatus::Addable, valid) << "round " << round << " i " << i;
      if (valid)
        b.add(t);
    }
  }
}

TEST(ManifoldBuilder, HighDegreeVertexUsesOverflowCorners)
{
  // A closed fan of 11 faces around vertex 0 (more than the six inline corners).
  ManifoldBuilder b(16);
  for (VertexIndex i = 1; i <= 11; ++i) {
    const Triangle t(0, i, i == 11 ? 1 : i + 1);
    ASSERT_EQ(b.classify(t).status, AddStatus::Addable) << i;
    b.add(t);
  }
  EXPECT_TRUE(b.isInterior(0));
  EXPECT_EQ(b.getFanNeighbors(0).size(), 11u);
  EXPECT_TRUE(b.hasDirectedEdge(0, 9));
  EXPECT_TRUE(b.contains({10, 11, 0}));
  EXPECT_EQ(b.classify({9, 0, 12}).status, AddStatus::Incompatible);
  EXPECT_EQ(b.classify({11, 10, 12}).status, AddStatus::Addable);
  EXPECT_EQ(pcl_consensus::test::checkMesh(b.getTriangles()), "");
}

TEST(ManifoldBuilder, ConstraintsMayLeaveSeveralFansThatLaterFacesJoin)
{
  ManifoldBuilder b(16);
  EXPECT_TRUE(b.addConstraint({0, 1, 2}));
  EXPECT_TRUE(b.addConstraint({0, 4, 5})); // a second fan at 0
  EXPECT_EQ(b.getNumberOfFans(0), 2);
  EXPECT_FALSE(b.addConstraint({0, 2, 1})); // incompatible: the reverse of the first
  EXPECT_EQ(b.getNumberOfFans(0), 2);
  // Ordinary faces may extend a fan but not start a third one.
  EXPECT_EQ(b.classify({0, 3, 4}).status, AddStatus::Addable);
  EXPECT_EQ(b.classify({0, 7, 8}).status, AddStatus::NotYet);
  // (0,2,4) joins both fans into one: first 1, last 5.
  ASSERT_EQ(b.classify({0, 2, 4}).status, AddStatus::Addable);
  b.add({0, 2, 4});
  EXPECT_EQ(b.getNumberOfFans(0), 1);
  EXPECT_EQ(b.getFanNeighbors(0), std::vector<VertexIndex>({1, 2, 4, 5}));
  EXPECT_EQ(b.classify({0, 5, 1}).status, AddStatus::Addable); // closes it
  EXPECT_EQ(pcl_consensus::test::checkMesh(b.getTriangles()), "");
}

TEST(ManifoldBuilder, ClosingOneOfSeveralFansIsRefused)
{
  ManifoldBuilder b(16);
  for (const Triangle& t : Triangles{{0, 1, 2}, {0, 2, 3}, {0, 5, 6}})
    ASSERT_TRUE(b.addConstraint(t));
  // (0,3,1) would close the fan 1..3 while 5..6 is still open at 0.
  EXPECT_EQ(b.classify({0, 3, 1}).status, AddStatus::NotYet);
  EXPECT_FALSE(b.addConstraint({0, 3, 1}));
  EXPECT_EQ(b.getTriangles().size(), 3u);
  // A pair may join and extend in one step: (0,3,5) joins, (0,6,7) extends.
  EXPECT_TRUE(b.canAddPair({0, 3, 5}, {0, 6, 7}));
  EXPECT_FALSE(b.canAddPair({0, 3, 5}, {0, 8, 9})); // the second starts a new fan
}
