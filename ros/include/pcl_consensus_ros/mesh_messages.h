/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/pipeline.h>

#include <pcl_msgs/PolygonMesh.h>
#include <shape_msgs/Mesh.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/Marker.h>

namespace pcl_consensus_ros {

/** \brief The mesh as pcl_msgs/PolygonMesh, lossless: its cloud is the meshed points
 * (result.cloud, in order) with float32 fields x y z normal_x normal_y normal_z and a
 * uint32 field `index` (result.kept_indices: the input point each vertex came from),
 * little-endian, dense, height 1; one polygon of 3 vertices per triangle. The header is
 * \a header on the mesh and on its cloud. O(N + F). */
void toPolygonMesh(const pcl_consensus::PipelineResult& result,
                   const std_msgs::Header& header, pcl_msgs::PolygonMesh& mesh);

/** \brief The mesh as shape_msgs/Mesh (vertices as geometry_msgs/Point, triangles). */
void toShapeMesh(const pcl_consensus::PipelineResult& result, shape_msgs::Mesh& mesh);

/** \brief A visualization_msgs/Marker TRIANGLE_LIST for RViz: three points per face, each
 * face coloured by its consensus score (computeFaceValues(FaceValue::Score):
 * votes / most votes, red → blue via valueToColor(); plain BPA runs have no scores and
 * show red). Namespace "pcl_consensus", id 0, action ADD, identity pose, scale 1,
 * lifetime 0 (kept until replaced). O(F). */
void toMarker(const pcl_consensus::PipelineResult& result, const std_msgs::Header& header,
              visualization_msgs::Marker& marker);

} // namespace pcl_consensus_ros
