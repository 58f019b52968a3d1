/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "mesh_app_options.h"

#include <pcl_consensus/cloud_io.h>

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <sys/stat.h>

namespace pcl_consensus {
namespace app {

namespace {

// Limits beyond which a value is a typo rather than a wish (documented in --help).
constexpr std::size_t kMaxSamples = 1000;
constexpr unsigned kMaxK = 100000;
constexpr unsigned kMaxNormalK = 1000;
constexpr unsigned kMaxThreads = 4096;
constexpr std::uint32_t kMaxMinVotes = 1000000;

bool
parseUnsigned(const std::string& s, std::uint64_t& v)
{
  if (s.empty() || s[0] == '-' || s[0] == '+')
    return false;
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool
parsePositiveReal(const std::string& s, double& v)
{
  if (s.empty())
    return false;
  const std::from_chars_result r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v)
         && v > 0.0;
}

std::string
bad(const std::string& option, const std::string& value, const std::string& expected)
{
  return "invalid value '" + value + "' for " + option + " (expected " + expected + ")";
}

std::string
directoryOf(const std::string& path)
{
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos)
    return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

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
    bool has_inline = false;
    const std::size_t eq = arg.find('=');
    if (eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg.resize(eq);
      has_inline = true;
    }
    const auto flag = [&](bool& target) {
      if (has_inline) {
        error = arg + " takes no value";
        return false;
      }
      target = true;
      return true;
    };
    const auto take = [&]() {
      if (has_inline)
        return true;
      if (i + 1 >= argc) {
        error = "missing value for " + arg;
        return false;
      }
      value = argv[++i];
      return true;
    };
    const auto onOff = [&](std::optional<bool>& target) {
      if (!take())
        return false;
      if (value != "on" && value != "off") {
        error = bad(arg, value, "on or off");
        return false;
      }
      target = value == "on";
      return true;
    };
    const auto count = [&](std::uint64_t lo, std::uint64_t hi, std::uint64_t& out) {
      if (!take())
        return false;
      if (!parseUnsigned(value, out) || out < lo || out > hi) {
        error
          = bad(arg, value,
                "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        return false;
      }
      return true;
    };
    std::uint64_t n = 0;
    bool ok = true;
    if (arg == "--method") {
      if (!(ok = take()))
        break;
      if (value == "consensus")
        o.method = Method::Consensus;
      else if (value == "bpa")
        o.method = Method::Bpa;
      else if (value == "tiled")
        o.method = Method::Tiled;
      else {
        error = bad(arg, value, "consensus, bpa or tiled");
        return false;
      }
    } else if (arg == "--sampler") {
      if (!(ok = take()))
        break;
      if (value != "bpa" && value != "tsd" && value != "both" && value != "gp3") {
        error = bad(arg, value, "bpa, tsd, both or gp3");
        return false;
      }
      o.sampler = value;
      o.sampler_given = true;
    } else if (arg == "--samples") {
      if ((ok = count(1, kMaxSamples, n)))
        o.samples = static_cast<std::size_t>(n);
    } else if (arg == "--radii") {
      if (!(ok = take()))
        break;
      o.radii.clear();
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = value.find(',', start);
        const std::string item = value.substr(start, comma - start);
        double r = 0.0;
        if (!parsePositiveReal(item, r)) {
          error = bad(arg, value, "a comma-separated list of positive radii");
          return false;
        }
        o.radii.push_back(r);
        if (comma == std::string::npos)
          break;
        start = comma + 1;
      }
      if (o.radii.size() > kMaxSamples) {
        error = bad(arg, value, "at most " + std::to_string(kMaxSamples) + " radii");
        return false;
      }
    } else if (arg == "--k") {
      if ((ok = count(3, kMaxK, n)))
        o.k = static_cast<unsigned>(n);
    } else if (arg == "--from-meshes") {
      // Every following argument up to the next option is a mesh.
      if (has_inline)
        o.from_meshes.push_back(value);
      while (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0)
        o.from_meshes.push_back(argv[++i]);
      if (o.from_meshes.empty()) {
        error = "missing value for --from-meshes (one or more mesh files)";
        return false;
      }
    } else if (arg == "--pairs")
      ok = onOff(o.pairs);
    else if (arg == "--clash")
      ok = onOff(o.clash);
    else if (arg == "--seeds") {
      if (!(ok = take()))
        break;
      if (value != "grow" && value != "islands") {
        error = bad(arg, value, "grow or islands");
        return false;
      }
      o.islands = value == "islands";
    } else if (arg == "--min-votes") {
      if ((ok = count(1, kMaxMinVotes, n)))
        o.min_votes = static_cast<std::uint32_t>(n);
    } else if (arg == "--threads") {
      if ((ok = count(0, kMaxThreads, n)))
        o.threads = static_cast<unsigned>(n);
    } else if (arg == "--tile-points") {
      if ((ok = count(100, 1000000000, n)))
        o.tile_points = static_cast<std::size_t>(n);
    } else if (arg == "--normals") {
      if (!(ok = take()))
        break;
      if (value == "auto")
        o.normals = NormalsMode::Auto;
      else if (value == "keep")
        o.normals = NormalsMode::Keep;
      else if (value == "estimate")
        o.normals = NormalsMode::Estimate;
      else {
        error = bad(arg, value, "auto, keep or estimate");
        return false;
      }
    } else if (arg == "--normal-k") {
      if ((ok = count(3, kMaxNormalK, n))) {
        o.normal_k = static_cast<unsigned>(n);
        o.normal_k_given = true;
      }
    } else if (arg == "--denoise") {
      if (!(ok = take()))
        break;
      if (value == "none")
        o.denoise = Denoise::None;
      else if (value == "mls")
        o.denoise = Denoise::Mls;
      else {
        error = bad(arg, value, "none or mls");
        return false;
      }
    } else if (arg == "--mls-radius") {
      if (!(ok = take()))
        break;
      double r = 0.0;
      if (!parsePositiveReal(value, r)) {
        error = bad(arg, value, "a positive radius in cloud units");
        return false;
      }
      o.mls_radius = r;
    } else if (arg == "--report") {
      if (!(ok = take()))
        break;
      if (value.empty()) {
        error = "empty file name for --report";
        return false;
      }
      o.report = value;
    } else if (arg == "--color-by") {
      if (!(ok = take()))
        break;
      if (value == "score")
        o.color_by = ColorBy::Score;
      else if (value == "quality")
        o.color_by = ColorBy::Quality;
      else if (value == "cell")
        o.color_by = ColorBy::Cell;
      else {
        error = bad(arg, value, "score, quality or cell");
        return false;
      }
    } else if (arg == "--seed") {
      if ((ok = count(0, UINT64_MAX, n)))
        o.seed = n;
    } else if (arg == "--progress")
      ok = flag(o.progress);
    else if (arg == "--quiet")
      ok = flag(o.quiet);
    else if (arg == "--ascii")
      ok = flag(o.ascii);
    else {
      error = "unknown option " + arg;
      return false;
    }
    if (!ok)
      return false;
  }
  if (!error.empty())
    return false;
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
  if (o.quiet && o.progress) {
    error = "--quiet and --progress exclude each other";
    return false;
  }
  if (o.tile_points && o.method != Method::Tiled) {
    error = "--tile-points needs --method tiled";
    return false;
  }
  const bool consensus = o.method == Method::Consensus;
  if (!consensus && !o.from_meshes.empty()) {
    error = "--from-meshes needs --method consensus";
    return false;
  }
  if (!o.from_meshes.empty()
      && (o.sampler_given || o.samples || !o.radii.empty() || o.k)) {
    error
      = "--from-meshes replaces the samplers: drop --sampler, --samples, --radii, --k";
    return false;
  }
  if (o.samples && !o.radii.empty()) {
    error = "give --samples or --radii, not both";
    return false;
  }
  if (o.method == Method::Bpa
      && (o.sampler_given || o.k || o.pairs || o.clash || o.islands || o.min_votes)) {
    error = "--method bpa takes no consensus options (--sampler, --k, --pairs, --clash, "
            "--seeds, --min-votes)";
    return false;
  }
  if (o.method == Method::Bpa && o.color_by == ColorBy::Score) {
    error = "--color-by score needs --method consensus (plain BPA has no votes)";
    return false;
  }
  if (o.method != Method::Tiled && o.color_by == ColorBy::Cell) {
    error = "--color-by cell needs --method tiled (only tiles have cells)";
    return false;
  }
  if ((o.samples || !o.radii.empty()) && o.sampler != "bpa" && o.sampler != "both") {
    error = "--samples and --radii apply to --sampler bpa or both";
    return false;
  }
  if (o.k && o.sampler != "tsd" && o.sampler != "both") {
    error = "--k applies to --sampler tsd or both";
    return false;
  }
  if (o.mls_radius && o.denoise != Denoise::Mls) {
    error = "--mls-radius needs --denoise mls";
    return false;
  }
  if (o.normal_k_given && o.normals == NormalsMode::Keep) {
    error = "--normal-k has no effect with --normals keep";
    return false;
  }
  const FileFormat out = fileFormatFromPath(o.output);
  if (out != FileFormat::Ply && out != FileFormat::Obj && out != FileFormat::Off
      && out != FileFormat::Vtk) {
    error
      = "unsupported OUTPUT format: " + o.output + " (expected .ply, .obj, .off or .vtk)";
    return false;
  }
  if (o.ascii && out != FileFormat::Ply) {
    error = "--ascii applies to .ply output only (OBJ, OFF and VTK are always text)";
    return false;
  }
  if (o.color_by != ColorBy::None && out == FileFormat::Obj) {
    error = "--color-by needs .ply, .off or .vtk output (OBJ has no face colours)";
    return false;
  }
  if (!writablePath(o.output, "OUTPUT", error))
    return false;
  if (!o.report.empty() && !writablePath(o.report, "--report", error))
    return false;
  return true;
}

std::string
meshAppUsage(const char* argv0)
{
  std::string u = "usage: ";
  u += argv0;
  u += R"( INPUT OUTPUT [options]
Interpolating triangle mesh of a point cloud by consensus meshing (pcl_consensus).

  INPUT   .pcd .ply .xyz/.pwn (x y z [nx ny nz]) .obj .off (mesh vertices are the points)
          points with NaN/Inf coordinates are dropped; the output keeps the others in
          input order (vertex i of OUTPUT = i-th finite point of INPUT)
  OUTPUT  .ply (binary; --ascii for text) .obj .vtk .off

  --method consensus|bpa|tiled   consensus (default), one plain ball-pivoting run, or
                                 tiled consensus (cells in parallel, stitched bands)
  --sampler bpa|tsd|both|gp3     consensus samplers: BPA radius sweep (default),
                                 tangent-space Delaunay, both of these, or PCL's greedy
                                 projection (GP3) over a mu x radius grid
  --samples N                    BPA radii in the sweep (1..1000; default: the library's;
                                 with --method bpa: passes, default 3)
  --radii r1,r2,...              explicit radii in cloud units (sweep, or bpa passes)
  --k N                          tangent-Delaunay neighbourhood size (--sampler tsd|both)
  --from-meshes m1 m2 ...        consensus of these meshes (.ply .obj .off .vtk) over
                                 INPUT's points; takes every argument up to the next option
  --pairs on|off  --clash on|off  --seeds grow|islands  --min-votes N   (1..1000000)
                                 extractor options; unset ones keep the library defaults
  --threads N                    0 = all cores (default), at most 4096
  --tile-points N                target points per cell (--method tiled only; library
                                 default)
  --normals auto|keep|estimate   auto (default): keep the input's normals when all are
                                 valid, else estimate; keep: fail without valid normals
  --normal-k N                   neighbours for normal estimation and orientation (3..1000,
                                 default 16); orientation: toward the sensor when INPUT has
                                 one (organized or PCD viewpoint), else MST propagation
  --denoise none|mls             MLS projection before meshing (points move; default none)
  --mls-radius R                 MLS search radius in cloud units (default 2.5 x the
                                 median 6th-neighbour distance)
  --report FILE.json             coverage, topology, quality, stage timings, peak memory
  --color-by score|quality|cell  per-face colours (red = 0 -> blue = 1) and the value as
                                 PLY face property 'quality' (score: votes / max votes;
                                 quality: radius ratio; cell, --method tiled only: one
                                 hue per cell, grey for the faces stitching added)
  --progress                     stage, percent and elapsed time on stderr
  --quiet                        no summary line, no notes
  --seed S                       recorded in the report; the current samplers are
                                 deterministic, so it does not change the mesh
  --ascii                        ASCII PLY
  --help                         this text

exit codes: 0 ok; 2 bad usage or parameter (including an OUTPUT or --report path that
cannot be written); 3 unreadable or invalid input (INPUT or a --from-meshes file);
4 no mesh produced
)";
  return u;
}

} // namespace app
} // namespace pcl_consensus
