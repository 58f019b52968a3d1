/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/mesh_matching.h>

#include <pcl/common/common.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace pcl_consensus {

bool
matchMeshesToCloud(const std::vector<MeshGeometry>& meshes,
                   const pcl::PointCloud<pcl::PointNormal>& cloud, MatchedMeshes& matched,
                   std::string& error)
{
  matched = MatchedMeshes();
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    (*xyz)[i].getVector3fMap() = cloud[i].getVector3fMap();
  pcl::PointXYZ lo, hi;
  pcl::getMinMax3D(*xyz, lo, hi);
  // Far below any sampling distance, well above float round-off of the same coordinates.
  matched.tolerance = 1e-5 * (hi.getVector3fMap() - lo.getVector3fMap()).norm();
  const float tol2 = static_cast<float>(matched.tolerance * matched.tolerance);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(xyz);

  const VertexIndex unmatched = std::numeric_limits<VertexIndex>::max();
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  for (const MeshGeometry& given : meshes) {
    const std::vector<Eigen::Vector3f>& positions = given.positions;
    for (const pcl::Vertices& poly : given.polygons)
      for (const pcl::index_t v : poly.vertices)
        if (v < 0 || static_cast<std::size_t>(v) >= positions.size()) {
          error = given.name + ": a face indexes vertex " + std::to_string(v) + " of "
                  + std::to_string(positions.size());
          matched = MatchedMeshes();
          return false;
        }
    std::vector<VertexIndex> map(positions.size(), unmatched);
    for (std::size_t v = 0; v < positions.size(); ++v) {
      pcl::PointXYZ q;
      q.getVector3fMap() = positions[v];
      if (positions[v].allFinite() && tree.nearestKSearch(q, 1, idx, d2) == 1
          && d2[0] <= tol2)
        map[v] = static_cast<VertexIndex>(idx[0]);
      else
        ++matched.vertices_unmatched;
    }
    Triangles mesh;
    mesh.reserve(given.polygons.size());
    for (const pcl::Vertices& poly : given.polygons)
      for (std::size_t j = 1; j + 1 < poly.vertices.size(); ++j) {
        ++matched.triangles_in;
        const VertexIndex a = map[static_cast<std::size_t>(poly.vertices[0])];
        const VertexIndex b = map[static_cast<std::size_t>(poly.vertices[j])];
        const VertexIndex c = map[static_cast<std::size_t>(poly.vertices[j + 1])];
        if (a == unmatched || b == unmatched || c == unmatched)
          ++matched.dropped_unmatched;
        else if (a == b || b == c || a == c)
          ++matched.dropped_degenerate;
        else
          mesh.emplace_back(a, b, c);
      }
    matched.meshes.push_back(std::move(mesh));
  }
  return true;
}

void
orientMeshesLikeNormals(const pcl::PointCloud<pcl::PointNormal>& cloud,
                        MatchedMeshes& matched)
{
  for (Triangles& mesh : matched.meshes) {
    std::size_t agree = 0, disagree = 0;
    for (const Triangle& t : mesh) {
      const Eigen::Vector3f a = cloud[t.v[0]].getVector3fMap();
      const Eigen::Vector3f n
        = (cloud[t.v[1]].getVector3fMap() - a).cross(cloud[t.v[2]].getVector3fMap() - a);
      const Eigen::Vector3f s = cloud[t.v[0]].getNormalVector3fMap()
                                + cloud[t.v[1]].getNormalVector3fMap()
                                + cloud[t.v[2]].getNormalVector3fMap();
      const float d = n.dot(s);
      if (!std::isfinite(d))
        continue;
      (d >= 0.f ? agree : disagree)++;
    }
    if (disagree > agree) {
      for (Triangle& t : mesh)
        std::swap(t.v[1], t.v[2]);
      ++matched.flipped_meshes;
    }
  }
}

} // namespace pcl_consensus
