/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Generator of clouds whose density varies strongly, for the ball-pivoting benchmarks
 * (issue 19) and example_generate_variable_density_cloud. Header-only, no library
 * dependency beyond PCL's point types, so benchmarks and tests include it directly.
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <random>

namespace pcl_consensus {
namespace examples {

/** \brief How the points of variableDensityCloud() are spread over the surface. */
enum class DensityLayout
{
  even,      ///< one jittered grid over the whole patch: the reference
  regions,   ///< left half 100× denser per area than the right half (spacing 10:1)
  scan_lines ///< lines 8 spacings apart, points dense along them (like a line scanner)
};

/** \brief About \a n points on the open height field z = 0.05·sin(2πx)·cos(2πy) over the
 * unit square, laid out by \a layout, with oriented (+z side) analytic normals.
 *
 * Grids are jittered by ±0.15 of their spacing in the plane; \a noise moves each point
 * along its normal by a uniform ±noise·(local spacing). Deterministic for a seed (the
 * sequence of std::mt19937 is fixed by the standard; the uniform values are built from
 * its raw output, not from a library distribution). O(n).
 */
inline pcl::PointCloud<pcl::PointNormal>
variableDensityCloud(std::size_t n, DensityLayout layout, double noise = 0.0,
                     std::uint32_t seed = 19)
{
  pcl::PointCloud<pcl::PointNormal> cloud;
  std::mt19937 rng(seed);
  auto unit
    = [&rng]() { return (static_cast<double>(rng()) + 0.5) / 4294967296.0 - 0.5; };
  const double f = 2.0 * M_PI, amplitude = 0.05;
  auto emit = [&](double x, double y, double spacing) {
    const double dzdx = amplitude * f * std::cos(f * x) * std::cos(f * y);
    const double dzdy = -amplitude * f * std::sin(f * x) * std::sin(f * y);
    const double len = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0);
    const double nx = -dzdx / len, ny = -dzdy / len, nz = 1.0 / len;
    const double h = noise * spacing * 2.0 * unit();
    pcl::PointNormal p;
    p.x = static_cast<float>(x + h * nx);
    p.y = static_cast<float>(y + h * ny);
    p.z = static_cast<float>(amplitude * std::sin(f * x) * std::cos(f * y) + h * nz);
    p.normal_x = static_cast<float>(nx);
    p.normal_y = static_cast<float>(ny);
    p.normal_z = static_cast<float>(nz);
    p.curvature = 0.f;
    cloud.push_back(p);
  };
  // Jittered grid of spacing sx × sy over [x0, x1) × [0, 1).
  auto grid = [&](double x0, double x1, double sx, double sy, double jitter_x,
                  double jitter_y) {
    const auto cols = static_cast<std::size_t>(std::ceil((x1 - x0) / sx));
    const auto rows = static_cast<std::size_t>(std::ceil(1.0 / sy));
    for (std::size_t i = 0; i < cols; ++i)
      for (std::size_t j = 0; j < rows; ++j)
        emit(x0 + sx * (static_cast<double>(i) + 0.5 + jitter_x * unit()),
             sy * (static_cast<double>(j) + 0.5 + jitter_y * unit()), std::min(sx, sy));
  };
  const double nd = static_cast<double>(n > 0 ? n : 1);
  switch (layout) {
    case DensityLayout::even: {
      const double s = std::sqrt(1.0 / nd);
      grid(0.0, 1.0, s, s, 0.3, 0.3);
      break;
    }
    case DensityLayout::regions: {
      // 100 : 1 points per area between the halves, n in total.
      const double dense = nd * 100.0 / 101.0, sparse = nd / 101.0;
      const double sd = std::sqrt(0.5 / dense), ss = std::sqrt(0.5 / sparse);
      grid(0.0, 0.5, sd, sd, 0.3, 0.3);
      grid(0.5, 1.0, ss, ss, 0.3, 0.3);
      break;
    }
    case DensityLayout::scan_lines: {
      // Along-line spacing s, lines 8 s apart: n = (1/s)·(1/(8 s)).
      const double s = std::sqrt(1.0 / (8.0 * nd));
      grid(0.0, 1.0, s, 8.0 * s, 0.3, 0.05);
      break;
    }
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
  return cloud;
}

} // namespace examples
} // namespace pcl_consensus
