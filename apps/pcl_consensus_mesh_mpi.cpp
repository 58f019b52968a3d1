/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * mpirun -np N pcl_consensus_mesh_mpi INPUT OUTPUT [options]
 *
 * pcl_consensus_mesh --method tiled over MPI ranks (docs/notes/mpi-tiles.md): the same
 * command line (mesh_app_options.h; --method defaults to tiled, and only tiled runs
 * here), the same MeshingPipeline, the same OUTPUT bytes for any N.
 *
 * Rank 0 reads INPUT (only rank 0 needs the file) and runs the pipeline (normals, MLS,
 * the tiled stages) with an MpiTileExecutor, which deals out the cells and the stitches
 * of each colour class over the ranks and ships every other rank its jobs' points only;
 * the other ranks run the pipeline on an empty cloud, which meshes what arrives. Rank 0
 * assembles the mesh and writes OUTPUT (atomically: complete or absent) and --report.
 * Unless --quiet, rank 0 prints one line per rank on stderr: its cells and stitches and
 * their points, wall, CPU and meshing seconds, peak memory (getrusage maxrss), bytes
 * sent and received (MpiTraffic).
 *
 * Exit codes: pcl_consensus_mesh's (0 ok, 2 usage, 3 input, 4 no mesh). A rank that
 * fails prints one line "pcl_consensus_mesh_mpi: rank R of N: reason" and aborts the
 * job (MPI_Abort with the code); a rank killed outright makes mpirun end the job and
 * name the rank and the signal. Either way mpirun exits non-zero and OUTPUT is not
 * written.
 */
#include "mesh_app_options.h"
#include "mesh_app_output.h"
#include "progress_printer.h"
#include "stop_signals.h"
#include "version_option.h"

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mpi_tile_executor.h>
#include <pcl_consensus/pipeline.h>

#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <mpi.h>
#include <omp.h>

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

namespace {

using namespace pcl_consensus;
using namespace pcl_consensus::app;

const char* const g_argv0 = "pcl_consensus_mesh_mpi";

std::atomic<bool> g_stop{false};

extern "C" void
onStopSignal(int)
{
  g_stop.store(true, std::memory_order_relaxed);
}

int g_rank = 0, g_size = 1;

/** The line of a failure of this rank alone, then the end of the whole job: the others
 * may wait for this rank in a collective. */
[[noreturn]] void
abortJob(int code, const std::string& message)
{
  std::fprintf(stderr, "%s: rank %d of %d: %s\n", g_argv0, g_rank, g_size,
               message.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code); // not reached
}

/** Rank 0's decision (code 0: go on; else its message printed by rank 0 alone and
 * every rank returns the code). Collective. */
int
agree(int code, const std::string& message)
{
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (code != 0 && g_rank == 0)
    std::fprintf(stderr, "%s: %s\n", g_argv0, message.c_str());
  return code;
}

/** Rank 0 reads INPUT (non-finite points kept: the pipeline filters); the others get an
 * empty cloud (they mesh the jobs rank 0 ships them). A read failure ends every rank
 * (exit 3). */
bool
readInput(const MeshAppOptions& o, PipelineInput& in)
{
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  CloudReadInfo info;
  int code = 0;
  if (g_rank == 0 && !readCloud(o.input, *cloud, info, true, &in.polygons))
    code = 3;
  if (agree(code, info.error) != 0)
    return false;
  in.cloud = cloud;
  in.has_normals = info.has_normals;
  in.has_sensor_origin = info.has_sensor_origin;
  in.sensor_origin = info.sensor_origin;
  in.name = o.input;
  return true;
}

/** Rank 0: OUTPUT through the atomic writer, then --report; returns the exit code. */
int
writeResults(const MeshAppOptions& o, PipelineResult& r, double read_seconds)
{
  pcl::StopWatch watch;
  std::string error;
  if (!writeMeshOutput(o, r, &g_stop, error)
      || !finishReport(o, r.report, read_seconds, watch.getTimeSeconds(), error)) {
    std::fprintf(stderr, "%s: %s\n", g_argv0, error.c_str());
    return 2;
  }
  if (!o.quiet)
    std::printf("%s\n", summaryLine(r.report).c_str());
  return 0;
}

/** Every rank's figures, gathered at rank 0 and printed there, one line per rank. */
void
printRankFigures(const MpiTileExecutor& executor, double seconds, bool print)
{
  // The ranks done early wait here without spinning on the cores rank 0 still uses.
  quietBarrier(MPI_COMM_WORLD);
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const MpiJobCounts& jobs = executor.getJobCounts();
  const double cpu
    = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec)
      + 1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  constexpr std::size_t kFields = 10;
  const double mine[kFields] = {static_cast<double>(jobs.cells),
                                static_cast<double>(jobs.cell_points),
                                static_cast<double>(jobs.stitches),
                                static_cast<double>(jobs.stitch_points),
                                seconds,
                                cpu,
                                jobs.busy_seconds,
                                static_cast<double>(ru.ru_maxrss) * 1024.0,
                                static_cast<double>(executor.getTraffic().sent),
                                static_cast<double>(executor.getTraffic().received)};
  std::vector<double> all(kFields * static_cast<std::size_t>(g_size));
  MPI_Gather(mine, kFields, MPI_DOUBLE, all.data(), kFields, MPI_DOUBLE, 0,
             MPI_COMM_WORLD);
  if (g_rank != 0 || !print)
    return;
  for (int r = 0; r < g_size; ++r) {
    const double* f = &all[kFields * static_cast<std::size_t>(r)];
    char meshing[64] = ""; // the serving ranks' seconds in the jobs they were sent
    if (r != 0)
      std::snprintf(meshing, sizeof(meshing), ", meshing %.2f s", f[6]);
    std::fprintf(stderr,
                 "%s: rank %d of %d: %.0f cells (%.0f points), %.0f stitches (%.0f "
                 "points), %.2f s (cpu %.2f s%s), peak %.1f MB, sent %.1f MB, received "
                 "%.1f MB\n",
                 g_argv0, r, g_size, f[0], f[1], f[2], f[3], f[4], f[5], meshing,
                 f[7] / 1048576.0, f[8] / 1048576.0, f[9] / 1048576.0);
  }
}

/** Test hook (test/mpi): PCL_CONSENSUS_MPI_KILL_RANK=k makes rank k SIGKILL itself once
 * it has meshed its first cell, as a crashed or OOM-killed node would vanish. */
int
killRank()
{
  const char* v = std::getenv("PCL_CONSENSUS_MPI_KILL_RANK");
  return v && *v ? std::atoi(v) : -1;
}

int
runRanks(const MeshAppOptions& o)
{
  if (o.pipeline.threads > 0)
    omp_set_num_threads(static_cast<int>(o.pipeline.threads));
  pcl::StopWatch total;
  PipelineInput input;
  pcl::StopWatch watch;
  if (!readInput(o, input))
    return 3;
  const double read_seconds = watch.getTimeSeconds();

  const auto executor = std::make_shared<MpiTileExecutor>(MPI_COMM_WORLD, 0);
  executor->setMessagePrefix(g_argv0);
  MeshingPipeline pipeline(o.pipeline);
  pipeline.setTileExecutor(executor);
  pipeline.getRunControl()->setStopFlag(&g_stop);
  const bool root = g_rank == 0;
  pipeline.setReportLevel(!root               ? ReportLevel::None
                          : !o.report.empty() ? ReportLevel::Full
                          : o.quiet           ? ReportLevel::None
                                              : ReportLevel::Summary);
  // Rank 0 shows the progress of the job (its own cells' steps among them), as
  // pcl_consensus_mesh does; the other ranks print only their summary line.
  ProgressPrinter progress = root ? ProgressPrinter::forMode(g_argv0, o.progress, o.quiet)
                                  : ProgressPrinter(g_argv0, false, false);
  progress.setStages(pipeline.stageCount(input));
  const int kill = killRank();
  pipeline.setProgressCallback([&progress, kill](const ProgressEvent& e) {
    if (kill == g_rank && e.stage == "cells" && e.done >= 1)
      std::raise(SIGKILL);
    progress(e);
  });
  if (root && !o.quiet)
    pipeline.setNoteCallback([&progress](const std::string& note) {
      progress.closeLine();
      std::fprintf(stderr, "%s: %s\n", g_argv0, note.c_str());
    });

  PipelineResult result;
  const bool ran = pipeline.run(input, result);
  progress.closeLine(); // a failure's line must not share a redrawn progress line
  const int status
    = result.status == PipelineStatus::Cancelled ? 130 : static_cast<int>(result.status);
  if (root) {
    if (!ran && executor->started()) // the others may be inside their jobs
      abortJob(status, result.error);
    // Before the first job (bad input: too few points, no normals) the others only
    // wait for jobs: they end with rank 0's code, and rank 0 alone prints the line.
    executor->endJobs(ran ? 0 : status);
    if (!ran) {
      std::fprintf(stderr, "%s: %s\n", g_argv0, result.error.c_str());
      return status;
    }
  } else if (!ran) {
    // The options are checked alike on every rank (rank 0 prints the line); anything
    // else failed here alone, and rank 0 may wait for this rank's jobs.
    if (result.status == PipelineStatus::InvalidOptions && !executor->started())
      return status;
    abortJob(status, result.error);
  } else if (executor->getEndCode() != 0)
    return executor->getEndCode(); // rank 0 failed before any job and said why
  if (g_stop.load())
    abortJob(130, "interrupted: no OUTPUT written");
  int code = 0;
  if (root) {
    progress.stage(progress.count() - 1, "write", o.output);
    code = writeResults(o, result, read_seconds);
    progress.finish();
  }
  printRankFigures(*executor, total.getTimeSeconds(), !o.quiet);
  return code;
}

} // namespace

int
main(int argc, char** argv)
{
  // Before MPI_Init: a version query needs no MPI (and prints once per process).
  if (pcl_consensus::apps::printVersionIfAsked(argc, argv, "pcl_consensus_mesh_mpi"))
    return 0;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  // Library messages are silenced, as in pcl_consensus_mesh: every failure is one line.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  // --method tiled first: the user's own --method, when given, must say tiled too.
  std::vector<const char*> args(argv, argv + argc);
  args.insert(args.begin() + 1, {"--method", "tiled"});
  MeshAppOptions options;
  std::string error;
  int code = 0;
  if (!parseMeshAppOptions(static_cast<int>(args.size()), args.data(), options, error))
    code = agree(2, error + " (see --help)");
  else if (options.help) {
    if (g_rank == 0)
      std::fputs(meshAppUsage(g_argv0).c_str(), stdout);
  } else if (options.pipeline.method != MeshingMethod::Tiled)
    code = agree(2, "only --method tiled runs over MPI (use pcl_consensus_mesh)");
  else if (!options.from_meshes.empty())
    code = agree(2, "--from-meshes does not run over MPI (use pcl_consensus_mesh)");
  else {
    // OUTPUT and --report are rank 0's paths: only rank 0 checks them.
    const bool valid = g_rank != 0 || validateMeshAppOptions(options, error);
    code = agree(valid ? 0 : 2, error);
    if (code == 0) {
      installStopSignals(onStopSignal);
      try {
        code = runRanks(options);
      } catch (const std::bad_alloc&) {
        abortJob(4, "out of memory meshing " + options.input);
      } catch (const std::exception& e) {
        abortJob(3, options.input + ": " + e.what());
      }
    }
  }
  MPI_Finalize();
  return code;
}
