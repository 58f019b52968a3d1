/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/consensus_extractor.h>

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
  Auto  ///< Mls when the cloud is layered (detectLayers(), overlapping scans), else None
        ///< (default)
};

/** \brief Everything that decides a pipeline run; unset optionals keep the library
 * classes' own defaults. The same struct is filled by every front end (the
 * pcl_consensus_mesh app, the ROS node, the MPI driver) through setPipelineOption(), so
 * names, validation and defaults are the same everywhere. */
struct PipelineOptions
{
  MeshingMethod method = MeshingMethod::Consensus;
  SamplerKind sampler = SamplerKind::TangentDelaunay;
  bool sampler_given = false;         ///< sampler was set explicitly
  std::optional<std::size_t> samples; ///< BPA radii in the sweep (passes for Bpa)
  std::vector<double> radii;          ///< explicit radii, cloud units
  std::optional<unsigned> k;          ///< tangent-Delaunay neighbourhood size
  std::optional<unsigned> seed_cover; ///< tangent-Delaunay seed cover (0 = every point)
  std::optional<bool> pairs;          ///< extractor gap-crossing pairs
  std::optional<bool> clash;          ///< clash filter
  std::optional<bool> islands;        ///< islands seeding (true) or grow (false)
  std::optional<std::uint32_t> min_votes;
  /** Candidate order (docs/design.md §4.8); the quality modes use the radius ratio. */
  std::optional<ScoreMode> score;
  unsigned threads = 0; ///< 0 = all cores
  std::optional<std::size_t> tile_points;
  NormalsPolicy normals = NormalsPolicy::Auto;
  unsigned normal_k = 16; ///< neighbours for estimation and orientation
  bool normal_k_given = false;
  DenoiseMode denoise = DenoiseMode::Auto;
  std::optional<double> mls_radius; ///< cloud units; default 2.5 × median spacing
  std::uint64_t seed = 0;           ///< recorded in the report
  /** Close boundary loops of at most this many edges with faired patches (HoleFiller,
   * docs/hole-filling.md); 0 = none (default). */
  std::size_t close_holes = 0;
  /** Close every loop of every component meant to be closed (HoleFiller). */
  bool watertight = false;
};

/** \brief Names used on command lines and in reports ("consensus", "tsd", …). */
const char* toString(MeshingMethod method);
const char* toString(SamplerKind sampler);
const char* toString(NormalsPolicy normals);
const char* toString(DenoiseMode denoise);
const char* toString(ScoreMode score);

/** \brief One named option of PipelineOptions: the table every front end parses from.
 */
struct PipelineOptionSpec
{
  const char* name;  ///< e.g. "tile-points" (ROS spells it tile_points; both are found)
  const char* value; ///< e.g. "N", "on|off"; empty for none
  const char* help;  ///< one or more lines, '\n' separated
  /** Parses \a value into \a options; on failure sets \a error to one line naming
   * \a shown (how the caller spells the option, e.g. "--k" or "~k"). */
  bool (*set)(PipelineOptions& options, const std::string& shown,
              const std::string& value, std::string& error);
};

/** \brief The option table, in --help order. */
const std::vector<PipelineOptionSpec>& pipelineOptionSpecs();

/** \brief The spec called \a name ('_' and '-' are the same), nullptr when none. */
const PipelineOptionSpec* findPipelineOption(const std::string& name);

/** \brief Sets option \a name from its text \a value; false with a one-line \a error
 * (unknown option, malformed or out-of-range value). \a shown is how messages spell
 * the option; empty means "--name". */
bool setPipelineOption(PipelineOptions& options, const std::string& name,
                       const std::string& value, std::string& error,
                       const std::string& shown = {});

/** \brief Checks the combination of options before any work: false with one line in
 * \a error (e.g. "--tile-points needs --method tiled"). \a given_meshes: the run meshes
 * given meshes (--from-meshes) instead of running samplers. */
bool validatePipelineOptions(const PipelineOptions& options, bool given_meshes,
                             std::string& error);

/** \brief The table as --help text: one option per paragraph, values aligned. */
std::string pipelineOptionsUsage();

} // namespace pcl_consensus
