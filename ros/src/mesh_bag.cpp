/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/cloud_mesher.h>
#include <pcl_consensus_ros/mesh_bag.h>
#include <pcl_consensus_ros/mesh_messages.h>

#include <pcl_consensus/pipeline_options.h>

#include <pcl_msgs/PolygonMesh.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

namespace pcl_consensus_ros {
namespace {

const char* const kUsage
  = "usage: pcl_consensus_bag IN.bag OUT.bag --topic /cloud [options]\n"
    "   or: pcl_consensus_mesh --bag IN.bag --topic /cloud OUT.bag [options]\n"
    "Meshes every sensor_msgs/PointCloud2 on the topic into OUT.bag as\n"
    "pcl_msgs/PolygonMesh (same header stamps and bag times); no ROS master needed.\n"
    "  --topic T          the input topic (required)\n"
    "  --output-topic T   the mesh topic in OUT.bag (default T/mesh)\n"
    "  --max-points N     refuse clouds with more points (0 = no limit, default "
    "2000000)\n"
    "  --sensor-origin x,y,z  orient estimated normals toward it (default: the frame "
    "origin)\n"
    "  --progress         one line per cloud on stderr\n"
    "Pipeline options (as pcl_consensus_mesh):\n";

struct BagArgs
{
  std::string input, output, topic, output_topic;
  bool progress = false, help = false;
  NodeParameters params;
};

bool
parseArgs(int argc, char** argv, BagArgs& a, std::string& error)
{
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) {
        error = arg + " needs a value";
        return false;
      }
      out = argv[++i];
      return true;
    };
    if (arg == "--help" || arg == "-h")
      a.help = true;
    else if (arg == "--progress")
      a.progress = true;
    else if (arg == "--bag") {
      if (!value(a.input))
        return false;
    } else if (arg == "--topic") {
      if (!value(a.topic))
        return false;
    } else if (arg == "--output-topic") {
      if (!value(a.output_topic))
        return false;
    } else if (arg == "--max-points") {
      std::string v;
      if (!value(v))
        return false;
      char* end = nullptr;
      const unsigned long long n = std::strtoull(v.c_str(), &end, 10);
      if (v.empty() || *end || v[0] == '-') {
        error = "--max-points: expected an integer >= 0, got '" + v + "'";
        return false;
      }
      a.params.max_points = static_cast<std::size_t>(n);
    } else if (arg == "--sensor-origin") {
      std::string v;
      if (!value(v))
        return false;
      float xyz[3];
      char tail;
      if (std::sscanf(v.c_str(), "%f,%f,%f%c", &xyz[0], &xyz[1], &xyz[2], &tail) != 3) {
        error = "--sensor-origin: expected x,y,z, got '" + v + "'";
        return false;
      }
      a.params.sensor_origin = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
    } else if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      const pcl_consensus::PipelineOptionSpec* spec
        = pcl_consensus::findPipelineOption(arg.substr(2));
      if (!spec) {
        error = "unknown option " + arg;
        return false;
      }
      std::string v;
      if (*spec->value && !value(v))
        return false;
      if (!pcl_consensus::setPipelineOption(a.params.options, arg.substr(2), v, error,
                                            arg))
        return false;
    } else
      positional.push_back(arg);
  }
  if (a.help)
    return true;
  if (a.input.empty() && !positional.empty()) {
    a.input = positional.front();
    positional.erase(positional.begin());
  }
  if (a.input.empty() || positional.size() != 1) {
    error = "expected an input bag and one output bag";
    return false;
  }
  a.output = positional.front();
  if (a.topic.empty()) {
    error = "--topic is required";
    return false;
  }
  if (a.output_topic.empty())
    a.output_topic = (a.topic.back() == '/' ? a.topic : a.topic + "/") + "mesh";
  return pcl_consensus::validatePipelineOptions(a.params.options, false, error);
}

} // namespace

int
runMeshBag(int argc, char** argv)
{
  BagArgs a;
  std::string error;
  if (!parseArgs(argc, argv, a, error)) {
    std::fprintf(stderr, "pcl_consensus_bag: %s (see --help)\n", error.c_str());
    return 2;
  }
  if (a.help) {
    std::fputs(kUsage, stdout);
    std::fputs(pcl_consensus::pipelineOptionsUsage().c_str(), stdout);
    return 0;
  }
  try {
    rosbag::Bag in;
    in.open(a.input, rosbag::bagmode::Read);
    rosbag::View view(in, rosbag::TopicQuery(std::vector<std::string>{a.topic}));
    const std::size_t total = view.size();
    if (total == 0) {
      std::fprintf(stderr, "pcl_consensus_bag: %s: no message on %s\n", a.input.c_str(),
                   a.topic.c_str());
      return 3;
    }
    rosbag::Bag out;
    out.open(a.output, rosbag::bagmode::Write);
    std::size_t index = 0, meshed = 0, failed = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const rosbag::MessageInstance& m : view) {
      ++index;
      sensor_msgs::PointCloud2ConstPtr cloud = m.instantiate<sensor_msgs::PointCloud2>();
      if (!cloud) {
        std::fprintf(stderr,
                     "pcl_consensus_bag: message %zu on %s is a %s, not a "
                     "sensor_msgs/PointCloud2 (skipped)\n",
                     index, a.topic.c_str(), m.getDataType().c_str());
        ++failed;
        continue;
      }
      const std::string name = a.topic + " #" + std::to_string(index);
      CloudMeshing meshing = meshPointCloud2(*cloud, a.params, name);
      if (meshing.status != "ok") {
        std::fprintf(stderr, "pcl_consensus_bag: %s\n", meshing.error.c_str());
        ++failed;
        continue;
      }
      pcl_msgs::PolygonMesh mesh;
      toPolygonMesh(meshing.result, cloud->header, mesh);
      out.write(a.output_topic, m.getTime(), mesh);
      ++meshed;
      if (a.progress)
        std::fprintf(
          stderr,
          "pcl_consensus_bag: [%zu/%zu] stamp %u.%09u: %zu faces "
          "(%.2f s elapsed)\n",
          index, total, cloud->header.stamp.sec, cloud->header.stamp.nsec,
          meshing.result.triangles.size(),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count());
    }
    out.close();
    in.close();
    if (a.progress || failed)
      std::fprintf(stderr, "pcl_consensus_bag: %zu of %zu clouds meshed into %s (%s)\n",
                   meshed, total, a.output.c_str(), a.output_topic.c_str());
    return failed ? 4 : 0;
  } catch (const std::exception& e) { // rosbag::BagException and bad_alloc
    std::fprintf(stderr, "pcl_consensus_bag: %s\n", e.what());
    return 3;
  }
}

} // namespace pcl_consensus_ros
