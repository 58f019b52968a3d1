/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * What pcl_consensus_mesh and pcl_consensus_mesh_mpi do with a pipeline's result: the
 * OUTPUT file and the --report file, as the command line (mesh_app_options.h) says.
 */
#pragma once

#include "mesh_app_options.h"

#include <pcl_consensus/pipeline.h>

#include <atomic>
#include <string>

namespace pcl_consensus {
namespace app {

/** \brief Writes the mesh of \a result to OUTPUT (format by its extension, --ascii,
 * --color-by) through the atomic writer: complete or not at all, nothing when \a *cancel
 * becomes true (may be null). False with \a error set (one line). */
bool writeMeshOutput(const MeshAppOptions& options, const PipelineResult& result,
                     const std::atomic<bool>* cancel, std::string& error);

/** \brief Completes \a report with the app's own stages ("read" first, "write" last),
 * the peak memory so far and OUTPUT, then writes --report when asked (atomically). False
 * with \a error set ("cannot write --report: ..."). */
bool finishReport(const MeshAppOptions& options, PipelineReport& report,
                  double read_seconds, double write_seconds, std::string& error);

} // namespace app
} // namespace pcl_consensus
