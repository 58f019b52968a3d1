/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/geometry.h>
#include <pcl_consensus/triangle.h>

#include <pcl/PolygonMesh.h>
#include <pcl/Vertices.h>
#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Summary statistics of one per-face quality measure (dimensionless, in [0, 1]).
 */
struct QualityStats
{
  double mean = 0.0;
  double median = 0.0; ///< middle value; mean of the two middle ones for even counts
  double stddev = 0.0; ///< population standard deviation (divides by n)
  std::size_t below_0_1 = 0; ///< faces whose value is < 0.1 (slivers and needles)
};

/** \brief Quality, coverage and topology of a triangle mesh over a point cloud
 * (DESIGN §9).
 *
 * Every count follows the independent checker `shared/tools/meshcheck.py` exactly, so the
 * two agree number for number; in particular degenerate and duplicate faces are NOT
 * removed first — they take part in every count, as in the checker:
 * - half-edges are (v0,v1), (v1,v2), (v2,v0) of every face; an *edge* is an unordered
 *   vertex pair of a half-edge (a degenerate face can give the loop edge (a,a));
 * - components are classes of faces joined through shared edges (a bow-tie vertex alone
 *   does not join two faces);
 * - a vertex is non-manifold when the faces around it form more than one fan: the link
 *   graph (an edge between the two other vertices of each incident face that holds the
 *   vertex once) has more than one connected component;
 * - boundary loops are counted by the checker's greedy walk over boundary half-edges
 *   (at each vertex, continue along the first unvisited boundary half-edge in face
 *   order); meaningful on manifold meshes, well defined on any.
 */
struct MeshReport
{
  // ------------------------------------------------------------ mesh measures
  std::size_t points = 0;           ///< points of the cloud the faces index
  std::size_t vertices_used = 0;    ///< distinct points referenced by some face
  double vertex_coverage = 0.0;     ///< vertices_used / max(points, 1)
  std::size_t faces = 0;            ///< triangles (polygons are fanned into triangles)
  std::size_t degenerate_faces = 0; ///< faces with a repeated vertex index
  /** Faces beyond the first with the same vertex set (either orientation). */
  std::size_t duplicate_faces = 0;
  std::size_t edges = 0;                ///< distinct undirected edges
  std::size_t boundary_edges = 0;       ///< edges with exactly one face
  std::size_t nonmanifold_edges = 0;    ///< edges with more than two faces
  std::size_t nonmanifold_vertices = 0; ///< vertices whose faces form > 1 fan
  /** Orientation conflicts: distinct directed edges used by more than one face (two faces
   * meeting along an edge with the same direction, or a duplicate face). */
  std::size_t same_direction_halfedge_pairs = 0;
  std::size_t boundary_loops = 0;
  std::size_t components = 0; ///< edge-connected components of faces
  long long euler = 0;        ///< vertices_used − edges + faces
  /** Faces that clash with another face (countClashingFaces(): intersections, overlaps at
   * a shared vertex, folds at a shared edge, duplicates). Meaningful only when
   * faces_intersecting_computed. */
  std::size_t faces_intersecting = 0;
  bool faces_intersecting_computed = false;
  QualityStats radius_ratio; ///< 2·r_in / r_circ per face; 1 = equilateral, 0 = flat
  QualityStats mean_ratio;   ///< 4√3·A / Σl² per face; 1 = equilateral, 0 = flat
  double area = 0.0;         ///< total surface area, in squared cloud units
  double mean_edge = 0.0;    ///< mean length of the 3·faces face edges, in cloud units
  /** Fraction of faces whose normal (v1−v0)×(v2−v0) has a positive dot product with the
   * sum of its three vertex normals; meaningful only when has_normal_agreement. */
  double faces_agree_with_normals = 0.0;
  bool has_normal_agreement = false;

  // ------------------------------------------------------------ pipeline (caller fills)
  std::size_t candidates = 0; ///< distinct candidate triangles voted for
  std::size_t samples = 0;    ///< sample meshes that voted
  /** Wall time of each stage in seconds, in run order; names should be unique (they
   * become JSON keys). */
  std::vector<std::pair<std::string, double>> stage_seconds;
  /** Peak resident memory of the process in bytes (VmHWM), 0 when unknown. Set by
   * computeMeshReport() to the peak so far; refresh with peakMemoryBytes() at the end. */
  std::size_t peak_memory_bytes = 0;
  bool points_moved = false; ///< the mesh's points are not the input's (e.g. MLS denoise)

  /** Empty when the report is valid; otherwise why it is not (e.g. "face index out of
   * range", as meshcheck says) and only points and faces are filled. */
  std::string error;

  /** \brief Sum of stage_seconds, in seconds. */
  double totalSeconds() const;
};

/** \brief Options of computeMeshReport(). */
struct MeshReportOptions
{
  /** Count faces clashing with another face (faces_intersecting). Grid accelerated,
   * ~O(F) on meshes of local triangles, but by far the most expensive part of the report
   * (~0.2–0.5 s per 100k faces, one core). Default true. */
  bool compute_intersections = true;
  /** Fold angle of the clash test in radians, see geometry::classifyClash(). */
  double fold_angle = geometry::kDefaultFoldAngle;
};

/** \brief Report of the mesh (\a positions, \a faces) (DESIGN §9).
 *
 * \param[in] positions the cloud's points; faces index them
 * \param[in] normals one normal per point (summed as given, as meshcheck does) or
 *            nullptr; faces_agree_with_normals is computed only when the sizes match
 * \param[in] faces the triangles
 * \param[out] report filled; pipeline fields are left at their defaults except
 *             peak_memory_bytes (the process peak so far)
 * \return false, with PCL_ERROR and report.error set, when a face index is out of range
 *         or the input is too large for 32-bit indices; report then holds only points
 *         and faces.
 *
 * Cost: O(F log F) time (two sorts of the 3F half-edges, one of the F faces), ~80 bytes
 * per face and 10 per point of scratch, plus countClashingFaces() when enabled. Positions
 * are used in double precision; a face touching a non-finite position has quality 0 and
 * never agrees with the normals. Never throws (bad_alloc is reported as an error).
 */
bool computeMeshReport(const std::vector<Eigen::Vector3f>& positions,
                       const std::vector<Eigen::Vector3f>* normals,
                       const Triangles& faces, MeshReport& report,
                       const MeshReportOptions& options = {});

/** \brief Report of \a polygons over \a cloud (any PCL point type with x, y, z; normals
 * are used when the type has them). Polygons with more than 3 vertices are fanned
 * (v0, vi, vi+1), as meshcheck does; polygons with fewer than 3 are ignored. An index
 * outside the cloud is an error (see the base overload). Precompiled for pcl::PointXYZ,
 * PointNormal, PointXYZRGBNormal and PointXYZINormal; define PCL_NO_PRECOMPILE for other
 * types. */
template <typename PointT>
bool computeMeshReport(const pcl::PointCloud<PointT>& cloud,
                       const std::vector<pcl::Vertices>& polygons, MeshReport& report,
                       const MeshReportOptions& options = {});

/** \brief Report of a pcl::PolygonMesh: positions from its x, y, z fields, normals from
 * normal_x/y/z when all three are present; polygons fanned as in the template overload.
 * Returns false (PCL_ERROR) when the cloud has no x, y, z fields or an index is out of
 * range. */
bool computeMeshReport(const pcl::PolygonMesh& mesh, MeshReport& report,
                       const MeshReportOptions& options = {});

/** \brief Peak resident set size of this process in bytes (VmHWM of /proc/self/status),
 * 0 when unknown (not Linux, no /proc). Cost: one small file read. */
std::size_t peakMemoryBytes();

/** \brief Writes \a report as one JSON object, keys in a fixed order:
 *
 * points, vertices_used, vertex_coverage, faces, degenerate_faces, duplicate_faces,
 * edges, boundary_edges, nonmanifold_edges, nonmanifold_vertices,
 * same_direction_halfedge_pairs, boundary_loops, components, euler, faces_intersecting
 * (null when not computed), quality {radius_ratio {mean, median, std, below_0_1},
 * mean_ratio {…}, area, mean_edge}, faces_agree_with_normals (null without normals),
 * candidates, samples, stage_seconds {name: seconds, …} (run order), total_seconds,
 * peak_memory_bytes, points_moved, and "error" only for an invalid report.
 *
 * Names shared with meshcheck.py mean the same thing. Reals are written with 10
 * significant digits, non-finite ones as null. \param[in] indent spaces per level; 0
 * writes a single line.
 */
void writeJson(std::ostream& out, const MeshReport& report, int indent = 2);

/** \brief writeJson() into a string. */
std::string toJson(const MeshReport& report, int indent = 2);

/** \brief Writes the JSON report to the file \a path, atomically (AtomicFile: a
 * failure leaves an earlier file as it was); PCL_ERROR and false on failure. */
bool saveJson(const std::string& path, const MeshReport& report);

/** \brief One line for a terminal, e.g.
 * `points 35947, faces 69451, coverage 96.90%, non-manifold 0 (0 edges, 0 vertices),
 * 1.25 s` — seconds are totalSeconds(). */
std::string summaryLine(const MeshReport& report);

} // namespace pcl_consensus

#ifdef PCL_NO_PRECOMPILE
#include <pcl_consensus/impl/mesh_report.hpp>
#endif
