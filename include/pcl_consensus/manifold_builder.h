/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

namespace pcl_consensus {

/** \brief Result of testing a triangle against the current mesh M (docs/design.md §4.3).
 */
enum class AddStatus : std::uint8_t
{
  Addable,     ///< can be added now
  NotYet,      ///< would give a vertex a second fan (bow-tie); may become addable later
  Incompatible ///< can never be added: interior edge/vertex, orientation clash, or in M
};

/** \brief Detailed outcome of ManifoldBuilder::classify(). */
struct Classification
{
  AddStatus status = AddStatus::Incompatible; ///< the three-way verdict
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
  using Ptr = std::shared_ptr<ManifoldBuilder>; ///< shared pointer

  /** \brief Fan state of a vertex. */
  enum class Fan : std::uint8_t
  {
    Empty, ///< no face uses the vertex
    Open,  ///< a chain of faces from a first to a last neighbour (a border vertex)
    Closed ///< the faces go all the way round (an interior vertex)
  };

  /** \brief Empty mesh over \a num_vertices vertices (see reset()).
   * \param[in] num_vertices the vertex count, default 0 */
  explicit ManifoldBuilder(std::size_t num_vertices = 0) { reset(num_vertices); }

  /** \brief Empty mesh over \a num_vertices vertices.
   * \param[in] num_vertices the vertex count; every vertex index must be below it */
  void reset(std::size_t num_vertices);

  /** \brief The vertex count. \return the count given to reset() */
  std::size_t getNumberOfVertices() const { return fans_.size(); }

  /** \brief The three-way test of §4.3, without the grow-mode edge requirement (the
   * caller combines status with shares_edge). Vertices must be < getNumberOfVertices().
   * \param[in] t the candidate, vertices < getNumberOfVertices()
   * \return the verdict and its details
   */
  Classification classify(const Triangle& t) const;

  /** \brief Can \a t1 and \a t2 be added together (both compatible with M and with each
   * other, every vertex ending with one fan)? Either alone may be NotYet.
   * \param[in] t1 the first triangle
   * \param[in] t2 the second triangle
   * \return true when both can be added together
   */
  bool canAddPair(const Triangle& t1, const Triangle& t2) const;

  /** \brief Add a triangle; precondition classify(t).status == AddStatus::Addable.
   * \param[in] t the triangle, stored as given (not canonicalised) */
  void add(const Triangle& t);

  /** \brief Add two triangles at once; precondition canAddPair(t1, t2).
   * \param[in] t1 the first triangle
   * \param[in] t2 the second triangle */
  void addPair(const Triangle& t1, const Triangle& t2);

  /** \brief Add a constraint triangle (docs/design.md §4.7) if it is compatible with M:
   * unlike add(), it may start a further fan at a vertex (a subset of a manifold mesh,
   * such as the kept triangles of a tiling band, has such bow-ties until the gaps are
   * filled). Later faces may extend or join those fans; a fan may close only when it is
   * the vertex's only one. Returns false, changing nothing, when incompatible, when it
   * would close one of several fans, or beyond 16 fans at a vertex.
   * \param[in] t the constraint triangle
   * \return true when it was added
   */
  bool addConstraint(const Triangle& t);

  /** \brief Number of separate fans at \a v (0, 1, or more after constraints).
   * \param[in] v a vertex, < getNumberOfVertices()
   * \return the fan count */
  int getNumberOfFans(VertexIndex v) const;

  /** \brief Triangles of M in insertion order, as given.
   * \return the faces of M */
  const Triangles& getTriangles() const { return triangles_; }

  /** \brief Number of faces of M. \return the face count */
  std::size_t size() const { return triangles_.size(); }

  /** \brief Fan state of a vertex.
   * \param[in] v a vertex, < getNumberOfVertices() (not checked)
   * \return empty, open or closed */
  Fan getFan(VertexIndex v) const { return fans_[v].state; }

  /** \brief True when some face of M uses \a v.
   * \param[in] v a vertex, < getNumberOfVertices() (not checked)
   * \return true when \a v has a face */
  bool isUsed(VertexIndex v) const { return fans_[v].state != Fan::Empty; }

  /** \brief True when \a v's fan is closed.
   * \param[in] v a vertex, < getNumberOfVertices() (not checked)
   * \return true when \a v is interior */
  bool isInterior(VertexIndex v) const { return fans_[v].state == Fan::Closed; }

  /** \brief True when the directed edge a->b belongs to a face of M. O(deg(a)).
   * \param[in] a the edge's start
   * \param[in] b the edge's end
   * \return true when a face of M has a->b */
  bool hasDirectedEdge(VertexIndex a, VertexIndex b) const;

  /** \brief True when M contains t with this orientation (any rotation). O(deg).
   * \param[in] t the oriented triangle looked for
   * \return true when it is a face of M */
  bool contains(const Triangle& t) const;

  /** \brief Neighbours of \a v around its fan, in order (first .. last); O(deg²). For
   * tests and diagnostics, not for inner loops.
   * \param[in] v a vertex, < getNumberOfVertices()
   * \return the neighbours; empty for an unused vertex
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
    bool multi = false;     ///< several open fans, kept in multi_fans_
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

  static constexpr int kMaxFans = 16;

  /** \brief The two ends of an open fan. */
  struct Ends
  {
    VertexIndex first;
    VertexIndex last;
  };

  /** \brief All fans of one vertex, copied out for a merge. */
  struct FanSet
  {
    Ends ends[kMaxFans];
    int count = 0;
    bool closed = false;
  };

  /** \brief One open fan or none plus one arc p -> q (the hot path). */
  static bool attachFast(const VertexFan& fan, VertexIndex p, VertexIndex q, Ends& out,
                         Fan& state);

  /** \brief Attach the chain p -> ... -> q to the fans in \a f: extend one, join two,
   * close the only one, or (allow_new, or no fan yet) start a new one.
   */
  static bool attach(FanSet& f, VertexIndex p, VertexIndex q, bool allow_new);

  void loadFans(VertexIndex v, FanSet& f) const;

  void storeFans(VertexIndex v, const FanSet& f);

  /** \brief Fans of v after the arcs a[0..n) (n = 1 or 2, from distinct faces). Only fan
   * endpoints matter: the edge tests rule out the rest.
   */
  bool mergeAt(VertexIndex v, const Corner* arcs, int n, bool allow_new,
               FanSet& out) const;

  /** \brief Calls f(v, arcs, m) for every vertex v of faces tris[0..n) (n = 1 or 2),
   * once, with its m arcs from those faces; stops when f returns false.
   */
  template <typename F> static bool forEachVertexArcs(const Triangle* tris, int n, F&& f);

  /** \brief Would every vertex accept faces tris[0..n) together? */
  bool canMergeAll(const Triangle* tris, int n, bool allow_new) const;

  /** \brief Add faces tris[0..n); precondition canMergeAll(tris, n, allow_new). */
  void applyAll(const Triangle* tris, int n, bool allow_new);

  /** \brief Degenerate-free, no closed vertex, no clash with M (edge and face tests). */
  bool compatibleWithM(const Triangle& t) const;

  /** \brief Edge and face tests of \a t at vertex slot \a i; false when incompatible. */
  bool edgeTestsAt(const Triangle& t, int i, bool& shares_edge) const;

  /** \brief Record corner x -> y at v. */
  void pushCorner(VertexIndex v, VertexIndex x, VertexIndex y);

  std::vector<VertexFan> fans_;
  std::vector<Corner> overflow_;
  std::unordered_map<VertexIndex, std::vector<Ends>> multi_fans_; ///< constraint bow-ties
  Triangles triangles_;
};

} // namespace pcl_consensus
