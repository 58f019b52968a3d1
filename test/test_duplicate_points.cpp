/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * findDuplicatePoints (src/pipeline/duplicate_points.h) against a quadratic reference,
 * and the pipeline's coverage over distinct positions.
 */
#include "pipeline/duplicate_points.h"

#include <pcl_consensus/pipeline.h>

#include "cloud_generators.h"

#include <gtest/gtest.h>

#include <random>

namespace pcl_consensus {
namespace {

/** The first earlier point within tolerance of each point's chain: the slow rule. */
std::vector<std::uint32_t>
referenceRepresentatives(const std::vector<Eigen::Vector3f>& p, double tolerance)
{
  std::vector<std::uint32_t> rep(p.size());
  for (std::uint32_t i = 0; i < p.size(); ++i) {
    rep[i] = i;
    for (std::uint32_t j = 0; j < i; ++j)
      if (rep[j] == j && (p[j] - p[i]).cast<double>().norm() <= tolerance) {
        rep[i] = j;
        break;
      }
  }
  return rep;
}

TEST(DuplicatePoints, MatchesTheQuadraticReference)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 600; ++i) {
    const int kind = static_cast<int>(rng() % 4);
    if (kind == 0 && !points.empty()) // an exact copy
      points.push_back(points[rng() % points.size()]);
    else if (kind == 1 && !points.empty()) // a copy moved by less than the tolerance
      points.push_back(points[rng() % points.size()] + Eigen::Vector3f(3e-7f, 0.f, 0.f));
    else
      points.emplace_back(u(rng), u(rng), u(rng));
  }
  for (const double tolerance : {0.0, 1e-6}) {
    std::vector<std::uint32_t> rep;
    const std::size_t repeats = findDuplicatePoints(points, tolerance, rep);
    const std::vector<std::uint32_t> ref = referenceRepresentatives(points, tolerance);
    std::size_t ref_repeats = 0;
    for (std::uint32_t i = 0; i < points.size(); ++i) {
      if (tolerance == 0.0)
        EXPECT_EQ(rep[i] == i, ref[i] == i) << i; // exact: the same set of repeats
      else
        EXPECT_EQ(rep[i], ref[i]) << i;
      ref_repeats += ref[i] != i;
    }
    EXPECT_EQ(repeats, ref_repeats);
    EXPECT_GT(repeats, 100u);
  }
}

TEST(DuplicatePoints, PipelineMeshesOneOfEachAndReportsDistinctCoverage)
{
  // A sphere whose every point is stored twice: the mesh is the sphere's, coverage is
  // counted over distinct positions, every point keeps its normal in the output.
  test::Cloud::Ptr cloud(new test::Cloud(*test::evenSphere(3000)));
  const std::size_t n = cloud->size();
  for (std::size_t i = 0; i < n; ++i)
    cloud->push_back((*cloud)[i]);
  PipelineInput in;
  in.cloud = cloud;
  in.has_normals = true;
  MeshingPipeline pipeline;
  pipeline.setReportLevel(ReportLevel::Summary);
  PipelineResult r;
  ASSERT_TRUE(pipeline.run(in, r)) << r.error;
  const MeshReport& m = r.report.mesh;
  EXPECT_EQ(m.duplicate_points, n);
  EXPECT_GE(m.vertex_coverage, 0.99);
  EXPECT_NEAR(m.raw_vertex_coverage, m.vertex_coverage / 2, 1e-9);
  EXPECT_EQ(m.nonmanifold_edges + m.nonmanifold_vertices, 0u);
  for (const Triangle& t : r.triangles)
    for (const VertexIndex v : t.v)
      EXPECT_LT(v, n); // the first of each pair is the one meshed
  for (const pcl::PointNormal& p : *r.cloud)
    EXPECT_TRUE(p.getNormalVector3fMap().allFinite());
  EXPECT_NE(summaryLine(m).find("duplicate points"), std::string::npos);
}

} // namespace
} // namespace pcl_consensus
