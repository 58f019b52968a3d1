/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace pcl_consensus {

/** \brief Result of testing a triangle against the current mesh M (DESIGN §4.3). */
enum class AddStatus : std::uint8_t
{
  Addable,     ///< can be added now
  NotYet,      ///< would give a vertex a second fan (bow-tie); may become addable later
  Incompatible ///< can never be added: interior edge/vertex, orientation clash, or in M
};

/** \brief Detailed outcome of ManifoldBuilder::classify(). */
struct Classification
{
  AddStatus status = AddStatus::Incompatible;
  /** Some edge of t is already in M (then necessarily with the opposite direction). */
  bool shares_edge = false;
  /** Number of t's vertices whose fan t cannot extend (bow-tie vertices), 0..3. */
  std::uint8_t fan_failures = 0;
  /** The bow-tie vertex when fan_failures == 1. */
  VertexIndex fan_failure_vertex = 0;
};

/** \brief An incremental manifold, consistently oriented triangle mesh over a fixed
 * vertex set: the "current mesh M" of the consensus extraction. Topology only, no
 * positions.
 *
 * Invariants (hold after every call): no directed edge appears twice (so an edge has at
 * most two faces, with opposite directions) and every vertex has at most one fan, which
 * is empty, open (a chain of faces from a first to a last neighbour) or closed
 * (interior).
 *
 * Representation, chosen for cache behaviour: one 64-byte record per vertex holding its
 * fan state (first and last neighbour of an open fan) and up to six corners inline; a
 * face (v,x,y) contributes the corner arc x->y to v. Corners beyond six (rare: degree >
 * 6) go to a flat overflow list. Testing a triangle reads three cache lines in the common
 * case, O(deg(a)+deg(b)+deg(c)) in general; adding one is O(1). Memory: 64 bytes per
 * vertex plus 12 per face (the face list) and 12 per overflow corner.
 */
class ManifoldBuilder
{
public:
  using Ptr = std::shared_ptr<ManifoldBuilder>;

  /** \brief Fan state of a vertex. */
  enum class Fan : std::uint8_t
  {
    Empty,
    Open,
    Closed
  };

  explicit ManifoldBuilder(std::size_t num_vertices = 0) { reset(num_vertices); }

  /** \brief Empty mesh over \a num_vertices vertices. */
  void reset(std::size_t num_vertices);

  std::size_t getNumberOfVertices() const { return fans_.size(); }

  /** \brief The three-way test of §4.3, without the grow-mode edge requirement (the
   * caller combines status with shares_edge). Vertices must be < getNumberOfVertices().
   */
  Classification classify(const Triangle& t) const;

  /** \brief Can \a t1 and \a t2 be added together (both compatible with M and with each
   * other, every vertex ending with one fan)? Either alone may be NotYet.
   */
  bool canAddPair(const Triangle& t1, const Triangle& t2) const;

  /** \brief Add a triangle; precondition classify(t).status == AddStatus::Addable. */
  void add(const Triangle& t);

  /** \brief Add two triangles at once; precondition canAddPair(t1, t2). */
  void addPair(const Triangle& t1, const Triangle& t2);

  /** \brief Triangles of M in insertion order, as given. */
  const Triangles& getTriangles() const { return triangles_; }

  std::size_t size() const { return triangles_.size(); }

  Fan getFan(VertexIndex v) const { return fans_[v].state; }

  /** \brief True when some face of M uses \a v. */
  bool isUsed(VertexIndex v) const { return fans_[v].state != Fan::Empty; }

  /** \brief True when \a v's fan is closed. */
  bool isInterior(VertexIndex v) const { return fans_[v].state == Fan::Closed; }

  /** \brief True when the directed edge a->b belongs to a face of M. O(deg(a)). */
  bool hasDirectedEdge(VertexIndex a, VertexIndex b) const;

  /** \brief True when M contains t with this orientation (any rotation). O(deg). */
  bool contains(const Triangle& t) const;

  /** \brief Neighbours of \a v around its fan, in order (first .. last); O(deg²). For
   * tests and diagnostics, not for inner loops.
   */
  std::vector<VertexIndex> getFanNeighbors(VertexIndex v) const;

private:
  static constexpr std::uint32_t kNoCorner = 0xFFFFFFFFu;
  static constexpr int kInline = 6;

  /** \brief A face (v, x, y) seen from v: the arc x -> y. */
  struct Corner
  {
    VertexIndex x;
    VertexIndex y;
    std::uint32_t next; ///< overflow list link
  };

  /** \brief One vertex: its fan and its first corners, in one cache line. */
  struct alignas(64) VertexFan
  {
    VertexIndex first = 0; ///< open fan: neighbour whose edge v->first has no twin
    VertexIndex last = 0;  ///< open fan: neighbour whose edge last->v has no twin
    std::uint32_t overflow = kNoCorner;
    Fan state = Fan::Empty;
    std::uint8_t count = 0; ///< inline corners used
    VertexIndex x[kInline];
    VertexIndex y[kInline];
  };

  /** \brief Calls f(x, y) for every corner of v until f returns false. */
  template <typename F> bool forEachCorner(VertexIndex v, F&& f) const
  {
    const VertexFan& r = fans_[v];
    for (int i = 0; i < r.count; ++i)
      if (!f(r.x[i], r.y[i]))
        return false;
    for (std::uint32_t c = r.overflow; c != kNoCorner; c = overflow_[c].next)
      if (!f(overflow_[c].x, overflow_[c].y))
        return false;
    return true;
  }

  /** \brief Does a fan accept arcs a[0..n) (n = 1 or 2, from distinct faces)? Writes the
   * merged fan state to \a out (first, last, state only). Only fan endpoints matter: the
   * edge tests rule out the rest.
   */
  static bool mergeFan(const VertexFan& fan, const Corner* arcs, int n, VertexFan& out);

  /** \brief Edge and face tests of \a t at vertex slot \a i; false when incompatible. */
  bool edgeTestsAt(const Triangle& t, int i, bool& shares_edge) const;

  /** \brief Set v's fan to \a merged (endpoints and state) and record corner x -> y. */
  void commit(VertexIndex v, const VertexFan& merged, VertexIndex x, VertexIndex y);

  std::vector<VertexFan> fans_;
  std::vector<Corner> overflow_;
  Triangles triangles_;
};

} // namespace pcl_consensus
