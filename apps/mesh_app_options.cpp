/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "mesh_app_options.h"

#include <pcl_consensus/atomic_file.h>
#include <pcl_consensus/cloud_io.h>

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <sys/stat.h>

namespace pcl_consensus {
namespace app {

namespace {

/** Whether \a path can be created or overwritten: its directory exists and is writable,
 * and it is not itself a directory. */
bool
writablePath(const std::string& path, const char* what, std::string& error)
{
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    error = std::string(what) + " " + path + " is a directory";
    return false;
  }
  const std::string dir = directoryOf(path);
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    error = std::string(what) + " " + path + ": directory " + dir + " does not exist";
    return false;
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    error = std::string(what) + " " + path + ": directory " + dir + " is not writable";
    return false;
  }
  return true;
}

/** "500M", "8G", "1.5g", "4096" (bytes; K, M, G, T are powers of 1024) into bytes. */
bool
parseByteSize(const std::string& text, std::uint64_t& bytes)
{
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || !(v > 0.0))
    return false;
  const std::string unit(end);
  static const char* const kUnits = "kmgt";
  const char* u = unit.size() == 1 ? std::strchr(kUnits, std::tolower(unit[0])) : nullptr;
  if (!unit.empty() && (unit.size() != 1 || !u || unit[0] == '\0'))
    return false;
  const double scale = u ? std::pow(1024.0, 1 + static_cast<int>(u - kUnits)) : 1.0;
  if (!(v * scale >= 1.0 && v * scale < 1.8e19))
    return false;
  bytes = static_cast<std::uint64_t>(v * scale);
  return true;
}

/** The app's own options; everything else is the library's table. */
struct AppOption
{
  const char* name;
  bool takes_value;
  bool (*set)(MeshAppOptions& o, const std::string& value, std::string& error);
};

const AppOption kAppOptions[] = {
  {"--report", true,
   [](MeshAppOptions& o, const std::string& v, std::string& e) {
     if (v.empty()) {
       e = "empty file name for --report";
       return false;
     }
     o.report = v;
     return true;
   }},
  {"--color-by", true,
   [](MeshAppOptions& o, const std::string& v, std::string& e) {
     if (v == "score")
       o.color_by = FaceValue::Score;
     else if (v == "quality")
       o.color_by = FaceValue::Quality;
     else if (v == "cell")
       o.color_by = FaceValue::Cell;
     else {
       e = "invalid value '" + v + "' for --color-by (expected score, quality or cell)";
       return false;
     }
     return true;
   }},
  {"--max-memory", true,
   [](MeshAppOptions& o, const std::string& v, std::string& e) {
     if (!parseByteSize(v, o.max_memory)) {
       e = "invalid value '" + v + "' for --max-memory (expected e.g. 500M, 8G)";
       return false;
     }
     return true;
   }},
  {"--quiet", false,
   [](MeshAppOptions& o, const std::string&, std::string&) { return o.quiet = true; }},
  {"--ascii", false,
   [](MeshAppOptions& o, const std::string&, std::string&) { return o.ascii = true; }},
};

const AppOption*
findAppOption(const std::string& name)
{
  for (const AppOption& a : kAppOptions)
    if (name == a.name)
      return &a;
  return nullptr;
}

} // namespace

bool
parseMeshAppOptions(int argc, const char* const* argv, MeshAppOptions& o,
                    std::string& error)
{
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      o.help = true;
      return true;
    }
    if (arg.size() < 2 || arg[0] != '-' || arg[1] != '-') {
      if (arg.size() > 1 && arg[0] == '-') {
        error = "unknown option " + arg;
        return false;
      }
      positional.push_back(arg);
      continue;
    }
    // --name=value or --name value
    std::string value;
    const std::size_t eq = arg.find('=');
    const bool has_inline = eq != std::string::npos;
    if (has_inline) {
      value = arg.substr(eq + 1);
      arg.resize(eq);
    }
    if (arg == "--from-meshes") { // every following argument up to the next option
      if (has_inline)
        o.from_meshes.push_back(value);
      while (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0)
        o.from_meshes.push_back(argv[++i]);
      if (o.from_meshes.empty()) {
        error = "missing value for --from-meshes (one or more mesh files)";
        return false;
      }
      continue;
    }
    if (arg == "--progress") { // optional value: auto, plain or off (default plain)
      if (!has_inline && i + 1 < argc
          && (std::string(argv[i + 1]) == "auto" || std::string(argv[i + 1]) == "plain"
              || std::string(argv[i + 1]) == "off"))
        value = argv[++i];
      if (value.empty() || value == "plain")
        o.progress = ProgressMode::Plain;
      else if (value == "auto")
        o.progress = ProgressMode::Auto;
      else if (value == "off")
        o.progress = ProgressMode::Off;
      else {
        error
          = "invalid value '" + value + "' for --progress (expected auto, plain or off)";
        return false;
      }
      o.progress_given = true;
      continue;
    }
    const AppOption* own = findAppOption(arg);
    const PipelineOptionSpec* spec = own ? nullptr : findPipelineOption(arg.substr(2));
    const bool library = spec && arg.find('_') == std::string::npos;
    if (!own && !library) {
      error = "unknown option " + arg;
      return false;
    }
    if (own && !own->takes_value && has_inline) {
      error = arg + " takes no value";
      return false;
    }
    if ((library ? *spec->value != '\0' : own->takes_value) && !has_inline) {
      if (i + 1 >= argc) {
        error = "missing value for " + arg;
        return false;
      }
      value = argv[++i];
    }
    if (own ? !own->set(o, value, error)
            : !setPipelineOption(o.pipeline, arg.substr(2), value, error))
      return false;
  }
  if (positional.empty()) {
    error = "missing INPUT and OUTPUT";
    return false;
  }
  if (positional.size() == 1) {
    error = "missing OUTPUT"
            + std::string(o.from_meshes.empty() ? ""
                                                : " (--from-meshes takes every argument "
                                                  "up to the next option)");
    return false;
  }
  if (positional.size() > 2) {
    error = "unexpected argument " + positional[2];
    return false;
  }
  o.input = positional[0];
  o.output = positional[1];
  return true;
}

bool
validateMeshAppOptions(const MeshAppOptions& o, std::string& error)
{
  const auto fail = [&error](const std::string& message) {
    error = message;
    return false;
  };
  const PipelineOptions& p = o.pipeline;
  if (o.quiet && o.progress_given && o.progress != ProgressMode::Off)
    return fail("--quiet and --progress exclude each other");
  if (!validatePipelineOptions(p, !o.from_meshes.empty(), error))
    return false;
  if (p.method == MeshingMethod::Bpa && o.color_by == FaceValue::Score)
    return fail("--color-by score needs --method consensus (plain BPA has no votes)");
  if (p.method != MeshingMethod::Tiled && o.color_by == FaceValue::Cell)
    return fail("--color-by cell needs --method tiled (only tiles have cells)");
  const FileFormat out = fileFormatFromPath(o.output);
  if (out != FileFormat::Ply && out != FileFormat::Obj && out != FileFormat::Off
      && out != FileFormat::Vtk)
    return fail("unsupported OUTPUT format: " + o.output
                + " (expected .ply, .obj, .off or .vtk)");
  if (o.ascii && out != FileFormat::Ply)
    return fail("--ascii applies to .ply output only (OBJ, OFF and VTK are always text)");
  if (o.color_by && out == FileFormat::Obj)
    return fail("--color-by needs .ply, .off or .vtk output (OBJ has no face colours)");
  return writablePath(o.output, "OUTPUT", error)
         && (o.report.empty() || writablePath(o.report, "--report", error));
}

std::string
meshAppUsage(const char* argv0)
{
  return std::string("usage: ") + argv0 + R"( INPUT OUTPUT [options]
Interpolating triangle mesh of a point cloud by consensus meshing (pcl_consensus).

  INPUT   .pcd .ply .xyz/.pwn (x y z [nx ny nz]) .obj .off .vtk (mesh vertices are the
          points); points with NaN/Inf coordinates are dropped; the output keeps the
          others in input order (vertex i of OUTPUT = i-th finite point of INPUT)
  OUTPUT  .ply (binary; --ascii for text) .obj .vtk .off

meshing (the library's options, also the ROS node's parameters):
)" + pipelineOptionsUsage()
         + R"(
input and output:
  --from-meshes m1 m2 ...        consensus of these meshes (.ply .obj .off .vtk) over
                                 INPUT's points; takes every argument up to the next option
  --report FILE.json             coverage, topology, quality, stage timings, peak memory
  --color-by score|quality|cell  per-face colours (red = 0 -> blue = 1) and the value as
                                 PLY face property 'quality' (score: votes / max votes;
                                 quality: radius ratio; cell, --method tiled only: one
                                 hue per cell, grey for the faces stitching added)
  --progress [auto|plain|off]    progress on stderr. auto (the default): when stderr is
                                 a terminal, one line per stage redrawn in place with
                                 percent, elapsed time and time left; otherwise the
                                 plain lines, once the run has taken a second.
                                 plain (also --progress alone; for logs): whole lines,
                                 one per stage and one per tenth of a long stage with
                                 its time left, at most one a second. off: none
  --max-memory SIZE              refuse (exit 4) before any work when the estimated peak
                                 memory exceeds SIZE (500M, 8G; default: the memory
                                 available, /proc/meminfo MemAvailable)
  --quiet                        no summary line, no notes, no progress
  --ascii                        ASCII PLY
  --help                         this text
  --version                      print "pcl_consensus_mesh VERSION" and exit 0

exit codes: 0 ok; 2 bad usage or parameter (including an OUTPUT or --report path that
cannot be written); 3 unreadable or invalid input (INPUT or a --from-meshes file);
4 no mesh produced (or the estimated memory exceeds --max-memory); 130/143
interrupted by SIGINT/SIGTERM (no OUTPUT written). OUTPUT and --report are written to
a temporary .NAME.tmp.PID.XXXXXX beside them and renamed over them only when complete:
a failed or killed run leaves an earlier OUTPUT as it was.
)";
}

} // namespace app
} // namespace pcl_consensus
