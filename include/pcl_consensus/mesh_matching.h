/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/Vertices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief A mesh made elsewhere (another tool's output): its own vertices and faces. */
struct MeshGeometry
{
  std::string name; ///< for messages, e.g. the file it was read from
  std::vector<Eigen::Vector3f> positions; ///< its vertices (cloud units)
  std::vector<pcl::Vertices> polygons;    ///< any size; fanned (v0, vi, vi+1)
};

/** \brief Given meshes re-indexed onto a cloud's points: the samples of a
 * MeshListSampler (a consensus of other tools' meshes), and what matching dropped. */
struct MatchedMeshes
{
  std::vector<Triangles> meshes;      ///< one per given mesh, triangles index the cloud
  std::size_t triangles_in = 0;       ///< triangles given (polygons fanned)
  std::size_t vertices_unmatched = 0; ///< mesh vertices with no cloud point in tolerance
  std::size_t dropped_unmatched = 0;  ///< triangles with an unmatched vertex
  std::size_t dropped_degenerate = 0; ///< triangles whose vertices met on one point
  std::size_t flipped_meshes = 0;     ///< meshes reversed to agree with the normals
  double tolerance = 0.0;             ///< matching distance used, cloud units
};

/** \brief Maps every vertex of every mesh to the nearest point of \a cloud (kd-tree)
 * within 1e-5 × the cloud's bounding-box diagonal — far below any sampling distance,
 * well above float round-off of the same coordinates — else it is unmatched. Triangles
 * with an unmatched vertex, or two vertices on one point, are dropped and counted.
 *
 * \return false with a one-line \a error naming the mesh when a face indexes a vertex
 * the mesh does not have (\a matched is then empty). Cost: O(n log n) tree, O(V log n)
 * per mesh.
 * \param[in] meshes the given meshes, their own vertices and polygons
 * \param[in] cloud the points they are matched onto
 * \param[out] matched the re-indexed meshes and the counts
 * \param[out] error the reason on failure
 */
bool matchMeshesToCloud(const std::vector<MeshGeometry>& meshes,
                        const pcl::PointCloud<pcl::PointNormal>& cloud,
                        MatchedMeshes& matched, std::string& error);

/** \brief Reverses every mesh whose faces mostly disagree with the cloud's normals (a
 * tool that orients the other way would otherwise vote for the opposite triangles);
 * counts them in matched.flipped_meshes. Needs valid normals; O(F).
 * \param[in] cloud the points and their normals
 * \param[in,out] matched the meshes, reversed in place where they disagree */
void orientMeshesLikeNormals(const pcl::PointCloud<pcl::PointNormal>& cloud,
                             MatchedMeshes& matched);

} // namespace pcl_consensus
