/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "samplers/impl/ball_pivoting.hpp"
#include <pcl_consensus/ball_pivoting_sampler.h>

#include <pcl/console/print.h>

#include <atomic>

#include <algorithm>
#include <cmath>
#include <new>

namespace pcl_consensus {

template <typename PointNT> struct BallPivotingSampler<PointNT>::Run
{
  BallPivotingIndex index;
  std::vector<double> radii;
  bool scaled = false;       ///< samples run with scale_with_spacing
  double scale_spread = 0.0; ///< see getScaleSpread()
  // Written by concurrent generateSample() calls, hence atomic (and mutable: sampling
  // is const).
  mutable std::atomic<std::size_t> overfull{0};
  mutable std::atomic<bool> warned{false};
};

// The special members live here, where Run is complete (the public header only
// declares it).
template <typename PointNT> BallPivotingSampler<PointNT>::BallPivotingSampler() = default;
template <typename PointNT>
BallPivotingSampler<PointNT>::BallPivotingSampler(const BallPivotingSampler&) = default;
template <typename PointNT>
BallPivotingSampler<PointNT>&
BallPivotingSampler<PointNT>::operator=(const BallPivotingSampler&)
  = default;
template <typename PointNT>
BallPivotingSampler<PointNT>::~BallPivotingSampler() = default;

template <typename PointNT>
const std::vector<double>&
BallPivotingSampler<PointNT>::getSampleRadii() const
{
  return run_->radii;
}

template <typename PointNT>
std::size_t
BallPivotingSampler<PointNT>::getOverfullPivots() const
{
  return run_->overfull.load();
}

template <typename PointNT>
std::size_t
BallPivotingSampler<PointNT>::getNumberOfSamples() const
{
  return run_->radii.size();
}

template <typename PointNT>
bool
BallPivotingSampler<PointNT>::getScalesWithSpacing() const
{
  return run_->scaled;
}

template <typename PointNT>
double
BallPivotingSampler<PointNT>::getScaleSpread() const
{
  return run_->scale_spread;
}

template <typename PointNT>
std::vector<double>
BallPivotingSampler<PointNT>::spreadRadii(double r_min, double r_max, std::size_t n,
                                          Spacing spacing)
{
  std::vector<double> radii(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = n == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(n - 1);
    switch (spacing) {
      case Spacing::linear:
        radii[i] = r_min + (r_max - r_min) * t;
        break;
      case Spacing::geometric:
        radii[i] = r_min * std::pow(r_max / r_min, t);
        break;
      case Spacing::quadratic:
        radii[i] = r_min + (r_max - r_min) * t * t;
        break;
    }
  }
  return radii;
}

template <typename PointNT>
double
BallPivotingSampler<PointNT>::scaleSpread(const BallPivotingIndex& index) const
{
  std::vector<float> scales;
  scales.reserve(index.size());
  for (std::uint32_t i = 0; i < index.size(); ++i)
    scales.push_back(index.scale(i));
  if (scales.empty())
    return 0.0;
  auto percentile = [&](double q) {
    const auto pos = static_cast<std::size_t>(q * static_cast<double>(scales.size() - 1));
    std::nth_element(scales.begin(), scales.begin() + pos, scales.end());
    return static_cast<double>(scales[pos]);
  };
  const double lo = percentile(percentile_lo_), hi = percentile(percentile_hi_);
  return lo > 0.0 ? hi / lo : 0.0;
}

template <typename PointNT>
bool
BallPivotingSampler<PointNT>::deriveRadiusRange(const BallPivotingIndex& index,
                                                double& r_min, double& r_max,
                                                bool scaled) const
{
  if (index.size() < 2)
    return false;
  scaled = scaled && index.hasScale();
  // One neighbourhood radius per point: the distance to its k-th nearest neighbour.
  // (All k-NN edge lengths would be dominated, on merged scans, by the tiny gaps between
  // overlapping layers.) n floats; O(n k log n).
  // prepare() stores them in the index (for max_spacing_ratio): read them from there.
  std::vector<float> lengths, local;
  lengths.reserve(index.size());
  const bool stored = index.spacingK() == k_;
  for (std::uint32_t i = 0; i < index.size(); ++i) {
    float d = stored ? index.spacing(i) : 0.f;
    if (!stored) {
      index.nearestDistances(i, k_, local);
      d = local.empty() ? 0.f : local.back();
    }
    if (scaled)
      d /= index.scale(i); // scales are > 0
    if (d > 0.f)           // duplicates say nothing about spacing
      lengths.push_back(d);
  }
  if (lengths.empty())
    return false;
  auto percentile = [&](double q) {
    const auto pos
      = static_cast<std::size_t>(q * static_cast<double>(lengths.size() - 1));
    std::nth_element(lengths.begin(), lengths.begin() + pos, lengths.end());
    return static_cast<double>(lengths[pos]);
  };
  r_min = percentile(percentile_lo_) * min_scale_;
  r_max = percentile(percentile_hi_) * max_scale_;
  if (r_max < r_min)
    r_max = r_min;
  return r_min > 0.0;
}

template <typename PointNT>
bool
BallPivotingSampler<PointNT>::prepare()
{
  run_->radii.clear();
  run_->scaled = false;
  run_->scale_spread = 0.0;
  run_->overfull = 0;
  run_->warned = false;
  if (!input_) {
    PCL_ERROR("[pcl_consensus::%s::prepare] No input cloud set.\n",
              getClassName().c_str());
    return false;
  }
  const bool explicit_list = !explicit_radii_.empty();
  const bool explicit_range = range_min_ != 0.0 || range_max_ != 0.0;
  if (explicit_list) {
    for (double r : explicit_radii_)
      if (!std::isfinite(r) || r <= 0.0) {
        PCL_ERROR("[pcl_consensus::%s::prepare] Radii must be finite and > 0.\n",
                  getClassName().c_str());
        return false;
      }
  } else if (explicit_range
             && !(std::isfinite(range_min_) && std::isfinite(range_max_)
                  && range_min_ > 0.0 && range_max_ >= range_min_)) {
    PCL_ERROR(
      "[pcl_consensus::%s::prepare] Radius range must satisfy 0 < r_min <= r_max, "
      "got [%g, %g].\n",
      getClassName().c_str(), range_min_, range_max_);
    return false;
  } else if (num_radii_ == 0 || num_radii_ > kMaxNumberOfRadii || k_ == 0
             || !(percentile_lo_ >= 0.0) || !(percentile_hi_ <= 1.0)
             || !(percentile_lo_ <= percentile_hi_) || !(min_scale_ > 0.0)
             || !(max_scale_ > 0.0)) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Need 1 <= N <= %zu, k >= 1, 0 <= lo <= hi "
              "<= 1 and positive scales (got N %zu, k %u).\n",
              getClassName().c_str(), kMaxNumberOfRadii, num_radii_, k_);
    return false;
  }
  if (!(options_.max_normal_angle > 0.0 && options_.max_normal_angle <= M_PI)) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Max normal angle must be in (0, pi].\n",
              getClassName().c_str());
    return false;
  }
  if (!(options_.max_spacing_ratio >= 0.0 && std::isfinite(options_.max_spacing_ratio))) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Max spacing ratio must be finite and >= 0 "
              "(0 = off), got %g.\n",
              getClassName().c_str(), options_.max_spacing_ratio);
    return false;
  }
  std::size_t skipped = 0, out_of_range = 0;
  try {
    buildBallPivotingIndex(*input_, indices_.get(), run_->index, &skipped, &out_of_range,
                           this->prepare_threads_);
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Out of memory building the index.\n",
              getClassName().c_str());
    run_->index = BallPivotingIndex();
    return false;
  }
  if (out_of_range > 0) {
    PCL_ERROR("[pcl_consensus::%s::prepare] %zu indices are outside the input cloud.\n",
              getClassName().c_str(), out_of_range);
    run_->index = BallPivotingIndex();
    return false;
  }
  if (run_->index.empty()) {
    PCL_ERROR(
      "[pcl_consensus::%s::prepare] No point with a finite position and a non-zero "
      "normal.\n",
      getClassName().c_str());
    return false;
  }
  if (skipped > 0)
    PCL_WARN("[pcl_consensus::%s::prepare] %zu points without a finite position and "
             "normal were left out.\n",
             getClassName().c_str(), skipped);
  // Scales: always for local, for automatic only with derived radii (explicit ones are
  // cloud units and stay so).
  const bool want_scale
    = scaling_ == RadiusScaling::local
      || (scaling_ == RadiusScaling::automatic && !(explicit_list || explicit_range));
  try {
    if (options_.max_spacing_ratio > 0.0 || !(explicit_list || explicit_range)
        || want_scale)
      run_->index.computeSpacing(k_, this->prepare_threads_);
    if (want_scale) {
      run_->index.computeScale(this->prepare_threads_);
      run_->scale_spread = scaleSpread(run_->index);
      run_->scaled = run_->index.hasScale()
                     && (scaling_ == RadiusScaling::local
                         || run_->scale_spread > kAutomaticScaleSpread);
    }
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Out of memory.\n", getClassName().c_str());
    run_->index = BallPivotingIndex();
    return false;
  }
  if (explicit_list) {
    run_->radii = explicit_radii_;
    return true;
  }
  double r_min = range_min_, r_max = range_max_;
  bool derived = explicit_range;
  try {
    derived = derived || deriveRadiusRange(run_->index, r_min, r_max, run_->scaled);
  } catch (const std::bad_alloc&) {
    derived = false;
  }
  if (!derived) {
    PCL_ERROR(
      "[pcl_consensus::%s::prepare] Cannot derive radii (too few distinct points, "
      "or out of memory).\n",
      getClassName().c_str());
    return false;
  }
  run_->radii = spreadRadii(r_min, r_max, num_radii_, spacing_);
  // Largest first: vote() dispatches samples in index order and the largest ball is the
  // costliest sample, so starting it first lets the threads finish together.
  std::reverse(run_->radii.begin(), run_->radii.end());
  return true;
}

template <typename PointNT>
void
BallPivotingSampler<PointNT>::generateSample(std::size_t i, Triangles& out) const
{
  generateSample(i, out, nullptr);
}

template <typename PointNT>
void
BallPivotingSampler<PointNT>::generateSample(std::size_t i, Triangles& out,
                                             const RunControl* control) const
{
  out.clear();
  if (i >= run_->radii.size())
    return;
  // Allocates its own working state: concurrent calls only share the read-only index.
  BallPivotingOptions options = options_;
  options.control = control;
  options.scale_with_spacing = run_->scaled;
  BallPivotingStats stats;
  ballPivot(run_->index, std::vector<double>{run_->radii[i]}, options, out, &stats);
  if (stats.overfull == 0)
    return;
  run_->overfull += stats.overfull;
  if (!run_->warned.exchange(true))
    PCL_WARN("[pcl_consensus::%s::generateSample] Radius %g: %zu pivots read more than "
             "%zu points each (the ball is far larger than the spacing of the densest "
             "parts, which makes them slow); getOverfullPivots() counts them.\n",
             getClassName().c_str(), run_->radii[i], stats.overfull,
             BallPivotingStats::kOverfullReads);
}

} // namespace pcl_consensus
