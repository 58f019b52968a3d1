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
 * cannot be written, checked before any work); 3 unreadable or invalid input; 4 no mesh.
 */
#include "mesh_app_options.h"

#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/pipeline.h>

#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <omp.h>

#ifdef PCL_CONSENSUS_HAVE_ROS // --bag: ros/src/mesh_bag.cpp, linked in when ROS is found
#include <pcl_consensus_ros/mesh_bag.h>

#include <cstring>
#endif

#include <cstdio>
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

/** --progress lines on stderr: "[ 40%] normals: estimating, k = 16 (0.52 s elapsed)".
 * The app's own stages (read, write) frame the pipeline's. */
class ProgressPrinter
{
public:
  explicit ProgressPrinter(bool enabled) : enabled_(enabled) {}

  void setStages(std::size_t pipeline_stages) { count_ = pipeline_stages + 2; }

  void stage(std::size_t index, const std::string& name, const std::string& detail) const
  {
    if (enabled_)
      std::fprintf(stderr, "%s: [%3zu%%] %s%s%s (%.2f s elapsed)\n", g_argv0,
                   100 * index / count_, name.c_str(), detail.empty() ? "" : ": ",
                   detail.c_str(), watch_.getTimeSeconds());
  }
  /** Pipeline events: a line at each stage's start and at each step inside it. */
  void operator()(const ProgressEvent& e) const
  {
    if (e.done == 0)
      stage(e.stage_index + 1, e.stage, e.detail);
    else if (enabled_ && e.done < e.total)
      std::fprintf(stderr, "%s: %s: %zu of %zu\n", g_argv0, e.stage.c_str(), e.done,
                   e.total);
  }
  void finish() const
  {
    if (enabled_)
      std::fprintf(stderr, "%s: [100%%] done (%.2f s elapsed)\n", g_argv0,
                   watch_.getTimeSeconds());
  }
  std::size_t count() const { return count_; }

private:
  bool enabled_;
  std::size_t count_ = 2;
  pcl::StopWatch watch_;
};

/** Reads INPUT as it is (non-finite points kept, organized clouds stay organized: the
 * pipeline filters) and the --from-meshes files. */
PipelineInput
readInput(const MeshAppOptions& o)
{
  PipelineInput in;
  pcl::PointCloud<pcl::PointNormal>::Ptr cloud(new pcl::PointCloud<pcl::PointNormal>);
  CloudReadInfo info;
  if (!readCloud(o.input, *cloud, info, true))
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

void
writeOutput(const MeshAppOptions& o, const PipelineResult& r)
{
  MeshWriteOptions wo;
  wo.ascii = o.ascii;
  std::vector<float> values;
  if (o.color_by) {
    values = computeFaceValues(*o.color_by, *r.cloud, r.triangles, r.scores, r.origins,
                               r.report.run.cells);
    wo.face_values = &values;
    wo.face_colors = true;
  }
  std::string error;
  if (!writeMesh(o.output, *r.cloud, r.triangles, wo, error))
    throw Failure{2, error};
}

int
runApp(const MeshAppOptions& o)
{
  if (o.pipeline.threads > 0)
    omp_set_num_threads(static_cast<int>(o.pipeline.threads));
  ProgressPrinter progress(o.progress);
  MeshingPipeline pipeline(o.pipeline);
  pipeline.setReportLevel(!o.report.empty() ? ReportLevel::Full
                          : o.quiet         ? ReportLevel::None
                                            : ReportLevel::Summary);
  pipeline.setProgressCallback([&progress](const ProgressEvent& e) { progress(e); });
  if (!o.quiet)
    pipeline.setNoteCallback([](const std::string& note) {
      std::fprintf(stderr, "%s: %s\n", g_argv0, note.c_str());
    });

  pcl::StopWatch watch;
  progress.stage(0, "read", o.input);
  const PipelineInput input = readInput(o);
  const double read_seconds = watch.getTimeSeconds();
  progress.setStages(pipeline.stageCount(input));

  PipelineResult result;
  if (!pipeline.run(input, result))
    throw Failure{static_cast<int>(result.status), result.error};

  progress.stage(progress.count() - 1, "write", o.output);
  watch.reset();
  writeOutput(o, result);
  PipelineReport& report = result.report;
  auto& stages = report.mesh.stage_seconds;
  stages.insert(stages.begin(), {"read", read_seconds});
  stages.emplace_back("write", watch.getTimeSeconds());
  report.mesh.peak_memory_bytes = peakMemoryBytes();
  report.run.output = o.output;

  if (!o.report.empty()) {
    std::ofstream out(o.report);
    writeJson(out, report);
    if (!out.good())
      throw Failure{2, "cannot write --report " + o.report};
  }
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
