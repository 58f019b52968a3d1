/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/export.h>
#include <pcl_consensus/organized_grid_sampler.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <new>

namespace pcl_consensus {

template <typename PointT>
bool
OrganizedGridSampler<PointT>::prepare()
{
  run_->prepared = false;
  run_->usable = 0;
  run_->core.clear();
  const char* name = "OrganizedGridSampler";
  if (!input_ || input_->empty()) {
    PCL_ERROR("[pcl_consensus::%s::prepare] The input cloud is empty or not set.\n",
              name);
    return false;
  }
  bool settings_ok = !steps_.empty() && !ratios_.empty();
  for (const unsigned s : steps_)
    settings_ok = settings_ok && s >= 1 && s <= 16;
  for (const float t : ratios_)
    settings_ok = settings_ok && std::isfinite(t) && t > 0.0f;
  if (!settings_ok) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Need at least one step in [1, 16] and one "
              "finite depth-jump ratio > 0 (got %zu steps, %zu ratios).\n",
              name, steps_.size(), ratios_.size());
    return false;
  }
  const std::uint64_t pixels = static_cast<std::uint64_t>(width_) * height_;
  if (pixels == 0 || pixels >= detail::OrganizedGridCore::kNone) {
    PCL_ERROR("[pcl_consensus::%s::prepare] No lattice set (or too large): %u x %u; call "
              "setLattice().\n",
              name, width_, height_);
    return false;
  }
  if (pixel_of_point_.size() != input_->size()) {
    PCL_ERROR("[pcl_consensus::%s::prepare] The lattice maps %zu points but the input "
              "cloud has %zu.\n",
              name, pixel_of_point_.size(), input_->size());
    return false;
  }
  if (input_->size() >= detail::OrganizedGridCore::kNone) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Too many points for 32-bit indices.\n", name);
    return false;
  }
  // Duplicates and out-of-range pixels are errors over the whole map, not only the
  // indexed points: the map describes the cloud.
  try {
    std::vector<std::uint32_t> vertex(static_cast<std::size_t>(pixels),
                                      detail::OrganizedGridCore::kNone);
    for (std::size_t i = 0; i < pixel_of_point_.size(); ++i) {
      const std::uint32_t p = pixel_of_point_[i];
      if (p >= pixels) {
        PCL_ERROR("[pcl_consensus::%s::prepare] Point %zu is mapped to pixel %u, outside "
                  "the %u x %u lattice.\n",
                  name, i, p, width_, height_);
        return false;
      }
      if (vertex[p] != detail::OrganizedGridCore::kNone) {
        PCL_ERROR("[pcl_consensus::%s::prepare] Points %u and %zu are both mapped to "
                  "pixel %u.\n",
                  name, vertex[p], i, p);
        return false;
      }
      vertex[p] = static_cast<std::uint32_t>(i);
    }
    // Keep only the indexed, finite points on the lattice.
    std::vector<char> used(input_->size(), indices_ ? 0 : 1);
    if (indices_)
      for (const auto i : *indices_) {
        if (i < 0 || static_cast<std::size_t>(i) >= input_->size()) {
          PCL_ERROR("[pcl_consensus::%s::prepare] Index %d is outside the input cloud.\n",
                    name, static_cast<int>(i));
          return false;
        }
        used[static_cast<std::size_t>(i)] = 1;
      }
    std::vector<Eigen::Vector3f> position(static_cast<std::size_t>(pixels),
                                          Eigen::Vector3f::Zero());
    std::size_t non_finite = 0;
    for (std::size_t i = 0; i < input_->size(); ++i) {
      const std::uint32_t p = pixel_of_point_[i];
      const Eigen::Vector3f x = (*input_)[i].getVector3fMap();
      if (!used[i] || !x.allFinite()) {
        non_finite += used[i] ? 1 : 0;
        vertex[p] = detail::OrganizedGridCore::kNone;
        continue;
      }
      position[p] = x;
      ++run_->usable;
    }
    if (non_finite > 0)
      PCL_WARN("[pcl_consensus::%s::prepare] Skipped %zu points without a finite "
               "position.\n",
               name, non_finite);
    run_->viewpoint
      = has_viewpoint_ ? viewpoint_ : input_->sensor_origin_.template head<3>();
    if (!run_->core.build(width_, height_, std::move(vertex), std::move(position),
                          run_->viewpoint))
      return false;
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::%s::prepare] Out of memory for a %u x %u lattice.\n", name,
              width_, height_);
    run_->core.clear();
    return false;
  }
  run_->prepared = true;
  return true;
}

template <typename PointT>
void
OrganizedGridSampler<PointT>::generateSample(std::size_t i, Triangles& out) const
{
  out.clear();
  if (!run_->prepared || i >= getNumberOfSamples())
    return;
  // Sample order: step-major, then ratio, then the alternate diagonals at the largest
  // ratio; any order gives the same votes.
  const std::size_t per = samplesPerStep(), j = i % per;
  const unsigned step = steps_[i / per];
  if (j < ratios_.size())
    run_->core.generate(step, ratios_[j], false, out);
  else
    run_->core.generate(step, *std::max_element(ratios_.begin(), ratios_.end()), true,
                        out);
}

} // namespace pcl_consensus

#define PCL_INSTANTIATE_OrganizedGridSampler(T)                                          \
  template class PCL_CONSENSUS_EXPORTS pcl_consensus::OrganizedGridSampler<T>;
