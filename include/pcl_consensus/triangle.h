/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/Vertices.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace pcl_consensus {

/** \brief Index of a vertex: always an index into the input cloud (after its indices). */
using VertexIndex = std::uint32_t;

/** \brief An oriented triangle given by three vertex indices (docs/design.md §4.1).
 *
 * Rotations (a,b,c), (b,c,a), (c,a,b) are the same oriented triangle; (a,c,b) is the
 * opposite orientation and a different triangle. canonical() rotates the smallest index
 * to the front, so two triangles are the same oriented triangle iff their canonical forms
 * are equal. A triangle with a repeated index is degenerate and is never counted.
 */
struct Triangle
{
  std::array<VertexIndex, 3> v{{0, 0, 0}};

  Triangle() = default;
  constexpr Triangle(VertexIndex a, VertexIndex b, VertexIndex c) : v{{a, b, c}} {}

  constexpr VertexIndex operator[](std::size_t i) const { return v[i]; }

  /** \brief True when two of the three indices are equal. */
  constexpr bool isDegenerate() const
  {
    return v[0] == v[1] || v[1] == v[2] || v[0] == v[2];
  }

  /** \brief The same oriented triangle rotated so that its smallest index comes first. */
  constexpr Triangle canonical() const
  {
    if (v[1] < v[0] && v[1] < v[2])
      return {v[1], v[2], v[0]};
    if (v[2] < v[0] && v[2] < v[1])
      return {v[2], v[0], v[1]};
    return *this;
  }

  /** \brief The opposite orientation (a,c,b), not canonicalised. */
  constexpr Triangle flipped() const { return {v[0], v[2], v[1]}; }

  /** \brief True when the triangle uses vertex \a x. */
  constexpr bool contains(VertexIndex x) const
  {
    return v[0] == x || v[1] == x || v[2] == x;
  }

  /** \brief True when the directed edge a->b is one of the triangle's three edges. */
  constexpr bool hasDirectedEdge(VertexIndex a, VertexIndex b) const
  {
    return (v[0] == a && v[1] == b) || (v[1] == a && v[2] == b)
           || (v[2] == a && v[0] == b);
  }

  /** \brief Same oriented triangle (any rotation). */
  constexpr bool sameOriented(const Triangle& o) const
  {
    return canonical() == o.canonical();
  }

  /** \brief Component-wise equality (NOT rotation-invariant: compare canonical forms). */
  friend constexpr bool operator==(const Triangle& a, const Triangle& b)
  {
    return a.v[0] == b.v[0] && a.v[1] == b.v[1] && a.v[2] == b.v[2];
  }
  friend constexpr bool operator!=(const Triangle& a, const Triangle& b)
  {
    return !(a == b);
  }
  /** \brief Lexicographic order; on canonical forms this is the tie-break order of §4.2.
   */
  friend constexpr bool operator<(const Triangle& a, const Triangle& b)
  {
    if (a.v[0] != b.v[0])
      return a.v[0] < b.v[0];
    if (a.v[1] != b.v[1])
      return a.v[1] < b.v[1];
    return a.v[2] < b.v[2];
  }
};

/** \brief A triangle soup: one sample mesh, a constraint set, an extraction result. */
using Triangles = std::vector<Triangle>;

/** \brief Hash of a triangle's three indices as given (hash canonical forms for keys).
 *
 * A 64-bit multiply-xorshift mix: cheap (a few cycles) and good enough for open
 * addressing with linear probing, which is how TriangleVotes uses it.
 */
struct TriangleHash
{
  std::size_t operator()(const Triangle& t) const noexcept
  {
    std::uint64_t h = (static_cast<std::uint64_t>(t.v[0]) << 32) ^ t.v[1];
    h ^= static_cast<std::uint64_t>(t.v[2]) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
    h *= 0xC4CEB9FE1A85EC53ull;
    h ^= h >> 33;
    return static_cast<std::size_t>(h);
  }
};

/** \brief One pcl::Vertices of three indices per triangle, in order (the inverse of
 * polygonsToTriangles for triangle meshes). O(F).
 */
void trianglesToPolygons(const Triangles& triangles,
                         std::vector<pcl::Vertices>& polygons);

/** \brief Fans \a polygons into \a triangles (v0, vi, vi+1), skipping polygons with fewer
 * than 3 vertices. Negative indices map to 0xFFFFFFFF so that they fail any range check.
 * O(total polygon size).
 */
void polygonsToTriangles(const std::vector<pcl::Vertices>& polygons,
                         Triangles& triangles);

} // namespace pcl_consensus

namespace std {
template <> struct hash<pcl_consensus::Triangle> : pcl_consensus::TriangleHash
{
};
} // namespace std
