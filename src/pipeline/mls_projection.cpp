/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/mls_projection.h"

#include "point_grid.h"

#include <pcl/common/eigen.h>
#include <pcl/console/print.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace pcl_consensus {

namespace {

/** The MLS surface through \a nb (q's neighbours, q included) and q's place on it:
 * PCL's computeMLSSurface + projectQueryPoint(SIMPLE) for order 2. Returns how the point
 * was placed; position and normal are written unless kept. */
MlsFit
mlsProjectOnePoint(const Eigen::Vector3f& q_in, const std::vector<Eigen::Vector3f>& nb,
                   double r2, Eigen::Vector3d& position, Eigen::Vector3d& normal)
{
  const std::size_t m = nb.size();
  if (m < 3)
    return MlsFit::kept;
  // Unweighted centroid and scatter (pcl::compute3DCentroid, computeCovarianceMatrix).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : nb)
    centroid += p.cast<double>();
  centroid /= static_cast<double>(m);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : nb) {
    const Eigen::Vector3d d = p.cast<double>() - centroid;
    cov(0, 0) += d.x() * d.x();
    cov(0, 1) += d.x() * d.y();
    cov(0, 2) += d.x() * d.z();
    cov(1, 1) += d.y() * d.y();
    cov(1, 2) += d.y() * d.z();
    cov(2, 2) += d.z() * d.z();
  }
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  double eigenvalue = 0.0;
  Eigen::Vector3d n;
  pcl::eigen33(cov, eigenvalue, n);
  if (!n.allFinite())
    return MlsFit::kept;
  const Eigen::Vector3d q = q_in.cast<double>();
  const Eigen::Vector3d mean = q - (q.dot(n) - n.dot(centroid)) * n;
  position = mean;
  normal = n;
  if (m < 6)
    return MlsFit::plane;
  const Eigen::Vector3d v_axis = n.unitOrthogonal();
  const Eigen::Vector3d u_axis = n.cross(v_axis);
  // Weighted normal equations of the height f(u, v) over the basis PCL's loop builds,
  // b = (1, v, v², u, uv, u²): A = Σ w b bᵀ holds only the 15 weighted moments
  // Σ w uⁱ vʲ (i + j ≤ 4), so those are summed (one vector add per neighbour, which the
  // compiler vectorises) with the 6 right-hand sides Σ w f b, and A is filled after.
  enum
  {
    k1,
    kV,
    kV2,
    kU,
    kUV,
    kU2,
    kV3,
    kUV2,
    kU2V,
    kU3,
    kV4,
    kUV3,
    kU2V2,
    kU3V,
    kU4,
    kF,
    kSums = kF + 6 + 1 // padded to an even count
  };
  Eigen::Matrix<double, kSums, 1> sums = Eigen::Matrix<double, kSums, 1>::Zero();
  Eigen::Matrix<double, kSums, 1> t = Eigen::Matrix<double, kSums, 1>::Zero();
  for (const auto& p : nb) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    const double u = d.dot(u_axis), v = d.dot(v_axis), f = d.dot(n);
    t[k1] = std::exp(-d.squaredNorm() / r2);
    t[kV] = t[k1] * v;
    t[kV2] = t[kV] * v;
    t[kU] = t[k1] * u;
    t[kUV] = t[kU] * v;
    t[kU2] = t[kU] * u;
    t[kV3] = t[kV2] * v;
    t[kUV2] = t[kUV] * v;
    t[kU2V] = t[kU2] * v;
    t[kU3] = t[kU2] * u;
    t[kV4] = t[kV3] * v;
    t[kUV3] = t[kUV2] * v;
    t[kU2V2] = t[kU2V] * v;
    t[kU3V] = t[kU3] * v;
    t[kU4] = t[kU3] * u;
    t.segment<6>(kF) = f * t.head<6>();
    sums += t;
  }
  // Upper triangle of A from the moments (row i, column j ≥ i of b_i b_j).
  static constexpr int moment[6][6]
    = {{k1, kV, kV2, kU, kUV, kU2},    {0, kV2, kV3, kUV, kUV2, kU2V},
       {0, 0, kV4, kUV2, kUV3, kU2V2}, {0, 0, 0, kU2, kU2V, kU3},
       {0, 0, 0, 0, kU2V2, kU3V},      {0, 0, 0, 0, 0, kU4}};
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero(); // LLT copies all
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j)
      a(i, j) = sums[moment[i][j]];
  const Eigen::Matrix<double, 6, 1> rhs = sums.segment<6>(kF);
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>, Eigen::Upper> llt(a);
  if (llt.info() != Eigen::Success)
    return MlsFit::plane;
  const Eigen::Matrix<double, 6, 1> c = llt.solve(rhs);
  if (!c.allFinite())
    return MlsFit::plane;
  position = mean + c[0] * n;
  normal = (n - c[3] * u_axis - c[1] * v_axis).normalized();
  return MlsFit::polynomial;
}

} // namespace

bool
MlsProjection::project(const Cloud& input, Cloud& output, std::vector<MlsFit>* fits) const
{
  if (!(radius_ > 0.0) || !std::isfinite(radius_)) {
    PCL_ERROR("[pcl_consensus::MlsProjection::project] Invalid search radius (%g).\n",
              radius_);
    output.clear();
    return false;
  }
  if (input.empty() || input.size() >= std::numeric_limits<std::uint32_t>::max()) {
    PCL_ERROR("[pcl_consensus::MlsProjection::project] Input has %zu points.\n",
              input.size());
    output.clear();
    return false;
  }
  if (&input == &output) {
    const Cloud copy(input);
    return project(copy, output, fits);
  }
  PointGrid grid;
  grid.build(input, radius_);
  output = input;
  if (fits)
    fits->assign(input.size(), MlsFit::kept);
  // The cell range is padded by float rounding so a candidate that the float distance
  // test accepts is never outside the scanned cells.
  const float radius_f = static_cast<float>(radius_) * (1.f + 1e-5f);
  const float r2f = static_cast<float>(radius_ * radius_);
  const double r2 = radius_ * radius_;
  const auto& order = grid.points();
  const auto count = static_cast<std::ptrdiff_t>(order.size());
  const int threads = threads_ == 0 ? omp_get_max_threads() : static_cast<int>(threads_);
#pragma omp parallel num_threads(threads)
  {
    // Per-thread neighbour buffer: grows to the largest neighbourhood, then reused.
    std::vector<Eigen::Vector3f> nb;
    nb.reserve(256);
    // Grid order: consecutive points share most candidates (cache); any order gives the
    // same result since each point reads only the input.
#pragma omp for schedule(dynamic, 512)
    for (std::ptrdiff_t s = 0; s < count; ++s) {
      const PointGrid::Point& g = order[static_cast<std::size_t>(s)];
      const Eigen::Vector3f q(g.x, g.y, g.z);
      grid.radiusSearch(q.array(), radius_f, r2f, nb);
      Eigen::Vector3d position, normal;
      const MlsFit fit = mlsProjectOnePoint(q, nb, r2, position, normal);
      if (fits)
        (*fits)[g.index] = fit;
      if (fit == MlsFit::kept)
        continue;
      pcl::PointNormal& out = output[g.index];
      out.getVector3fMap() = position.cast<float>();
      Eigen::Vector3f nf = normal.cast<float>();
      const Eigen::Vector3f previous = input[g.index].getNormalVector3fMap();
      if (orient_ && previous.allFinite() && nf.dot(previous) < 0.f)
        nf = -nf;
      out.getNormalVector3fMap() = nf;
    }
  }
  return true;
}

} // namespace pcl_consensus
