/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Generated closed meshes whose truth is known (sphere, torus) and holes punched into
 * them: shared by test_hole_filler and bench_hole_filling.
 */
#pragma once

#include <pcl_consensus/triangle.h>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

namespace pcl_consensus {
namespace test {

struct GeneratedMesh
{
  std::vector<Eigen::Vector3f> positions;
  Triangles faces;
};

/** Icosahedron subdivided \a levels times, projected on the sphere of \a radius about
 * the origin, faces oriented outward; vertices jittered tangentially by \a jitter times
 * the edge length (seeded) so that the mesh is not regular. */
inline GeneratedMesh
icosphere(int levels, float radius = 1.f, float jitter = 0.f, std::uint32_t seed = 1)
{
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v
    = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
       {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
    {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : v)
    p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      const auto it = mid.find(key);
      if (it != mid.end())
        return it->second;
      v.push_back((v[a] + v[b]).normalized());
      return mid[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    for (const auto& tri : f) {
      const std::uint32_t a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                          c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    f.swap(next);
  }
  const double edge = 1.1 / std::pow(2.0, levels); // about the edge on the unit sphere
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GeneratedMesh m;
  for (auto& p : v) {
    Eigen::Vector3d q = p + jitter * edge * Eigen::Vector3d(u(rng), u(rng), u(rng));
    m.positions.push_back((radius * q.normalized()).cast<float>());
  }
  for (const auto& tri : f)
    m.faces.emplace_back(tri[0], tri[1], tri[2]);
  return m;
}

/** Torus of major radius \a R and minor \a r about the z axis: an nu × nv grid, each
 * quad split into two triangles, oriented outward. */
inline GeneratedMesh
torusMesh(int nu, int nv, float R = 1.f, float r = 0.35f)
{
  GeneratedMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2.0 * M_PI * i / nu, b = 2.0 * M_PI * j / nv;
      m.positions.emplace_back(static_cast<float>((R + r * std::cos(b)) * std::cos(a)),
                               static_cast<float>((R + r * std::cos(b)) * std::sin(a)),
                               static_cast<float>(r * std::sin(b)));
    }
  const auto id = [nu, nv](int i, int j) {
    return static_cast<std::uint32_t>(((i + nu) % nu) * nv + (j + nv) % nv);
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.faces.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.faces.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

/** Removes the faces with a vertex within \a radius of \a centre (a hole); the
 * positions stay. Returns the faces removed. */
inline std::size_t
punchHole(GeneratedMesh& m, const Eigen::Vector3f& centre, float radius)
{
  Triangles kept;
  for (const Triangle& t : m.faces) {
    bool inside = false;
    for (int i = 0; i < 3; ++i)
      inside |= (m.positions[t.v[i]] - centre).norm() < radius;
    if (!inside)
      kept.push_back(t);
  }
  const std::size_t removed = m.faces.size() - kept.size();
  m.faces.swap(kept);
  return removed;
}

/** Distance of \a p to the sphere of \a radius about the origin. */
inline double
sphereDistance(const Eigen::Vector3f& p, double radius)
{
  return std::abs(p.cast<double>().norm() - radius);
}

/** Distance of \a p to the torus (R, r) about the z axis. */
inline double
torusDistance(const Eigen::Vector3f& p, double R, double r)
{
  const double rho = std::hypot(static_cast<double>(p.x()), static_cast<double>(p.y()));
  return std::abs(std::hypot(rho - R, static_cast<double>(p.z())) - r);
}

/** Mean length of the faces' edges. */
inline double
meanEdge(const std::vector<Eigen::Vector3f>& positions, const Triangles& faces)
{
  double sum = 0.0;
  for (const Triangle& t : faces)
    for (int i = 0; i < 3; ++i)
      sum += (positions[t.v[i]] - positions[t.v[(i + 1) % 3]]).norm();
  return faces.empty() ? 0.0 : sum / (3.0 * faces.size());
}

} // namespace test
} // namespace pcl_consensus
