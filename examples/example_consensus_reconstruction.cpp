/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * ConsensusReconstruction as a drop-in PCL mesher, used exactly like
 * pcl::GreedyProjectionTriangulation:
 *
 *   example_consensus_reconstruction INPUT_WITH_NORMALS.{pcd,ply} OUTPUT.ply
 *
 * The input must carry oriented normals (x y z normal_x normal_y normal_z).
 * Exit codes: 0 ok, 2 usage, 3 unreadable input, 4 no mesh.
 */
#include <pcl_consensus/consensus_reconstruction.h>

#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <string>

int
main(int argc, char** argv)
{
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s INPUT.{pcd,ply} OUTPUT.ply\n", argv[0]);
    return 2;
  }
  const std::string in = argv[1];
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  const bool pcd = in.size() > 4 && in.compare(in.size() - 4, 4, ".pcd") == 0;
  if ((pcd ? pcl::io::loadPCDFile(in, *cloud) : pcl::io::loadPLYFile(in, *cloud)) < 0
      || cloud->empty()) {
    std::fprintf(stderr, "cannot read a point cloud from %s\n", in.c_str());
    return 3;
  }

  // The whole pipeline: a ball-pivoting radius sweep votes, the consensus is extracted.
  pcl_consensus::ConsensusReconstruction<pcl::PointNormal> cr;
  cr.setInputCloud(cloud);
  pcl::PolygonMesh mesh;
  cr.reconstruct(mesh);
  if (mesh.polygons.empty()) {
    std::fprintf(stderr, "no mesh produced\n");
    return 4;
  }
  pcl::io::savePLYFileBinary(argv[2], mesh);
  std::printf("%zu points, %zu faces, %u samples, %.2f s sampling, %.2f s extraction\n",
              cloud->size(), mesh.polygons.size(), cr.getVotes().getNumberOfSamples(),
              cr.getStageSeconds()[0].second, cr.getStageSeconds()[1].second);
  return 0;
}
