/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * MeshingPipeline: every normals policy, every method, the finite filter and its index
 * map, given meshes, MLS, progress events and the report against computeMeshReport.
 */
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/organized_grid_sampler.h>
#include <pcl_consensus/pipeline.h>

#include "cloud_generators.h"
#include "mesh_checks.h"
#include "shared_data.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;
using pcl_consensus::test::countTopology;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PipelineInput
inputOf(const Cloud::Ptr& cloud, bool normals = true)
{
  PipelineInput in;
  in.cloud = cloud;
  in.has_normals = normals;
  in.name = "sphere";
  return in;
}

/** Manifold, oriented and referring to the result's points only. */
void
expectValidMesh(const PipelineResult& r)
{
  ASSERT_EQ(r.status, PipelineStatus::Ok) << r.error;
  ASSERT_FALSE(r.triangles.empty());
  const auto t = countTopology(r.triangles);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.same_direction_pairs, 0u);
  for (const Triangle& tri : r.triangles)
    for (VertexIndex v : tri.v)
      ASSERT_LT(v, r.cloud->size());
  EXPECT_EQ(r.kept_indices.size(), r.cloud->size());
}

/** The report's mesh section equals a fresh computeMeshReport of the result. */
void
expectReportMatches(const PipelineResult& r)
{
  std::vector<Eigen::Vector3f> pos, nrm;
  for (const auto& p : *r.cloud) {
    pos.push_back(p.getVector3fMap());
    nrm.push_back(p.getNormalVector3fMap());
  }
  MeshReport m;
  ASSERT_TRUE(computeMeshReport(pos, &nrm, r.triangles, m));
  const MeshReport& got = r.report.mesh;
  EXPECT_EQ(got.points, m.points);
  EXPECT_EQ(got.faces, m.faces);
  EXPECT_EQ(got.vertices_used, m.vertices_used);
  EXPECT_EQ(got.boundary_loops, m.boundary_loops);
  EXPECT_EQ(got.components, m.components);
  EXPECT_EQ(got.nonmanifold_edges, m.nonmanifold_edges);
  EXPECT_EQ(got.same_direction_halfedge_pairs, m.same_direction_halfedge_pairs);
  EXPECT_EQ(got.faces_intersecting, m.faces_intersecting);
  EXPECT_TRUE(got.faces_intersecting_computed);
  EXPECT_DOUBLE_EQ(got.radius_ratio.mean, m.radius_ratio.mean);
  EXPECT_DOUBLE_EQ(got.faces_agree_with_normals, m.faces_agree_with_normals);
}

bool
hasStage(const PipelineResult& r, const std::string& name)
{
  for (const auto& s : r.report.mesh.stage_seconds)
    if (s.first == name)
      return true;
  return false;
}

} // namespace

TEST(MeshingPipeline, ConsensusKeepsNormalsAndReports)
{
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline().run(inputOf(test::evenSphere(1500)), r)) << r.error;
  expectValidMesh(r);
  expectReportMatches(r);
  EXPECT_EQ(r.report.run.normals, "kept");
  EXPECT_EQ(r.report.run.method, "consensus");
  EXPECT_EQ(r.report.run.sampler, "tsd");
  EXPECT_GT(r.report.mesh.vertex_coverage, 0.99);
  EXPECT_GT(r.report.mesh.samples, 1u);
  EXPECT_EQ(r.scores.size(), r.triangles.size());
  EXPECT_TRUE(hasStage(r, "sampling") && hasStage(r, "extraction")
              && hasStage(r, "report"));
}

TEST(MeshingPipeline, EveryMethodAndSamplerMeshesTheSphere)
{
  const Cloud::Ptr cloud = test::evenSphere(1200);
  struct Case
  {
    const char* method;
    const char* sampler;
  } cases[]
    = {{"consensus", "tsd"}, {"consensus", "both"}, {"bpa", nullptr}, {"tiled", nullptr}};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.method) + " " + (c.sampler ? c.sampler : ""));
    PipelineOptions o;
    std::string error;
    ASSERT_TRUE(setPipelineOption(o, "method", c.method, error)) << error;
    if (c.sampler) {
      ASSERT_TRUE(setPipelineOption(o, "sampler", c.sampler, error)) << error;
    }
    if (std::string(c.method) == "tiled") {
      ASSERT_TRUE(setPipelineOption(o, "tile-points", "400", error)) << error;
    }
    PipelineResult r;
    ASSERT_TRUE(MeshingPipeline(o).run(inputOf(cloud), r)) << r.error;
    expectValidMesh(r);
    expectReportMatches(r);
    EXPECT_EQ(r.report.run.method, c.method);
    EXPECT_GT(r.report.mesh.vertex_coverage, 0.95);
    if (std::string(c.method) == "tiled") {
      EXPECT_GT(r.report.run.cells, 1u);
      EXPECT_EQ(r.origins.size(), r.triangles.size());
    }
  }
}

TEST(MeshingPipeline, NonFinitePointsAreDroppedAndMapped)
{
  const Cloud::Ptr sphere = test::evenSphere(1000);
  Cloud::Ptr holey(new Cloud);
  std::vector<std::uint32_t> expected;
  for (std::size_t i = 0; i < sphere->size(); ++i) {
    if (i % 7 == 3) {
      pcl::PointNormal bad = (*sphere)[i];
      bad.x = i % 2 ? kNaN : std::numeric_limits<float>::infinity();
      holey->push_back(bad);
    }
    expected.push_back(static_cast<std::uint32_t>(holey->size()));
    holey->push_back((*sphere)[i]);
  }
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline().run(inputOf(holey), r)) << r.error;
  expectValidMesh(r);
  EXPECT_EQ(r.kept_indices, expected);
  EXPECT_EQ(r.report.run.points_in_file, holey->size());
  EXPECT_EQ(r.report.run.dropped_non_finite, holey->size() - sphere->size());
  for (std::size_t i = 0; i < r.cloud->size(); ++i)
    ASSERT_EQ((*r.cloud)[i].x, (*holey)[r.kept_indices[i]].x);
}

TEST(MeshingPipeline, NormalsPolicies)
{
  const Cloud::Ptr sphere = test::evenSphere(1500);
  PipelineOptions keep, estimate;
  std::string error;
  ASSERT_TRUE(setPipelineOption(keep, "normals", "keep", error));
  ASSERT_TRUE(setPipelineOption(estimate, "normals", "estimate", error));

  PipelineResult r;
  EXPECT_FALSE(MeshingPipeline(keep).run(inputOf(sphere, false), r));
  EXPECT_EQ(r.status, PipelineStatus::InvalidInput);
  EXPECT_EQ(r.error, "sphere has no normals (--normals keep)");
  EXPECT_TRUE(r.triangles.empty());

  Cloud::Ptr half(new Cloud(*sphere));
  for (std::size_t i = 0; i < half->size(); i += 2)
    (*half)[i].normal_x = (*half)[i].normal_y = (*half)[i].normal_z = 0.f;
  EXPECT_FALSE(MeshingPipeline(keep).run(inputOf(half), r));
  EXPECT_EQ(r.error, "sphere: 750 of 1500 normals are NaN or zero (--normals keep)");

  // Auto: invalid normals are estimated and oriented (globally without a sensor).
  std::vector<std::string> notes;
  MeshingPipeline automatic;
  automatic.setNoteCallback([&notes](const std::string& n) { notes.push_back(n); });
  ASSERT_TRUE(automatic.run(inputOf(half), r)) << r.error;
  expectValidMesh(r);
  EXPECT_EQ(r.report.run.normals, "estimated, oriented globally");
  EXPECT_EQ(r.report.run.orientation, "global");
  EXPECT_EQ(r.report.run.orientation_scene, "outside");
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes[0],
            "750 of 1500 input normals are NaN or zero: estimating all (k = 16)");
  // Estimated normals of a closed sphere, decided from outside, point out; the mesh
  // then agrees with them.
  EXPECT_GT(r.report.mesh.faces_agree_with_normals, 0.99);
  std::size_t outward = 0;
  for (const auto& p : *r.cloud)
    outward += p.getVector3fMap().dot(p.getNormalVector3fMap()) > 0.f;
  EXPECT_EQ(outward, r.cloud->size());

  // Estimate with a sensor: oriented toward it (the centre: all normals point inward).
  PipelineInput in = inputOf(sphere);
  in.has_sensor_origin = true;
  ASSERT_TRUE(MeshingPipeline(estimate).run(in, r)) << r.error;
  expectValidMesh(r);
  EXPECT_EQ(r.report.run.normals, "estimated, oriented toward the sensor origin");
  std::size_t inward = 0;
  for (const auto& p : *r.cloud)
    inward += p.getNormalVector3fMap().dot(p.getVector3fMap()) < 0.f;
  EXPECT_EQ(inward, r.cloud->size());
}

TEST(MeshingPipeline, GivenMeshesVoteAndAreOriented)
{
  const Cloud::Ptr sphere = test::evenSphere(800);
  PipelineResult bpa;
  PipelineOptions o;
  o.method = MeshingMethod::Bpa;
  ASSERT_TRUE(MeshingPipeline(o).run(inputOf(sphere), bpa)) << bpa.error;
  MeshGeometry same, reversed;
  same.name = "same.ply";
  for (const auto& p : *sphere)
    same.positions.push_back(p.getVector3fMap());
  trianglesToPolygons(bpa.triangles, same.polygons);
  reversed = same;
  reversed.name = "reversed.ply";
  for (pcl::Vertices& v : reversed.polygons)
    std::swap(v.vertices[1], v.vertices[2]);

  PipelineInput in = inputOf(sphere);
  in.meshes = {same, reversed, same};
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline().run(in, r)) << r.error;
  expectValidMesh(r);
  EXPECT_EQ(r.report.run.method, "from-meshes");
  EXPECT_EQ(r.report.run.meshes, 3u);
  EXPECT_EQ(r.report.run.matched.flipped_meshes, 1u);
  EXPECT_EQ(r.report.mesh.samples, 3u);
  EXPECT_EQ(r.triangles.size(), bpa.triangles.size());
  for (float s : r.scores)
    EXPECT_EQ(s, 3.f); // all three agree on every face once the reversed one is flipped

  in.meshes[1].polygons[0].vertices[0] = 100000;
  EXPECT_FALSE(MeshingPipeline().run(in, r));
  EXPECT_EQ(r.status, PipelineStatus::InvalidInput);
  EXPECT_EQ(r.error, "reversed.ply: a face indexes vertex 100000 of 800");

  PipelineOptions with_sampler;
  with_sampler.sampler_given = true;
  EXPECT_FALSE(MeshingPipeline(with_sampler).run(in, r));
  EXPECT_EQ(r.status, PipelineStatus::InvalidOptions);
}

TEST(MeshingPipeline, MlsMovesPointsAndSaysSo)
{
  PipelineOptions o;
  o.denoise = DenoiseMode::Mls;
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline(o).run(inputOf(test::evenSphere(2000, 1.f, 0.3f)), r))
    << r.error;
  expectValidMesh(r);
  EXPECT_TRUE(r.report.mesh.points_moved);
  EXPECT_EQ(r.report.run.denoise, DenoiseMode::Mls);
  EXPECT_GT(r.report.run.mls_radius, 0.0);
  EXPECT_GT(r.report.run.mls_points_moved, 1900u);
  EXPECT_TRUE(hasStage(r, "denoise"));
}

TEST(MeshingPipeline, FailuresAreStatusesWithoutMesh)
{
  PipelineResult r;
  PipelineInput none;
  EXPECT_FALSE(MeshingPipeline().run(none, r));
  EXPECT_EQ(r.status, PipelineStatus::InvalidInput);

  Cloud::Ptr two(new Cloud);
  two->push_back(test::makePoint(0, 0, 0, 0, 0, 1));
  two->push_back(test::makePoint(1, 0, 0, 0, 0, 1));
  two->push_back(test::makePoint(kNaN, 0, 0, 0, 0, 1));
  EXPECT_FALSE(MeshingPipeline().run(inputOf(two), r));
  EXPECT_EQ(r.error, "sphere: only 2 finite points, at least 3 are needed");
  EXPECT_EQ(r.report.run.dropped_non_finite, 1u);

  Cloud::Ptr line(new Cloud);
  for (int i = 0; i < 50; ++i)
    line->push_back(test::makePoint(0.01f * i, 0, 0, 0, 0, 1));
  EXPECT_FALSE(MeshingPipeline().run(inputOf(line), r));
  EXPECT_EQ(r.status, PipelineStatus::NoMesh);
  EXPECT_EQ(r.error.rfind("no mesh produced from sphere (50 points", 0), 0u);
  EXPECT_FALSE(r.cloud);
}

TEST(MeshingPipeline, ThreadCountDoesNotChangeTheMesh)
{
  const Cloud::Ptr cloud = test::torus(60, 24);
  for (MeshingMethod m : {MeshingMethod::Consensus, MeshingMethod::Tiled}) {
    PipelineOptions o;
    o.method = m;
    o.sampler = SamplerKind::Both;
    if (m == MeshingMethod::Tiled)
      o.tile_points = 300;
    PipelineResult a, b;
    o.threads = 1;
    ASSERT_TRUE(MeshingPipeline(o).run(inputOf(cloud), a)) << a.error;
    o.threads = 2;
    ASSERT_TRUE(MeshingPipeline(o).run(inputOf(cloud), b)) << b.error;
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.scores, b.scores);
  }
}

TEST(MeshingPipeline, ProgressCoversEveryStageInOrder)
{
  PipelineOptions o;
  o.denoise = DenoiseMode::Mls;
  MeshingPipeline p(o);
  std::vector<ProgressEvent> events;
  p.setProgressCallback([&events](const ProgressEvent& e) { events.push_back(e); });
  const PipelineInput in = inputOf(test::evenSphere(1000));
  PipelineResult r;
  ASSERT_TRUE(p.run(in, r)) << r.error;
  ASSERT_FALSE(events.empty());
  std::size_t begins = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].stage_count, p.stageCount(in));
    EXPECT_LE(events[i].done, events[i].total);
    if (i > 0) {
      EXPECT_GE(events[i].stage_index, events[i - 1].stage_index);
    }
    begins += events[i].done == 0;
  }
  EXPECT_EQ(begins, p.stageCount(in)); // normals, denoise, consensus, report
  EXPECT_EQ(events.back().stage, "report");
  EXPECT_EQ(events.back().done, events.back().total);
}

TEST(MeshingPipeline, ReportJsonHasTheMeshKeysThenTheRun)
{
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline().run(inputOf(test::evenSphere(600)), r)) << r.error;
  r.report.run.output = "out \"x\".ply";
  const std::string json = toJson(r.report);
  std::string mesh = toJson(r.report.mesh);
  mesh.resize(mesh.find_last_of('}'));
  while (!mesh.empty() && std::isspace(static_cast<unsigned char>(mesh.back())))
    mesh.pop_back();
  EXPECT_EQ(json.compare(0, mesh.size(), mesh), 0);
  EXPECT_NE(json.find("\"run\": {"), std::string::npos);
  EXPECT_NE(json.find("\"output\": \"out \\\"x\\\".ply\""), std::string::npos);
  EXPECT_NE(json.find("\"normals\": \"kept\""), std::string::npos);
  EXPECT_NE(json.find("\"denoise\": \"none\""), std::string::npos);
  EXPECT_EQ(json.find("mls_radius"), std::string::npos);
}

// A mesh given as input is retiled: its own vertices, its face normals; the consensus of
// tangent-Delaunay samples must raise its triangle quality (the paper's Fig. 6), not
// lower it, and keep it one manifold piece.
TEST(MeshingPipelineData, RetilingRaisesTheQualityOfTheZipperedBunny)
{
  const std::string path = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/bun_zipper.ply";
  std::ifstream probe(path);
  if (!probe)
    GTEST_SKIP() << "shared data not found: " << path;
  Cloud::Ptr cloud(new Cloud);
  CloudReadInfo info;
  PipelineInput in;
  ASSERT_TRUE(readCloud(path, *cloud, info, true, &in.polygons)) << info.error;
  ASSERT_FALSE(info.has_normals);
  in.cloud = cloud;
  in.name = path;
  MeshReport before;
  ASSERT_TRUE(computeMeshReport(*cloud, in.polygons, before));

  PipelineOptions o;
  o.sampler = SamplerKind::TangentDelaunay;
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline(o).run(in, r)) << r.error;
  expectValidMesh(r);
  EXPECT_EQ(r.report.run.normals, "from the input mesh's faces (area-weighted)");
  const MeshReport& after = r.report.mesh;
  EXPECT_GT(after.radius_ratio.mean, before.radius_ratio.mean + 0.001);
  EXPECT_EQ(after.vertices_used, before.vertices_used); // exactly the mesh's vertices
  EXPECT_EQ(after.components, 1u);
  EXPECT_LE(after.boundary_loops, before.boundary_loops); // the base's holes may close
  EXPECT_EQ(after.faces_intersecting, 0u);
}

TEST(MeshingPipelineData, TiledKeepsTheUntiledQualityOnTheScans)
{
  // Issue 14's bounds for the tiled defaults on real multi-scan data: coverage within
  // 0.1 points of the untiled defaults', at most 2 more pieces, at most 1.1 × the
  // boundary loops + 5. (Measured: 99.95% both, 2 pieces both, 110 loops against 107.)
  const std::string xz
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/bunny_scans_362272_normals.ply.xz";
  Cloud::Ptr cloud(new Cloud);
  const test::XzRead read = test::readXzCloud(xz, *cloud);
  if (!read.skip.empty())
    GTEST_SKIP() << read.skip;
  ASSERT_TRUE(read.ok) << read.error;
  PipelineInput in = inputOf(cloud);
  in.name = xz;
  MeshReport mesh[2];
  for (const bool tiled : {false, true}) {
    PipelineOptions o; // the app's defaults: --denoise auto (MLS here), tangent Delaunay
    o.method = tiled ? MeshingMethod::Tiled : MeshingMethod::Consensus;
    MeshingPipeline pipeline(o);
    pipeline.setReportLevel(ReportLevel::Summary);
    PipelineResult r;
    ASSERT_TRUE(pipeline.run(in, r)) << r.error;
    expectValidMesh(r);
    EXPECT_EQ(r.report.run.denoise, DenoiseMode::Mls);
    mesh[tiled] = r.report.mesh;
  }
  const double coverage[2]
    = {static_cast<double>(mesh[0].vertices_used) / static_cast<double>(mesh[0].points),
       static_cast<double>(mesh[1].vertices_used) / static_cast<double>(mesh[1].points)};
  std::cout << "[ NOTE     ] untiled " << coverage[0] << ", " << mesh[0].components
            << " pieces, " << mesh[0].boundary_loops << " loops; tiled " << coverage[1]
            << ", " << mesh[1].components << " pieces, " << mesh[1].boundary_loops
            << " loops\n";
  EXPECT_GE(coverage[0], 0.999);
  EXPECT_GE(coverage[1], coverage[0] - 0.001);
  EXPECT_LE(mesh[1].components, mesh[0].components + 2);
  EXPECT_LE(static_cast<double>(mesh[1].boundary_loops),
            1.1 * static_cast<double>(mesh[0].boundary_loops) + 5.0);
}

TEST(MeshingPipeline, OverfullBallPivotingIsCountedAndNotedOnce)
{
  // The guard of issue 19: a ball far larger than the spacing (r = 0.6 on a unit sphere
  // of 6000 points, spacing ~0.046) reads thousands of points per pivot; the run says so
  // in one note and counts it in the report.
  const Cloud::Ptr sphere = test::evenSphere(6000);
  PipelineOptions o;
  o.method = MeshingMethod::Bpa;
  o.radii = {0.6};
  std::vector<std::string> notes;
  MeshingPipeline large(o);
  large.setNoteCallback([&notes](const std::string& n) { notes.push_back(n); });
  PipelineResult r;
  ASSERT_TRUE(large.run(inputOf(sphere), r)) << r.error;
  EXPECT_TRUE(r.report.run.ball_pivoting);
  EXPECT_GT(r.report.run.overfull_pivots, 0u);
  std::size_t guard_notes = 0;
  for (const std::string& n : notes)
    guard_notes += n.rfind("ball pivoting: ", 0) == 0;
  EXPECT_EQ(guard_notes, 1u);
  EXPECT_NE(toJson(r.report).find("\"overfull_pivots\""), std::string::npos);

  // The default sweep on an even sampling: counted, none, no note.
  PipelineOptions sweep;
  sweep.sampler = SamplerKind::Bpa;
  sweep.sampler_given = true;
  notes.clear();
  MeshingPipeline even(sweep);
  even.setNoteCallback([&notes](const std::string& n) { notes.push_back(n); });
  ASSERT_TRUE(even.run(inputOf(sphere), r)) << r.error;
  EXPECT_EQ(r.report.run.sampler, "bpa");
  EXPECT_TRUE(r.report.run.ball_pivoting);
  EXPECT_EQ(r.report.run.overfull_pivots, 0u);
  for (const std::string& n : notes)
    EXPECT_NE(n.rfind("ball pivoting: ", 0), 0u) << n;
}

// ---------------------------------------------------------------- depth frames

namespace {

/** A 160 × 120 depth frame from the origin: a tilted wall at ~3 m, a box at 1.5 m
 * (depth jumps), 4% NaN pixels, depth quantised in steps of 3e-3·z². */
Cloud::Ptr
depthFrame(std::uint32_t seed)
{
  const std::uint32_t W = 160, H = 120;
  Cloud::Ptr cloud(new Cloud);
  cloud->width = W;
  cloud->height = H;
  cloud->resize(static_cast<std::size_t>(W) * H);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (std::uint32_t r = 0; r < H; ++r)
    for (std::uint32_t c = 0; c < W; ++c) {
      pcl::PointNormal& p = (*cloud)[static_cast<std::size_t>(r) * W + c];
      p.normal_x = p.normal_y = p.normal_z = kNaN;
      const Eigen::Vector3f u((c - 79.5f) / 145.0f, (r - 59.5f) / 145.0f, 1.0f);
      if (uni(rng) < 0.04f) {
        p.x = p.y = p.z = kNaN;
        continue;
      }
      double z = 3.0 + 0.8 * u.x();
      if (c > 40 && c < 90 && r > 30 && r < 80)
        z = 1.5;
      const double d = std::round(1.0 / (3e-3 * z));
      p.getVector3fMap() = static_cast<float>(1.0 / (3e-3 * d)) * u;
    }
  return cloud;
}

/** The generic path: the finite points, the grid sampler voted into the table, the
 * extractor as the pipeline configures it (clash filter and closing pairs off). */
Triangles
genericGridMesh(const PipelineResult& r, std::uint32_t W, std::uint32_t H)
{
  auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
  grid->setLattice(W, H, r.kept_indices);
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(grid);
  cr.setClashRejection(false);
  cr.getExtractor().setClosingPairs(false);
  cr.setNumberOfThreads(2);
  cr.setInputCloud(r.cloud);
  Cloud points;
  std::vector<pcl::Vertices> polygons;
  cr.reconstruct(points, polygons);
  return cr.getTriangles();
}

void
expectLatticePathEqualsGeneric(const Cloud::Ptr& frame, DenoiseMode denoise)
{
  PipelineOptions o;
  o.denoise = denoise;
  o.threads = 2;
  PipelineInput in = inputOf(frame, false);
  in.has_sensor_origin = true;
  MeshingPipeline pipeline(o);
  pipeline.setReportLevel(ReportLevel::None);
  PipelineResult r;
  ASSERT_TRUE(pipeline.run(in, r)) << r.error;
  expectValidMesh(r);
  EXPECT_EQ(r.report.run.sampler, "grid");
  EXPECT_EQ(r.report.run.normals.rfind("from the pixel lattice", 0), 0u);
  const Triangles generic = genericGridMesh(r, frame->width, frame->height);
  ASSERT_EQ(r.triangles.size(), generic.size());
  EXPECT_TRUE(r.triangles == generic); // the same triangles in the same order
}

} // namespace

TEST(MeshingPipeline, DepthFrameLatticePathEqualsTheVoteTablePath)
{
  for (const std::uint32_t seed : {1u, 2u}) {
    expectLatticePathEqualsGeneric(depthFrame(seed), DenoiseMode::None);
    expectLatticePathEqualsGeneric(depthFrame(seed), DenoiseMode::Auto);
  }
}

TEST(MeshingPipeline, DepthFrameAutoDenoisesAlongTheRays)
{
  const Cloud::Ptr frame = depthFrame(3);
  PipelineOptions o;
  PipelineInput in = inputOf(frame, false);
  in.has_sensor_origin = true;
  PipelineResult r;
  ASSERT_TRUE(MeshingPipeline(o).run(in, r)) << r.error;
  EXPECT_EQ(r.report.run.denoise, DenoiseMode::Depth);
  EXPECT_GT(r.report.run.depth_points_moved, r.cloud->size() / 2);
  EXPECT_TRUE(r.report.mesh.points_moved);
  for (std::size_t i = 0; i < r.cloud->size(); ++i) {
    const Eigen::Vector3f a = (*frame)[r.kept_indices[i]].getVector3fMap();
    const Eigen::Vector3f b = (*r.cloud)[i].getVector3fMap();
    ASSERT_LT(a.normalized().cross(b.normalized()).norm(), 1e-5f);
  }
  // Explicitly, and refused on a cloud that is no depth image.
  o.denoise = DenoiseMode::Depth;
  ASSERT_TRUE(MeshingPipeline(o).run(in, r)) << r.error;
  EXPECT_EQ(r.report.run.denoise, DenoiseMode::Depth);
  PipelineResult s;
  EXPECT_FALSE(MeshingPipeline(o).run(inputOf(test::evenSphere(500)), s));
  EXPECT_EQ(s.status, PipelineStatus::InvalidInput);
  // The option table: depth and depth-step.
  PipelineOptions p;
  std::string error;
  EXPECT_TRUE(setPipelineOption(p, "denoise", "depth", error)) << error;
  EXPECT_EQ(p.denoise, DenoiseMode::Depth);
  EXPECT_TRUE(setPipelineOption(p, "depth-step", "3.1e-3", error)) << error;
  EXPECT_FALSE(setPipelineOption(p, "depth-step", "-1", error));
  p.denoise = DenoiseMode::Mls;
  EXPECT_FALSE(validatePipelineOptions(p, false, error));
}

TEST(MeshingPipelineData, KinectFrameLatticePathEqualsTheVoteTablePath)
{
  const std::string path
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/office1_kinect_organized.pcd";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared data not found: " << path;
  Cloud::Ptr frame(new Cloud);
  CloudReadInfo info;
  ASSERT_TRUE(readCloud(path, *frame, info, true)) << info.error;
  ASSERT_GT(frame->height, 1u);
  expectLatticePathEqualsGeneric(frame, DenoiseMode::None);
  expectLatticePathEqualsGeneric(frame, DenoiseMode::Auto);
}

TEST(MeshingPipeline, WatertightClosesAPunchedSphere)
{
  // A sphere with a cap of points missing: the default keeps the hole; --watertight
  // (through the option table) closes it, the points first, patch faces scored 0.
  Cloud::Ptr sphere = test::evenSphere(3000);
  Cloud::Ptr punched(new Cloud);
  for (const auto& p : *sphere)
    if (p.z < 0.8f)
      punched->push_back(p);
  PipelineResult open, closed;
  ASSERT_TRUE(MeshingPipeline().run(inputOf(punched), open)) << open.error;
  ASSERT_GT(open.report.mesh.boundary_edges, 0u);
  EXPECT_FALSE(open.report.run.holes_filled);
  PipelineOptions o;
  std::string error;
  ASSERT_TRUE(setPipelineOption(o, "watertight", "", error)) << error;
  EXPECT_FALSE(setPipelineOption(o, "close-holes", "0", error));
  MeshingPipeline pipeline(o);
  EXPECT_EQ(pipeline.stageCount(inputOf(punched)),
            MeshingPipeline().stageCount(inputOf(punched)) + 1);
  ASSERT_TRUE(pipeline.run(inputOf(punched), closed)) << closed.error;
  expectReportMatches(closed);
  const HoleFillingReport& h = closed.report.run.holes;
  EXPECT_TRUE(closed.report.run.holes_filled);
  EXPECT_GE(h.holes_closed, 1u);
  EXPECT_EQ(h.holes_left, 0u);
  EXPECT_EQ(closed.report.mesh.boundary_edges, 0u);
  EXPECT_EQ(closed.report.mesh.faces_intersecting, 0u);
  EXPECT_EQ(closed.report.mesh.nonmanifold_edges, 0u);
  // Vertex i is point i; the patch vertices follow, on the unit sphere's neighbourhood.
  ASSERT_EQ(closed.kept_indices.size(), punched->size());
  ASSERT_EQ(closed.cloud->size(), punched->size() + h.added_vertices);
  for (std::size_t i = 0; i < punched->size(); ++i)
    ASSERT_EQ((*closed.cloud)[i].getVector3fMap(), (*punched)[i].getVector3fMap());
  for (std::size_t i = punched->size(); i < closed.cloud->size(); ++i) {
    EXPECT_NEAR((*closed.cloud)[i].getVector3fMap().norm(), 1.f, 0.05f);
    EXPECT_GT((*closed.cloud)[i].getNormalVector3fMap().z(), 0.5f);
  }
  ASSERT_EQ(closed.scores.size(), closed.triangles.size());
  ASSERT_LT(h.first_patch_face, closed.triangles.size());
  for (std::size_t f = h.first_patch_face; f < closed.triangles.size(); ++f)
    EXPECT_EQ(closed.scores[f], 0.f);
  EXPECT_NE(toJson(closed.report).find("\"holes_closed\""), std::string::npos);
  EXPECT_EQ(toJson(open.report).find("\"holes\""), std::string::npos);
}
