/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * bench_node_stream: plays a depth stream to a running pcl_consensus_mesh_node
 * (/mesher/input) at a fixed rate and reports what came back on /mesher/report: meshed
 * frames per second, latency (publish to report), the node's own mesh_seconds and the
 * frames it dropped as stale (latest wins). Not a test: it asserts nothing. Run it
 * through node_rate.py, which starts the master and the node.
 *
 *   bench_node_stream FRAME.pcd [--hz 30] [--seconds 20]
 *
 * The frame (an organized PCD, NaN pixels kept) is sent as x y z float32 with a new
 * stamp each time, as a depth camera driver publishes its points.
 */
#include <pcl_consensus/cloud_io.h>

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

double
jsonNumber(const std::string& json, const std::string& key)
{
  const std::size_t at = json.find("\"" + key + "\": ");
  if (at == std::string::npos)
    return -1;
  return std::atof(json.c_str() + at + key.size() + 4);
}

double
percentile(std::vector<double> v, double p)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

} // namespace

int
main(int argc, char** argv)
{
  ros::init(argc, argv, "pcl_consensus_stream_bench", ros::init_options::AnonymousName);
  std::string path;
  double hz = 30.0, seconds = 20.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--hz" && i + 1 < argc)
      hz = std::atof(argv[++i]);
    else if (a == "--seconds" && i + 1 < argc)
      seconds = std::atof(argv[++i]);
    else
      path = a;
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  pcl_consensus::CloudReadInfo info;
  if (path.empty() || !pcl_consensus::readCloud(path, cloud, info, true)) {
    std::fprintf(stderr,
                 "usage: bench_node_stream FRAME.pcd [--hz 30] [--seconds 20] "
                 "(%s)\n",
                 info.error.c_str());
    return 1;
  }
  if (!ros::master::check()) {
    std::fprintf(stderr, "no ROS master (run through node_rate.py)\n");
    return 1;
  }
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::mutex mutex;
  std::map<std::uint64_t, std::chrono::steady_clock::time_point> sent;
  std::vector<double> latency, mesh_seconds;
  double dropped = 0, meshed = 0, refused = 0;
  std::size_t reports = 0;
  std::chrono::steady_clock::time_point first_report, last_report;
  ros::Subscriber sub = nh.subscribe<std_msgs::String>(
    "/mesher/report", 100, [&](const std_msgs::String::ConstPtr& m) {
      const auto now = std::chrono::steady_clock::now();
      std::lock_guard<std::mutex> l(mutex);
      const auto seq
        = static_cast<std::uint64_t>(jsonNumber(m->data, "stamp") * 1000.0 + 0.5);
      const auto it = sent.find(seq);
      if (it != sent.end())
        latency.push_back(std::chrono::duration<double>(now - it->second).count());
      mesh_seconds.push_back(jsonNumber(m->data, "mesh_seconds"));
      dropped = jsonNumber(m->data, "dropped_stale");
      meshed = jsonNumber(m->data, "meshed");
      refused = jsonNumber(m->data, "refused");
      if (reports++ == 0)
        first_report = now;
      last_report = now;
    });
  ros::Publisher pub = nh.advertise<sensor_msgs::PointCloud2>("/mesher/input", 2);
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < wait_end
         && (pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  if (pub.getNumSubscribers() == 0) {
    std::fprintf(stderr, "the node never subscribed /mesher/input\n");
    return 1;
  }
  // One message, x y z float32 + padding (16 bytes a point), restamped per frame.
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = "camera";
  const char* names[] = {"x", "y", "z"};
  for (std::uint32_t i = 0; i < 3; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    msg.fields.push_back(f);
  }
  msg.point_step = 16;
  msg.width = cloud.width;
  msg.height = cloud.height;
  msg.row_step = msg.point_step * msg.width;
  msg.is_dense = false;
  msg.data.assign(std::size_t(msg.row_step) * msg.height, 0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float v[3] = {cloud[i].x, cloud[i].y, cloud[i].z};
    std::memcpy(msg.data.data() + i * msg.point_step, v, sizeof(v));
  }
  const auto period = std::chrono::duration<double>(1.0 / hz);
  const auto start = std::chrono::steady_clock::now();
  std::size_t frames = 0;
  for (auto next = start;
       std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds);
       ++frames) {
    std::this_thread::sleep_until(next);
    msg.header.seq = static_cast<std::uint32_t>(frames);
    msg.header.stamp = ros::Time(1000 + static_cast<std::uint32_t>(frames / 1000),
                                 static_cast<std::uint32_t>(frames % 1000) * 1000000u);
    {
      std::lock_guard<std::mutex> l(mutex);
      sent[1000000 + frames] = std::chrono::steady_clock::now();
    }
    pub.publish(msg);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
  }
  const double played
    = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::this_thread::sleep_for(std::chrono::seconds(3)); // the last frame's report
  std::lock_guard<std::mutex> l(mutex);
  const double span
    = reports > 1 ? std::chrono::duration<double>(last_report - first_report).count()
                  : 0.0;
  std::printf("| stream | frames sent | reports | meshed Hz | latency median / p95 s | "
              "mesh_seconds median / p95 | dropped stale | refused |\n"
              "|---|---|---|---|---|---|---|---|\n");
  std::printf(
    "| %.0f Hz for %.1f s | %zu | %zu | %.2f | %.3f / %.3f | %.3f / %.3f | %.0f "
    "| %.0f |\n",
    hz, played, frames, reports, span > 0 ? (reports - 1) / span : 0.0,
    percentile(latency, 0.5), percentile(latency, 0.95), percentile(mesh_seconds, 0.5),
    percentile(mesh_seconds, 0.95), dropped, refused);
  std::printf("(meshed %.0f of %zu frames: %.0f%%)\n", meshed, frames,
              frames ? 100.0 * meshed / static_cast<double>(frames) : 0.0);
  spinner.stop();
  ros::shutdown();
  return 0;
}
