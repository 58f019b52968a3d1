/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/* The pair pre-test of a ball-pivoting seed attempt (ball_pivoting.cpp, trySeed): which
 * pairs (a, b) of the seed point v's candidates surely give no seed triangle (v, a, b),
 * so that the exact tests (normals, circumcentre, empty ball) can be skipped for them.
 * On a noisy depth frame ~90% of the ~400 pairs of a seed attempt end here, and most
 * attempts there fail, so this is most of the cost of seeding.
 *
 * A scalar reference and an SSE2 version (two pairs per instruction, compiled where the
 * target has SSE2) that performs the same IEEE operations in the same order on each
 * lane, so both give the same verdicts (test_ball_pivoting_seed_kernels checks this);
 * bpaSeedPairsFail() is what the library calls (simd_config.h). Internal: not part of
 * the API.
 */

#include "samplers/simd_config.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_consensus {
namespace detail {

/** Positions relative to the seed point v (p − v in double, as trySeed computes them) as
 * three arrays, with |d|² of each; the
 * arrays hold at least size() + 1 entries (resize) so a two-wide load at the last
 * index stays inside. */
struct BpaSeedPoints
{
  std::vector<double> x, y, z, n2;
  std::size_t n = 0;

  std::size_t size() const { return n; }
  void resize(std::size_t size)
  {
    n = size;
    if (x.size() < size + 1) {
      x.resize(size + 1);
      y.resize(size + 1);
      z.resize(size + 1);
      n2.resize(size + 1);
    }
  }
  void set(std::size_t i, double px, double py, double pz)
  {
    x[i] = px;
    y[i] = py;
    z[i] = pz;
    n2[i] = (px * px + py * py) + pz * pz;
  }
};

/** What the pre-test needs of a seed attempt: the ball's squared radius r2 and the
 * points (relative to v) whose presence clearly inside a ball rejects it. */
struct BpaSeedTest
{
  double r2;
  /// clearly inside: squared distance to the centre below r2·(1 − 1e-5)² − margin
  double inside;
  /// 1e-6·r2: far above the rounding of this test and of the exact ones, so a pair is
  /// never rejected here that those would accept
  double margin;
  const BpaSeedPoints* near; ///< the few points nearest to v (pairs' own points too)
};

/** Scalar reference. For the pair (i, j) of candidates \a c: true when the exact tests
 * would reject the triangle (v, c_i, c_j) anyway, because
 * - v, c_i, c_j are collinear (zero cross product: the exact tests skip the pair);
 * - its circumradius is clearly above r (no r-ball touches all three);
 * - or each of its two r-balls (centres off ± up from v, on either side of the
 *   triangle's plane; either may be the one the normals choose later) holds a point of
 *   t.near clearly inside. A nearly diametral ball (|h²| < margin) is left to the exact
 *   tests.
 */
inline bool
bpaSeedPairFailsScalar(const BpaSeedPoints& c, std::size_t i, std::size_t j,
                       const BpaSeedTest& t)
{
  const double nx = c.y[i] * c.z[j] - c.z[i] * c.y[j];
  const double ny = c.z[i] * c.x[j] - c.x[i] * c.z[j];
  const double nz = c.x[i] * c.y[j] - c.y[i] * c.x[j];
  const double cross2 = (nx * nx + ny * ny) + nz * nz;
  if (!(cross2 > 0.0))
    return true;
  // Circumcentre offset from v: (|a|² b − |b|² a) × (a × b) / (2 |a × b|²).
  const double tx = c.n2[i] * c.x[j] - c.n2[j] * c.x[i];
  const double ty = c.n2[i] * c.y[j] - c.n2[j] * c.y[i];
  const double tz = c.n2[i] * c.z[j] - c.n2[j] * c.z[i];
  const double inv = 0.5 / cross2;
  const double ox = (ty * nz - tz * ny) * inv, oy = (tz * nx - tx * nz) * inv,
               oz = (tx * ny - ty * nx) * inv;
  const double h2 = t.r2 - ((ox * ox + oy * oy) + oz * oz);
  if (h2 < -t.margin)
    return true;
  if (h2 < t.margin)
    return false;
  const double s = std::sqrt((h2 + h2) * inv); // h2 / cross2, without a second division
  const double ux = s * nx, uy = s * ny, uz = s * nz;
  const double ax = ox + ux, ay = oy + uy, az = oz + uz; // ball 1
  const double bx = ox - ux, by = oy - uy, bz = oz - uz; // ball 2
  bool full1 = false, full2 = false;
  const BpaSeedPoints& q = *t.near;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const double dx1 = q.x[k] - ax, dy1 = q.y[k] - ay, dz1 = q.z[k] - az;
    const double dx2 = q.x[k] - bx, dy2 = q.y[k] - by, dz2 = q.z[k] - bz;
    full1 = full1 || (dx1 * dx1 + dy1 * dy1) + dz1 * dz1 < t.inside;
    full2 = full2 || (dx2 * dx2 + dy2 * dy2) + dz2 * dz2 < t.inside;
  }
  return full1 && full2;
}

#if PCL_CONSENSUS_HAVE_SSE2
/** bpaSeedPairFailsScalar(c, i, j, t) for every j in [i + 1, c.size()) into fail[j],
 * two pairs per instruction. ~3x fewer instructions and no data-dependent branch per
 * pair. */
inline void
bpaSeedPairsFailSse2(const BpaSeedPoints& c, std::size_t i, const BpaSeedTest& t,
                     std::uint8_t* fail)
{
  const std::size_t n = c.size();
  const __m128d xi = _mm_set1_pd(c.x[i]), yi = _mm_set1_pd(c.y[i]),
                zi = _mm_set1_pd(c.z[i]), n2i = _mm_set1_pd(c.n2[i]);
  const __m128d r2 = _mm_set1_pd(t.r2), margin = _mm_set1_pd(t.margin),
                neg_margin = _mm_set1_pd(-t.margin), inside = _mm_set1_pd(t.inside),
                half = _mm_set1_pd(0.5), zero = _mm_setzero_pd();
  const auto norm2 = [](__m128d x, __m128d y, __m128d z) {
    return _mm_add_pd(_mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y)), _mm_mul_pd(z, z));
  };
  const auto diff = [](__m128d a, __m128d b, __m128d c2, __m128d d) {
    return _mm_sub_pd(_mm_mul_pd(a, b), _mm_mul_pd(c2, d));
  };
  const BpaSeedPoints& q = *t.near;
  // The last pair of an odd count reads one padded entry; its lane is not stored.
  for (std::size_t j = i + 1; j < n; j += 2) {
    const __m128d xj = _mm_loadu_pd(&c.x[j]), yj = _mm_loadu_pd(&c.y[j]),
                  zj = _mm_loadu_pd(&c.z[j]), n2j = _mm_loadu_pd(&c.n2[j]);
    const __m128d nx = diff(yi, zj, zi, yj), ny = diff(zi, xj, xi, zj),
                  nz = diff(xi, yj, yi, xj);
    const __m128d cross2 = norm2(nx, ny, nz);
    const __m128d flat = _mm_cmpngt_pd(cross2, zero); // !(cross2 > 0), NaN included
    const __m128d tx = diff(n2i, xj, n2j, xi), ty = diff(n2i, yj, n2j, yi),
                  tz = diff(n2i, zj, n2j, zi);
    const __m128d inv = _mm_div_pd(half, cross2);
    const __m128d ox = _mm_mul_pd(diff(ty, nz, tz, ny), inv),
                  oy = _mm_mul_pd(diff(tz, nx, tx, nz), inv),
                  oz = _mm_mul_pd(diff(tx, ny, ty, nx), inv);
    const __m128d h2 = _mm_sub_pd(r2, norm2(ox, oy, oz));
    const __m128d too_big = _mm_cmplt_pd(h2, neg_margin);
    const __m128d ball = _mm_cmpge_pd(h2, margin); // else diametral: exact tests decide
    // NaN lanes (flat pairs) give false comparisons below; their verdict is flat's.
    const __m128d s = _mm_sqrt_pd(_mm_mul_pd(_mm_add_pd(h2, h2), inv));
    const __m128d ux = _mm_mul_pd(s, nx), uy = _mm_mul_pd(s, ny), uz = _mm_mul_pd(s, nz);
    const __m128d ax = _mm_add_pd(ox, ux), ay = _mm_add_pd(oy, uy),
                  az = _mm_add_pd(oz, uz);
    const __m128d bx = _mm_sub_pd(ox, ux), by = _mm_sub_pd(oy, uy),
                  bz = _mm_sub_pd(oz, uz);
    // Lanes without a ball (flat, too big, diametral: !ball, NaN included) have their
    // verdict already; they count as settled for the early exit below. Otherwise a pair
    // beside such a lane read every near point, since that lane's balls never fill.
    const __m128d settled = _mm_cmpnge_pd(h2, margin);
    __m128d full1 = zero, full2 = zero;
    for (std::size_t k = 0; k < q.size(); ++k) {
      const __m128d px = _mm_set1_pd(q.x[k]), py = _mm_set1_pd(q.y[k]),
                    pz = _mm_set1_pd(q.z[k]);
      full1 = _mm_or_pd(full1, _mm_cmplt_pd(norm2(_mm_sub_pd(px, ax), _mm_sub_pd(py, ay),
                                                  _mm_sub_pd(pz, az)),
                                            inside));
      full2 = _mm_or_pd(full2, _mm_cmplt_pd(norm2(_mm_sub_pd(px, bx), _mm_sub_pd(py, by),
                                                  _mm_sub_pd(pz, bz)),
                                            inside));
      // Both balls of both pairs full (the usual case on a failing seed, most often by
      // the nearest point): the other points cannot change the verdict.
      if (_mm_movemask_pd(_mm_or_pd(settled, _mm_and_pd(full1, full2))) == 3)
        break;
    }
    const __m128d verdict
      = _mm_or_pd(flat, _mm_or_pd(too_big, _mm_and_pd(ball, _mm_and_pd(full1, full2))));
    const int mask = _mm_movemask_pd(verdict);
    fail[j] = static_cast<std::uint8_t>(mask & 1);
    if (j + 1 < n)
      fail[j + 1] = static_cast<std::uint8_t>((mask >> 1) & 1);
  }
}
#endif // PCL_CONSENSUS_HAVE_SSE2

/** bpaSeedPairFailsScalar(c, i, j, t) for every j in [i + 1, c.size()) into fail[j]:
 * bpaSeedPairsFailSse2() or one pair at a time (simd_config.h); the same verdicts. */
inline void
bpaSeedPairsFail(const BpaSeedPoints& c, std::size_t i, const BpaSeedTest& t,
                 std::uint8_t* fail)
{
#if PCL_CONSENSUS_USE_SSE2
  bpaSeedPairsFailSse2(c, i, t, fail);
#else
  for (std::size_t j = i + 1; j < c.size(); ++j)
    fail[j] = static_cast<std::uint8_t>(bpaSeedPairFailsScalar(c, i, j, t));
#endif
}

} // namespace detail
} // namespace pcl_consensus
