/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The peer meshers of bench_compare, each behind a plain function so that Open3D's and
 * CGAL's headers stay in their own translation units (they are optional, heavy, and must
 * never leak into the library or the default build).
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <Eigen/Core>

#include <vector>

namespace pcl_consensus {
namespace bench {

/** Open3D's TriangleMesh::CreateFromPointCloudBallPivoting with \a radii on the points
 * and normals (Open3D keeps the input points as its vertices, in order, so its triangles
 * index the cloud directly). Returns false when Open3D is not built in. */
bool open3dBallPivoting(const std::vector<Eigen::Vector3f>& points,
                        const std::vector<Eigen::Vector3f>& normals,
                        const std::vector<double>& radii, Triangles& triangles);

/** CGAL::advancing_front_surface_reconstruction with its defaults (radius_ratio_bound 5,
 * beta 0.52); facets index \a points. Returns false when CGAL is not built in. */
bool cgalAdvancingFront(const std::vector<Eigen::Vector3f>& points, Triangles& triangles);

/** Whether the peer is compiled in (PCL_CONSENSUS_BENCH_PEERS and the package found). */
bool haveOpen3d();
bool haveCgal();

} // namespace bench
} // namespace pcl_consensus
