/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/* The per-point arithmetic of a ball-pivoting step (ball_pivoting.cpp), over points held
 * as three arrays of doubles: the hit of the rolling ball on each point and the
 * empty-ball test. Each kernel exists twice, a scalar reference and an SSE2 version (the
 * x86-64 baseline, two doubles per instruction, compiled where the target has SSE2) that
 * performs the same IEEE operations in the same order on each lane, so both give
 * bit-identical results (test_ball_pivoting_kernels checks this on adversarial input).
 * bpaPivotHits() and bpaBallEmpty() are what the library calls: the SSE2 kernel when
 * PCL_CONSENSUS_USE_SSE2 (simd_config.h), else the scalar one. Internal: not part of the
 * API.
 */

#include "samplers/simd_config.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_consensus {
namespace detail {

/** A point the pivoting ball touches, at pseudo-angle theta from its start. */
struct BpaHit
{
  double theta;
  std::uint32_t k;
  double pu, pw; ///< ball centre in the (u, w) frame of the pivot circle
};

/** Points as three arrays; k[i] is the point's id. The arrays hold at least
 * paddedSize(n) entries (BpaPoints::resize). */
struct BpaPoints
{
  std::vector<double> x, y, z;
  std::vector<std::uint32_t> k;
  std::size_t n = 0;

  static std::size_t paddedSize(std::size_t n) { return (n + 1) & ~std::size_t(1); }
  /** Set the size to \a size (allocates only when it grows past what it held). */
  void resize(std::size_t size)
  {
    n = size;
    const std::size_t p = paddedSize(size);
    if (x.size() < p) {
      x.resize(p);
      y.resize(p);
      z.resize(p);
      k.resize(p);
    }
  }
};

/** The pivot circle: centres move on the circle of squared radius rho2 about m in the
 * plane normal to the unit edge direction axis, spanned by u and w = axis × u. */
struct BpaPivotFrame
{
  double m[3], axis[3], u[3], w[3];
  double r2, rho2;
};

// Pseudo-angles (see ball_pivoting.cpp): a full turn is 4; hits within kAngleTie of it
// are hits at the start.
constexpr double kBpaFullTurn = 4.0;
constexpr double kBpaAngleTie = 1e-6;

/** Scalar reference: for each point the ball touches, the pseudo-angle at which it
 * enters it first; returns the smallest (kFullTurn when none) and appends to \a hits
 * the hits the pivot can use: at angles <= \a keep (the part of the turn its query
 * covers) and within kAngleTie of the smallest angle seen so far. Every hit within
 * kAngleTie of the final smallest angle (the pivot's tied first hits) is among them,
 * since the smallest angle only decreases; the others are a few earlier leaders. The dot
 * products are Eigen's order for a 3-vector of doubles, (x0 y0 + x1 y1) + x2 y2. */
inline double
bpaPivotHitsScalar(const BpaPoints& p, const BpaPivotFrame& f, double keep,
                   std::vector<BpaHit>& hits)
{
  double best = kBpaFullTurn;
  for (std::size_t i = 0; i < p.n; ++i) {
    const double dx = p.x[i] - f.m[0], dy = p.y[i] - f.m[1], dz = p.z[i] - f.m[2];
    const double z = (dx * f.axis[0] + dy * f.axis[1]) + dz * f.axis[2];
    const double rq2 = f.r2 - z * z; // squared radius of k's sphere cut by the plane
    if (rq2 <= 0.0)
      continue;
    const double qu = (dx * f.u[0] + dy * f.u[1]) + dz * f.u[2];
    const double qw = (dx * f.w[0] + dy * f.w[1]) + dz * f.w[2];
    const double dq2 = qu * qu + qw * qw;
    if (dq2 <= 1e-18 * f.r2)
      continue; // on the edge's line
    // The centre c on the circle |c| = rho at distance sqrt(rq2) from q = (qu, qw):
    // c = (A q + H q⊥) / dq² with A = (rho² − rq2 + dq²) / 2 and H² = rho² dq² − A²
    // (no hit when H² < 0). The angle needs only c's direction, so it is computed on
    // dq² c: one square root and no division, against two and four for c itself.
    const double a = ((f.rho2 - rq2) + dq2) * 0.5;
    const double hh = f.rho2 * dq2 - a * a;
    if (hh < 0.0)
      continue; // the rolling ball never touches k
    const double h = std::sqrt(hh);
    const double su = a * qu + h * qw, sw = a * qw - h * qu;
    const double ps = su / (std::abs(su) + std::abs(sw));
    double theta = sw < 0.0 ? 3.0 + ps : 1.0 - ps;
    if (theta > kBpaFullTurn - kBpaAngleTie)
      theta -= kBpaFullTurn; // touching at the start: co-spherical with the old ball
    best = std::min(best, theta);
    if (theta <= keep && theta <= best + kBpaAngleTie)
      hits.push_back({theta, p.k[i], su / dq2, sw / dq2});
  }
  return best;
}

#if PCL_CONSENSUS_HAVE_SSE2
/** bpaPivotHitsScalar() two points at a time: the same smallest angle and, bit for bit,
 * the same values for every hit within kAngleTie of it (the running minimum is kept per
 * lane, so a few other early leaders may differ). The skip tests keep the scalar
 * comparisons' NaN behaviour (a lane is kept when `rq2 <= 0` and `dq2 <= ε` are false and
 * `hh < 0` is false). An odd last point is paired with a pad lane at m (dq2 = 0: never a
 * hit). */
inline double
bpaPivotHitsSse2(BpaPoints& p, const BpaPivotFrame& f, double keep,
                 std::vector<BpaHit>& hits)
{
  if (p.n & 1) {
    p.x[p.n] = f.m[0];
    p.y[p.n] = f.m[1];
    p.z[p.n] = f.m[2];
    p.k[p.n] = 0;
  }
  const __m128d mx = _mm_set1_pd(f.m[0]), my = _mm_set1_pd(f.m[1]),
                my_z = _mm_set1_pd(f.m[2]);
  const __m128d ax = _mm_set1_pd(f.axis[0]), ay = _mm_set1_pd(f.axis[1]),
                az = _mm_set1_pd(f.axis[2]);
  const __m128d ux = _mm_set1_pd(f.u[0]), uy = _mm_set1_pd(f.u[1]),
                uz = _mm_set1_pd(f.u[2]);
  const __m128d wx = _mm_set1_pd(f.w[0]), wy = _mm_set1_pd(f.w[1]),
                wz = _mm_set1_pd(f.w[2]);
  const __m128d r2 = _mm_set1_pd(f.r2), rho2 = _mm_set1_pd(f.rho2);
  const __m128d eps = _mm_set1_pd(1e-18 * f.r2), zero = _mm_setzero_pd();
  const __m128d half = _mm_set1_pd(0.5), three = _mm_set1_pd(3.0), one = _mm_set1_pd(1.0);
  const __m128d turn = _mm_set1_pd(kBpaFullTurn);
  const __m128d near_turn = _mm_set1_pd(kBpaFullTurn - kBpaAngleTie);
  const __m128d keep_below = _mm_set1_pd(keep), tie = _mm_set1_pd(kBpaAngleTie);
  const __m128d abs_mask = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFLL));
  __m128d best = turn;
  for (std::size_t i = 0; i < p.n; i += 2) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(&p.x[i]), mx);
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(&p.y[i]), my);
    const __m128d dz = _mm_sub_pd(_mm_loadu_pd(&p.z[i]), my_z);
    const __m128d z = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, ax), _mm_mul_pd(dy, ay)),
                                 _mm_mul_pd(dz, az));
    const __m128d rq2 = _mm_sub_pd(r2, _mm_mul_pd(z, z));
    __m128d keep = _mm_cmpnle_pd(rq2, zero);
    if (_mm_movemask_pd(keep) == 0)
      continue;
    const __m128d qu = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, ux), _mm_mul_pd(dy, uy)),
                                  _mm_mul_pd(dz, uz));
    const __m128d qw = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, wx), _mm_mul_pd(dy, wy)),
                                  _mm_mul_pd(dz, wz));
    const __m128d dq2 = _mm_add_pd(_mm_mul_pd(qu, qu), _mm_mul_pd(qw, qw));
    keep = _mm_and_pd(keep, _mm_cmpnle_pd(dq2, eps));
    if (_mm_movemask_pd(keep) == 0)
      continue;
    const __m128d a = _mm_mul_pd(_mm_add_pd(_mm_sub_pd(rho2, rq2), dq2), half);
    const __m128d hh = _mm_sub_pd(_mm_mul_pd(rho2, dq2), _mm_mul_pd(a, a));
    keep = _mm_and_pd(keep, _mm_cmpnlt_pd(hh, zero));
    const int lanes = _mm_movemask_pd(keep);
    if (lanes == 0)
      continue;
    const __m128d h = _mm_sqrt_pd(hh);
    const __m128d su = _mm_add_pd(_mm_mul_pd(a, qu), _mm_mul_pd(h, qw));
    const __m128d sw = _mm_sub_pd(_mm_mul_pd(a, qw), _mm_mul_pd(h, qu));
    const __m128d ps
      = _mm_div_pd(su, _mm_add_pd(_mm_and_pd(su, abs_mask), _mm_and_pd(sw, abs_mask)));
    const __m128d neg = _mm_cmplt_pd(sw, zero);
    __m128d theta = _mm_or_pd(_mm_and_pd(neg, _mm_add_pd(three, ps)),
                              _mm_andnot_pd(neg, _mm_sub_pd(one, ps)));
    const __m128d wrap = _mm_cmpgt_pd(theta, near_turn);
    theta
      = _mm_or_pd(_mm_and_pd(wrap, _mm_sub_pd(theta, turn)), _mm_andnot_pd(wrap, theta));
    // best = std::min(best, theta) on the kept lanes: theta < best ? theta : best.
    best
      = _mm_or_pd(_mm_and_pd(keep, _mm_min_pd(theta, best)), _mm_andnot_pd(keep, best));
    const int stored
      = _mm_movemask_pd(_mm_and_pd(_mm_and_pd(keep, _mm_cmple_pd(theta, keep_below)),
                                   _mm_cmple_pd(theta, _mm_add_pd(best, tie))));
    if (stored == 0)
      continue;
    alignas(16) double t[2], cu[2], cw[2], d2[2];
    _mm_store_pd(t, theta);
    _mm_store_pd(cu, su);
    _mm_store_pd(cw, sw);
    _mm_store_pd(d2, dq2);
    if (stored & 1)
      hits.push_back({t[0], p.k[i], cu[0] / d2[0], cw[0] / d2[0]});
    if (stored & 2)
      hits.push_back({t[1], p.k[i + 1], cu[1] / d2[1], cw[1] / d2[1]});
  }
  alignas(16) double lane[2];
  _mm_store_pd(lane, best);
  // Both lanes are kFullTurn or a kept theta (never NaN): the minimum does not depend on
  // which lane held which point.
  return std::min(lane[0], lane[1]);
}
#endif // PCL_CONSENSUS_HAVE_SSE2

/** The pivot's hit kernel: bpaPivotHitsSse2() or bpaPivotHitsScalar() (simd_config.h).
 * Either gives the same smallest angle and the same hits within kAngleTie of it, which
 * is all the pivot uses (it sorts them by angle and id). \a p may get a pad entry. */
inline double
bpaPivotHits(BpaPoints& p, const BpaPivotFrame& f, double keep, std::vector<BpaHit>& hits)
{
#if PCL_CONSENSUS_USE_SSE2
  return bpaPivotHitsSse2(p, f, keep, hits);
#else
  return bpaPivotHitsScalar(p, f, keep, hits);
#endif
}

/** Scalar reference: true when no point other than \a skip is closer to \a c than
 * sqrt(limit): (p - c).squaredNorm() < limit in Eigen's order, (dx² + dy²) + dz². */
inline bool
bpaBallEmptyScalar(const BpaPoints& p, const double c[3], double limit,
                   std::uint32_t skip)
{
  for (std::size_t i = 0; i < p.n; ++i) {
    if (p.k[i] == skip)
      continue;
    const double dx = p.x[i] - c[0], dy = p.y[i] - c[1], dz = p.z[i] - c[2];
    if ((dx * dx + dy * dy) + dz * dz < limit)
      return false;
  }
  return true;
}

#if PCL_CONSENSUS_HAVE_SSE2
/** bpaBallEmptyScalar() two points at a time: the same answer. */
inline bool
bpaBallEmptySse2(const BpaPoints& p, const double c[3], double limit, std::uint32_t skip)
{
  const __m128d cx = _mm_set1_pd(c[0]), cy = _mm_set1_pd(c[1]), cz = _mm_set1_pd(c[2]);
  const __m128d lim = _mm_set1_pd(limit);
  const __m128i sk = _mm_set1_epi32(static_cast<int>(skip));
  const std::size_t pairs = p.n & ~std::size_t(1);
  for (std::size_t i = 0; i < pairs; i += 2) {
    const __m128d dx = _mm_sub_pd(_mm_loadu_pd(&p.x[i]), cx);
    const __m128d dy = _mm_sub_pd(_mm_loadu_pd(&p.y[i]), cy);
    const __m128d dz = _mm_sub_pd(_mm_loadu_pd(&p.z[i]), cz);
    const __m128d d2 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)),
                                  _mm_mul_pd(dz, dz));
    const int inside = _mm_movemask_pd(_mm_cmplt_pd(d2, lim));
    if (inside == 0)
      continue;
    const __m128i ids = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(&p.k[i]));
    const int skipped = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(ids, sk))) & 3;
    if (inside & ~skipped)
      return false;
  }
  if (p.n & 1) {
    const std::size_t i = p.n - 1;
    const double dx = p.x[i] - c[0], dy = p.y[i] - c[1], dz = p.z[i] - c[2];
    if (p.k[i] != skip && (dx * dx + dy * dy) + dz * dz < limit)
      return false;
  }
  return true;
}
#endif // PCL_CONSENSUS_HAVE_SSE2

/** The empty-ball kernel: bpaBallEmptySse2() or bpaBallEmptyScalar() (simd_config.h). */
inline bool
bpaBallEmpty(const BpaPoints& p, const double c[3], double limit, std::uint32_t skip)
{
#if PCL_CONSENSUS_USE_SSE2
  return bpaBallEmptySse2(p, c, limit, skip);
#else
  return bpaBallEmptyScalar(p, c, limit, skip);
#endif
}

} // namespace detail
} // namespace pcl_consensus
