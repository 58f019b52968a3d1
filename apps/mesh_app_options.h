/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Command line of pcl_consensus_mesh (DESIGN §8): parsing and validation only.
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace app {

enum class Method
{
  Consensus,
  Bpa,
  Tiled
};
enum class NormalsMode
{
  Auto,
  Keep,
  Estimate
};
enum class Denoise
{
  None,
  Mls
};
enum class ColorBy
{
  None,
  Score,
  Quality,
  Cell ///< --method tiled: the cell (or stitch) that made each face
};

/** Everything the command line sets; unset optionals keep the library defaults. */
struct MeshAppOptions
{
  std::string input;
  std::string output;
  Method method = Method::Consensus;
  std::string sampler = "bpa"; ///< bpa | tsd | both | gp3
  bool sampler_given = false;
  std::optional<std::size_t>
    samples;                 ///< BPA radii in the sweep (passes for --method bpa)
  std::vector<double> radii; ///< explicit radii, cloud units
  std::optional<unsigned> k; ///< tangent-Delaunay neighbourhood size
  std::vector<std::string> from_meshes;
  std::optional<bool> pairs;
  std::optional<bool> clash;
  std::optional<bool> islands; ///< --seeds islands (true) | grow (false)
  std::optional<std::uint32_t> min_votes;
  unsigned threads = 0; ///< 0 = all cores
  std::optional<std::size_t> tile_points;
  NormalsMode normals = NormalsMode::Auto;
  unsigned normal_k = 16;
  bool normal_k_given = false;
  Denoise denoise = Denoise::None;
  std::optional<double> mls_radius;
  std::string report;
  ColorBy color_by = ColorBy::None;
  bool progress = false;
  bool quiet = false;
  bool ascii = false;
  std::uint64_t seed = 0;
  bool help = false;
};

/** Parses argv. Returns false with \a error set to one line naming the option and value
 * (exit code 2); \a options.help is set by --help/-h (nothing else is checked then). */
bool parseMeshAppOptions(int argc, const char* const* argv, MeshAppOptions& options,
                         std::string& error);

/** Checks option combinations and output paths before any work (exit 2 on failure). */
bool validateMeshAppOptions(const MeshAppOptions& options, std::string& error);

/** The --help text. */
std::string meshAppUsage(const char* argv0);

} // namespace app
} // namespace pcl_consensus
