/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/pipeline.h>
#include <pcl_consensus/pipeline_options.h>

#include <ros/node_handle.h>

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <string>

namespace pcl_consensus_ros {

/** \brief What the node reads from its private parameters. */
struct NodeParameters
{
  pcl_consensus::PipelineOptions options;       ///< every row of pipelineOptionSpecs()
  std::size_t max_points = 2000000;             ///< ~max_points; 0 = no limit
  std::optional<Eigen::Vector3f> sensor_origin; ///< ~sensor_origin [x, y, z], frame units
  /** ~report: the mesh measures of each frame's ~report message. "summary" (default:
   * counts, coverage, topology, quality; ~0.1 s on a 640 × 480 frame), "full" (also
   * the face intersections and the roughness: seconds per frame), "none" (the run and
   * the node's own fields only). */
  pcl_consensus::ReportLevel report = pcl_consensus::ReportLevel::Summary;
};

/** \brief Reads the pipeline options generically: each row of pipelineOptionSpecs()
 * (its name with '_' for '-', e.g. ~tile_points) when set on \a private_nh, its value
 * turned into the app's text (bool → on|off, numbers, a list → "a,b,c") and parsed by
 * setPipelineOption() — the same validation and defaults as pcl_consensus_mesh — then
 * validatePipelineOptions(). Also ~max_points (int ≥ 0), ~sensor_origin (3 numbers) and
 * ~report (none|summary|full).
 * \return false with one line in \a error naming the parameter ("~k: ..."). */
bool readNodeParameters(const ros::NodeHandle& private_nh, NodeParameters& params,
                        std::string& error);

} // namespace pcl_consensus_ros
