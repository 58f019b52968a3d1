/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus_ros/latest_cloud_worker.h>
#include <pcl_consensus_ros/parameters.h>

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>

#include <atomic>
#include <memory>
#include <string>

namespace pcl_consensus_ros {

/** \brief The meshing node's whole behaviour, shared by pcl_consensus_mesh_node and the
 * pcl_consensus/MeshNodelet (docs/notes/ros-node.md): subscribes ~input
 * (sensor_msgs/PointCloud2), meshes on a LatestCloudWorker thread (queue of one, latest
 * wins, stale clouds counted), publishes ~mesh (pcl_msgs/PolygonMesh), ~shape
 * (shape_msgs/Mesh), ~marker (visualization_msgs/Marker) on the input's header, and
 * ~report (std_msgs/String, JSON) for every cloud taken, meshed or refused. */
class MeshNode
{
public:
  /** Reads the parameters from \a private_nh; on a bad one isOk() is false (the error is
   * logged with ROS_ERROR) and nothing is subscribed. */
  MeshNode(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~MeshNode();

  bool isOk() const { return ok_; }
  const std::string& getError() const { return error_; }

private:
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  void process(const sensor_msgs::PointCloud2ConstPtr& msg, std::uint64_t dropped);

  ros::NodeHandle private_nh_;
  NodeParameters params_;
  bool ok_ = false;
  std::string error_;
  std::string topic_;
  ros::Publisher mesh_pub_, shape_pub_, marker_pub_, report_pub_;
  std::atomic<std::uint64_t> received_{0};
  std::uint64_t meshed_ = 0, refused_ = 0;    ///< worker thread only
  std::unique_ptr<LatestCloudWorker> worker_; ///< stopped before the publishers go
  ros::Subscriber sub_;                       ///< last: shut down first
};

} // namespace pcl_consensus_ros
