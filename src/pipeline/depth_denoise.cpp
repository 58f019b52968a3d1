/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "depth_denoise.h"

#include <pcl_consensus/parallel.h>

#include <Eigen/Dense>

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
    // pixels wide there); wide windows are read at a stride (at most 9 × 9 samples).
    const int radius
      = std::clamp(static_cast<int>(std::lround(kTerraces * q / (om * rho))), 2, kMaxRadius);
    const int stride = std::max(1, radius / 4);
    const auto r0 = static_cast<int>(p / w), c0 = static_cast<int>(p % w);
    const float slope = 4.0f * om * rho, base = 2.0f * q;
    // Two weighted plane fits ρ = a + b·dc + c·dr; the second drops residuals > 1.5 q.
    float a = rho, b = 0.0f, c = 0.0f;
    bool ok = false;
    for (int pass = 0; pass < 2; ++pass) {
      double s[6] = {0, 0, 0, 0, 0, 0}; // Σ1, Σx, Σy, Σxx, Σxy, Σyy
      double t[3] = {0, 0, 0};          // Σρ', Σxρ', Σyρ' (ρ' = ρ − rho)
      int count = 0;
      for (int dr = -radius; dr <= radius; dr += stride) {
        const int r = r0 + dr;
        if (r < 0 || r >= static_cast<int>(h))
          continue;
        const float* row = range.data() + static_cast<std::size_t>(r) * w;
        for (int dc = -radius; dc <= radius; dc += stride) {
          const int cc = c0 + dc;
          if (cc < 0 || cc >= static_cast<int>(w))
            continue;
          const float v = row[cc];
          if (!(v > 0.0f))
            continue;
          const float d = v - rho;
          const float dist = static_cast<float>(std::abs(dr) + std::abs(dc));
          if (std::abs(d) > base + slope * dist)
            continue;
          if (pass == 1 && std::abs(d - (a - rho + b * dc + c * dr)) > 1.5f * q)
            continue;
          const double x = dc, y = dr;
          s[0] += 1;
          s[1] += x;
          s[2] += y;
          s[3] += x * x;
          s[4] += x * y;
          s[5] += y * y;
          t[0] += d;
          t[1] += x * d;
          t[2] += y * d;
          ++count;
        }
      }
      if (count < 6)
        break;
      Eigen::Matrix3d m;
      m << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
      const Eigen::Vector3d rhs(t[0], t[1], t[2]);
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(m);
      if (ldlt.info() != Eigen::Success || !(std::abs(m.determinant()) > 1e-9))
        break;
      const Eigen::Vector3d sol = ldlt.solve(rhs);
      if (!sol.allFinite())
        break;
      a = rho + static_cast<float>(sol[0]);
      b = static_cast<float>(sol[1]);
      c = static_cast<float>(sol[2]);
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
