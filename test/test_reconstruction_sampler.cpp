/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/reconstruction_sampler.h>

#include "cloud_generators.h"
#include "mesh_checks.h"

#include <pcl/conversions.h>
#include <pcl/surface/gp3.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <stdexcept>

namespace {

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;
using Sampler = ReconstructionSampler<pcl::PointNormal>;

/** A fake mesher: triangulates a regular grid cloud row by row (the grid size is
 * given), and returns the vertices reversed / moved / not at all as asked. */
class GridMesher : public pcl::PCLSurfaceBase<pcl::PointNormal>
{
public:
  enum class Mode
  {
    same,     ///< output cloud = input cloud
    reversed, ///< output cloud reversed (polygons follow): must be mapped by position
    moved,    ///< output points moved by 1e-3: no input point, sample rejected
    throws    ///< throws std::runtime_error
  };
  GridMesher(int cols, Mode mode) : cols_(cols), mode_(mode) {}

  void reconstruct(pcl::PolygonMesh& output) override
  {
    if (mode_ == Mode::throws)
      throw std::runtime_error("fake failure");
    Cloud out = *input_;
    const int n = static_cast<int>(out.size());
    const auto id = [&](int i) { return mode_ == Mode::reversed ? n - 1 - i : i; };
    if (mode_ == Mode::reversed)
      std::reverse(out.begin(), out.end());
    if (mode_ == Mode::moved)
      for (auto& p : out)
        p.z += 1e-3f;
    pcl::toPCLPointCloud2(out, output.cloud);
    output.polygons.clear();
    for (int r = 0; r + 1 < n / cols_; ++r)
      for (int c = 0; c + 1 < cols_; ++c) {
        const int a = r * cols_ + c;
        pcl::Vertices quad; // one quad, fanned by the sampler; clockwise on purpose
        quad.vertices = {id(a), id(a + 1), id(a + cols_ + 1), id(a + cols_)};
        output.polygons.push_back(quad);
      }
  }

protected:
  std::string getClassName() const override { return "GridMesher"; }

private:
  int cols_;
  Mode mode_;
};

std::shared_ptr<Sampler>
gridSampler(int cols, GridMesher::Mode mode)
{
  auto s = std::make_shared<Sampler>();
  s->setMesherFactory(
    [cols, mode]() { return std::make_shared<GridMesher>(cols, mode); });
  return s;
}

/** Under AddressSanitizer Eigen switches to its own aligned malloc (Memory.h: not with
 * __SANITIZE_ADDRESS__), while the prebuilt libpcl_surface allocates GP3's aligned
 * vectors with plain malloc: the inline GP3 destructor in this (sanitized) file then
 * frees them the other way and ASan reports a heap overflow inside PCL. Not a bug of
 * the sampler; the GP3 tests run in every non-sanitized build. */
#if defined(__SANITIZE_ADDRESS__)
#define SKIP_GP3_UNDER_ASAN()                                                            \
  GTEST_SKIP() << "GP3 from the prebuilt PCL mixes Eigen allocators under ASan"
#else
#define SKIP_GP3_UNDER_ASAN()                                                            \
  do {                                                                                   \
  } while (false)
#endif

} // namespace

TEST(ReconstructionSampler, MapsOutputVerticesAndOrientsAlongNormals)
{
  auto cloud = test::openPatch(0.2f, 0.02f, 0.f, 0.f); // exact 11 × 11 grid, normals +z
  for (const auto mode : {GridMesher::Mode::same, GridMesher::Mode::reversed}) {
    auto s = gridSampler(11, mode);
    s->setInputCloud(cloud);
    ASSERT_TRUE(s->prepare());
    EXPECT_NEAR(s->getSpacing(), 0.02, 1e-6);
    Triangles t;
    s->generateSample(0, t);
    ASSERT_EQ(t.size(), 2u * 10u * 10u);                     // quads fanned
    EXPECT_DOUBLE_EQ(test::normalAgreement(*cloud, t), 1.0); // flipped to face +z
    const auto topo = test::countTopology(t);
    EXPECT_EQ(topo.nonmanifold_edges, 0u);
    EXPECT_EQ(topo.same_direction_pairs, 0u);
    EXPECT_EQ(topo.vertices_used, cloud->size());
    EXPECT_EQ(s->getNumberOfRejectedSamples(), 0u);
  }
  // Without orientation the mesher's (clockwise) order is kept.
  auto s = gridSampler(11, GridMesher::Mode::same);
  s->setOrientAlongNormals(false);
  s->setInputCloud(cloud);
  ASSERT_TRUE(s->prepare());
  Triangles t;
  s->generateSample(0, t);
  EXPECT_DOUBLE_EQ(test::normalAgreement(*cloud, t), 0.0);
}

TEST(ReconstructionSampler, RejectsSamplesWithForeignVerticesOrFailures)
{
  auto cloud = test::openPatch(0.2f, 0.02f, 0.f, 0.f);
  for (const auto mode : {GridMesher::Mode::moved, GridMesher::Mode::throws}) {
    auto s = gridSampler(11, mode);
    s->setNumberOfSamples(3);
    s->setInputCloud(cloud);
    TriangleVotes votes;
    ASSERT_TRUE(s->vote(votes));
    EXPECT_EQ(votes.size(), 0u);
    EXPECT_EQ(s->getNumberOfRejectedSamples(), 3u);
  }
  // A looser tolerance accepts the moved vertices (1e-3 of a ~0.28 diagonal).
  auto s = gridSampler(11, GridMesher::Mode::moved);
  s->setPositionTolerance(0.01);
  s->setInputCloud(cloud);
  ASSERT_TRUE(s->prepare());
  Triangles t;
  s->generateSample(0, t);
  EXPECT_EQ(t.size(), 200u);
}

TEST(ReconstructionSampler, GreedyProjectionSweepConsensus)
{
  SKIP_GP3_UNDER_ASAN();
  const auto cloud = test::evenSphere(2000, 1.f, 0.2f, 3);
  auto gp3 = makeGreedyProjectionSweep<pcl::PointNormal>();
  gp3->setInputCloud(cloud);
  ASSERT_TRUE(gp3->prepare());
  ASSERT_EQ(gp3->getNumberOfSamples(), 8u);
  for (std::size_t i = 0; i < gp3->getNumberOfSamples(); ++i) {
    Triangles t;
    gp3->generateSample(i, t);
    EXPECT_GT(t.size(), cloud->size()) << "sample " << i;
    EXPECT_DOUBLE_EQ(test::normalAgreement(*cloud, t), 1.0);
  }
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(gp3);
  cr.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  MeshReport r;
  ASSERT_TRUE(computeMeshReport(*cloud, mesh.polygons, r));
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u);
  EXPECT_GE(r.vertex_coverage, 0.99);
  EXPECT_GE(r.faces_agree_with_normals, 0.999);
  EXPECT_EQ(cr.getVotes().getNumberOfSamples(), 8u);
}

TEST(ReconstructionSampler, IndicesAndThreads)
{
  SKIP_GP3_UNDER_ASAN();
  const auto cloud = test::evenSphere(1500, 1.f, 0.2f, 5);
  pcl::IndicesPtr top(new pcl::Indices);
  for (std::size_t i = 0; i < cloud->size(); ++i)
    if ((*cloud)[i].z > 0.f)
      top->push_back(static_cast<pcl::index_t>(i));
  GreedyProjectionSweepOptions o;
  o.radius_steps = 2;
  auto gp3 = makeGreedyProjectionSweep<pcl::PointNormal>(o);
  gp3->setInputCloud(cloud);
  gp3->setIndices(top);
  TriangleVotes one, two;
  ASSERT_TRUE(gp3->vote(one, 1));
  ASSERT_TRUE(gp3->vote(two, 2));
  const auto c1 = one.getCandidates(), c2 = two.getCandidates();
  ASSERT_FALSE(c1.empty());
  ASSERT_EQ(c1.size(), c2.size());
  const std::set<pcl::index_t> allowed(top->begin(), top->end());
  for (std::size_t i = 0; i < c1.size(); ++i) {
    ASSERT_EQ(c1[i].triangle, c2[i].triangle);
    ASSERT_EQ(c1[i].votes, c2[i].votes);
    for (const VertexIndex v : c1[i].triangle.v)
      ASSERT_TRUE(allowed.count(static_cast<pcl::index_t>(v)));
  }
}

TEST(ReconstructionSampler, ErrorPaths)
{
  Sampler s;
  EXPECT_FALSE(s.prepare()); // no cloud
  EXPECT_EQ(s.getNumberOfSamples(), 0u);
  auto cloud = test::openPatch(0.2f, 0.02f);
  s.setInputCloud(cloud);
  EXPECT_FALSE(s.prepare()); // no factory
  s.setMesherFactory(
    []() { return std::make_shared<GridMesher>(11, GridMesher::Mode::same); });
  ASSERT_TRUE(s.prepare());
  s.setNumberOfSamples(0);
  EXPECT_FALSE(s.prepare());
  s.setNumberOfSamples(1);
  s.setInputCloud(Cloud::Ptr(new Cloud));
  EXPECT_FALSE(s.prepare());
  s.setInputCloud(cloud);
  s.setIndices(pcl::IndicesPtr(new pcl::Indices{0, 5, 100000}));
  EXPECT_FALSE(s.prepare());
  s.setIndices(nullptr);
  s.setMesherFactory([]() { return Sampler::MesherPtr(); }); // a factory that fails
  ASSERT_TRUE(s.prepare());
  Triangles t;
  s.generateSample(0, t);
  EXPECT_TRUE(t.empty());
  EXPECT_EQ(s.getNumberOfRejectedSamples(), 1u);
  s.generateSample(7, t); // out of range
  EXPECT_TRUE(t.empty());
}
