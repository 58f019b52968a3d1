/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * PointCloud2 -> PipelineInput and PipelineResult -> messages, without a master: every
 * field layout, organized clouds with NaNs, index preservation, every bad message.
 */
#include <pcl_consensus_ros/cloud_mesher.h>
#include <pcl_consensus_ros/latest_cloud_worker.h>
#include <pcl_consensus_ros/mesh_messages.h>
#include <pcl_consensus_ros/point_cloud2.h>

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mesh_report.h>

#include "cloud_generators.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

using pcl_consensus::PipelineInput;
using sensor_msgs::PointCloud2;
using sensor_msgs::PointField;

namespace {

struct Field
{
  const char* name;
  std::uint32_t offset;
  std::uint8_t datatype;
};

void
writeValue(std::uint8_t* p, std::uint8_t datatype, double v)
{
  switch (datatype) {
    case PointField::FLOAT32: {
      const float f = static_cast<float>(v);
      std::memcpy(p, &f, 4);
      break;
    }
    case PointField::FLOAT64:
      std::memcpy(p, &v, 8);
      break;
    case PointField::INT16: {
      const auto i = static_cast<std::int16_t>(v);
      std::memcpy(p, &i, 2);
      break;
    }
    case PointField::UINT8: {
      const auto i = static_cast<std::uint8_t>(v);
      std::memcpy(p, &i, 1);
      break;
    }
    default:
      FAIL() << "test writer: datatype " << int(datatype);
  }
}

/** \a cloud encoded with \a fields (names x y z normal_x normal_y normal_z rgb), each
 * point \a point_step bytes, each row padded by \a row_pad bytes. */
PointCloud2
encode(const pcl::PointCloud<pcl::PointNormal>& cloud, const std::vector<Field>& fields,
       std::uint32_t point_step, std::uint32_t width, std::uint32_t height,
       std::uint32_t row_pad = 0)
{
  PointCloud2 msg;
  msg.header.frame_id = "sensor";
  msg.header.stamp = ros::Time(12, 345);
  msg.width = width;
  msg.height = height;
  msg.point_step = point_step;
  msg.row_step = point_step * width + row_pad;
  msg.is_bigendian = false;
  msg.is_dense = false;
  for (const Field& f : fields) {
    PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = 1;
    msg.fields.push_back(pf);
  }
  msg.data.assign(std::size_t(msg.row_step) * height, 0xAB); // padding is garbage
  for (std::uint32_t r = 0; r < height; ++r)
    for (std::uint32_t c = 0; c < width; ++c) {
      const pcl::PointNormal& p = cloud[std::size_t(r) * width + c];
      std::uint8_t* out
        = msg.data.data() + std::size_t(r) * msg.row_step + c * point_step;
      for (const Field& f : fields) {
        const std::string n = f.name;
        const double v = n == "x"          ? p.x
                         : n == "y"        ? p.y
                         : n == "z"        ? p.z
                         : n == "normal_x" ? p.normal_x
                         : n == "normal_y" ? p.normal_y
                         : n == "normal_z" ? p.normal_z
                                           : 7.0; // rgb, intensity: any value
        writeValue(out + f.offset, f.datatype, v);
      }
    }
  return msg;
}

pcl::PointCloud<pcl::PointNormal>::Ptr
sphere()
{
  return pcl_consensus::test::evenSphere(400, 1.f, 0.2f, 7);
}

PointCloud2
packedXyz(const pcl::PointCloud<pcl::PointNormal>& c)
{
  return encode(c, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}}, 12,
                static_cast<std::uint32_t>(c.size()), 1);
}

void
expectSamePoints(const pcl::PointCloud<pcl::PointNormal>& a,
                 const pcl::PointCloud<pcl::PointNormal>& b, bool normals)
{
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].x, b[i].x) << i;
    ASSERT_EQ(a[i].y, b[i].y) << i;
    ASSERT_EQ(a[i].z, b[i].z) << i;
    if (normals) {
      ASSERT_EQ(a[i].normal_x, b[i].normal_x) << i;
      ASSERT_EQ(a[i].normal_z, b[i].normal_z) << i;
    }
  }
}

} // namespace

TEST(RosPointCloud2, Float32XyzPacked)
{
  const auto c = sphere();
  PipelineInput in;
  std::string error;
  ASSERT_TRUE(pcl_consensus_ros::fromPointCloud2(packedXyz(*c), 0, nullptr, in, error))
    << error;
  EXPECT_FALSE(in.has_normals);
  EXPECT_TRUE(in.has_sensor_origin);
  EXPECT_EQ(in.sensor_origin, Eigen::Vector3f::Zero());
  expectSamePoints(*in.cloud, *c, false);
  EXPECT_TRUE(std::isnan(in.cloud->front().normal_x));
}

TEST(RosPointCloud2, Float64XyzWithNormalsShuffledAndPadded)
{
  const auto c = sphere();
  // normals first, xyz as float64 after a gap, 8 bytes of padding at the end
  const PointCloud2 msg = encode(*c,
                                 {{"normal_x", 0, 7},
                                  {"normal_y", 4, 7},
                                  {"normal_z", 8, 7},
                                  {"x", 16, 8},
                                  {"y", 24, 8},
                                  {"z", 32, 8}},
                                 48, static_cast<std::uint32_t>(c->size()), 1);
  PipelineInput in;
  std::string error;
  const Eigen::Vector3f origin(1, 2, 3);
  ASSERT_TRUE(pcl_consensus_ros::fromPointCloud2(msg, 0, &origin, in, error)) << error;
  EXPECT_TRUE(in.has_normals);
  EXPECT_EQ(in.sensor_origin, origin);
  expectSamePoints(*in.cloud, *c, true);
}

TEST(RosPointCloud2, XyzRgbLikePclAndRowPadding)
{
  const auto c = sphere();
  // pcl::PointXYZRGB's layout: x y z, 4 bytes pad, rgb at 16, point_step 32; and a
  // 2x200 organized image with 5 bytes of padding per row
  const PointCloud2 msg
    = encode(*c, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"rgb", 16, 7}}, 32, 200, 2, 5);
  PipelineInput in;
  std::string error;
  ASSERT_TRUE(pcl_consensus_ros::fromPointCloud2(msg, 0, nullptr, in, error)) << error;
  EXPECT_EQ(in.cloud->width, 200u);
  EXPECT_EQ(in.cloud->height, 2u);
  expectSamePoints(*in.cloud, *c, false);
}

TEST(RosPointCloud2, IntegerCoordinates)
{
  pcl::PointCloud<pcl::PointNormal> c;
  for (int i = 0; i < 10; ++i)
    c.push_back(pcl_consensus::test::makePoint(float(i), float(i * i), -3.f, 0, 0, 1));
  const PointCloud2 msg
    = encode(c, {{"x", 0, 3}, {"y", 2, 3}, {"z", 4, 3}, {"i", 6, 2}}, 8, 10, 1);
  PipelineInput in;
  std::string error;
  ASSERT_TRUE(pcl_consensus_ros::fromPointCloud2(msg, 0, nullptr, in, error)) << error;
  expectSamePoints(*in.cloud, c, false);
}

/** Organized frame with NaN pixels: the pipeline's vertex i is the i-th finite point. */
TEST(RosPointCloud2, OrganizedWithNansKeepsIndexOrder)
{
  const auto patch = pcl_consensus::test::openPatch(1.f, 0.05f, 0.05f, 0.3f, 3);
  const auto w = static_cast<std::uint32_t>(std::sqrt(double(patch->size())));
  ASSERT_EQ(std::size_t(w) * w, patch->size());
  pcl::PointCloud<pcl::PointNormal> c = *patch;
  std::vector<std::uint32_t> finite;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i % 7 == 3 || (i / w) == 5) { // scattered pixels and a whole row invalid
      c[i].x = c[i].y = c[i].z = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    finite.push_back(static_cast<std::uint32_t>(i));
  }
  PointCloud2 msg = encode(c, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}}, 16, w, w);
  pcl_consensus_ros::NodeParameters params;
  params.sensor_origin = Eigen::Vector3f(0.5f, 0.5f, 3.f); // above the patch
  std::string error;
  ASSERT_TRUE(pcl_consensus::setPipelineOption(params.options, "method", "bpa", error));
  const pcl_consensus_ros::CloudMeshing m
    = pcl_consensus_ros::meshPointCloud2(msg, params, "/test");
  ASSERT_EQ(m.status, "ok") << m.error;
  ASSERT_EQ(m.result.kept_indices, finite);
  ASSERT_EQ(m.result.cloud->size(), finite.size());
  for (std::size_t i = 0; i < finite.size(); ++i) {
    EXPECT_EQ((*m.result.cloud)[i].x, c[finite[i]].x);
    EXPECT_EQ((*m.result.cloud)[i].y, c[finite[i]].y);
  }
  ASSERT_FALSE(m.result.triangles.empty());
  // normals estimated toward the sensor above: they point up
  std::size_t up = 0;
  for (const auto& p : *m.result.cloud)
    up += p.normal_z > 0.f;
  EXPECT_EQ(up, m.result.cloud->size());
  EXPECT_EQ(m.result.report.mesh.nonmanifold_edges, 0u);
  EXPECT_EQ(m.result.report.run.dropped_non_finite, c.size() - finite.size());
}

namespace {

/** fromPointCloud2 refuses \a msg with an error containing \a what. */
void
expectRefused(const PointCloud2& msg, const std::string& what, std::size_t max_points = 0)
{
  PipelineInput in;
  std::string error;
  EXPECT_FALSE(pcl_consensus_ros::fromPointCloud2(msg, max_points, nullptr, in, error));
  EXPECT_NE(error.find(what), std::string::npos) << "error: " << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_FALSE(in.cloud);
}

} // namespace

TEST(RosPointCloud2, BadMessages)
{
  const auto c = sphere();
  const PointCloud2 good = packedXyz(*c);
  {
    PointCloud2 m = good;
    m.fields.erase(m.fields.begin() + 1); // no y
    expectRefused(m, "no 'y' field");
  }
  {
    PointCloud2 m = good;
    m.fields[2].datatype = 9;
    expectRefused(m, "field 'z' has unknown datatype 9");
  }
  {
    PointCloud2 m = good;
    m.fields[0].datatype = 0;
    expectRefused(m, "unknown datatype 0");
  }
  {
    PointCloud2 m = good;
    m.point_step = 8; // z at 8..12 does not fit
    m.row_step = 8 * m.width;
    m.data.resize(m.row_step);
    expectRefused(m, "does not fit in point_step 8");
  }
  {
    PointCloud2 m = good;
    m.fields[1].count = 3; // y spans 4..16 > 12
    expectRefused(m, "field 'y'");
  }
  {
    PointCloud2 m = good;
    m.data.pop_back();
    expectRefused(m, "row_step × height");
  }
  {
    PointCloud2 m = good;
    m.row_step -= 1;
    expectRefused(m, "row_step");
  }
  {
    PointCloud2 m = good;
    m.width = 0xFFFFFFFFu;
    m.height = 0xFFFFFFFFu;
    m.row_step = 0xFFFFFFFFu;
    expectRefused(m, "overflows");
  }
  {
    PointCloud2 m = good;
    m.is_bigendian = true;
    expectRefused(m, "big-endian");
  }
  {
    pcl::PointCloud<pcl::PointNormal> nan = *c;
    for (auto& p : nan)
      p.x = std::numeric_limits<float>::quiet_NaN();
    expectRefused(packedXyz(nan), "all 400 points are NaN");
    nan[5].x = nan[9].x = 0.f;
    expectRefused(packedXyz(nan), "only 2 of 400 points are finite");
    nan[5].y = std::numeric_limits<float>::infinity();
    expectRefused(packedXyz(nan), "only 1 of 400");
  }
  for (std::uint32_t n = 0; n < 3; ++n) {
    pcl::PointCloud<pcl::PointNormal> few;
    few.insert(few.end(), c->begin(), c->begin() + n);
    expectRefused(packedXyz(few), "has " + std::to_string(n) + " points (3 needed)");
  }
  {
    PointCloud2 m = good;
    m.fields.clear();
    expectRefused(m, "no 'x' field");
  }
  expectRefused(good, "more than ~max_points = 399", 399);
}

TEST(RosPointCloud2, MaxPointsRefusedByMesher)
{
  const auto c = sphere();
  pcl_consensus_ros::NodeParameters params;
  params.max_points = 100;
  const auto m = pcl_consensus_ros::meshPointCloud2(packedXyz(*c), params, "/in");
  EXPECT_EQ(m.status, "too_many_points");
  EXPECT_NE(m.error.find("/in: 400 points, more than ~max_points = 100"),
            std::string::npos)
    << m.error;
  const std::string json = pcl_consensus_ros::reportJson(m, "\"received\": 1");
  EXPECT_NE(json.find("\"status\": \"too_many_points\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"ros\": {\"received\": 1}"), std::string::npos) << json;
}

TEST(RosMeshMessages, LosslessAndConsistent)
{
  const auto c = sphere();
  PointCloud2 msg = encode(*c,
                           {{"x", 0, 7},
                            {"y", 4, 7},
                            {"z", 8, 7},
                            {"normal_x", 12, 7},
                            {"normal_y", 16, 7},
                            {"normal_z", 20, 7}},
                           24, static_cast<std::uint32_t>(c->size()), 1);
  pcl_consensus_ros::NodeParameters params; // the pipeline's defaults
  const auto m = pcl_consensus_ros::meshPointCloud2(msg, params, "/in");
  ASSERT_EQ(m.status, "ok") << m.error;
  const auto& r = m.result;
  ASSERT_FALSE(r.triangles.empty());

  pcl_msgs::PolygonMesh mesh;
  pcl_consensus_ros::toPolygonMesh(r, msg.header, mesh);
  EXPECT_EQ(mesh.header.stamp, msg.header.stamp);
  EXPECT_EQ(mesh.cloud.header.frame_id, "sensor");
  // read back through our own reader: the same floats, and the index field
  PipelineInput back;
  std::string error;
  ASSERT_TRUE(pcl_consensus_ros::fromPointCloud2(mesh.cloud, 0, nullptr, back, error))
    << error;
  ASSERT_TRUE(back.has_normals);
  expectSamePoints(*back.cloud, *r.cloud, true);
  for (std::size_t i = 0; i < r.kept_indices.size(); ++i) {
    std::uint32_t index;
    std::memcpy(&index, mesh.cloud.data.data() + i * mesh.cloud.point_step + 24, 4);
    ASSERT_EQ(index, r.kept_indices[i]);
  }
  ASSERT_EQ(mesh.polygons.size(), r.triangles.size());
  for (std::size_t f = 0; f < r.triangles.size(); ++f)
    ASSERT_EQ(
      mesh.polygons[f].vertices,
      std::vector<std::uint32_t>(r.triangles[f].v.begin(), r.triangles[f].v.end()));

  shape_msgs::Mesh shape;
  pcl_consensus_ros::toShapeMesh(r, shape);
  ASSERT_EQ(shape.vertices.size(), r.cloud->size());
  ASSERT_EQ(shape.triangles.size(), r.triangles.size());
  EXPECT_EQ(shape.triangles[3].vertex_indices[1], r.triangles[3].v[1]);
  EXPECT_EQ(float(shape.vertices[7].z), (*r.cloud)[7].z);

  visualization_msgs::Marker marker;
  pcl_consensus_ros::toMarker(r, msg.header, marker);
  EXPECT_EQ(marker.type, visualization_msgs::Marker::TRIANGLE_LIST);
  EXPECT_EQ(marker.header.frame_id, "sensor");
  ASSERT_EQ(marker.points.size(), 3 * r.triangles.size());
  ASSERT_EQ(marker.colors.size(), marker.points.size());
  EXPECT_EQ(float(marker.points[5].x), (*r.cloud)[r.triangles[1].v[2]].x);
  // colours follow the scores: the best-voted face is blue-most, as valueToColor says
  const auto best = std::max_element(r.scores.begin(), r.scores.end()) - r.scores.begin();
  unsigned char rgb[3];
  pcl_consensus::valueToColor(1.0f, rgb);
  EXPECT_FLOAT_EQ(marker.colors[3 * best].b, rgb[2] / 255.0f);

  const std::string json = pcl_consensus_ros::reportJson(m, "\"meshed\": 1");
  EXPECT_NE(json.find("\"status\": \"ok\""), std::string::npos);
  EXPECT_NE(json.find("\"faces\": " + std::to_string(r.triangles.size())),
            std::string::npos)
    << json;
}

TEST(RosLatestCloudWorker, LatestWinsAndDropsAreCounted)
{
  // The worker takes cloud 0 and blocks in it; clouds 1..19 arrive meanwhile: each
  // replaces the waiting one (18 drops), and cloud 19, the latest, is meshed next.
  std::atomic<bool> taken{false}, release{false};
  std::vector<std::uint32_t> seen;
  std::vector<std::uint64_t> dropped_seen;
  std::mutex seen_mutex;
  pcl_consensus_ros::LatestCloudWorker worker(
    [&](const sensor_msgs::PointCloud2ConstPtr& m, std::uint64_t dropped) {
      taken = true;
      while (!release)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::lock_guard<std::mutex> lock(seen_mutex);
      seen.push_back(m->header.seq);
      dropped_seen.push_back(dropped);
    });
  auto cloud = [](std::uint32_t seq) {
    sensor_msgs::PointCloud2Ptr m(new sensor_msgs::PointCloud2);
    m->header.seq = seq;
    return m;
  };
  worker.submit(cloud(0));
  for (int i = 0; i < 5000 && !taken; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(taken);
  for (std::uint32_t i = 1; i < 20; ++i)
    worker.submit(cloud(i)); // never waits for the busy worker
  EXPECT_EQ(worker.getDropped(), 18u);
  release = true;
  worker.waitIdle();
  std::lock_guard<std::mutex> lock(seen_mutex);
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0, 19}));
  EXPECT_EQ(dropped_seen, (std::vector<std::uint64_t>{0, 18}));
}
