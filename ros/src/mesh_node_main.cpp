/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_mesh_node: `rosrun pcl_consensus pcl_consensus_mesh_node
 * input:=/camera/depth/points _method:=bpa` (docs/notes/ros-node.md). Exit code 2 on
 * a bad parameter.
 */
#include <pcl_consensus_ros/mesh_node.h>

int
main(int argc, char** argv)
{
  ros::init(argc, argv, "pcl_consensus_mesh_node");
  ros::NodeHandle nh, private_nh("~");
  pcl_consensus_ros::MeshNode node(nh, private_nh);
  if (!node.isOk())
    return 2;
  ros::spin(); // one callback thread is enough: the callback only hands the cloud over
  return 0;
}
