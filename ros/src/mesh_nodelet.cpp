/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus/MeshNodelet: MeshNode inside a nodelet manager (zero-copy from a driver
 * nodelet in the same manager). Registered with pluginlib as pcl_ros registers its
 * nodelets: PLUGINLIB_EXPORT_CLASS here, ros/nodelet_plugins.xml, and the <nodelet
 * plugin=...> export of ros/package.xml and the ament index files of ros/CMakeLists.txt
 * (Debian's pluginlib is the ament one).
 */
#include <pcl_consensus_ros/mesh_node.h>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace pcl_consensus {

class MeshNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    node_ = std::make_unique<pcl_consensus_ros::MeshNode>(getNodeHandle(),
                                                          getPrivateNodeHandle());
    if (!node_->isOk())
      NODELET_ERROR("pcl_consensus/MeshNodelet not started: %s",
                    node_->getError().c_str());
  }

  std::unique_ptr<pcl_consensus_ros::MeshNode> node_;
};

} // namespace pcl_consensus

PLUGINLIB_EXPORT_CLASS(pcl_consensus::MeshNodelet, nodelet::Nodelet)
