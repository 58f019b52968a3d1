/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>

namespace pcl_consensus_ros {

/** \brief One worker thread meshing the latest cloud: a queue of one, latest wins.
 *
 * submit() only swaps a pointer under a mutex (O(1), never waits for meshing), so the
 * subscriber's callback queue is never blocked. A cloud still waiting when a newer one
 * arrives is dropped and counted (stale). Memory is bounded by two clouds: the one being
 * meshed and the one waiting. The destructor stops the thread after the current cloud.
 */
class LatestCloudWorker
{
public:
  /** Called on the worker thread for each cloud taken, with the drops counted so far. */
  using Process
    = std::function<void(const sensor_msgs::PointCloud2ConstPtr&, std::uint64_t dropped)>;

  explicit LatestCloudWorker(Process process);
  ~LatestCloudWorker();
  LatestCloudWorker(const LatestCloudWorker&) = delete;
  LatestCloudWorker& operator=(const LatestCloudWorker&) = delete;

  /** \brief Hands \a cloud to the worker, replacing (and counting) a waiting one. */
  void submit(const sensor_msgs::PointCloud2ConstPtr& cloud);

  /** \brief Clouds dropped because a newer one arrived before they were taken. */
  std::uint64_t getDropped() const;

  /** \brief Blocks until no cloud waits and none is being processed (tests, bag). */
  void waitIdle();

private:
  void loop();

  Process process_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;
  sensor_msgs::PointCloud2ConstPtr pending_;
  bool busy_ = false;
  bool stop_ = false;
  std::uint64_t dropped_ = 0;
  std::thread thread_; ///< last: started once everything above exists
};

} // namespace pcl_consensus_ros
