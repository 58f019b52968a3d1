/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace pcl_consensus {

/** \brief One progress report of a long run: a stage began (done == 0), advanced, or
 * ended (done == total).
 *
 * Stages are named by short stable words ("normals", "denoise", "sampling",
 * "extraction", "cells", "stitching", "report"); front ends print them, a GUI can map
 * them. Events are emitted between units of work, never per item of an inner loop.
 */
struct ProgressEvent
{
  std::string stage;           ///< stage name
  std::string detail;          ///< human-readable detail (may be empty)
  std::size_t done = 0;        ///< units of this stage's work done
  std::size_t total = 1;       ///< units of this stage's work, ≥ 1
  std::size_t stage_index = 0; ///< 0-based position of the stage in the run
  /** Stages the run will have, known from its options; grows by one when
   * `--denoise auto` decides to denoise. */
  std::size_t stage_count = 1;
};

/** \brief Receives progress events. Called from the thread that runs the work (for
 * parallel stages: serialised by the caller of the callback, never concurrently). */
using ProgressCallback = std::function<void(const ProgressEvent&)>;

} // namespace pcl_consensus
