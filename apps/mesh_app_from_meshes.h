/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * --from-meshes of pcl_consensus_mesh: meshes made by other tools, re-indexed onto the
 * input cloud's points, vote as the samples of a consensus.
 */
#pragma once

#include <pcl_consensus/mesh_sampler.h>
#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace app {

/** The given meshes over the cloud's indices, and what matching dropped. */
struct MatchedMeshes
{
  std::vector<Triangles> meshes;      ///< one per file, triangles index the cloud
  std::size_t triangles_in = 0;       ///< triangles read (polygons fanned)
  std::size_t vertices_unmatched = 0; ///< mesh vertices with no cloud point in tolerance
  std::size_t dropped_unmatched = 0;  ///< triangles with an unmatched vertex
  std::size_t dropped_degenerate = 0; ///< triangles whose vertices met on one point
  std::size_t flipped_meshes = 0;     ///< meshes reversed to agree with the normals
  double tolerance = 0.0;             ///< matching distance used, cloud units
};

/** Reads every mesh of \a paths and maps its vertices to \a cloud's points: the nearest
 * point (kd-tree) within 1e-5 × the cloud's bounding-box diagonal, else unmatched.
 * Triangles with an unmatched vertex, or two vertices on one point, are dropped
 * (counted). Returns false with \a error naming the file when one cannot be read (exit
 * 3). Cost: O(n log n) tree, O(V log n) per mesh. */
bool matchMeshesToCloud(const std::vector<std::string>& paths,
                        const pcl::PointCloud<pcl::PointNormal>& cloud,
                        MatchedMeshes& matched, std::string& error);

/** Reverses every mesh whose faces mostly disagree with the cloud's normals (a tool that
 * orients the other way would otherwise vote for the opposite triangles). Needs valid
 * normals; O(F). */
void orientMeshesLikeNormals(const pcl::PointCloud<pcl::PointNormal>& cloud,
                             MatchedMeshes& matched);

/** A sampler whose samples are fixed meshes (already indexing the input cloud). */
class GivenMeshesSampler : public MeshSampler<pcl::PointNormal>
{
public:
  explicit GivenMeshesSampler(std::vector<Triangles> meshes) : meshes_(std::move(meshes))
  {}
  bool prepare() override { return true; }
  std::size_t getNumberOfSamples() const override { return meshes_.size(); }
  void generateSample(std::size_t i, Triangles& out) const override { out = meshes_[i]; }
  std::string getClassName() const override { return "GivenMeshesSampler"; }

private:
  std::vector<Triangles> meshes_;
};

} // namespace app
} // namespace pcl_consensus
