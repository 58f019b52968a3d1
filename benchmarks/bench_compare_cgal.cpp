/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * CGAL's advancing-front surface reconstruction for bench_compare (built only with
 * PCL_CONSENSUS_HAVE_CGAL).
 */
#include "bench_compare_peers.h"

#ifdef PCL_CONSENSUS_HAVE_CGAL
#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <array>
#endif

namespace pcl_consensus {
namespace bench {

#ifdef PCL_CONSENSUS_HAVE_CGAL
bool
haveCgal()
{
  return true;
}

bool
cgalAdvancingFront(const std::vector<Eigen::Vector3f>& points, Triangles& triangles)
{
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::vector<Kernel::Point_3> pts;
  pts.reserve(points.size());
  for (const auto& p : points)
    pts.emplace_back(p.x(), p.y(), p.z());
  // The free function's facets are index triples into the range given, in its order.
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::advancing_front_surface_reconstruction(pts.begin(), pts.end(),
                                               std::back_inserter(facets));
  triangles.clear();
  triangles.reserve(facets.size());
  for (const auto& f : facets)
    triangles.emplace_back(static_cast<VertexIndex>(f[0]), static_cast<VertexIndex>(f[1]),
                           static_cast<VertexIndex>(f[2]));
  return true;
}
#else
bool
haveCgal()
{
  return false;
}

bool
cgalAdvancingFront(const std::vector<Eigen::Vector3f>&, Triangles&)
{
  return false;
}
#endif

} // namespace bench
} // namespace pcl_consensus
