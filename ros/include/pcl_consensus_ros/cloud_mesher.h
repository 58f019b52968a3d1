/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus_ros/parameters.h>

#include <pcl_consensus/pipeline.h>
#include <pcl_consensus/progress.h>

#include <sensor_msgs/PointCloud2.h>

#include <string>

namespace pcl_consensus_ros {

/** \brief One PointCloud2 meshed: what the node and the bag converter publish. */
struct CloudMeshing
{
  /** "ok", "invalid_message" (fromPointCloud2 refused it), "too_many_points",
   * "invalid_options", "invalid_input", "no_mesh" (the pipeline's statuses). */
  std::string status = "ok";
  std::string error; ///< one line when status != "ok"
  pcl_consensus::PipelineResult result;
};

/** \brief fromPointCloud2() then MeshingPipeline::run() with \a params — no meshing logic
 * of its own. \a name names the input in errors and the report (a topic). The OpenMP
 * thread count is set on the calling thread from params.options.threads (0 = keep).
 * \a progress receives the pipeline's events (MeshingPipeline::setProgressCallback).
 * Never throws. */
CloudMeshing meshPointCloud2(const sensor_msgs::PointCloud2& msg,
                             const NodeParameters& params, const std::string& name,
                             const pcl_consensus::ProgressCallback& progress = {});

/** \brief The ~report JSON: the pipeline report's keys (toJson of pipeline.h) when a mesh
 * was made, else {"status", "error"}; then "status" and a "ros" object holding
 * \a ros_fields (already JSON: "\"key\": value, ..."). */
std::string reportJson(const CloudMeshing& meshing, const std::string& ros_fields);

/** \brief \a text as a JSON string literal (quotes and escapes). */
std::string jsonString(const std::string& text);

} // namespace pcl_consensus_ros
