/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "core/geometry.h"
#include <pcl_consensus/triangle.h>
#include <pcl_consensus/triangle_filter.h>
#include <pcl_consensus/triangle_votes.h>

#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief Axis-aligned bounding box of a triangle, in the input's float coordinates (the
 * min/max of float coordinates are exact). */
struct TriangleBox
{
  float min[3] = {0.f, 0.f, 0.f};
  float max[3] = {0.f, 0.f, 0.f};

  /** \brief Box of positions[t[0..2]]; indices must be in range. */
  static TriangleBox of(const Triangle& t, const std::vector<Eigen::Vector3f>& positions);

  /** \brief Longest side. */
  float extent() const;
};

/** \brief A uniform hash grid of triangle bounding boxes: which stored boxes are near a
 * query box. The acceleration structure of TriangleClashFilter and countClashingFaces().
 *
 * Each box is registered in every cell it overlaps, after growing it by a margin of
 * 4·kIntersectionTolerance·extent on each side; queries grow theirs the same way, so two
 * boxes closer than the clash tests' tolerance τ always share a cell (equal coordinates
 * map to the same cell, hence exact contacts are never missed). Cells live in an open-
 * addressing table keyed by integer cell coordinates (64-bit, clamped: no overflow for
 * any cloud), and the ids of a cell in a singly linked list in one flat array, so
 * insertion and query allocate nothing once the arrays have grown. A box overlapping more
 * than getMaxCellsPerBox() cells is kept in a separate "large" list returned by every
 * query, and a query box that large returns every id: O(n), but rare in meshing where
 * triangles are local. Cost per query: O(cells overlapped + ids listed in them).
 */
class TriangleBoxGrid
{
public:
  /** \brief Empty grid, cells of \a cell_size (> 0, same unit as the positions) anchored
   * at \a origin (choose a point near the data: coordinates are taken relative to it).
   * Keeps allocated memory. A non-positive or non-finite cell size is replaced by 1.
   */
  void reset(double cell_size, const Eigen::Vector3d& origin);

  /** \brief Register box \a box under \a id (ids are caller-chosen, < 2^32 − 1, each
   * once).
   */
  void insert(std::uint32_t id, const TriangleBox& box);

  /** \brief Ids of the registered boxes that share a cell with \a box (each once, in no
   * particular order), into \a out (cleared first; reuse it to avoid allocation).
   */
  void query(const TriangleBox& box, std::vector<std::uint32_t>& out);

  /** \brief Per-caller scratch of the const query(): a stamp per id, to list each once.
   */
  struct QueryStamps
  {
    std::vector<std::uint32_t> stamp;
    std::uint32_t current = 0;
  };

  /** \brief query() that only reads the grid, so threads may query at once, each with
   * its own \a stamps (grown to the ids on first use: 4 bytes per registered id).
   */
  void query(const TriangleBox& box, std::vector<std::uint32_t>& out,
             QueryStamps& stamps) const;

  /** \brief Number of registered boxes. */
  std::size_t size() const { return ids_.size(); }

  double getCellSize() const { return cell_size_; }

  /** \brief Boxes overlapping more cells go to the large list; default 512. */
  void setMaxCellsPerBox(std::size_t cells) { max_cells_ = cells > 0 ? cells : 1; }
  std::size_t getMaxCellsPerBox() const { return max_cells_; }

private:
  struct Cell
  {
    std::int64_t x, y, z;
    std::uint32_t head; ///< first entry; kNone marks an empty slot
  };
  struct Entry
  {
    std::uint32_t id;
    std::uint32_t next;
  };
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  /** Cell range of \a box (grown by the margin); false when it exceeds max_cells_. */
  bool cellRange(const TriangleBox& box, std::int64_t lo[3], std::int64_t hi[3]) const;
  std::size_t findSlot(std::int64_t x, std::int64_t y, std::int64_t z) const;
  void growTable();
  static void mark(std::uint32_t id, std::vector<std::uint32_t>& out,
                   QueryStamps& stamps);

  double cell_size_ = 1.0;
  double inv_cell_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  std::size_t max_cells_ = 512;
  std::vector<Cell> table_;
  std::size_t used_ = 0;
  std::vector<Entry> entries_;
  std::vector<std::uint32_t> large_; ///< ids of boxes over too many cells
  std::vector<std::uint32_t> ids_;   ///< every registered id (for oversized queries)
  std::uint32_t max_id_ = 0;         ///< largest registered id + 1
  QueryStamps stamps_;               ///< of the non-const query()
};

/** \brief Geometric clash rejection for the consensus extraction (docs/design.md §4.3
 * last point, issue 2): a candidate is vetoed when it clashes with a triangle already in
 * M — intersects one sharing no vertex, overlaps one sharing a vertex beyond that vertex,
 * or folds onto one sharing an edge (see geometry::classifyClash() for the exact rules
 * and tolerances). On raw multi-scan data this keeps overlapping layers from producing a
 * self-intersecting mesh.
 *
 * Only triangles about to be added are tested (accept()), against the triangles of M near
 * them, found with a TriangleBoxGrid of M's boxes: ~O(1) per call on meshes with local
 * triangles (a few cells, a few tens of neighbours, most rejected by their box), no
 * allocation once warmed up. Memory: ~72 bytes per triangle of M plus the grid.
 *
 * Usage:
 * \code
 * auto filter = std::make_shared<TriangleClashFilter>(positions);
 * extractor.setFilter(filter);
 * extractor.extract(votes, triangles, scores);
 * \endcode
 * Not thread-safe (one filter per extraction).
 */
class TriangleClashFilter : public TriangleFilter
{
public:
  using Ptr = std::shared_ptr<TriangleClashFilter>;
  using ConstPtr = std::shared_ptr<const TriangleClashFilter>;

  /** \brief Filter over vertex \a positions (vertex i of a triangle is positions[i]). */
  explicit TriangleClashFilter(std::vector<Eigen::Vector3f> positions);

  /** \brief Filter over the xyz of \a cloud (any PCL point type with x, y, z). */
  template <typename PointT>
  explicit TriangleClashFilter(const pcl::PointCloud<PointT>& cloud) :
    TriangleClashFilter(positionsOf(cloud))
  {}

  /** \brief Fold angle of the shared-vertex and shared-edge tests, radians in [0, π/2];
   * default geometry::kDefaultFoldAngle (1°). */
  void setFoldAngle(double radians);
  double getFoldAngle() const { return fold_angle_; }

  /** \brief Grid cell size in the positions' unit; 0 (default) = automatic: chosen in
   * reset() as getCellSizeFactor() × the mean edge length of the candidates. A cell about
   * twice a typical edge puts a triangle in ~2–8 cells with a few tens of neighbours.
   */
  void setCellSize(double size) { cell_size_ = size > 0.0 ? size : 0.0; }
  double getCellSize() const { return cell_size_; }

  /** \brief Factor of the automatic cell size; default 2, must be > 0. */
  void setCellSizeFactor(double factor)
  {
    cell_size_factor_ = factor > 0.0 ? factor : 2.0;
  }
  double getCellSizeFactor() const { return cell_size_factor_; }

  /** \brief Cell size in use (after reset(), or the fallback before the first reset). */
  double getEffectiveCellSize() const { return grid_.getCellSize(); }

  /** \brief Threads of reset()'s clash table; default 1, 0 = all.
   *
   * With 1 thread a candidate is tested against M's grid when the extraction is about to
   * add it: work only for the candidates it reaches. With more, reset() may find every
   * clashing pair among the candidates at once — each unordered pair tested once, the
   * candidates split over the threads, in Morton order — and acceptCandidates() then
   * only asks whether a partner of the candidate is in M: O(partners), no geometry. It
   * does so when that pays, i.e. when there are at most
   * getMaxTableCandidatesPerFace() candidates per expected face (2 per vertex used): the
   * table tests every candidate, also those the extraction never reaches. The decisions
   * are the same either way (classifyClash() is symmetric: it orders the pair by
   * canonical key), so the mesh does not depend on this setting; pair-test counts and
   * getLastClash() on a rejection may. The table costs ~40 bytes per candidate and 8 per
   * clashing pair.
   */
  void setThreads(unsigned threads) { threads_ = threads; }
  unsigned getThreads() const { return threads_; }

  /** \brief Candidates per expected face (2 per vertex the candidates use) up to which
   * reset() builds the clash table when it has threads (see setThreads()); default 1.2.
   * Measured (CPU of the table against the lazy filter's): 1.0× at 1.04 candidates per
   * face (tangent Delaunay on the shared scans), 2.6× at 1.35 (a BPA sweep on the Kinect
   * frame); on two threads the table wins below 2×. Infinity: always, 0: never.
   */
  void setMaxTableCandidatesPerFace(double ratio) { table_ratio_ = ratio; }
  double getMaxTableCandidatesPerFace() const { return table_ratio_; }

  /** \brief Did the last reset() build the clash table (see setThreads())? */
  bool hasClashTable() const { return table_; }

  const std::vector<Eigen::Vector3f>& getPositions() const { return positions_; }

  /** \brief The triangles inserted since the last reset(), in order (= M). */
  const Triangles& getMesh() const { return mesh_; }

  /** \brief Triangle–triangle tests run by reset() (the clash table) and accept() since
   * the last reset(). */
  std::size_t getNumberOfPairTests() const { return pair_tests_; }

  /** \brief Calls of accept() that returned false since the last reset(). */
  std::size_t getNumberOfRejections() const { return rejections_; }

  /** \brief Why the last rejecting accept() rejected (None if it was invalid input). */
  geometry::ClashType getLastClash() const { return last_clash_; }

  /** \brief Clears M and sets the grid up for \a candidates (cell size, see
   * setCellSize()). O(C) for the mean edge length; with more than one thread also the
   * clash table of the candidates (see setThreads()): O(C · near candidates) over the
   * threads.
   */
  void reset(const std::vector<VotedTriangle>& candidates) override;

  /** \brief True when none of \a tris[0..n) clashes with M nor (n = 2) with the other.
   * Triangles with an out-of-range index or a non-finite position are rejected (reported
   * once per reset() with PCL_WARN), as are n ∉ {1, 2}.
   */
  bool accept(const Triangle* tris, std::size_t n) override;

  /** \brief Record \a t as part of M (ignored, with PCL_WARN, when invalid). */
  void insert(const Triangle& t) override;

  /** \brief accept() of candidates[ids[i]] of the last reset() (see setThreads()); an id
   * out of range, or a triangle that is not that candidate, is answered by accept().
   */
  bool acceptCandidates(const Triangle* tris, const std::uint32_t* ids,
                        std::size_t n) override;

  /** \brief insert() of candidates[id] of the last reset(). */
  void insertCandidate(const Triangle& t, std::uint32_t id) override;

  std::string getClassName() const override { return "TriangleClashFilter"; }

private:
  template <typename PointT>
  static std::vector<Eigen::Vector3f> positionsOf(const pcl::PointCloud<PointT>& cloud)
  {
    std::vector<Eigen::Vector3f> p;
    p.reserve(cloud.size());
    for (const PointT& pt : cloud.points)
      p.emplace_back(pt.x, pt.y, pt.z);
    return p;
  }

  bool valid(const Triangle& t) const;
  void warnInvalid(const Triangle& t, const char* where);
  /** Clash type of t against M (None if no clash); \a id: t is that candidate of the
   * clash table (kNoId: not known to be one). */
  geometry::ClashType clashWithMesh(const Triangle& t, std::uint32_t id);
  /** Clash type of t against the triangles of M in grid_ (all of M without a table, the
   * ones not from the table with one). */
  geometry::ClashType clashWithGrid(const Triangle& t);
  /** First clash of t (box \a box) with tris[k], k in \a near unless skip(k), each
   * after the exact box rejection (box_of(k), extent_of(k): tris[k]'s box and its
   * extent); None if none. */
  template <typename BoxOf, typename ExtentOf, typename Skip>
  geometry::ClashType firstClash(const Triangle& t, const TriangleBox& box,
                                 const std::vector<std::uint32_t>& near, BoxOf box_of,
                                 ExtentOf extent_of, const Triangles& tris, Skip skip);
  /** The clash table of reset(): every clashing pair among the candidates. */
  void buildTable(const std::vector<VotedTriangle>& candidates, double cell);
  /** Id of a table candidate equal to \a t (kNoId if none or no table). */
  std::uint32_t tableId(const Triangle& t, std::uint32_t id) const;
  bool acceptImpl(const Triangle* tris, const std::uint32_t* ids, std::size_t n);

  static constexpr std::uint32_t kNoId = 0xFFFFFFFFu;

  std::vector<Eigen::Vector3f> positions_;
  std::vector<std::uint8_t> finite_; ///< per vertex: all coordinates finite
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double fallback_cell_ = 1.0;
  double fold_angle_ = geometry::kDefaultFoldAngle;
  double tan_fold_; ///< of the pair tests (geometry::detail::foldTangent(fold_angle_))
  double cell_size_ = 0.0;
  double cell_size_factor_ = 2.0;
  TriangleBoxGrid grid_;
  Triangles mesh_;
  /** A triangle of M's box (cheap rejection) and its longest side, side by side: the
   * grid's neighbours of a query are read in no order, one cache miss each. */
  struct MeshBox
  {
    TriangleBox box;
    double extent;
  };
  std::vector<MeshBox> mesh_boxes_; ///< per triangle of M
  std::vector<std::uint32_t> near_; ///< query scratch, reused
  std::size_t pair_tests_ = 0;
  std::size_t rejections_ = 0;
  geometry::ClashType last_clash_ = geometry::ClashType::None;
  bool warned_ = false;
  unsigned threads_ = 1;
  double table_ratio_ = 1.2;
  // The clash table (setThreads() > 1): the candidates of reset(); the valid ones in
  // Morton order (cand_perm_: candidate id of each) with their triangles, boxes and grid;
  // each candidate's clashing partners (CSR, ascending) and whether it is in M. grid_
  // then holds only the triangles of M that entered by insert() (constraints, ears).
  bool table_ = false;
  Triangles cands_;
  std::vector<std::uint32_t> cand_perm_;
  Triangles cand_tris_;
  TriangleBoxGrid cand_grid_;
  std::vector<TriangleBox> cand_boxes_;
  std::vector<double> cand_extents_;
  std::vector<std::uint32_t> partner_offset_, partners_;
  std::vector<std::uint8_t> in_mesh_;
  std::size_t foreign_ = 0; ///< triangles in grid_ (table mode)
  TriangleBoxGrid::QueryStamps cand_stamps_;
};

/** \brief Number of faces of the mesh (\a positions, \a faces) that clash with another
 * face of it (geometry::classifyClash(): intersections, overlaps at shared vertices,
 * folds at shared edges, duplicates) — the "faces intersecting another face" of the
 * report (docs/design.md §9). Grid accelerated: ~O(n) for meshes of local triangles.
 * Faces with a repeated or out-of-range index or a non-finite position are skipped (never
 * counted, reported once with PCL_WARN). \param[out] clashing when given, resized to
 * faces.size(): 1 for a clashing face, else 0 \param[in] fold_angle radians, see
 * classifyClash(); default 1° \param[in] cell_size grid cell; 0 (default) = 2 × the mean
 * edge length \param[in] threads OpenMP threads (0 = all; default 1); the result does not
 * depend on it
 */
std::size_t countClashingFaces(const std::vector<Eigen::Vector3f>& positions,
                               const Triangles& faces,
                               std::vector<std::uint8_t>* clashing = nullptr,
                               double fold_angle = geometry::kDefaultFoldAngle,
                               double cell_size = 0.0, unsigned threads = 1);

/** \brief Same result as countClashingFaces() by testing all n(n−1)/2 pairs: O(n²), the
 * reference of the tests. */
std::size_t countClashingFacesBruteForce(const std::vector<Eigen::Vector3f>& positions,
                                         const Triangles& faces,
                                         std::vector<std::uint8_t>* clashing = nullptr,
                                         double fold_angle = geometry::kDefaultFoldAngle);

} // namespace pcl_consensus
