/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The parts of the Python module pcl_consensus._core, one function per concept, called
 * in this order by module.cpp.
 */
#pragma once

#include <pybind11/pybind11.h>

#include <string>

namespace pcl_consensus {
namespace python {

namespace py = pybind11;

/** \brief The exceptions of the module (NoMeshError, CancelledError) and ProgressEvent.
 */
void bindCommon(py::module_& m);

/** \brief PipelineOptions, MeshingPipeline, MeshResult (pipeline.h). */
void bindPipeline(py::module_& m);

/** \brief MeshSampler, BallPivotingSampler, TangentDelaunaySampler,
 * OrganizedGridSampler (before bindClasses, which uses them). */
void bindSamplers(py::module_& m);

/** \brief ConsensusReconstruction (with the extractor settings),
 * TiledConsensusReconstruction and their Mesh result. */
void bindClasses(py::module_& m);

/** \brief read_cloud, read_mesh, write_mesh (cloud_io.h) and mesh_report (mesh_report.h).
 */
void bindIo(py::module_& m);

/** \brief Raises the module's NoMeshError (a RuntimeError) with \a message. */
[[noreturn]] void raiseNoMesh(const std::string& message);

/** \brief Raises the module's CancelledError (a RuntimeError) with \a message. */
[[noreturn]] void raiseCancelled(const std::string& message);

} // namespace python
} // namespace pcl_consensus
