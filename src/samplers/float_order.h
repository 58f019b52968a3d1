/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/* Float 3-vector reductions in one fixed order, x + (y + z), on every platform
 * (docs/platforms.md). Eigen sums a Vector3f's dot product or squaredNorm in that order
 * on x86-64 (no 2-float packet there) but as (x + y) + z with NEON (its 2-float half
 * packet), and the last bit decides rare comparisons of the samplers. Internal: not part
 * of the API.
 */

#include <Eigen/Core>

#include <cmath>

namespace pcl_consensus {
namespace detail {

/** a · b as Eigen computes it on x86-64: a0 b0 + (a1 b1 + a2 b2). */
inline float
dot3f(const Eigen::Vector3f& a, const Eigen::Vector3f& b)
{
  return a.x() * b.x() + (a.y() * b.y() + a.z() * b.z());
}

/** |a| as Eigen computes it on x86-64: sqrt(a0² + (a1² + a2²)). */
inline float
norm3f(const Eigen::Vector3f& a)
{
  return std::sqrt(dot3f(a, a));
}

} // namespace detail
} // namespace pcl_consensus
