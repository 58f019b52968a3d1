/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/organized_grid_sampler.h>

#include "mesh_checks.h"

#include <pcl/common/io.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>

namespace {

using namespace pcl_consensus;
using Cloud = pcl::PointCloud<pcl::PointNormal>;
const std::string kData = PCL_CONSENSUS_TEST_DATA_DIR;

/** A depth frame seen by a pinhole camera at the origin looking along +z (rows down,
 * columns right): a tilted background plane at ~4 m, a sphere in front of it on the left
 * and, on the right half, a front plane at 1.8 m (a depth jump of ~2 m along the middle
 * column). NaN pixels: a rectangular hole and 3% at random (seeded); depth jitter 0.2%.
 * surface[p]: 0 background, 1 sphere, 2 front plane, -1 NaN. */
struct Frame
{
  static constexpr std::uint32_t kW = 96, kH = 72;
  pcl::PointCloud<pcl::PointNormal> organized;
  std::vector<int> surface;
};

Frame
makeFrame(std::uint32_t seed = 7, float nan_fraction = 0.03f)
{
  Frame fr;
  const std::uint32_t W = Frame::kW, H = Frame::kH;
  const float f = 80.0f, cx = 0.5f * (W - 1), cy = 0.5f * (H - 1);
  const Eigen::Vector3f centre(-0.55f, 0.0f, 2.6f);
  const float radius = 0.35f;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  fr.organized.width = W;
  fr.organized.height = H;
  fr.organized.resize(static_cast<std::size_t>(W) * H);
  fr.surface.assign(fr.organized.size(), -1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t r = 0; r < H; ++r)
    for (std::uint32_t c = 0; c < W; ++c) {
      const std::size_t p = static_cast<std::size_t>(r) * W + c;
      pcl::PointNormal& q = fr.organized[p];
      const bool hole = r >= 20 && r < 28 && c >= 60 && c < 72;
      if (hole || uni(rng) < nan_fraction) {
        q.x = q.y = q.z = nan;
        q.normal_x = q.normal_y = q.normal_z = nan;
        uni(rng);
        continue;
      }
      const Eigen::Vector3f u((c - cx) / f, (r - cy) / f, 1.0f);
      float z;
      int s;
      if (c >= W / 2) {
        z = 1.8f;
        s = 2;
      } else {
        z = 4.0f + 0.6f * u.x(); // tilted background
        s = 0;
        // Ray-sphere intersection (front hit): |t u - centre| = radius.
        const float a = u.squaredNorm(), b = -2.0f * u.dot(centre),
                    cc = centre.squaredNorm() - radius * radius;
        const float disc = b * b - 4.0f * a * cc;
        if (disc >= 0.0f) {
          const float t = (-b - std::sqrt(disc)) / (2.0f * a);
          if (t > 0.0f && t < z) {
            z = t;
            s = 1;
          }
        }
      }
      z *= 1.0f + 0.002f * (uni(rng) - 0.5f);
      q.getVector3fMap() = z * u;
      q.getNormalVector3fMap() = -u.normalized(); // toward the sensor
      fr.surface[p] = s;
    }
  return fr;
}

struct Meshed
{
  Cloud::Ptr cloud{new Cloud};
  std::vector<std::uint32_t> pixel_of_point;
  Triangles triangles;
  bool ok = false;
};

Meshed
meshFrame(const Cloud& organized, unsigned threads = 2, bool clash = false,
          const std::vector<unsigned>& steps = {}, const std::vector<float>& ratios = {},
          bool closing_pairs = false)
{
  Meshed m;
  EXPECT_TRUE(finitePointsOfOrganizedCloud(organized, *m.cloud, m.pixel_of_point));
  auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
  grid->setLattice(organized.width, organized.height, m.pixel_of_point);
  if (!steps.empty())
    grid->setSteps(steps);
  if (!ratios.empty())
    grid->setDepthJumpRatios(ratios);
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(grid);
  cr.setClashRejection(clash);
  // Hole filling runs only with the clash filter (it checks the filled ears); off here so
  // that a run with the filter differs from one without only by the filter's vetoes.
  cr.getExtractor().setHoleFilling(0);
  // Off as in the pipeline (the header says why; KinectFrame shows it).
  cr.getExtractor().setClosingPairs(closing_pairs);
  cr.setNumberOfThreads(threads);
  cr.setInputCloud(m.cloud);
  std::vector<pcl::Vertices> polygons;
  Cloud points;
  cr.reconstruct(points, polygons);
  m.triangles = cr.getTriangles();
  m.ok = !m.triangles.empty();
  return m;
}

MeshReport
report(const Cloud& cloud, const Triangles& tris)
{
  std::vector<Eigen::Vector3f> pos, nrm;
  for (const auto& p : cloud) {
    pos.push_back(p.getVector3fMap());
    nrm.push_back(p.getNormalVector3fMap());
  }
  MeshReport r;
  EXPECT_TRUE(computeMeshReport(pos, &nrm, tris, r));
  return r;
}

/** Faces whose normal faces the sensor at the origin: n·(0 − a) > 0. */
std::size_t
facingSensor(const Cloud& cloud, const Triangles& tris)
{
  std::size_t n = 0;
  for (const Triangle& t : tris) {
    const Eigen::Vector3f a = cloud[t[0]].getVector3fMap(),
                          b = cloud[t[1]].getVector3fMap(),
                          c = cloud[t[2]].getVector3fMap();
    n += (b - a).cross(c - a).dot(-a) > 0.0f;
  }
  return n;
}

TEST(OrganizedGridSampler, FrameIsManifoldOrientedTowardSensorAndCovered)
{
  const Frame fr = makeFrame();
  const Meshed m = meshFrame(fr.organized);
  ASSERT_TRUE(m.ok);
  const MeshReport r = report(*m.cloud, m.triangles);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_EQ(r.duplicate_faces, 0u);
  ASSERT_TRUE(r.faces_intersecting_computed);
  EXPECT_EQ(r.faces_intersecting, 0u);
  // Every valid pixel but a few isolated by the random NaNs.
  EXPECT_GE(r.vertex_coverage, 0.98);
  // Every face faces the sensor, and agrees with normals oriented toward it.
  EXPECT_EQ(facingSensor(*m.cloud, m.triangles), m.triangles.size());
  EXPECT_DOUBLE_EQ(r.faces_agree_with_normals, 1.0);
  // Independent check of the topology.
  const test::TopologyCounts tc = test::countTopology(m.triangles);
  EXPECT_EQ(tc.nonmanifold_edges, 0u);
  EXPECT_EQ(tc.nonmanifold_vertices, 0u);
  EXPECT_EQ(tc.same_direction_pairs, 0u);
}

/** Faces of \a m with vertices on different surfaces of \a fr; per_surface counts the
 * others. */
std::size_t
facesAcrossSurfaces(const Frame& fr, const Meshed& m, std::size_t per_surface[3])
{
  std::size_t across = 0;
  for (const Triangle& t : m.triangles) {
    const int s0 = fr.surface[m.pixel_of_point[t[0]]],
              s1 = fr.surface[m.pixel_of_point[t[1]]],
              s2 = fr.surface[m.pixel_of_point[t[2]]];
    EXPECT_GE(s0, 0);
    if (s0 != s1 || s0 != s2)
      ++across;
    else if (s0 >= 0)
      ++per_surface[s0];
  }
  return across;
}

TEST(OrganizedGridSampler, NoTriangleAcrossADepthJump)
{
  const Frame fr = makeFrame();
  const Meshed m = meshFrame(fr.organized);
  ASSERT_TRUE(m.ok);
  std::size_t per_surface[3] = {0, 0, 0};
  EXPECT_EQ(facesAcrossSurfaces(fr, m, per_surface), 0u);
  // All three surfaces are meshed (the sphere's limb, at grazing incidence, is the only
  // place the jump test is near its threshold).
  EXPECT_GT(per_surface[0], 2000u);
  EXPECT_GT(per_surface[1], 300u);
  EXPECT_GT(per_surface[2], 4000u);
  // The check can fail: a ratio far above the jumps (~50 footprints) bridges them.
  const Meshed loose = meshFrame(fr.organized, 2, false, {}, {1000.0f});
  EXPECT_GT(facesAcrossSurfaces(fr, loose, per_surface), 50u);
}

TEST(OrganizedGridSampler, SameMeshForAnyThreadCountAndWithClashRejection)
{
  const Frame fr = makeFrame(11);
  const Meshed one = meshFrame(fr.organized, 1);
  const Meshed two = meshFrame(fr.organized, 2);
  ASSERT_TRUE(one.ok);
  EXPECT_EQ(one.triangles, two.triangles);
  // Disjoint image footprints cannot intersect: the clash filter vetoes nothing.
  const Meshed clash = meshFrame(fr.organized, 2, true);
  EXPECT_EQ(one.triangles, clash.triangles);
}

TEST(OrganizedGridSampler, AlternateDiagonalsOnlyFill)
{
  const Frame fr = makeFrame(13);
  Cloud::Ptr cloud(new Cloud);
  std::vector<std::uint32_t> pix;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(fr.organized, *cloud, pix));
  OrganizedGridSampler<pcl::PointNormal> grid;
  grid.setInputCloud(cloud);
  grid.setLattice(Frame::kW, Frame::kH, pix);
  grid.setSteps({1});
  grid.setAlternateDiagonals(true);
  TriangleVotes votes;
  ASSERT_TRUE(grid.vote(votes, 2));
  ASSERT_EQ(grid.getNumberOfSamples(), grid.getDepthJumpRatios().size() + 1);
  // The alternate sample splits each quad the other way: its triangles are in no chosen
  // sample (one vote) except where a quad's choice changes with the ratio (rare).
  Triangles chosen, other;
  grid.generateSample(grid.getDepthJumpRatios().size() - 1, chosen); // largest ratio
  grid.generateSample(grid.getDepthJumpRatios().size(), other);
  ASSERT_FALSE(other.empty());
  std::size_t shared = 0;
  for (const Triangle& t : other) {
    EXPECT_GE(votes.getVotes(t), 1u);
    shared += votes.getVotes(t) != 1u;
  }
  EXPECT_LE(shared, other.size() / 100);
  for (const Triangle& t : chosen)
    EXPECT_GE(votes.getVotes(t), 1u);
  // The consensus is still manifold and faces the sensor.
  auto sampler = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>(grid);
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(sampler);
  cr.setClashRejection(false);
  cr.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  const MeshReport r = report(*cloud, cr.getTriangles());
  EXPECT_EQ(r.nonmanifold_edges + r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.faces_intersecting, 0u);
  EXPECT_EQ(facingSensor(*cloud, cr.getTriangles()), cr.getTriangles().size());
}

TEST(OrganizedGridSampler, MirroredFrameStillFacesTheSensor)
{
  Frame fr = makeFrame(3);
  for (auto& p : fr.organized) {
    p.x = -p.x; // a left-handed camera frame: the image winding flips
    p.normal_x = -p.normal_x;
  }
  const Meshed m = meshFrame(fr.organized);
  ASSERT_TRUE(m.ok);
  EXPECT_EQ(facingSensor(*m.cloud, m.triangles), m.triangles.size());
  EXPECT_EQ(report(*m.cloud, m.triangles).same_direction_halfedge_pairs, 0u);
}

TEST(OrganizedGridSampler, CoarseStepsMeshASparseLattice)
{
  // Only every other row and column holds a point: no step-1 triangle exists.
  Frame fr = makeFrame(5, 0.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t r = 0; r < Frame::kH; ++r)
    for (std::uint32_t c = 0; c < Frame::kW; ++c)
      if (r % 2 != 0 || c % 2 != 0)
        fr.organized[static_cast<std::size_t>(r) * Frame::kW + c].x = nan;
  const Meshed fine = meshFrame(fr.organized, 2, false, {1});
  EXPECT_TRUE(fine.triangles.empty());
  const Meshed coarse = meshFrame(fr.organized, 2, false, {1, 2, 3});
  ASSERT_TRUE(coarse.ok);
  const MeshReport r = report(*coarse.cloud, coarse.triangles);
  EXPECT_GE(r.vertex_coverage, 0.95);
  EXPECT_EQ(r.nonmanifold_edges + r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.faces_intersecting, 0u);
  EXPECT_EQ(facingSensor(*coarse.cloud, coarse.triangles), coarse.triangles.size());
}

TEST(OrganizedGridSampler, IndicesRestrictTheVertices)
{
  const Frame fr = makeFrame();
  Cloud::Ptr cloud(new Cloud);
  std::vector<std::uint32_t> pix;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(fr.organized, *cloud, pix));
  pcl::IndicesPtr left(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if (pix[i] % Frame::kW < Frame::kW / 2)
      left->push_back(static_cast<int>(i));
  OrganizedGridSampler<pcl::PointNormal> grid;
  grid.setInputCloud(cloud);
  grid.setIndices(left);
  grid.setLattice(Frame::kW, Frame::kH, pix);
  ASSERT_TRUE(grid.prepare());
  EXPECT_EQ(grid.getNumberOfUsablePoints(), left->size());
  EXPECT_EQ(grid.getNumberOfSamples(),
            grid.getSteps().size() * grid.getDepthJumpRatios().size());
  // The pixel angle is the camera's 1/f at the centre, (1/f)·cos²θ off axis (θ ≤ 31°
  // here): the median lies between.
  EXPECT_GT(grid.getPixelAngle(), 0.75 / 80.0);
  EXPECT_LT(grid.getPixelAngle(), 1.01 / 80.0);
  Triangles sample;
  grid.generateSample(0, sample);
  ASSERT_FALSE(sample.empty());
  for (const Triangle& t : sample)
    for (int k = 0; k < 3; ++k)
      EXPECT_LT(pix[t[k]] % Frame::kW, Frame::kW / 2);
}

TEST(OrganizedGridSampler, LatticeOfOrganizedCloud)
{
  const Frame fr = makeFrame();
  std::vector<std::uint32_t> pix;
  ASSERT_TRUE(latticeOfOrganizedCloud(fr.organized, pix));
  std::size_t finite = 0;
  for (std::size_t p = 0; p < fr.organized.size(); ++p)
    if (fr.surface[p] >= 0) {
      ASSERT_LT(finite, pix.size());
      EXPECT_EQ(pix[finite], p);
      ++finite;
    }
  EXPECT_EQ(finite, pix.size());
  Cloud finite_cloud;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(fr.organized, finite_cloud, pix));
  ASSERT_EQ(finite_cloud.size(), pix.size());
  EXPECT_EQ(finite_cloud.height, 1u);
  EXPECT_EQ(finite_cloud[5].x, fr.organized[pix[5]].x);
  // Not organized.
  Cloud flat = finite_cloud;
  EXPECT_FALSE(latticeOfOrganizedCloud(flat, pix));
  EXPECT_TRUE(pix.empty());
}

TEST(OrganizedGridSampler, ErrorPaths)
{
  const Frame fr = makeFrame();
  Cloud::Ptr cloud(new Cloud);
  std::vector<std::uint32_t> pix;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(fr.organized, *cloud, pix));
  const auto prepared = [&](auto configure) {
    OrganizedGridSampler<pcl::PointNormal> g;
    g.setInputCloud(cloud);
    g.setLattice(Frame::kW, Frame::kH, pix);
    configure(g);
    const bool ok = g.prepare();
    EXPECT_EQ(g.getNumberOfSamples() > 0, ok);
    return ok;
  };
  using G = OrganizedGridSampler<pcl::PointNormal>;
  EXPECT_TRUE(prepared([](G&) {}));
  EXPECT_FALSE(prepared([](G& g) { g.setLattice(0, 0, {}); })); // no lattice
  EXPECT_FALSE(prepared([&](G& g) {                             // size mismatch
    g.setLattice(Frame::kW, Frame::kH,
                 std::vector<std::uint32_t>(pix.begin() + 1, pix.end()));
  }));
  EXPECT_FALSE(prepared([&](G& g) { // pixel out of range
    auto bad = pix;
    bad.back() = Frame::kW * Frame::kH;
    g.setLattice(Frame::kW, Frame::kH, bad);
  }));
  EXPECT_FALSE(prepared([&](G& g) { // duplicate pixel
    auto bad = pix;
    bad[10] = bad[11];
    g.setLattice(Frame::kW, Frame::kH, bad);
  }));
  EXPECT_FALSE(prepared([](G& g) { g.setSteps({}); }));
  EXPECT_FALSE(prepared([](G& g) { g.setSteps({1, 0}); }));
  EXPECT_FALSE(prepared([](G& g) { g.setSteps({17}); }));
  EXPECT_FALSE(prepared([](G& g) { g.setDepthJumpRatios({}); }));
  EXPECT_FALSE(prepared([](G& g) { g.setDepthJumpRatios({4.0f, 0.0f}); }));
  EXPECT_FALSE(prepared(
    [](G& g) { g.setDepthJumpRatios({std::numeric_limits<float>::quiet_NaN()}); }));
  EXPECT_FALSE(prepared([](G& g) { // index outside the cloud
    g.setIndices(pcl::IndicesPtr(new pcl::Indices{0, 1, 1000000}));
  }));
  // Points too far apart on the lattice to form any triangle.
  EXPECT_FALSE(prepared([&](G& g) {
    g.setLattice(Frame::kW * 4, Frame::kH * 4, [&] {
      std::vector<std::uint32_t> spread(pix.size());
      for (std::size_t i = 0; i < pix.size(); ++i)
        spread[i] = static_cast<std::uint32_t>(i * 7); // 384 = 6 mod 7
      return spread;
    }());
  }));
  // No input cloud.
  G none;
  none.setLattice(Frame::kW, Frame::kH, pix);
  EXPECT_FALSE(none.prepare());
  Triangles out{Triangle(0, 1, 2)};
  none.generateSample(0, out);
  EXPECT_TRUE(out.empty());
  // Through the reconstruction: a bad lattice gives an empty mesh, no exception.
  auto grid = std::make_shared<G>();
  grid->setLattice(Frame::kW, Frame::kH, {});
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(grid);
  cr.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
}

TEST(OrganizedGridSampler, KinectFrame)
{
  const std::string path = kData + "/office1_kinect_organized.pcd";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared data not found at " << kData;
  pcl::PointCloud<pcl::PointXYZ> organized_xyz;
  ASSERT_EQ(pcl::io::loadPCDFile(path, organized_xyz), 0);
  ASSERT_GT(organized_xyz.height, 1u);
  Cloud organized;
  pcl::copyPointCloud(organized_xyz, organized);
  const Meshed m = meshFrame(organized, 2);
  ASSERT_TRUE(m.ok);
  std::vector<Eigen::Vector3f> pos;
  for (const auto& p : *m.cloud)
    pos.push_back(p.getVector3fMap());
  MeshReport r;
  ASSERT_TRUE(computeMeshReport(pos, nullptr, m.triangles, r));
  EXPECT_GE(r.vertex_coverage, 0.98);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.faces_intersecting, 0u);
  // Facing the sensor: the frame's viewpoint is the origin.
  EXPECT_EQ(facingSensor(*m.cloud, m.triangles), m.triangles.size());
  // No holes inside the pieces: the gaps are depth jumps, each piece has its rim (and
  // rarely an island's). With closing pairs the extraction bridges the jumps and leaves
  // holes beside the bridges (780 loops on 40 pieces, measured).
  EXPECT_LE(r.boundary_loops, 2 * r.components);
  const Meshed bridged = meshFrame(organized, 2, false, {}, {}, true);
  ASSERT_TRUE(bridged.ok);
  MeshReport rb;
  ASSERT_TRUE(computeMeshReport(pos, nullptr, bridged.triangles, rb));
  EXPECT_GT(rb.boundary_loops, r.boundary_loops);
}

} // namespace

namespace {

/** getCandidates() against the vote table of the samples (the generic path): the same
 * triangles, votes and order, for \a organized under the given settings. */
void
expectCandidatesLikeTheVoteTable(const Cloud& organized,
                                 const std::vector<unsigned>& steps,
                                 const std::vector<float>& ratios, bool alternate,
                                 const std::vector<std::uint32_t>* permutation = nullptr)
{
  Cloud::Ptr cloud(new Cloud);
  std::vector<std::uint32_t> pixel_of_point;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(organized, *cloud, pixel_of_point));
  if (permutation) { // points stored in another order than the pixels
    Cloud::Ptr shuffled(new Cloud(*cloud));
    std::vector<std::uint32_t> pixels(pixel_of_point.size());
    for (std::size_t i = 0; i < permutation->size(); ++i) {
      (*shuffled)[(*permutation)[i]] = (*cloud)[i];
      pixels[(*permutation)[i]] = pixel_of_point[i];
    }
    cloud = shuffled;
    pixel_of_point = pixels;
  }
  OrganizedGridSampler<pcl::PointNormal> grid;
  grid.setLattice(organized.width, organized.height, pixel_of_point);
  if (!steps.empty())
    grid.setSteps(steps);
  if (!ratios.empty())
    grid.setDepthJumpRatios(ratios);
  grid.setAlternateDiagonals(alternate);
  TriangleVotes votes;
  ASSERT_TRUE(grid.voteOn(cloud, nullptr, votes, 2));
  const std::vector<VotedTriangle> expected = votes.getCandidates(2);
  ASSERT_FALSE(expected.empty());
  std::vector<VotedTriangle> got{{Triangle(0, 1, 2), 9}}; // overwritten
  grid.setInputCloud(cloud);
  ASSERT_TRUE(grid.prepare());
  ASSERT_TRUE(grid.getCandidates(got));
  ASSERT_EQ(got.size(), expected.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    differ
      += !(got[i].triangle == expected[i].triangle && got[i].votes == expected[i].votes);
  EXPECT_EQ(differ, 0u);
  // Called again (buffers reused): the same list.
  std::vector<VotedTriangle> again;
  ASSERT_TRUE(grid.getCandidates(again));
  EXPECT_EQ(again.size(), got.size());
  EXPECT_TRUE(std::equal(again.begin(), again.end(), got.begin(),
                         [](const VotedTriangle& a, const VotedTriangle& b) {
                           return a.triangle == b.triangle && a.votes == b.votes;
                         }));
}

} // namespace

TEST(OrganizedGridSampler, LatticeCandidatesEqualTheVoteTable)
{
  for (const std::uint32_t seed : {7u, 11u, 23u}) {
    SCOPED_TRACE(seed);
    const Frame fr = makeFrame(seed, 0.03f * static_cast<float>(seed % 5));
    expectCandidatesLikeTheVoteTable(fr.organized, {}, {}, false);
    expectCandidatesLikeTheVoteTable(fr.organized, {}, {}, true);
    // Repeated steps and ratios vote twice; unsorted ratios, one step only.
    expectCandidatesLikeTheVoteTable(fr.organized, {2, 1, 2, 4},
                                     {12.0f, 2.0f, 4.0f, 4.0f}, true);
    expectCandidatesLikeTheVoteTable(fr.organized, {1}, {6.0f}, false);
    // A sparse lattice (coarse steps do the work).
    const Frame sparse = makeFrame(seed, 0.6f);
    expectCandidatesLikeTheVoteTable(sparse.organized, {}, {}, false);
    // Points not in pixel order: the key order is over vertex indices, not pixels.
    std::vector<std::uint32_t> perm;
    for (const auto& p : fr.organized)
      if (pcl::isXYZFinite(p))
        perm.push_back(static_cast<std::uint32_t>(perm.size()));
    std::shuffle(perm.begin(), perm.end(), std::mt19937(seed));
    expectCandidatesLikeTheVoteTable(fr.organized, {}, {}, false, &perm);
  }
  // The mirrored frame (flipped winding).
  Frame fr = makeFrame();
  for (auto& p : fr.organized)
    p.x = -p.x;
  expectCandidatesLikeTheVoteTable(fr.organized, {}, {}, true);
}

TEST(OrganizedGridSampler, GetCandidatesNeedsPrepare)
{
  OrganizedGridSampler<pcl::PointNormal> grid;
  std::vector<VotedTriangle> out{{Triangle(0, 1, 2), 1}};
  EXPECT_FALSE(grid.getCandidates(out));
  EXPECT_TRUE(out.empty());
}

TEST(OrganizedGridSampler, KinectFrameLatticeCandidatesEqualTheVoteTable)
{
  const std::string path = kData + "/office1_kinect_organized.pcd";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared data not found at " << kData;
  pcl::PointCloud<pcl::PointXYZ> organized_xyz;
  ASSERT_EQ(pcl::io::loadPCDFile(path, organized_xyz), 0);
  Cloud organized;
  pcl::copyPointCloud(organized_xyz, organized);
  expectCandidatesLikeTheVoteTable(organized, {}, {}, false);
  expectCandidatesLikeTheVoteTable(organized, {}, {}, true);
}
