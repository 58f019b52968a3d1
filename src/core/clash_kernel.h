/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "core/geometry.h"

#include <Eigen/Core>

namespace pcl_consensus {
namespace geometry {
namespace detail {

/** \brief One triangle of a pair test, in the form geometry::classifyClash() reads it.
 *
 * Internal (src/core): the clash filter fills it from what it already holds per triangle
 * (float positions and box, the box's double extent) instead of letting every pair test
 * convert, validate and measure both triangles again. The values must be exactly those
 * classifyClash() would compute: p[i] the double of vertex t[i], lo/hi the componentwise
 * min/max of p (exact), extent = (hi − lo).maxCoeff().
 */
struct ClashOperand
{
  Triangle t;             ///< as given: its rotation picks the reference vertices
  Eigen::Vector3d p[3];   ///< positions of t[0], t[1], t[2]
  Eigen::Vector3d lo, hi; ///< box corners
  double extent = 0.0;    ///< longest box side
};

/** \brief tan(min(fold + τ, π/2 − 1e-12)) for the fold angle clamped to [0, π/2]: the
 * constant of the shared-vertex and shared-edge tests (one std::tan per filter instead
 * of a per-thread cache lookup per pair). */
double foldTangent(double fold_angle);

/** \brief classifyClash() of two index-non-degenerate triangles with finite positions,
 * \a a before \a b by canonical key (b.t.canonical() < a.t.canonical() is false), and
 * \a tan_fold = foldTangent(fold angle). \a boxes_near:
 * the caller has established that the boxes are not apart by more than τ (then the
 * box rejection of the no-shared-vertex test is skipped; it would pass). Same arithmetic,
 * same result, bit for bit. */
ClashType classifyOrdered(const ClashOperand& a, const ClashOperand& b, bool boxes_near,
                          double tan_fold);

} // namespace detail
} // namespace geometry
} // namespace pcl_consensus
