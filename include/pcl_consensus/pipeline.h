/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/hole_filler.h>
#include <pcl_consensus/mesh_matching.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/pipeline_options.h>
#include <pcl_consensus/progress.h>
#include <pcl_consensus/tile_executor.h>
#include <pcl_consensus/triangle.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief A cloud as a sensor or a file gave it, with what is known about it. */
struct PipelineInput
{
  /** The points: may hold non-finite points (an organized depth frame's invalid
   * pixels), may be organized (width × height). Required. */
  pcl::PointCloud<pcl::PointNormal>::ConstPtr cloud;
  bool has_normals = false; ///< the normal fields carry data (else they are ignored)
  /** The sensor position, when known (an organized frame, a PCD viewpoint, a ROS frame
   * origin): estimated normals are then oriented toward it. */
  bool has_sensor_origin = false;
  /// That position (cloud frame), used when has_sensor_origin
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();
  /** How messages name the input (a file name, a topic). */
  std::string name = "the input";
  /** The input's own faces when it is a mesh (indices into \a cloud): without normals
   * in the file, its vertex normals are the area-weighted face normals (retiling). */
  std::vector<pcl::Vertices> polygons;
  /** Meshes made elsewhere: when given, the consensus of these meshes over the cloud's
   * points replaces the samplers (`--from-meshes`). */
  std::vector<MeshGeometry> meshes;
};

/** \brief The report's "run" section: what the pipeline did to get the mesh. */
struct PipelineRunInfo
{
  std::string input;              ///< front end: the input's name (file, topic)
  std::string output;             ///< front end: where the mesh goes (may be empty)
  std::string method;             ///< "consensus", "bpa", "tiled" or "from-meshes"
  std::string sampler;            ///< toString(SamplerKind) for sampler runs, else empty
  std::string score;              ///< toString(ScoreMode) for consensus runs, else empty
  std::size_t points_in_file = 0; ///< points of the input cloud
  std::size_t dropped_non_finite = 0; ///< of those, dropped for a NaN/Inf coordinate
  std::string normals;                ///< how the normals were obtained
  /** How the normals' sides were chosen (docs/orientation.md): "input" (kept),
   * "mesh-faces", "sensor" (the input's origin), "viewpoint", "viewpoints", "global"
   * (orientNormalsGlobally). */
  std::string orientation;
  std::string orientation_scene;       ///< global: "2.5-d", "inside" or "outside"
  std::size_t orientation_regions = 0; ///< global: smooth regions
  std::size_t orientation_flipped = 0; ///< global: regions turned against the seed rule
  /** Points left out as not surface (findNonSurfacePoints, docs/orientation.md): only
   * for estimated normals of unorganized clouds, unless keep_outliers. */
  std::size_t outliers_left_out = 0;
  DenoiseMode denoise_requested = DenoiseMode::None; ///< as asked (auto, none, mls)
  DenoiseMode denoise = DenoiseMode::None;           ///< what ran (none, mls or depth)
  bool layers_measured = false;       ///< auto: the layer test ran (layers below)
  double layer_ratio = 0.0;           ///< LayerStats::ratio (thickness / spacing)
  double layer_thickness = 0.0;       ///< LayerStats::thickness, cloud units
  double mls_radius = 0.0;            ///< mls: the projection radius used, cloud units
  std::size_t mls_points_moved = 0;   ///< mls: points the projection moved
  double depth_step = 0.0;            ///< depth: the quantisation coefficient k, 1/m
  std::size_t depth_points_moved = 0; ///< depth: points moved along their rays
  double depth_mean_shift = 0.0;      ///< depth: their mean move, cloud units
  std::size_t meshes = 0;             ///< given meshes (from-meshes)
  MatchedMeshes matched; ///< their matching counts (meshes cleared after the run)
  std::size_t cells = 0; ///< tiled: cells
  /// Ball pivoting ran (sweep or --method bpa): overfull_pivots below is reported.
  bool ball_pivoting = false;
  /// Pivots and seed attempts that read more than BallPivotingStats::kOverfullReads
  /// points (balls far larger than the local spacing: the slow case, issue 19).
  std::size_t overfull_pivots = 0;
  /// Hole filling ran (--close-holes, --watertight): holes below is reported.
  bool holes_filled = false;
  HoleFillingReport holes; ///< the patches; faces from holes.first_patch_face on
  std::uint64_t seed = 0;  ///< PipelineOptions::seed, recorded as given
};

/** \brief The whole report of a run: the mesh measures (docs/design.md §9) and the run.
 */
struct PipelineReport
{
  MeshReport mesh;     ///< the mesh measures (docs/design.md §9)
  PipelineRunInfo run; ///< what the pipeline did
};

/** \brief Writes \a report as one JSON object: the MeshReport keys (writeJson of
 * mesh_report.h), then "run": {input, output, method, points_in_file,
 * dropped_non_finite, normals, denoise_requested, denoise, [layer_ratio,
 * layer_thickness], [mls_radius, mls_points_moved], [depth_step, depth_points_moved,
 * depth_mean_shift], [meshes,
 * dropped_non_finite, normals, orientation, [orientation_scene, orientation_regions,
 * orientation_regions_flipped], outliers_left_out, denoise_requested, denoise,
 * [layer_ratio, layer_thickness], [mls_radius, mls_points_moved], [meshes,
 * mesh_triangles, dropped_unmatched, dropped_degenerate, flipped_meshes], [cells],
 * [overfull_pivots], [holes {holes_closed, holes_left, added_vertices, patch_faces,
 * patch_area, first_patch_face, removed_faces, left {"<loop>": {edges, length,
 * reason}}}], seed}.
 * \param[out] out the stream written to
 * \param[in] report the mesh measures and the run section written
 * \param[in] indent spaces per nesting level (default 2); 0 writes one line */
void writeJson(std::ostream& out, const PipelineReport& report, int indent = 2);

/** \brief summaryLine() of the mesh (mesh_report.h) with the orientation before the
 * time: `..., non-manifold 0 (0 edges, 0 vertices), orientation global 2.5-d (3 of 120
 * regions flipped), 1.23 s`; "orientation" is left out when the input's normals were
 * kept; `, 400 outliers left out` follows when points were left out.
 * \param[in] report the run's report
 * \return the line, without a newline */
std::string summaryLine(const PipelineReport& report);

/** \brief writeJson() into a string.
 * \param[in] report the mesh measures and the run section written
 * \param[in] indent spaces per nesting level (default 2)
 * \return the JSON text */
std::string toJson(const PipelineReport& report, int indent = 2);

/** \brief writeJson() into the file \a path, atomically (AtomicFile: complete or not at
 * all, an earlier file kept on failure); false with \a error set (one line).
 * \param[in] path the file written
 * \param[in] report the mesh measures and the run section written
 * \param[out] error the reason on failure
 * \return true when the file is complete */
bool saveJson(const std::string& path, const PipelineReport& report, std::string& error);

/** \brief Estimated peak resident memory in bytes of MeshingPipeline::run on \a points
 * points with \a options: a linear fit, base + bytes per point by method and sampler,
 * to peaks measured with the app's --report peak_memory_bytes
 * (docs/notes/run-faults-and-progress.md); tiled runs add, per thread, the per-point cost
 * of a cell of tile_points. Meant for a refusal before the work (pcl_consensus_mesh
 * --max-memory), so it errs high. O(1).
 * \param[in] options the run's options (method, sampler, tile_points, threads)
 * \param[in] points the input's point count
 * \return the estimate in bytes */
std::uint64_t estimatePeakMemoryBytes(const PipelineOptions& options, std::size_t points);

/** \brief How a run ended; the values are pcl_consensus_mesh's exit codes. */
enum class PipelineStatus
{
  Ok = 0,             ///< a mesh was made
  InvalidOptions = 2, ///< validatePipelineOptions() failed
  InvalidInput = 3,   ///< too few finite points, no usable normals, a bad given mesh
  NoMesh = 4,         ///< the method produced no triangle (or ran out of memory)
  Cancelled = 130     ///< a stop was requested (requestStop()); 128 + SIGINT
};

/** \brief How much of the report a run computes. */
enum class ReportLevel
{
  None,    ///< no report (fastest)
  Summary, ///< everything but the face-intersection count (the costly part)
  Full     ///< everything (default)
};

/** \brief What a run produced. */
struct PipelineResult
{
  PipelineStatus status = PipelineStatus::Ok; ///< how the run ended
  std::string error;                          ///< one line when status != Ok
  /** The finite input points in input order, as meshed: their normals as used, their
   * positions moved when denoised. Vertex i of the mesh is point kept_indices[i] of the
   * input cloud; vertices from kept_indices.size() on were added by hole filling. */
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
  std::vector<std::uint32_t> kept_indices; ///< input index of each point of cloud
  Triangles triangles;                     ///< the mesh, indexing cloud
  std::vector<float> scores; ///< consensus score per face (empty for bpa; 0 for patches)
  std::vector<std::uint32_t> origins; ///< tiled: the cell (or stitch) of each face
  PipelineReport report; ///< the report, as far as the report level computes it
};

/** \brief The whole job from a cloud in memory to a mesh with its report
 * (docs/design.md §12), shared by every front end:
 *
 * 1. drop points with a non-finite coordinate, keeping the others in order
 *    (PipelineResult::kept_indices);
 * 2. given meshes: match their vertices onto the points (matchMeshesToCloud);
 * 3. normals by the policy: keep, or estimate (PCA, k = normal_k) and orient toward the
 *    sensor when known, else by MST propagation;
 * 4. optional MLS projection (projectMovingLeastSquares);
 * 5. mesh by the method: ConsensusReconstruction over the samplers (or the given
 *    meshes), TiledConsensusReconstruction, or one plain BallPivoting run;
 *    then, when asked (close_holes, watertight), HoleFiller's patches;
 * 6. the report (computeMeshReport, stage timings, peak memory, the run section).
 *
 * Never throws: every failure is a status with a one-line error. Stage times are
 * measured inside; a front end adds its own (reading, writing) to
 * result.report.mesh.stage_seconds. The OpenMP thread count is the caller's to set
 * (process-wide); options.threads is passed to every stage that takes one.
 */
class MeshingPipeline
{
public:
  using Ptr = std::shared_ptr<MeshingPipeline>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const MeshingPipeline>; ///< shared pointer to const
  /** \brief Receives one note line (no newline). */
  using NoteCallback = std::function<void(const std::string&)>;

  /** \brief A pipeline with the default options (PipelineOptions{}). */
  MeshingPipeline() = default;
  /** \brief A pipeline with \a options.
   * \param[in] options the options, copied; checked by run() (validatePipelineOptions) */
  explicit MeshingPipeline(const PipelineOptions& options) : options_(options) {}

  /** \brief The options (default: PipelineOptions{}).
   * \param[in] options the options, copied; checked by run() */
  void setOptions(const PipelineOptions& options) { options_ = options; }
  /** \brief The options. \return the options of the next run() */
  const PipelineOptions& getOptions() const { return options_; }

  /** \brief How much report to compute (default ReportLevel::Full).
   * \param[in] level none, summary or full */
  void setReportLevel(ReportLevel level) { report_level_ = level; }
  /** \brief How much report to compute. \return the level, ReportLevel::Full by default
   */
  ReportLevel getReportLevel() const { return report_level_; }

  /** \brief Progress of the stages (default none). Every stage sends a first event
   * (done 0) and a last one (done == total), and in between: "sampling" samples done
   * (with two samplers the second's samples are added to the first's, so the total
   * grows once), "extraction" faces added of 2 × points (a closed mesh's faces; the
   * last event jumps to the total), "cells" cells meshed, "stitching"
   * face classes stitched, "ball_pivoting" radii. Called from the worker threads too,
   * serialised, never concurrently.
   * \param[in] callback the receiver of progress events; empty for none */
  void setProgressCallback(ProgressCallback callback) { progress_ = std::move(callback); }

  /** \brief The stop request of the runs: requestStop() (any thread, async-signal-safe)
   * makes the running (or next) run() end within about a second with
   * PipelineStatus::Cancelled, no mesh and error "cancelled"; it stays set until
   * getRunControl()->reset(). setRunControl() shares one with other objects (its
   * progress callback is not used: setProgressCallback() is). Default: a control of
   * the pipeline's own.
   * \param[in] control the shared control; null restores a control of the pipeline's own
   */
  void setRunControl(const RunControl::Ptr& control)
  {
    control_ = control ? control : std::make_shared<RunControl>();
  }
  /** \brief The stop request of the runs. \return the control, never null */
  const RunControl::Ptr& getRunControl() const { return control_; }
  /** \brief Asks the running (or next) run() to stop; any thread, async-signal-safe. */
  void requestStop() const noexcept { control_->requestStop(); }

  /** \brief Notes for the user, one line each, e.g. "estimating normals (k = 16)"
   * (default none).
   * \param[in] callback the receiver of note lines; empty for none */
  void setNoteCallback(NoteCallback callback) { note_ = std::move(callback); }

  /** \brief Where a tiled run's cells and stitches execute
   * (TiledConsensusReconstruction::setExecutor); default null: this process. With an
   * executor whose finishesRun() is false, run() ends after the stitches with status Ok
   * and no mesh (the finishing process has it; give such processes ReportLevel::None).
   * With one that servesJobs(), run() skips every stage but the tiled one, whose jobs
   * arrive from the finishing process: \a input may be an empty cloud.
   * \param[in] executor the executor; null for this process (LocalTileExecutor) */
  void setTileExecutor(const TileExecutor::Ptr& executor) { executor_ = executor; }
  /** \brief The tiled runs' executor. \return it, null by default */
  const TileExecutor::Ptr& getTileExecutor() const { return executor_; }

  /** \brief The number of stages run() will report for \a input (for progress bars).
   * \param[in] input the input run() would get (given meshes and polygons add or skip
   *            stages)
   * \return the number of stages with progress events */
  std::size_t stageCount(const PipelineInput& input) const;

  /** \brief Runs the pipeline; false (and result.status, result.error) on failure, with
   * no mesh.
   * \param[in] input the cloud and what is known about it
   * \param[out] result the mesh, its report and the status (overwritten)
   * \return true when result.status is PipelineStatus::Ok */
  bool run(const PipelineInput& input, PipelineResult& result) const;

  /** \brief Class name for messages. \return "MeshingPipeline" */
  std::string getClassName() const { return "MeshingPipeline"; }

private:
  class Run;

  PipelineOptions options_;
  ReportLevel report_level_ = ReportLevel::Full;
  ProgressCallback progress_;
  RunControl::Ptr control_ = std::make_shared<RunControl>();
  NoteCallback note_;
  TileExecutor::Ptr executor_;
};

} // namespace pcl_consensus
