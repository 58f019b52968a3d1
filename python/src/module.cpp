/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus._core: the extension behind the Python package pcl_consensus
 * (python/pcl_consensus/__init__.py adds the one call mesh(), Open3D and tqdm). A front
 * end like the apps: it only translates (arrays, options, exceptions); every meshing
 * decision is the library's.
 */
#include "bindings.h"
#include "run_watcher.h"

#include <pcl_consensus/progress.h>

#include <pcl/console/print.h>

namespace pcl_consensus {
namespace python {

namespace {
PyObject* g_no_mesh = nullptr;
PyObject* g_cancelled = nullptr;
} // namespace

void
raiseNoMesh(const std::string& message)
{
  PyErr_SetString(g_no_mesh, message.c_str());
  throw py::error_already_set();
}

void
raiseCancelled(const std::string& message)
{
  PyErr_SetString(g_cancelled, message.c_str());
  throw py::error_already_set();
}

void
bindCommon(py::module_& m)
{
  g_no_mesh = PyErr_NewExceptionWithDoc(
    "pcl_consensus.NoMeshError",
    "The method produced no triangle (PipelineStatus::NoMesh), or ran out of memory.",
    PyExc_RuntimeError, nullptr);
  g_cancelled = PyErr_NewExceptionWithDoc(
    "pcl_consensus.CancelledError",
    "A run was stopped by request_stop() (PipelineStatus::Cancelled). Ctrl-C raises "
    "KeyboardInterrupt instead.",
    PyExc_RuntimeError, nullptr);
  m.add_object("NoMeshError", py::handle(g_no_mesh));
  m.add_object("CancelledError", py::handle(g_cancelled));

  py::class_<ProgressEvent>(m, "ProgressEvent", R"doc(
One progress report of a long run: a stage began (done == 0), advanced, or ended
(done == total). Stages are named by short stable words ("normals", "denoise",
"sampling", "extraction", "cells", "stitching", "report"). Events are emitted between
units of work, never per item of an inner loop.)doc")
    .def_readonly("stage", &ProgressEvent::stage, "stage name")
    .def_readonly("detail", &ProgressEvent::detail,
                  "human-readable detail (may be empty)")
    .def_readonly("done", &ProgressEvent::done, "units of this stage's work done")
    .def_readonly("total", &ProgressEvent::total, "units of this stage's work, >= 1")
    .def_readonly("stage_index", &ProgressEvent::stage_index,
                  "0-based position of the stage in the run")
    .def_readonly("stage_count", &ProgressEvent::stage_count,
                  "stages the run will have (grows by one when denoise=auto decides to "
                  "denoise)")
    .def("__repr__", [](const ProgressEvent& e) {
      return "ProgressEvent(stage=" + std::string(py::repr(py::str(e.stage)))
             + ", done=" + std::to_string(e.done) + ", total=" + std::to_string(e.total)
             + ", stage_index=" + std::to_string(e.stage_index)
             + ", stage_count=" + std::to_string(e.stage_count) + ")";
    });

  m.def(
    "set_verbosity",
    [](const std::string& level) {
      static const std::pair<const char*, pcl::console::VERBOSITY_LEVEL> levels[]
        = {{"always", pcl::console::L_ALWAYS}, {"error", pcl::console::L_ERROR},
           {"warn", pcl::console::L_WARN},     {"info", pcl::console::L_INFO},
           {"debug", pcl::console::L_DEBUG},   {"verbose", pcl::console::L_VERBOSE}};
      for (const auto& l : levels)
        if (level == l.first) {
          pcl::console::setVerbosityLevel(l.second);
          setQuietRuns(false);
          return;
        }
      throw py::value_error("invalid verbosity '" + level
                            + "' (expected always, error, warn, info, debug or verbose)");
    },
    py::arg("level"), R"doc(
Sets what the library prints on stderr (PCL's console level, process-wide): "always"
(nothing but explicit prints), "error", "warn", "info", "debug" or "verbose". Until it is
called, runs print nothing (as the apps: a failure is one exception carrying the
library's message); after it, runs print the library's messages of that level.)doc");
}

} // namespace python
} // namespace pcl_consensus

PYBIND11_MODULE(_core, m)
{
  namespace pp = pcl_consensus::python;
  m.doc() = "pcl_consensus._core: the C++ library behind the package pcl_consensus "
            "(consensus meshing of point clouds). Use the package: import pcl_consensus.";
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  pp::bindCommon(m);
  pp::bindPipeline(m);
  pp::bindSamplers(m);
  pp::bindClasses(m);
  pp::bindIo(m);
}
