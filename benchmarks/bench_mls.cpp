/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * bench_mls: MlsProjection beside pcl::MovingLeastSquares (order 2, SIMPLE projection,
 * normals, the parameters of projectMovingLeastSquares) on one cloud. Not a test: it
 * asserts nothing.
 *
 *   bench_mls [--repeat N] [--threads 1,2] [--radius R] [--no-pcl] CLOUD|--synthetic
 *
 * --synthetic: a seeded noisy sphere (200k points, radius 1, normal noise σ = 0.3 ×
 * spacing). The radius defaults to 2.5 × the median 6th-neighbour distance. Each call is
 * timed N times (default 3); the fastest wall-clock time and that run's process CPU time
 * (all threads) are printed per thread count. Then the agreement of our output with
 * PCL's single-thread output (PCL's multi-threaded run shares one MLSResult between its
 * threads, so it is compared too): position differences over the radius, normal angle
 * differences (up to sign), and whether our runs for different thread counts are
 * byte-identical. --no-pcl: time ours only (the agreement rows then compare with the
 * input).
 */
#include "pipeline/denoise.h"
#include "pipeline/mls_projection.h"
#include <pcl_consensus/cloud_io.h>

#include <cloud_generators.h>

#include <pcl/search/kdtree.h>
#include <pcl/surface/mls.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

struct MlsTiming
{
  double wall = 0.0, cpu = 0.0; ///< fastest run's wall clock and process CPU seconds
};

MlsTiming
timeRuns(int repeat, const std::function<void()>& f)
{
  MlsTiming best{1e30, 0.0};
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    f();
    const double wall
      = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (wall < best.wall)
      best = {wall, static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC};
  }
  return best;
}

/** PCL's MLS as projectMovingLeastSquares called it, mapped back to input order (points
 * PCL drops keep their input position and normal). */
void
pclMls(const Cloud::Ptr& input, double radius, unsigned threads, Cloud& out)
{
  pcl::MovingLeastSquares<pcl::PointNormal, pcl::PointNormal> mls;
  mls.setInputCloud(input);
  mls.setSearchMethod(pcl::search::KdTree<pcl::PointNormal>::Ptr(
    new pcl::search::KdTree<pcl::PointNormal>(false)));
  mls.setSearchRadius(radius);
  mls.setPolynomialOrder(2);
  mls.setComputeNormals(true);
  mls.setNumberOfThreads(threads);
  Cloud projected;
  mls.process(projected);
  out = *input;
  const auto& corr = mls.getCorrespondingIndices()->indices;
  for (std::size_t j = 0; j < projected.size(); ++j) {
    auto& q = out[static_cast<std::size_t>(corr[j])];
    q.getVector3fMap() = projected[j].getVector3fMap();
    q.getNormalVector3fMap() = projected[j].getNormalVector3fMap();
  }
}

void
printAgreement(const char* what, const Cloud& a, const Cloud& b, double radius)
{
  double max_d = 0.0, sum_d = 0.0, max_angle = 0.0, sum_angle = 0.0;
  std::size_t over_1e4 = 0, angle_n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d
      = (a[i].getVector3fMap() - b[i].getVector3fMap()).cast<double>().norm() / radius;
    max_d = std::max(max_d, d);
    sum_d += d;
    over_1e4 += d > 1e-4 ? 1 : 0;
    const Eigen::Vector3d na = a[i].getNormalVector3fMap().cast<double>().normalized();
    const Eigen::Vector3d nb = b[i].getNormalVector3fMap().cast<double>().normalized();
    if (!na.allFinite() || !nb.allFinite())
      continue;
    const double angle
      = std::atan2(na.cross(nb).norm(), std::abs(na.dot(nb))) * 180.0 / M_PI;
    max_angle = std::max(max_angle, angle);
    sum_angle += angle;
    ++angle_n;
  }
  std::printf("%-28s |d|/r max %.3g mean %.3g (%zu points > 1e-4 r); normal angle max "
              "%.3g° mean %.3g°\n",
              what, max_d, sum_d / static_cast<double>(a.size()), over_1e4, max_angle,
              sum_angle / static_cast<double>(std::max<std::size_t>(1, angle_n)));
}

Cloud::Ptr
noisySphere(std::size_t n, std::uint32_t seed)
{
  Cloud::Ptr cloud = pcl_consensus::test::evenSphere(n, 1.f, 0.f, seed);
  const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3 * spacing);
  for (auto& p : *cloud)
    p.getVector3fMap() += static_cast<float>(noise(rng)) * p.getNormalVector3fMap();
  return cloud;
}

} // namespace

int
main(int argc, char** argv)
{
  int repeat = 3;
  double radius = 0.0;
  std::vector<unsigned> threads{1, 2};
  std::string path;
  bool with_pcl = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--no-pcl")
      with_pcl = false;
    else if (a == "--radius" && i + 1 < argc)
      radius = std::atof(argv[++i]);
    else if (a == "--threads" && i + 1 < argc) {
      threads.clear();
      for (const char* t = argv[++i]; *t;) {
        threads.push_back(static_cast<unsigned>(std::strtoul(t, nullptr, 10)));
        t = std::strchr(t, ',') ? std::strchr(t, ',') + 1 : t + std::strlen(t);
      }
    } else
      path = a;
  }
  if (path.empty() || threads.empty()) {
    std::fprintf(stderr,
                 "usage: bench_mls [--repeat N] [--threads 1,2] [--radius R] [--no-pcl] "
                 "CLOUD|--synthetic\n");
    return 2;
  }
  Cloud::Ptr cloud(new Cloud);
  if (path == "--synthetic")
    cloud = noisySphere(200000, 7);
  else {
    pcl_consensus::CloudReadInfo info;
    if (!pcl_consensus::readCloud(path, *cloud, info)) {
      std::fprintf(stderr, "cannot read %s\n", path.c_str());
      return 1;
    }
  }
  const MlsTiming spacing = timeRuns(1, [&] {
    if (!(radius > 0.0))
      radius = 2.5 * pcl_consensus::medianNeighbourSpacing(*cloud);
  });
  std::printf(
    "%zu points, radius %.6g (medianNeighbourSpacing %.3f s wall, %.3f s CPU)\n",
    cloud->size(), radius, spacing.wall, spacing.cpu);
  std::printf("| method | threads | wall s | CPU s |\n|---|---|---|---|\n");
  std::vector<Cloud> pcl_out(threads.size()), ours_out(threads.size());
  std::vector<pcl_consensus::MlsFit> fits;
  for (std::size_t t = 0; t < threads.size(); ++t) {
    if (with_pcl) {
      const MlsTiming p
        = timeRuns(repeat, [&] { pclMls(cloud, radius, threads[t], pcl_out[t]); });
      std::printf("| pcl::MovingLeastSquares | %u | %.3f | %.3f |\n", threads[t], p.wall,
                  p.cpu);
    } else
      pcl_out[t] = *cloud;
    pcl_consensus::MlsProjection mls;
    mls.setSearchRadius(radius);
    mls.setNumberOfThreads(threads[t]);
    mls.setOrientLikeInput(false);
    const MlsTiming o
      = timeRuns(repeat, [&] { mls.project(*cloud, ours_out[t], &fits); });
    std::printf("| MlsProjection | %u | %.3f | %.3f |\n", threads[t], o.wall, o.cpu);
  }
  std::size_t counts[3] = {0, 0, 0};
  for (const auto f : fits)
    ++counts[static_cast<int>(f)];
  std::printf("fits: kept %zu, plane %zu, polynomial %zu\n", counts[0], counts[1],
              counts[2]);
  printAgreement("ours vs input", ours_out[0], *cloud, radius);
  printAgreement("PCL vs input", pcl_out[0], *cloud, radius);
  for (std::size_t t = 0; t < threads.size(); ++t) {
    const std::string ours = "ours " + std::to_string(threads[t]) + "t vs PCL "
                             + std::to_string(threads[0]) + "t";
    printAgreement(ours.c_str(), ours_out[t], pcl_out[0], radius);
    if (t > 0) {
      const std::string pcl = "PCL " + std::to_string(threads[t]) + "t vs PCL "
                              + std::to_string(threads[0]) + "t";
      printAgreement(pcl.c_str(), pcl_out[t], pcl_out[0], radius);
      const bool same = std::memcmp(ours_out[t].data(), ours_out[0].data(),
                                    sizeof(pcl::PointNormal) * ours_out[0].size())
                        == 0;
      std::printf("ours %ut byte-identical to ours %ut: %s\n", threads[t], threads[0],
                  same ? "yes" : "NO");
    }
  }
  return 0;
}
