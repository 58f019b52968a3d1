/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The progress display of the command-line front ends (issue 18), fed by the library's
 * ProgressEvent (progress.h). Header-only, shared by pcl_consensus_mesh and the MPI
 * driver (whose rank 0 feeds it the events it aggregates).
 */
#pragma once

#include "mesh_app_options.h"

#include <pcl_consensus/progress.h>

#include <pcl/common/time.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace pcl_consensus {
namespace app {

/** \brief Progress on stderr.
 *
 * Terminal (--progress auto on a tty, the default): one line per stage, redrawn in
 * place (\r, erase to the end of the line, at most 10 times a second) with the stage's
 * percent, its elapsed time and an estimate of the time left; a newline when the next
 * stage begins. Plain (--progress plain; meant for logs): whole lines only, never \r —
 * one when a stage begins, "[ 40%] sampling: TangentDelaunaySampler (12.30 s elapsed)"
 * (the percent is of the run's stages), then a step line "sampling: 4000 of 34834 (11%,
 * 3.2 s, ~25 s left)" when another tenth of the stage is done or 30 s passed since its
 * last line, at most one a second: about ten lines per long stage, none inside short
 * ones. Auto without a terminal (a log, a pipe) prints plain lines too, but only once
 * the run has taken kQuietSeconds: a run that long says where it is and how long is
 * left, while a quick run — and a bad input that fails at once — keeps stderr to its
 * summary or its one failure line. Nothing with --quiet or --progress off. The front
 * end's own stages (read, write) frame the pipeline's: stage(0, ...) before,
 * setStages() once the pipeline's count is known, stage(count() - 1, ...) after.
 */
class ProgressPrinter
{
public:
  /** \a deferred (plain lines only): print nothing before \a quiet_seconds of the run.
   */
  ProgressPrinter(const char* program, bool enabled, bool terminal, bool deferred = false,
                  double quiet_seconds = kQuietSeconds) :
    program_(program),
    enabled_(enabled), terminal_(terminal), deferred_(deferred && !terminal),
    quiet_seconds_(quiet_seconds)
  {}

  /** Seconds a run without a terminal stays silent under --progress auto; the
   * environment variable PCL_CONSENSUS_PROGRESS_DELAY (seconds) overrides it (the app
   * tests set it, so that what they check does not depend on the machine's speed). */
  static constexpr double kQuietSeconds = 1.0;

  /** \brief The printer --progress \a mode asks for on this process's stderr. */
  static ProgressPrinter forMode(const char* program, ProgressMode mode, bool quiet)
  {
    const bool terminal = ::isatty(STDERR_FILENO) == 1;
    const bool enabled = !quiet && mode != ProgressMode::Off;
    const bool redraw = terminal && mode == ProgressMode::Auto;
    double quiet_seconds = kQuietSeconds;
    if (const char* env = std::getenv("PCL_CONSENSUS_PROGRESS_DELAY")) {
      char* end = nullptr;
      const double v = std::strtod(env, &end);
      if (end != env && *end == '\0' && v >= 0.0 && v < 1e9)
        quiet_seconds = v;
    }
    return ProgressPrinter(program, enabled, redraw,
                           mode == ProgressMode::Auto && !terminal, quiet_seconds);
  }

  bool enabled() const { return enabled_; }

  void setStages(std::size_t pipeline_stages)
  {
    count_ = pipeline_stages + 2;
    known_ = true;
  }

  void stage(std::size_t index, const std::string& name, const std::string& detail)
  {
    if (!enabled_)
      return;
    closeLine();
    index_ = index;
    name_ = name;
    detail_ = detail;
    stage_watch_.reset();
    tenth_ = 0;
    last_line_ = watch_.getTimeSeconds();
    if (terminal_) {
      redraw(0, 1);
      return;
    }
    stage_printed_ = false;
    if (!held())
      printStageLine();
  }

  /** \brief A pipeline event: a stage's start, or a step of the current stage. */
  void operator()(const ProgressEvent& e)
  {
    if (!enabled_)
      return;
    if (e.done == 0 && (!terminal_ || e.stage != name_ || !open_)) {
      stage(e.stage_index + 1, e.stage, e.detail);
      return;
    }
    const double now = watch_.getTimeSeconds();
    if (terminal_) {
      if (e.done < e.total && now - last_draw_ < 0.1)
        return; // ~10 Hz
      redraw(e.done, e.total);
      return;
    }
    if (e.done >= e.total || held())
      return;              // the next stage's line says it
    if (!stage_printed_) { // the deferred run has just passed kQuietSeconds
      printStageLine();
      return;
    }
    const std::size_t tenth = 10 * e.done / e.total;
    if (now - last_line_ < 1.0 || (tenth <= tenth_ && now - last_line_ < 30.0))
      return;
    tenth_ = tenth;
    last_line_ = now;
    char eta[64];
    timeLeft(e.done, e.total, eta, sizeof(eta));
    std::fprintf(stderr, "%s: %s: %zu of %zu (%zu%%, %.1f s%s)\n", program_,
                 e.stage.c_str(), e.done, e.total, 100 * e.done / e.total,
                 stage_watch_.getTimeSeconds(), eta);
  }

  void finish()
  {
    if (!enabled_ || held())
      return;
    closeLine();
    std::fprintf(stderr, "%s: [100%%] done (%.2f s elapsed)\n", program_,
                 watch_.getTimeSeconds());
  }

  /** \brief Ends a redrawn line, so that what follows (a note, an error) has a line of
   * its own. */
  void closeLine()
  {
    if (open_)
      std::fputc('\n', stderr);
    open_ = false;
  }

  std::size_t count() const { return count_; }

private:
  /** Deferred and still within kQuietSeconds: nothing is printed yet. Once a line is
   * out, the rest of the run prints as plain does. */
  bool held()
  {
    if (deferred_ && watch_.getTimeSeconds() >= quiet_seconds_)
      deferred_ = false;
    return deferred_;
  }

  void printStageLine()
  {
    stage_printed_ = true;
    last_line_ = watch_.getTimeSeconds();
    std::fprintf(stderr, "%s: [%3zu%%] %s%s%s (%.2f s elapsed)\n", program_,
                 100 * index_ / count_, name_.c_str(), detail_.empty() ? "" : ": ",
                 detail_.c_str(), watch_.getTimeSeconds());
  }

  /** ", ~25 s left" from the stage's rate so far; empty before 0.5 s or any progress. */
  void timeLeft(std::size_t done, std::size_t total, char* out, std::size_t size) const
  {
    out[0] = '\0';
    const double t = stage_watch_.getTimeSeconds();
    if (done > 0 && done < total && t > 0.5)
      std::snprintf(out, size, ", ~%.0f s left",
                    t * static_cast<double>(total - done) / static_cast<double>(done));
  }

  void redraw(std::size_t done, std::size_t total)
  {
    char eta[64];
    timeLeft(done, total, eta, sizeof(eta));
    // \r and erase-to-end-of-line (\033[K): the line is rewritten in place.
    // The stage count is known once INPUT is read (it depends on its normals).
    const std::string of = known_ ? std::to_string(count_) : std::string("?");
    std::fprintf(stderr, "\r%s: [%zu/%s] %s%s%s %3zu%% %.1f s%s\033[K", program_,
                 index_ + 1, of.c_str(), name_.c_str(), detail_.empty() ? "" : ": ",
                 detail_.c_str(), total ? 100 * done / total : 100,
                 stage_watch_.getTimeSeconds(), eta);
    std::fflush(stderr);
    open_ = true;
    last_draw_ = watch_.getTimeSeconds();
  }

  const char* program_;
  bool enabled_;
  bool terminal_;
  bool deferred_; ///< auto without a terminal, before quiet_seconds_
  double quiet_seconds_;
  bool stage_printed_ = false; ///< plain: the current stage's line is out
  bool open_ = false;
  bool known_ = false; ///< setStages() was called
  std::size_t count_ = 2;
  std::size_t index_ = 0;
  std::size_t tenth_ = 0;   ///< plain: tenths of the stage already printed
  double last_line_ = 0.0;  ///< plain: time of the last line
  double last_draw_ = -1.0; ///< terminal: time of the last redraw
  std::string name_, detail_;
  pcl::StopWatch watch_, stage_watch_;
};

} // namespace app
} // namespace pcl_consensus
