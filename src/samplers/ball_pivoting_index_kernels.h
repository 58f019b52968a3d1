/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/* The float arithmetic of BallPivotingIndex's searches (ball_pivoting_index.cpp): squared
 * distances of four consecutive points of the coordinate arrays to a query point, the
 * box-distance pruning test and the climb's box-containment test. Each exists as SSE2
 * code (where the target has SSE2, simd_config.h) and as scalar code that performs the
 * same IEEE float operations in the same order, so both select the same points and give
 * the same distances bit for bit (test_ball_pivoting_index_kernels compares them).
 * The bpa*() functions without a suffix are what the index calls. Internal: not part of
 * the API.
 */

#include "samplers/simd_config.h"

#include <cstdint>

namespace pcl_consensus {
namespace detail {

/** Scalar reference: squared distances of points i..i+3 of the arrays to \a c, each
 * dx² + (dy² + dz²) in float (Eigen's order for the squaredNorm of a Vector3f). */
inline void
bpaDistance2x4Scalar(const float* xs, const float* ys, const float* zs, std::uint32_t i,
                     const float c[3], float d2[4])
{
  for (int l = 0; l < 4; ++l) {
    const float dx = xs[i + l] - c[0], dy = ys[i + l] - c[1], dz = zs[i + l] - c[2];
    d2[l] = dx * dx + (dy * dy + dz * dz);
  }
}

/** Bit l set when \a d2[l] <= \a limit (false for NaN, as _mm_cmple_ps). */
inline unsigned
bpaMaskLe4Scalar(const float d2[4], float limit)
{
  return static_cast<unsigned>(d2[0] <= limit)
         | static_cast<unsigned>(d2[1] <= limit) << 1
         | static_cast<unsigned>(d2[2] <= limit) << 2
         | static_cast<unsigned>(d2[3] <= limit) << 3;
}

/** Bit l set when \a d2[l] < \a limit (false for NaN, as _mm_cmplt_ps). */
inline unsigned
bpaMaskLt4Scalar(const float d2[4], float limit)
{
  return static_cast<unsigned>(d2[0] < limit) | static_cast<unsigned>(d2[1] < limit) << 1
         | static_cast<unsigned>(d2[2] < limit) << 2
         | static_cast<unsigned>(d2[3] < limit) << 3;
}

/** _mm_max_ps's lane rule: a > b ? a : b (b when either is NaN). */
inline float
bpaMaxScalar(float a, float b)
{
  return a > b ? a : b;
}

/** Scalar reference: squared distance from \a q to the box [lo, hi] above \a r2, as
 * max(max(lo − q, q − hi), 0) per axis, squared, summed x² + (y² + z²). */
inline bool
bpaBoxOutsideScalar(const float q[3], const float lo[3], const float hi[3], float r2)
{
  float s[3];
  for (int l = 0; l < 3; ++l) {
    const float t = bpaMaxScalar(bpaMaxScalar(lo[l] - q[l], q[l] - hi[l]), 0.f);
    s[l] = t * t;
  }
  return s[0] + (s[1] + s[2]) > r2;
}

/** Scalar reference: lo_q > lo and hi_q < hi on all three axes. */
inline bool
bpaBoxHoldsScalar(const float lo_q[3], const float hi_q[3], const float lo[3],
                  const float hi[3])
{
  return lo_q[0] > lo[0] && lo_q[1] > lo[1] && lo_q[2] > lo[2] && hi_q[0] < hi[0]
         && hi_q[1] < hi[1] && hi_q[2] < hi[2];
}

/** A query point as the 4-wide tests use it, set up once per query: the coordinates (and
 * with SSE2 each broadcast to 4 lanes, and the point in lanes 0-2). */
struct BpaQuery4
{
  float c[3];
#if PCL_CONSENSUS_USE_SSE2
  __m128 cx, cy, cz, q4;
#endif
  BpaQuery4(float x, float y, float z) : c{x, y, z}
  {
#if PCL_CONSENSUS_USE_SSE2
    cx = _mm_set1_ps(x);
    cy = _mm_set1_ps(y);
    cz = _mm_set1_ps(z);
    q4 = _mm_setr_ps(x, y, z, 0.f);
#endif
  }
};

#if PCL_CONSENSUS_HAVE_SSE2
/** bpaDistance2x4Scalar() in one SSE2 register per operation. */
inline __m128
bpaDistance2x4Sse2(const float* xs, const float* ys, const float* zs, std::uint32_t i,
                   __m128 cx, __m128 cy, __m128 cz)
{
  const __m128 dx = _mm_sub_ps(_mm_loadu_ps(xs + i), cx);
  const __m128 dy = _mm_sub_ps(_mm_loadu_ps(ys + i), cy);
  const __m128 dz = _mm_sub_ps(_mm_loadu_ps(zs + i), cz);
  return _mm_add_ps(_mm_mul_ps(dx, dx),
                    _mm_add_ps(_mm_mul_ps(dy, dy), _mm_mul_ps(dz, dz)));
}

/** bpaBoxOutsideScalar() with SSE2 (\a q4 = q in lanes 0-2). \a lo and \a hi are read
 * four floats wide: the float after each must be readable (lane 3 is never used). */
inline bool
bpaBoxOutsideSse2(__m128 q4, const float* lo, const float* hi, float r2)
{
  const __m128 t = _mm_max_ps(
    _mm_max_ps(_mm_sub_ps(_mm_loadu_ps(lo), q4), _mm_sub_ps(q4, _mm_loadu_ps(hi))),
    _mm_setzero_ps());
  const __m128 s = _mm_mul_ps(t, t);
  const __m128 yz = _mm_add_ss(_mm_shuffle_ps(s, s, _MM_SHUFFLE(1, 1, 1, 1)),
                               _mm_shuffle_ps(s, s, _MM_SHUFFLE(2, 2, 2, 2)));
  return _mm_comigt_ss(_mm_add_ss(s, yz), _mm_set_ss(r2)) != 0;
}

/** bpaBoxHoldsScalar() with SSE2 (\a lo_q, \a hi_q in lanes 0-2; \a lo and \a hi read
 * four floats wide as in bpaBoxOutsideSse2()). */
inline bool
bpaBoxHoldsSse2(__m128 lo_q, __m128 hi_q, const float* lo, const float* hi)
{
  const __m128 in = _mm_and_ps(_mm_cmpgt_ps(lo_q, _mm_loadu_ps(lo)),
                               _mm_cmplt_ps(hi_q, _mm_loadu_ps(hi)));
  return (_mm_movemask_ps(in) & 7) == 7;
}
#endif // PCL_CONSENSUS_HAVE_SSE2

/** Bit l set when point i + l is within sqrt(\a limit) of the query (d² <= limit). */
inline unsigned
bpaInside4(const float* xs, const float* ys, const float* zs, std::uint32_t i,
           const BpaQuery4& q, float limit)
{
#if PCL_CONSENSUS_USE_SSE2
  return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(
    bpaDistance2x4Sse2(xs, ys, zs, i, q.cx, q.cy, q.cz), _mm_set1_ps(limit))));
#else
  float d2[4];
  bpaDistance2x4Scalar(xs, ys, zs, i, q.c, d2);
  return bpaMaskLe4Scalar(d2, limit);
#endif
}

/** Bit l set when point i + l is nearer to the query than sqrt(\a bound) (d² < bound);
 * when any is, \a d2 receives the four squared distances (else it is left as it was). */
inline unsigned
bpaCloser4(const float* xs, const float* ys, const float* zs, std::uint32_t i,
           const BpaQuery4& q, float bound, float d2[4])
{
#if PCL_CONSENSUS_USE_SSE2
  const __m128 d = bpaDistance2x4Sse2(xs, ys, zs, i, q.cx, q.cy, q.cz);
  const auto mask
    = static_cast<unsigned>(_mm_movemask_ps(_mm_cmplt_ps(d, _mm_set1_ps(bound))));
  if (mask != 0)
    _mm_storeu_ps(d2, d);
  return mask;
#else
  bpaDistance2x4Scalar(xs, ys, zs, i, q.c, d2);
  return bpaMaskLt4Scalar(d2, bound);
#endif
}

/** Squared distance from the query to the box [lo, hi] above \a r2 (box pruning).
 * \a lo and \a hi point at three floats, each followed by at least one readable float. */
inline bool
bpaBoxOutside(const BpaQuery4& q, const float* lo, const float* hi, float r2)
{
#if PCL_CONSENSUS_USE_SSE2
  return bpaBoxOutsideSse2(q.q4, lo, hi, r2);
#else
  return bpaBoxOutsideScalar(q.c, lo, hi, r2);
#endif
}

/** The box [lo_q, hi_q] lies strictly inside [lo, hi] (the climb's test); same reading
 * rule for \a lo and \a hi as bpaBoxOutside(). */
inline bool
bpaBoxHolds(const float lo_q[3], const float hi_q[3], const float* lo, const float* hi)
{
#if PCL_CONSENSUS_USE_SSE2
  return bpaBoxHoldsSse2(_mm_setr_ps(lo_q[0], lo_q[1], lo_q[2], 0.f),
                         _mm_setr_ps(hi_q[0], hi_q[1], hi_q[2], 0.f), lo, hi);
#else
  return bpaBoxHoldsScalar(lo_q, hi_q, lo, hi);
#endif
}

} // namespace detail
} // namespace pcl_consensus
