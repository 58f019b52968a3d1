/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/version.h>
#include <pcl_consensus_ros/cloud_mesher.h>
#include <pcl_consensus_ros/mesh_messages.h>
#include <pcl_consensus_ros/mesh_node.h>

#include <pcl_msgs/PolygonMesh.h>
#include <shape_msgs/Mesh.h>
#include <std_msgs/String.h>
#include <visualization_msgs/Marker.h>

#include <chrono>

namespace pcl_consensus_ros {

MeshNode::MeshNode(ros::NodeHandle nh, ros::NodeHandle private_nh) :
  private_nh_(private_nh)
{
  (void)nh;
  if (!readNodeParameters(private_nh_, params_, error_)) {
    ROS_ERROR("pcl_consensus: %s", error_.c_str());
    return;
  }
  ok_ = true;
  mesh_pub_ = private_nh_.advertise<pcl_msgs::PolygonMesh>("mesh", 1);
  shape_pub_ = private_nh_.advertise<shape_msgs::Mesh>("shape", 1);
  marker_pub_ = private_nh_.advertise<visualization_msgs::Marker>("marker", 1);
  report_pub_ = private_nh_.advertise<std_msgs::String>("report", 10);
  worker_ = std::make_unique<LatestCloudWorker>(
    [this](const sensor_msgs::PointCloud2ConstPtr& msg, std::uint64_t dropped) {
      process(msg, dropped);
    });
  // Queue 2: the callback only hands the pointer over, so transport-level drops are
  // rare; the worker's slot is where staleness is decided (and counted).
  sub_ = private_nh_.subscribe("input", 2, &MeshNode::onCloud, this);
  topic_ = sub_.getTopic();
  // The version the node runs, for launch files and bug reports: a log line and ~version.
  private_nh_.setParam("version", std::string(PCL_CONSENSUS_VERSION_STRING));
  ROS_INFO("pcl_consensus %s: meshing %s (method %s, sampler %s), ~max_points %zu",
           PCL_CONSENSUS_VERSION_STRING, topic_.c_str(),
           pcl_consensus::toString(params_.options.method),
           pcl_consensus::toString(params_.options.sampler), params_.max_points);
}

MeshNode::~MeshNode()
{
  sub_.shutdown();
  worker_.reset(); // joins after the cloud being meshed
}

void
MeshNode::onCloud(const sensor_msgs::PointCloud2ConstPtr& msg)
{
  ++received_;
  worker_->submit(msg);
}

void
MeshNode::process(const sensor_msgs::PointCloud2ConstPtr& msg, std::uint64_t dropped)
{
  const auto start = std::chrono::steady_clock::now();
  // Progress of long clouds in the log, at most every 2 s (issue 18: the same events the
  // app draws), and every stage's start at debug level.
  const auto progress = [](const pcl_consensus::ProgressEvent& e) {
    ROS_DEBUG("pcl_consensus: %s (%zu/%zu)", e.stage.c_str(), e.done, e.total);
    ROS_INFO_THROTTLE(2.0, "pcl_consensus: stage %zu of %zu, %s: %zu of %zu",
                      e.stage_index + 1, e.stage_count, e.stage.c_str(), e.done, e.total);
  };
  CloudMeshing meshing = meshPointCloud2(*msg, params_, topic_, progress);
  const double seconds
    = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (meshing.status == "ok") {
    ++meshed_;
    pcl_msgs::PolygonMesh mesh;
    toPolygonMesh(meshing.result, msg->header, mesh);
    mesh_pub_.publish(mesh);
    shape_msgs::Mesh shape;
    toShapeMesh(meshing.result, shape);
    shape_pub_.publish(shape);
    visualization_msgs::Marker marker;
    toMarker(meshing.result, msg->header, marker);
    marker_pub_.publish(marker);
  } else {
    ++refused_;
    ROS_ERROR("pcl_consensus: %s", meshing.error.c_str());
  }
  char stamp[48];
  std::snprintf(stamp, sizeof(stamp), "%u.%09u", msg->header.stamp.sec,
                msg->header.stamp.nsec);
  const std::string ros_fields
    = "\"topic\": " + jsonString(topic_)
      + ", \"frame_id\": " + jsonString(msg->header.frame_id) + ", \"stamp\": " + stamp
      + ", \"seq\": " + std::to_string(msg->header.seq) + ", \"received\": "
      + std::to_string(received_.load()) + ", \"meshed\": " + std::to_string(meshed_)
      + ", \"refused\": " + std::to_string(refused_) + ", \"dropped_stale\": "
      + std::to_string(dropped) + ", \"mesh_seconds\": " + std::to_string(seconds)
      + ", \"faces\": " + std::to_string(meshing.result.triangles.size());
  std_msgs::String report;
  report.data = reportJson(meshing, ros_fields);
  report_pub_.publish(report);
}

} // namespace pcl_consensus_ros
