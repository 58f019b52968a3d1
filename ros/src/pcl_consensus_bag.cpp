/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_bag IN.bag OUT.bag --topic /cloud [options] (see mesh_bag.h).
 */
#include <pcl_consensus_ros/mesh_bag.h>

int
main(int argc, char** argv)
{
  return pcl_consensus_ros::runMeshBag(argc, argv);
}
