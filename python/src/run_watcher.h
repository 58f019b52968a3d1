/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Long runs from Python as Python users expect (docs/python.md): the work runs on a
 * thread of its own without the GIL, while the calling thread watches it — delivering
 * progress events to the Python callback and checking for signals (Ctrl-C), both in the
 * calling thread, at least every kPollSeconds. A KeyboardInterrupt, or an exception of
 * the callback, asks the library to stop through its RunControl (the run ends within
 * one unit of work, about a second) and is raised once the work has ended.
 */
#pragma once

#include <pcl_consensus/progress.h>

#include <pybind11/pybind11.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace pcl_consensus {
namespace python {

namespace py = pybind11;

/** \brief Runs one job off the GIL, watched from the calling thread (see the file
 * comment). One object per run. */
class RunWatcher
{
public:
  /** How often the calling thread looks at signals when no event arrives (seconds). */
  static constexpr double kPollSeconds = 0.05;

  /** \brief \a control: the run's stop request; \a progress: a Python callable taking a
   * ProgressEvent, or None. */
  RunWatcher(RunControl::Ptr control, py::object progress);

  /** \brief The callback to give the library: queues the event for the calling thread
   * (cheap; called serialised from any thread, without the GIL). Empty when there is no
   * Python callback. The Python callback gets every stage's first and last event and
   * the latest one of each poll (a sampling stage sends one per sample: thousands). */
  ProgressCallback callback();

  /** \brief Runs \a job (which must not touch Python objects) on a new thread with the
   * GIL released, and watches it; call with the GIL held. Re-raises, after the job
   * ended, a Python exception that stopped it (KeyboardInterrupt, the callback's), else
   * the job's own C++ exception. */
  void run(const std::function<void()>& job);

  /** \brief True when the run was stopped by a Python exception (which run() raised). */
  bool interrupted() const { return interrupted_; }

private:
  RunControl::Ptr control_;
  py::object progress_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<ProgressEvent> queue_;
  bool done_ = false;
  bool interrupted_ = false;
};

/** \brief Whether QuietConsole silences runs (default true; set_verbosity() turns it
 * off: the user asked for the library's messages). */
void setQuietRuns(bool quiet);

/** \brief The PCL console verbosity set to "always" (nothing but explicit prints) while
 * alive, as the apps do: a failed run becomes one Python exception with the library's
 * message, not that plus the PCL_ERROR lines that led to it. Nested scopes are counted;
 * create and destroy with the GIL held. */
class QuietConsole
{
public:
  QuietConsole();
  ~QuietConsole();
  QuietConsole(const QuietConsole&) = delete;
  QuietConsole& operator=(const QuietConsole&) = delete;
};

/** \brief While alive, a new-handler records that an allocation failed (then throws
 * std::bad_alloc, as operator new does without one), as pcl_consensus_mesh does: the
 * library turns a std::bad_alloc into a failed stage, so a run that ran out of memory may
 * end as "no mesh", and this tells the two apart. Nested scopes are counted; create and
 * destroy with the GIL held. */
class OutOfMemoryWatch
{
public:
  OutOfMemoryWatch();
  ~OutOfMemoryWatch();
  OutOfMemoryWatch(const OutOfMemoryWatch&) = delete;
  OutOfMemoryWatch& operator=(const OutOfMemoryWatch&) = delete;
  /** \brief True when an allocation failed since this scope began (any thread). */
  bool failed() const;

private:
  unsigned long long start_;
};

} // namespace python
} // namespace pcl_consensus
