/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_mesh INPUT OUTPUT [options]      (docs/design.md §8; --help lists them)
 *
 * A thin shell over MeshingPipeline (pipeline.h): parse the command line, read the files,
 * run the pipeline, write the mesh and the report, map failures to exit codes. All
 * meshing logic — normals, denoising, samplers, the report — is the library's.
 *
 * Exit codes: 0 ok; 2 bad usage or parameter (also an OUTPUT or --report path that
 * cannot be written, checked before any work); 3 unreadable or invalid input; 4 no mesh
 * (or more memory needed than --max-memory / MemAvailable); 130/143 SIGINT/SIGTERM.
 */
#include "mesh_app_options.h"
#include "mesh_app_output.h"
#include "progress_printer.h"
#include "stop_signals.h"
#include "version_option.h"

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/pipeline.h>

#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <omp.h>

#include <sys/resource.h>
#include <unistd.h>

#ifdef PCL_CONSENSUS_HAVE_ROS // --bag: ros/src/mesh_bag.cpp, linked in when ROS is found
#include <pcl_consensus_ros/mesh_bag.h>
#endif

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <new>
#include <string>
#include <vector>

namespace {

using namespace pcl_consensus;
using namespace pcl_consensus::app;

const char* g_argv0 = "pcl_consensus_mesh";

/** A failed run: exit code and the one-line message. */
struct Failure
{
  int code;
  std::string message;
};

/** Set by SIGINT/SIGTERM (the handler does nothing else: async-signal-safe); the
 * pipeline and the writer poll it through RunControl::setStopFlag and
 * MeshWriteOptions::cancel. */
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;

/** Set by the new-handler: an allocation failed somewhere in this run. The library
 * turns a std::bad_alloc into a failed stage (a PCL_ERROR and an empty result, never an
 * exception across its API), so a run that ran out of memory could end as "no mesh
 * produced"; this flag lets its one line say what happened. Eigen's aligned allocator
 * throws std::bad_alloc without calling the handler: those reach the pipeline's own
 * "out of memory" or read as a failed stage. */
std::atomic<bool> g_out_of_memory{false};

void
onOutOfMemory()
{
  g_out_of_memory.store(true, std::memory_order_relaxed);
  throw std::bad_alloc(); // what operator new does without a handler
}

extern "C" void
onStopSignal(int sig)
{
  g_signal = sig;
  g_stop.store(true, std::memory_order_relaxed);
}

/** SIGINT/SIGTERM ask the library to stop (stop_signals.h). */
void
installSignalHandlers()
{
  static_assert(std::atomic<bool>::is_always_lock_free,
                "the handler needs a lock-free flag");
  installStopSignals(onStopSignal);
}

/** The failure of an interrupted run: exit 128 + the signal, no OUTPUT. */
Failure
interrupted()
{
  const int sig = g_signal ? static_cast<int>(g_signal) : SIGINT;
  return Failure{128 + sig, std::string("interrupted (")
                              + (sig == SIGTERM ? "SIGTERM" : "SIGINT")
                              + "): no OUTPUT written"};
}

/** Reads INPUT as it is (non-finite points kept, organized clouds stay organized: the
 * pipeline filters) and the --from-meshes files. */
PipelineInput
readInput(const MeshAppOptions& o)
{
  PipelineInput in;
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  CloudReadInfo info;
  if (!readCloud(o.input, *cloud, info, true, &in.polygons))
    throw g_out_of_memory.load() ? Failure{4, "out of memory reading " + o.input}
                                 : Failure{3, info.error};
  in.cloud = cloud;
  in.has_normals = info.has_normals;
  in.has_sensor_origin = info.has_sensor_origin;
  in.sensor_origin = info.sensor_origin;
  in.name = o.input;
  for (const std::string& path : o.from_meshes) {
    MeshGeometry mesh;
    mesh.name = path;
    std::string error;
    if (!readMeshFile(path, mesh.positions, mesh.polygons, error))
      throw Failure{3, error};
    in.meshes.push_back(std::move(mesh));
  }
  return in;
}

/** A "Key:   N kB" field of a /proc file in bytes; 0 when unknown (not Linux). */
std::uint64_t
procKilobytes(const char* path, const char* key)
{
  std::FILE* f = std::fopen(path, "r");
  if (!f)
    return 0;
  char line[256];
  unsigned long long kb = 0;
  const std::size_t len = std::strlen(key);
  while (std::fgets(line, sizeof(line), f))
    if (std::strncmp(line, key, len) == 0 && std::sscanf(line + len, " %llu", &kb) == 1)
      break;
  std::fclose(f);
  return static_cast<std::uint64_t>(kb) * 1024u;
}

std::string
megabytes(std::uint64_t bytes)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.0f MB", static_cast<double>(bytes) / 1048576.0);
  return buf;
}

/** Exit 4 before any work when the estimated peak (estimatePeakMemoryBytes, a resident
 * size) does not fit; suggests a tiled run that does. The limit: --max-memory (the
 * whole peak), else what this process can still grow by: MemAvailable, or the address
 * space left under an RLIMIT_AS (ulimit -v) when that is smaller — the limit minus the
 * address space mapped now (libraries, the input), against the estimate minus the
 * memory resident now. */
void
checkMemory(const MeshAppOptions& o, const PipelineInput& input)
{
  std::uint64_t limit = 0, resident = 0;
  std::string what;
  if (o.max_memory) {
    limit = o.max_memory;
    what = "--max-memory " + megabytes(limit);
  } else {
    limit = procKilobytes("/proc/meminfo", "MemAvailable:");
    what = "the available memory " + megabytes(limit);
    rlimit as{};
    if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
      const std::uint64_t mapped = procKilobytes("/proc/self/status", "VmSize:");
      const std::uint64_t cap = static_cast<std::uint64_t>(as.rlim_cur);
      const std::uint64_t left = cap > mapped ? cap - mapped : 0;
      if (limit == 0 || left < limit) {
        limit = left;
        what = "the address space left under ulimit -v (" + megabytes(left) + " of "
               + megabytes(cap) + ")";
      }
    }
    if (limit == 0 && what.find("ulimit") == std::string::npos)
      return; // nothing known
    resident = procKilobytes("/proc/self/status", "VmRSS:");
  }
  const std::size_t n = input.cloud->size();
  const auto fits = [&](const PipelineOptions& p) {
    const std::uint64_t need = estimatePeakMemoryBytes(p, n);
    return need <= resident || need - resident <= limit;
  };
  if (fits(o.pipeline))
    return;
  std::string hint;
  PipelineOptions tiled = o.pipeline;
  tiled.method = MeshingMethod::Tiled;
  for (const std::size_t cell : {200000, 100000, 50000, 20000, 10000, 5000}) {
    tiled.tile_points = cell;
    if (cell < n && fits(tiled)) {
      hint = "; try --method tiled --tile-points " + std::to_string(cell);
      break;
    }
  }
  if (hint.empty())
    hint = "; even --method tiled --tile-points 5000 needs more";
  throw Failure{4, "estimated peak memory "
                     + megabytes(estimatePeakMemoryBytes(o.pipeline, n)) + " for "
                     + std::to_string(n) + " points exceeds " + what + hint};
}

void
writeOutput(const MeshAppOptions& o, const PipelineResult& r)
{
  std::string error;
  if (!writeMeshOutput(o, r, &g_stop, error))
    throw g_stop.load() ? interrupted() : Failure{2, error};
}

int
runApp(const MeshAppOptions& o)
{
  if (o.pipeline.threads > 0)
    omp_set_num_threads(static_cast<int>(o.pipeline.threads));
  ProgressPrinter progress = ProgressPrinter::forMode(g_argv0, o.progress, o.quiet);
  MeshingPipeline pipeline(o.pipeline);
  pipeline.getRunControl()->setStopFlag(&g_stop);
  pipeline.setReportLevel(!o.report.empty() ? ReportLevel::Full
                          : o.quiet         ? ReportLevel::None
                                            : ReportLevel::Summary);
  pipeline.setProgressCallback([&progress](const ProgressEvent& e) { progress(e); });
  if (!o.quiet)
    pipeline.setNoteCallback([&progress](const std::string& note) {
      progress.closeLine();
      std::fprintf(stderr, "%s: %s\n", g_argv0, note.c_str());
    });
  // From here on a failure's line must not share the redrawn progress line.
  struct CloseLine
  {
    ProgressPrinter& p;
    ~CloseLine() { p.closeLine(); }
  } close_line{progress};

  pcl::StopWatch watch;
  progress.stage(0, "read", o.input);
  const PipelineInput input = readInput(o);
  const double read_seconds = watch.getTimeSeconds();
  progress.setStages(pipeline.stageCount(input));
  checkMemory(o, input);

  PipelineResult result;
  if (!pipeline.run(input, result))
    throw result.status == PipelineStatus::Cancelled ? interrupted()
    : g_out_of_memory.load()
      ? Failure{4, "out of memory meshing " + o.input
                     + " (try --method tiled with a smaller --tile-points)"}
      : Failure{static_cast<int>(result.status), result.error};
  if (g_stop.load())
    throw interrupted();

  progress.stage(progress.count() - 1, "write", o.output);
  watch.reset();
  writeOutput(o, result);
  std::string error;
  PipelineReport& report = result.report;
  if (!finishReport(o, report, read_seconds, watch.getTimeSeconds(), error))
    throw Failure{2, error};
  progress.finish();
  if (!o.quiet)
    std::printf("%s\n", summaryLine(report).c_str());
  return 0;
}

} // namespace

int
main(int argc, char** argv)
{
  if (pcl_consensus::apps::printVersionIfAsked(argc, argv, "pcl_consensus_mesh"))
    return 0;
  // Library messages are silenced: every failure becomes one of our own one-line
  // messages (exit 2/3/4), and a library PCL_ERROR beside it would make it two (e.g. a
  // sampler that finds no usable point before "no mesh produced").
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
#ifdef PCL_CONSENSUS_HAVE_ROS
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--bag") == 0)
      return pcl_consensus_ros::runMeshBag(argc, argv);
#endif
  MeshAppOptions options;
  std::string error;
  if (!parseMeshAppOptions(argc, argv, options, error)) {
    std::fprintf(stderr, "%s: %s (see --help)\n", g_argv0, error.c_str());
    return 2;
  }
  if (options.help) {
    std::fputs(meshAppUsage(g_argv0).c_str(), stdout);
    return 0;
  }
  if (!validateMeshAppOptions(options, error)) {
    std::fprintf(stderr, "%s: %s\n", g_argv0, error.c_str());
    return 2;
  }
  installSignalHandlers();
  std::set_new_handler(onOutOfMemory);
  try {
    return runApp(options);
  } catch (const Failure& f) {
    std::fprintf(stderr, "%s: %s\n", g_argv0, f.message.c_str());
    return f.code;
  } catch (const std::bad_alloc&) {
    // Outside the pipeline (reading, writing; the pipeline returns its own as
    // PipelineStatus::NoMesh with the same line): one line, no OUTPUT.
    std::fprintf(stderr, "%s: out of memory meshing %s\n", g_argv0,
                 options.input.c_str());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s: %s\n", g_argv0, options.input.c_str(), e.what());
    return 3;
  }
}
