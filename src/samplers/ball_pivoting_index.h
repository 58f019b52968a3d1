/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (not installed): the flat index the ball-pivoting runs share, the pivot run as
 * a plain function, and the index build over a PCL cloud (docs/design.md §5.1).
 */
#pragma once

#include <pcl_consensus/ball_pivoting.h>

#include <pcl/point_cloud.h>
#include <pcl/types.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace pcl_consensus {

/** \brief Points, unit normals and a static kd-tree, built once and then shared read-only
 * by any number of concurrent ball-pivoting runs (docs/design.md §5.1).
 *
 * Points are stored in kd-tree leaf order (spatially coherent, so the pivot loop walks
 * memory that is close together); cloudIndex() maps a stored point back to the index of
 * the input cloud it came from. Building costs O(n log n) time and ~70 bytes per point
 * (~10 of them the kd cells and leaf map of the hinted radiusSearch(), ~18 the
 * coordinates again as three arrays and the subtree spans of the 4-wide SSE2 scan);
 * every query is read-only, so one index can serve many threads.
 */
class BallPivotingIndex
{
public:
  using Ptr = std::shared_ptr<BallPivotingIndex>;
  using ConstPtr = std::shared_ptr<const BallPivotingIndex>;

  /** \brief Build from parallel arrays. \a normals must be unit length, \a cloud_indices
   * gives each point's index in the input cloud. Replaces any previous content.
   * \a threads (default 1) build the subtrees of large nodes side by side; the index is
   * the same for any count.
   */
  void build(const std::vector<Eigen::Vector3f>& points,
             const std::vector<Eigen::Vector3f>& normals,
             const std::vector<VertexIndex>& cloud_indices, unsigned threads = 1);

  std::size_t size() const { return points_.size(); }
  bool empty() const { return points_.empty(); }
  const Eigen::Vector3f& point(std::uint32_t i) const { return points_[i]; }
  /** \brief Coordinate \a axis (0–2) of stored point \a i from the three arrays the
   * radius search scans: what a caller reads right after a query is then in cache. */
  float coordinate(int axis, std::uint32_t i) const
  {
    return (axis == 0 ? xs_ : axis == 1 ? ys_ : zs_)[i];
  }
  const Eigen::Vector3f& normal(std::uint32_t i) const { return normals_[i]; }
  VertexIndex cloudIndex(std::uint32_t i) const { return cloud_indices_[i]; }

  /** \brief Indices (into this index) of every point within \a radius of \a center, in a
   * deterministic order. \a out is cleared first; it only allocates when it must grow, so
   * a reused buffer makes the query allocation-free.
   */
  void radiusSearch(const Eigen::Vector3f& center, float radius,
                    std::vector<std::uint32_t>& out) const;

  /** \brief radiusSearch() started near stored point \a hint instead of at the root:
   * it climbs from \a hint's leaf to the first node whose kd cell holds the whole query
   * ball (no point outside that subtree can be within \a radius) and descends from there.
   * Same points in the same order (ascending index) as radiusSearch(); a hint far from
   * \a center only climbs to the root. For the small queries of ball pivoting, centred
   * next to a known point, this skips most of the ~50 node tests (and their mispredicted
   * branches) of a descent from the root. */
  void radiusSearch(std::uint32_t hint, const Eigen::Vector3f& center, float radius,
                    std::vector<std::uint32_t>& out) const;

  /** \brief The hinted radiusSearch() into a buffer that only grows: the result is
   * buffer[0, n) for the returned n, the elements past it are scratch. A loop of queries
   * into one buffer then never zero-fills a regrown vector (radiusSearch() shrinks \a out
   * to each result, so the next larger one grows it again: ~7% of a small query). */
  std::size_t radiusSearchInto(std::uint32_t hint, const Eigen::Vector3f& center,
                               float radius, std::vector<std::uint32_t>& buffer) const;

  /** \brief Distances from point \a i to its \a k nearest other points, ascending, into
   * \a out (fewer when the index is smaller). O(log n + k) expected per call.
   */
  void nearestDistances(std::uint32_t i, unsigned k, std::vector<float>& out) const;

  /** \brief Store each point's local spacing: its distance to its \a k-th nearest other
   * point (k ≥ 1). O(n k log n) once, on \a threads threads (default 1; the result does
   * not depend on it); used by BallPivotingOptions::max_spacing_ratio.
   */
  void computeSpacing(unsigned k, unsigned threads = 1);

  /** \brief Whether computeSpacing() has run since the last build(). */
  bool hasSpacing() const { return !spacing_.empty() && spacing_.size() == size(); }

  /** \brief Local spacing of point \a i (0 without computeSpacing()). */
  float spacing(std::uint32_t i) const { return hasSpacing() ? spacing_[i] : 0.f; }

  /** \brief The k of the stored spacings (0 without computeSpacing()). */
  unsigned spacingK() const { return hasSpacing() ? spacing_k_ : 0; }

  /** \brief Store each point's local scale: the median spacing of the points within
   * twice its own spacing (~30 points; a smooth estimate of the sampling density that a
   * single noisy or border spacing does not move), divided by the median of these over
   * the cloud. So the scale is ~1 everywhere on an even sampling and follows the density
   * where it varies (~2 where the points are 4× sparser per area). Needs
   * computeSpacing() first (else does nothing); a point whose neighbourhood holds only
   * duplicates gets scale 1. O(n k) for the ~30 points k read per point, once; used by
   * BallPivotingOptions::scale_with_spacing. On \a threads threads (default 1; the
   * result does not depend on it). */
  void computeScale(unsigned threads = 1);

  /** \brief Whether computeScale() has run since the last build() / computeSpacing(). */
  bool hasScale() const { return !scale_.empty() && scale_.size() == size(); }

  /** \brief Local scale of point \a i (1 without computeScale()). */
  float scale(std::uint32_t i) const { return hasScale() ? scale_[i] : 1.f; }

  /** \brief The spacing a scale of 1 stands for: the median of the points' smoothed
   * spacings (cloud units; 0 without computeScale()). */
  float referenceSpacing() const { return hasScale() ? reference_spacing_ : 0.f; }

private:
  // lo and hi are each followed by a 0 so that a 4-wide load of either reads a normal
  // float in its unused lane (an index read as a float is denormal: a slow SSE assist).
  // One cache line per node: a query's box test and the span it scans read one line.
  struct alignas(64) Node
  {
    Eigen::Vector3f lo; ///< bounding box of the node's points (prunes queries)
    float pad_lo = 0.f;
    Eigen::Vector3f hi;
    float pad_hi = 0.f;
    std::uint32_t begin = 0; ///< first point (leaves) / left child (inner)
    std::uint32_t end = 0;   ///< one past the last point (leaves) / right child (inner)
    /// the span [first, last) of the subtree's points (contiguous: leaf order)
    std::uint32_t first = 0, last = 0;
    bool leaf = true;
  };

  /** The kd cell of a node (the region its splits give it, unbounded at the root): a
   * point outside the node's subtree is never strictly inside it. */
  struct Cell
  {
    Eigen::Vector3f lo;
    float pad_lo = 0.f; ///< see Node
    Eigen::Vector3f hi;
    float pad_hi = 0.f;
    std::uint32_t parent = 0; ///< parent node (the root's is itself)
  };

  /** Node \a id over order[begin, end) and its subtree, whose ids follow it in preorder
   * (\a sizes: nodes per subtree size, see build()); large subtrees as OpenMP tasks. */
  void buildNode(std::vector<std::uint32_t>& order, std::uint32_t begin,
                 std::uint32_t end, std::uint32_t id,
                 const std::vector<Eigen::Vector3f>& points,
                 const std::vector<std::pair<std::uint32_t, std::uint32_t>>& sizes);
  /** Spans, cells, parents and leaf_of_ from the built tree. O(nodes + n). */
  void buildCells();
  /** The first node up from stored point \a hint's leaf whose kd cell holds the ball of
   * \a radius about \a center (the root when none does, or \a hint is out of range):
   * no point outside its subtree is within \a radius. O(depth) 4-wide compares. */
  std::uint32_t climb(std::uint32_t hint, const Eigen::Vector3f& center,
                      float radius) const;
  /** Depth-first search of the subtree at \a root (left first: ascending index) into
   * out[0, n) for the returned n; \a out only grows. */
  std::size_t searchFrom(std::uint32_t root, const Eigen::Vector3f& center, float radius,
                         std::vector<std::uint32_t>& out) const;

  std::vector<Eigen::Vector3f> points_;
  std::vector<Eigen::Vector3f> normals_;
  std::vector<VertexIndex> cloud_indices_;
  std::vector<float> spacing_; ///< k-th neighbour distance per point, or empty
  unsigned spacing_k_ = 0;
  std::vector<float> scale_; ///< smoothed spacing / reference_spacing_, or empty
  float reference_spacing_ = 0.f;
  std::vector<Node> nodes_;
  std::vector<Cell> cells_;            ///< per node, for the hinted search
  std::vector<std::uint32_t> leaf_of_; ///< per point: its leaf node
  /// points_ as three arrays (+3 floats of padding) for the 4-wide distance test
  std::vector<float> xs_, ys_, zs_;
};

/** \brief Ball pivoting (Bernardini et al. 1999) over a prebuilt index, as a plain
 * function.
 *
 * \a radii must be ascending (BallPivoting::normaliseRadii sorts and checks them). At
 * each radius every border edge left by the smaller radii is pivoted again with the
 * larger ball, then new seeds are searched over all still unused points. The first point
 * the rolling ball touches wins (co-spherical ties are tried in angle order; the points
 * read are those near the ball's path, grown until the hit is provably the first), and
 * its triangle is kept only if its normal agrees with the three vertex normals and its
 * ball is empty. A seed at v tries the triangles of v with pairs of its 32 nearest unused
 * neighbours within 2r, nearest pairs first. With options.max_spacing_ratio set, each
 * ball's radius is min(r, ratio × local spacing) instead of r.
 *
 * Guarantees of the output, by construction: triangles index the input cloud
 * (BallPivotingIndex::cloudIndex) and face the way the input normals point; no edge has a
 * third face; no two faces share a half-edge direction; no face is ever added at a vertex
 * whose fan has closed (an interior vertex), and no unused point within r of an interior
 * vertex — one lying on that vertex's fan — seeds a new sheet later; every circumradius
 * is ≤ the ball radius and every ball holds no other indexed point deeper than 1e-5·r
 * (the radius of that ball: r, or less under max_spacing_ratio).
 * Fronts that meet at a vertex give it a second fan for a while (Bernardini's join);
 * the fans merge once the fronts close around it, and the few vertices that still have
 * several fans at the end keep only their largest one, so no output vertex is a bow-tie.
 *
 * Thread-safe: all working state is local, so concurrent calls may share one index.
 * Cost: O(n + F · k) per radius for F triangles and k points read per pivot: the points
 * near the ball's path (a few times r/s for spacing s, grown until the first hit is
 * exact), the whole 2r neighbourhood only for edges the ball rolls off; memory O(n + F).
 * \a out is cleared first; \a stats (when given) is overwritten. Returns false (with \a
 * out empty) when \a radii is empty or holds a value that is not finite and positive;
 * never throws.
 */
bool ballPivot(const BallPivotingIndex& index, const std::vector<double>& radii,
               const BallPivotingOptions& options, Triangles& out,
               BallPivotingStats* stats = nullptr);

/** \brief Build the flat index over \a cloud (restricted to \a indices when not null).
 * The points are collectUsablePoints()'s (usable_points.h: the one rule of every
 * sampler); how many were skipped, and how many indices lay outside the cloud (the
 * caller's error), through \a skipped and \a out_of_range when given. O(n log n), on
 * \a threads (BallPivotingIndex::build). Usable once for many ballPivot() calls.
 * Instantiated for the precompiled point types (src/samplers/ball_pivoting.cpp).
 */
template <typename PointNT>
void buildBallPivotingIndex(const pcl::PointCloud<PointNT>& cloud,
                            const pcl::Indices* indices, BallPivotingIndex& index,
                            std::size_t* skipped = nullptr,
                            std::size_t* out_of_range = nullptr, unsigned threads = 1);

} // namespace pcl_consensus
