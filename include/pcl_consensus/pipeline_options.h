/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/consensus_extractor.h>

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief How MeshingPipeline meshes (docs/design.md §12). */
enum class MeshingMethod
{
  Consensus, ///< ConsensusReconstruction over the samplers (default)
  Bpa,       ///< one plain multi-radius BallPivoting run (for comparison)
  Tiled      ///< TiledConsensusReconstruction: cells in parallel, bands stitched
};

/** \brief The consensus samplers. */
enum class SamplerKind
{
  Bpa,              ///< BallPivotingSampler: the BPA radius sweep
  TangentDelaunay,  ///< TangentDelaunaySampler (default)
  Both,             ///< the BPA sweep and tangent Delaunay voting together
  GreedyProjection, ///< PCL's GP3 over a mu × search-radius grid
  Grid ///< OrganizedGridSampler: grid triangulations of a depth image's pixel lattice
       ///< (organized input only; the default for it with --method consensus)
};

/** \brief Where the normals come from. */
enum class NormalsPolicy
{
  Auto,    ///< keep the input's when all are valid, else estimate (default)
  Keep,    ///< keep the input's; an error when any is missing or invalid
  Estimate ///< always estimate (PCA) and orient
};

/** \brief Optional smoothing of the points before meshing. */
enum class DenoiseMode
{
  None, ///< mesh the given points
  Mls,  ///< MLS projection (MlsProjection, the points move)
  Auto, ///< Depth for a depth frame (the grid sampler's input), else Mls when the cloud
        ///< is layered (detectLayers(), overlapping scans), else None (default)
  Depth ///< each point of a depth frame moves along its viewing ray onto an
        ///< edge-preserving fit of the depth image (organized input only)
};

/** \brief One scan position of a registered multi-scan cloud (`--viewpoints FILE`).
 * Points whose input index is in [first, last] were scanned from \a position; without a
 * range (has_range false) the position may have seen any point. */
struct ScanPosition
{
  Eigen::Vector3f position = Eigen::Vector3f::Zero(); ///< where the scanner stood
  bool has_range = false;                             ///< first and last below are set
  std::uint64_t first = 0; ///< first input point index of this scan (inclusive)
  std::uint64_t last = 0;  ///< last input point index of this scan (inclusive)
};

/** \brief Everything that decides a pipeline run; unset optionals keep the library
 * classes' own defaults. The same struct is filled by every front end (the
 * pcl_consensus_mesh app, the ROS node, the MPI driver) through setPipelineOption(), so
 * names, validation and defaults are the same everywhere. */
struct PipelineOptions
{
  MeshingMethod method = MeshingMethod::Consensus; ///< how to mesh (default consensus)
  /// The consensus sampler (default tangent Delaunay)
  SamplerKind sampler = SamplerKind::TangentDelaunay;
  bool sampler_given = false;         ///< sampler was set explicitly
  std::optional<std::size_t> samples; ///< BPA radii in the sweep (passes for Bpa)
  std::vector<double> radii;          ///< explicit radii, cloud units
  std::optional<unsigned> k;          ///< tangent-Delaunay neighbourhood size
  std::optional<unsigned> seed_cover; ///< tangent-Delaunay seed cover (0 = every point)
  std::optional<bool> pairs;          ///< extractor gap-crossing pairs
  std::optional<bool> clash;          ///< clash filter
  std::optional<bool> islands;        ///< islands seeding (true) or grow (false)
  std::optional<std::uint32_t> min_votes; ///< extractor vote threshold (default 1)
  /** Candidate order (docs/design.md §4.8); the quality modes use the radius ratio. */
  std::optional<ScoreMode> score;
  unsigned threads = 0; ///< 0 = all cores
  /// Tiled: target points per cell (default 50,000)
  std::optional<std::size_t> tile_points;
  /// Where the normals come from (default auto)
  NormalsPolicy normals = NormalsPolicy::Auto;
  unsigned normal_k = 16;                  ///< neighbours for estimation and orientation
  bool normal_k_given = false;             ///< normal_k was set explicitly
  DenoiseMode denoise = DenoiseMode::Auto; ///< smoothing before meshing (default auto)
  std::optional<double> mls_radius;        ///< cloud units; default 2.5 × median spacing
  /** Depth quantisation coefficient k (1/m, steps of k·z²) of --denoise depth; default
   * 2.85e-3, a Kinect v1's (src/pipeline/depth_denoise.h). */
  std::optional<double> depth_step;
  std::uint64_t seed = 0; ///< recorded in the report
  /** The sensor position (--viewpoint): estimated normals face it; overrides the
   * input's sensor origin (docs/orientation.md). */
  std::optional<Eigen::Vector3f> viewpoint;
  /** Scan positions (--viewpoints FILE): each estimated normal
   * faces the position that sees it (orientNormalsTowardViewpoints()). */
  std::vector<ScanPosition> viewpoints;
  /** Mesh points that are not surface too (--keep-outliers; default: left out when the
   * normals are estimated for an unorganized cloud). */
  bool keep_outliers = false;
  /** Close boundary loops of at most this many edges with faired patches (HoleFiller,
   * docs/hole-filling.md); 0 = none (default). */
  std::size_t close_holes = 0;
  /** Close every loop of every component meant to be closed (HoleFiller). */
  bool watertight = false;
};

/** \brief Names used on command lines and in reports ("consensus", "tsd", …).
 * \param[in] method the meshing method
 * \return its option value, e.g. "consensus", "bpa", "tiled"; a static string */
const char* toString(MeshingMethod method);
/** \brief The option value of a sampler.
 * \param[in] sampler the consensus sampler
 * \return e.g. "tsd", "bpa", "both", "gp3", "grid"; a static string */
const char* toString(SamplerKind sampler);
/** \brief The option value of a normals policy.
 * \param[in] normals where the normals come from
 * \return "auto", "keep" or "estimate"; a static string */
const char* toString(NormalsPolicy normals);
/** \brief The option value of a denoise mode.
 * \param[in] denoise the smoothing mode
 * \return "none", "mls" or "auto"; a static string */
const char* toString(DenoiseMode denoise);
/** \brief The option value of a score mode.
 * \param[in] score the candidate order
 * \return "votes", "quality" or "votes-quality"; a static string */
const char* toString(ScoreMode score);

/** \brief One named option of PipelineOptions: the table every front end parses from.
 */
struct PipelineOptionSpec
{
  const char* name;  ///< e.g. "tile-points" (ROS spells it tile_points; both are found)
  const char* value; ///< e.g. "N", "on|off"; empty for a flag (value "" or on|off)
  const char* help;  ///< one or more lines, '\n' separated
  /** Parses \a value into \a options; on failure sets \a error to one line naming
   * \a shown (how the caller spells the option, e.g. "--k" or "~k"). */
  bool (*set)(PipelineOptions& options, const std::string& shown,
              const std::string& value, std::string& error);
};

/** \brief The option table, in --help order.
 * \return the table (static, built once) */
const std::vector<PipelineOptionSpec>& pipelineOptionSpecs();

/** \brief The spec called \a name ('_' and '-' are the same).
 * \param[in] name the option's name without dashes, e.g. "tile-points" or "tile_points"
 * \return the spec, nullptr when none has that name */
const PipelineOptionSpec* findPipelineOption(const std::string& name);

/** \brief Sets option \a name from its text \a value; false with a one-line \a error
 * (unknown option, malformed or out-of-range value). \a shown is how messages spell
 * the option; empty means "--name".
 * \param[in,out] options the options changed
 * \param[in] name the option's name ('_' and '-' are the same)
 * \param[in] value the option's text value
 * \param[out] error the reason on failure
 * \param[in] shown how messages spell the option (default: "--name")
 * \return true when the option was set */
bool setPipelineOption(PipelineOptions& options, const std::string& name,
                       const std::string& value, std::string& error,
                       const std::string& shown = {});

/** \brief Checks the combination of options before any work: false with one line in
 * \a error (e.g. "--tile-points needs --method tiled"). \a given_meshes: the run meshes
 * given meshes (--from-meshes) instead of running samplers.
 * \param[in] options the options checked
 * \param[in] given_meshes true when the run meshes given meshes
 * \param[out] error the reason on failure
 * \return true when the combination is valid */
bool validatePipelineOptions(const PipelineOptions& options, bool given_meshes,
                             std::string& error);

/** \brief The table as --help text: one option per paragraph, values aligned.
 * \return the text, one line per option and help line */
std::string pipelineOptionsUsage();

} // namespace pcl_consensus
