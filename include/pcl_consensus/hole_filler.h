/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/PolygonMesh.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief Options of HoleFiller (docs/hole-filling.md). */
struct HoleFillingOptions
{
  /** Close every boundary loop of at most this many edges (0 = none by size). */
  std::size_t max_hole_edges = 0;
  /** Close every loop of every component that is meant to be closed (isClosedSurface()
   * rule below). Default false. */
  bool watertight = false;
  /** The mesh is one view of a scene (a depth frame): no component is meant to be
   * closed, so \a watertight closes nothing (\a max_hole_edges still applies). */
  bool single_view = false;
  /** A component is meant to be closed when the loop enclosing its largest area (the
   * norm of the loop's vector area) encloses at most this fraction of the component's
   * surface area ... (default 0.35) */
  double closed_area_ratio = 0.35;
  /** ... and that loop is at most this many times sqrt(component area) long (default
   * 2.0; a disc's border is 3.5, a square's 4). */
  double closed_length_ratio = 2.0;
  /** Refine the patch so its edges match the surrounding mesh (Liepa's density rule).
   * Default true. */
  bool refine = true;
  /** Liepa's density factor α: a patch triangle is split at its centroid while α times
   * the centroid's distance to each corner exceeds the local edge length (default √2). */
  double density = 1.4142135623730951;
  /** Fair the refined patch (bi-Laplacian / thin-plate solve, loop and one ring of mesh
   * vertices fixed). Default true. */
  bool fair = true;
  /** Fairing weights: cotangent (true, default; the discrete thin plate follows the
   * surface's metric) or uniform umbrella weights (false). */
  bool cotangent_weights = true;
  /** Loops longer than this many edges are first split by their shortest chord,
   * recursively, and each piece triangulated by the O(k³) dynamic programme (default
   * 120: ~0.1 s per piece). */
  std::size_t max_dp_edges = 120;
  /** Loops longer than this are never closed (reason "too long"); default 100000. */
  std::size_t max_loop_edges = 100000;
  /** With \a watertight: a loop whose every patch would cross the mesh (a fold or flap
   * of the mesh at the hole's rim, a lone triangle) is widened: the faces touching its
   * vertices are removed and the wider hole is tried again, at most this many times
   * (default 2; 0 = never remove a face). Not done for loops chosen by size only (a
   * widened hole may outgrow max_hole_edges). HoleFillingReport::removed_faces counts
   * the faces removed. */
  std::size_t widen_rounds = 2;
  /** With \a watertight: an open component (not meant to be closed) of less than this
   * fraction of the area of the largest component meant to be closed is a fragment (a
   * lone triangle, a sliver strip beside the object) that no patch can close: its faces
   * are removed like a widened hole's (reason "open fragment (removed)"). Without a
   * component meant to be closed (a depth frame, a terrain) nothing is removed.
   * Default 0.01; 0 keeps fragments. */
  double debris_area_ratio = 0.01;
};

/** \brief One boundary loop of a mesh: the vertices in the order of the patch that
 * closes it (patch faces use the directed edges loop[i] → loop[i+1]; the mesh's faces
 * use them reversed). */
struct BoundaryLoop
{
  std::vector<std::uint32_t> vertices; ///< the loop's vertices, in patch order
  std::uint32_t component = 0; ///< edge-connected component of the faces around it
  double length = 0.0;         ///< sum of the loop's edge lengths
  double vector_area = 0.0;    ///< |Σ p_i × p_{i+1}| / 2, the area it spans
};

/** \brief What happened to one loop. */
struct HoleRecord
{
  std::size_t edges = 0;          ///< loop edges
  double length = 0.0;            ///< loop length, cloud units
  bool closed = false;            ///< a patch was added
  std::string reason;             ///< why not, when not closed (one short phrase)
  std::size_t patch_faces = 0;    ///< faces of its patch (0 when not closed)
  std::size_t added_vertices = 0; ///< vertices its patch added
  double patch_area = 0.0;        ///< area of its patch, squared cloud units
};

/** \brief Totals of one HoleFiller::fill() call. */
struct HoleFillingReport
{
  std::size_t holes_closed = 0;   ///< loops closed by a patch
  std::size_t holes_left = 0;     ///< loops not closed (each with its reason in \a loops)
  std::size_t added_vertices = 0; ///< vertices appended after the input's
  std::size_t patch_faces = 0;    ///< faces appended by the patches
  double patch_area = 0.0;        ///< squared cloud units
  std::size_t removed_faces = 0;  ///< faces removed to widen clashing holes
  std::size_t first_patch_face = 0; ///< faces from here on are patch faces
  /** The loops closed (in the order closed), then the loops left open. */
  std::vector<HoleRecord> loops;
};

/** \brief Closes boundary loops of an oriented manifold triangle mesh with faired
 * patches (Liepa 2003, "Filling holes in meshes"), docs/hole-filling.md.
 *
 * For each chosen loop: (a) the triangulation of the loop that minimises Liepa's weight
 * (triangles repeating an edge of the mesh first, then the largest dihedral angle, then
 * area) by dynamic programming, O(k³) for k edges — longer loops are first split at
 * their narrowest waist (HoleFillingOptions::max_dp_edges); (b) refinement: centroid
 * splits while the patch triangles are larger than the surrounding edges (density √2)
 * and Delaunay edge swaps; (c) fairing: the new vertices solve the finite-element thin
 * plate L M⁻¹ L x = 0 (cotangent weights, mixed Voronoi areas) with the loop and one
 * ring of mesh vertices fixed (Eigen's SimplicialLDLT); (d) the patch is tested against
 * the mesh and itself with the clash tests of geometry.h (classifyClash); a patch that
 * clashes is retried unfaired, then unrefined; a loop all of whose patches clash is
 * widened (the faces touching it removed, HoleFillingOptions::widen_rounds) and tried
 * again, else left with the reason "patch would intersect the mesh".
 *
 * Vertices added by patches are appended after the input positions (vertex i stays
 * input vertex i); the faces are the input's (less HoleFillingReport::removed_faces)
 * in order, then the patches', with the mesh's orientation. Cost: O(F) to index the
 * mesh, then per loop the O(k³) programme, a sparse solve over the patch and one scan
 * of the face boxes (a grid when more than 32 loops are closed). Not thread-safe per
 * instance; independent instances are.
 */
class HoleFiller
{
public:
  using Ptr = std::shared_ptr<HoleFiller>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const HoleFiller>; ///< shared pointer to const

  /** \brief A filler with the default options (closes nothing until told which loops). */
  HoleFiller() = default;
  /** \brief A filler with \a options.
   * \param[in] options which loops to close and how */
  explicit HoleFiller(const HoleFillingOptions& options) : options_(options) {}

  /** \brief Options (default HoleFillingOptions{}: closes nothing).
   * \param[in] options which loops to close and how, copied */
  void setOptions(const HoleFillingOptions& options) { options_ = options; }
  /** \brief The options. \return them */
  const HoleFillingOptions& getOptions() const { return options_; }

  /** \brief The boundary loops of (\a positions, \a faces): boundary half-edges are
   * those of an edge with exactly one face; loops through a vertex with several
   * boundary edges are split into simple cycles. O(F log F).
   * \param[in] positions the vertices
   * \param[in] faces the triangles, indices into \a positions
   * \param[out] components the component of every face (edge-connected); may be null
   * \return the loops, each in the order of the patch that would close it */
  static std::vector<BoundaryLoop>
  findBoundaryLoops(const std::vector<Eigen::Vector3f>& positions, const Triangles& faces,
                    std::vector<std::uint32_t>* components = nullptr);

  /** \brief Whether the component \a component of the mesh (its surface \a area) is
   * meant to be closed given its \a loops (all loops, any component): the loop of the
   * largest vector area A_l and its length L satisfy A_l ≤ closed_area_ratio · area and
   * L ≤ closed_length_ratio · sqrt(area), and the mesh is not single_view. A terrain, a
   * depth frame or one side of a wall has an outer border enclosing about its whole
   * area; a hole in a closed object encloses a small part of it.
   * \param[in] loops every boundary loop of the mesh (findBoundaryLoops())
   * \param[in] component the component asked about
   * \param[in] area its surface area, squared cloud units
   * \return true when its holes are holes, not the border of an open surface */
  bool isClosedSurface(const std::vector<BoundaryLoop>& loops, std::uint32_t component,
                       double area) const;

  /** \brief Closes the chosen loops: appends vertices to \a positions and faces to
   * \a faces, fills \a report.
   * \param[in,out] positions the vertices; the patches' new vertices are appended
   * \param[in,out] faces the triangles; the patches' faces are appended
   * \param[out] report what was closed, and why the rest was not
   * \param[in,out] normals when not null and one per
   * position: normals of the new vertices (area-weighted patch face normals) are
   * appended too. \return false (PCL_ERROR, nothing changed) for a face index out of
   * range or more than 2^32 − 2 vertices. */
  bool fill(std::vector<Eigen::Vector3f>& positions, Triangles& faces,
            HoleFillingReport& report,
            std::vector<Eigen::Vector3f>* normals = nullptr) const;

  /** \brief fill() on a pcl::PolygonMesh: polygons are fanned into triangles (the output
   * holds triangles only); new points are appended to mesh.cloud with x, y, z (FLOAT32
   * fields required) and normal_x/y/z when present, other fields zero.
   * \param[in,out] mesh the mesh, changed in place
   * \param[out] report what was closed, and why the rest was not
   * \return false
   * (PCL_ERROR, \a mesh unchanged) without float x, y, z fields or for a bad index. */
  bool fill(pcl::PolygonMesh& mesh, HoleFillingReport& report) const;

  /** \brief The class name, for messages. \return "HoleFiller" */
  std::string getClassName() const { return "HoleFiller"; }

private:
  /** One pass of fill() over the current mesh: closes the chosen loops, appends the
   * patches (after the faces given), \a loops the loops found (as report.loops). */
  bool fillRound(std::vector<Eigen::Vector3f>& positions, Triangles& faces,
                 HoleFillingReport& report, std::vector<BoundaryLoop>& loops) const;

  HoleFillingOptions options_;
};

} // namespace pcl_consensus
