/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/exponential_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_consensus {

namespace {
/** (distance, vertex) order of the Dijkstra queue; a strict total order (a vertex is
 * in the queue once). */
inline bool
expMapBefore(double da, std::uint32_t va, double db, std::uint32_t vb)
{
  return da < db || (da == db && va < vb);
}
} // namespace

void
ExponentialMap::siftUp(std::size_t i)
{
  const HeapEntry e = heap_[i];
  while (i > 0) {
    const std::size_t up = (i - 1) / 2;
    if (!expMapBefore(e.distance, e.vertex, heap_[up].distance, heap_[up].vertex))
      break;
    heap_[i] = heap_[up];
    state_[heap_[i].vertex].slot = static_cast<std::uint32_t>(i);
    i = up;
  }
  heap_[i] = e;
  state_[e.vertex].slot = static_cast<std::uint32_t>(i);
}

void
ExponentialMap::siftDown(std::size_t i)
{
  const HeapEntry e = heap_[i];
  const std::size_t n = heap_.size();
  for (;;) {
    std::size_t c = 2 * i + 1;
    if (c >= n)
      break;
    if (c + 1 < n
        && expMapBefore(heap_[c + 1].distance, heap_[c + 1].vertex, heap_[c].distance,
                        heap_[c].vertex))
      ++c;
    if (!expMapBefore(heap_[c].distance, heap_[c].vertex, e.distance, e.vertex))
      break;
    heap_[i] = heap_[c];
    state_[heap_[i].vertex].slot = static_cast<std::uint32_t>(i);
    i = c;
  }
  heap_[i] = e;
  state_[e.vertex].slot = static_cast<std::uint32_t>(i);
}

Eigen::Vector3d
ExponentialMap::perpendicular(const Eigen::Vector3d& n)
{
  const Eigen::Vector3d a = n.cwiseAbs();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  if (a.y() <= a.x() && a.y() <= a.z())
    axis = Eigen::Vector3d::UnitY();
  else if (a.z() <= a.x() && a.z() <= a.y())
    axis = Eigen::Vector3d::UnitZ();
  return n.cross(axis).normalized();
}

void
ExponentialMap::setSurface(const NeighbourGraph* graph,
                           const std::vector<Eigen::Vector3f>* points,
                           const std::vector<Eigen::Vector3f>* normals)
{
  graph_ = graph;
  points_ = points;
  normals_ = normals;
  state_.clear();
  stamp_now_ = 0;
}

bool
ExponentialMap::compute(std::uint32_t seed)
{
  return run(seed, true);
}

bool
ExponentialMap::computeDistances(std::uint32_t seed)
{
  return run(seed, false);
}

bool
ExponentialMap::run(std::uint32_t seed, bool coordinates)
{
  indices_.clear();
  coordinates_.clear();
  distances_.clear();
  parents_.clear();
  axis_u_.clear();
  axis_v_.clear();
  usable_.clear();
  heap_.clear();
  rescaled_ = duplicates_ = unsupported_ = 0;
  if (!graph_ || !points_ || !normals_ || seed >= graph_->size()
      || points_->size() != graph_->size() || normals_->size() != graph_->size()
      || max_points_ == 0)
    return false;
  seed_normal_ = (*normals_)[seed].cast<double>();
  if (!(std::abs(seed_normal_.squaredNorm() - 1.0) < 1e-3))
    return false;
  seed_normal_.normalize();
  seed_point_ = (*points_)[seed].cast<double>();
  e1_ = perpendicular(seed_normal_);
  e2_ = seed_normal_.cross(e1_);

  const std::size_t n = graph_->size();
  if (n >= kFrozen) // slots hold 31 bits
    return false;
  if (state_.size() != n) {
    state_.assign(n, VertexState{0, 0});
    stamp_now_ = 0;
  }
  if (++stamp_now_ == 0) { // wrapped after 2^32 maps: reset once
    for (VertexState& s : state_)
      s.stamp = 0;
    stamp_now_ = 1;
  }
  const double h = graph_->getMedianEdgeLength();
  duplicate2_ = (duplicate_tolerance_ * h) * (duplicate_tolerance_ * h);
  // ε only keeps the weight finite; far below any real squared distance.
  epsilon_ = 1e-12 * h * h + std::numeric_limits<double>::min();

  const std::uint32_t now = stamp_now_;
  state_[seed] = VertexState{now, 0};
  heap_.push_back({0.0, seed, seed});
  while (!heap_.empty() && indices_.size() < max_points_) {
    const HeapEntry top = heap_.front();
    heap_.front() = heap_.back();
    heap_.pop_back();
    if (!heap_.empty())
      siftDown(0);
    const std::uint32_t v = top.vertex;
    if (coordinates)
      freeze(v, top.distance, top.parent);
    else
      freezeDistance(v, top.distance, top.parent);

    const float* length = graph_->lengths(v);
    for (const std::uint32_t* w = graph_->begin(v); w != graph_->end(v); ++w, ++length) {
      const double nd = top.distance + static_cast<double>(*length);
      VertexState& sw = state_[*w];
      if (sw.stamp != now) {
        sw.stamp = now;
        heap_.push_back({nd, *w, v});
        siftUp(heap_.size() - 1);
        continue;
      }
      if (sw.slot & kFrozen)
        continue;
      HeapEntry& e = heap_[sw.slot];
      if (nd >= e.distance)
        continue;
      e.distance = nd; // decrease-key: the vertex only moves up
      e.parent = v;
      siftUp(sw.slot);
    }
  }
  return true;
}

void
ExponentialMap::freezeDistance(std::uint32_t v, double d, std::uint32_t parent)
{
  const auto pos = static_cast<std::uint32_t>(indices_.size());
  state_[v].slot = kFrozen | pos;
  indices_.push_back(v);
  distances_.push_back(d);
  parents_.push_back(pos == 0 ? 0u : state_[parent].slot & ~kFrozen);
}

void
ExponentialMap::freeze(std::uint32_t v, double d, std::uint32_t parent)
{
  const auto pos = static_cast<std::uint32_t>(indices_.size());
  state_[v].slot = kFrozen | pos;
  const Eigen::Vector3d x = (*points_)[v].cast<double>();
  const Eigen::Vector3d nv = (*normals_)[v].cast<double>();

  // Seed frame carried to v by the minimal rotation n_s -> n_v (Rodrigues form
  // R y = c y + w × y + w (w·y) / (1 + c), w = n_s × n_v, c = n_s · n_v; only needed
  // for usable points, c ≥ 0, so 1 + c ≥ 1).
  const double c = seed_normal_.dot(nv);
  const bool usable = c >= 0.0;
  Eigen::Vector3d au = e1_, av = e2_;
  if (usable && pos > 0) {
    const Eigen::Vector3d w = seed_normal_.cross(nv);
    const double k = 1.0 / (1.0 + c);
    au = c * e1_ + w.cross(e1_) + w * (w.dot(e1_) * k);
    av = c * e2_ + w.cross(e2_) + w * (w.dot(e2_) * k);
  }

  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  if (pos > 0) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double wsum = 0.0;
    bool duplicate = false;
    for (const std::uint32_t* q = graph_->begin(v); q != graph_->end(v); ++q) {
      const VertexState& sq = state_[*q];
      if (sq.stamp != stamp_now_ || !(sq.slot & kFrozen))
        continue;
      const std::uint32_t s = sq.slot & ~kFrozen;
      const Eigen::Vector3d dx = x - (*points_)[*q].cast<double>();
      const double d2 = dx.squaredNorm();
      if (d2 <= duplicate2_) {
        u = coordinates_[s];
        duplicate = true;
        break;
      }
      if (!usable_[s])
        continue;
      const double wq = 1.0 / (d2 + epsilon_);
      sum
        += wq
           * (coordinates_[s] + Eigen::Vector2d(axis_u_[s].dot(dx), axis_v_[s].dot(dx)));
      wsum += wq;
    }
    if (duplicate)
      ++duplicates_;
    else {
      if (wsum > 0.0)
        u = sum / wsum;
      else {
        // Every frozen neighbour is flipped: place v from its parent in the seed frame.
        const std::uint32_t s = state_[parent].slot & ~kFrozen;
        const Eigen::Vector3d dx = x - (*points_)[parent].cast<double>();
        u = coordinates_[s] + Eigen::Vector2d(e1_.dot(dx), e2_.dot(dx));
        ++unsupported_;
      }
      const double r = u.norm();
      if (d > 0.0 && r > 0.0 && (r < distortion_lo_ * d || r > distortion_hi_ * d)) {
        u *= d / r;
        ++rescaled_;
      }
    }
  }
  indices_.push_back(v);
  coordinates_.push_back(u);
  distances_.push_back(d);
  parents_.push_back(pos == 0 ? 0u : state_[parent].slot & ~kFrozen);
  axis_u_.push_back(au);
  axis_v_.push_back(av);
  usable_.push_back(usable ? 1 : 0);
}

} // namespace pcl_consensus
