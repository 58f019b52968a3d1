/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "samplers/ball_pivoting_index_kernels.h"

#include <Eigen/Core>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace {

using namespace pcl_consensus::detail;

bool
sameBits(float a, float b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

/** A float coordinate: small multiples of 1/4 around \a centre (squared distances are
 * then exact, so points land exactly on a limit) or, one time in three, any float near
 * it at the scale \a scale. */
float
coordinate(std::mt19937& rng, float centre, float scale)
{
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  std::uniform_int_distribution<int> kind(0, 2), step(-8, 8);
  if (kind(rng) == 0)
    return centre + scale * unit(rng);
  return centre + 0.25f * static_cast<float>(step(rng));
}

/** The kernels' order for a squared distance, dx² + (dy² + dz²): Eigen's squaredNorm of
 * a Vector3f on x86-64 (no 2-float packet there), so the values the searches returned
 * before they were vectorised. Eigen with NEON reduces a Vector3f as (dx² + dy²) + dz²
 * (its 2-float half packet); the kernels keep their own order on every platform, which
 * is what makes the platforms agree. */
float
kernelOrderDistance2(const Eigen::Vector3f& p, const Eigen::Vector3f& c)
{
  const float dx = p.x() - c.x(), dy = p.y() - c.y(), dz = p.z() - c.z();
  return dx * dx + (dy * dy + dz * dz);
}

/** True when Eigen's squaredNorm of a Vector3f is known to sum in the kernels' order. */
#if defined(EIGEN_VECTORIZE_NEON)
constexpr bool kEigenVector3fOrderIsKernelOrder = false;
#else
constexpr bool kEigenVector3fOrderIsKernelOrder = true;
#endif

// The 4-wide distance tests the index calls (SSE2 or scalar, simd_config.h) select the
// points, and give the distances, of the plain loop in the kernels' order (Eigen's
// squaredNorm where it sums in that order).
TEST(BallPivotingIndexKernels, DistanceTestsEqualEigen)
{
  std::mt19937 rng(41);
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  std::vector<float> xs(8), ys(8), zs(8);
  std::size_t inside = 0, outside = 0, on_limit = 0;
  for (int trial = 0; trial < 50000; ++trial) {
    const float scale = std::pow(10.f, 3.f * unit(rng));
    // Integer centres: the quarter steps about them are then exact distances.
    const Eigen::Vector3f c(std::round(1e3f * unit(rng)), std::round(1e3f * unit(rng)),
                            std::round(1e3f * unit(rng)));
    for (int l = 0; l < 8; ++l) {
      xs[l] = coordinate(rng, c.x(), scale);
      ys[l] = coordinate(rng, c.y(), scale);
      zs[l] = coordinate(rng, c.z(), scale);
    }
    const float limit = trial % 2 ? 0.0625f * static_cast<float>(trial % 40)
                                  : scale * scale * (0.5f + unit(rng));
    const BpaQuery4 q(c.x(), c.y(), c.z());
    const std::uint32_t i = static_cast<std::uint32_t>(trial % 5);
    float d2[4] = {-1.f, -1.f, -1.f, -1.f};
    const unsigned le = bpaInside4(xs.data(), ys.data(), zs.data(), i, q, limit);
    const unsigned lt = bpaCloser4(xs.data(), ys.data(), zs.data(), i, q, limit, d2);
    float ref[4];
    bpaDistance2x4Scalar(xs.data(), ys.data(), zs.data(), i, q.c, ref);
    for (unsigned l = 0; l < 4; ++l) {
      const Eigen::Vector3f p(xs[i + l], ys[i + l], zs[i + l]);
      const float e = kernelOrderDistance2(p, c);
      ASSERT_TRUE(sameBits(e, ref[l])) << trial;
      if (kEigenVector3fOrderIsKernelOrder) {
        ASSERT_TRUE(sameBits((p - c).squaredNorm(), e)) << trial;
      }
      ASSERT_EQ((le >> l) & 1u, e <= limit ? 1u : 0u) << trial;
      ASSERT_EQ((lt >> l) & 1u, e < limit ? 1u : 0u) << trial;
      if (lt != 0) {
        ASSERT_TRUE(sameBits(d2[l], e)) << trial;
      }
      (e <= limit ? inside : outside) += 1;
      on_limit += e == limit;
    }
#if PCL_CONSENSUS_HAVE_SSE2
    // The SSE2 kernel itself, also where the library calls the scalar one.
    float v[4];
    _mm_storeu_ps(v, bpaDistance2x4Sse2(xs.data(), ys.data(), zs.data(), i,
                                        _mm_set1_ps(c.x()), _mm_set1_ps(c.y()),
                                        _mm_set1_ps(c.z())));
    for (int l = 0; l < 4; ++l)
      ASSERT_TRUE(sameBits(v[l], ref[l])) << trial;
#endif
  }
  // Both outcomes and exact ties with the limit occur often, so the test can fail.
  EXPECT_GT(inside, 10000u);
  EXPECT_GT(outside, 10000u);
  EXPECT_GT(on_limit, 80u);
}

// The box tests are boxDistance2(q, lo, hi) > r2 in the kernels' order (Eigen's
// (lo - q).cwiseMax(q - hi).cwiseMax(0).squaredNorm() where it sums in that order) and
// the plain strict containment, for queries inside, outside and on the faces of boxes.
TEST(BallPivotingIndexKernels, BoxTestsEqualEigen)
{
  std::mt19937 rng(43);
  std::uniform_real_distribution<float> unit(-1.f, 1.f);
  std::size_t pruned = 0, kept = 0, held = 0, not_held = 0, on_limit = 0,
              order_matters = 0;
  for (int trial = 0; trial < 50000; ++trial) {
    const float scale = std::pow(10.f, 3.f * unit(rng));
    const Eigen::Vector3f centre(std::round(1e3f * unit(rng)),
                                 std::round(1e3f * unit(rng)),
                                 std::round(1e3f * unit(rng)));
    // Four floats per box corner: the kernels may read one float past the three.
    float lo[4] = {0.f, 0.f, 0.f, 0.f}, hi[4] = {0.f, 0.f, 0.f, 0.f};
    float qc[3], lo_q[3], hi_q[3];
    for (int a = 0; a < 3; ++a) {
      const float u = coordinate(rng, centre[a], scale),
                  v = coordinate(rng, centre[a], scale);
      lo[a] = std::min(u, v);
      hi[a] = std::max(u, v);
      qc[a] = coordinate(rng, centre[a], scale);
      const float h
        = trial % 3 ? 0.25f * static_cast<float>(trial % 7) : scale * unit(rng);
      lo_q[a] = qc[a] - std::abs(h);
      hi_q[a] = qc[a] + std::abs(h);
    }
    const float r2 = trial % 2 ? 0.0625f * static_cast<float>(trial % 40)
                               : scale * scale * (0.5f + unit(rng));
    const Eigen::Vector3f q(qc[0], qc[1], qc[2]), elo(lo[0], lo[1], lo[2]),
      ehi(hi[0], hi[1], hi[2]);
    const Eigen::Vector3f t = (elo - q).cwiseMax(q - ehi).cwiseMax(0.f);
    const float d2 = t.x() * t.x() + (t.y() * t.y() + t.z() * t.z());
    if (kEigenVector3fOrderIsKernelOrder) {
      ASSERT_TRUE(sameBits(t.squaredNorm(), d2)) << trial;
    }
    const bool outside = d2 > r2;
    const bool holds = lo_q[0] > lo[0] && lo_q[1] > lo[1] && lo_q[2] > lo[2]
                       && hi_q[0] < hi[0] && hi_q[1] < hi[1] && hi_q[2] < hi[2];
    const BpaQuery4 query(qc[0], qc[1], qc[2]);
    ASSERT_EQ(bpaBoxOutside(query, lo, hi, r2), outside) << trial;
    ASSERT_EQ(bpaBoxOutsideScalar(qc, lo, hi, r2), outside) << trial;
    ASSERT_EQ(bpaBoxHolds(lo_q, hi_q, lo, hi), holds) << trial;
    ASSERT_EQ(bpaBoxHoldsScalar(lo_q, hi_q, lo, hi), holds) << trial;
#if PCL_CONSENSUS_HAVE_SSE2
    ASSERT_EQ(bpaBoxOutsideSse2(_mm_setr_ps(qc[0], qc[1], qc[2], 0.f), lo, hi, r2),
              outside)
      << trial;
    ASSERT_EQ(bpaBoxHoldsSse2(_mm_setr_ps(lo_q[0], lo_q[1], lo_q[2], 0.f),
                              _mm_setr_ps(hi_q[0], hi_q[1], hi_q[2], 0.f), lo, hi),
              holds)
      << trial;
#endif
    (outside ? pruned : kept) += 1;
    (holds ? held : not_held) += 1;
    on_limit += d2 == r2;
    // Limits one float step around the distance itself: there the order of the sum
    // decides (the test fails for (x² + y²) + z²).
    for (const float limit :
         {std::nextafter(d2, 0.f), d2, std::nextafter(d2, 2.f * d2)}) {
      const bool beyond = d2 > limit;
      ASSERT_EQ(bpaBoxOutside(query, lo, hi, limit), beyond) << trial;
#if PCL_CONSENSUS_HAVE_SSE2
      ASSERT_EQ(bpaBoxOutsideSse2(_mm_setr_ps(qc[0], qc[1], qc[2], 0.f), lo, hi, limit),
                beyond)
        << trial;
#endif
      order_matters
        += beyond != ((t.x() * t.x() + t.y() * t.y()) + t.z() * t.z() > limit);
    }
  }
  EXPECT_GT(pruned, 5000u);
  EXPECT_GT(kept, 5000u);
  EXPECT_GT(held, 150u);
  EXPECT_GT(not_held, 5000u);
  EXPECT_GT(on_limit, 40u);
  EXPECT_GT(order_matters, 100u);
}

} // namespace
