/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Command line of pcl_consensus_mesh (docs/design.md §8): parsing and validation only.
 * The meshing options are the library's table (pipeline_options.h); this file adds the
 * app's own: files, report, colours, terminal output.
 */
#pragma once

#include <pcl_consensus/face_values.h>
#include <pcl_consensus/pipeline_options.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace app {

/** How progress is shown on stderr (--progress). */
enum class ProgressMode
{
  Auto,  ///< default: one redrawn line per stage when stderr is a terminal, else nothing
  Plain, ///< --progress, --progress plain: whole lines (stages, every tenth), for logs
  Off    ///< --progress off
};

/** Everything the command line sets. */
struct MeshAppOptions
{
  std::string input;
  std::string output;
  PipelineOptions pipeline; ///< --method, --sampler, … (the library's table)
  std::vector<std::string> from_meshes; ///< --from-meshes m1 m2 …
  std::string report;                   ///< --report FILE.json
  std::optional<FaceValue> color_by;    ///< --color-by score|quality|cell
  ProgressMode progress = ProgressMode::Auto;
  bool progress_given = false;  ///< --progress appeared (--quiet then conflicts)
  std::uint64_t max_memory = 0; ///< --max-memory SIZE in bytes; 0: MemAvailable
  bool quiet = false;
  bool ascii = false;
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
