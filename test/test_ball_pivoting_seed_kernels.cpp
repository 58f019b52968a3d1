/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include "samplers/ball_pivoting_seed_kernels.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using namespace pcl_consensus::detail;

constexpr double kInsideScale = (1.0 - 1e-5) * (1.0 - 1e-5); // ball_pivoting.cpp's

/** A seed attempt as trySeed() sets it up: v far from the origin (float coordinates, as
 * the index holds them), candidates and near points around it at the scale of r, with
 * adversarial members: duplicates of candidates, points on v, collinear triples, points
 * on a candidate's ball sphere (a co-spherical pair partner), pairs exactly 2r apart. */
struct Attempt
{
  Eigen::Vector3d v;
  std::vector<Eigen::Vector3d> cands, near;
  double r;
};

Attempt
makeAttempt(std::mt19937& rng)
{
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9), count(0, 33);
  Attempt at;
  const double scale = std::pow(10.0, 3.0 * unit(rng)); // r from 1e-3 to 1e3
  at.r = scale;
  const Eigen::Vector3d origin(1e3 * unit(rng), 1e3 * unit(rng), 1e3 * unit(rng));
  const auto floatish
    = [](const Eigen::Vector3d& p) { return p.cast<float>().cast<double>(); };
  at.v = floatish(origin);
  const Eigen::Vector3d normal = Eigen::Vector3d(unit(rng), unit(rng), 1.0).normalized();
  const std::size_t n = static_cast<std::size_t>(count(rng));
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d p;
    switch (kind(rng)) {
      case 0: // duplicate of an earlier candidate, or of v
        p = at.cands.empty() ? at.v
                             : at.cands[static_cast<std::size_t>(i) % at.cands.size()];
        break;
      case 1: // on the line through v and an earlier candidate
        p = at.cands.empty() ? at.v : at.v + 2.0 * unit(rng) * (at.cands.back() - at.v);
        break;
      case 2: // 2r from the previous candidate
        p = at.cands.empty()
              ? at.v
              : at.cands.back()
                  + 2.0 * at.r
                      * Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).normalized();
        break;
      default: { // a noisy surface patch (thickness 0.3 r) around v
        const Eigen::Vector3d t(unit(rng), unit(rng), 0.3 * unit(rng));
        p = at.v + 1.5 * at.r * (t - t.dot(normal) * normal + t.z() * normal);
      }
    }
    at.cands.push_back(floatish(p));
  }
  for (std::size_t i = 0; i < 8; ++i)
    at.near.push_back(
      i < at.cands.size() && kind(rng) < 3
        ? at.cands[i]
        : floatish(
          at.v + 0.6 * at.r * Eigen::Vector3d(unit(rng), unit(rng), 0.3 * unit(rng))));
  return at;
}

void
relative(const Attempt& at, const std::vector<Eigen::Vector3d>& pts, BpaSeedPoints& out)
{
  out.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d d = pts[i] - at.v;
    out.set(i, d.x(), d.y(), d.z());
  }
}

/** The attempt's candidates and near points relative to v, and trySeed()'s test. */
BpaSeedTest
setUp(const Attempt& at, BpaSeedPoints& cands, BpaSeedPoints& near)
{
  relative(at, at.cands, cands);
  relative(at, at.near, near);
  const double r2 = at.r * at.r;
  return {r2, r2 * kInsideScale - 1e-6 * r2, 1e-6 * r2, &near};
}

/** A pairs kernel with the dispatcher's signature. */
using PairsFailKernel
  = void (*)(const BpaSeedPoints&, std::size_t, const BpaSeedTest&, std::uint8_t*);

/** The kernels compared with the scalar reference: the one the library calls
 * (bpaSeedPairsFail: SSE2 or scalar, as simd_config.h selects) and, wherever it is
 * compiled (every x86-64 build, PCL_CONSENSUS_SIMD on or off), the SSE2 kernel. */
std::vector<std::pair<const char*, PairsFailKernel>>
pairsFailKernels()
{
  std::vector<std::pair<const char*, PairsFailKernel>> k{
    {"bpaSeedPairsFail", &bpaSeedPairsFail}};
#if PCL_CONSENSUS_HAVE_SSE2
  k.emplace_back("bpaSeedPairsFailSse2", &bpaSeedPairsFailSse2);
#endif
  return k;
}

// Each kernel is the scalar reference, pair for pair (even and odd counts, lanes past
// the end never written).
TEST(BallPivotingSeedKernels, PairsFailKernelsEqualScalar)
{
  for (const auto& [name, kernel] : pairsFailKernels()) {
    SCOPED_TRACE(name);
    std::mt19937 rng(31);
    BpaSeedPoints cands, near;
    std::size_t fails = 0, total = 0;
    for (int trial = 0; trial < 4000; ++trial) {
      const Attempt at = makeAttempt(rng);
      const BpaSeedTest t = setUp(at, cands, near);
      const std::size_t n = cands.size();
      std::vector<std::uint8_t> fail(n + 1, 7);
      for (std::size_t i = 0; i < n; ++i) {
        kernel(cands, i, t, fail.data());
        for (std::size_t j = i + 1; j < n; ++j) {
          ASSERT_EQ(fail[j] != 0, bpaSeedPairFailsScalar(cands, i, j, t))
            << "trial " << trial << " pair " << i << "," << j;
          fails += fail[j];
          ++total;
        }
      }
      ASSERT_EQ(fail[n], 7) << "wrote past the end";
    }
    // Both verdicts occur often, so the comparison above can fail.
    EXPECT_GT(fails, total / 50);
    EXPECT_LT(fails, total - total / 50);
  }
}

// The pre-test only rejects pairs the exact seed tests reject: collinear ones, those
// whose circumradius is above r, and those whose both r-balls (centres from
// geometry::circumcenter in absolute coordinates, as trySeed() computes the chosen one)
// hold one of the near points strictly inside (the exact empty-ball test's limit).
TEST(BallPivotingSeedKernels, PreTestIsConservative)
{
  std::mt19937 rng(37);
  BpaSeedPoints cands, near;
  std::size_t checked = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const Attempt at = makeAttempt(rng);
    const BpaSeedTest t = setUp(at, cands, near);
    for (std::size_t i = 0; i < cands.size(); ++i)
      for (std::size_t j = i + 1; j < cands.size(); ++j) {
        if (!bpaSeedPairFailsScalar(cands, i, j, t))
          continue;
        const Eigen::Vector3d& a = at.cands[i];
        const Eigen::Vector3d& b = at.cands[j];
        const double r2 = t.r2;
        const Eigen::Vector3d cross = (a - at.v).cross(b - at.v);
        if (cross.norm() == 0.0)
          continue; // trySeed skips it too
        Eigen::Vector3d cc;
        if (!pcl_consensus::geometry::circumcenter(at.v, a, b, cc))
          continue;
        const double h2 = r2 - (cc - at.v).squaredNorm();
        if (h2 < 0.0)
          continue; // circumradius > r: trySeed rejects it
        const Eigen::Vector3d nh = cross.normalized();
        for (const double side : {1.0, -1.0}) {
          const Eigen::Vector3d centre = cc + side * std::sqrt(h2) * nh;
          bool inside = false;
          for (const Eigen::Vector3d& q : at.near)
            if (q != a && q != b && (q - centre).squaredNorm() < r2 * kInsideScale)
              inside = true;
          EXPECT_TRUE(inside) << "trial " << trial << " pair " << i << "," << j
                              << " side " << side;
        }
        ++checked;
      }
  }
  EXPECT_GT(checked, 1000u);
}

} // namespace
