/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/guarded_reconstruction.h>
#include <pcl_consensus/tile_executor.h>
#include <pcl_consensus/tiling.h>

#include <pcl/PolygonMesh.h>
#include <pcl/surface/reconstruction.h>

#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Tiled consensus meshing (docs/design.md §7, paper §5.4): cells meshed
 * independently and in parallel, then stitched by constrained consensus in thin bands
 * along the faces between cells.
 *
 * 1. The valid input points are split into cells (TilingMode; octree by default).
 * 2. Each cell is meshed by its own ConsensusReconstruction over its points only
 *    (OpenMP, dynamic schedule). Cells share no point, so their union is manifold.
 * 3. Triangles with a vertex in a band B_ij (width w = band fraction × the smaller cell
 *    size, at least 6 mean edge lengths, centred on the face) are dropped.
 * 4. Faces are stitched class by class (colourTileFaces): the points of the doubled band
 *    B'_ij are meshed by constrained consensus whose constraints are all current
 *    triangles touching them, the cells' dropped triangles there voting beside the
 *    samplers; the new triangles use B'_ij points only, so the global mesh stays
 *    manifold and consistently oriented by construction. The faces of one class have
 *    disjoint doubled bands and run in parallel with exactly the sequential result.
 * 5. Where bands cross, a stitch may leave a crack it cannot close from its side: up to
 *    four repair passes un-mesh a neighbourhood of the remaining band cracks (radius w)
 *    and mesh it again the same way, the crack now in the middle of the region. Only
 *    cracks where the cells' own meshes were closed are repaired: on real scans most
 *    boundary edges in a band are the data's (layers ending, holes), and re-meshing
 *    them costs time and closes nothing.
 * 6. A vertex left with two fans (dropping can split one) keeps its largest.
 * The output is the same for any number of threads. Memory is bounded by the cells in
 * flight plus the output.
 */
template <typename PointNT>
class TiledConsensusReconstruction : public GuardedReconstruction<PointNT>
{
public:
  using Ptr = std::shared_ptr<TiledConsensusReconstruction<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const TiledConsensusReconstruction<PointNT>>;
  using PointCloud = pcl::PointCloud<PointNT>; ///< the input cloud type
  /// What meshes one cell or band
  using CellReconstruction = ConsensusReconstruction<PointNT>;
  /** \brief Makes the reconstruction of one cell or band (called once per cell/band). */
  using Factory = std::function<typename CellReconstruction::Ptr()>;

  /** \brief Octree cells of 50,000 points, band 0.075, seam zipping on, all threads. */
  TiledConsensusReconstruction();

  /** \brief How cells are made; default TilingMode::Octree.
   * \param[in] mode octree, grid or slabs */
  void setTilingMode(TilingMode mode) { mode_ = mode; }
  /** \brief How cells are made. \return the mode, TilingMode::Octree by default */
  TilingMode getTilingMode() const { return mode_; }

  /** \brief Target points per cell (octree leaves, slab size); default 50,000.
   * \param[in] points the target count, >= 16 (reconstruct() fails below) */
  void setTargetPointsPerCell(std::size_t points) { target_points_ = points; }
  /** \brief Target points per cell. \return the count, default 50,000 */
  std::size_t getTargetPointsPerCell() const { return target_points_; }

  /** \brief Divisions per axis for TilingMode::Grid; default 2×2×2.
   * \param[in] divisions cells along x, y and z */
  void setGridDivisions(const Eigen::Vector3i& divisions) { grid_ = divisions; }

  /** \brief Band width as a fraction of the cell size across the face; default 0.075
   * (the paper's 5–10%). Must be in (0, 0.5].
   * \param[in] fraction the width as a fraction of the cell size
   */
  void setBandWidth(double fraction) { band_ = fraction; }
  /** \brief Band width. \return the fraction of the cell size, default 0.075 */
  double getBandWidth() const { return band_; }

  /** \brief Zip the cracks the stitches leave between two cells' meshes with short
   * triangles of the crack's own boundary points (zipSeams(), score 0, their own
   * origin); default true. Off, a band on noisy data can stay a crack along its whole
   * length (the extraction joins two sheets only through a pair of candidates).
   * \param[in] enabled true to zip the seams
   */
  void setSeamZipping(bool enabled) { zip_seams_ = enabled; }
  /** \brief Whether seams are zipped. \return the setting, default true */
  bool getSeamZipping() const { return zip_seams_; }

  /** \brief Reconstruction used per cell; default a ConsensusReconstruction with its
   * defaults. Its thread count is set to 1 (cells run in parallel).
   * \param[in] f makes one cell's reconstruction; empty for the default
   */
  void setCellFactory(Factory f) { cell_factory_ = std::move(f); }

  /** \brief Reconstruction used per band; default: the cell factory.
   * \param[in] f makes one band's reconstruction; empty to use the cell factory */
  void setStitchFactory(Factory f) { stitch_factory_ = std::move(f); }

  /** \brief Where cells and stitches run: LocalTileExecutor (this process, the default
   * when null) or e.g. MpiTileExecutor (every rank of a communicator calls
   * reconstruct(); the mesh, the same as a local run's, is on the rank whose executor
   * finishesRun(), the others get no polygon). On a process whose executor
   * servesJobs(), reconstruct() ignores the input (any cloud, even empty) and meshes the
   * cells and stitches shipped to it (TileJob) until the finishing process ends them.
   * \param[in] executor the executor; null for LocalTileExecutor */
  void setExecutor(const TileExecutor::Ptr& executor) { executor_ = executor; }
  /** \brief Where cells and stitches run. \return the executor, null by default (this
   * process) */
  const TileExecutor::Ptr& getExecutor() const { return executor_; }

  /** \brief Threads over cells (0 = all, the default).
   * \param[in] threads the thread count, 0 = all hardware threads */
  void setNumberOfThreads(unsigned threads) { threads_ = threads; }
  /** \brief Threads over cells. \return the count, default 0 (all) */
  unsigned getNumberOfThreads() const { return threads_; }

  /** \brief Cells of the last run (boxes and point counts; points are cleared).
   * \return the cells; empty before the first run */
  const std::vector<TileCell>& getCells() const { return cells_; }

  /** \brief Faces between cells of the last run, in stitching order.
   * \return the faces; empty before the first run */
  const std::vector<TileFace>& getFaces() const { return faces_; }

  /** \brief Triangles of the last run (input-cloud indices), polygon order.
   * \return the triangles; empty before the first run or after a failed one */
  const Triangles& getTriangles() const { return triangles_; }

  /** \brief Consensus score of every output triangle.
   * \return the scores, parallel to getTriangles() */
  const std::vector<float>& getFaceScores() const { return scores_; }

  /** \brief Cell index of every output triangle; cells().size() + face index for the
   * triangles a stitch added, cells + faces + pass for those of a repair pass, and cells
   * + faces + kRepairPasses for the triangles that zipped a seam (zipSeams()). For
   * colouring and diagnostics.
   * \return the origins, parallel to getTriangles()
   */
  const std::vector<std::uint32_t>& getTriangleOrigins() const { return origins_; }

  /** \brief Wall-clock seconds of "cells", "stitching" (drop and bands) and "repair"
   * (cracks and the final fan cleanup) in the last run.
   * \return (stage name, seconds) pairs in stage order */
  const std::vector<std::pair<std::string, double>>& getStageSeconds() const
  {
    return stage_seconds_;
  }

  /** \brief Progress callback: (cells done, cells total), called from the thread that
   * finished a cell; default none. With an executor: this process's cells.
   * \param[in] f receives (cells done, cells total); empty for none
   */
  void setProgressCallback(std::function<void(std::size_t, std::size_t)> f)
  {
    progress_ = std::move(f);
  }

  /** \brief Progress ("cells": cells done, "stitching": face classes done) and the stop
   * request, shared (without progress) by every cell and stitch reconstruction; polled
   * before every cell, class and repair pass and inside them. Default none. A stopped
   * run gives no polygon after a PCL_ERROR "... cancelled".
   * \param[in] control the progress sink and stop request; null for none */
  void setRunControl(const RunControl::Ptr& control) { control_ = control; }
  /** \brief The run control. \return it, null by default */
  const RunControl::Ptr& getRunControl() const { return control_; }

protected:
  /** \brief Class name for PCL's messages. \return "TiledConsensusReconstruction" */
  std::string getClassName() const override { return "TiledConsensusReconstruction"; }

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
  using pcl::SurfaceReconstruction<PointNT>::check_tree_;

private:
  void clearResults() override;

  /** A block of current triangles and the box their vertices lie in. */
  struct Chunk
  {
    Eigen::Vector3d lo, hi;
    Triangles* tris;
    std::vector<float>* scores; ///< one per triangle of tris, kept in step with it
  };

  /** One run's working data, handed from stage to stage. */
  struct Work
  {
    Factory cell_factory, stitch_factory;
    int threads = 1;                        ///< OpenMP team size
    std::vector<Eigen::Vector3f> positions; ///< every input point
    std::vector<std::uint32_t> valid;       ///< indices_ with finite positions
    std::vector<Triangles> cell_tris;       ///< per cell: kept triangles
    std::vector<std::vector<float>> cell_scores;
    std::vector<Triangles> dropped;      ///< per cell: triangles dropped in bands
    std::vector<std::uint8_t> settled;   ///< dataHoleVertices()
    std::vector<std::uint8_t> open;      ///< open in their cell's own mesh (the same)
    std::vector<std::uint8_t> near_band; ///< within 2 band widths (findBandCracks())
    double mean_edge = 0.0;              ///< of the cells' meshes
    std::vector<Chunk> chunks;           ///< current triangles, by box
    std::vector<Triangles> band_tris;    ///< per face: the stitch's triangles
    std::vector<std::vector<float>> band_scores;
    std::vector<Triangles> repair_tris; ///< per repair pass
    std::vector<std::vector<float>> repair_scores;
    std::vector<std::vector<std::uint32_t>> stamps; ///< per thread scratch
    TileExecutor::Ptr executor;                     ///< executor_, or a LocalTileExecutor
  };

  /** \brief Checks the parameters and the input (PCL_ERROR and false when unusable). */
  bool checkParameters() const;
  /** \brief The stages of a run, in order; each reads and extends \a w. */
  bool run();
  /** \brief True, after a PCL_ERROR and with the results cleared, once a stop was
   * requested. */
  bool cancelled();
  /** \brief run() with any exception (std::bad_alloc) turned into a PCL_ERROR and
   * false, the results cleared: nothing escapes reconstruct(). */
  bool runGuarded();
  void prepare(Work& w);
  void prepareFactories(Work& w) const;
  /** \brief reconstruct() on a process whose executor servesJobs(). */
  bool serveJobs();
  void meshCells(Work& w);
  void dropBands(Work& w);
  void stitchBands(Work& w);
  void repairStitches(Work& w);
  void assemble(Work& w);
  void zipCracks(Work& w);
  /** \brief Appends triangles and their scores to the output, from \a origin. */
  void append(const Triangles& tris, const std::vector<float>& scores,
              std::size_t origin);
  /** \brief The first exception of this process's jobs: told to the executor (other
   * processes may wait for these jobs), then rethrown. */
  static void rethrowJobError(TileExecutor& executor, const std::exception_ptr& error);
  /** \brief \a factory with every reconstruction it makes set to \a threads. */
  static Factory withThreads(const Factory& factory, unsigned threads);

  /** \brief Flag the points within \a fraction × width of some face (B: 0.5). */
  void markBands(const std::vector<Eigen::Vector3f>& positions, double fraction,
                 std::vector<std::uint8_t>& flags) const;

  /** \brief The job of face \a fi's stitch (stitchFace() without the meshing): what a
   * shipping executor sends. */
  void stitchJob(std::size_t fi, const std::vector<Chunk>& chunks,
                 const std::vector<Triangles>& dropped,
                 const std::vector<Eigen::Vector3f>& positions,
                 std::vector<std::uint32_t>& stamp, TileJob& job) const;

  /** \brief Stitch face \a fi: mesh its doubled band with every triangle of \a chunks
   * touching it as constraints and the cells' \a dropped triangles voting.
   * \a stamp is scratch of the cloud's size (marks are face-unique).
   */
  void stitchFace(const Factory& factory, std::size_t fi,
                  const std::vector<Chunk>& chunks, const std::vector<Triangles>& dropped,
                  const std::vector<Eigen::Vector3f>& positions,
                  std::vector<std::uint32_t>& stamp, Triangles& out,
                  std::vector<float>& scores) const;

  /** \brief One crack repair pass over \a chunks (which lose the un-meshed triangles);
   * false, doing nothing, when there is no crack vertex left outside the \a settled
   * vertices or more than \a max_cracks; \a cracks: how many there were. Cracks more
   * than two repair radii apart are meshed as separate regions, in parallel; \a factory's
   * reconstructions get the threads when there is only one.
   */
  bool repairCracks(const Factory& factory, const std::vector<Eigen::Vector3f>& positions,
                    const std::vector<std::uint32_t>& valid,
                    const std::vector<std::uint8_t>& settled,
                    const std::vector<std::uint8_t>& near_band, std::uint32_t mark,
                    std::size_t max_cracks, std::vector<Chunk>& chunks,
                    std::vector<std::uint32_t>& stamp, Triangles& out,
                    std::vector<float>& scores, std::size_t& cracks) const;

  /** \brief Flags of the points in blocks where the cells' own meshes were open (the
   * data's holes): boundary edges between two of them are not cracks to repair.
   * \a open gets the points on a boundary of their cell's mesh or unused by it.
   */
  std::vector<std::uint8_t>
  dataHoleVertices(const std::vector<Eigen::Vector3f>& positions,
                   const std::vector<std::uint32_t>& valid,
                   const std::vector<Triangles>& cell_tris,
                   std::vector<std::uint8_t>& open) const;

  /** \brief Crack repair radius: the narrowest band width. */
  double repairRadius() const;

  /** \brief Hash key of the grid cell of size \a cell at \a p, shifted by (dx,dy,dz). */
  static std::int64_t gridKey(const Eigen::Vector3f& p, double cell, int dx, int dy,
                              int dz);

  /** \brief Mesh \a points (cloud indices) with \a constraints (cloud indices) by a fresh
   * reconstruction from \a factory, with the meshes \a given (over \a points) voting as
   * extra samples; new triangles use only \a points. Appends the non-constraint
   * triangles, in cloud indices, to \a out.
   */
  bool meshRegion(const Factory& factory, const std::vector<std::uint32_t>& points,
                  const Triangles& constraints, const std::vector<Triangles>& given,
                  Triangles& out, std::vector<float>& out_scores) const;

  /** \brief The local problem of meshRegion() (\a points first, then the constraints'
   * other vertices), self-contained. O(points + constraints). */
  void makeRegionJob(const std::vector<std::uint32_t>& points,
                     const Triangles& constraints, const std::vector<Triangles>& given,
                     TileJob& job) const;
  /** \brief Meshes \a job by a fresh reconstruction from \a factory: its new triangles
   * (and the closers of fillTriangularHoles()) in local indices. Needs no input cloud. */
  bool solveRegionJob(const Factory& factory, const TileJob& job,
                      TileJobResult& out) const;
  /** \brief Appends \a result mapped through \a global. */
  static void appendGlobal(const std::vector<std::uint32_t>& global,
                           const TileJobResult& result, Triangles& out,
                           std::vector<float>& scores);

  /** \brief Faces closing the three-edge holes of \a mesh (all faces at its first
   * \a region vertices of \a cloud) whose corners are region vertices, when manifold
   * and clashing with no face of \a mesh (TriangleClashFilter).
   */
  static Triangles fillTriangularHoles(const Triangles& mesh, std::size_t region,
                                       const PointCloud& cloud);

  /** Bands are at least this many mean edge lengths wide. */
  static constexpr double kMinBandEdges = 6.0;
  /** At most this many crack repair passes after stitching (see repairStitches()). */
  static constexpr int kRepairPasses = 4;
  /** Longest edge of a zipping triangle (zipSeams()), in mean edge lengths of the cells'
   * meshes: a crack one or two point spacings wide closes, a real hole does not. */
  static constexpr double kZipEdges = 2.0;
  /** Blocks with more open cell-mesh vertices than this fraction are the data's holes. */
  static constexpr double kOpenFraction = 0.02;

  TilingMode mode_ = TilingMode::Octree;
  std::size_t target_points_ = 50000;
  Eigen::Vector3i grid_ = Eigen::Vector3i(2, 2, 2);
  double band_ = 0.075;
  bool zip_seams_ = true;
  Factory cell_factory_;
  Factory stitch_factory_;
  unsigned threads_ = 0;
  std::function<void(std::size_t, std::size_t)> progress_;
  RunControl::Ptr control_;
  TileExecutor::Ptr executor_;

  std::vector<TileCell> cells_;
  std::vector<TileFace> faces_;
  Triangles triangles_;
  std::vector<float> scores_;
  std::vector<std::uint32_t> origins_;
  std::vector<std::pair<std::string, double>> stage_seconds_;
};

} // namespace pcl_consensus
