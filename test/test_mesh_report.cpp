/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * MeshReport: every count on hand-made meshes, the JSON and summary outputs, bad input,
 * and agreement number for number with the independent checker shared/tools/meshcheck.py
 * on hand-made, random and generated meshes and on the real bun_zipper.ply; the roughness
 * on planes, zig-zags and flipped meshes and against shared/tools/roughness.py.
 */
#include "core/geometry.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mesh_report.h>

#include <pcl/common/io.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

using namespace pcl_consensus;

namespace {

using Positions = std::vector<Eigen::Vector3f>;

struct Mesh
{
  std::string name;
  Positions points;
  Triangles faces;
  Positions normals; // empty: none
};

MeshReport
reportOf(const Mesh& mesh, const MeshReportOptions& options = {})
{
  MeshReport r;
  EXPECT_TRUE(computeMeshReport(
    mesh.points, mesh.normals.empty() ? nullptr : &mesh.normals, mesh.faces, r, options))
    << mesh.name;
  return r;
}

// ------------------------------------------------------------------ hand-made meshes

/** Regular-ish tetrahedron, faces oriented outward. */
Mesh
tetrahedron(float dx = 0.f)
{
  Mesh m;
  m.name = "tetrahedron";
  m.points = {{dx + 0.f, 0.f, 0.f},
              {dx + 1.f, 0.f, 0.f},
              {dx + 0.f, 1.f, 0.f},
              {dx + 0.f, 0.f, 1.f}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  return m;
}

/** Unit square in z = 0 as two counter-clockwise triangles (normal +z). */
Mesh
square()
{
  Mesh m;
  m.name = "square";
  m.points = {{0.f, 0.f, 0.f}, {1.f, 0.f, 0.f}, {1.f, 1.f, 0.f}, {0.f, 1.f, 0.f}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

/** Two triangles touching only at vertex 0. */
Mesh
bowTie()
{
  Mesh m;
  m.name = "bow_tie";
  m.points = {{0.f, 0.f, 0.f},
              {1.f, 0.f, 0.f},
              {1.f, 1.f, 0.f},
              {-1.f, 0.f, 0.f},
              {-1.f, -1.f, 0.f}};
  m.faces = {{0, 1, 2}, {0, 3, 4}};
  return m;
}

/** Three faces on edge (0,1), fins at different angles. */
Mesh
threeFacesOnEdge()
{
  Mesh m;
  m.name = "three_faces_on_edge";
  m.points = {{0.f, 0.f, 0.f},
              {1.f, 0.f, 0.f},
              {0.5f, 1.f, 0.f},
              {0.5f, -1.f, 0.f},
              {0.5f, 0.f, 1.f}};
  m.faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  return m;
}

/** The square with its second triangle flipped. */
Mesh
flippedSquare()
{
  Mesh m = square();
  m.name = "flipped_square";
  m.faces[1] = {0, 3, 2};
  return m;
}

/** Two disjoint tetrahedra. */
Mesh
twoTetrahedra()
{
  Mesh a = tetrahedron(), b = tetrahedron(5.f);
  a.name = "two_tetrahedra";
  for (const Triangle& t : b.faces)
    a.faces.emplace_back(t[0] + 4, t[1] + 4, t[2] + 4);
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  return a;
}

/** Tetrahedron plus a degenerate face and a rotated copy of face 0. */
Mesh
degenerateAndDuplicate()
{
  Mesh m = tetrahedron();
  m.name = "degenerate_and_duplicate";
  m.faces.emplace_back(0, 0, 1);
  m.faces.emplace_back(2, 1, 0); // face 0 = (0,2,1) rotated
  return m;
}

/** Equilateral triangle of side 1 plus two unused points. */
Mesh
equilateral()
{
  Mesh m;
  m.name = "equilateral";
  m.points = {{0.f, 0.f, 0.f},
              {1.f, 0.f, 0.f},
              {0.5f, std::sqrt(3.f) / 2.f, 0.f},
              {3.f, 3.f, 3.f},
              {4.f, 4.f, 4.f}};
  m.faces = {{0, 1, 2}};
  return m;
}

/** Two triangles crossing each other (no shared vertex). */
Mesh
crossingPair()
{
  Mesh m;
  m.name = "crossing_pair";
  m.points = {{0.f, 0.f, 0.f},    {2.f, 0.f, 0.f},   {0.f, 2.f, 0.f},
              {0.5f, 0.5f, -1.f}, {0.5f, 0.5f, 1.f}, {3.f, 3.f, 0.f}};
  m.faces = {{0, 1, 2}, {3, 5, 4}};
  return m;
}

// ------------------------------------------------------------------ generated meshes

/** Random triangle soup over few vertices: every kind of defect, degenerate faces
 * included, so the counting rules are exercised far beyond manifold meshes. */
Mesh
randomSoup(unsigned seed, std::size_t n_points, std::size_t n_faces)
{
  Mesh m;
  m.name = "soup_" + std::to_string(seed);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-1.f, 1.f);
  std::uniform_int_distribution<VertexIndex> index(
    0, static_cast<VertexIndex>(n_points - 1));
  for (std::size_t i = 0; i < n_points; ++i) {
    m.points.emplace_back(coord(rng), coord(rng), coord(rng));
    m.normals.emplace_back(Eigen::Vector3f(coord(rng), coord(rng), coord(rng)));
  }
  for (std::size_t f = 0; f < n_faces; ++f)
    m.faces.emplace_back(index(rng), index(rng), index(rng));
  return m;
}

/** Torus grid (nu × nv quads split in two), outward normals; a share of faces removed
 * (holes, bow-ties), a share flipped (orientation conflicts), plus unreferenced points.
 */
Mesh
damagedTorus(unsigned seed, int nu, int nv, double p_remove, double p_flip)
{
  Mesh m;
  m.name = "torus_" + std::to_string(seed);
  const float R = 2.f, r = 0.7f;
  const float kPi = 3.14159265358979f;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const float u = 2.f * kPi * i / nu, v = 2.f * kPi * j / nv;
      m.points.emplace_back((R + r * std::cos(v)) * std::cos(u),
                            (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
      m.normals.emplace_back(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u),
                             std::sin(v));
    }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  auto id = [&](int i, int j) {
    return static_cast<VertexIndex>(((i + nu) % nu) * nv + (j + nv) % nv);
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const Triangle quad[2] = {{id(i, j), id(i + 1, j), id(i + 1, j + 1)},
                                {id(i, j), id(i + 1, j + 1), id(i, j + 1)}};
      for (const Triangle& t : quad) {
        if (coin(rng) < p_remove)
          continue;
        m.faces.push_back(coin(rng) < p_flip ? t.flipped() : t);
      }
    }
  for (int k = 0; k < 7; ++k) { // unreferenced points
    m.points.emplace_back(10.f + k, 0.f, 0.f);
    m.normals.emplace_back(0.f, 0.f, 1.f);
  }
  return m;
}

// ------------------------------------------------------------------ meshcheck plumbing

std::string
sharedTools()
{
  return std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/../tools";
}

/** Empty when meshcheck can run, else why not (the reason for GTEST_SKIP). */
std::string
meshcheckUnavailable()
{
  if (!std::filesystem::exists(sharedTools() + "/meshcheck.py"))
    return "shared folder missing: no " + sharedTools() + "/meshcheck.py";
  if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") != 0)
    return "/usr/bin/python3 with numpy is not available";
  return {};
}

std::string
runCommand(const std::string& command)
{
  std::string out;
  if (std::FILE* p = popen(command.c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0)
      out.append(buf, n);
    pclose(p);
  }
  return out;
}

std::string
tempPath(const std::string& name, const std::string& ext)
{
  return (std::filesystem::temp_directory_path()
          / ("pcl_consensus_mesh_report_" + std::to_string(::getpid()) + "_" + name
             + ext))
    .string();
}

/** ASCII PLY; %.9g round-trips float exactly, so the checker sees our coordinates. */
void
writePly(const std::string& path, const Mesh& m)
{
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr) << path;
  const bool normals = !m.normals.empty();
  std::fprintf(f, "ply\nformat ascii 1.0\nelement vertex %zu\n", m.points.size());
  std::fprintf(f, "property float x\nproperty float y\nproperty float z\n");
  if (normals)
    std::fprintf(f, "property float nx\nproperty float ny\nproperty float nz\n");
  std::fprintf(f,
               "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               m.faces.size());
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const Eigen::Vector3f& p = m.points[i];
    std::fprintf(f, "%.9g %.9g %.9g", p.x(), p.y(), p.z());
    if (normals)
      std::fprintf(f, " %.9g %.9g %.9g", m.normals[i].x(), m.normals[i].y(),
                   m.normals[i].z());
    std::fprintf(f, "\n");
  }
  for (const Triangle& t : m.faces)
    std::fprintf(f, "3 %u %u %u\n", t[0], t[1], t[2]);
  std::fclose(f);
}

/** Value at a dotted key path in flat-ish JSON text ("quality.radius_ratio.mean"): each
 * segment is searched after the previous one, enough for meshcheck's and our own output.
 * False when missing or not a number. */
bool
jsonNumber(const std::string& json, const std::string& path, double& value)
{
  std::size_t pos = 0, start = 0;
  while (start <= path.size()) {
    const std::size_t dot = std::min(path.find('.', start), path.size());
    const std::string quoted = "\"" + path.substr(start, dot - start) + "\"";
    pos = json.find(quoted, pos);
    if (pos == std::string::npos)
      return false;
    pos += quoted.size();
    start = dot + 1;
  }
  while (pos < json.size() && (json[pos] == ':' || json[pos] == ' ' || json[pos] == '\n'))
    ++pos;
  char* end = nullptr;
  value = std::strtod(json.c_str() + pos, &end);
  return end != json.c_str() + pos;
}

/** Runs meshcheck on \a ply and compares every shared figure with \a r. */
void
expectAgreement(const std::string& ply, const MeshReport& r, bool with_normals,
                const std::string& what)
{
  std::string command = "/usr/bin/python3 " + sharedTools() + "/meshcheck.py " + ply;
  if (with_normals)
    command += " --normals-from " + ply;
  const std::string json = runCommand(command + " 2>/dev/null");
  ASSERT_NE(json.find("\"faces\""), std::string::npos)
    << what << ": meshcheck said: " << json;
  SCOPED_TRACE(what + ": meshcheck " + json);
  const std::pair<const char*, std::size_t> counts[]
    = {{"points", r.points},
       {"faces", r.faces},
       {"degenerate_faces", r.degenerate_faces},
       {"duplicate_faces", r.duplicate_faces},
       {"same_direction_halfedge_pairs", r.same_direction_halfedge_pairs},
       {"edges", r.edges},
       {"boundary_edges", r.boundary_edges},
       {"nonmanifold_edges", r.nonmanifold_edges},
       {"vertices_used", r.vertices_used},
       {"components", r.components},
       {"nonmanifold_vertices", r.nonmanifold_vertices},
       {"boundary_loops", r.boundary_loops},
       {"quality.radius_ratio.below_0_1", r.radius_ratio.below_0_1},
       {"quality.mean_ratio.below_0_1", r.mean_ratio.below_0_1}};
  for (const auto& c : counts) {
    double v = -1.0;
    ASSERT_TRUE(jsonNumber(json, c.first, v)) << c.first;
    EXPECT_EQ(static_cast<std::size_t>(v), c.second) << c.first;
  }
  double v = 0.0;
  ASSERT_TRUE(jsonNumber(json, "euler", v));
  EXPECT_EQ(static_cast<long long>(v), r.euler) << "euler";
  ASSERT_TRUE(jsonNumber(json, "vertex_coverage", v));
  EXPECT_NEAR(v, r.vertex_coverage, 1e-5) << "vertex_coverage (rounded to 5 digits)";
  // meshcheck rounds the statistics to 4 digits.
  const std::pair<const char*, double> stats[]
    = {{"quality.radius_ratio.mean", r.radius_ratio.mean},
       {"quality.radius_ratio.median", r.radius_ratio.median},
       {"quality.radius_ratio.std", r.radius_ratio.stddev},
       {"quality.mean_ratio.mean", r.mean_ratio.mean},
       {"quality.mean_ratio.median", r.mean_ratio.median},
       {"quality.mean_ratio.std", r.mean_ratio.stddev}};
  for (const auto& s : stats) {
    ASSERT_TRUE(jsonNumber(json, s.first, v)) << s.first;
    EXPECT_NEAR(v, s.second, 1e-3) << s.first;
  }
  ASSERT_TRUE(jsonNumber(json, "quality.area", v));
  EXPECT_NEAR(v, r.area, 1e-6 * std::max(1.0, v)) << "area";
  ASSERT_TRUE(jsonNumber(json, "quality.mean_edge", v));
  EXPECT_NEAR(v, r.mean_edge, 1e-6 * std::max(1.0, v)) << "mean_edge";
  if (with_normals) {
    ASSERT_TRUE(r.has_normal_agreement);
    ASSERT_TRUE(jsonNumber(json, "faces_agree_with_normals", v));
    EXPECT_NEAR(v, r.faces_agree_with_normals, 1e-5) << "faces_agree_with_normals";
  }
}

void
expectAgreement(const Mesh& m)
{
  const std::string ply = tempPath(m.name, ".ply");
  writePly(ply, m);
  expectAgreement(ply, reportOf(m), !m.normals.empty(), m.name);
  std::remove(ply.c_str());
}

} // namespace

// ==================================================================== hand-made counts

// The public header spells the clash test's default fold angle out (geometry.h is
// internal): the two must stay the same number.
TEST(MeshReport, FoldAngleDefaultIsTheClashTests)
{
  EXPECT_EQ(MeshReportOptions().fold_angle, geometry::kDefaultFoldAngle);
}

TEST(MeshReport, TetrahedronIsClosed)
{
  const MeshReport r = reportOf(tetrahedron());
  EXPECT_TRUE(r.error.empty());
  EXPECT_EQ(r.points, 4u);
  EXPECT_EQ(r.vertices_used, 4u);
  EXPECT_DOUBLE_EQ(r.vertex_coverage, 1.0);
  EXPECT_EQ(r.faces, 4u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.euler, 2);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_EQ(r.duplicate_faces, 0u);
  ASSERT_TRUE(r.faces_intersecting_computed);
  EXPECT_EQ(r.faces_intersecting, 0u);
  EXPECT_FALSE(r.has_normal_agreement);
  EXPECT_GT(r.area, 0.0);
}

TEST(MeshReport, SquareHasOneLoopOfFourEdges)
{
  const MeshReport r = reportOf(square());
  EXPECT_EQ(r.faces, 2u);
  EXPECT_EQ(r.edges, 5u);
  EXPECT_EQ(r.boundary_edges, 4u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.euler, 1); // a disc
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.faces_intersecting, 0u);
  EXPECT_NEAR(r.area, 1.0, 1e-12);
}

TEST(MeshReport, BowTieVertexIsNonManifold)
{
  const MeshReport r = reportOf(bowTie());
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.components, 2u); // a shared vertex does not join faces
  EXPECT_EQ(r.boundary_edges, 6u);
  // meshcheck's walk passes through the bow-tie vertex: one walk covers both triangles.
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.euler, 1);
}

TEST(MeshReport, EdgeWithThreeFacesIsNonManifold)
{
  const MeshReport r = reportOf(threeFacesOnEdge());
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  EXPECT_EQ(r.edges, 7u);
  EXPECT_EQ(r.boundary_edges, 6u);
  // (0,1) is used forward by faces 0 and 2.
  EXPECT_EQ(r.same_direction_halfedge_pairs, 1u);
  EXPECT_EQ(r.nonmanifold_vertices,
            0u); // the fans at 0 and 1 are joined through the edge
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.euler, 1);
}

TEST(MeshReport, FlippedFaceIsAnOrientationConflict)
{
  const MeshReport r = reportOf(flippedSquare());
  EXPECT_EQ(r.same_direction_halfedge_pairs, 1u);
  EXPECT_EQ(r.boundary_edges, 4u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.components, 1u);
}

TEST(MeshReport, TwoComponents)
{
  const MeshReport r = reportOf(twoTetrahedra());
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.euler, 4);
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.vertices_used, 8u);
  EXPECT_EQ(r.faces_intersecting, 0u);
}

TEST(MeshReport, DegenerateAndDuplicateFaces)
{
  const MeshReport r = reportOf(degenerateAndDuplicate());
  EXPECT_EQ(r.faces, 6u);
  EXPECT_EQ(r.degenerate_faces, 1u);
  EXPECT_EQ(r.duplicate_faces, 1u);
  // The copy repeats the directed edges (0,2), (2,1), (1,0) of face 0, and the
  // degenerate face's (0,1) repeats face 1's: 4 directed edges used twice or more.
  EXPECT_EQ(r.same_direction_halfedge_pairs, 4u);
  // Face 0 and its copy clash; the degenerate face is skipped by the clash counter.
  EXPECT_EQ(r.faces_intersecting, 2u);
  // Edges: the tetrahedron's 6 plus the loop (0,0).
  EXPECT_EQ(r.edges, 7u);
  EXPECT_EQ(r.euler, 4 - 7 + 6);
  // A triangle and its flipped copy: a duplicate, but no same-direction pair.
  Mesh pillow = equilateral();
  pillow.faces.push_back(pillow.faces[0].flipped());
  const MeshReport f = reportOf(pillow);
  EXPECT_EQ(f.duplicate_faces, 1u);
  EXPECT_EQ(f.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(f.boundary_edges, 0u);
  EXPECT_EQ(f.euler, 2);
}

TEST(MeshReport, EquilateralTriangleHasQualityOne)
{
  const MeshReport r = reportOf(equilateral());
  EXPECT_NEAR(r.radius_ratio.mean, 1.0, 1e-6);
  EXPECT_NEAR(r.radius_ratio.median, 1.0, 1e-6);
  EXPECT_NEAR(r.radius_ratio.stddev, 0.0, 1e-9);
  EXPECT_NEAR(r.mean_ratio.mean, 1.0, 1e-6);
  EXPECT_EQ(r.radius_ratio.below_0_1, 0u);
  EXPECT_EQ(r.vertices_used, 3u);
  EXPECT_NEAR(r.vertex_coverage, 0.6, 1e-12);
  EXPECT_NEAR(r.mean_edge, 1.0, 1e-6);
}

TEST(MeshReport, QualityStatisticsOfTwoFaces)
{
  // Equilateral (1) and right isosceles (2√2 − 2 radius ratio, √3/2... mean ratio
  // 4√3·0.5/4 = √3/2): the median of an even count is the mean of the middle two.
  Mesh m = equilateral();
  m.points.push_back({0.f, 0.f, 5.f});
  m.points.push_back({1.f, 0.f, 5.f});
  m.points.push_back({0.f, 1.f, 5.f});
  m.faces.emplace_back(5, 6, 7);
  const MeshReport r = reportOf(m);
  const double rr = 2.0 * std::sqrt(2.0) - 2.0, mr = std::sqrt(3.0) / 2.0;
  EXPECT_NEAR(r.radius_ratio.mean, 0.5 * (1.0 + rr), 1e-6);
  EXPECT_NEAR(r.radius_ratio.median, 0.5 * (1.0 + rr), 1e-6);
  EXPECT_NEAR(r.radius_ratio.stddev, 0.5 * (1.0 - rr), 1e-6);
  EXPECT_NEAR(r.mean_ratio.mean, 0.5 * (1.0 + mr), 1e-6);
  // A flat face (collinear points) has quality 0.
  m.points.push_back({2.f, 0.f, 5.f});
  m.faces.emplace_back(5, 6, 8);
  const MeshReport flat = reportOf(m);
  EXPECT_EQ(flat.radius_ratio.below_0_1, 1u);
  EXPECT_NEAR(flat.radius_ratio.median, rr, 1e-6);
}

TEST(MeshReport, FacesAgreeWithNormals)
{
  Mesh m = square();
  m.normals.assign(4, Eigen::Vector3f(0.f, 0.f, 1.f));
  MeshReport r = reportOf(m);
  ASSERT_TRUE(r.has_normal_agreement);
  EXPECT_DOUBLE_EQ(r.faces_agree_with_normals, 1.0);
  m.normals.assign(4, Eigen::Vector3f(0.f, 0.f, -1.f));
  EXPECT_DOUBLE_EQ(reportOf(m).faces_agree_with_normals, 0.0);
  m = flippedSquare();
  m.normals.assign(4, Eigen::Vector3f(0.f, 0.f, 1.f));
  EXPECT_DOUBLE_EQ(reportOf(m).faces_agree_with_normals, 0.5);
  // Normals of the wrong length: not computed (warning), report still valid.
  m.normals.resize(3);
  r = reportOf(m);
  EXPECT_FALSE(r.has_normal_agreement);
}

TEST(MeshReport, FacesIntersecting)
{
  MeshReport r = reportOf(crossingPair());
  ASSERT_TRUE(r.faces_intersecting_computed);
  EXPECT_EQ(r.faces_intersecting, 2u);
  MeshReportOptions off;
  off.compute_intersections = false;
  r = reportOf(crossingPair(), off);
  EXPECT_FALSE(r.faces_intersecting_computed);
  EXPECT_NE(toJson(r).find("\"faces_intersecting\": null"), std::string::npos);
}

TEST(MeshReport, EmptyMesh)
{
  Mesh m = square();
  m.faces.clear();
  const MeshReport r = reportOf(m);
  EXPECT_TRUE(r.error.empty());
  EXPECT_EQ(r.points, 4u);
  EXPECT_EQ(r.faces, 0u);
  EXPECT_EQ(r.vertices_used, 0u);
  EXPECT_EQ(r.components, 0u);
  EXPECT_EQ(r.euler, 0);
  EXPECT_EQ(r.vertex_coverage, 0.0);
  EXPECT_FALSE(r.has_normal_agreement);
  MeshReport none;
  EXPECT_TRUE(computeMeshReport(Positions{}, nullptr, Triangles{}, none));
  EXPECT_EQ(none.vertex_coverage, 0.0);
}

TEST(MeshReport, IndexOutOfRangeIsReported)
{
  Mesh m = square();
  m.faces.emplace_back(0, 2, 4);
  MeshReport r;
  r.candidates = 7; // stale content is cleared
  EXPECT_FALSE(computeMeshReport(m.points, nullptr, m.faces, r));
  EXPECT_EQ(r.error, "face index out of range");
  EXPECT_EQ(r.points, 4u);
  EXPECT_EQ(r.faces, 3u);
  EXPECT_EQ(r.candidates, 0u);
  EXPECT_EQ(r.vertices_used, 0u);
  EXPECT_NE(toJson(r).find("\"error\": \"face index out of range\""), std::string::npos);
  EXPECT_NE(summaryLine(r).find("invalid mesh"), std::string::npos);
}

TEST(MeshReport, NonFinitePositionGivesZeroQuality)
{
  Mesh m = square();
  m.points[3] = Eigen::Vector3f(std::nanf(""), 0.f, 0.f);
  m.normals.assign(4, Eigen::Vector3f(0.f, 0.f, 1.f));
  MeshReportOptions options;
  const MeshReport r = reportOf(m, options);
  EXPECT_EQ(r.radius_ratio.below_0_1, 1u);
  EXPECT_DOUBLE_EQ(r.faces_agree_with_normals, 0.5);
  EXPECT_NEAR(r.area, 0.5, 1e-12);
  EXPECT_EQ(r.boundary_loops, 1u); // topology does not look at positions
}

// ==================================================================== PCL overloads

TEST(MeshReport, PointCloudOverloadFansPolygonsAndUsesNormals)
{
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (const Eigen::Vector3f& p : square().points) {
    pcl::PointNormal q;
    q.getVector3fMap() = p;
    q.getNormalVector3fMap() = Eigen::Vector3f(0.f, 0.f, 1.f);
    cloud.push_back(q);
  }
  std::vector<pcl::Vertices> polygons(3);
  polygons[0].vertices = {0, 1, 2, 3}; // a quad: fanned into (0,1,2), (0,2,3)
  polygons[1].vertices = {0, 1};       // too short: ignored
  MeshReport r;
  ASSERT_TRUE(computeMeshReport(cloud, polygons, r));
  EXPECT_EQ(r.faces, 2u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.euler, 1);
  ASSERT_TRUE(r.has_normal_agreement);
  EXPECT_DOUBLE_EQ(r.faces_agree_with_normals, 1.0);
  // A negative index is out of range.
  polygons[2].vertices = {0, 1, -1};
  EXPECT_FALSE(computeMeshReport(cloud, polygons, r));
  EXPECT_EQ(r.error, "face index out of range");
}

TEST(MeshReport, PolygonMeshOverload)
{
  pcl::PointCloud<pcl::PointXYZINormal> cloud;
  for (const Eigen::Vector3f& p : tetrahedron().points) {
    pcl::PointXYZINormal q;
    q.getVector3fMap() = p;
    q.getNormalVector3fMap() = p - Eigen::Vector3f(0.25f, 0.25f, 0.25f);
    cloud.push_back(q);
  }
  pcl::PolygonMesh mesh;
  pcl::toPCLPointCloud2(cloud, mesh.cloud);
  for (const Triangle& t : tetrahedron().faces) {
    pcl::Vertices v;
    v.vertices = {static_cast<pcl::index_t>(t[0]), static_cast<pcl::index_t>(t[1]),
                  static_cast<pcl::index_t>(t[2])};
    mesh.polygons.push_back(v);
  }
  MeshReport r;
  ASSERT_TRUE(computeMeshReport(mesh, r));
  EXPECT_EQ(r.points, 4u);
  EXPECT_EQ(r.euler, 2);
  ASSERT_TRUE(r.has_normal_agreement);
  EXPECT_DOUBLE_EQ(r.faces_agree_with_normals, 1.0);
  // Without normals: no agreement figure.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(cloud, xyz);
  pcl::toPCLPointCloud2(xyz, mesh.cloud);
  ASSERT_TRUE(computeMeshReport(mesh, r));
  EXPECT_FALSE(r.has_normal_agreement);
  // Without x, y, z: an error.
  pcl::PointCloud<pcl::Normal> only_normals;
  only_normals.resize(4);
  pcl::toPCLPointCloud2(only_normals, mesh.cloud);
  EXPECT_FALSE(computeMeshReport(mesh, r));
  EXPECT_FALSE(r.error.empty());
}

// ==================================================================== outputs

TEST(MeshReport, JsonHasEveryKeyInOrder)
{
  Mesh m = square();
  m.normals.assign(4, Eigen::Vector3f(0.f, 0.f, 1.f));
  MeshReport r = reportOf(m);
  r.candidates = 123;
  r.samples = 9;
  r.stage_seconds = {{"sampling", 1.5}, {"extraction", 0.25}, {"name \"quoted\"", 0.0}};
  r.points_moved = true;
  const std::string json = toJson(r);
  const char* keys[] = {"points",
                        "vertices_used",
                        "vertex_coverage",
                        "faces",
                        "degenerate_faces",
                        "duplicate_faces",
                        "edges",
                        "boundary_edges",
                        "nonmanifold_edges",
                        "nonmanifold_vertices",
                        "same_direction_halfedge_pairs",
                        "boundary_loops",
                        "components",
                        "euler",
                        "faces_intersecting",
                        "quality",
                        "radius_ratio",
                        "mean",
                        "median",
                        "std",
                        "below_0_1",
                        "mean_ratio",
                        "area",
                        "mean_edge",
                        "faces_agree_with_normals",
                        "roughness",
                        "median_deg",
                        "frac_over_45",
                        "frac_over_90",
                        "faces_measured",
                        "oriented",
                        "candidates",
                        "samples",
                        "stage_seconds",
                        "sampling",
                        "extraction",
                        "total_seconds",
                        "peak_memory_bytes",
                        "points_moved"};
  std::size_t pos = 0;
  for (const char* k : keys) {
    const std::size_t at = json.find(std::string("\"") + k + "\":", pos);
    ASSERT_NE(at, std::string::npos) << k << " missing or out of order in\n" << json;
    pos = at;
  }
  EXPECT_EQ(json.find("\"error\""), std::string::npos);
  double v = 0.0;
  ASSERT_TRUE(jsonNumber(json, "boundary_loops", v));
  EXPECT_EQ(v, 1.0);
  ASSERT_TRUE(jsonNumber(json, "quality.mean_ratio.mean", v));
  EXPECT_NEAR(v, r.mean_ratio.mean, 1e-9);
  ASSERT_TRUE(jsonNumber(json, "total_seconds", v));
  EXPECT_DOUBLE_EQ(v, 1.75);
  EXPECT_NE(json.find("\"points_moved\": true"), std::string::npos);
  EXPECT_NE(json.find("\"name \\\"quoted\\\"\": 0"), std::string::npos);
  // Single-line form.
  const std::string line = toJson(r, 0);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.rfind("{\"points\": 4, ", 0), 0u) << line;
  // Both forms are valid JSON (checked by Python's parser when it is there).
  if (std::system("/usr/bin/python3 -c 'pass' >/dev/null 2>&1") == 0) {
    for (const std::string& text : {json, line}) {
      const std::string path = tempPath("json", ".json");
      std::ofstream(path) << text;
      EXPECT_EQ(
        std::system(
          ("/usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' " + path)
            .c_str()),
        0)
        << text;
      std::remove(path.c_str());
    }
  }
  // saveJson writes the same text; an unwritable path fails.
  const std::string path = tempPath("save", ".json");
  ASSERT_TRUE(saveJson(path, r));
  std::ifstream in(path);
  const std::string saved((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(saved, json);
  std::remove(path.c_str());
  EXPECT_FALSE(saveJson("/nonexistent_dir_pcl_consensus/x.json", r));
}

TEST(MeshReport, JsonEmptyStagesAndNoNormals)
{
  const MeshReport r = reportOf(tetrahedron());
  const std::string json = toJson(r, 0);
  EXPECT_NE(json.find("\"stage_seconds\": {}"), std::string::npos) << json;
  EXPECT_NE(json.find("\"faces_agree_with_normals\": null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"faces_intersecting\": 0"), std::string::npos) << json;
}

TEST(MeshReport, SummaryLine)
{
  MeshReport r = reportOf(bowTie());
  r.stage_seconds = {{"a", 1.0}, {"b", 0.25}};
  EXPECT_EQ(summaryLine(r),
            "points 5, faces 2, coverage 100.00%, non-manifold 1 (0 edges, 1 vertices), "
            "1.25 s");
}

TEST(MeshReport, PeakMemoryIsKnownOnLinux)
{
  if (!std::filesystem::exists("/proc/self/status"))
    GTEST_SKIP() << "no /proc/self/status";
  EXPECT_GT(peakMemoryBytes(), 1024u * 1024u); // any process has > 1 MiB resident
  EXPECT_GT(reportOf(square()).peak_memory_bytes, 0u);
}

// ==================================================================== vs meshcheck.py

TEST(MeshReportVsMeshcheck, HandMadeMeshes)
{
  const std::string why = meshcheckUnavailable();
  if (!why.empty())
    GTEST_SKIP() << why;
  Mesh normals_square = flippedSquare();
  normals_square.name = "flipped_square_normals";
  normals_square.normals.assign(4, Eigen::Vector3f(0.f, 0.f, 1.f));
  for (const Mesh& m : {tetrahedron(), square(), bowTie(), threeFacesOnEdge(),
                        flippedSquare(), twoTetrahedra(), degenerateAndDuplicate(),
                        equilateral(), crossingPair(), normals_square})
    expectAgreement(m);
}

TEST(MeshReportVsMeshcheck, RandomSoups)
{
  const std::string why = meshcheckUnavailable();
  if (!why.empty())
    GTEST_SKIP() << why;
  // Few vertices, many faces: multiple non-manifold edges and vertices, conflicts,
  // degenerate faces and tangled boundary walks. Larger, sparser soups too.
  for (unsigned seed = 1; seed <= 12; ++seed)
    expectAgreement(randomSoup(seed, 8 + 4 * seed, 6 * seed));
  expectAgreement(randomSoup(101, 2000, 3000));
  expectAgreement(randomSoup(102, 300, 3000));
}

TEST(MeshReportVsMeshcheck, DamagedTori)
{
  const std::string why = meshcheckUnavailable();
  if (!why.empty())
    GTEST_SKIP() << why;
  const MeshReport clean = reportOf(damagedTorus(0, 40, 20, 0.0, 0.0));
  EXPECT_EQ(clean.euler, 0); // a torus
  EXPECT_EQ(clean.boundary_edges, 0u);
  EXPECT_EQ(clean.faces_intersecting, 0u);
  EXPECT_DOUBLE_EQ(clean.faces_agree_with_normals, 1.0);
  expectAgreement(damagedTorus(0, 40, 20, 0.0, 0.0));
  expectAgreement(damagedTorus(1, 40, 20, 0.05, 0.0));  // holes, some bow-ties
  expectAgreement(damagedTorus(2, 40, 20, 0.2, 0.05));  // many holes, flips
  expectAgreement(damagedTorus(3, 120, 60, 0.3, 0.02)); // 14k faces
}

TEST(MeshReportVsMeshcheck, BunZipper)
{
  const std::string why = meshcheckUnavailable();
  if (!why.empty())
    GTEST_SKIP() << why;
  const std::string path = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/bun_zipper.ply";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared data missing: " << path;
  pcl::PolygonMesh mesh;
  ASSERT_EQ(pcl::io::loadPLYFile(path, mesh), 0) << path;
  MeshReport r;
  ASSERT_TRUE(computeMeshReport(mesh, r));
  // Figures of shared/data/README.md.
  EXPECT_EQ(r.points, 35947u);
  EXPECT_EQ(r.faces, 69451u);
  EXPECT_EQ(r.vertices_used, 35947u - 1113u);
  EXPECT_EQ(r.boundary_loops, 5u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  ASSERT_TRUE(r.faces_intersecting_computed);
  EXPECT_EQ(r.faces_intersecting, 0u); // a clean zippered reconstruction
  std::printf("bun_zipper: %s, faces intersecting %zu\n", summaryLine(r).c_str(),
              r.faces_intersecting);
  // The checker reads the original file (float64 from its ASCII text, we read float32).
  expectAgreement(path, r, false, "bun_zipper.ply");
}

// ==================================================================== roughness

namespace {

/** nx × ny grid of spacing 1 in the plane z = height(i, j), normals +z; each quad split
 * into two counter-clockwise triangles (normal +z for a flat grid). */
template <typename Height>
Mesh
gridMesh(int nx, int ny, Height height)
{
  Mesh m;
  m.name = "grid";
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.points.emplace_back(static_cast<float>(i), static_cast<float>(j), height(i, j));
      m.normals.emplace_back(0.f, 0.f, 1.f);
    }
  auto id = [nx](int i, int j) { return static_cast<VertexIndex>(j * nx + i); };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      m.faces.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.faces.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

Mesh
flatGrid()
{
  return gridMesh(30, 30, [](int, int) { return 0.f; });
}

RoughnessStats
roughnessOf(const Mesh& m, const RoughnessOptions& options = {})
{
  RoughnessStats s;
  EXPECT_TRUE(computeRoughness(m.points, m.faces, m.points,
                               m.normals.empty() ? nullptr : &m.normals, s, options));
  return s;
}

} // namespace

TEST(MeshRoughness, FlatPlaneIsSmooth)
{
  const Mesh m = flatGrid();
  const RoughnessStats s = roughnessOf(m);
  EXPECT_EQ(s.faces_measured, m.faces.size());
  EXPECT_TRUE(s.oriented);
  EXPECT_NEAR(s.median_deg, 0.0, 1e-6);
  EXPECT_EQ(s.frac_over_45, 0.0);
  EXPECT_EQ(s.frac_over_90, 0.0);
  // computeMeshReport measures it by default, against the mesh's own points and normals.
  const MeshReport r = reportOf(m);
  ASSERT_TRUE(r.roughness_computed);
  EXPECT_NEAR(r.roughness.median_deg, 0.0, 1e-6);
  EXPECT_TRUE(r.roughness.oriented);
}

TEST(MeshRoughness, ZigZagBetweenTwoSheetsIsRough)
{
  // Rows alternate between the sheets z = 0 and z = 1.5: every face spans both and leans
  // atan(1.5) = 56.3° off the sheets. The 30 nearest points still spread far wider in the
  // plane than across it, so their PCA is near the sheets' normal (tilted a little by the
  // uneven share of each sheet among them: ~51° measured).
  const Mesh m = gridMesh(30, 30, [](int, int j) { return j % 2 ? 1.5f : 0.f; });
  const RoughnessStats s = roughnessOf(m);
  EXPECT_GT(s.median_deg, 45.0);
  EXPECT_LT(s.median_deg, std::atan(1.5) * 180.0 / M_PI + 1.0);
  EXPECT_GT(s.frac_over_45, 0.95);
  EXPECT_EQ(s.frac_over_90, 0.0);
}

TEST(MeshRoughness, FlippedMeshIsBackFacing)
{
  Mesh m = flatGrid();
  for (Triangle& t : m.faces)
    t = t.flipped();
  const RoughnessStats s = roughnessOf(m);
  EXPECT_NEAR(s.median_deg, 180.0, 1e-6);
  EXPECT_EQ(s.frac_over_45, 1.0);
  EXPECT_EQ(s.frac_over_90, 1.0);
  // Without normals the angle is unoriented: a flipped plane is as smooth as the plane.
  m.normals.clear();
  const RoughnessStats u = roughnessOf(m);
  EXPECT_FALSE(u.oriented);
  EXPECT_NEAR(u.median_deg, 0.0, 1e-6);
  EXPECT_EQ(u.frac_over_90, 0.0);
}

TEST(MeshRoughness, SeparateReferenceCloud)
{
  // A flat mesh over a reference plane tilted by 30° about the x axis (e.g. a mesh of
  // moved points measured against the raw input): every face leans 30°.
  const Mesh m = flatGrid();
  Positions ref, ref_normals;
  const float c = std::cos(float(M_PI) / 6.f), sn = std::sin(float(M_PI) / 6.f);
  for (const Eigen::Vector3f& p : m.points) {
    ref.emplace_back(p.x(), c * p.y(), sn * p.y());
    ref_normals.emplace_back(0.f, -sn, c);
  }
  MeshReportOptions options;
  options.roughness_positions = &ref;
  options.roughness_normals = &ref_normals;
  MeshReport r = reportOf(m, options);
  ASSERT_TRUE(r.roughness_computed);
  EXPECT_NEAR(r.roughness.median_deg, 30.0, 1e-3);
  EXPECT_EQ(r.roughness.frac_over_45, 0.0);
  // Reference normals turned round: the faces are back-facing against the reference.
  for (Eigen::Vector3f& n : ref_normals)
    n = -n;
  r = reportOf(m, options);
  EXPECT_NEAR(r.roughness.median_deg, 150.0, 1e-3);
  EXPECT_EQ(r.roughness.frac_over_90, 1.0);
  // Reference normals of another size: left out (no error), the rest of the report stays.
  const Positions two(ref_normals.begin(), ref_normals.begin() + 2);
  options.roughness_normals = &two;
  r = reportOf(m, options);
  EXPECT_TRUE(r.error.empty());
  EXPECT_FALSE(r.roughness_computed);
  options.roughness_normals = &ref_normals;
  // Turned off: not computed, null in the JSON.
  options.compute_roughness = false;
  r = reportOf(m, options);
  EXPECT_FALSE(r.roughness_computed);
  EXPECT_NE(toJson(r, 0).find("\"roughness\": null"), std::string::npos);
}

TEST(MeshRoughness, DeterministicOverThreadsAndSampled)
{
  // A bumpy, noisy grid: angles of every size.
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.f, 0.4f);
  std::vector<float> heights(60 * 60);
  for (float& h : heights)
    h = noise(rng);
  const Mesh m = gridMesh(60, 60, [&](int i, int j) { return heights[j * 60 + i]; });
  RoughnessOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const RoughnessStats a = roughnessOf(m, one), b = roughnessOf(m, two);
  EXPECT_GT(a.median_deg, 5.0);
  EXPECT_EQ(a.median_deg, b.median_deg);
  EXPECT_EQ(a.frac_over_45, b.frac_over_45);
  EXPECT_EQ(a.frac_over_90, b.frac_over_90);
  // A sample measures exactly max_faces faces and estimates the same figures.
  RoughnessOptions sampled;
  sampled.max_faces = 2000;
  const RoughnessStats c = roughnessOf(m, sampled);
  EXPECT_EQ(c.faces_measured, 2000u);
  EXPECT_NEAR(c.median_deg, a.median_deg, 0.1 * a.median_deg);
  EXPECT_NEAR(c.frac_over_45, a.frac_over_45, 0.03);
}

TEST(MeshRoughness, BadInput)
{
  const Mesh m = flatGrid();
  RoughnessStats s;
  Triangles bad = m.faces;
  bad.emplace_back(0, 1, static_cast<VertexIndex>(m.points.size()));
  EXPECT_FALSE(computeRoughness(m.points, bad, m.points, &m.normals, s));
  EXPECT_FALSE(computeRoughness(m.points, {}, m.points, &m.normals, s)); // no faces
  const Positions two(m.normals.begin(), m.normals.begin() + 2);
  EXPECT_FALSE(computeRoughness(m.points, m.faces, m.points, &two, s)); // sizes differ
  EXPECT_FALSE(computeRoughness(m.points, m.faces, two, nullptr, s));   // < 3 points
  EXPECT_EQ(s.faces_measured, 0u);
  // Degenerate faces count as 90°, as in the checker; NaN reference points are skipped.
  Mesh d = flatGrid();
  d.faces.assign(1, Triangle(0, 0, 1));
  EXPECT_NEAR(roughnessOf(d).median_deg, 90.0, 1e-9);
  Positions ref = m.points;
  ref.push_back(Eigen::Vector3f(std::nanf(""), 0.f, 0.f));
  Positions ref_normals = m.normals;
  ref_normals.push_back(Eigen::Vector3f(0.f, 0.f, 1.f));
  ASSERT_TRUE(computeRoughness(m.points, m.faces, ref, &ref_normals, s));
  EXPECT_NEAR(s.median_deg, 0.0, 1e-6);
}

// ------------------------------------------------------------------ vs roughness.py

namespace {

/** Empty when roughness.py can run (numpy and scipy), else why not. */
std::string
roughnessCheckerUnavailable()
{
  if (!std::filesystem::exists(sharedTools() + "/roughness.py"))
    return "shared folder missing: no " + sharedTools() + "/roughness.py";
  if (std::system("/usr/bin/python3 -c 'import numpy, scipy' >/dev/null 2>&1") != 0)
    return "/usr/bin/python3 with numpy and scipy is not available";
  return {};
}

/** roughness.py MESH CLOUD; fails the test when its output has no median. */
void
runRoughnessChecker(const std::string& mesh, const std::string& cloud, double& median,
                    double& over_45, double& over_90, double& sampled)
{
  const std::string json
    = runCommand("/usr/bin/python3 " + sharedTools() + "/roughness.py " + mesh + " "
                 + cloud + " 2>/dev/null");
  ASSERT_TRUE(jsonNumber(json, "median_deg", median)) << json;
  ASSERT_TRUE(jsonNumber(json, "frac_over_45", over_45)) << json;
  ASSERT_TRUE(jsonNumber(json, "frac_over_90_backfacing", over_90)) << json;
  ASSERT_TRUE(jsonNumber(json, "sampled", sampled)) << json;
}

} // namespace

TEST(MeshRoughnessVsChecker, NoisyTorusWithFlips)
{
  const std::string why = roughnessCheckerUnavailable();
  if (!why.empty())
    GTEST_SKIP() << why;
  // 14,400 faces (< the checker's 60,000 sample, so it measures every face as we do):
  // vertices pushed along the normal by noise, 3% of the faces flipped, so the median and
  // both fractions are far from 0 and from 1. The mesh file is its own reference cloud.
  Mesh m = damagedTorus(7, 120, 60, 0.0, 0.03);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 0.02f);
  for (std::size_t i = 0; i < m.points.size(); ++i)
    m.points[i] += noise(rng) * m.normals[i];
  const RoughnessStats s = roughnessOf(m);
  EXPECT_GT(s.median_deg, 5.0);
  EXPECT_GT(s.frac_over_90, 0.02);
  const std::string ply = tempPath("rough_torus", ".ply");
  writePly(ply, m);
  double median = 0, over_45 = 0, over_90 = 0, sampled = 0;
  runRoughnessChecker(ply, ply, median, over_45, over_90, sampled);
  std::remove(ply.c_str());
  EXPECT_EQ(sampled, static_cast<double>(m.faces.size()));
  // The checker rounds the median to 0.01° and the fractions to 1e-4.
  EXPECT_NEAR(s.median_deg, median, 0.006);
  EXPECT_NEAR(s.frac_over_45, over_45, 6e-5);
  EXPECT_NEAR(s.frac_over_90, over_90, 6e-5);
}

TEST(MeshRoughnessVsChecker, BunZipperOverTheBunnyCloud)
{
  const std::string why = roughnessCheckerUnavailable();
  if (!why.empty())
    GTEST_SKIP() << why;
  const std::string dir = PCL_CONSENSUS_TEST_DATA_DIR;
  const std::string mesh_path = dir + "/bun_zipper.ply",
                    cloud_path = dir + "/bunny_34834_normals.ply";
  if (!std::filesystem::exists(mesh_path) || !std::filesystem::exists(cloud_path))
    GTEST_SKIP() << "shared data missing: " << dir;
  Positions positions;
  std::vector<pcl::Vertices> polygons;
  std::string error;
  ASSERT_TRUE(readMeshFile(mesh_path, positions, polygons, error)) << error;
  Triangles faces;
  polygonsToTriangles(polygons, faces);
  pcl::PointCloud<pcl::PointNormal> cloud;
  CloudReadInfo info;
  ASSERT_TRUE(readCloud(cloud_path, cloud, info)) << info.error;
  Positions ref, ref_normals;
  for (const pcl::PointNormal& p : cloud) {
    ref.push_back(p.getVector3fMap());
    ref_normals.push_back(p.getNormalVector3fMap());
  }
  RoughnessStats s;
  ASSERT_TRUE(computeRoughness(positions, faces, ref, &ref_normals, s));
  EXPECT_EQ(s.faces_measured, faces.size());
  std::printf("bun_zipper over bunny_34834: median %.3f°, > 45° %.5f, > 90° %.5f\n",
              s.median_deg, s.frac_over_45, s.frac_over_90);
  double median = 0, over_45 = 0, over_90 = 0, sampled = 0;
  runRoughnessChecker(mesh_path, cloud_path, median, over_45, over_90, sampled);
  // The checker samples 60,000 of the 69,451 faces: its figures carry a sampling error
  // (the median's is ~0.02° here, a fraction p's ~sqrt(p(1−p)/60000·0.14)).
  EXPECT_EQ(sampled, 60000.0);
  EXPECT_NEAR(s.median_deg, median, 0.05);
  EXPECT_NEAR(s.frac_over_45, over_45, 5e-4);
  EXPECT_NEAR(s.frac_over_90, over_90, 5e-4);
  // A clean reconstruction over its own vertices: smooth and front-facing.
  EXPECT_LT(s.median_deg, 10.0);
  EXPECT_LT(s.frac_over_45, 0.01);
}
