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
  std::array<VertexIndex, 3> v{{0, 0, 0}}; ///< the vertex indices, in orientation order

  /** \brief The degenerate triangle (0, 0, 0). */
  Triangle() = default;
  /** \brief The oriented triangle a -> b -> c.
   * \param[in] a first vertex
   * \param[in] b second vertex
   * \param[in] c third vertex */
  constexpr Triangle(VertexIndex a, VertexIndex b, VertexIndex c) : v{{a, b, c}} {}

  /** \brief Vertex \a i.
   * \param[in] i 0, 1 or 2 (not checked)
   * \return the vertex index */
  constexpr VertexIndex operator[](std::size_t i) const { return v[i]; }

  /** \brief True when two of the three indices are equal.
   * \return true for a degenerate triangle */
  constexpr bool isDegenerate() const
  {
    return v[0] == v[1] || v[1] == v[2] || v[0] == v[2];
  }

  /** \brief The same oriented triangle rotated so that its smallest index comes first.
   * \return the canonical form */
  constexpr Triangle canonical() const
  {
    if (v[1] < v[0] && v[1] < v[2])
      return {v[1], v[2], v[0]};
    if (v[2] < v[0] && v[2] < v[1])
      return {v[2], v[0], v[1]};
    return *this;
  }

  /** \brief The opposite orientation (a,c,b), not canonicalised.
   * \return (v[0], v[2], v[1]) */
  constexpr Triangle flipped() const { return {v[0], v[2], v[1]}; }

  /** \brief True when the triangle uses vertex \a x.
   * \param[in] x a vertex index
   * \return true when \a x is one of the three */
  constexpr bool contains(VertexIndex x) const
  {
    return v[0] == x || v[1] == x || v[2] == x;
  }

  /** \brief True when the directed edge a->b is one of the triangle's three edges.
   * \param[in] a the edge's start
   * \param[in] b the edge's end
   * \return true when a->b is an edge */
  constexpr bool hasDirectedEdge(VertexIndex a, VertexIndex b) const
  {
    return (v[0] == a && v[1] == b) || (v[1] == a && v[2] == b)
           || (v[2] == a && v[0] == b);
  }

  /** \brief Same oriented triangle (any rotation).
   * \param[in] o the triangle compared with
   * \return true when both are the same oriented triangle */
  constexpr bool sameOriented(const Triangle& o) const
  {
    return canonical() == o.canonical();
  }

  /** \brief Component-wise equality (NOT rotation-invariant: compare canonical forms).
   * \param[in] a a triangle
   * \param[in] b a triangle
   * \return true when a.v == b.v */
  friend constexpr bool operator==(const Triangle& a, const Triangle& b)
  {
    return a.v[0] == b.v[0] && a.v[1] == b.v[1] && a.v[2] == b.v[2];
  }
  /** \brief Component-wise inequality.
   * \param[in] a a triangle
   * \param[in] b a triangle
   * \return !(a == b) */
  friend constexpr bool operator!=(const Triangle& a, const Triangle& b)
  {
    return !(a == b);
  }
  /** \brief Lexicographic order; on canonical forms this is the tie-break order of §4.2.
   * \param[in] a a triangle
   * \param[in] b a triangle
   * \return true when a.v precedes b.v lexicographically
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
  /** \brief The hash of \a t as given.
   * \param[in] t the triangle, hashed as given (hash canonical() for keys)
   * \return the mixed 64-bit value */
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
 * \param[in] triangles the triangles to convert
 * \param[out] polygons one polygon per triangle (replaced)
 */
void trianglesToPolygons(const Triangles& triangles,
                         std::vector<pcl::Vertices>& polygons);

/** \brief Fans \a polygons into \a triangles (v0, vi, vi+1), skipping polygons with fewer
 * than 3 vertices. Negative indices map to 0xFFFFFFFF so that they fail any range check.
 * O(total polygon size).
 * \param[in] polygons the polygons to fan; any size
 * \param[out] triangles the fanned triangles (replaced)
 */
void polygonsToTriangles(const std::vector<pcl::Vertices>& polygons,
                         Triangles& triangles);

} // namespace pcl_consensus

namespace std {
template <> struct hash<pcl_consensus::Triangle> : pcl_consensus::TriangleHash
{
};
} // namespace std
