/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

namespace pcl_consensus_ros {

/** \brief The bag converter's command line, no master needed:
 *
 *     pcl_consensus_bag IN.bag OUT.bag --topic /cloud [options]
 *     pcl_consensus_bag --bag IN.bag --topic /cloud OUT.bag [options]
 *
 * meshes every sensor_msgs/PointCloud2 on --topic, one at a time, into OUT.bag as
 * pcl_msgs/PolygonMesh on --output-topic (default TOPIC/mesh) with the input's header
 * (stamp, frame_id) and its bag time; --progress prints one line per cloud on stderr;
 * --max-points N and --sensor-origin x,y,z as the node's parameters; every pipeline
 * option of pcl_consensus_mesh (--method, --sampler, ...) with the same validation.
 * Exit codes: 0 every cloud meshed; 2 bad usage; 3 the input bag cannot be read, the
 * output cannot be written, or no cloud is on the topic; 4 some cloud gave no mesh (the
 * others are written). Never throws. */
int runMeshBag(int argc, char** argv);

} // namespace pcl_consensus_ros
