/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/tiling.h>

#include "cloud_generators.h"

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

using namespace pcl_consensus;

TEST(Tiling, EveryPointInExactlyOneCellInsideItsBox)
{
  const auto cloud = pcl_consensus::test::torus(120, 50);
  std::vector<Eigen::Vector3f> pos;
  std::vector<std::uint32_t> all;
  for (std::uint32_t i = 0; i < cloud->size(); ++i) {
    pos.push_back((*cloud)[i].getVector3fMap());
    all.push_back(i);
  }
  for (TilingMode mode : {TilingMode::Octree, TilingMode::Slabs, TilingMode::Grid}) {
    const std::vector<TileCell> cells = computeTileCells(pos, all, mode, 800);
    std::vector<int> seen(pos.size(), 0);
    for (const TileCell& c : cells) {
      if (mode == TilingMode::Octree) {
        EXPECT_LE(c.points.size(), 800u);
      }
      for (std::uint32_t p : c.points) {
        ++seen[p];
        for (int a = 0; a < 3; ++a) {
          EXPECT_GE(pos[p][a], c.lo[a]);
          EXPECT_LE(pos[p][a], c.hi[a]);
        }
      }
    }
    for (int s : seen)
      ASSERT_EQ(s, 1);
    EXPECT_GE(cells.size(), mode == TilingMode::Grid ? 4u : 8u);
    // Faces join cells whose boxes touch along the face's axis.
    for (const TileFace& f : computeTileFaces(cells)) {
      EXPECT_LT(f.i, f.j);
      const double a = cells[f.i].hi[f.axis], b = cells[f.j].lo[f.axis];
      EXPECT_TRUE(a == f.coord || b == f.coord || cells[f.i].lo[f.axis] == f.coord);
      EXPECT_GT(f.size, 0.0);
    }
  }
}

TEST(Tiling, SlabsHaveEqualCounts)
{
  std::vector<Eigen::Vector3f> pos;
  std::vector<std::uint32_t> all;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    pos.emplace_back(static_cast<float>(i % 100) * 0.37f, static_cast<float>(i) * 0.01f,
                     0.f);
    all.push_back(i);
  }
  const std::vector<TileCell> cells = computeTileCells(pos, all, TilingMode::Slabs, 250);
  ASSERT_EQ(cells.size(), 4u);
  for (const TileCell& c : cells)
    EXPECT_NEAR(static_cast<double>(c.points.size()), 250.0, 10.0);
  EXPECT_EQ(computeTileFaces(cells).size(), 3u);
}

TEST(Tiling, LargestFansRemoveBowTies)
{
  // Vertex 0 has a fan of two faces and a fan of one: the single face goes. The faces of
  // (5,6,7) are untouched.
  const Triangles t = {{0, 1, 2}, {0, 2, 3}, {0, 4, 9}, {5, 6, 7}};
  EXPECT_EQ(largestFanFaces(t), std::vector<std::uint32_t>({0, 1, 3}));
  const Triangles ok = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_EQ(largestFanFaces(ok), std::vector<std::uint32_t>({0, 1}));
  EXPECT_TRUE(largestFanFaces({}).empty());
}

TEST(Tiling, FaceColoursSeparateTouchingBands)
{
  // A 4x4x1 grid: every face is in exactly one class, and two faces of one class have
  // doubled bands that cannot share a point, so they can be stitched concurrently.
  std::vector<Eigen::Vector3f> pos;
  std::vector<std::uint32_t> all;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      pos.emplace_back(0.025f * i, 0.025f * j, 0.001f * ((i * 7 + j * 3) % 5));
      all.push_back(static_cast<std::uint32_t>(all.size()));
    }
  const std::vector<TileCell> cells
    = computeTileCells(pos, all, TilingMode::Grid, 1, Eigen::Vector3i(4, 4, 1));
  std::vector<TileFace> faces = computeTileFaces(cells);
  ASSERT_EQ(faces.size(), 24u);
  for (TileFace& f : faces)
    f.width = 0.05;
  const auto classes = colourTileFaces(faces);
  EXPECT_GT(classes.size(), 1u);
  EXPECT_LT(classes.size(), faces.size()); // some faces do share a class
  std::vector<int> seen(faces.size(), 0);
  for (const auto& cls : classes) {
    EXPECT_TRUE(std::is_sorted(cls.begin(), cls.end()));
    for (std::uint32_t f : cls)
      ++seen[f];
    for (std::uint32_t a : cls)
      for (std::uint32_t b : cls) {
        if (a == b)
          continue;
        for (std::uint32_t p : all)
          EXPECT_FALSE(inTileBand(faces[a], pos[p], faces[a].width)
                       && inTileBand(faces[b], pos[p], faces[b].width));
      }
  }
  for (int s : seen)
    EXPECT_EQ(s, 1);
}

TEST(Tiling, BandCracksAreOpenEdgesInBandsOutsideDataHoles)
{
  // Two triangles sharing edge (1,2) across the plane x = 0; their outer edges are open.
  const std::vector<Eigen::Vector3f> pos = {{-0.1f, 0.f, 0.f},
                                            {0.f, -0.1f, 0.f},
                                            {0.f, 0.1f, 0.f},
                                            {0.1f, 0.f, 0.f},
                                            {-5.f, 0.f, 0.f}};
  TileFace f;
  f.axis = 0;
  f.coord = 0.0;
  f.lo = Eigen::Vector3d(0, -1, -1);
  f.hi = Eigen::Vector3d(0, 1, 1);
  f.width = 0.2;
  const Triangles mesh = {{0, 1, 2}, {1, 3, 2}};
  std::vector<std::uint8_t> none(pos.size(), 0);
  EXPECT_EQ(findBandCracks({&mesh}, pos, {f}, none),
            std::vector<std::uint32_t>({0, 1, 2, 3}));
  // Outside every band: no crack.
  f.width = 0.01;
  EXPECT_TRUE(findBandCracks({&mesh}, pos, {f}, none).empty());
  f.width = 0.2;
  // Edges between two data-hole vertices are the data's own boundary.
  std::vector<std::uint8_t> hole = {1, 1, 1, 0, 0};
  EXPECT_EQ(findBandCracks({&mesh}, pos, {f}, hole),
            std::vector<std::uint32_t>({1, 2, 3}));
  // Split across two meshes, the shared edge still has its twin.
  const Triangles left = {{0, 1, 2}}, right = {{1, 3, 2}};
  EXPECT_EQ(findBandCracks({&left, &right}, pos, {f}, none),
            std::vector<std::uint32_t>({0, 1, 2, 3}));
}

TEST(Tiling, BandCracksEqualABruteForceWithTheFilterOnAnyThreads)
{
  // A jittered grid sheet over two faces, with random triangles removed (holes) and a few
  // long edges: the filter (points within 2 widths of a band) skips edges away from the
  // bands but must find exactly the same cracks.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  const int n = 60;
  std::vector<Eigen::Vector3f> pos;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      pos.emplace_back(x + jitter(rng), y + jitter(rng), 0.f);
  Triangles mesh;
  std::bernoulli_distribution keep(0.9);
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const VertexIndex a = y * n + x, b = a + 1, c = a + n, d = c + 1;
      if (keep(rng))
        mesh.push_back({a, b, d});
      if (keep(rng))
        mesh.push_back({a, d, c});
    }
  // A long edge (10, 30) whose ends are far from the band x = 20 but whose midpoint is in
  // it: kept by its length.
  mesh.push_back({10, 30, 2 * n + 20});
  std::vector<TileFace> faces(2);
  faces[0].axis = 0;
  faces[0].coord = 20.0;
  faces[0].lo = Eigen::Vector3d(20, 0, -1);
  faces[0].hi = Eigen::Vector3d(20, 59, 1);
  faces[0].width = 1.5;
  faces[1].axis = 1;
  faces[1].coord = 40.0;
  faces[1].lo = Eigen::Vector3d(0, 40, -1);
  faces[1].hi = Eigen::Vector3d(59, 40, 1);
  faces[1].width = 2.5;
  std::vector<std::uint8_t> hole(pos.size(), 0), near(pos.size(), 0);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    hole[i] = (i % 17) == 0;
    for (const TileFace& f : faces)
      near[i] |= inTileBand(f, pos[i], 2.0 * f.width);
  }
  // A face listed twice: its edges are one edge each, their twins as before.
  mesh.push_back(mesh[mesh.size() / 2]);
  const std::vector<std::uint32_t> all = findBandCracks({&mesh}, pos, faces, hole);
  EXPECT_GT(all.size(), 20u);
  EXPECT_TRUE(std::find(all.begin(), all.end(), 10u) != all.end()); // the long edge's end
  // Brute force: directed edges without their reverse, midpoint in a doubled band.
  std::set<std::pair<VertexIndex, VertexIndex>> edges;
  for (const Triangle& t : mesh)
    for (int k = 0; k < 3; ++k)
      edges.insert({t.v[k], t.v[(k + 1) % 3]});
  std::set<std::uint32_t> slow;
  for (const auto& e : edges) {
    if (edges.count({e.second, e.first}) || (hole[e.first] && hole[e.second]))
      continue;
    const Eigen::Vector3f m = 0.5f * (pos[e.first] + pos[e.second]);
    for (const TileFace& f : faces)
      if (inTileBand(f, m, f.width)) {
        slow.insert(e.first);
        slow.insert(e.second);
      }
  }
  EXPECT_EQ(all, std::vector<std::uint32_t>(slow.begin(), slow.end()));
  // Split over two meshes, filtered, on any number of threads: the same.
  const Triangles first(mesh.begin(), mesh.begin() + 1000),
    second(mesh.begin() + 1000, mesh.end());
  for (const unsigned threads : {1u, 2u, 3u, 0u}) {
    EXPECT_EQ(findBandCracks({&mesh}, pos, faces, hole, near, threads), all);
    EXPECT_EQ(findBandCracks({&first, &second}, pos, faces, hole, near, threads), all);
    EXPECT_EQ(findBandCracks({&first, &second}, pos, faces, hole, {}, threads), all);
  }
}
