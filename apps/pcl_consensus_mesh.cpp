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

extern "C" void
onStopSignal(int sig)
{
  g_signal = sig;
  g_stop.store(true, std::memory_order_relaxed);
}

/** SIGINT/SIGTERM ask the library to stop (a second one kills: SA_RESETHAND); SIGXFSZ
 * is ignored so that a write over RLIMIT_FSIZE fails (EFBIG) and is reported. */
void
installSignalHandlers()
{
  static_assert(std::atomic<bool>::is_always_lock_free,
                "the handler needs a lock-free flag");
  struct sigaction sa;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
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

/** Progress on stderr (--progress). Plain: a line at each stage's start and at each
 * step, "[ 40%] normals: estimating, k = 16 (0.52 s elapsed)". Terminal: one line per
 * stage, redrawn in place (\r, at most 10 times a second) with the stage's percent,
 * the elapsed time and an estimate of the time left, ended by a newline when the next
 * stage begins. The app's own stages (read, write) frame the pipeline's. */
class ProgressPrinter
{
public:
  ProgressPrinter(bool enabled, bool terminal) : enabled_(enabled), terminal_(terminal) {}

  void setStages(std::size_t pipeline_stages)
  {
    count_ = pipeline_stages + 2;
    known_ = true;
  }

  void stage(std::size_t index, const std::string& name, const std::string& detail)
  {
    if (!enabled_)
      return;
    if (terminal_) {
      closeLine();
      index_ = index;
      name_ = name;
      detail_ = detail;
      stage_watch_.reset();
      redraw(0, 1);
      return;
    }
    std::fprintf(stderr, "%s: [%3zu%%] %s%s%s (%.2f s elapsed)\n", g_argv0,
                 100 * index / count_, name.c_str(), detail.empty() ? "" : ": ",
                 detail.c_str(), watch_.getTimeSeconds());
  }
  /** Pipeline events: a line at each stage's start, then its steps. */
  void operator()(const ProgressEvent& e)
  {
    if (e.done == 0 && (!terminal_ || e.stage != name_ || !open_))
      stage(e.stage_index + 1, e.stage, e.detail);
    else if (enabled_ && terminal_) {
      const double now = watch_.getTimeSeconds();
      if (e.done < e.total && now - last_draw_ < 0.1)
        return; // ~10 Hz
      redraw(e.done, e.total);
    } else if (enabled_ && e.done < e.total)
      std::fprintf(stderr, "%s: %s: %zu of %zu\n", g_argv0, e.stage.c_str(), e.done,
                   e.total);
  }
  void finish()
  {
    if (!enabled_)
      return;
    closeLine();
    std::fprintf(stderr, "%s: [100%%] done (%.2f s elapsed)\n", g_argv0,
                 watch_.getTimeSeconds());
  }
  /** Ends a redrawn line, so that what follows (an error) has a line of its own. */
  void closeLine()
  {
    if (open_)
      std::fputc('\n', stderr);
    open_ = false;
  }
  std::size_t count() const { return count_; }

private:
  void redraw(std::size_t done, std::size_t total)
  {
    const double t = stage_watch_.getTimeSeconds();
    char eta[64] = "";
    if (done > 0 && done < total && t > 0.5)
      std::snprintf(eta, sizeof(eta), ", ~%.0f s left",
                    t * static_cast<double>(total - done) / static_cast<double>(done));
    // \r and erase-to-end-of-line (\033[K): the line is rewritten in place.
    // The stage count is known once INPUT is read (it depends on its normals).
    const std::string of = known_ ? std::to_string(count_) : std::string("?");
    std::fprintf(stderr, "\r%s: [%zu/%s] %s%s%s %3zu%% %.1f s%s\033[K", g_argv0,
                 index_ + 1, of.c_str(), name_.c_str(), detail_.empty() ? "" : ": ",
                 detail_.c_str(), total ? 100 * done / total : 100, t, eta);
    std::fflush(stderr);
    open_ = true;
    last_draw_ = watch_.getTimeSeconds();
  }

  bool enabled_;
  bool terminal_;
  bool open_ = false;
  bool known_ = false; ///< setStages() was called
  std::size_t count_ = 2;
  std::size_t index_ = 0;
  std::string name_, detail_;
  double last_draw_ = -1.0;
  pcl::StopWatch watch_, stage_watch_;
};

/** Reads INPUT as it is (non-finite points kept, organized clouds stay organized: the
 * pipeline filters) and the --from-meshes files. */
PipelineInput
readInput(const MeshAppOptions& o)
{
  PipelineInput in;
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  CloudReadInfo info;
  if (!readCloud(o.input, *cloud, info, true, &in.polygons))
    throw Failure{3, info.error};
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

/** MemAvailable of /proc/meminfo in bytes; 0 when unknown (not Linux). */
std::uint64_t
availableMemoryBytes()
{
  std::FILE* f = std::fopen("/proc/meminfo", "r");
  if (!f)
    return 0;
  char line[256];
  unsigned long long kb = 0;
  while (std::fgets(line, sizeof(line), f))
    if (std::sscanf(line, "MemAvailable: %llu kB", &kb) == 1)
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

/** Exit 4 before any work when the estimated peak (estimatePeakMemoryBytes) exceeds
 * --max-memory or, without it, MemAvailable; suggests a tiled run that fits. */
void
checkMemory(const MeshAppOptions& o, const PipelineInput& input)
{
  std::uint64_t limit = o.max_memory ? o.max_memory : availableMemoryBytes();
  // A job's address-space limit (ulimit -v) binds too, unless --max-memory overrides.
  rlimit as{};
  const bool as_limited = !o.max_memory && ::getrlimit(RLIMIT_AS, &as) == 0
                          && as.rlim_cur != RLIM_INFINITY
                          && (limit == 0 || as.rlim_cur < limit);
  if (as_limited)
    limit = static_cast<std::uint64_t>(as.rlim_cur);
  if (limit == 0)
    return;
  const std::size_t n = input.cloud->size();
  const std::uint64_t need = estimatePeakMemoryBytes(o.pipeline, n);
  if (need <= limit)
    return;
  std::string hint;
  PipelineOptions tiled = o.pipeline;
  tiled.method = MeshingMethod::Tiled;
  for (std::size_t cell = 200000; cell >= 5000; cell /= 2) {
    tiled.tile_points = cell;
    if (cell < n && estimatePeakMemoryBytes(tiled, n) <= limit) {
      hint = "; try --method tiled --tile-points " + std::to_string(cell);
      break;
    }
  }
  if (hint.empty() && o.pipeline.method != MeshingMethod::Tiled)
    hint = "; even --method tiled needs more";
  throw Failure{4, "estimated peak memory " + megabytes(need) + " for "
                     + std::to_string(n) + " points exceeds "
                     + (o.max_memory ? "--max-memory "
                        : as_limited ? "the address-space limit (ulimit -v) "
                                     : "the available memory ")
                     + megabytes(limit) + hint};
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
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  ProgressPrinter progress(!o.quiet
                             && (o.progress == ProgressMode::Plain
                                 || (o.progress == ProgressMode::Auto && terminal)),
                           terminal && o.progress == ProgressMode::Auto);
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
    throw result.status == PipelineStatus::Cancelled
      ? interrupted()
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
    std::printf("%s\n", summaryLine(report.mesh).c_str());
  return 0;
}

} // namespace

int
main(int argc, char** argv)
{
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
  try {
    return runApp(options);
  } catch (const Failure& f) {
    std::fprintf(stderr, "%s: %s\n", g_argv0, f.message.c_str());
    return f.code;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory meshing %s\n", g_argv0,
                 options.input.c_str());
    return 4;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s: %s\n", g_argv0, options.input.c_str(), e.what());
    return 3;
  }
}
