/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/triangle.h>

namespace pcl_consensus {

void
trianglesToPolygons(const Triangles& triangles, std::vector<pcl::Vertices>& polygons)
{
  polygons.resize(triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i)
    polygons[i].vertices = {static_cast<pcl::index_t>(triangles[i].v[0]),
                            static_cast<pcl::index_t>(triangles[i].v[1]),
                            static_cast<pcl::index_t>(triangles[i].v[2])};
}

void
polygonsToTriangles(const std::vector<pcl::Vertices>& polygons, Triangles& triangles)
{
  triangles.clear();
  auto index = [](pcl::index_t i) {
    return i < 0 ? VertexIndex(0xFFFFFFFFu) : static_cast<VertexIndex>(i);
  };
  for (const pcl::Vertices& p : polygons)
    for (std::size_t i = 1; i + 1 < p.vertices.size(); ++i)
      triangles.emplace_back(index(p.vertices[0]), index(p.vertices[i]),
                             index(p.vertices[i + 1]));
}

} // namespace pcl_consensus
