/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Seeded generators of oriented test clouds (sphere, torus, open patch, variable
 * density), shared by the test suites. Every generator is deterministic for its seed.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace pcl_consensus {
namespace test {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

inline pcl::PointNormal
makePoint(float x, float y, float z, float nx, float ny, float nz)
{
  pcl::PointNormal p;
  p.x = x;
  p.y = y;
  p.z = z;
  const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
  p.normal_x = nx / len;
  p.normal_y = ny / len;
  p.normal_z = nz / len;
  p.curvature = 0.f;
  return p;
}

/** \brief \a n points evenly spread on a sphere (Fibonacci spiral), outward normals.
 * Spacing ≈ radius·sqrt(4π/n). \a jitter moves each point tangentially by up to
 * jitter·spacing (seeded), then back onto the sphere.
 */
inline Cloud::Ptr
evenSphere(std::size_t n, float radius = 1.f, float jitter = 0.f, std::uint32_t seed = 1)
{
  Cloud::Ptr cloud(new Cloud);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n);
    const double rr = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * static_cast<double>(i);
    double x = rr * std::cos(phi), y = rr * std::sin(phi), zz = z;
    if (jitter > 0.f) {
      x += jitter * spacing * u(rng);
      y += jitter * spacing * u(rng);
      zz += jitter * spacing * u(rng);
      const double l = std::sqrt(x * x + y * y + zz * zz);
      x /= l;
      y /= l;
      zz /= l;
    }
    cloud->push_back(makePoint(static_cast<float>(radius * x),
                               static_cast<float>(radius * y),
                               static_cast<float>(radius * zz), static_cast<float>(x),
                               static_cast<float>(y), static_cast<float>(zz)));
  }
  return cloud;
}

/** \brief Torus with major radius \a R and minor radius \a r sampled on a jittered
 * (nu × nv) parameter grid, outward normals. Spacing ≈ 2πr/nv along the tube.
 */
inline Cloud::Ptr
torus(std::size_t nu, std::size_t nv, float R = 1.f, float r = 0.35f, float jitter = 0.2f,
      std::uint32_t seed = 2)
{
  Cloud::Ptr cloud(new Cloud);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (std::size_t i = 0; i < nu; ++i)
    for (std::size_t j = 0; j < nv; ++j) {
      const double a = 2.0 * M_PI * (static_cast<double>(i) + jitter * u(rng))
                       / static_cast<double>(nu);
      const double b = 2.0 * M_PI * (static_cast<double>(j) + jitter * u(rng))
                       / static_cast<double>(nv);
      const double nx = std::cos(b) * std::cos(a), ny = std::cos(b) * std::sin(a),
                   nz = std::sin(b);
      const double cx = R * std::cos(a), cy = R * std::sin(a);
      cloud->push_back(makePoint(static_cast<float>(cx + r * nx),
                                 static_cast<float>(cy + r * ny),
                                 static_cast<float>(r * nz), static_cast<float>(nx),
                                 static_cast<float>(ny), static_cast<float>(nz)));
    }
  return cloud;
}

/** \brief Open height-field patch z = a·sin(x)·cos(y) over [0, size]², jittered grid of
 * spacing \a spacing, normals up (+z side).
 */
inline Cloud::Ptr
openPatch(float size = 1.f, float spacing = 0.02f, float amplitude = 0.05f,
          float jitter = 0.3f, std::uint32_t seed = 3)
{
  Cloud::Ptr cloud(new Cloud);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const auto n = static_cast<std::size_t>(std::floor(size / spacing)) + 1;
  const double f = 2.0 * M_PI / size;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const double x = spacing * (static_cast<double>(i) + jitter * u(rng));
      const double y = spacing * (static_cast<double>(j) + jitter * u(rng));
      const double z = amplitude * std::sin(f * x) * std::cos(f * y);
      const double dzdx = amplitude * f * std::cos(f * x) * std::cos(f * y);
      const double dzdy = -amplitude * f * std::sin(f * x) * std::sin(f * y);
      cloud->push_back(makePoint(static_cast<float>(x), static_cast<float>(y),
                                 static_cast<float>(z), static_cast<float>(-dzdx),
                                 static_cast<float>(-dzdy), 1.f));
    }
  return cloud;
}

/** \brief A flat strip whose sample spacing grows geometrically from \a fine to
 * 10·fine along x (so density varies 10× in each direction, 100× per area), jittered,
 * normals +z. Columns at x_k, each with points spaced by the local spacing in y over
 * [0, height].
 */
inline Cloud::Ptr
variableDensityStrip(float fine = 0.01f, float length = 1.f, float height = 0.3f,
                     float jitter = 0.25f, std::uint32_t seed = 4)
{
  Cloud::Ptr cloud(new Cloud);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  // s(x) = fine·10^(x/length): 10× coarser at the far end.
  double x = 0.0;
  while (x <= length) {
    const double s = fine * std::pow(10.0, x / length);
    const auto rows = static_cast<std::size_t>(std::floor(height / s)) + 1;
    for (std::size_t j = 0; j < rows; ++j) {
      const double px = x + jitter * s * u(rng);
      const double py = s * (static_cast<double>(j) + jitter * u(rng));
      cloud->push_back(
        makePoint(static_cast<float>(px), static_cast<float>(py), 0.f, 0.f, 0.f, 1.f));
    }
    x += s;
  }
  return cloud;
}

} // namespace test
} // namespace pcl_consensus
