/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal: one hole's patch while it is refined and faired (HoleFiller steps b, c).
 */
#pragma once

#include "core/hole_boundary.h"

#include <pcl_consensus/hole_filler.h>
#include <pcl_consensus/triangle.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace pcl_consensus {
namespace hole {

/** The patch of one loop while it is refined: faces over global vertex ids (new ones
 * from \a base on), each undirected edge's two faces. */
struct Patch
{
  std::uint32_t base = 0;
  std::vector<Triangle> faces;
  std::vector<Eigen::Vector3d> added; ///< positions of base, base + 1, …
  std::vector<double> added_scale;
  std::unordered_map<std::uint64_t, std::array<std::uint32_t, 2>> edge_faces;
  std::vector<std::uint32_t> loop; ///< the loop's vertices, sorted

  bool onLoop(std::uint32_t v) const
  {
    return std::binary_search(loop.begin(), loop.end(), v);
  }

  void link(std::uint32_t a, std::uint32_t b, std::uint32_t f)
  {
    auto& e
      = edge_faces.try_emplace(edgeKey(a, b), std::array<std::uint32_t, 2>{kNone, kNone})
          .first->second;
    (e[0] == kNone ? e[0] : e[1]) = f;
  }
  void relink(std::uint32_t a, std::uint32_t b, std::uint32_t from, std::uint32_t to)
  {
    auto& e = edge_faces[edgeKey(a, b)];
    (e[0] == from ? e[0] : e[1]) = to;
  }
  void addFace(const Triangle& t)
  {
    const auto f = static_cast<std::uint32_t>(faces.size());
    faces.push_back(t);
    for (int i = 0; i < 3; ++i)
      link(t.v[i], t.v[(i + 1) % 3], f);
  }
};

/** Refinement and fairing of a Patch over the mesh (\a positions, \a faces, its
 * \a index) around it; \a scale is Liepa's σ of the loop's vertices. */
struct PatchShaper
{
  const HoleFillingOptions& options;
  const std::vector<Eigen::Vector3f>& positions;
  const Triangles& faces;
  const MeshIndex& index;
  const std::vector<double>& scale;

  /** Position of vertex \a v (a mesh vertex or a patch vertex). */
  Eigen::Vector3d at(const Patch& p, std::uint32_t v) const
  {
    return v < p.base ? positions[v].cast<double>() : p.added[v - p.base];
  }
  /** Liepa's σ of \a v. */
  double scaleOf(const Patch& p, std::uint32_t v) const
  {
    return v < p.base ? (v < scale.size() ? scale[v] : 0.0) : p.added_scale[v - p.base];
  }
  /** The edge (a, b) is in the patch or the mesh. */
  bool edgeUsed(const Patch& p, std::uint32_t a, std::uint32_t b) const
  {
    return p.edge_faces.count(edgeKey(a, b)) > 0 || index.hasEdge(a, b);
  }
  /** Liepa's edge relaxation: swaps (a, b) for the other diagonal of its two faces
   * when the two angles facing it sum to more than π (not locally Delaunay). */
  bool relax(Patch& p, std::uint32_t a, std::uint32_t b) const;
  /** Liepa's refinement: centroid splits while a triangle is coarser than its corners'
   * scale by the density factor, each followed by relaxations. */
  void refine(Patch& p) const;
  /** relax() over every interior edge until none swaps (at most 50 rounds); true when
   * some edge swapped. */
  bool relaxAll(Patch& p) const;
  /** Thin-plate fairing of the new vertices (false when the solve fails); those with
   * (*pinned)[i] set (one flag per new vertex) stay where they are. */
  bool fair(Patch& p, const std::vector<char>* pinned = nullptr) const;
};

} // namespace hole
} // namespace pcl_consensus
