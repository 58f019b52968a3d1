/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus_ros/latest_cloud_worker.h>

namespace pcl_consensus_ros {

LatestCloudWorker::LatestCloudWorker(Process process) :
  process_(std::move(process)), thread_([this] { loop(); })
{}

LatestCloudWorker::~LatestCloudWorker()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    pending_.reset();
  }
  wake_.notify_all();
  thread_.join();
}

void
LatestCloudWorker::submit(const sensor_msgs::PointCloud2ConstPtr& cloud)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_)
      ++dropped_;
    pending_ = cloud; // the stale one is released here, outside the worker
  }
  wake_.notify_one();
}

std::uint64_t
LatestCloudWorker::getDropped() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void
LatestCloudWorker::waitIdle()
{
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return stop_ || (!pending_ && !busy_); });
}

void
LatestCloudWorker::loop()
{
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || pending_; });
    if (stop_)
      break;
    sensor_msgs::PointCloud2ConstPtr cloud = std::move(pending_);
    pending_.reset();
    busy_ = true;
    const std::uint64_t dropped = dropped_;
    lock.unlock();
    process_(cloud, dropped);
    cloud.reset();
    lock.lock();
    busy_ = false;
    idle_.notify_all();
  }
  busy_ = false;
  idle_.notify_all();
}

} // namespace pcl_consensus_ros
