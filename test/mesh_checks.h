/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Independent mesh checks for tests: topology and ball-pivoting geometry, written without
 * any library code (std::map and PCL's FLANN kd-tree only), so they can judge it.
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>

#include <Eigen/Dense>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <utility>
#include <vector>

namespace pcl_consensus {
namespace test {

struct TopologyCounts
{
  std::size_t faces = 0;
  std::size_t degenerate_faces = 0;
  std::size_t same_direction_pairs = 0; ///< directed half-edges used by > 1 face
  std::size_t nonmanifold_edges = 0;    ///< undirected edges with > 2 faces
  std::size_t boundary_edges = 0;
  std::size_t edges = 0;
  std::size_t nonmanifold_vertices = 0; ///< faces around the vertex form > 1 fan
  std::size_t vertices_used = 0;
  long euler = 0;
};

inline TopologyCounts
countTopology(const Triangles& tris)
{
  TopologyCounts c;
  c.faces = tris.size();
  std::map<std::pair<VertexIndex, VertexIndex>, int> directed, undirected;
  std::map<VertexIndex, std::vector<std::size_t>> incident;
  for (std::size_t f = 0; f < tris.size(); ++f) {
    const Triangle& t = tris[f];
    if (t.isDegenerate()) {
      ++c.degenerate_faces;
      continue;
    }
    for (int e = 0; e < 3; ++e) {
      const VertexIndex a = t[e], b = t[(e + 1) % 3];
      ++directed[{a, b}];
      ++undirected[{std::min(a, b), std::max(a, b)}];
      incident[a].push_back(f);
    }
  }
  for (const auto& d : directed)
    c.same_direction_pairs += d.second > 1;
  for (const auto& u : undirected) {
    c.boundary_edges += u.second == 1;
    c.nonmanifold_edges += u.second > 2;
  }
  c.edges = undirected.size();
  c.vertices_used = incident.size();
  // Fans: union the faces around v that share an edge (v, w).
  for (const auto& vi : incident) {
    const VertexIndex v = vi.first;
    const std::vector<std::size_t>& fs = vi.second;
    std::vector<std::size_t> parent(fs.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](std::size_t x) {
      while (parent[x] != x)
        x = parent[x] = parent[parent[x]];
      return x;
    };
    std::map<VertexIndex, std::size_t> first_face_with;
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const VertexIndex w = tris[fs[i]][k];
        if (w == v)
          continue;
        auto it = first_face_with.find(w);
        if (it == first_face_with.end())
          first_face_with[w] = i;
        else
          parent[find(i)] = find(it->second);
      }
    std::set<std::size_t> roots;
    for (std::size_t i = 0; i < fs.size(); ++i)
      roots.insert(find(i));
    c.nonmanifold_vertices += roots.size() > 1;
  }
  c.euler = static_cast<long>(c.vertices_used) - static_cast<long>(c.edges)
            + static_cast<long>(c.faces);
  return c;
}

/** Fraction of faces whose normal agrees with the sum of their vertex normals (as
 * meshcheck.py computes it). */
template <typename PointNT>
double
normalAgreement(const pcl::PointCloud<PointNT>& cloud, const Triangles& tris)
{
  if (tris.empty())
    return 1.0;
  std::size_t agree = 0;
  for (const Triangle& t : tris) {
    const Eigen::Vector3d a = cloud[t[0]].getVector3fMap().template cast<double>();
    const Eigen::Vector3d b = cloud[t[1]].getVector3fMap().template cast<double>();
    const Eigen::Vector3d c = cloud[t[2]].getVector3fMap().template cast<double>();
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      n += cloud[t[k]].getNormalVector3fMap().template cast<double>();
    agree += (b - a).cross(c - a).dot(n) > 0.0;
  }
  return static_cast<double>(agree) / static_cast<double>(tris.size());
}

struct BallCounts
{
  std::size_t circumradius_too_big = 0; ///< no radius of the run is ≥ the circumradius
  std::size_t ball_not_empty = 0;       ///< no usable radius has an empty front-side ball
};

/** For every triangle: some radius r of \a radii has r ≥ its circumradius and the r-ball
 * through its vertices, centred on the side its normal points to, holds no other point of
 * \a cloud deeper than r·tolerance (brute force through a FLANN kd-tree).
 */
template <typename PointNT>
BallCounts
checkBalls(const typename pcl::PointCloud<PointNT>::ConstPtr& cloud,
           const Triangles& tris, const std::vector<double>& radii,
           double tolerance = 1e-4)
{
  BallCounts counts;
  pcl::KdTreeFLANN<PointNT> tree;
  tree.setInputCloud(cloud);
  pcl::Indices found;
  std::vector<float> d2;
  for (const Triangle& t : tris) {
    const Eigen::Vector3d a = (*cloud)[t[0]].getVector3fMap().template cast<double>();
    const Eigen::Vector3d b = (*cloud)[t[1]].getVector3fMap().template cast<double>();
    const Eigen::Vector3d c = (*cloud)[t[2]].getVector3fMap().template cast<double>();
    const Eigen::Vector3d ab = b - a, ac = c - a, n = ab.cross(ac);
    const Eigen::Vector3d cc
      = a
        + (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n))
            / (2.0 * n.squaredNorm());
    const double R2 = (cc - a).squaredNorm();
    bool fits = false, empty = false;
    for (double r : radii) {
      if (R2 > r * r * (1.0 + 1e-6))
        continue;
      fits = true;
      const Eigen::Vector3d center
        = cc + std::sqrt(std::max(0.0, r * r - R2)) * n.normalized();
      PointNT q;
      q.x = static_cast<float>(center.x());
      q.y = static_cast<float>(center.y());
      q.z = static_cast<float>(center.z());
      tree.radiusSearch(q, r * (1.0 - tolerance), found, d2);
      bool ok = true;
      for (auto idx : found)
        ok = ok && t.contains(static_cast<VertexIndex>(idx));
      if (ok) {
        empty = true;
        break;
      }
    }
    counts.circumradius_too_big += !fits;
    counts.ball_not_empty += fits && !empty;
  }
  return counts;
}

/** \brief Faces of the largest edge-connected component of \a tris (union-find over
 * shared undirected edges). */
inline std::size_t
largestComponentFaces(const Triangles& tris)
{
  std::vector<std::size_t> parent(tris.size());
  for (std::size_t i = 0; i < parent.size(); ++i)
    parent[i] = i;
  const auto find = [&parent](std::size_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<std::pair<VertexIndex, VertexIndex>, std::size_t> first_face;
  for (std::size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const VertexIndex a = tris[f].v[k], b = tris[f].v[(k + 1) % 3];
      const auto it
        = first_face.emplace(std::make_pair(std::min(a, b), std::max(a, b)), f);
      if (!it.second)
        parent[find(f)] = find(it.first->second);
    }
  std::map<std::size_t, std::size_t> size;
  std::size_t best = 0;
  for (std::size_t f = 0; f < tris.size(); ++f)
    best = std::max(best, ++size[find(f)]);
  return best;
}

} // namespace test
} // namespace pcl_consensus
