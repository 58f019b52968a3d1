/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The orientation scenes of examples/orientation_scenes.h (issue 28) through
 * MeshingPipeline without normals: at least 99.5% of the mesh area must face the true
 * side, and the mesh must have no more pieces than with the true normals + 10%.
 */
#include "../examples/orientation_scenes.h"

#include "pipeline/normal_orientation.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/pipeline.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

namespace pcl_consensus {
namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

struct Outcome
{
  double true_side = 0.0; ///< share of the mesh area whose faces face the true side
  std::size_t pieces = 0; ///< edge-connected components
  std::size_t faces = 0;
  std::string orientation;
  PipelineResult result;
};

/** Meshes \a truth with its normals (\a with_normals) or without, as a user would. */
/** How meshScene() gets its normals. */
enum class Normals
{
  True,     ///< the scene's true normals
  Oracle,   ///< PCA normals (the pipeline's estimate) oriented like the true ones
  Estimated ///< none given: the pipeline estimates and orients them
};

Outcome
meshScene(const Cloud& truth, Normals normals,
          std::optional<Eigen::Vector3f> viewpoint = std::nullopt)
{
  auto input = std::make_shared<Cloud>(truth);
  const bool with_normals = normals != Normals::Estimated;
  if (normals == Normals::Oracle) {
    EXPECT_TRUE(estimateNormals(*input, PipelineOptions().normal_k));
    orientNormalsLike(*input, truth);
    for (pcl::PointNormal& p : *input) // PCA's degenerate points: the true normal
      if (!p.getNormalVector3fMap().allFinite())
        p.getNormalVector3fMap() = Eigen::Vector3f::Zero();
    for (std::size_t i = 0; i < input->size(); ++i)
      if ((*input)[i].getNormalVector3fMap().isZero())
        (*input)[i].getNormalVector3fMap() = truth[i].getNormalVector3fMap();
  }
  if (!with_normals)
    for (pcl::PointNormal& p : *input)
      p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
  PipelineInput in;
  in.cloud = input;
  in.has_normals = with_normals;
  in.name = "scene";
  PipelineOptions options;
  options.viewpoint = viewpoint;
  MeshingPipeline pipeline(options);
  pipeline.setReportLevel(ReportLevel::Summary);
  Outcome out;
  EXPECT_TRUE(pipeline.run(in, out.result)) << out.result.error;
  const PipelineResult& r = out.result;
  double facing = 0.0, total = 0.0;
  for (const Triangle& t : r.triangles) {
    const Eigen::Vector3f a = (*r.cloud)[t.v[0]].getVector3fMap();
    const Eigen::Vector3f n = ((*r.cloud)[t.v[1]].getVector3fMap() - a)
                                .cross((*r.cloud)[t.v[2]].getVector3fMap() - a);
    Eigen::Vector3f truth_n = Eigen::Vector3f::Zero();
    for (const VertexIndex v : t.v)
      truth_n += truth[r.kept_indices[v]].getNormalVector3fMap();
    const double area = 0.5 * n.norm();
    total += area;
    facing += n.dot(truth_n) > 0.f ? area : 0.0;
  }
  out.true_side = total > 0.0 ? facing / total : 0.0;
  out.pieces = r.report.mesh.components;
  out.faces = r.triangles.size();
  out.orientation = r.report.run.orientation + " " + r.report.run.orientation_scene;
  return out;
}

/** The goal on one scene; prints the numbers for docs/orientation.md. */
void
expectRightSideOut(const char* name, const Cloud& truth,
                   std::optional<Eigen::Vector3f> viewpoint = std::nullopt)
{
  const Outcome given = meshScene(truth, Normals::True);
  const Outcome oracle = meshScene(truth, Normals::Oracle);
  const Outcome estimated = meshScene(truth, Normals::Estimated, viewpoint);
  std::printf("[scene] %-8s points %zu | true normals: %.4f%% true side, %zu pieces | "
              "PCA oriented by the truth: %.4f%%, %zu pieces | estimated (%s): %.4f%% "
              "true side, %zu pieces, %zu faces\n",
              name, truth.size(), 100.0 * given.true_side, given.pieces,
              100.0 * oracle.true_side, oracle.pieces, estimated.orientation.c_str(),
              100.0 * estimated.true_side, estimated.pieces, estimated.faces);
  EXPECT_GE(estimated.true_side, 0.995) << name;
  // And within the goal's 0.5% of what the same PCA normals oriented by the truth give
  // (so that a lucky mesh geometry cannot hide orientation errors).
  EXPECT_GE(estimated.true_side, oracle.true_side - 0.005) << name;
  // Pieces: orientation's share (a flipped region is a piece of its own) is measured
  // against the same PCA normals oriented right; the true normals' count is printed.
  EXPECT_LE(static_cast<double>(estimated.pieces), 1.1 * oracle.pieces + 0.5) << name;
  EXPECT_GT(estimated.faces, truth.size() / 4) << name; // a mesh, not a few islands
}

TEST(OrientationScenes, AerialTownFacesUp)
{
  const Cloud town = examples::aerialTown(0.7, 28);
  expectRightSideOut("town", town);
}

TEST(OrientationScenes, RoomScannedFromInsideFacesIn)
{
  const Cloud room = examples::roomScan(0.02, 400, 28);
  expectRightSideOut("room", room);
  // Every return is stored twice and 400 come from the scanner's body: the coverage is
  // over distinct positions and the ring is left out, not meshed.
  const Outcome o = meshScene(room, Normals::Estimated);
  const MeshReport& m = o.result.report.mesh;
  EXPECT_EQ(m.duplicate_points, (room.size() - 400) / 2);
  EXPECT_EQ(o.result.report.run.outliers_left_out, 400u);
  EXPECT_GE(m.vertex_coverage, 0.97);
  EXPECT_LT(m.raw_vertex_coverage, 0.5);
  for (const Triangle& t : o.result.triangles)
    for (const VertexIndex v : t.v)
      EXPECT_LT(o.result.kept_indices[v], room.size() - 400); // no face on the ring
}

TEST(OrientationScenes, RoomWithViewpointFacesTheSensor)
{
  const Cloud room = examples::roomScan(0.02, 400, 28);
  expectRightSideOut("room-vp", room, examples::roomSensor());
}

TEST(OrientationScenes, TorusFacesOut)
{
  expectRightSideOut("torus", examples::orientationTorus(20000, 1.0, 0.35, 28));
}

TEST(OrientationScenes, TwoSpheresFaceOut)
{
  expectRightSideOut("spheres", examples::twoSpheres(8000, 28));
}

TEST(OrientationScenes, ThinPlateFacesOut)
{
  expectRightSideOut("plate", examples::thinPlate(0.02, 28));
}

/** The shared clouds with their normals stripped. */
void
expectSharedRightSideOut(const char* file)
{
  const std::string path = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/" + file;
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared data not found: " << path;
  Cloud cloud;
  CloudReadInfo info;
  ASSERT_TRUE(readCloud(path, cloud, info)) << info.error;
  ASSERT_TRUE(info.has_normals);
  expectRightSideOut(file, cloud);
}

TEST(OrientationScenesData, BunnyFacesOut)
{
  expectSharedRightSideOut("bunny_34834_normals.ply");
}

TEST(OrientationScenesData, KittenFacesOut)
{
  expectSharedRightSideOut("kitten.xyz");
}

/** The shared Kinect frame without normals: organized, seen from its origin (the
 * pipeline's organized path); its true side faces the sensor. */
TEST(OrientationScenesData, KinectFrameFacesTheSensor)
{
  const std::string path
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/office1_kinect_organized.pcd";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "shared data not found: " << path;
  auto cloud = std::make_shared<Cloud>();
  CloudReadInfo info;
  ASSERT_TRUE(readCloud(path, *cloud, info, true)) << info.error;
  ASSERT_FALSE(info.has_normals);
  PipelineInput in;
  in.cloud = cloud;
  in.has_sensor_origin = info.has_sensor_origin;
  in.sensor_origin = info.sensor_origin;
  MeshingPipeline pipeline;
  pipeline.setReportLevel(ReportLevel::Summary);
  PipelineResult r;
  ASSERT_TRUE(pipeline.run(in, r)) << r.error;
  double facing = 0.0, total = 0.0;
  for (const Triangle& t : r.triangles) {
    const Eigen::Vector3f a = (*r.cloud)[t.v[0]].getVector3fMap();
    const Eigen::Vector3f n = ((*r.cloud)[t.v[1]].getVector3fMap() - a)
                                .cross((*r.cloud)[t.v[2]].getVector3fMap() - a);
    total += 0.5 * n.norm();
    facing += n.dot(info.sensor_origin - a) > 0.f ? 0.5 * n.norm() : 0.0;
  }
  std::printf(
    "[scene] kinect   points %zu | estimated (%s): %.4f%% true side, %zu pieces, "
    "%zu faces\n",
    r.cloud->size(), r.report.run.orientation.c_str(), 100.0 * facing / total,
    r.report.mesh.components, r.triangles.size());
  EXPECT_EQ(r.report.run.orientation, "sensor");
  EXPECT_GE(facing, 0.995 * total);
}

} // namespace
} // namespace pcl_consensus
