/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The live test's client (run by ros_live.py, which starts rosmaster on a free loopback
 * port and pcl_consensus_mesh_node as /mesher with ~method bpa, and passes NODE_PID):
 * the shared Kinect frame and the bunny each come back on ~mesh, ~shape, ~marker and
 * ~report with the input's stamp, manifold and oriented; the bad-message battery gets a
 * report each and the node keeps serving; a burst of 20 clouds at 10 Hz is survived with
 * the drops counted and the node's memory flat.
 */
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mesh_report.h>

#include <pcl_msgs/PolygonMesh.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <shape_msgs/Mesh.h>
#include <std_msgs/String.h>
#include <visualization_msgs/Marker.h>

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

std::string
dataPath(const std::string& file)
{
  return std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/" + file;
}

int
nodePid()
{
  const char* pid = std::getenv("NODE_PID");
  return pid ? std::atoi(pid) : 0;
}

bool
nodeAlive()
{
  return nodePid() > 0 && ::kill(nodePid(), 0) == 0;
}

/** VmRSS of the node, bytes. */
std::size_t
nodeRss()
{
  std::ifstream status("/proc/" + std::to_string(nodePid()) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.compare(0, 6, "VmRSS:") == 0)
      return std::stoull(line.substr(6)) * 1024;
  return 0;
}

/** The number after "key": in a JSON text, -1 when absent. */
double
jsonNumber(const std::string& json, const std::string& key)
{
  const std::size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos)
    return -1;
  return std::atof(json.c_str() + at + key.size() + 4);
}

std::string
stampText(const ros::Time& t)
{
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%u.%09u", t.sec, t.nsec);
  return buf;
}

/** PointCloud2 of \a cloud: float32 x y z [normal_x y z] + 4 bytes padding, organized as
 * the cloud is. */
sensor_msgs::PointCloud2Ptr
toMsg(const Cloud& cloud, bool normals, const ros::Time& stamp)
{
  sensor_msgs::PointCloud2Ptr m(new sensor_msgs::PointCloud2);
  m->header.stamp = stamp;
  m->header.frame_id = "camera";
  const char* names[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  const std::uint32_t nf = normals ? 6 : 3;
  for (std::uint32_t i = 0; i < nf; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m->fields.push_back(f);
  }
  m->point_step = 4 * nf + 4;
  m->width = cloud.width;
  m->height = cloud.height;
  m->row_step = m->point_step * m->width;
  m->is_dense = cloud.is_dense;
  m->data.assign(std::size_t(m->row_step) * m->height, 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    const float v[6] = {p.x, p.y, p.z, p.normal_x, p.normal_y, p.normal_z};
    std::memcpy(m->data.data() + i * m->point_step, v, 4 * nf);
  }
  return m;
}

/** What the node published, by input stamp. */
class Collector
{
public:
  explicit Collector(ros::NodeHandle& nh)
  {
    subs_.push_back(nh.subscribe<pcl_msgs::PolygonMesh>(
      "/mesher/mesh", 10, [this](const pcl_msgs::PolygonMesh::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mutex_);
        meshes_[m->header.stamp] = m;
      }));
    subs_.push_back(nh.subscribe<shape_msgs::Mesh>(
      "/mesher/shape", 10, [this](const shape_msgs::Mesh::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mutex_);
        shapes_.push_back(m);
      }));
    subs_.push_back(nh.subscribe<visualization_msgs::Marker>(
      "/mesher/marker", 10, [this](const visualization_msgs::Marker::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mutex_);
        markers_[m->header.stamp] = m;
      }));
    subs_.push_back(nh.subscribe<std_msgs::String>(
      "/mesher/report", 100, [this](const std_msgs::String::ConstPtr& m) {
        std::lock_guard<std::mutex> l(mutex_);
        reports_.push_back(m->data);
      }));
  }

  bool waitFor(const std::function<bool()>& done, double seconds)
  {
    const auto end
      = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> l(mutex_);
        if (done())
          return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::lock_guard<std::mutex> l(mutex_);
    return done();
  }

  /** The report of the cloud stamped \a t ("" until it came). Call under waitFor. */
  std::string reportOf(const ros::Time& t) const
  {
    const std::string key = "\"stamp\": " + stampText(t);
    for (auto it = reports_.rbegin(); it != reports_.rend(); ++it)
      if (it->find(key) != std::string::npos)
        return *it;
    return "";
  }

  std::mutex mutex_;
  std::map<ros::Time, pcl_msgs::PolygonMesh::ConstPtr> meshes_;
  std::map<ros::Time, visualization_msgs::Marker::ConstPtr> markers_;
  std::vector<shape_msgs::Mesh::ConstPtr> shapes_;
  std::vector<std::string> reports_;

private:
  std::vector<ros::Subscriber> subs_;
};

ros::NodeHandle* g_nh = nullptr;
Collector* g_collector = nullptr;
ros::Publisher g_pub;

/** Publishes \a msg and waits for its report (and, when \a expect_mesh, its mesh on every
 * topic); returns the report. */
std::string
publishAndWait(const sensor_msgs::PointCloud2Ptr& msg, bool expect_mesh, double timeout)
{
  g_pub.publish(msg);
  const ros::Time t = msg->header.stamp;
  Collector& c = *g_collector;
  const bool got = c.waitFor(
    [&] {
      return !c.reportOf(t).empty()
             && (!expect_mesh || (c.meshes_.count(t) && c.markers_.count(t)));
    },
    timeout);
  EXPECT_TRUE(got) << "nothing back for stamp " << stampText(t) << " in " << timeout
                   << " s";
  std::lock_guard<std::mutex> l(c.mutex_);
  return c.reportOf(t);
}

/** Manifold, oriented, consistent with the input: checks of one mesh. */
void
checkMesh(const pcl_msgs::PolygonMesh& m, const sensor_msgs::PointCloud2& input,
          std::size_t finite_points, double min_agree)
{
  EXPECT_EQ(m.header.frame_id, input.header.frame_id);
  EXPECT_EQ(m.cloud.header.stamp, input.header.stamp);
  ASSERT_EQ(std::size_t(m.cloud.width) * m.cloud.height, finite_points);
  std::vector<Eigen::Vector3f> pos(finite_points), nrm(finite_points);
  for (std::size_t i = 0; i < finite_points; ++i) {
    float v[6];
    std::memcpy(v, m.cloud.data.data() + i * m.cloud.point_step, sizeof(v));
    pos[i] = Eigen::Vector3f(v[0], v[1], v[2]);
    nrm[i] = Eigen::Vector3f(v[3], v[4], v[5]);
  }
  pcl_consensus::Triangles tris;
  for (const auto& p : m.polygons) {
    ASSERT_EQ(p.vertices.size(), 3u);
    tris.emplace_back(p.vertices[0], p.vertices[1], p.vertices[2]);
  }
  pcl_consensus::MeshReport r;
  pcl_consensus::MeshReportOptions o;
  o.compute_intersections = false;
  ASSERT_TRUE(pcl_consensus::computeMeshReport(pos, &nrm, tris, r, o));
  EXPECT_GT(r.faces, 0u);
  EXPECT_EQ(r.nonmanifold_edges, 0u);
  EXPECT_EQ(r.nonmanifold_vertices, 0u);
  EXPECT_EQ(r.same_direction_halfedge_pairs, 0u) << "not consistently oriented";
  EXPECT_EQ(r.degenerate_faces, 0u);
  ASSERT_TRUE(r.has_normal_agreement);
  EXPECT_GE(r.faces_agree_with_normals, min_agree); // a fraction of the faces
}

} // namespace

TEST(RosLive, Bunny)
{
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  if (!pcl_consensus::readCloud(dataPath("bunny_34834_normals.ply"), cloud, info))
    GTEST_SKIP() << "shared data absent: " << dataPath("bunny_34834_normals.ply");
  auto msg = toMsg(cloud, true, ros::Time(1000, 1));
  const std::string report = publishAndWait(msg, true, 400);
  EXPECT_NE(report.find("\"status\": \"ok\""), std::string::npos) << report;
  std::lock_guard<std::mutex> l(g_collector->mutex_);
  ASSERT_TRUE(g_collector->meshes_.count(msg->header.stamp));
  const auto& mesh = *g_collector->meshes_[msg->header.stamp];
  checkMesh(mesh, *msg, cloud.size(), 0.99);
  const auto& marker = *g_collector->markers_[msg->header.stamp];
  EXPECT_EQ(marker.points.size(), 3 * mesh.polygons.size());
  ASSERT_FALSE(g_collector->shapes_.empty());
  EXPECT_EQ(g_collector->shapes_.back()->triangles.size(), mesh.polygons.size());
}

TEST(RosLive, KinectFrameOrganizedWithNans)
{
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  const std::string path = dataPath("office1_kinect_organized.pcd");
  if (!pcl_consensus::readCloud(path, cloud, info, true))
    GTEST_SKIP() << "shared data absent: " << path;
  ASSERT_EQ(cloud.height, 480u);
  std::size_t finite = 0;
  for (const auto& p : cloud)
    finite += std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
  auto msg = toMsg(cloud, false, ros::Time(1001, 2));
  const std::string report = publishAndWait(msg, true, 500);
  EXPECT_NE(report.find("\"status\": \"ok\""), std::string::npos) << report;
  EXPECT_EQ(jsonNumber(report, "dropped_non_finite"), double(cloud.size() - finite))
    << report;
  std::lock_guard<std::mutex> l(g_collector->mutex_);
  ASSERT_TRUE(g_collector->meshes_.count(msg->header.stamp));
  const auto& mesh = *g_collector->meshes_[msg->header.stamp];
  checkMesh(mesh, *msg, finite, 0.99);
  // estimated normals face the frame's origin (the camera)
  std::size_t facing = 0;
  for (std::size_t i = 0; i < finite; ++i) {
    float v[6];
    std::memcpy(v, mesh.cloud.data.data() + i * mesh.cloud.point_step, sizeof(v));
    facing += v[0] * v[3] + v[1] * v[4] + v[2] * v[5] < 0.f;
  }
  EXPECT_GE(double(facing), 0.99 * double(finite));
}

TEST(RosLive, BadMessagesGetAReportAndTheNodeKeepsServing)
{
  const Cloud sphere = [] {
    Cloud c;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < 800; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / 800.0, r = std::sqrt(1.0 - z * z);
      pcl::PointNormal p;
      p.x = float(r * std::cos(golden * i));
      p.y = float(r * std::sin(golden * i));
      p.z = float(z);
      p.normal_x = p.x;
      p.normal_y = p.y;
      p.normal_z = p.z;
      c.push_back(p);
    }
    return c;
  }();
  std::uint32_t sec = 2000;
  auto good = [&] { return toMsg(sphere, true, ros::Time(sec++, 0)); };
  std::vector<std::pair<std::string, sensor_msgs::PointCloud2Ptr>> bad;
  auto add = [&](const std::string& what,
                 const std::function<void(sensor_msgs::PointCloud2&)>& f) {
    auto m = good();
    f(*m);
    bad.emplace_back(what, m);
  };
  add("no 'z' field", [](auto& m) {
    m.fields.pop_back(), m.fields.pop_back(), m.fields.pop_back(), m.fields.pop_back();
  });
  add("unknown datatype 42", [](auto& m) { m.fields[1].datatype = 42; });
  add("does not fit in point_step 8", [](auto& m) { m.point_step = 8; });
  add("row_step × height", [](auto& m) { m.data.resize(m.data.size() - 3); });
  add("overflows", [](auto& m) { m.width = m.height = m.row_step = 0xFFFFFFFFu; });
  add("big-endian", [](auto& m) { m.is_bigendian = true; });
  add("are NaN", [](auto& m) {
    for (std::size_t i = 0; i < m.width; ++i) {
      const float nan = std::numeric_limits<float>::quiet_NaN();
      std::memcpy(m.data.data() + i * m.point_step, &nan, 4);
    }
  });
  for (std::uint32_t n = 0; n < 3; ++n)
    add("has " + std::to_string(n) + " points", [n](auto& m) {
      m.width = n;
      m.row_step = n * m.point_step;
      m.data.resize(m.row_step);
    });
  add("more than ~max_points", [&](auto& m) { // the node runs with ~max_points 400000
    m.width = 401000;
    m.row_step = m.width * m.point_step;
    m.data.assign(m.row_step, 0);
  });
  for (const auto& b : bad) {
    const std::string report = publishAndWait(b.second, false, 60);
    EXPECT_NE(report.find(b.first), std::string::npos) << b.first << ": " << report;
    EXPECT_EQ(report.find("\"status\": \"ok\""), std::string::npos) << report;
    std::lock_guard<std::mutex> l(g_collector->mutex_);
    EXPECT_FALSE(g_collector->meshes_.count(b.second->header.stamp)) << b.first;
  }
  ASSERT_TRUE(nodeAlive());
  auto after = good();
  const std::string report = publishAndWait(after, true, 120);
  EXPECT_NE(report.find("\"status\": \"ok\""), std::string::npos) << report;
  std::lock_guard<std::mutex> l(g_collector->mutex_);
  ASSERT_TRUE(g_collector->meshes_.count(after->header.stamp));
  checkMesh(*g_collector->meshes_[after->header.stamp], *after, sphere.size(), 0.99);
}

TEST(RosLive, BurstAt10HzDropsStaleCloudsWithFlatMemory)
{
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  if (!pcl_consensus::readCloud(dataPath("bunny_34834_normals.ply"), cloud, info))
    GTEST_SKIP() << "shared data absent";
  std::vector<std::size_t> rss;
  std::uint32_t sec = 3000;
  for (int round = 0; round < 2; ++round) {
    sensor_msgs::PointCloud2Ptr last;
    ros::Rate rate(10.0);
    for (int i = 0; i < 20; ++i) {
      last = toMsg(cloud, true, ros::Time(sec++, 0));
      g_pub.publish(last); // never waits: the node's callback only swaps a pointer
      rate.sleep();
    }
    // latest wins: the last cloud of the burst is meshed
    const bool got = g_collector->waitFor(
      [&] { return g_collector->meshes_.count(last->header.stamp) > 0; }, 400);
    ASSERT_TRUE(got) << "the burst's last cloud was not meshed";
    ASSERT_TRUE(nodeAlive());
    std::string report;
    g_collector->waitFor(
      [&] { return !(report = g_collector->reportOf(last->header.stamp)).empty(); }, 30);
    const double dropped = jsonNumber(report, "dropped_stale");
    const double received = jsonNumber(report, "received");
    const double meshed = jsonNumber(report, "meshed");
    const double refused = jsonNumber(report, "refused");
    EXPECT_GT(dropped, 0.0) << report;
    // every cloud received was meshed, refused or counted as dropped
    EXPECT_EQ(received, meshed + refused + dropped) << report;
    rss.push_back(nodeRss());
  }
  ASSERT_GT(rss[0], 0u);
  // memory flat: the second burst leaves the node no bigger than the first did (allowing
  // allocator slack of a quarter, far below the 20 clouds × 1.1 MB a queue would hold
  // on top of each meshing's working set)
  EXPECT_LT(double(rss[1]), 1.25 * double(rss[0])) << rss[0] << " -> " << rss[1];
  std::printf("node RSS after burst 1: %zu MB, after burst 2: %zu MB\n", rss[0] >> 20,
              rss[1] >> 20);
}

int
main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "pcl_consensus_live_test", ros::init_options::AnonymousName);
  if (!ros::master::check()) {
    std::fprintf(stderr, "no ROS master at %s (run through ros_live.py)\n",
                 ros::master::getURI().c_str());
    return 1;
  }
  ros::NodeHandle nh;
  g_nh = &nh;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  Collector collector(nh);
  g_collector = &collector;
  g_pub = nh.advertise<sensor_msgs::PointCloud2>("/mesher/input", 2);
  // wait for the node and our subscribers to connect
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < end && g_pub.getNumSubscribers() == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  if (g_pub.getNumSubscribers() == 0) {
    std::fprintf(stderr, "the node never subscribed /mesher/input\n");
    return 1;
  }
  const int rc = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return rc;
}
