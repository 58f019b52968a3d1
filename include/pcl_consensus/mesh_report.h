/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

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
  double mean = 0.0;   ///< mean over the faces
  double median = 0.0; ///< middle value; mean of the two middle ones for even counts
  double stddev = 0.0; ///< population standard deviation (divides by n)
  std::size_t below_0_1 = 0; ///< faces whose value is < 0.1 (slivers and needles)
};

/** \brief Roughness of a mesh over a reference cloud (computeRoughness()): per face, the
 * angle between its normal and the local surface normal. Angles in degrees.
 */
struct RoughnessStats
{
  double median_deg = 0.0;   ///< median angle (mean of the two middle ones, even counts)
  double frac_over_45 = 0.0; ///< share of measured faces leaning more than 45°
  /** Share of measured faces above 90° (back-facing); 0 when not oriented. */
  double frac_over_90 = 0.0;
  std::size_t faces_measured = 0; ///< faces measured (all, or the sample's size)
  /** The surface normals were oriented by reference normals; without them angles are
   * folded into [0°, 90°] (a face is as rough as its flipped copy). */
  bool oriented = false;
};

/** \brief Quality, coverage and topology of a triangle mesh over a point cloud
 * (docs/design.md §9).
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
  std::size_t points = 0;        ///< points of the cloud the faces index
  std::size_t vertices_used = 0; ///< distinct points referenced by some face
  /** vertices_used / max(points − duplicate_points, 1): the share of the distinct
   * positions the mesh uses (equal to raw_vertex_coverage without duplicates). */
  double vertex_coverage = 0.0;
  double raw_vertex_coverage = 0.0; ///< vertices_used / max(points, 1)
  /** Points repeating an earlier point within 1e-6 of the spacing (MeshingPipeline
   * meshes one of each group; 0 from computeMeshReport alone). */
  std::size_t duplicate_points = 0;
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
  /// Closed loops of boundary half-edges (the checker's walk)
  std::size_t boundary_loops = 0;
  std::size_t components = 0; ///< edge-connected components of faces
  long long euler = 0;        ///< vertices_used − edges + faces
  /** Faces that clash with another face (countClashingFaces(): intersections, overlaps at
   * a shared vertex, folds at a shared edge, duplicates). Meaningful only when
   * faces_intersecting_computed. */
  std::size_t faces_intersecting = 0;
  bool faces_intersecting_computed = false; ///< faces_intersecting was computed
  QualityStats radius_ratio; ///< 2·r_in / r_circ per face; 1 = equilateral, 0 = flat
  QualityStats mean_ratio;   ///< 4√3·A / Σl² per face; 1 = equilateral, 0 = flat
  double area = 0.0;         ///< total surface area, in squared cloud units
  double mean_edge = 0.0;    ///< mean length of the 3·faces face edges, in cloud units
  /** Fraction of faces whose normal (v1−v0)×(v2−v0) has a positive dot product with the
   * sum of its three vertex normals; meaningful only when has_normal_agreement. */
  double faces_agree_with_normals = 0.0;
  /// Whether faces_agree_with_normals was computed (normals given)
  bool has_normal_agreement = false;
  /** Angle of each face to the local surface of the reference cloud (computeRoughness();
   * by default the mesh's own points and normals); meaningful only when
   * roughness_computed. */
  RoughnessStats roughness;
  bool roughness_computed = false; ///< roughness was computed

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

  /** \brief Sum of stage_seconds, in seconds.
   * \return the total; 0 without stages */
  double totalSeconds() const;
};

/** \brief Options of computeMeshReport(). */
struct MeshReportOptions
{
  /** Count faces clashing with another face (faces_intersecting). Grid accelerated,
   * ~O(F) on meshes of local triangles, but by far the most expensive part of the report
   * (~0.2–0.5 s per 100k faces, one core). Default true. */
  bool compute_intersections = true;
  /** Fold angle of the clash test in radians: two faces sharing an edge or a vertex
   * clash when they fold onto each other closer than this. Default 1 degree (the
   * extractor's clash filter uses the same; src/report/mesh_report.cpp checks it). */
  double fold_angle = 0.017453292519943295;
  /** Measure the roughness (MeshReport::roughness). Default true; cost: one k-NN query
   * (k = 30) and a 3×3 eigen-solve per measured face, ~6 µs of CPU each (about as much
   * as the intersections), OpenMP-parallel (threads); see roughness_max_faces. */
  bool compute_roughness = true;
  /** Reference cloud of the roughness: the points whose local PCA is the surface normal,
   * e.g. the raw input when the mesh's points were moved (MLS denoise). nullptr (default)
   * = the mesh's own positions. Not owned; must outlive the call. */
  const std::vector<Eigen::Vector3f>* roughness_positions = nullptr;
  /** Normals orienting the reference cloud's PCA, one per roughness_positions point (or
   * per mesh point when roughness_positions is nullptr: then the normals passed to
   * computeMeshReport are used when this is nullptr). Without any, the angles are
   * unoriented (folded into [0°, 90°]). Not owned. Normals not one per reference point,
   * or fewer than 3 finite reference points, leave the roughness out (roughness_computed
   * false) without an error. */
  const std::vector<Eigen::Vector3f>* roughness_normals = nullptr;
  /** Faces whose roughness is measured at most (a seeded sample beyond, see
   * RoughnessOptions::max_faces); 0 = all. Default 200,000: every face of a mesh of
   * ~100k points, and at most ~1.2 s of CPU (~6 µs per face) on larger ones (a 668k-face
   * mesh of the bunny scans: median 26.51° on every face, 26.52° on the sample). */
  std::size_t roughness_max_faces = 200000;
  /** OpenMP threads of the roughness and the intersection count, 0 = all (default). The
   * result does not depend on it. */
  unsigned threads = 0;
};

/** \brief Options of computeRoughness(). */
struct RoughnessOptions
{
  /** Reference points per face whose PCA gives the surface normal, ≥ 3 (default 30, as
   * shared/tools/roughness.py). */
  unsigned neighbours = 30;
  /** Faces measured at most: beyond, a sample of max_faces faces drawn without
   * replacement by a fixed-seed generator (the same faces on every platform and thread
   * count); 0 = every face (default). */
  std::size_t max_faces = 0;
  unsigned threads = 0; ///< OpenMP threads, 0 = all; the result does not depend on it
};

/** \brief Roughness of the mesh (\a positions, \a faces) over the cloud \a reference.
 *
 * For each face: the angle between its unit normal (v1−v0)×(v2−v0) and the surface normal
 * at its centroid — the smallest principal axis of the \a options.neighbours reference
 * points nearest to the centroid, turned to the side of the sum of their normals. This
 * is exactly shared/tools/roughness.py (which samples 60,000 faces with numpy's seeded
 * generator; this measures every face, or its own seeded sample). A zig-zag between scan
 * layers gives large angles, a flipped mesh angles above 90°.
 *
 * Conventions (the checker's where it has one): a zero-area face, or one whose surface
 * orientation is undecided (normal sum orthogonal to the axis), counts as 90°; a face
 * touching a non-finite position also counts as 90°; non-finite reference points are
 * ignored, as are non-finite normals in the sums. Without \a reference_normals the
 * angles are folded into [0°, 90°] (stats.oriented false).
 *
 * \return false (PCL_ERROR, \a stats zeroed) for a face index out of range, no faces,
 * fewer than 3 finite reference points, normals not one per reference point, or
 * bad_alloc. Cost: a kd-tree over the reference, O(F k log n) queries; parallel over
 * faces with OpenMP, deterministic (each face's angle is written to its own slot).
 * \param[in] positions the mesh's points; faces index them
 * \param[in] faces the triangles measured, indices into \a positions
 * \param[in] reference the cloud whose local PCA gives the surface normal
 * \param[in] reference_normals one normal per reference point, orienting the PCA; may
 *            be null (unoriented angles)
 * \param[out] stats the angle statistics (zeroed on failure)
 * \param[in] options neighbours, face sample and threads (default RoughnessOptions{})
 */
bool computeRoughness(const std::vector<Eigen::Vector3f>& positions,
                      const Triangles& faces,
                      const std::vector<Eigen::Vector3f>& reference,
                      const std::vector<Eigen::Vector3f>* reference_normals,
                      RoughnessStats& stats, const RoughnessOptions& options = {});

/** \brief Report of the mesh (\a positions, \a faces) (docs/design.md §9).
 *
 * \param[in] positions the cloud's points; faces index them
 * \param[in] normals one normal per point (summed as given, as meshcheck does) or
 *            nullptr; faces_agree_with_normals is computed only when the sizes match
 * \param[in] faces the triangles, indices into \a positions
 * \param[out] report filled; pipeline fields are left at their defaults except
 *             peak_memory_bytes (the process peak so far)
 * \param[in] options what to compute (default MeshReportOptions{})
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
 * PointNormal, PointXYZRGBNormal and PointXYZINormal (copy other point types into one of
 * them, e.g. with pcl::copyPointCloud).
 * \tparam PointT a point type with x, y, z (and optionally normals)
 * \param[in] cloud the points the polygons index
 * \param[in] polygons the faces, indices into \a cloud
 * \param[out] report filled as by the base overload
 * \param[in] options what to compute (default MeshReportOptions{})
 * \return true on success; false (PCL_ERROR, report.error set) for an index out of range
 */
template <typename PointT>
bool computeMeshReport(const pcl::PointCloud<PointT>& cloud,
                       const std::vector<pcl::Vertices>& polygons, MeshReport& report,
                       const MeshReportOptions& options = {});

/** \brief Report of a pcl::PolygonMesh: positions from its x, y, z fields, normals from
 * normal_x/y/z when all three are present; polygons fanned as in the template overload.
 * \param[in] mesh the mesh; its cloud must have x, y, z fields
 * \param[out] report filled as by the base overload
 * \param[in] options what to compute (default MeshReportOptions{})
 * \return true on success; false (PCL_ERROR) when the cloud has no x, y, z fields or an
 * index is out of range */
bool computeMeshReport(const pcl::PolygonMesh& mesh, MeshReport& report,
                       const MeshReportOptions& options = {});

/** \brief Peak resident set size of this process in bytes (VmHWM of /proc/self/status),
 * 0 when unknown (not Linux, no /proc). Cost: one small file read.
 * \return the peak in bytes, or 0 */
std::size_t peakMemoryBytes();

/** \brief Writes \a report as one JSON object, keys in a fixed order:
 *
 * points, vertices_used, vertex_coverage, raw_vertex_coverage, duplicate_points, faces,
 * degenerate_faces, duplicate_faces,
 * edges, boundary_edges, nonmanifold_edges, nonmanifold_vertices,
 * same_direction_halfedge_pairs, boundary_loops, components, euler, faces_intersecting
 * (null when not computed), quality {radius_ratio {mean, median, std, below_0_1},
 * mean_ratio {…}, area, mean_edge}, faces_agree_with_normals (null without normals),
 * roughness {median_deg, frac_over_45, frac_over_90, faces_measured, oriented} (null
 * when not computed), candidates, samples, stage_seconds {name: seconds, …} (run order),
 * total_seconds, peak_memory_bytes, points_moved, and "error" only for an invalid report.
 *
 * Names shared with meshcheck.py mean the same thing. Reals are written with 10
 * significant digits, non-finite ones as null.
 * \param[out] out the stream written to
 * \param[in] report the report written (an invalid one adds "error")
 * \param[in] indent spaces per level (default 2); 0 writes a single line
 */
void writeJson(std::ostream& out, const MeshReport& report, int indent = 2);

/** \brief writeJson() into a string.
 * \param[in] report the report written
 * \param[in] indent spaces per level (default 2); 0 writes a single line
 * \return the JSON text */
std::string toJson(const MeshReport& report, int indent = 2);

/** \brief Writes the JSON report to the file \a path, atomically (AtomicFile: a
 * failure leaves an earlier file as it was); PCL_ERROR and false on failure.
 * \param[in] path the file written
 * \param[in] report the report written
 * \return true when the file is complete */
bool saveJson(const std::string& path, const MeshReport& report);

/** \brief One line for a terminal, e.g.
 * `points 35947, faces 69451, coverage 96.90%, non-manifold 0 (0 edges, 0 vertices),
 * 1.25 s` — seconds are totalSeconds(). With duplicate points the coverage (of the
 * distinct positions) is followed by ` (raw 48.10%, 31093 duplicate points)`.
 * \param[in] report the report whose counts and total time are printed
 * \return the line, without a newline */
std::string summaryLine(const MeshReport& report);

} // namespace pcl_consensus
