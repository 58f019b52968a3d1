/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "run_watcher.h"

#include <pcl/console/print.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <new>
#include <optional>
#include <thread>

namespace pcl_consensus {
namespace python {

RunWatcher::RunWatcher(RunControl::Ptr control, py::object progress) :
  control_(std::move(control)), progress_(std::move(progress))
{}

ProgressCallback
RunWatcher::callback()
{
  if (progress_.is_none())
    return {};
  return [this](const ProgressEvent& e) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(e);
    }
    wake_.notify_one();
  };
}

void
RunWatcher::run(const std::function<void()>& job)
{
  std::exception_ptr job_error;
  std::thread worker;
  {
    py::gil_scoped_release release;
    worker = std::thread([&] {
      try {
        job();
      } catch (...) {
        job_error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        done_ = true;
      }
      wake_.notify_one();
    });
  }
  std::optional<py::error_already_set> raised;
  const auto poll = std::chrono::duration<double>(kPollSeconds);
  for (;;) {
    bool finished = false;
    std::vector<ProgressEvent> events;
    {
      py::gil_scoped_release release; // other Python threads run meanwhile
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, poll, [this] { return done_ || !queue_.empty(); });
      finished = done_;
      events.swap(queue_);
    }
    if (!raised) {
      try {
        // Python's own handler for SIGINT raises KeyboardInterrupt here (main thread).
        if (PyErr_CheckSignals() != 0)
          throw py::error_already_set();
        for (std::size_t i = 0; i < events.size(); ++i) {
          // Coalesced: a stage's first and last events, and the latest of each batch.
          const ProgressEvent& e = events[i];
          const bool first = e.done == 0, last = e.done >= e.total;
          const bool latest = i + 1 == events.size()
                              || events[i + 1].stage_index != e.stage_index
                              || events[i + 1].stage != e.stage;
          if (first || last || latest)
            progress_(e);
        }
      } catch (py::error_already_set& e) {
        raised.emplace(std::move(e));
        interrupted_ = true;
        control_->requestStop();
      }
    }
    if (finished)
      break;
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  if (raised)
    throw std::move(*raised);
  if (job_error)
    std::rethrow_exception(job_error);
}

namespace {
int g_quiet_depth = 0;    // guarded by the GIL
bool g_quiet_runs = true; // until setQuietRuns(false)
pcl::console::VERBOSITY_LEVEL g_saved_level = pcl::console::L_INFO;
int g_oom_depth = 0; // guarded by the GIL
std::new_handler g_saved_handler = nullptr;
std::atomic<unsigned long long> g_failed_allocations{0};

void
onOutOfMemory()
{
  g_failed_allocations.fetch_add(1, std::memory_order_relaxed);
  throw std::bad_alloc();
}
} // namespace

OutOfMemoryWatch::OutOfMemoryWatch() :
  start_(g_failed_allocations.load(std::memory_order_relaxed))
{
  if (g_oom_depth++ == 0)
    g_saved_handler = std::set_new_handler(onOutOfMemory);
}

OutOfMemoryWatch::~OutOfMemoryWatch()
{
  if (--g_oom_depth == 0)
    std::set_new_handler(g_saved_handler);
}

bool
OutOfMemoryWatch::failed() const
{
  return g_failed_allocations.load(std::memory_order_relaxed) != start_;
}

void
setQuietRuns(bool quiet)
{
  g_quiet_runs = quiet;
}

QuietConsole::QuietConsole()
{
  if (g_quiet_depth++ == 0 && g_quiet_runs) {
    g_saved_level = pcl::console::getVerbosityLevel();
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
}

QuietConsole::~QuietConsole()
{
  if (--g_quiet_depth == 0 && g_quiet_runs)
    pcl::console::setVerbosityLevel(g_saved_level);
}

} // namespace python
} // namespace pcl_consensus
