/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "depth_denoise.h"

#include <pcl_consensus/parallel.h>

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
                      std::vector<float>& range)
{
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
  std::vector<float> fitted(n);
  double shift_sum = 0.0, step_sum = 0.0;
  std::size_t moved = 0;
  const int team = threadCount(options.threads, n / 16384);
#pragma omp parallel for num_threads(team) schedule(dynamic, 1024)                      \
  reduction(+ : shift_sum, step_sum, moved)
  for (std::ptrdiff_t si = 0; si < static_cast<std::ptrdiff_t>(n); ++si) {
    const auto i = static_cast<std::size_t>(si);
    const std::uint32_t p = pixel_of_point[i];
    const float rho = range[p];
    fitted[i] = rho;
    if (!(rho > 0.0f))
      continue;
    const float q = k * rho * rho;
    step_sum += q;
    // The window spans two terraces each way on a 45° surface (a terrace is q / (ω ρ)
    // pixels wide there); wide windows are read at a stride (at most 7 × 7 samples).
    const int radius = std::clamp(
      static_cast<int>(std::lround(kTerraces * q / (om * rho))), 2, kMaxRadius);
    const int stride = 1;
    const auto r0 = static_cast<int>(p / w), c0 = static_cast<int>(p % w);
    const float slope = 4.0f * om * rho, base = 2.0f * q;
    // Two weighted plane fits ρ = a + b·dc + c·dr; the second drops residuals > 1.5 q.
    float a = rho, b = 0.0f, c = 0.0f;
    bool ok = false;
    for (int pass = 0; pass < 2; ++pass) {
      // Sums in float about the centre pixel (offsets ≤ 6, ranges relative to rho:
      // well within float precision); the 3 × 3 normal equations by Cramer's rule.
      float s0 = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, t0 = 0, tx = 0, ty = 0;
      int count = 0;
      bool dropped = false;
      for (int dr = -radius; dr <= radius; dr += stride) {
        const int r = r0 + dr;
        if (r < 0 || r >= static_cast<int>(h))
          continue;
        const float* row = range.data() + static_cast<std::size_t>(r) * w;
        const auto y = static_cast<float>(dr);
        for (int dc = -radius; dc <= radius; dc += stride) {
          const int cc = c0 + dc;
          if (cc < 0 || cc >= static_cast<int>(w))
            continue;
          const float v = row[cc];
          if (!(v > 0.0f))
            continue;
          const float d = v - rho;
          const auto x = static_cast<float>(dc);
          if (std::abs(d) > base + slope * (std::abs(x) + std::abs(y)))
            continue;
          if (pass == 1 && std::abs(d - (a - rho + b * x + c * y)) > 1.5f * q) {
            dropped = true;
            continue;
          }
          s0 += 1.0f;
          sx += x;
          sy += y;
          sxx += x * x;
          sxy += x * y;
          syy += y * y;
          t0 += d;
          tx += x * d;
          ty += y * d;
          ++count;
        }
      }
      if (count < 6 || (pass == 1 && !dropped))
        break; // too few, or the refit would be the fit
      const float m00 = sxx * syy - sxy * sxy, m01 = sxy * sy - sx * syy,
                  m02 = sx * sxy - sxx * sy;
      const float det = s0 * m00 + sx * m01 + sy * m02;
      if (!(std::abs(det) > 1e-6f * s0 * s0 * s0))
        break;
      const float inv = 1.0f / det;
      const float a0 = (t0 * m00 + tx * m01 + ty * m02) * inv;
      const float b0 = (s0 * (tx * syy - sxy * ty) - sx * (t0 * syy - sy * ty)
                        + sy * (t0 * sxy - sy * tx))
                       * inv;
      const float c0f = (s0 * (sxx * ty - tx * sxy) - sx * (sx * ty - tx * sy)
                         + t0 * (sx * sxy - sxx * sy))
                        * inv;
      if (!std::isfinite(a0) || !std::isfinite(b0) || !std::isfinite(c0f))
        break;
      a = rho + a0;
      b = b0;
      c = c0f;
      ok = true;
    }
    if (!ok)
      continue;
    const float next = std::clamp(a, rho - q, rho + q);
    fitted[i] = next;
    if (next != rho) {
      ++moved;
      shift_sum += std::abs(next - rho);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const float rho = range[pixel_of_point[i]];
    if (!(rho > 0.0f) || fitted[i] == rho)
      continue;
    const Eigen::Vector3f x = cloud[i].getVector3fMap();
    cloud[i].getVector3fMap() = viewpoint + (x - viewpoint) * (fitted[i] / rho);
  }
  stats.moved = moved;
  stats.mean_shift = moved > 0 ? shift_sum / static_cast<double>(moved) : 0.0;
  stats.mean_step = n > 0 ? step_sum / static_cast<double>(n) : 0.0;
  return true;
}

} // namespace pcl_consensus
