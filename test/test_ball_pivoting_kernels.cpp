/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/ball_pivoting_kernels.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

namespace {

using namespace pcl_consensus::detail;

bool
sameBits(double a, double b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/** A pivot frame like Pivoter::pivot() builds: edge a->b, ball radius r, centre circle
 * of radius rho (≤ r) about the edge midpoint. */
BpaPivotFrame
makeFrame(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& up,
          double r, double rho)
{
  BpaPivotFrame f;
  const Eigen::Vector3d m = 0.5 * (a + b);
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d u = (up - up.dot(axis) * axis).normalized();
  const Eigen::Vector3d w = axis.cross(u);
  for (int i = 0; i < 3; ++i) {
    f.m[i] = m[i];
    f.axis[i] = axis[i];
    f.u[i] = u[i];
    f.w[i] = w[i];
  }
  f.r2 = r * r;
  f.rho2 = rho * rho;
  return f;
}

/** Random points around the frame, from float coordinates (as the index holds them),
 * with adversarial members: duplicates, points at m and on the edge's line (dq2 = 0),
 * points at distance r along the axis (rq2 = 0), points on the start ball's sphere
 * (hits at angle 0, half of them wrapped from just below a full turn). */
void
fillPoints(std::mt19937& rng, const BpaPivotFrame& f, double r, std::size_t n,
           BpaPoints& p)
{
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9);
  const double rho = std::sqrt(f.rho2);
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double x = f.m[0] + 2.0 * r * unit(rng), y = f.m[1] + 2.0 * r * unit(rng),
           z = f.m[2] + 2.0 * r * unit(rng);
    const int what = kind(rng);
    if (what == 0 && i > 0) { // duplicate of the previous point
      x = p.x[i - 1];
      y = p.y[i - 1];
      z = p.z[i - 1];
    } else if (what == 1) { // the edge midpoint itself
      x = f.m[0];
      y = f.m[1];
      z = f.m[2];
    } else if (what == 2) { // on the edge's line, at distance r along the axis or less
      const double t = (kind(rng) % 2 ? 1.0 : unit(rng)) * r;
      x = f.m[0] + t * f.axis[0];
      y = f.m[1] + t * f.axis[1];
      z = f.m[2] + t * f.axis[2];
    } else if (what == 3) { // on the start ball's sphere: touched at the start
      Eigen::Vector3d d(unit(rng), unit(rng), unit(rng));
      d = r * d.normalized();
      x = f.m[0] + rho * f.u[0] + d[0];
      y = f.m[1] + rho * f.u[1] + d[1];
      z = f.m[2] + rho * f.u[2] + d[2];
    }
    // Through float, as the index stores the points.
    p.x[i] = static_cast<float>(x);
    p.y[i] = static_cast<float>(y);
    p.z[i] = static_cast<float>(z);
    p.k[i] = static_cast<std::uint32_t>(i * 3 + 1);
  }
}

TEST(BallPivotingKernels, EigenDotOrderIsTheKernelOrder)
{
  // The scalar kernels spell out the order in which Eigen sums a 3-vector dot product
  // of doubles (what the pivot computed before them): (x0 y0 + x1 y1) + x2 y2.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::size_t other_order_differs = 0;
  for (int i = 0; i < 100000; ++i) {
    const Eigen::Vector3d a(unit(rng), unit(rng), unit(rng)),
      b(unit(rng), unit(rng), unit(rng));
    const double kernel = (a[0] * b[0] + a[1] * b[1]) + a[2] * b[2];
    ASSERT_TRUE(sameBits(a.dot(b), kernel)) << i;
    const Eigen::Vector3d d = a - b;
    ASSERT_TRUE(sameBits(d.squaredNorm(), (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]));
    other_order_differs += a[0] * b[0] + (a[1] * b[1] + a[2] * b[2]) != kernel;
  }
  EXPECT_GT(other_order_differs, 1000u); // the order matters, so this test can fail
}

/** A pivot-hit kernel with the dispatcher's signature. */
using PivotHitsKernel
  = double (*)(BpaPoints&, const BpaPivotFrame&, double, std::vector<BpaHit>&);

/** The kernels compared with the scalar reference: the one the library calls
 * (bpaPivotHits: SSE2 or scalar, as simd_config.h selects) and, wherever it is compiled
 * (every x86-64 build, PCL_CONSENSUS_SIMD on or off), the SSE2 kernel itself. */
std::vector<std::pair<const char*, PivotHitsKernel>>
pivotHitsKernels()
{
  std::vector<std::pair<const char*, PivotHitsKernel>> k{{"bpaPivotHits", &bpaPivotHits}};
#if PCL_CONSENSUS_HAVE_SSE2
  k.emplace_back("bpaPivotHitsSse2", &bpaPivotHitsSse2);
#endif
  return k;
}

TEST(BallPivotingKernels, PivotHitsKernelsEqualScalar)
{
  for (const auto& [name, kernel] : pivotHitsKernels()) {
    SCOPED_TRACE(name);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0), frac(0.0, 1.0);
    BpaPoints p, q, one;
    std::vector<BpaHit> scalar, sse2, all;
    std::size_t hits = 0, wrapped = 0, tied_hits = 0;
    for (int trial = 0; trial < 3000; ++trial) {
      // Radii from tiny to huge, edges anywhere: scale 1e-6 … 1e6, offsets up to 1e4.
      const double scale = std::pow(10.0, 12.0 * frac(rng) - 6.0);
      const Eigen::Vector3d origin
        = 1e4 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      const double r = scale * (0.5 + frac(rng));
      const double half
        = r * (trial % 10 == 0 ? 1.0 : frac(rng)); // half edge; = r: rho 0
      const Eigen::Vector3d dir = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      const Eigen::Vector3d a = origin - half * dir.normalized(),
                            b = origin + half * dir.normalized();
      const double rho = std::sqrt(std::max(0.0, r * r - half * half));
      const BpaPivotFrame f
        = makeFrame(a, b, Eigen::Vector3d(unit(rng), unit(rng), unit(rng)), r, rho);
      fillPoints(rng, f, r, static_cast<std::size_t>(trial % 61), p);
      q = p;
      scalar.clear();
      sse2.clear();
      // Keep every hit, or only those up to an angle (what a partial turn needs).
      const double keep = trial % 3 == 0 ? kBpaFullTurn : 4.0 * frac(rng);
      const double best_scalar = bpaPivotHitsScalar(p, f, keep, scalar);
      const double best_sse2 = kernel(q, f, keep, sse2);
      ASSERT_TRUE(sameBits(best_scalar, best_sse2)) << trial;
      // What the pivot uses: the hits within kAngleTie of the smallest angle (and at most
      // keep), sorted by (angle, id) as pivot() sorts them; equal bit for bit.
      auto tied = [&](std::vector<BpaHit> h) {
        h.erase(std::remove_if(h.begin(), h.end(),
                               [&](const BpaHit& x) {
                                 return !(x.theta <= best_scalar + kBpaAngleTie);
                               }),
                h.end());
        std::sort(h.begin(), h.end(), [](const BpaHit& x, const BpaHit& y) {
          return x.theta < y.theta || (x.theta == y.theta && x.k < y.k);
        });
        return h;
      };
      const std::vector<BpaHit> ts = tied(scalar), tv = tied(sse2);
      ASSERT_EQ(ts.size(), tv.size()) << trial;
      for (std::size_t i = 0; i < ts.size(); ++i) {
        ASSERT_EQ(ts[i].k, tv[i].k) << trial;
        ASSERT_TRUE(sameBits(ts[i].theta, tv[i].theta)) << trial;
        ASSERT_TRUE(sameBits(ts[i].pu, tv[i].pu)) << trial;
        ASSERT_TRUE(sameBits(ts[i].pw, tv[i].pw)) << trial;
      }
      // Against every hit (each point alone, so nothing is dropped as a non-leader): the
      // same tied hits.
      all.clear();
      for (std::size_t i = 0; i < p.n; ++i) {
        one.resize(1);
        one.x[0] = p.x[i];
        one.y[0] = p.y[i];
        one.z[0] = p.z[i];
        one.k[0] = p.k[i];
        bpaPivotHitsScalar(one, f, kBpaFullTurn + 1.0, all);
      }
      std::vector<BpaHit> plain;
      for (const BpaHit& h : all)
        if (h.theta <= keep)
          plain.push_back(h);
      const std::vector<BpaHit> tp = tied(plain);
      if (best_scalar <= keep) {
        ASSERT_EQ(tp.size(), ts.size()) << trial;
        for (std::size_t i = 0; i < ts.size(); ++i)
          ASSERT_TRUE(tp[i].k == ts[i].k && sameBits(tp[i].theta, ts[i].theta)) << trial;
      }
      for (const BpaHit& h : ts) {
        wrapped += h.theta < 0.0;
        ASSERT_LE(h.theta, keep);
      }
      tied_hits += ts.size();
      hits += all.size();
    }
    EXPECT_GT(hits, 5000u);
    EXPECT_GT(tied_hits, 1000u);
    EXPECT_GT(wrapped, 0u); // touching-at-the-start hits are exercised
  }
}

TEST(BallPivotingKernels, HitsAreWhereTheRollingBallFirstTouches)
{
  // The kernel finds each hit's centre from dq² times it (no division): check the
  // geometry, not just scalar = SSE2. Every hit's centre is on the pivot circle at
  // distance r from its point, and the point is outside the ball just before that angle
  // and inside just after (the entry, not the exit, of the turn u -> w).
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), frac(0.0, 1.0);
  BpaPoints p;
  std::vector<BpaHit> hits;
  std::size_t checked = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const double scale = std::pow(10.0, 6.0 * frac(rng) - 3.0);
    const Eigen::Vector3d origin = 1e2 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    const double r = scale * (0.5 + frac(rng));
    const double half = r * (0.05 + 0.9 * frac(rng));
    const Eigen::Vector3d dir
      = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
    const double rho = std::sqrt(r * r - half * half);
    const BpaPivotFrame f
      = makeFrame(origin - half * dir, origin + half * dir,
                  Eigen::Vector3d(unit(rng), unit(rng), unit(rng)), r, rho);
    const Eigen::Vector3d m(f.m[0], f.m[1], f.m[2]), u(f.u[0], f.u[1], f.u[2]),
      w(f.w[0], f.w[1], f.w[2]);
    p.resize(1);
    hits.clear();
    // One point at a time, so that every hit is reported.
    const Eigen::Vector3d q
      = m + 2.0 * r * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    p.x[0] = q.x();
    p.y[0] = q.y();
    p.z[0] = q.z();
    p.k[0] = 1;
    bpaPivotHitsScalar(p, f, kBpaFullTurn + 1.0, hits);
    if (hits.empty())
      continue;
    const BpaHit& h = hits.front();
    const Eigen::Vector3d c = m + h.pu * u + h.pw * w;
    ASSERT_NEAR(std::hypot(h.pu, h.pw), rho, 1e-9 * r) << trial;
    ASSERT_NEAR((c - q).norm(), r, 1e-9 * r) << trial;
    // Rotate the centre by ±1e-4 rad about the edge (positive: u towards w).
    const double eps = 1e-4, cs = std::cos(eps), sn = std::sin(eps);
    const double before_u = cs * h.pu + sn * h.pw, before_w = -sn * h.pu + cs * h.pw;
    const double after_u = cs * h.pu - sn * h.pw, after_w = sn * h.pu + cs * h.pw;
    const double d_before = (m + before_u * u + before_w * w - q).norm();
    const double d_after = (m + after_u * u + after_w * w - q).norm();
    // A grazing touch moves by O(eps²) only: check the crossings that move by O(eps).
    if (std::abs(d_before - d_after) < 1e-6 * r)
      continue;
    EXPECT_GT(d_before, r) << trial;
    EXPECT_LT(d_after, r) << trial;
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
}

/** An empty-ball kernel with the dispatcher's signature. */
using BallEmptyKernel = bool (*)(const BpaPoints&, const double*, double, std::uint32_t);

/** As pivotHitsKernels(): the dispatcher and, where compiled, the SSE2 kernel. */
std::vector<std::pair<const char*, BallEmptyKernel>>
ballEmptyKernels()
{
  std::vector<std::pair<const char*, BallEmptyKernel>> k{{"bpaBallEmpty", &bpaBallEmpty}};
#if PCL_CONSENSUS_HAVE_SSE2
  k.emplace_back("bpaBallEmptySse2", &bpaBallEmptySse2);
#endif
  return k;
}

TEST(BallPivotingKernels, BallEmptyKernelsEqualScalar)
{
  for (const auto& [name, kernel] : ballEmptyKernels()) {
    SCOPED_TRACE(name);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    BpaPoints p;
    std::size_t empty = 0, full = 0, boundary = 0;
    for (int trial = 0; trial < 20000; ++trial) {
      const std::size_t n = static_cast<std::size_t>(trial % 23);
      p.resize(n);
      const double c[3] = {0.25, -0.5, 1.0};
      for (std::size_t i = 0; i < n; ++i) {
        // Small integers (and halves): squared distances are exact, so points land
        // exactly on the limit; the skipped id is sometimes the only point inside.
        p.x[i] = c[0] + 0.5 * std::round(6.0 * unit(rng));
        p.y[i] = c[1] + 0.5 * std::round(6.0 * unit(rng));
        p.z[i] = c[2] + 0.5 * std::round(6.0 * unit(rng));
        p.k[i] = static_cast<std::uint32_t>(i % 5);
      }
      const double limit = 0.25 * static_cast<double>(1 + trial % 12);
      const std::uint32_t skip = static_cast<std::uint32_t>(trial % 6);
      for (std::size_t i = 0; i < n; ++i) {
        const double dx = p.x[i] - c[0], dy = p.y[i] - c[1], dz = p.z[i] - c[2];
        boundary += (dx * dx + dy * dy) + dz * dz == limit;
      }
      const bool scalar = bpaBallEmptyScalar(p, c, limit, skip);
      ASSERT_EQ(scalar, kernel(p, c, limit, skip)) << trial;
      (scalar ? empty : full) += 1;
    }
    EXPECT_GT(empty, 1000u);
    EXPECT_GT(full, 1000u);
    EXPECT_GT(boundary, 1000u);
  }
}

} // namespace
