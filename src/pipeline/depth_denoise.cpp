/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "depth_denoise.h"

#include "core/parallel.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pcl_consensus {

namespace {

constexpr float kTerraces = 1.0f; ///< window half-width in 45° terraces
constexpr int kMaxRadius = 6;     ///< pixels

/** Median angle between the unit rays of row and column neighbours (strided sample). */
double
pixelAngle(const std::vector<float>& range,
           const pcl::PointCloud<pcl::PointNormal>& cloud, const PointLattice& lattice,
           const Eigen::Vector3f& viewpoint)
{
  const std::uint32_t w = lattice.width, h = lattice.height;
  std::vector<float> chords;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const std::size_t stride = std::max<std::size_t>(1, pixels / 20000) | 1u;
  for (std::size_t p = 0; p < pixels; p += stride) {
    const std::uint32_t i = lattice.point_of_pixel[p];
    if (i == PointLattice::kNone || !(range[p] > 0.0f))
      continue;
    const Eigen::Vector3f u = (cloud[i].getVector3fMap() - viewpoint) / range[p];
    for (const std::size_t q : {p + 1, p + w}) {
      if ((q == p + 1 && (p + 1) % w == 0) || q >= pixels)
        continue;
      const std::uint32_t j = lattice.point_of_pixel[q];
      if (j == PointLattice::kNone || !(range[q] > 0.0f))
        continue;
      chords.push_back(((cloud[j].getVector3fMap() - viewpoint) / range[q] - u).norm());
    }
  }
  if (chords.empty())
    return 0.0;
  const auto mid = chords.begin() + static_cast<std::ptrdiff_t>(chords.size() / 2);
  std::nth_element(chords.begin(), mid, chords.end());
  return *mid;
}

} // namespace

bool
denoiseDepthAlongRays(pcl::PointCloud<pcl::PointNormal>& cloud,
                      const PointLattice& lattice,
                      const std::vector<std::uint32_t>& pixel_of_point,
                      const Eigen::Vector3f& viewpoint,
                      const DepthDenoiseOptions& options, DepthDenoiseStats& stats,
                      DepthDenoiseScratch& scratch)
{
  std::vector<float>& range = scratch.range;
  stats = DepthDenoiseStats();
  const std::uint32_t w = lattice.width, h = lattice.height;
  const std::size_t pixels = static_cast<std::size_t>(w) * h;
  const std::size_t n = cloud.size();
  range.assign(pixels, 0.0f);
  for (std::size_t i = 0; i < n; ++i)
    range[pixel_of_point[i]] = (cloud[i].getVector3fMap() - viewpoint).norm();
  const double omega = pixelAngle(range, cloud, lattice, viewpoint);
  stats.pixel_angle = omega;
  if (!(omega > 0.0) || !(options.depth_step > 0.0))
    return false;
  const auto k = static_cast<float>(options.depth_step);
  const auto om = static_cast<float>(omega);
  // Separable: a robust line fit along each row, then one along each column of the
  // row-fitted ranges (exact for a plane, as the 2-D fit; 4R + 2 reads per pixel
  // instead of (2R + 1)²). Pixel order, so the result does not depend on the threads.
  std::vector<float>& across = scratch.across;
  across.assign(pixels, 0.0f);
  const int team = threadCount(options.threads, n / 16384);
  const auto pass = [&](const float* in, float* out, bool rows) {
    const std::size_t lines = rows ? h : w, length = rows ? w : h;
    const std::size_t step = rows ? 1 : w;
#pragma omp parallel for num_threads(team) schedule(dynamic, 8)
    for (std::ptrdiff_t sl = 0; sl < static_cast<std::ptrdiff_t>(lines); ++sl) {
      const auto l = static_cast<std::size_t>(sl);
      const float* line = in + (rows ? l * w : l);
      float* dst = out + (rows ? l * w : l);
      for (std::size_t j = 0; j < length; ++j) {
        const float rho = line[j * step];
        dst[j * step] = rho;
        if (!(rho > 0.0f))
          continue;
        const float q = k * rho * rho;
        // The window spans a terrace each way on a 45° surface (a terrace is q / (ω ρ)
        // pixels wide there).
        const int radius = std::clamp(
          static_cast<int>(std::lround(kTerraces * q / (om * rho))), 2, kMaxRadius);
        const float slope = 4.0f * om * rho, base = 2.0f * q;
        const int lo = -std::min<int>(radius, static_cast<int>(j));
        const int hi = std::min<int>(radius, static_cast<int>(length - 1 - j));
        float a = 0.0f, b = 0.0f;
        bool ok = false;
        for (int fit = 0; fit < 2; ++fit) {
          float s0 = 0, sx = 0, sxx = 0, t0 = 0, tx = 0;
          bool dropped = false;
          for (int o = lo; o <= hi; ++o) {
            const float v = line[(static_cast<std::ptrdiff_t>(j) + o)
                                 * static_cast<std::ptrdiff_t>(step)];
            if (!(v > 0.0f))
              continue;
            const float d = v - rho, x = static_cast<float>(o);
            if (std::abs(d) > base + slope * std::abs(x))
              continue;
            if (fit == 1 && std::abs(d - a - b * x) > 1.5f * q) {
              dropped = true;
              continue;
            }
            s0 += 1.0f;
            sx += x;
            sxx += x * x;
            t0 += d;
            tx += x * d;
          }
          if (s0 < 3.0f || (fit == 1 && !dropped))
            break; // too few, or the refit would be the fit
          const float det = s0 * sxx - sx * sx;
          if (!(det > 1e-6f * s0 * s0))
            break;
          a = (t0 * sxx - sx * tx) / det;
          b = (s0 * tx - sx * t0) / det;
          ok = true;
        }
        if (ok && std::isfinite(a))
          dst[j * step] = rho + a;
      }
    }
  };
  pass(range.data(), across.data(), true);
  std::vector<float>& fitted = scratch.fitted;
  fitted.assign(pixels, 0.0f);
  pass(across.data(), fitted.data(), false);
  double shift_sum = 0.0, step_sum = 0.0;
  std::size_t moved = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t p = pixel_of_point[i];
    const float rho = range[p];
    if (!(rho > 0.0f))
      continue;
    const float q = k * rho * rho;
    step_sum += q;
    const float next = std::clamp(fitted[p], rho - q, rho + q);
    if (next == rho)
      continue;
    ++moved;
    shift_sum += std::abs(next - rho);
    const Eigen::Vector3f x = cloud[i].getVector3fMap();
    cloud[i].getVector3fMap() = viewpoint + (x - viewpoint) * (next / rho);
  }
  stats.moved = moved;
  stats.mean_shift = moved > 0 ? shift_sum / static_cast<double>(moved) : 0.0;
  stats.mean_step = n > 0 ? step_sum / static_cast<double>(n) : 0.0;
  return true;
}

} // namespace pcl_consensus
