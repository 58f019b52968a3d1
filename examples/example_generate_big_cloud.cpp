/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * A big synthetic scan for tiled meshing: a closed, star-shaped surface with detail at
 * three scales, sampled with a 4:1 density variation and noise along the normal, written
 * as a binary PLY with oriented normals.
 *
 *   example_generate_big_cloud OUT.ply [POINTS=5000000] [SEED=1]
 *
 * Then, for instance:
 *   /usr/bin/time -v pcl_consensus_mesh OUT.ply mesh.ply --method tiled --report r.json
 */
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

/** One plane wave of the radial displacement: amplitude · sin(frequency · (u·k) + phase).
 */
struct Wave
{
  Eigen::Vector3d k;
  double amplitude, frequency, phase;
};

/** Radial height over the unit sphere: 1 + Σ waves. Three scales (4 waves each): broad
 * lobes, medium ridges, fine ripples — each at most a few degrees of slope, so the
 * surface stays a graph over the sphere (closed, no self-intersection).
 */
class Surface
{
public:
  explicit Surface(std::mt19937_64& rng)
  {
    std::normal_distribution<double> g;
    std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
    const double amplitude[3] = {0.08, 0.015, 0.003};
    const double frequency[3] = {3.0, 13.0, 50.0};
    for (int s = 0; s < 3; ++s)
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector3d k(g(rng), g(rng), g(rng));
        waves_.push_back({k.normalized(), amplitude[s], frequency[s], phase(rng)});
      }
  }

  double height(const Eigen::Vector3d& u) const
  {
    double h = 1.0;
    for (const Wave& w : waves_)
      h += w.amplitude * std::sin(w.frequency * u.dot(w.k) + w.phase);
    return h;
  }

  /** Implicit F(x) = |x| − height(x/|x|): negative inside. */
  double implicit(const Eigen::Vector3d& x) const
  {
    const double r = x.norm();
    return r - height(x / r);
  }

  /** Outward unit normal: the gradient of F by central differences (6 evaluations). */
  Eigen::Vector3d normal(const Eigen::Vector3d& x) const
  {
    const double e = 1e-6;
    Eigen::Vector3d g;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[a] = e;
      g[a] = implicit(x + d) - implicit(x - d);
    }
    return g.normalized();
  }

private:
  std::vector<Wave> waves_;
};

} // namespace

int
main(int argc, char** argv)
{
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s OUT.ply [POINTS=5000000] [SEED=1]\n", argv[0]);
    return 2;
  }
  const long long n = argc > 2 ? std::atoll(argv[2]) : 5000000LL;
  const unsigned long long seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1ULL;
  if (n < 4 || n > 200000000LL) {
    std::fprintf(stderr, "%s: POINTS must be in [4, 200000000]\n", argv[0]);
    return 2;
  }
  std::mt19937_64 rng(seed);
  const Surface surface(rng);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Noise along the normal: 10% of the spacing of the densest part (surface area ≈ 4π,
  // a quarter of the samples rejected on average).
  const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
  const double sigma = 0.1 * spacing;

  pcl::PointCloud<pcl::PointNormal> cloud;
  cloud.reserve(static_cast<std::size_t>(n));
  while (static_cast<long long>(cloud.size()) < n) {
    const Eigen::Vector3d u = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    // Density varies 4:1 in bands around the z axis and 2:1 around the x axis.
    const double density = (0.25 + 0.75 * (0.5 + 0.5 * std::sin(7.0 * u.z())))
                           * (0.5 + 0.5 * (0.5 + 0.5 * std::cos(5.0 * u.x())));
    if (uniform(rng) > density)
      continue;
    Eigen::Vector3d x = u * surface.height(u);
    const Eigen::Vector3d nrm = surface.normal(x);
    x += sigma * g(rng) * nrm;
    pcl::PointNormal p;
    p.getVector3fMap() = x.cast<float>();
    p.getNormalVector3fMap() = nrm.cast<float>();
    cloud.push_back(p);
  }
  if (pcl::io::savePLYFileBinary(argv[1], cloud) != 0) {
    std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[1]);
    return 4;
  }
  std::printf("%zu points written to %s (spacing ~%.3g, noise sigma %.3g)\n",
              cloud.size(), argv[1], spacing, sigma);
  return 0;
}
