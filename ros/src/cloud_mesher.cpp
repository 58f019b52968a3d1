/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/cloud_mesher.h>
#include <pcl_consensus_ros/point_cloud2.h>

#include <omp.h>

#include <cstdio>
#include <limits>
#include <new>

namespace pcl_consensus_ros {

CloudMeshing
meshPointCloud2(const sensor_msgs::PointCloud2& msg, const NodeParameters& params,
                const std::string& name, const pcl_consensus::ProgressCallback& progress)
{
  CloudMeshing out;
  // Refused before anything is allocated for it (the conversion copies every point).
  const std::uint64_t points = std::uint64_t(msg.width) * msg.height;
  if (params.max_points != 0 && points > params.max_points
      && points <= std::numeric_limits<std::uint32_t>::max()) { // else: "overflows" below
    out.status = "too_many_points";
    out.error = name + ": " + std::to_string(points) + " points, more than ~max_points = "
                + std::to_string(params.max_points) + " (not meshed)";
    return out;
  }
  pcl_consensus::PipelineInput input;
  std::string error;
  if (!fromPointCloud2(msg, 0, params.sensor_origin ? &*params.sensor_origin : nullptr,
                       input, error)) {
    out.status = "invalid_message";
    out.error = name + ": " + error;
    return out;
  }
  input.name = name;
  if (params.options.threads > 0)
    omp_set_num_threads(static_cast<int>(params.options.threads));
  try {
    pcl_consensus::MeshingPipeline pipeline(params.options);
    pipeline.setProgressCallback(progress);
    pipeline.setReportLevel(params.report);
    if (!pipeline.run(input, out.result)) {
      switch (out.result.status) {
        case pcl_consensus::PipelineStatus::InvalidOptions:
          out.status = "invalid_options";
          break;
        case pcl_consensus::PipelineStatus::InvalidInput:
          out.status = "invalid_input";
          break;
        default:
          out.status = "no_mesh";
      }
      out.error = out.result.error;
    }
  } catch (const std::bad_alloc&) { // the pipeline reports it; this is the last guard
    out.status = "no_mesh";
    out.error = name + ": out of memory";
  }
  return out;
}

std::string
jsonString(const std::string& text)
{
  std::string s = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      s += '\\';
      s += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      s += buf;
    } else
      s += c;
  }
  return s + "\"";
}

std::string
reportJson(const CloudMeshing& meshing, const std::string& ros_fields)
{
  std::string head;
  if (meshing.status == "ok") {
    head = pcl_consensus::toJson(meshing.result.report, 2);
    // toJson writes one object: reopen it to append our keys.
    const std::size_t close = head.rfind('}');
    head.erase(close);
    while (!head.empty() && (head.back() == '\n' || head.back() == ' '))
      head.pop_back();
  } else
    head = "{\n  \"error\": " + jsonString(meshing.error);
  return head + ",\n  \"status\": " + jsonString(meshing.status) + ",\n  \"ros\": {"
         + ros_fields + "}\n}\n";
}

} // namespace pcl_consensus_ros
