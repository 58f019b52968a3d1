/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include "cloud_generators.h"
#include "mesh_checks.h"

#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <set>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;
using Sampler = TangentDelaunaySampler<pcl::PointNormal>;
using Consensus = ConsensusReconstruction<pcl::PointNormal>;

const std::string kData = PCL_CONSENSUS_TEST_DATA_DIR;

/** Consensus of the tangent sampler alone; \a configure adjusts the sampler. */
template <typename Configure>
MeshReport
tangentConsensus(const Cloud::Ptr& cloud, Configure configure, Triangles* out = nullptr,
                 unsigned threads = 0)
{
  auto tsd = std::make_shared<Sampler>();
  configure(*tsd);
  Consensus cr;
  cr.addSampler(tsd);
  cr.setNumberOfThreads(threads);
  cr.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  MeshReport report;
  EXPECT_TRUE(computeMeshReport(*cloud, mesh.polygons, report));
  if (out)
    *out = cr.getTriangles();
  return report;
}

MeshReport
tangentConsensus(const Cloud::Ptr& cloud, Triangles* out = nullptr)
{
  return tangentConsensus(
    cloud, [](Sampler&) {}, out);
}

void
expectManifoldOriented(const MeshReport& r)
{
  EXPECT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_EQ(r.degenerate_faces, 0u);
  EXPECT_EQ(r.duplicate_faces, 0u);
  EXPECT_EQ(r.faces_intersecting, 0u);
  EXPECT_TRUE(r.has_normal_agreement);
  EXPECT_GE(r.faces_agree_with_normals, 0.999);
}

/** bun_zipper's vertices with area-weighted vertex normals from its faces. */
Cloud::Ptr
loadZipper()
{
  pcl::PolygonMesh mesh;
  if (pcl::io::loadPLYFile(kData + "/bun_zipper.ply", mesh) < 0)
    return nullptr;
  Cloud::Ptr cloud(new Cloud);
  pcl::fromPCLPointCloud2(mesh.cloud, *cloud);
  std::vector<Eigen::Vector3d> n(cloud->size(), Eigen::Vector3d::Zero());
  for (const auto& poly : mesh.polygons) {
    const auto a = poly.vertices[0], b = poly.vertices[1], c = poly.vertices[2];
    const Eigen::Vector3d pa = (*cloud)[a].getVector3fMap().cast<double>();
    const Eigen::Vector3d w = ((*cloud)[b].getVector3fMap().cast<double>() - pa)
                                .cross((*cloud)[c].getVector3fMap().cast<double>() - pa);
    n[a] += w;
    n[b] += w;
    n[c] += w;
  }
  for (std::size_t i = 0; i < cloud->size(); ++i)
    (*cloud)[i].getNormalVector3fMap()
      = (n[i].norm() > 0 ? n[i].normalized() : n[i]).cast<float>();
  return cloud;
}

/** A strip whose spacing grows geometrically from \a fine to 10·fine along x (as
 * test::variableDensityStrip), corrugated across y (amplitude \a a, wavelength \a
 * lambda) in its dense part and fading to flat by x = 0.45: a small ball cannot bridge
 * the sparse end, a large one cannot reach the troughs of the dense end. */
Cloud::Ptr
corrugatedVariableStrip(double fine = 0.01, double a = 0.01, double lambda = 0.1,
                        std::uint32_t seed = 8)
{
  Cloud::Ptr cloud(new Cloud);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const double length = 1.0, height = 0.3, k = 2.0 * M_PI / lambda;
  const auto fade = [](double x, double& deriv) {
    const double t = std::min(1.0, std::max(0.0, (x - 0.25) / 0.2));
    deriv = (t > 0.0 && t < 1.0) ? -6.0 * t * (1.0 - t) / 0.2 : 0.0;
    return 1.0 - t * t * (3.0 - 2.0 * t);
  };
  double x = 0.0;
  while (x <= length) {
    const double s = fine * std::pow(10.0, x / length);
    const auto rows = static_cast<std::size_t>(std::floor(height / s)) + 1;
    for (std::size_t j = 0; j < rows; ++j) {
      const double px = x + 0.25 * s * u(rng);
      const double py = s * (static_cast<double>(j) + 0.25 * u(rng));
      double dfade = 0.0;
      const double f = fade(px, dfade);
      const double z = a * std::cos(k * py) * f;
      const double dzdx = a * std::cos(k * py) * dfade;
      const double dzdy = -a * k * std::sin(k * py) * f;
      cloud->push_back(test::makePoint(static_cast<float>(px), static_cast<float>(py),
                                       static_cast<float>(z), static_cast<float>(-dzdx),
                                       static_cast<float>(-dzdy), 1.f));
    }
    x += s;
  }
  return cloud;
}

} // namespace

TEST(TangentDelaunaySampler, SamplesOfAPlaneAreLocalDelaunayMeshesFacingTheNormal)
{
  auto cloud = test::openPatch(1.f, 0.02f, 0.f, 0.3f); // flat jittered grid
  Sampler s;
  s.setSeedCover(0); // every point a seed: sample i is the mesh around point i
  s.setInputCloud(cloud);
  ASSERT_TRUE(s.prepare());
  ASSERT_EQ(s.getNumberOfSamples(), cloud->size());
  Triangles t;
  const std::size_t centre = cloud->size() / 2; // the middle of the 51 × 51 grid
  s.generateSample(centre, t);
  ASSERT_GT(t.size(), 100u);
  EXPECT_EQ(s.getSeed(centre), centre);
  const auto topo = test::countTopology(t);
  EXPECT_EQ(topo.nonmanifold_edges, 0u);
  EXPECT_EQ(topo.same_direction_pairs, 0u);
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
  EXPECT_EQ(topo.euler, 1); // one disc
  EXPECT_DOUBLE_EQ(test::normalAgreement(*cloud, t), 1.0);
  bool has_seed = false;
  for (const Triangle& f : t) {
    has_seed |= f.contains(static_cast<VertexIndex>(centre));
    // Empty circumcircle in the plane (z = 0): Delaunay up to float rounding.
    const Eigen::Vector3f a = (*cloud)[f[0]].getVector3fMap();
    const Eigen::Vector3f b = (*cloud)[f[1]].getVector3fMap();
    const Eigen::Vector3f c = (*cloud)[f[2]].getVector3fMap();
    Eigen::Vector3d cc;
    ASSERT_TRUE(geometry::circumcenter(a, b, c, cc));
    const double r = (cc - a.cast<double>()).norm();
    for (const auto& p : *cloud)
      ASSERT_GE((p.getVector3fMap().cast<double>() - cc).norm(), r * (1 - 1e-5));
  }
  EXPECT_TRUE(has_seed);
}

TEST(TangentDelaunaySampler, StarModeKeepsTheSeedFan)
{
  auto cloud = test::openPatch(1.f, 0.02f, 0.02f, 0.3f);
  Sampler s;
  s.setSeedCover(0);
  s.setStarMode(true);
  s.setInputCloud(cloud);
  ASSERT_TRUE(s.prepare());
  Triangles t;
  const std::size_t centre = cloud->size() / 2;
  s.generateSample(centre, t);
  ASSERT_GE(t.size(), 4u);
  for (const Triangle& f : t)
    EXPECT_TRUE(f.contains(static_cast<VertexIndex>(centre)));
  const auto topo = test::countTopology(t);
  EXPECT_EQ(topo.boundary_edges, t.size()); // a closed fan: the link is a cycle
  EXPECT_EQ(topo.nonmanifold_vertices, 0u);
}

TEST(TangentDelaunaySampler, SphereConsensusIsClosedAndOriented)
{
  const auto cloud = test::evenSphere(3000, 1.f, 0.3f, 7);
  const MeshReport r = tangentConsensus(cloud);
  expectManifoldOriented(r);
  EXPECT_EQ(r.vertices_used, cloud->size());
  EXPECT_EQ(r.boundary_edges, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.euler, 2);
}

TEST(TangentDelaunaySampler, TorusAndOpenPatch)
{
  // Every point a seed (the paper's setting) closes the torus. The default seed cover
  // (~6x fewer samples here) leaves the two growth fronts of the extraction one strip
  // apart on this torus (as any subset of seeds does: every 2nd point leaves 412
  // boundary edges), so for it only the mesh's validity and coverage are asserted.
  const auto torus = test::torus(90, 30);
  const MeshReport rt = tangentConsensus(torus, [](Sampler& s) {
    s.setK(100);
    s.setSeedCover(0);
  });
  expectManifoldOriented(rt);
  EXPECT_EQ(rt.vertices_used, torus->size());
  EXPECT_EQ(rt.boundary_edges, 0u);
  EXPECT_EQ(rt.euler, 0);
  const MeshReport rc = tangentConsensus(torus, [](Sampler& s) { s.setK(100); });
  expectManifoldOriented(rc);
  EXPECT_EQ(rc.vertices_used, torus->size());
  EXPECT_EQ(rc.components, 1u);

  const auto patch = test::openPatch(1.f, 0.02f, 0.05f, 0.3f);
  const MeshReport rp = tangentConsensus(patch);
  expectManifoldOriented(rp);
  EXPECT_GE(static_cast<double>(rp.vertices_used), 0.999 * patch->size());
  EXPECT_EQ(rp.boundary_loops, 1u);
  EXPECT_EQ(rp.components, 1u);
}

TEST(TangentDelaunaySampler, SameVotesForAnyThreadCount)
{
  const auto cloud = test::evenSphere(1500, 1.f, 0.3f, 3);
  Sampler s;
  s.setK(80);
  s.setInputCloud(cloud);
  TriangleVotes one, two;
  ASSERT_TRUE(s.vote(one, 1));
  ASSERT_TRUE(s.vote(two, 2));
  ASSERT_EQ(one.size(), two.size());
  const auto c1 = one.getCandidates(), c2 = two.getCandidates();
  ASSERT_EQ(c1.size(), c2.size());
  for (std::size_t i = 0; i < c1.size(); ++i) {
    ASSERT_EQ(c1[i].triangle, c2[i].triangle);
    ASSERT_EQ(c1[i].votes, c2[i].votes);
  }
  Triangles a, b;
  tangentConsensus(
    cloud, [](Sampler& x) { x.setK(80); }, &a, 1);
  tangentConsensus(
    cloud, [](Sampler& x) { x.setK(80); }, &b, 2);
  EXPECT_EQ(a, b);
}

namespace {
/** A sampler whose prepare() runs under a given run control, as vote() runs it. */
class ControlledPrepare : public Sampler
{
public:
  bool prepareUnder(const RunControl* control)
  {
    this->prepare_control_ = control;
    const bool ok = prepare();
    this->prepare_control_ = nullptr;
    return ok;
  }
};
} // namespace

// A stop request is answered inside prepare() (after the graph, inside the seed cover),
// not only once the whole preparation is done: the Python module and the app rely on it
// to stop large clouds within a second.
TEST(TangentDelaunaySampler, PrepareAnswersAStopRequest)
{
  const auto cloud = test::evenSphere(3000, 1.f, 0.3f, 5);
  ControlledPrepare s;
  s.setK(60);
  s.setInputCloud(cloud);
  RunControl running, stopped;
  stopped.requestStop();
  ASSERT_TRUE(s.prepareUnder(&running));
  const std::size_t seeds = s.getNumberOfSamples();
  ASSERT_GT(seeds, 0u);
  EXPECT_FALSE(s.prepareUnder(&stopped));
  EXPECT_EQ(s.getNumberOfSamples(), 0u);
  EXPECT_EQ(s.getNumberOfUsablePoints(), 0u);
  // And the object is whole again afterwards: the same seeds as the first time.
  ASSERT_TRUE(s.prepareUnder(nullptr));
  EXPECT_EQ(s.getNumberOfSamples(), seeds);
  // Through vote(): a stopped control gives no votes.
  TriangleVotes votes;
  EXPECT_FALSE(s.vote(votes, 1, &stopped));
  EXPECT_EQ(votes.size(), 0u);
}

TEST(TangentDelaunaySampler, IndicesStrideAndSkippedPoints)
{
  auto cloud = test::openPatch(1.f, 0.02f, 0.02f, 0.3f);
  // Indices: the left half only.
  pcl::IndicesPtr left(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if ((*cloud)[i].x < 0.5f)
      left->push_back(static_cast<pcl::index_t>(i));
  Sampler s;
  s.setInputCloud(cloud);
  s.setIndices(left);
  s.setSeedCover(0);
  s.setSeedStride(7);
  s.setK(60);
  ASSERT_TRUE(s.prepare());
  EXPECT_EQ(s.getNumberOfSamples(), (left->size() + 6) / 7);
  const std::set<pcl::index_t> allowed(left->begin(), left->end());
  Triangles t;
  for (std::size_t i = 0; i < s.getNumberOfSamples(); ++i) {
    s.generateSample(i, t);
    for (const Triangle& f : t)
      for (VertexIndex v : f.v)
        ASSERT_TRUE(allowed.count(static_cast<pcl::index_t>(v))) << v;
  }
  // NaN and zero normals: those points are skipped, the rest is meshed.
  auto holes = test::openPatch(0.5f, 0.02f, 0.02f, 0.3f);
  (*holes)[10].normal_x = std::numeric_limits<float>::quiet_NaN();
  (*holes)[20].getNormalVector3fMap().setZero();
  (*holes)[30].x = std::numeric_limits<float>::quiet_NaN();
  Triangles mesh;
  const MeshReport r = tangentConsensus(
    holes, [](Sampler& x) { x.setK(60); }, &mesh);
  EXPECT_EQ(r.vertices_used, holes->size() - 3);
  for (const Triangle& f : mesh)
    for (VertexIndex v : f.v)
      ASSERT_TRUE(v != 10 && v != 20 && v != 30);
  // Out-of-range samples are empty.
  s.generateSample(s.getNumberOfSamples(), t);
  EXPECT_TRUE(t.empty());
}

TEST(TangentDelaunaySampler, SeedCoverMeshesEveryPointWithFewSeeds)
{
  // Spacing varying tenfold: the cover counts points, not distances, so it adapts.
  const auto strip = test::variableDensityStrip();
  Sampler s;
  s.setInputCloud(strip);
  s.setSeedCover(2);
  ASSERT_TRUE(s.prepare());
  const std::size_t n = strip->size(), seeds = s.getNumberOfSamples();
  EXPECT_LT(seeds, n / 8) << "the cover should need far fewer seeds than points";
  // Seeds distinct; every point a vertex of some sample (so the consensus can use it).
  std::vector<int> seen(n, 0), seeded(n, 0);
  Triangles t;
  for (std::size_t i = 0; i < seeds; ++i) {
    ASSERT_EQ(seeded[s.getSeed(i)]++, 0) << "seed " << s.getSeed(i) << " twice";
    s.generateSample(i, t);
    for (const Triangle& f : t)
      for (VertexIndex v : f.v)
        seen[v] = 1;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<std::ptrdiff_t>(n));
  // A deeper cover needs more seeds; every point a seed needs n.
  Sampler deeper;
  deeper.setInputCloud(strip);
  deeper.setSeedCover(4);
  ASSERT_TRUE(deeper.prepare());
  EXPECT_GT(deeper.getNumberOfSamples(), seeds);
  deeper.setSeedCover(0);
  ASSERT_TRUE(deeper.prepare());
  EXPECT_EQ(deeper.getNumberOfSamples(), n);
  // The consensus of the cover is complete and valid.
  const MeshReport r = tangentConsensus(strip);
  expectManifoldOriented(r);
  EXPECT_GE(static_cast<double>(r.vertices_used), 0.999 * n);
  EXPECT_EQ(r.components, 1u);
}

TEST(TangentDelaunaySampler, CoverNormalGuardSeedsTheCrease)
{
  // A sheet folded by 90° along x = 0 (a roof): y = |x|, normals (∓1, 1, 0)/√2 on the two
  // sides, jittered. With the normal guard (30°, the default) a seed counts only for
  // points of its own side, so the crease gets seeds of its own; without it (π) the
  // cover crosses the crease. Away from the crease the guard changes nothing.
  Cloud::Ptr roof(new Cloud);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  const float h = 0.02f;
  for (int i = -30; i <= 30; ++i)
    for (int j = 0; j <= 60; ++j) {
      const float x = (static_cast<float>(i) + jitter(rng)) * h;
      const float z = (static_cast<float>(j) + jitter(rng)) * h;
      const float sx = x < 0.f ? -1.f : 1.f;
      roof->push_back(
        test::makePoint(x, std::abs(x) * 1.f, z, -sx * 0.70710678f, 0.70710678f, 0.f));
    }
  const auto seedsNearCrease = [&](double angle, std::size_t& all) {
    Sampler s;
    s.setInputCloud(roof);
    s.setCoverNormalAngle(angle);
    EXPECT_TRUE(s.prepare());
    all = s.getNumberOfSamples();
    std::size_t near = 0;
    for (std::size_t i = 0; i < all; ++i)
      near += std::abs((*roof)[s.getSeed(i)].x) < 3.f * h;
    return near;
  };
  EXPECT_DOUBLE_EQ(Sampler().getCoverNormalAngle(), M_PI / 6);
  std::size_t all_off = 0, all_on = 0;
  const std::size_t near_off = seedsNearCrease(M_PI, all_off);
  const std::size_t near_on = seedsNearCrease(M_PI / 6, all_on);
  EXPECT_GT(near_on, near_off + 5) << "the guard should add seeds along the crease";
  EXPECT_GT(all_on, all_off);
  EXPECT_LT(all_on, roof->size() / 4) << "still a cover, not every point";
  // And the crease is meshed through: one piece, every point used.
  const MeshReport r = tangentConsensus(roof);
  expectManifoldOriented(r);
  EXPECT_GE(static_cast<double>(r.vertices_used), 0.999 * roof->size());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.boundary_loops, 1u);
}

TEST(TangentDelaunaySampler, ErrorPaths)
{
  Sampler s;
  EXPECT_FALSE(s.prepare()); // no cloud
  s.setInputCloud(Cloud::Ptr(new Cloud));
  EXPECT_FALSE(s.prepare()); // empty
  auto cloud = test::openPatch(0.3f, 0.02f);
  s.setInputCloud(cloud);
  ASSERT_TRUE(s.prepare());
  s.setK(2);
  EXPECT_FALSE(s.prepare());
  EXPECT_EQ(s.getNumberOfSamples(), 0u);
  s.setK(200);
  s.setSeedStride(0);
  EXPECT_FALSE(s.prepare());
  s.setSeedStride(1);
  for (const double alpha : {0.0, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
    s.setDiskFraction(alpha);
    EXPECT_FALSE(s.prepare());
  }
  s.setDiskFraction(0.8);
  s.setMaxNormalAngle(0.0);
  EXPECT_FALSE(s.prepare());
  s.setMaxNormalAngle(1.0);
  s.setGraphNeighbours(1);
  EXPECT_FALSE(s.prepare());
  s.setGraphNeighbours(10);
  s.setDistortionBounds(1.2, 1.3);
  EXPECT_FALSE(s.prepare());
  s.setDistortionBounds(0.5, 1.3);
  for (const double beta : {0.0, 0.65, std::numeric_limits<double>::quiet_NaN()}) {
    s.setCoverFraction(beta); // (0, α²] = (0, 0.64]
    EXPECT_FALSE(s.prepare());
  }
  s.setCoverFraction(0.25);
  for (const double angle : {0.0, -0.1, 3.2, std::numeric_limits<double>::quiet_NaN()}) {
    s.setCoverNormalAngle(angle); // (0, π]
    EXPECT_FALSE(s.prepare());
  }
  s.setCoverNormalAngle(M_PI);
  ASSERT_TRUE(s.prepare());
  pcl::IndicesPtr bad(new pcl::Indices{0, 1, static_cast<pcl::index_t>(cloud->size())});
  s.setIndices(bad);
  EXPECT_FALSE(s.prepare());
  s.setIndices(nullptr);
  // Missing normals (all zero or NaN): no mesh, through the reconstruction too.
  auto no_normals = test::openPatch(0.3f, 0.02f);
  for (auto& p : *no_normals)
    p.getNormalVector3fMap().setZero();
  s.setInputCloud(no_normals);
  EXPECT_FALSE(s.prepare());
  Consensus cr;
  cr.addSampler(std::make_shared<Sampler>());
  cr.setInputCloud(no_normals);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  EXPECT_TRUE(mesh.polygons.empty());
  // Two points only.
  Cloud::Ptr two(new Cloud);
  two->push_back(test::makePoint(0, 0, 0, 0, 0, 1));
  two->push_back(test::makePoint(1, 0, 0, 0, 0, 1));
  s.setInputCloud(two);
  EXPECT_FALSE(s.prepare());
}

TEST(TangentDelaunaySampler, OtherPointTypes)
{
  const auto src = test::evenSphere(800, 1.f, 0.3f, 5);
  pcl::PointCloud<pcl::PointXYZRGBNormal>::Ptr rgb(
    new pcl::PointCloud<pcl::PointXYZRGBNormal>);
  pcl::PointCloud<pcl::PointXYZINormal>::Ptr inten(
    new pcl::PointCloud<pcl::PointXYZINormal>);
  pcl::copyPointCloud(*src, *rgb);
  pcl::copyPointCloud(*src, *inten);
  TangentDelaunaySampler<pcl::PointXYZRGBNormal> a;
  TangentDelaunaySampler<pcl::PointXYZINormal> b;
  Sampler c;
  a.setInputCloud(rgb);
  b.setInputCloud(inten);
  c.setInputCloud(src);
  ASSERT_TRUE(a.prepare() && b.prepare() && c.prepare());
  Triangles ta, tb, tc;
  a.generateSample(17, ta);
  b.generateSample(17, tb);
  c.generateSample(17, tc);
  EXPECT_FALSE(tc.empty());
  EXPECT_EQ(ta, tc);
  EXPECT_EQ(tb, tc);
}

TEST(TangentDelaunaySampler, VariableDensityCoversMoreThanAnySingleBallRadius)
{
  // Spacing grows 10× along the strip (density 100× per area), corrugated where dense.
  const auto cloud = corrugatedVariableStrip();
  const MeshReport r = tangentConsensus(cloud);
  expectManifoldOriented(r);
  // Best single BPA radius over the sweep's own radii and a wider list.
  BallPivotingSampler<pcl::PointNormal> sweep;
  sweep.setInputCloud(cloud);
  ASSERT_TRUE(sweep.prepare());
  std::vector<double> radii = sweep.getSampleRadii();
  for (const double extra : {0.008, 0.012, 0.02, 0.035, 0.05, 0.075, 0.1, 0.15})
    radii.push_back(extra);
  double best = 0.0, best_radius = 0.0;
  for (const double radius : radii) {
    BallPivoting<pcl::PointNormal> bpa;
    bpa.setRadius(radius);
    bpa.setInputCloud(cloud);
    Triangles t;
    ASSERT_TRUE(bpa.reconstructTriangles(t));
    MeshReport br;
    std::vector<pcl::Vertices> polys;
    for (const Triangle& f : t) {
      pcl::Vertices v;
      v.vertices = {static_cast<pcl::index_t>(f[0]), static_cast<pcl::index_t>(f[1]),
                    static_cast<pcl::index_t>(f[2])};
      polys.push_back(v);
    }
    ASSERT_TRUE(computeMeshReport(*cloud, polys, br, {false}));
    if (br.vertex_coverage > best) {
      best = br.vertex_coverage;
      best_radius = radius;
    }
  }
  EXPECT_GT(r.vertex_coverage, best) << "best BPA radius " << best_radius;
  EXPECT_GE(r.vertex_coverage, 0.999);
  EXPECT_EQ(r.boundary_loops, 1u);
}

// Acceptance on real data (docs/design.md §10: labelled by name, ~10 s each).
TEST(TangentDelaunaySamplerData, BunnyIsCoveredManifoldAndOriented)
{
  if (!std::filesystem::is_directory(kData))
    GTEST_SKIP() << "shared test data folder " << kData << " not found";
  Cloud::Ptr cloud(new Cloud);
  ASSERT_GE(pcl::io::loadPLYFile(kData + "/bunny_34834_normals.ply", *cloud), 0);
  const MeshReport r = tangentConsensus(cloud);
  expectManifoldOriented(r);
  EXPECT_GE(r.vertex_coverage, 0.999);
  EXPECT_LE(r.boundary_loops, 5u); // the true surface has 5 holes in its base
  EXPECT_EQ(r.components, 1u);
  EXPECT_GE(r.radius_ratio.mean, 0.80);
}

TEST(TangentDelaunaySamplerData, BunnyDefaultCoverIsAsGoodAsEveryPoint)
{
  // The default seed cover (m = 2, 30° normal guard) against every point a seed: far
  // fewer samples, and the bars hold for both (coverage, ≤ 5 loops, quality).
  if (!std::filesystem::is_directory(kData))
    GTEST_SKIP() << "shared test data folder " << kData << " not found";
  Cloud::Ptr cloud(new Cloud);
  ASSERT_GE(pcl::io::loadPLYFile(kData + "/bunny_34834_normals.ply", *cloud), 0);
  Sampler sampler;
  sampler.setInputCloud(cloud);
  ASSERT_TRUE(sampler.prepare());
  const std::size_t cover_samples = sampler.getNumberOfSamples();
  const MeshReport cover = tangentConsensus(cloud);
  const MeshReport every = tangentConsensus(cloud, [](Sampler& s) { s.setSeedCover(0); });
  EXPECT_LT(cover_samples, cloud->size() / 6);
  for (const MeshReport* r : {&cover, &every}) {
    expectManifoldOriented(*r);
    EXPECT_GE(r->vertex_coverage, 0.999);
    EXPECT_LE(r->boundary_loops, 5u);
    EXPECT_EQ(r->components, 1u);
    EXPECT_GE(r->radius_ratio.mean, 0.80);
  }
  EXPECT_LE(cover.boundary_loops, every.boundary_loops + 1);
}

TEST(TangentDelaunaySamplerData, RetilingTheZipperedBunnyImprovesTriangleQuality)
{
  if (!std::filesystem::is_directory(kData))
    GTEST_SKIP() << "shared test data folder " << kData << " not found";
  const Cloud::Ptr cloud = loadZipper();
  ASSERT_TRUE(cloud);
  const MeshReport r = tangentConsensus(cloud);
  expectManifoldOriented(r);
  // The original mesh: radius ratio mean 0.814, median 0.812 (paper Fig. 6).
  EXPECT_GT(r.radius_ratio.mean, 0.814);
  EXPECT_GT(r.radius_ratio.median, 0.812);
  // 1,113 of its vertices are unreferenced (no normal): all the others are used.
  EXPECT_GE(static_cast<double>(r.vertices_used), 0.999 * (35947 - 1113));
}
