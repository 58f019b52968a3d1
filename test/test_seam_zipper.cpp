/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * zipSeams() (seam_zipper.h): two sheets meshed apart with a crack between them become
 * one manifold, oriented sheet; holes inside one region stay open; nothing is added
 * outside the seam or across a gap wider than max_edge; bad arguments give nothing.
 */
#include "tiling/seam_zipper.h"

#include "mesh_checks.h"

#include <gtest/gtest.h>

#include <map>
#include <random>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::countTopology;
using pcl_consensus::test::largestComponentFaces;

/** A jittered grid of nx × ny points in the plane z = 0 (spacing 1, seeded), normals +z,
 * region 0 left of x = split, 1 right of it; each region triangulated on its own (its
 * grid squares, both diagonals chosen by the seed), so the column of squares that
 * straddles the split is a crack one spacing wide. */
struct TwoSheets
{
  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<std::uint32_t> region;
  std::vector<std::uint8_t> seam;
  Triangles mesh;
  int nx, ny;

  TwoSheets(int nx_, int ny_, int split, unsigned seed) : nx(nx_), ny(ny_)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> j(-0.15f, 0.15f);
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        positions.emplace_back(x + j(rng), y + j(rng), 0.02f * j(rng));
        normals.emplace_back(0.f, 0.f, 1.f);
        region.push_back(x < split ? 0u : 1u);
        seam.push_back(std::abs(x - split) <= 3 ? 1 : 0);
      }
    for (int y = 0; y + 1 < ny; ++y)
      for (int x = 0; x + 1 < nx; ++x) {
        const VertexIndex a = id(x, y), b = id(x + 1, y), c = id(x + 1, y + 1),
                          d = id(x, y + 1);
        if (region[a] != region[b]) // the crack: squares across the split
          continue;
        if (rng() % 2) {
          mesh.emplace_back(a, b, c);
          mesh.emplace_back(a, c, d);
        } else {
          mesh.emplace_back(a, b, d);
          mesh.emplace_back(b, c, d);
        }
      }
  }
  VertexIndex id(int x, int y) const { return static_cast<VertexIndex>(y * nx + x); }
};

Triangles
joined(const Triangles& a, const Triangles& b)
{
  Triangles m(a);
  m.insert(m.end(), b.begin(), b.end());
  return m;
}

TEST(SeamZipper, JoinsTwoSheetsIntoOne)
{
  for (unsigned seed = 1; seed <= 5; ++seed) {
    TwoSheets s(12, 20, 6, seed);
    ASSERT_LT(largestComponentFaces(s.mesh), s.mesh.size()); // two sheets to begin with
    SeamZipOptions o;
    o.max_edge = 2.0;
    const Triangles zip = zipSeams(s.positions, s.normals, s.region, s.seam, s.mesh, o);
    const Triangles all = joined(s.mesh, zip);
    const auto topo = countTopology(all);
    EXPECT_EQ(topo.same_direction_pairs, 0u) << seed;
    EXPECT_EQ(topo.nonmanifold_edges, 0u) << seed;
    EXPECT_EQ(topo.nonmanifold_vertices, 0u) << seed;
    EXPECT_EQ(largestComponentFaces(all), all.size()) << seed;
    // The whole crack is closed: every boundary edge left joins two rim points, and
    // every zipping triangle spans both regions and faces +z.
    std::map<std::pair<VertexIndex, VertexIndex>, int> directed;
    for (const Triangle& t : all)
      for (int k = 0; k < 3; ++k)
        ++directed[{t.v[k], t.v[(k + 1) % 3]}];
    const auto rim = [&s](VertexIndex v) {
      const int x = static_cast<int>(v) % s.nx, y = static_cast<int>(v) / s.nx;
      return x == 0 || y == 0 || x == s.nx - 1 || y == s.ny - 1;
    };
    for (const auto& e : directed) {
      if (!directed.count({e.first.second, e.first.first})) {
        EXPECT_TRUE(rim(e.first.first) && rim(e.first.second))
          << seed << ": open edge " << e.first.first << "-" << e.first.second;
      }
    }
    for (const Triangle& t : zip) {
      EXPECT_FALSE(s.region[t.v[0]] == s.region[t.v[1]]
                   && s.region[t.v[1]] == s.region[t.v[2]]);
      const Eigen::Vector3f n = (s.positions[t.v[1]] - s.positions[t.v[0]])
                                  .cross(s.positions[t.v[2]] - s.positions[t.v[0]]);
      EXPECT_GT(n.z(), 0.f);
    }
    // Deterministic: the same input gives the same triangles in the same order.
    EXPECT_EQ(zip, zipSeams(s.positions, s.normals, s.region, s.seam, s.mesh, o));
  }
}

TEST(SeamZipper, LeavesHolesInsideARegionAndWideGaps)
{
  TwoSheets s(12, 20, 6, 3);
  // A hole inside region 0, on the seam: remove the two triangles of one square there.
  Triangles holed;
  const VertexIndex corner = s.id(4, 10);
  for (const Triangle& t : s.mesh)
    if (!(t.contains(corner) && t.contains(s.id(5, 11))) || s.region[t.v[0]] != 0)
      holed.push_back(t);
  ASSERT_LT(holed.size(), s.mesh.size());
  SeamZipOptions o;
  o.max_edge = 2.0;
  const Triangles zip = zipSeams(s.positions, s.normals, s.region, s.seam, holed, o);
  for (const Triangle& t : zip)
    EXPECT_FALSE(s.region[t.v[0]] == 0 && s.region[t.v[1]] == 0 && s.region[t.v[2]] == 0);
  // A gap wider than max_edge is not bridged; nor is anything off the seam.
  o.max_edge = 0.5;
  EXPECT_TRUE(zipSeams(s.positions, s.normals, s.region, s.seam, s.mesh, o).empty());
  o.max_edge = 2.0;
  std::vector<std::uint8_t> nowhere(s.positions.size(), 0);
  EXPECT_TRUE(zipSeams(s.positions, s.normals, s.region, nowhere, s.mesh, o).empty());
  // Normals pointing down: every candidate faces the wrong way.
  std::vector<Eigen::Vector3f> down(s.positions.size(), Eigen::Vector3f(0.f, 0.f, -1.f));
  EXPECT_TRUE(zipSeams(s.positions, down, s.region, s.seam, s.mesh, o).empty());
}

TEST(SeamZipper, ClosesHolesOfCoveredVerticesInsideARegion)
{
  // The same hole inside region 0, but its vertices were interior to the region's own
  // mesh before the seam was cut (covered): the hole is the cutting's and is closed,
  // while the zip of a hole of uncovered vertices stays as before.
  TwoSheets s(12, 20, 6, 3);
  const VertexIndex corner = s.id(4, 10), across = s.id(5, 11);
  Triangles holed;
  for (const Triangle& t : s.mesh)
    if (!(t.contains(corner) && t.contains(across)) || s.region[t.v[0]] != 0)
      holed.push_back(t);
  ASSERT_LT(holed.size(), s.mesh.size());
  SeamZipOptions o;
  o.max_edge = 2.0;
  std::vector<std::uint8_t> covered(s.positions.size(), 0);
  const std::vector<int> square_x = {4, 5}, square_y = {10, 11};
  for (int y : square_y)
    for (int x : square_x)
      covered[s.id(x, y)] = 1;
  const Triangles zip
    = zipSeams(s.positions, s.normals, s.region, s.seam, holed, o, covered);
  std::size_t inside = 0;
  for (const Triangle& t : zip)
    if (s.region[t.v[0]] == 0 && s.region[t.v[1]] == 0 && s.region[t.v[2]] == 0) {
      ++inside;
      for (const VertexIndex v : t.v)
        EXPECT_TRUE(covered[v]) << v; // only covered vertices close a one-region hole
    }
  EXPECT_GE(inside, 1u);
  const Triangles all = joined(holed, zip);
  const auto topo = countTopology(all);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  // Two faces over the square's corners again (either diagonal): the hole is closed.
  std::size_t in_square = 0;
  for (const Triangle& t : all)
    in_square += covered[t.v[0]] && covered[t.v[1]] && covered[t.v[2]];
  EXPECT_EQ(in_square, 2u);
  // Flags of the wrong size are bad arguments.
  EXPECT_TRUE(zipSeams(s.positions, s.normals, s.region, s.seam, holed, o,
                       std::vector<std::uint8_t>(3, 1))
                .empty());
}

TEST(SeamZipper, BadArgumentsGiveNothing)
{
  TwoSheets s(8, 8, 4, 1);
  SeamZipOptions o; // max_edge 0
  EXPECT_TRUE(zipSeams(s.positions, s.normals, s.region, s.seam, s.mesh, o).empty());
  o.max_edge = 2.0;
  std::vector<std::uint32_t> short_region(3, 0);
  EXPECT_TRUE(zipSeams(s.positions, s.normals, short_region, s.seam, s.mesh, o).empty());
  std::vector<Eigen::Vector3f> short_normals(3);
  EXPECT_TRUE(zipSeams(s.positions, short_normals, s.region, s.seam, s.mesh, o).empty());
  EXPECT_TRUE(zipSeams({}, {}, {}, {}, {}, o).empty());
  // No normals at all is allowed (orientation then comes from the sheets alone).
  EXPECT_FALSE(zipSeams(s.positions, {}, s.region, s.seam, s.mesh, o).empty());
}

} // namespace
