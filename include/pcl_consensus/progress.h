/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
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

/** \brief Progress and cancellation of one run, shared by every stage of it (the
 * pipeline, the reconstruction classes, the samplers, the extractor, BallPivoting).
 *
 * The work polls stopRequested() between units (a sample, a BPA seed batch of 4096
 * points, 4096 extraction candidates, a cell, a stitch class): a stop takes effect
 * within one unit, and the interrupted class returns an empty result after a PCL_ERROR
 * "... cancelled". Both calls are thread-safe: requestStop() and stopRequested() are a
 * lock-free atomic store and load (requestStop() may be called from a signal handler,
 * or the handler may set the flag given to setStopFlag()); progress() serialises the
 * callback with a mutex. Cost: one relaxed atomic load per poll, one locked call per
 * progress report (a few hundred per run).
 */
class RunControl
{
public:
  using Ptr = std::shared_ptr<RunControl>;            ///< shared pointer
  using ConstPtr = std::shared_ptr<const RunControl>; ///< shared pointer to const

  /** \brief No stop requested, no flag, no progress callback. */
  RunControl() : stop_(std::make_shared<std::atomic<bool>>(false)) {}

  /** \brief Ask the run to stop (any thread, async-signal-safe). */
  void requestStop() const noexcept { stop_->store(true, std::memory_order_relaxed); }

  /** \brief Forget a stop request, for the next run. */
  void reset() const noexcept { stop_->store(false, std::memory_order_relaxed); }

  /** \brief Also stop when \a *flag is true (e.g. set by a SIGINT handler); the flag must
   * outlive the runs. Default none.
   * \param[in] flag the external flag; null for none */
  void setStopFlag(const std::atomic<bool>* flag) { external_ = flag; }

  /** \brief True once a stop was requested (here, through a child, or by the flag).
   * \return true when the run should stop */
  bool stopRequested() const noexcept
  {
    return stop_->load(std::memory_order_relaxed)
           || (external_ && external_->load(std::memory_order_relaxed));
  }

  /** \brief Receives the progress() reports; default none.
   * \param[in] callback the receiver; empty for none */
  void setProgressCallback(ProgressCallback callback) { progress_ = std::move(callback); }
  /** \brief Whether progress is received. \return true when a callback is set */
  bool hasProgressCallback() const { return static_cast<bool>(progress_); }

  /** \brief Report \a done of \a total units of \a stage (stage_index 0, stage_count 1:
   * the pipeline renumbers). Serialised; a no-op without a callback.
   * \param[in] stage the stage name
   * \param[in] done units done
   * \param[in] total units of the stage (0 counts as 1, done at once)
   * \param[in] detail human-readable detail (default empty) */
  void progress(const char* stage, std::size_t done, std::size_t total,
                const std::string& detail = {}) const
  {
    if (!progress_)
      return;
    ProgressEvent e;
    e.stage = stage;
    e.detail = detail;
    e.done = total > 0 ? done : 1; // an empty stage is done at once
    e.total = total > 0 ? total : 1;
    std::lock_guard<std::mutex> lock(mutex_);
    progress_(e);
  }

  /** \brief A control that shares this one's stop request (both ways) but reports no
   * progress: for nested runs (the cells of a tiled run, the pipeline's stages).
   * \return the new control */
  Ptr child() const
  {
    Ptr c = std::make_shared<RunControl>();
    c->stop_ = stop_;
    c->external_ = external_;
    return c;
  }

private:
  std::shared_ptr<std::atomic<bool>> stop_;
  const std::atomic<bool>* external_ = nullptr;
  ProgressCallback progress_;
  mutable std::mutex mutex_;
};

/** \brief True when \a control (may be null) asks to stop.
 * \param[in] control the control; may be null
 * \return true when it asks to stop; false for null */
inline bool
stopRequested(const RunControl* control) noexcept
{
  return control && control->stopRequested();
}

} // namespace pcl_consensus
