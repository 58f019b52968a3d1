/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include <pcl_consensus/face_values.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_consensus {

std::vector<float>
computeFaceValues(FaceValue by, const pcl::PointCloud<pcl::PointNormal>& cloud,
                  const Triangles& triangles, const std::vector<float>& scores,
                  const std::vector<std::uint32_t>& origins, std::size_t cells)
{
  std::vector<float> v(triangles.size(), 0.f);
  if (by == FaceValue::Cell) {
    for (std::size_t f = 0; f < triangles.size() && f < origins.size(); ++f)
      v[f] = origins[f] < cells
               ? static_cast<float>(std::fmod(0.618033988749895 * origins[f], 1.0))
               : std::numeric_limits<float>::quiet_NaN();
  } else if (by == FaceValue::Score) {
    float max_score = 0.f;
    for (float s : scores)
      max_score = std::max(max_score, s);
    for (std::size_t f = 0; f < triangles.size() && f < scores.size(); ++f)
      v[f] = max_score > 0.f ? scores[f] / max_score : 0.f;
  } else
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      const auto p = [&](int i) {
        return cloud[triangles[f].v[i]].getVector3fMap().cast<double>().eval();
      };
      v[f] = static_cast<float>(geometry::radiusRatio(p(0), p(1), p(2)));
    }
  return v;
}

} // namespace pcl_consensus
