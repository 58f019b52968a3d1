/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The option table of MeshingPipeline: one row per option (name, value, help, parser).
 * Every front end parses through it, so the app, the ROS node and the MPI driver accept
 * the same values with the same messages.
 */
#include "pipeline/normal_orientation.h"
#include <pcl_consensus/pipeline_options.h>

#include <algorithm>
#include <charconv>
#include <cmath>

namespace pcl_consensus {

namespace {

// Limits beyond which a value is a typo rather than a wish (documented in the help).
constexpr std::uint64_t kMaxSamples = 1000;
constexpr std::uint64_t kMaxK = 100000;
constexpr std::uint64_t kMaxNormalK = 1000;
constexpr std::uint64_t kMaxThreads = 4096;
constexpr std::uint64_t kMaxMinVotes = 1000000;

std::string
bad(const std::string& shown, const std::string& value, const std::string& expected)
{
  return "invalid value '" + value + "' for " + shown + " (expected " + expected + ")";
}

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

/** An integer in [lo, hi], else the one-line message. */
bool
count(const std::string& shown, const std::string& value, std::uint64_t lo,
      std::uint64_t hi, std::uint64_t& out, std::string& error)
{
  if (parseUnsigned(value, out) && out >= lo && out <= hi)
    return true;
  error = bad(shown, value,
              "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return false;
}

/** One of \a names (index into it), else the message "a, b or c". */
template <std::size_t N>
bool
choice(const std::string& shown, const std::string& value, const char* const (&names)[N],
       std::size_t& out, std::string& error)
{
  for (std::size_t i = 0; i < N; ++i)
    if (value == names[i]) {
      out = i;
      return true;
    }
  std::string expected;
  for (std::size_t i = 0; i < N; ++i)
    expected += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + names[i];
  error = bad(shown, value, expected);
  return false;
}

bool
onOff(const std::string& shown, const std::string& value, std::optional<bool>& out,
      std::string& error)
{
  static const char* const names[] = {"off", "on"};
  std::size_t i = 0;
  if (!choice(shown, value, names, i, error)) {
    error = bad(shown, value, "on or off");
    return false;
  }
  out = i == 1;
  return true;
}

using S = const std::string&;

const char* const kMethods[] = {"consensus", "bpa", "tiled"};
const char* const kSamplers[] = {"bpa", "tsd", "both", "gp3", "grid"};
const char* const kNormals[] = {"auto", "keep", "estimate"};
const char* const kDenoise[] = {"none", "mls", "auto", "depth"};
const char* const kScores[] = {"votes", "quality", "votes-quality"};

const std::vector<PipelineOptionSpec> kSpecs = {
  {"method", "consensus|bpa|tiled",
   "consensus (default), one plain ball-pivoting run, or\ntiled consensus (cells in "
   "parallel, stitched bands)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::size_t i = 0;
     if (!choice(shown, v, kMethods, i, e))
       return false;
     o.method = static_cast<MeshingMethod>(i);
     return true;
   }},
  {"sampler", "tsd|grid|bpa|both|gp3",
   "consensus samplers: tangent-space Delaunay (default),\ngrid triangulations of a "
   "depth image (the default for\norganized input), BPA radius sweep, BPA and tsd "
   "both,\nor PCL's greedy projection (GP3) over a mu x radius grid",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::size_t i = 0;
     if (!choice(shown, v, kSamplers, i, e))
       return false;
     o.sampler = static_cast<SamplerKind>(i);
     o.sampler_given = true;
     return true;
   }},
  {"samples", "N",
   "BPA radii in the sweep (1..1000; default: the library's;\nwith --method bpa: "
   "passes, default 3)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 1, kMaxSamples, n, e))
       return false;
     o.samples = static_cast<std::size_t>(n);
     return true;
   }},
  {"radii", "r1,r2,...", "explicit radii in cloud units (sweep, or bpa passes)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::vector<double> radii;
     for (std::size_t start = 0;;) {
       const std::size_t comma = v.find(',', start);
       double r = 0.0;
       if (!parsePositiveReal(v.substr(start, comma - start), r)) {
         e = bad(shown, v, "a comma-separated list of positive radii");
         return false;
       }
       radii.push_back(r);
       if (comma == std::string::npos)
         break;
       start = comma + 1;
     }
     if (radii.size() > kMaxSamples) {
       e = bad(shown, v, "at most " + std::to_string(kMaxSamples) + " radii");
       return false;
     }
     o.radii = std::move(radii);
     return true;
   }},
  {"k", "N", "tangent-Delaunay neighbourhood size (--sampler tsd|both)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 3, kMaxK, n, e))
       return false;
     o.k = static_cast<unsigned>(n);
     return true;
   }},
  {"seed-cover", "M",
   "tangent-Delaunay seeds: every point inside M seeds' maps\n(default 2), 0 = every "
   "point a seed (~6x slower)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 0, 16, n, e))
       return false;
     o.seed_cover = static_cast<unsigned>(n);
     return true;
   }},
  {"pairs", "on|off", "extractor: gap-crossing pairs (library default on)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     return onOff(shown, v, o.pairs, e);
   }},
  {"clash", "on|off", "extractor: reject self-intersecting candidates (default on)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     return onOff(shown, v, o.clash, e);
   }},
  {"seeds", "grow|islands", "extractor: seeding mode (default grow)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     static const char* const names[] = {"grow", "islands"};
     std::size_t i = 0;
     if (!choice(shown, v, names, i, e))
       return false;
     o.islands = i == 1;
     return true;
   }},
  {"min-votes", "N", "extractor: least votes a face needs (1..1000000, default 1)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 1, kMaxMinVotes, n, e))
       return false;
     o.min_votes = static_cast<std::uint32_t>(n);
     return true;
   }},
  {"score", "votes|quality|votes-quality",
   "extractor: candidate order by votes (default), radius\nratio, or votes / max votes x "
   "radius ratio",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::size_t i = 0;
     if (!choice(shown, v, kScores, i, e))
       return false;
     o.score = static_cast<ScoreMode>(i);
     return true;
   }},
  {"threads", "N", "0 = all cores (default), at most 4096",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 0, kMaxThreads, n, e))
       return false;
     o.threads = static_cast<unsigned>(n);
     return true;
   }},
  {"tile-points", "N", "target points per cell (--method tiled only; library\ndefault)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 100, 1000000000, n, e))
       return false;
     o.tile_points = static_cast<std::size_t>(n);
     return true;
   }},
  {"normals", "auto|keep|estimate",
   "auto (default): keep the input's normals when all are\nvalid, else estimate; keep: "
   "fail without valid normals",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::size_t i = 0;
     if (!choice(shown, v, kNormals, i, e))
       return false;
     o.normals = static_cast<NormalsPolicy>(i);
     return true;
   }},
  {"normal-k", "N",
   "neighbours for normal estimation and orientation (3..1000,\ndefault 16); "
   "orientation: toward the sensor when INPUT has\none (organized or PCD viewpoint), "
   "else MST propagation",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 3, kMaxNormalK, n, e))
       return false;
     o.normal_k = static_cast<unsigned>(n);
     o.normal_k_given = true;
     return true;
   }},
  {"viewpoint", "X,Y,Z",
   "the sensor position: estimated normals face it (default:\nthe input's sensor, "
   "else a global orientation)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     float xyz[3];
     std::size_t start = 0;
     for (int a = 0; a < 3; ++a) {
       const std::size_t comma = a < 2 ? v.find(',', start) : v.size();
       double c = 0.0;
       const std::string part
         = comma == std::string::npos ? "" : v.substr(start, comma - start);
       const auto r = std::from_chars(part.data(), part.data() + part.size(), c);
       if (part.empty() || r.ec != std::errc() || r.ptr != part.data() + part.size()
           || !std::isfinite(c)) {
         e = bad(shown, v, "three comma-separated numbers X,Y,Z");
         return false;
       }
       xyz[a] = static_cast<float>(c);
       start = comma + 1;
     }
     o.viewpoint = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
     return true;
   }},
  {"viewpoints", "FILE",
   "scan positions, one 'x y z [first last]' per line (point\nindex ranges): each "
   "estimated normal faces its scanner",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     if (!readScanPositions(v, o.viewpoints, e)) {
       e = shown + ": " + e;
       return false;
     }
     return true;
   }},
  {"keep-outliers", "",
   "mesh points that are not surface too (default: left out\nwhen normals are "
   "estimated for an unorganized cloud)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::optional<bool> on = true;
     if (!v.empty() && !onOff(shown, v, on, e))
       return false;
     o.keep_outliers = *on;
     return true;
   }},
  {"denoise", "auto|none|mls|depth",
   "smoothing before meshing (points move). mls: MLS\nprojection; depth: a depth "
   "frame's points along their\nviewing rays, sized from the sensor's depth steps;\n"
   "auto (default): depth for a depth frame (organized,\ngrid sampler), else mls when "
   "the cloud is layered\n(overlapping scans); none: mesh the given points",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::size_t i = 0;
     if (!choice(shown, v, kDenoise, i, e))
       return false;
     o.denoise = static_cast<DenoiseMode>(i);
     return true;
   }},
  {"mls-radius", "R",
   "MLS search radius in cloud units (default 2.5 x the\nmedian 6th-neighbour "
   "distance)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     double r = 0.0;
     if (!parsePositiveReal(v, r)) {
       e = bad(shown, v, "a positive radius in cloud units");
       return false;
     }
     o.mls_radius = r;
     return true;
   }},
  {"depth-step", "K",
   "depth quantisation of --denoise depth: steps of K z^2\nat range z, K in 1/m "
   "(default 2.85e-3, Kinect v1 /\nPrimeSense; 0 smooths nothing)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     double k = 0.0;
     if (v != "0" && !parsePositiveReal(v, k)) {
       e = bad(shown, v, "a coefficient >= 0 in 1/m");
       return false;
     }
     o.depth_step = k;
     return true;
   }},
  {"close-holes", "N",
   "close holes of at most N edges with faired patches\n(1..1000000; new vertices after "
   "the points, patch\nfaces score 0)",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 1, 1000000, n, e))
       return false;
     o.close_holes = static_cast<std::size_t>(n);
     return true;
   }},
  {"watertight", "",
   "close every hole of every component meant to be closed;\nborders of open surfaces "
   "(terrain, depth frame) stay",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::optional<bool> on = true;
     if (!v.empty() && !onOff(shown, v, on, e))
       return false;
     o.watertight = *on;
     return true;
   }},
  {"seed", "S",
   "recorded in the report; the current samplers are\ndeterministic, so it does not "
   "change the mesh",
   [](PipelineOptions& o, S shown, S v, std::string& e) {
     std::uint64_t n = 0;
     if (!count(shown, v, 0, UINT64_MAX, n, e))
       return false;
     o.seed = n;
     return true;
   }},
};

} // namespace

const char*
toString(MeshingMethod method)
{
  return kMethods[static_cast<std::size_t>(method)];
}

const char*
toString(SamplerKind sampler)
{
  return kSamplers[static_cast<std::size_t>(sampler)];
}

const char*
toString(NormalsPolicy normals)
{
  return kNormals[static_cast<std::size_t>(normals)];
}

const char*
toString(DenoiseMode denoise)
{
  return kDenoise[static_cast<std::size_t>(denoise)];
}

const char*
toString(ScoreMode score)
{
  return kScores[static_cast<std::size_t>(score)];
}

const std::vector<PipelineOptionSpec>&
pipelineOptionSpecs()
{
  return kSpecs;
}

const PipelineOptionSpec*
findPipelineOption(const std::string& name)
{
  std::string dashed = name;
  std::replace(dashed.begin(), dashed.end(), '_', '-');
  for (const PipelineOptionSpec& spec : kSpecs)
    if (dashed == spec.name)
      return &spec;
  return nullptr;
}

bool
setPipelineOption(PipelineOptions& options, const std::string& name,
                  const std::string& value, std::string& error, const std::string& shown)
{
  const std::string as = shown.empty() ? "--" + name : shown;
  const PipelineOptionSpec* spec = findPipelineOption(name);
  if (!spec) {
    error = "unknown option " + as;
    return false;
  }
  return spec->set(options, as, value, error);
}

bool
validatePipelineOptions(const PipelineOptions& o, bool given_meshes, std::string& error)
{
  const auto fail = [&error](const char* message) {
    error = message;
    return false;
  };
  // Unset: consensus and tiled runs use tangent Delaunay; --method bpa takes --samples
  // and --radii as its passes.
  const SamplerKind kind
    = o.sampler_given || o.method != MeshingMethod::Bpa ? o.sampler : SamplerKind::Bpa;
  const bool bpa_sweep = kind == SamplerKind::Bpa || kind == SamplerKind::Both;
  const bool tsd = kind == SamplerKind::TangentDelaunay || kind == SamplerKind::Both;
  if (o.tile_points && o.method != MeshingMethod::Tiled)
    return fail("--tile-points needs --method tiled");
  if (given_meshes && o.method != MeshingMethod::Consensus)
    return fail("--from-meshes needs --method consensus");
  if (given_meshes && (o.sampler_given || o.samples || !o.radii.empty() || o.k))
    return fail(
      "--from-meshes replaces the samplers: drop --sampler, --samples, --radii, --k");
  if (o.samples && !o.radii.empty())
    return fail("give --samples or --radii, not both");
  if (o.method == MeshingMethod::Bpa
      && (o.sampler_given || o.k || o.pairs || o.clash || o.islands || o.min_votes
          || o.score))
    return fail("--method bpa takes no consensus options (--sampler, --k, --pairs, "
                "--clash, --seeds, --min-votes, --score)");
  if (o.sampler == SamplerKind::Grid && o.method != MeshingMethod::Consensus)
    return fail("--sampler grid needs --method consensus (cells lose the pixel lattice)");
  if ((o.samples || !o.radii.empty()) && !bpa_sweep)
    return fail("--samples and --radii apply to --sampler bpa or both");
  if (o.k && !tsd)
    return fail("--k applies to --sampler tsd or both");
  if (o.seed_cover && !tsd)
    return fail("--seed-cover applies to --sampler tsd or both");
  if (o.mls_radius && (o.denoise == DenoiseMode::None || o.denoise == DenoiseMode::Depth))
    return fail("--mls-radius needs --denoise mls or auto");
  if (o.depth_step && o.denoise != DenoiseMode::Depth && o.denoise != DenoiseMode::Auto)
    return fail("--depth-step needs --denoise depth or auto");
  if (o.viewpoint && !o.viewpoints.empty())
    return fail("give --viewpoint or --viewpoints, not both");
  if ((o.viewpoint || !o.viewpoints.empty()) && o.normals == NormalsPolicy::Keep)
    return fail("--viewpoint(s) orient estimated normals: no effect with --normals keep");
  if (o.normal_k_given && o.normals == NormalsPolicy::Keep)
    return fail("--normal-k has no effect with --normals keep");
  return true;
}

std::string
pipelineOptionsUsage()
{
  constexpr std::size_t kColumn = 33; // help text starts here
  std::string u;
  for (const PipelineOptionSpec& spec : kSpecs) {
    std::string head = std::string("  --") + spec.name;
    if (*spec.value)
      head += std::string(" ") + spec.value;
    u += head;
    u += head.size() + 1 < kColumn ? std::string(kColumn - head.size(), ' ')
                                   : "\n" + std::string(kColumn, ' ');
    for (const char* c = spec.help; *c; ++c) {
      u += *c;
      if (*c == '\n')
        u += std::string(kColumn, ' ');
    }
    u += '\n';
  }
  return u;
}

} // namespace pcl_consensus
