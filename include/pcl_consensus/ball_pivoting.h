/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/guarded_reconstruction.h>
#include <pcl_consensus/progress.h>
#include <pcl_consensus/triangle.h>

#include <pcl/Vertices.h>
#include <pcl/surface/reconstruction.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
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
  using Ptr = std::shared_ptr<BallPivotingIndex>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const BallPivotingIndex>; ///< shared pointer to const

  /** \brief Build from parallel arrays. \a normals must be unit length, \a cloud_indices
   * gives each point's index in the input cloud. Replaces any previous content.
   * \a threads (default 1) build the subtrees of large nodes side by side; the index is
   * the same for any count.
   * \param[in] points the positions (cloud units)
   * \param[in] normals one unit normal per point
   * \param[in] cloud_indices one input-cloud index per point
   * \param[in] threads build threads, default 1 (the result does not depend on it)
   */
  void build(const std::vector<Eigen::Vector3f>& points,
             const std::vector<Eigen::Vector3f>& normals,
             const std::vector<VertexIndex>& cloud_indices, unsigned threads = 1);

  /** \brief Number of stored points. \return the point count of the last build() */
  std::size_t size() const { return points_.size(); }
  /** \brief Whether the index holds no point. \return true before build() or after an
   * empty one */
  bool empty() const { return points_.empty(); }
  /** \brief Position of a stored point.
   * \param[in] i stored index, < size() (not checked)
   * \return the position in cloud units */
  const Eigen::Vector3f& point(std::uint32_t i) const { return points_[i]; }
  /** \brief Coordinate \a axis (0–2) of stored point \a i from the three arrays the
   * radius search scans: what a caller reads right after a query is then in cache.
   * \param[in] axis 0 = x, 1 = y, 2 = z
   * \param[in] i stored index, < size() (not checked)
   * \return the coordinate in cloud units */
  float coordinate(int axis, std::uint32_t i) const
  {
    return (axis == 0 ? xs_ : axis == 1 ? ys_ : zs_)[i];
  }
  /** \brief Unit normal of a stored point.
   * \param[in] i stored index, < size() (not checked)
   * \return the normal given to build() */
  const Eigen::Vector3f& normal(std::uint32_t i) const { return normals_[i]; }
  /** \brief The input-cloud index a stored point came from.
   * \param[in] i stored index, < size() (not checked)
   * \return the index given to build() for it */
  VertexIndex cloudIndex(std::uint32_t i) const { return cloud_indices_[i]; }

  /** \brief Indices (into this index) of every point within \a radius of \a center, in a
   * deterministic order. \a out is cleared first; it only allocates when it must grow, so
   * a reused buffer makes the query allocation-free.
   * \param[in] center the query centre (cloud units)
   * \param[in] radius the query radius (cloud units); points at exactly it are included
   * \param[out] out the stored indices found, ascending
   */
  void radiusSearch(const Eigen::Vector3f& center, float radius,
                    std::vector<std::uint32_t>& out) const;

  /** \brief radiusSearch() started near stored point \a hint instead of at the root:
   * it climbs from \a hint's leaf to the first node whose kd cell holds the whole query
   * ball (no point outside that subtree can be within \a radius) and descends from there.
   * Same points in the same order (ascending index) as radiusSearch(); a hint far from
   * \a center only climbs to the root. For the small queries of ball pivoting, centred
   * next to a known point, this skips most of the ~50 node tests (and their mispredicted
   * branches) of a descent from the root.
   * \param[in] hint a stored point near \a center (any value is safe)
   * \param[in] center the query centre (cloud units)
   * \param[in] radius the query radius (cloud units)
   * \param[out] out the stored indices found, ascending */
  void radiusSearch(std::uint32_t hint, const Eigen::Vector3f& center, float radius,
                    std::vector<std::uint32_t>& out) const;

  /** \brief The hinted radiusSearch() into a buffer that only grows: the result is
   * buffer[0, n) for the returned n, the elements past it are scratch. A loop of queries
   * into one buffer then never zero-fills a regrown vector (radiusSearch() shrinks \a out
   * to each result, so the next larger one grows it again: ~7% of a small query).
   * \param[in] hint a stored point near \a center (any value is safe)
   * \param[in] center the query centre (cloud units)
   * \param[in] radius the query radius (cloud units)
   * \param[in,out] buffer receives the result in [0, n); grows, never shrinks
   * \return n, the number of points found */
  std::size_t radiusSearchInto(std::uint32_t hint, const Eigen::Vector3f& center,
                               float radius, std::vector<std::uint32_t>& buffer) const;

  /** \brief Distances from point \a i to its \a k nearest other points, ascending, into
   * \a out (fewer when the index is smaller). O(log n + k) expected per call.
   * \param[in] i stored index of the query point, < size()
   * \param[in] k how many neighbours
   * \param[out] out the distances (cloud units), ascending
   */
  void nearestDistances(std::uint32_t i, unsigned k, std::vector<float>& out) const;

  /** \brief Store each point's local spacing: its distance to its \a k-th nearest other
   * point (k ≥ 1). O(n k log n) once, on \a threads threads (default 1; the result does
   * not depend on it); used by BallPivotingOptions::max_spacing_ratio.
   * \param[in] k which neighbour's distance is the spacing, >= 1
   * \param[in] threads worker threads, default 1
   */
  void computeSpacing(unsigned k, unsigned threads = 1);

  /** \brief Whether computeSpacing() has run since the last build().
   * \return true when spacing() holds real values */
  bool hasSpacing() const { return !spacing_.empty() && spacing_.size() == size(); }

  /** \brief Local spacing of point \a i.
   * \param[in] i stored index, < size()
   * \return the distance to its k-th nearest point (cloud units); 0 without
   * computeSpacing() */
  float spacing(std::uint32_t i) const { return hasSpacing() ? spacing_[i] : 0.f; }

  /** \brief The k of the stored spacings.
   * \return the k given to computeSpacing(), 0 without it */
  unsigned spacingK() const { return hasSpacing() ? spacing_k_ : 0; }

  /** \brief Store each point's local scale: the median spacing of the points within
   * twice its own spacing (~30 points; a smooth estimate of the sampling density that a
   * single noisy or border spacing does not move), divided by the median of these over
   * the cloud. So the scale is ~1 everywhere on an even sampling and follows the density
   * where it varies (~2 where the points are 4× sparser per area). Needs
   * computeSpacing() first (else does nothing); a point whose neighbourhood holds only
   * duplicates gets scale 1. O(n k) for the ~30 points k read per point, once; used by
   * BallPivotingOptions::scale_with_spacing. On \a threads threads (default 1; the
   * result does not depend on it).
   * \param[in] threads worker threads, default 1 */
  void computeScale(unsigned threads = 1);

  /** \brief Whether computeScale() has run since the last build() / computeSpacing().
   * \return true when scale() holds real values */
  bool hasScale() const { return !scale_.empty() && scale_.size() == size(); }

  /** \brief Local scale of point \a i.
   * \param[in] i stored index, < size()
   * \return its smoothed spacing over referenceSpacing() (dimensionless); 1 without
   * computeScale() */
  float scale(std::uint32_t i) const { return hasScale() ? scale_[i] : 1.f; }

  /** \brief The spacing a scale of 1 stands for: the median of the points' smoothed
   * spacings.
   * \return that spacing in cloud units; 0 without computeScale() */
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

/** \brief Parameters of one ball-pivoting run besides its radii. */
struct BallPivotingOptions
{
  /** Largest angle (radians) allowed between a triangle's normal and each of its three
   * vertex normals. Default π/2: every vertex normal must point to the triangle's front.
   */
  double max_normal_angle = 1.5707963267948966;
  /** An edge whose hit fails only for topological reasons (a third face on an edge, or
   * closing one of several fans of a vertex) goes back to the end of the queue up to 3
   * times; with this on it also gets up to two more tries at the end of each radius,
   * after the fronts around it have moved. Default true; costs at most two extra pivots
   * per such edge (rare: ~20 on the bunny). */
  bool retry_topological_failures = true;
  /** Polled before every 4096 seed candidates and every 4096 pivots; a stop makes
   * ballPivot() return false with no triangle. Default none. */
  const RunControl* control = nullptr;
  /** When > 0, the ball at a pivot or seed has radius min(r, ratio × s), s the largest
   * local spacing (BallPivotingIndex::computeSpacing) of the points it rests on; the
   * index must hold spacings, else this is ignored. A ball many times larger than the
   * local spacing reads O((r/s)²) points per query and rarely finds an empty seed on a
   * noisy surface, which is what makes a fixed radius explode on dense parts of
   * variable-density input. Default 0 (off): every ball has the pass radius, the plain
   * algorithm. */
  double max_spacing_ratio = 0.0;
  /** When true, each radius r given to ballPivot() is the ball's radius where the local
   * scale (BallPivotingIndex::computeScale) is 1, i.e. where the cloud has its median
   * density; the ball at a pivot has radius r × the largest scale of the three points it
   * rests on, at a seed r × the seed point's scale (then capped by max_spacing_ratio).
   * Every ball then holds about as many points as a ball of radius r on the median
   * part of the cloud, so a pass costs about the same whatever the density variation,
   * and each part of the cloud is meshed with balls sized to its own spacing. On an even
   * sampling (scale ~1 everywhere) it changes little. The index must hold scales, else
   * this is ignored. Default false: every ball has the pass radius. */
  bool scale_with_spacing = false;
};

/** \brief What one ballPivot() call did, over all its radii.
 *
 * A pass is planned for balls near the local spacing: a query of radius 2r about a point
 * of a surface sampled at spacing r holds about kExpectedNeighbours points. A pivot or a
 * seed attempt that reads more than kOverfullMultiple times that many (the ball is ~8×
 * the local spacing or more: dense parts of a cloud whose density varies, or a radius
 * chosen far too large) is counted as overfull. The pivot itself reads only the points
 * near the ball's path (O(r/s) for spacing s), but border edges, failed pivots and seeds
 * still read the whole 2r neighbourhood (O((r/s)²)).
 */
struct BallPivotingStats
{
  /// Points a 2r query holds on a surface sampled at spacing r (the planning figure).
  static constexpr std::size_t kExpectedNeighbours = 16;
  /// How many times kExpectedNeighbours a query may read before it counts as overfull.
  static constexpr std::size_t kOverfullMultiple = 64;
  /// Points read above which a pivot or seed attempt is overfull (1024).
  static constexpr std::size_t kOverfullReads = kExpectedNeighbours * kOverfullMultiple;

  std::size_t pivots = 0;        ///< front edges pivoted
  std::size_t seed_attempts = 0; ///< unused points tried as seeds
  std::size_t points_read = 0;   ///< neighbours read by all pivots and seed attempts
  std::size_t overfull = 0;      ///< pivots and seed attempts above kOverfullReads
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
 * \param[in] index the points, normals and kd-tree (BallPivotingIndex::build)
 * \param[in] radii ball radii in cloud units, ascending
 * \param[in] options the run's other parameters
 * \param[out] out the triangles, indexing the input cloud
 * \param[out] stats the run's counts; may be null (default)
 * \return true on success (also when no triangle was found); false on invalid radii
 * or a stop through BallPivotingOptions::control
 */
bool ballPivot(const BallPivotingIndex& index, const std::vector<double>& radii,
               const BallPivotingOptions& options, Triangles& out,
               BallPivotingStats* stats = nullptr);

/** \brief Ball-pivoting surface reconstruction as a PCL class (docs/design.md §5.1, §6).
 *
 * Interpolates the input points: every output polygon is a triangle of input points whose
 * circumscribed ball of the current radius is empty. Needs oriented normals: they pick
 * the side the ball rolls on and the orientation of each triangle. With several radii it
 * runs Bernardini's multi-radius passes (the border is re-pivoted with each larger ball
 * and new seeds are searched at every radius, so regions the small ball cannot reach
 * still get meshed). The output is manifold and consistently oriented by construction.
 *
 * The class builds its own flat kd-tree (BallPivotingIndex) from the input; a search
 * method given through setSearchMethod() is not used. Points with a non-finite position
 * or normal, or a zero normal, are left out (a PCL_WARN says how many).
 * The (points, polygons) form returns the input points unchanged.
 *
 * \tparam PointNT a point type with xyz and normal fields (PointNormal,
 * PointXYZRGBNormal, PointXYZINormal are precompiled; define PCL_NO_PRECOMPILE for
 * others).
 */
template <typename PointNT> class BallPivoting : public GuardedReconstruction<PointNT>
{
public:
  using Ptr = std::shared_ptr<BallPivoting<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const BallPivoting<PointNT>>;
  using PointCloud = pcl::PointCloud<PointNT>; ///< the input cloud type
  using GuardedReconstruction<PointNT>::reconstruct;

  /** \brief No radius set; PCL's search tree is not needed (the class builds its own
   * index). */
  BallPivoting() { this->check_tree_ = false; } // our own index replaces PCL's tree_

  /** \brief One ball radius, in the cloud's units. Replaces any list. Default: none set;
   * reconstruct() fails with a PCL_ERROR until a radius is given.
   * \param[in] radius the ball radius, finite and > 0 (checked by reconstruct())
   */
  void setRadius(double radius) { radii_.assign(1, radius); }

  /** \brief Several radii (cloud units) for the multi-radius passes; they are used in
   * ascending order whatever the order given, duplicates are ignored.
   * \param[in] radii the ball radii, each finite and > 0 (checked by reconstruct())
   */
  void setRadii(const std::vector<double>& radii) { radii_ = radii; }

  /** \brief Stop request polled during the run (BallPivotingOptions::control); default
   * none. A stopped run returns no triangle after a PCL_ERROR "... cancelled".
   * \param[in] control the stop request; null for none */
  void setRunControl(const RunControl::Ptr& control) { control_ = control; }

  /** \brief The radii as given.
   * \return the radii of the last setRadius() / setRadii(), unsorted; empty by default */
  const std::vector<double>& getRadii() const { return radii_; }

  /** \brief Largest angle in radians between a triangle normal and each of its vertex
   * normals; in (0, π]. Default π/2.
   * \param[in] radians the angle in radians
   */
  void setMaxNormalAngle(double radians) { options_.max_normal_angle = radians; }
  /** \brief The normal-angle limit. \return the angle in radians (default π/2) */
  double getMaxNormalAngle() const { return options_.max_normal_angle; }

  /** \brief Retry edges that failed for topological reasons once per radius. Default on.
   * \param[in] retry true to retry (BallPivotingOptions::retry_topological_failures)
   */
  void setRetryTopologicalFailures(bool retry)
  {
    options_.retry_topological_failures = retry;
  }
  /** \brief Whether topological failures are retried. \return the setting, default true
   */
  bool getRetryTopologicalFailures() const { return options_.retry_topological_failures; }

  /** \brief Cap each ball at \a ratio × the local spacing (distance to the 6th nearest
   * neighbour) of the points it rests on (BallPivotingOptions::max_spacing_ratio). 0
   * (default) = off: the plain algorithm, every ball of a pass has its radius. When on,
   * reconstruct costs one more k-NN pass, O(n log n).
   * \param[in] ratio the cap as a multiple of the local spacing, >= 0; 0 = off
   */
  void setMaxSpacingRatio(double ratio) { options_.max_spacing_ratio = ratio; }
  /** \brief The spacing cap. \return the ratio, 0 (off) by default */
  double getMaxSpacingRatio() const { return options_.max_spacing_ratio; }

  /** \brief Run on the input (and indices) and return the triangles indexing the input
   * cloud, without building a PolygonMesh.
   * \param[out] triangles the mesh, indices into the input cloud (empty on failure)
   * \return true on success; false after a PCL_ERROR on bad input (no cloud, no or
   * invalid radii, no usable point) or a stop
   */
  bool reconstructTriangles(Triangles& triangles);

  /** \brief Pivots and seed attempts of the last run that read more than
   * BallPivotingStats::kOverfullReads points (balls far larger than the local spacing);
   * a run with any says so once in a PCL_WARN.
   * \return the count of the last run; 0 before the first run */
  std::size_t getOverfullPivots() const { return stats_.overfull; }

  /** \brief All counts of the last run.
   * \return the statistics, all 0 before the first run */
  const BallPivotingStats& getStats() const { return stats_; }

  /** \brief Build the flat index over \a cloud (restricted to \a indices when not null).
   * The points are collectUsablePoints()'s (usable_points.h: the one rule of every
   * sampler); how many were skipped, and how many indices lay outside the cloud (the
   * caller's error), through \a skipped and \a out_of_range when given. O(n log n),
   * on \a threads (BallPivotingIndex::build). Usable once for many ballPivot() calls.
   * \param[in] cloud the points and normals to index
   * \param[in] indices the points to use; null for the whole cloud
   * \param[out] index the index built (replaced)
   * \param[out] skipped points left out as unusable; may be null (default)
   * \param[out] out_of_range indices that lay outside the cloud; may be null (default)
   * \param[in] threads build threads, default 1
   */
  static void buildIndex(const PointCloud& cloud, const pcl::Indices* indices,
                         BallPivotingIndex& index, std::size_t* skipped = nullptr,
                         std::size_t* out_of_range = nullptr, unsigned threads = 1);

  /** \brief Check radii: at least one, all finite and > 0.
   * \param[in] in the radii as given
   * \param[out] out the radii sorted ascending, duplicates removed
   * \return true when \a in is valid; false otherwise (no message)
   */
  static bool normaliseRadii(const std::vector<double>& in, std::vector<double>& out);

protected:
  /** \brief Class name for PCL's messages. \return "BallPivoting" */
  std::string getClassName() const override { return "BallPivoting"; }

  /** \brief The mesh form of reconstruct() (PCL's hook; input checked by the guard).
   * \param[out] output the mesh, the input cloud as its vertices; empty on failure */
  void performReconstruction(pcl::PolygonMesh& output) override;

  /** \brief The (points, polygons) form of reconstruct() (PCL's hook).
   * \param[out] points the input points, unchanged
   * \param[out] polygons the triangles, indices into \a points; empty on failure */
  void performReconstruction(PointCloud& points,
                             std::vector<pcl::Vertices>& polygons) override;

  using pcl::SurfaceReconstruction<PointNT>::input_;
  using pcl::SurfaceReconstruction<PointNT>::indices_;

private:
  /** \brief Shared body of both performReconstruction forms. */
  bool run(std::vector<pcl::Vertices>& polygons);

  std::vector<double> radii_;
  BallPivotingOptions options_;
  RunControl::Ptr control_;
  BallPivotingStats stats_;
};

} // namespace pcl_consensus

#ifdef PCL_NO_PRECOMPILE
#include <pcl_consensus/impl/ball_pivoting.hpp>
#endif
