/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * HoleFiller: holes punched into generated surfaces of known truth (sphere, torus) are
 * closed manifold, consistently oriented and free of clashes, close to the truth; open
 * surfaces keep their border; the PolygonMesh overload; error paths.
 */
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/hole_filler.h>

#include "hole_meshes.h"
#include "mesh_checks.h"

#include <pcl/conversions.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <functional>

using namespace pcl_consensus;
using namespace pcl_consensus::test;

namespace {

struct PatchError
{
  double mean = 0.0, max = 0.0; ///< over the mesh's mean edge
};

/** Distance to the truth of the new vertices and of the patch faces' centroids. */
PatchError
patchError(const GeneratedMesh& m, std::size_t n, std::size_t first_patch_face,
           double spacing, const std::function<double(const Eigen::Vector3f&)>& distance)
{
  PatchError e;
  std::size_t count = 0;
  const auto add = [&](const Eigen::Vector3f& p) {
    const double d = distance(p) / spacing;
    e.mean += d;
    e.max = std::max(e.max, d);
    ++count;
  };
  for (std::size_t v = n; v < m.positions.size(); ++v)
    add(m.positions[v]);
  for (std::size_t f = first_patch_face; f < m.faces.size(); ++f) {
    const Triangle& t = m.faces[f];
    add((m.positions[t.v[0]] + m.positions[t.v[1]] + m.positions[t.v[2]]) / 3.f);
  }
  e.mean /= std::max<std::size_t>(count, 1);
  return e;
}

/** Closed, manifold, consistently oriented, no clash. */
void
expectWatertight(const GeneratedMesh& m)
{
  const TopologyCounts c = countTopology(m.faces);
  EXPECT_EQ(c.boundary_edges, 0u);
  EXPECT_EQ(c.nonmanifold_edges, 0u);
  EXPECT_EQ(c.nonmanifold_vertices, 0u);
  EXPECT_EQ(c.same_direction_pairs, 0u);
  EXPECT_EQ(c.degenerate_faces, 0u);
  EXPECT_EQ(countClashingFaces(m.positions, m.faces), 0u);
}

HoleFillingReport
fillAll(GeneratedMesh& m, HoleFillingOptions o = {})
{
  o.max_hole_edges = 100000;
  HoleFiller filler(o);
  HoleFillingReport r;
  EXPECT_TRUE(filler.fill(m.positions, m.faces, r));
  return r;
}

} // namespace

TEST(HoleFiller, FindsOneLoopPerHole)
{
  GeneratedMesh m = icosphere(4);
  EXPECT_TRUE(HoleFiller::findBoundaryLoops(m.positions, m.faces).empty());
  punchHole(m, Eigen::Vector3f(0, 0, 1), 0.4f);
  punchHole(m, Eigen::Vector3f(0, 0, -1), 0.2f);
  const auto loops = HoleFiller::findBoundaryLoops(m.positions, m.faces);
  ASSERT_EQ(loops.size(), 2u);
  const TopologyCounts c = countTopology(m.faces);
  EXPECT_EQ(loops[0].vertices.size() + loops[1].vertices.size(), c.boundary_edges);
  for (const BoundaryLoop& l : loops) {
    // The patch uses loop[i] → loop[i+1]: the mesh holds it reversed.
    const std::size_t k = l.vertices.size();
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint32_t a = l.vertices[i], b = l.vertices[(i + 1) % k];
      bool reversed = false;
      for (const Triangle& t : m.faces)
        for (int j = 0; j < 3; ++j)
          reversed |= t.v[j] == b && t.v[(j + 1) % 3] == a;
      EXPECT_TRUE(reversed);
    }
  }
}

TEST(HoleFiller, SphereHoleIsClosedNearTheTruth)
{
  for (const float radius : {0.25f, 0.5f, 0.8f}) {
    SCOPED_TRACE(radius);
    GeneratedMesh m = icosphere(5, 1.f, 0.2f);
    const double spacing = meanEdge(m.positions, m.faces);
    punchHole(m, Eigen::Vector3f(0.f, 0.6f, 0.8f), radius);
    const std::size_t n = m.positions.size();
    const HoleFillingReport r = fillAll(m);
    EXPECT_EQ(r.holes_closed, 1u);
    EXPECT_EQ(r.holes_left, 0u);
    EXPECT_GT(r.added_vertices, 0u);
    EXPECT_EQ(m.positions.size(), n + r.added_vertices);
    EXPECT_EQ(m.faces.size() - r.first_patch_face, r.patch_faces);
    expectWatertight(m);
    const PatchError e
      = patchError(m, n, r.first_patch_face, spacing,
                   [](const Eigen::Vector3f& p) { return sphereDistance(p, 1.0); });
    // A flat cap of the 0.8 hole would be 0.35 away (≈ 10 spacings): fairing follows the
    // curvature to a fraction of the spacing. The thin plate reproduces a paraboloid,
    // not a sphere: its error grows with the hole's radius to the fourth power.
    EXPECT_LT(e.mean, radius < 0.6f ? 0.25 : 0.6);
    EXPECT_LT(e.max, radius < 0.6f ? 1.0 : 2.0);
  }
}

TEST(HoleFiller, FairingBeatsTheFlatPatch)
{
  GeneratedMesh faired = icosphere(5, 1.f, 0.2f);
  const double spacing = meanEdge(faired.positions, faired.faces);
  punchHole(faired, Eigen::Vector3f(1.f, 0.f, 0.f), 0.6f);
  GeneratedMesh flat = faired;
  const std::size_t n = faired.positions.size();
  const auto dist = [](const Eigen::Vector3f& p) { return sphereDistance(p, 1.0); };
  const HoleFillingReport rf = fillAll(faired);
  HoleFillingOptions o;
  o.fair = false;
  const HoleFillingReport rn = fillAll(flat, o);
  ASSERT_EQ(rf.holes_closed, 1u);
  ASSERT_EQ(rn.holes_closed, 1u);
  const PatchError ef = patchError(faired, n, rf.first_patch_face, spacing, dist);
  const PatchError en = patchError(flat, n, rn.first_patch_face, spacing, dist);
  EXPECT_LT(ef.mean, 0.25 * en.mean);
  expectWatertight(flat);
  // Refinement: the patch's edges are about the mesh's.
  const double patch_edge
    = meanEdge(faired.positions,
               Triangles(faired.faces.begin() + rf.first_patch_face, faired.faces.end()));
  EXPECT_GT(patch_edge, 0.6 * spacing);
  EXPECT_LT(patch_edge, 1.6 * spacing);
}

TEST(HoleFiller, TorusHolesAreClosedNearTheTruth)
{
  GeneratedMesh m = torusMesh(120, 40);
  const double spacing = meanEdge(m.positions, m.faces);
  // One hole on the outer equator, one inside the ring, one across the top.
  punchHole(m, Eigen::Vector3f(1.35f, 0.f, 0.f), 0.2f);
  punchHole(m, Eigen::Vector3f(-0.65f, 0.f, 0.f), 0.12f);
  punchHole(m, Eigen::Vector3f(0.f, 1.f, 0.35f), 0.25f);
  ASSERT_EQ(HoleFiller::findBoundaryLoops(m.positions, m.faces).size(), 3u);
  const std::size_t n = m.positions.size();
  const HoleFillingReport r = fillAll(m);
  EXPECT_EQ(r.holes_closed, 3u);
  expectWatertight(m);
  const PatchError e
    = patchError(m, n, r.first_patch_face, spacing,
                 [](const Eigen::Vector3f& p) { return torusDistance(p, 1.0, 0.35); });
  EXPECT_LT(e.mean, 0.25);
  EXPECT_LT(e.max, 1.0);
}

TEST(HoleFiller, LongLoopIsSplitAndClosed)
{
  // A loop of several hundred edges goes through the shortest-waist split.
  GeneratedMesh m = icosphere(6, 1.f, 0.1f);
  punchHole(m, Eigen::Vector3f(0.f, 0.f, 1.f), 0.9f);
  const auto loops = HoleFiller::findBoundaryLoops(m.positions, m.faces);
  ASSERT_EQ(loops.size(), 1u);
  ASSERT_GT(loops[0].vertices.size(), 200u);
  const double spacing = meanEdge(m.positions, m.faces);
  const std::size_t n = m.positions.size();
  const HoleFillingReport r = fillAll(m);
  EXPECT_EQ(r.holes_closed, 1u);
  expectWatertight(m);
  const PatchError e
    = patchError(m, n, r.first_patch_face, spacing,
                 [](const Eigen::Vector3f& p) { return sphereDistance(p, 1.0); });
  EXPECT_LT(e.mean, 1.5); // a cap over 60° of the sphere: a flat one is ~17 spacings off
}

TEST(HoleFiller, WatertightKeepsTheBorderOfAnOpenSurface)
{
  // A wavy square sheet (a terrain) with a small hole: the border is kept open, the
  // hole closed only by size.
  GeneratedMesh m;
  const int g = 40;
  for (int i = 0; i <= g; ++i)
    for (int j = 0; j <= g; ++j)
      m.positions.emplace_back(i / float(g), j / float(g),
                               0.05f * std::sin(6.f * i / g) * std::cos(5.f * j / g));
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j) {
      const std::uint32_t a = i * (g + 1) + j, b = a + g + 1;
      m.faces.emplace_back(a, b, b + 1);
      m.faces.emplace_back(a, b + 1, a + 1);
    }
  punchHole(m, Eigen::Vector3f(0.5f, 0.5f, 0.f), 0.06f);
  ASSERT_EQ(HoleFiller::findBoundaryLoops(m.positions, m.faces).size(), 2u);
  // A lone triangle beside the sheet: with no component meant to be closed it is no
  // fragment to remove.
  const auto lone = static_cast<std::uint32_t>(m.positions.size());
  m.positions.emplace_back(0.5f, 0.5f, 0.3f);
  m.positions.emplace_back(0.52f, 0.5f, 0.3f);
  m.positions.emplace_back(0.5f, 0.52f, 0.3f);
  m.faces.emplace_back(lone, lone + 1, lone + 2);
  HoleFillingOptions o;
  o.watertight = true;
  GeneratedMesh w = m;
  HoleFillingReport r;
  ASSERT_TRUE(HoleFiller(o).fill(w.positions, w.faces, r));
  EXPECT_EQ(r.holes_closed, 0u);
  EXPECT_EQ(r.holes_left, 3u);
  EXPECT_EQ(r.removed_faces, 0u);
  EXPECT_EQ(w.faces.size(), m.faces.size());
  for (const HoleRecord& h : r.loops)
    EXPECT_EQ(h.reason, "border of an open surface");
  o.max_hole_edges = 50;
  ASSERT_TRUE(HoleFiller(o).fill(m.positions, m.faces, r));
  // The hole closes; the lone triangle's loop (3 edges) can only be closed by its own
  // reverse, a clash: watertight widens it, which removes the triangle.
  EXPECT_EQ(r.holes_closed, 1u);
  EXPECT_EQ(r.holes_left, 1u);
  EXPECT_EQ(r.removed_faces, 1u);
  EXPECT_EQ(countTopology(m.faces).boundary_edges, 4u * g);
  EXPECT_EQ(countClashingFaces(m.positions, m.faces), 0u);
}

TEST(HoleFiller, WatertightClosesAClosedObjectsHoles)
{
  GeneratedMesh m = icosphere(4);
  punchHole(m, Eigen::Vector3f(0, 0, 1), 0.5f);
  HoleFillingOptions o;
  o.watertight = true;
  HoleFiller filler(o);
  std::vector<std::uint32_t> comp;
  const auto loops = HoleFiller::findBoundaryLoops(m.positions, m.faces, &comp);
  double area = 0.0;
  for (const Triangle& t : m.faces)
    area += geometry::triangleArea(m.positions[t.v[0]], m.positions[t.v[1]],
                                   m.positions[t.v[2]]);
  EXPECT_TRUE(filler.isClosedSurface(loops, 0, area));
  o.single_view = true; // a depth frame is never meant to be closed
  EXPECT_FALSE(HoleFiller(o).isClosedSurface(loops, 0, area));
  HoleFillingReport r;
  ASSERT_TRUE(filler.fill(m.positions, m.faces, r));
  EXPECT_EQ(r.holes_closed, 1u);
  expectWatertight(m);
}

TEST(HoleFiller, ClashingPatchIsNotAdded)
{
  // Two parallel squares 0.01 apart, the lower with a hole whose flat patch would be
  // fine, the upper sheet dented through the hole: every patch crosses the dent.
  GeneratedMesh m = icosphere(4);
  punchHole(m, Eigen::Vector3f(0, 0, 1), 0.5f);
  const std::size_t n = m.positions.size();
  // A triangle through the hole's plane from far inside to outside.
  m.positions.emplace_back(0.f, 0.f, 0.5f);
  m.positions.emplace_back(0.05f, 0.f, 1.3f);
  m.positions.emplace_back(-0.05f, 0.02f, 1.3f);
  m.faces.emplace_back(n, n + 1, n + 2);
  const std::size_t faces = m.faces.size();
  HoleFillingOptions o;
  o.max_hole_edges = 1000;
  o.widen_rounds = 0;
  HoleFillingReport r;
  GeneratedMesh kept = m;
  ASSERT_TRUE(HoleFiller(o).fill(kept.positions, kept.faces, r));
  // The spike's own loop (3 edges) is closed by its reverse only as a duplicate: left.
  EXPECT_EQ(r.holes_closed, 0u);
  EXPECT_EQ(r.holes_left, 2u);
  for (const HoleRecord& h : r.loops)
    EXPECT_EQ(h.reason, "patch would intersect the mesh");
  EXPECT_EQ(kept.faces.size(), faces);
  EXPECT_EQ(kept.positions.size(), n + 3);
  // Widened (the default with watertight): the faces around both loops go, the spike
  // (a fragment) with them, and the wider hole closes.
  o.widen_rounds = 2;
  o.watertight = true;
  ASSERT_TRUE(HoleFiller(o).fill(m.positions, m.faces, r));
  EXPECT_EQ(r.holes_closed, 1u);
  EXPECT_EQ(r.holes_left, 0u);
  EXPECT_GT(r.removed_faces, 1u);
  EXPECT_EQ(r.patch_faces, m.faces.size() - r.first_patch_face);
  expectWatertight(m);
  for (const Triangle& t : m.faces) // the spike is gone
    EXPECT_FALSE(t.contains(static_cast<std::uint32_t>(n)));
}

TEST(HoleFiller, PolygonMeshOverload)
{
  GeneratedMesh g = icosphere(4);
  punchHole(g, Eigen::Vector3f(0, 1, 0), 0.4f);
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (const auto& p : g.positions) {
    pcl::PointNormal q;
    q.getVector3fMap() = p;
    q.getNormalVector3fMap() = p.normalized();
    cloud.push_back(q);
  }
  pcl::PolygonMesh mesh;
  pcl::toPCLPointCloud2(cloud, mesh.cloud);
  for (const Triangle& t : g.faces) {
    pcl::Vertices v;
    v.vertices.assign(t.v.begin(), t.v.end());
    mesh.polygons.push_back(v);
  }
  HoleFillingOptions o;
  o.max_hole_edges = 1000;
  HoleFillingReport r;
  ASSERT_TRUE(HoleFiller(o).fill(mesh, r));
  ASSERT_EQ(r.holes_closed, 1u);
  pcl::PointCloud<pcl::PointNormal> out;
  pcl::fromPCLPointCloud2(mesh.cloud, out);
  ASSERT_EQ(out.size(), cloud.size() + r.added_vertices);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    ASSERT_EQ(out[i].getVector3fMap(), cloud[i].getVector3fMap());
  for (std::size_t i = cloud.size(); i < out.size(); ++i) // new normals point outward
    EXPECT_GT(out[i].getNormalVector3fMap().dot(out[i].getVector3fMap()), 0.5f);
  Triangles faces;
  for (const auto& p : mesh.polygons)
    faces.emplace_back(p.vertices[0], p.vertices[1], p.vertices[2]);
  EXPECT_EQ(countTopology(faces).boundary_edges, 0u);
  pcl::PolygonMesh bad;
  EXPECT_FALSE(HoleFiller(o).fill(bad, r));
}

TEST(HoleFiller, ErrorsAndNothingSelected)
{
  GeneratedMesh m = icosphere(3);
  punchHole(m, Eigen::Vector3f(0, 0, 1), 0.4f);
  HoleFillingReport r;
  const GeneratedMesh before = m;
  ASSERT_TRUE(HoleFiller().fill(m.positions, m.faces, r)); // default closes nothing
  EXPECT_EQ(r.holes_left, 1u);
  EXPECT_EQ(r.loops[0].reason, "not selected");
  EXPECT_EQ(m.faces.size(), before.faces.size());
  m.faces.emplace_back(0, 1, static_cast<std::uint32_t>(m.positions.size()));
  EXPECT_FALSE(HoleFiller().fill(m.positions, m.faces, r));
}
