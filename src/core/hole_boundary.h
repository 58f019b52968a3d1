/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: the vertex → faces index of a mesh, its components and its boundary loops
 * (HoleFiller's first step).
 */
#pragma once

#include <pcl_consensus/hole_filler.h>
#include <pcl_consensus/triangle.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_set>
#include <vector>

namespace pcl_consensus {
namespace hole {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

inline std::uint64_t
directedKey(std::uint32_t a, std::uint32_t b)
{
  return (std::uint64_t{a} << 32) | b;
}

inline std::uint64_t
edgeKey(std::uint32_t a, std::uint32_t b)
{
  return a < b ? directedKey(a, b) : directedKey(b, a);
}

/** Vertex → faces of the mesh (CSR, a counting sort: O(F), no comparison sort), built
 * once per round; the edge queries scan the few faces around a vertex. */
struct MeshIndex
{
  const Triangles* faces = nullptr;
  std::vector<std::uint32_t> offsets, vertex_faces;
  std::unordered_set<std::uint64_t> added; ///< edges of the patches added since

  void build(std::size_t vertices, const Triangles& mesh)
  {
    faces = &mesh;
    offsets.assign(vertices + 1, 0);
    for (const Triangle& t : mesh)
      for (int i = 0; i < 3; ++i)
        ++offsets[t.v[i] + 1];
    std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
    vertex_faces.resize(offsets.back());
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::uint32_t f = 0; f < mesh.size(); ++f)
      for (int i = 0; i < 3; ++i)
        vertex_faces[fill[mesh[f].v[i]]++] = f;
  }
  /** Faces (of the indexed mesh) holding the undirected edge (a, b). */
  std::size_t edgeFaces(std::uint32_t a, std::uint32_t b) const
  {
    std::size_t count = 0;
    if (a + 1 < offsets.size())
      for (std::uint32_t i = offsets[a]; i < offsets[a + 1]; ++i)
        count += (*faces)[vertex_faces[i]].contains(b) ? 1 : 0;
    return count;
  }
  bool hasEdge(std::uint32_t a, std::uint32_t b) const
  {
    return edgeFaces(a, b) > 0 || added.count(edgeKey(a, b)) > 0;
  }
  /** The face holding the directed edge a → b, kNone when none. */
  std::uint32_t faceOf(std::uint32_t a, std::uint32_t b) const
  {
    if (a + 1 < offsets.size())
      for (std::uint32_t i = offsets[a]; i < offsets[a + 1]; ++i) {
        const Triangle& t = (*faces)[vertex_faces[i]];
        for (int j = 0; j < 3; ++j)
          if (t.v[j] == a && t.v[(j + 1) % 3] == b)
            return vertex_faces[i];
      }
    return kNone;
  }
};

/** Edge-connected components of the faces (renumbered 0..C−1). O(F · degree). */
std::vector<std::uint32_t> faceComponents(const Triangles& faces, const MeshIndex& index);

/** The boundary loops of the indexed mesh (HoleFiller::findBoundaryLoops): boundary
 * half-edges found vertex by vertex, walked into cycles, cut into simple cycles at
 * repeated vertices; \a comp the component of every face. */
std::vector<BoundaryLoop> loopsOf(const std::vector<Eigen::Vector3f>& positions,
                                  const MeshIndex& index,
                                  const std::vector<std::uint32_t>& comp);

} // namespace hole
} // namespace pcl_consensus
