/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * MeshingPipeline and MeshResult (pipeline.h): a run from NumPy arrays, watched off the
 * GIL (run_watcher.h), its failures as exceptions with the library's message, its
 * faces mapped back to input indices. The options are options_binding.cpp's.
 */
#include "arrays.h"
#include "bindings.h"
#include "options.h"
#include "run_watcher.h"

#include <pcl_consensus/pipeline.h>

#include <pcl/common/time.h>

#include <pybind11/stl.h>

#include <omp.h>

#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {
namespace python {

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

ReportLevel
reportLevel(const std::string& level)
{
  if (level == "full")
    return ReportLevel::Full;
  if (level == "summary")
    return ReportLevel::Summary;
  if (level == "none")
    return ReportLevel::None;
  throw py::value_error("invalid report level '" + level
                        + "' (expected full, summary or none)");
}

const char*
reportLevelName(ReportLevel level)
{
  return level == ReportLevel::Full      ? "full"
         : level == ReportLevel::Summary ? "summary"
                                         : "none";
}

/** What a pipeline run gives Python: the library's result, and the faces already
 * mapped to input indices (made off the GIL). Arrays are made once and cached. */
struct MeshResult
{
  std::shared_ptr<PipelineResult> result;
  std::size_t input_points = 0;
  std::optional<std::pair<std::size_t, std::size_t>> shape; ///< organized (H, W)
  std::vector<std::string> notes;
  py::object faces, scores, report_cache;

  /** Positions (or normals) of the mesh vertices indexed like the input points: what
   * was meshed (moved when denoised), NaN for the dropped non-finite points. */
  py::array_t<float> perInput(bool normals) const
  {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> out(input_points * 3, nan);
    const Cloud& cloud = *result->cloud;
    for (std::size_t i = 0; i < result->kept_indices.size(); ++i) {
      const pcl::PointNormal& p = cloud[i];
      float* o = &out[static_cast<std::size_t>(result->kept_indices[i]) * 3];
      o[0] = normals ? p.normal_x : p.x;
      o[1] = normals ? p.normal_y : p.y;
      o[2] = normals ? p.normal_z : p.z;
    }
    return ownedArray(std::move(out), {static_cast<py::ssize_t>(input_points), 3});
  }

  py::array_t<std::int64_t> verticesUsed() const
  {
    std::vector<std::uint8_t> used(input_points, 0);
    for (const Triangle& t : result->triangles)
      for (const VertexIndex v : t.v)
        used[result->kept_indices[v]] = 1;
    std::vector<std::int64_t> out;
    for (std::size_t i = 0; i < used.size(); ++i)
      if (used[i])
        out.push_back(static_cast<std::int64_t>(i));
    const auto n = static_cast<py::ssize_t>(out.size());
    return ownedArray(std::move(out), {n});
  }

  py::object report()
  {
    if (!report_cache)
      report_cache = py::module_::import("json").attr("loads")(toJson(result->report, 0));
    return report_cache;
  }
};

/** A MeshingPipeline owned by Python: options, report level and the stop control;
 * every run uses a pipeline of its own made from them, so runs from several Python
 * threads at once do not share callbacks. */
struct Pipeline
{
  Options options;
  ReportLevel level = ReportLevel::Full;
  RunControl::Ptr control = std::make_shared<RunControl>();

  MeshResult run(const py::object& points_object, const py::object& normals_object,
                 const py::object& progress, const py::object& sensor_origin,
                 const std::string& name)
  {
    const PointArray points = checkPointArray(points_object, "points");
    std::optional<PointArray> normals;
    if (!normals_object.is_none()) {
      normals = checkPointArray(normals_object, "normals");
      if (normals->rows != points.rows || normals->cols != points.cols
          || normals->organized != points.organized)
        throw py::value_error("normals must have the shape of points");
    }
    std::optional<Eigen::Vector3f> origin;
    if (!sensor_origin.is_none()) {
      const auto o = sensor_origin.cast<std::vector<double>>();
      if (o.size() != 3)
        throw py::value_error("sensor_origin must be 3 numbers (x, y, z)");
      origin = Eigen::Vector3f(static_cast<float>(o[0]), static_cast<float>(o[1]),
                               static_cast<float>(o[2]));
    }
    options.validate();

    QuietConsole quiet;
    OutOfMemoryWatch memory;
    control->reset();
    MeshResult out;
    out.result = std::make_shared<PipelineResult>();
    out.input_points = points.size();
    if (points.organized)
      out.shape = std::make_pair(points.rows, points.cols);
    RunWatcher watcher(control, progress);
    MeshingPipeline pipeline(options.options);
    pipeline.setReportLevel(level);
    pipeline.setRunControl(control);
    pipeline.setProgressCallback(watcher.callback());
    std::mutex notes_mutex;
    pipeline.setNoteCallback([&](const std::string& note) {
      std::lock_guard<std::mutex> lock(notes_mutex);
      out.notes.push_back(note);
    });
    const unsigned threads = options.options.threads;
    std::vector<std::int32_t> faces;
    bool ok = false;
    PipelineResult& r = *out.result;
    watcher.run([&] {
      pcl::StopWatch watch;
      PipelineInput input;
      Cloud::Ptr cloud(new Cloud);
      copyInto(points, normals ? &*normals : nullptr, *cloud);
      input.cloud = cloud;
      input.has_normals = normals.has_value();
      // An organized array is a depth image seen from its origin, as an organized file.
      input.has_sensor_origin = origin.has_value() || points.organized;
      input.sensor_origin = origin.value_or(Eigen::Vector3f::Zero());
      input.name = name;
      const double convert_seconds = watch.getTimeSeconds();
      // The OpenMP team size is the caller's (MeshingPipeline): this thread is the run's.
      if (threads > 0)
        omp_set_num_threads(static_cast<int>(threads));
      ok = pipeline.run(input, r);
      if (!ok)
        return;
      watch.reset();
      faces = faceIndices(r.triangles, &r.kept_indices);
      auto& stages = r.report.mesh.stage_seconds;
      stages.insert(stages.begin(), {"convert", convert_seconds});
      stages.emplace_back("output", watch.getTimeSeconds());
      r.report.mesh.peak_memory_bytes = peakMemoryBytes();
    });
    if (!ok) {
      switch (r.status) {
        case PipelineStatus::InvalidOptions:
        case PipelineStatus::InvalidInput:
          throw py::value_error(r.error);
        case PipelineStatus::Cancelled:
          raiseCancelled("cancelled (request_stop())");
        default:
          if (r.error.rfind("out of memory", 0) == 0 || memory.failed()) {
            const std::string message
              = "out of memory meshing " + name
                + " (try method='tiled' with a smaller tile_points)";
            PyErr_SetString(PyExc_MemoryError, message.c_str());
            throw py::error_already_set();
          }
          raiseNoMesh(r.error.empty() ? "no mesh produced" : r.error);
      }
    }
    const auto f = static_cast<py::ssize_t>(faces.size() / 3);
    out.faces = ownedArray(std::move(faces), {f, 3});
    std::vector<float> scores = r.scores;
    const auto s = static_cast<py::ssize_t>(scores.size());
    out.scores = ownedArray(std::move(scores), {s});
    return out;
  }
};

/** The benchmark hook of python/benchmarks/overhead.py: MeshingPipeline::run alone on
 * the cloud already converted, in this thread without the GIL, as a C++ caller would
 * run it; returns (seconds, faces, the sum of its report's stage seconds). Not a user
 * API. */
py::tuple
timePipeline(const py::object& points_object, const py::object& normals_object,
             const Options& options, const std::string& report)
{
  const PointArray points = checkPointArray(points_object, "points");
  std::optional<PointArray> normals;
  if (!normals_object.is_none())
    normals = checkPointArray(normals_object, "normals");
  Cloud::Ptr cloud(new Cloud);
  copyInto(points, normals ? &*normals : nullptr, *cloud);
  PipelineInput input;
  input.cloud = cloud;
  input.has_normals = normals.has_value();
  input.has_sensor_origin = points.organized;
  MeshingPipeline pipeline(options.options);
  pipeline.setReportLevel(reportLevel(report));
  PipelineResult result;
  QuietConsole quiet;
  double seconds = 0.0;
  {
    py::gil_scoped_release release;
    const int saved = omp_get_max_threads();
    if (options.options.threads > 0)
      omp_set_num_threads(static_cast<int>(options.options.threads));
    const auto start = std::chrono::steady_clock::now();
    pipeline.run(input, result);
    seconds
      = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    omp_set_num_threads(saved);
  }
  double stages = 0.0;
  for (const auto& stage : result.report.mesh.stage_seconds)
    stages += stage.second;
  return py::make_tuple(seconds, result.triangles.size(), stages);
}

} // namespace

void
bindPipeline(py::module_& m)
{
  bindOptions(m);
  m.def("_time_pipeline", &timePipeline, py::arg("points"), py::arg("normals"),
        py::arg("options"), py::arg("report"),
        "Benchmark hook (python/benchmarks/overhead.py): (seconds, faces, stage "
        "seconds) of MeshingPipeline::run alone.");
  py::class_<MeshResult>(m, "MeshResult", R"doc(
What MeshingPipeline.run() and mesh() return. Faces index the input points (for an
(H, W, 3) input: the flattened pixels, row * W + col); points dropped for a non-finite
coordinate are on no face.)doc")
    .def_readonly("faces", &MeshResult::faces,
                  "int32 (F, 3): the triangles, indices into the input points, "
                  "consistently oriented")
    .def_readonly("scores", &MeshResult::scores,
                  "float32 (F,): consensus score per face (votes by default; empty for "
                  "method='bpa')")
    .def_property_readonly("vertices_used", &MeshResult::verticesUsed,
                           "int64: the input points some face uses, ascending "
                           "(len == report['vertices_used'])")
    .def_property_readonly(
      "vertices", [](const MeshResult& r) { return r.perInput(false); },
      "float32 (N, 3): the positions as meshed, indexed like the input points (moved "
      "when denoised; NaN for dropped points)")
    .def_property_readonly(
      "normals", [](const MeshResult& r) { return r.perInput(true); },
      "float32 (N, 3): the normals as used (kept or estimated), indexed like the input "
      "points (NaN for dropped points)")
    .def_property_readonly("report", &MeshResult::report,
                           "The app's report (pcl_consensus_mesh --report) as a dict: "
                           "coverage, topology, quality, stage_seconds, run {...}")
    .def_property_readonly(
      "kept_indices",
      [](const MeshResult& r) {
        std::vector<std::uint32_t> k = r.result->kept_indices;
        const auto n = static_cast<py::ssize_t>(k.size());
        return ownedArray(std::move(k), {n});
      },
      "uint32: the finite input points, in order (what the pipeline meshed)")
    .def_property_readonly(
      "origins",
      [](const MeshResult& r) -> py::object {
        if (r.result->origins.empty())
          return py::none();
        std::vector<std::uint32_t> o = r.result->origins;
        const auto n = static_cast<py::ssize_t>(o.size());
        return ownedArray(std::move(o), {n});
      },
      "method='tiled': uint32 (F,) cell (or stitch) of each face; else None")
    .def_property_readonly(
      "points_moved",
      [](const MeshResult& r) { return r.result->report.mesh.points_moved; },
      "True when the meshed positions are not the input's (MLS denoise)")
    .def_property_readonly(
      "shape",
      [](const MeshResult& r) -> py::object {
        if (!r.shape)
          return py::none();
        return py::make_tuple(r.shape->first, r.shape->second);
      },
      "(H, W) for organized input, else None")
    .def_readonly("notes", &MeshResult::notes,
                  "Notes of the run, one line each (e.g. 'estimating normals')")
    .def(
      "__len__", [](const MeshResult& r) { return r.result->triangles.size(); },
      "Number of faces.")
    .def("__repr__", [](const MeshResult& r) {
      return "MeshResult(faces=" + std::to_string(r.result->triangles.size())
             + ", points=" + std::to_string(r.input_points) + ")";
    });

  py::class_<Pipeline>(m, "MeshingPipeline", R"doc(
The whole job from a cloud in memory to a mesh with its report, shared by every front end
(pcl_consensus_mesh, the ROS node, this module):

1. drop points with a non-finite coordinate, keeping the others in order;
2. normals by the policy: keep, or estimate (PCA, k = normal_k) and orient toward the
   sensor when known (organized input: its origin), else by MST propagation;
3. optional MLS projection;
4. mesh by the method: ConsensusReconstruction over the samplers,
   TiledConsensusReconstruction, or one plain BallPivoting run;
5. the report (coverage, topology, quality, stage timings, peak memory, the run).

MeshingPipeline(options=None, report='full', **options); options as in
PipelineOptions.)doc")
    .def(py::init([](const py::object& options, const std::string& report,
                     const py::kwargs& kw) {
           Pipeline p;
           if (!options.is_none())
             p.options = options.cast<Options>();
           p.options.update(kw);
           p.level = reportLevel(report);
           return p;
         }),
         py::arg("options") = py::none(), py::arg("report") = "full")
    .def_property(
      "options", [](Pipeline& p) -> Options& { return p.options; },
      [](Pipeline& p, const Options& o) { p.options = o; },
      py::return_value_policy::reference_internal,
      "The PipelineOptions (modify in place or assign).")
    .def_property(
      "report_level", [](const Pipeline& p) { return reportLevelName(p.level); },
      [](Pipeline& p, const std::string& level) { p.level = reportLevel(level); },
      "How much report a run computes: 'full' (default; as the app's --report), "
      "'summary' (all but the face-intersection count, the costly part) or 'none'.")
    .def("run", &Pipeline::run, py::arg("points"), py::arg("normals") = py::none(),
         py::kw_only(), py::arg("progress") = py::none(),
         py::arg("sensor_origin") = py::none(), py::arg("name") = "the input", R"doc(
Meshes points: float32/float64 (N, 3) or organized (H, W, 3) (NaN for invalid pixels),
any memory order (read through its strides, copied once into the library's cloud).
normals: optional, the same shape; missing or invalid ones are estimated
(normals_policy='auto'). progress: a callable taking a ProgressEvent, called in this thread.
sensor_origin: (x, y, z) toward which estimated normals are oriented (organized input:
default (0, 0, 0)). The GIL is released while meshing; Ctrl-C stops the run within
about a second and raises KeyboardInterrupt. Raises ValueError (bad options or input,
the library's message), NoMeshError, CancelledError (request_stop()), MemoryError.)doc")
    .def(
      "request_stop", [](const Pipeline& p) { p.control->requestStop(); },
      "Asks the run in progress (from another thread) to stop within about a second; it "
      "then raises CancelledError.")
    .def(
      "estimate_peak_memory",
      [](const Pipeline& p, std::size_t points) {
        return estimatePeakMemoryBytes(p.options.options, points);
      },
      py::arg("points"),
      "Estimated peak resident memory in bytes of a run on that many points (errs "
      "high).");
}

} // namespace python
} // namespace pcl_consensus
