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
  DenoiseMode denoise_requested = DenoiseMode::None; ///< as asked (auto, none, mls)
  DenoiseMode denoise = DenoiseMode::None;           ///< what ran (none or mls)
  bool layers_measured = false; ///< auto: the layer test ran (layers below)
  double layer_ratio = 0.0;     ///< LayerStats::ratio (thickness / spacing)
  double layer_thickness = 0.0; ///< LayerStats::thickness, cloud units
  double mls_radius = 0.0;
  std::size_t mls_points_moved = 0;
  std::size_t meshes = 0; ///< given meshes (from-meshes)
  MatchedMeshes matched;  ///< their matching counts (meshes cleared after the run)
  std::size_t cells = 0;  ///< tiled: cells
  /// Ball pivoting ran (sweep or --method bpa): overfull_pivots below is reported.
  bool ball_pivoting = false;
  /// Pivots and seed attempts that read more than BallPivotingStats::kOverfullReads
  /// points (balls far larger than the local spacing: the slow case, issue 19).
  std::size_t overfull_pivots = 0;
  /// Hole filling ran (--close-holes, --watertight): holes below is reported.
  bool holes_filled = false;
  HoleFillingReport holes; ///< the patches; faces from holes.first_patch_face on
  std::uint64_t seed = 0;
};

/** \brief The whole report of a run: the mesh measures (docs/design.md §9) and the run.
 */
struct PipelineReport
{
  MeshReport mesh;
  PipelineRunInfo run;
};

/** \brief Writes \a report as one JSON object: the MeshReport keys (writeJson of
 * mesh_report.h), then "run": {input, output, method, points_in_file,
 * dropped_non_finite, normals, denoise_requested, denoise, [layer_ratio,
 * layer_thickness], [mls_radius, mls_points_moved], [meshes,
 * mesh_triangles, dropped_unmatched, dropped_degenerate, flipped_meshes], [cells],
 * [overfull_pivots], [holes {holes_closed, holes_left, added_vertices, patch_faces,
 * patch_area, first_patch_face, removed_faces, left {"<loop>": {edges, length,
 * reason}}}], seed}. */
void writeJson(std::ostream& out, const PipelineReport& report, int indent = 2);

/** \brief writeJson() into a string. */
std::string toJson(const PipelineReport& report, int indent = 2);

/** \brief writeJson() into the file \a path, atomically (AtomicFile: complete or not at
 * all, an earlier file kept on failure); false with \a error set (one line). */
bool saveJson(const std::string& path, const PipelineReport& report, std::string& error);

/** \brief Estimated peak resident memory in bytes of MeshingPipeline::run on \a points
 * points with \a options: a linear fit, base + bytes per point by method and sampler,
 * to peaks measured with the app's --report peak_memory_bytes
 * (docs/measurements/h-faults.md); tiled runs add, per thread, the per-point cost of a
 * cell of tile_points. Meant for a refusal before the work (pcl_consensus_mesh
 * --max-memory), so it errs high. O(1). */
std::uint64_t estimatePeakMemoryBytes(const PipelineOptions& options, std::size_t points);

/** \brief How a run ended; the values are pcl_consensus_mesh's exit codes. */
enum class PipelineStatus
{
  Ok = 0,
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
  PipelineStatus status = PipelineStatus::Ok;
  std::string error; ///< one line when status != Ok
  /** The finite input points in input order, as meshed: their normals as used, their
   * positions moved when denoised. Vertex i of the mesh is point kept_indices[i] of the
   * input cloud; vertices from kept_indices.size() on were added by hole filling. */
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud;
  std::vector<std::uint32_t> kept_indices;
  Triangles triangles;       ///< the mesh, indexing cloud
  std::vector<float> scores; ///< consensus score per face (empty for bpa; 0 for patches)
  std::vector<std::uint32_t> origins; ///< tiled: the cell (or stitch) of each face
  PipelineReport report;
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
  using Ptr = std::shared_ptr<MeshingPipeline>;
  using ConstPtr = std::shared_ptr<const MeshingPipeline>;
  using NoteCallback = std::function<void(const std::string&)>;

  MeshingPipeline() = default;
  explicit MeshingPipeline(const PipelineOptions& options) : options_(options) {}

  /** \brief The options (default: PipelineOptions{}). */
  void setOptions(const PipelineOptions& options) { options_ = options; }
  const PipelineOptions& getOptions() const { return options_; }

  /** \brief How much report to compute (default ReportLevel::Full). */
  void setReportLevel(ReportLevel level) { report_level_ = level; }
  ReportLevel getReportLevel() const { return report_level_; }

  /** \brief Progress of the stages (default none). Every stage sends a first event
   * (done 0) and a last one (done == total), and in between: "sampling" samples done
   * (with two samplers the second's samples are added to the first's, so the total
   * grows once), "extraction" faces added of 2 × points (a closed mesh's faces; the
   * last event jumps to the total), "cells" cells meshed, "stitching"
   * face classes stitched, "ball_pivoting" radii. Called from the worker threads too,
   * serialised, never concurrently. */
  void setProgressCallback(ProgressCallback callback) { progress_ = std::move(callback); }

  /** \brief The stop request of the runs: requestStop() (any thread, async-signal-safe)
   * makes the running (or next) run() end within about a second with
   * PipelineStatus::Cancelled, no mesh and error "cancelled"; it stays set until
   * getRunControl()->reset(). setRunControl() shares one with other objects (its
   * progress callback is not used: setProgressCallback() is). Default: a control of
   * the pipeline's own. */
  void setRunControl(const RunControl::Ptr& control)
  {
    control_ = control ? control : std::make_shared<RunControl>();
  }
  const RunControl::Ptr& getRunControl() const { return control_; }
  void requestStop() const noexcept { control_->requestStop(); }

  /** \brief Notes for the user, one line each, e.g. "estimating normals (k = 16)"
   * (default none). */
  void setNoteCallback(NoteCallback callback) { note_ = std::move(callback); }

  /** \brief Where a tiled run's cells and stitches execute
   * (TiledConsensusReconstruction::setExecutor); default null: this process. With an
   * executor whose finishesRun() is false, run() ends after the stitches with status Ok
   * and no mesh (the finishing process has it; give such processes ReportLevel::None).
   * With one that servesJobs(), run() skips every stage but the tiled one, whose jobs
   * arrive from the finishing process: \a input may be an empty cloud. */
  void setTileExecutor(const TileExecutor::Ptr& executor) { executor_ = executor; }
  const TileExecutor::Ptr& getTileExecutor() const { return executor_; }

  /** \brief The number of stages run() will report for \a input (for progress bars). */
  std::size_t stageCount(const PipelineInput& input) const;

  /** \brief Runs the pipeline; false (and result.status, result.error) on failure, with
   * no mesh. */
  bool run(const PipelineInput& input, PipelineResult& result) const;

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
