/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Roughness of a mesh over a reference cloud (computeRoughness, declared in
 * mesh_report.h): the same measure as shared/tools/roughness.py, on every face.
 */
#include "core/geometry.h"
#include "core/parallel.h"
#include <pcl_consensus/mesh_report.h>

#include <pcl/console/print.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include <Eigen/Eigenvalues>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace pcl_consensus {

namespace {

/** Angle in degrees between the unit face normal \a fn and the smallest principal axis
 * of the \a found reference points (oriented by their normals when \a normals is given,
 * else folded into [0°, 90°]). The checker's conventions: a zero-area face has a zero
 * normal and so 90°, as has a surface normal whose orientation is undecided (the
 * neighbours' normals sum to a vector orthogonal to it). */
double
faceAngle(const Eigen::Vector3d& fn, const pcl::Indices& found,
          const std::vector<Eigen::Vector3f>& ref,
          const std::vector<Eigen::Vector3f>* normals)
{
  // Centred covariance in double precision, as numpy computes it.
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  geometry::neighbourhoodScatter(ref, found, mean, cov);
  // The iterative solver: computeDirect() loses accuracy when two eigenvalues are close,
  // which the two in-plane ones of a regular grid are. ~1 µs, small next to the k-NN.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d sn = eig.eigenvectors().col(0); // eigenvalues ascending
  double c = fn.dot(sn);
  if (normals) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const pcl::index_t j : found) {
      const Eigen::Vector3f& n = (*normals)[j];
      if (n.allFinite())
        sum += n.cast<double>();
    }
    const double side = sum.dot(sn);
    c = side > 0.0 ? c : side < 0.0 ? -c : 0.0;
  } else
    c = std::abs(c);
  return std::acos(std::clamp(c, -1.0, 1.0)) * (180.0 / M_PI);
}

} // namespace

bool
computeRoughness(const std::vector<Eigen::Vector3f>& positions, const Triangles& faces,
                 const std::vector<Eigen::Vector3f>& reference,
                 const std::vector<Eigen::Vector3f>* reference_normals,
                 RoughnessStats& stats, const RoughnessOptions& options)
{
  stats = RoughnessStats();
  if (reference_normals && reference_normals->size() != reference.size()) {
    PCL_ERROR("[pcl_consensus::computeRoughness] %zu reference normals for %zu "
              "reference points.\n",
              reference_normals->size(), reference.size());
    return false;
  }
  for (const Triangle& t : faces)
    if (t[0] >= positions.size() || t[1] >= positions.size()
        || t[2] >= positions.size()) {
      PCL_ERROR("[pcl_consensus::computeRoughness] face index out of range.\n");
      return false;
    }
  if (faces.empty() || options.neighbours < 3) {
    PCL_ERROR("[pcl_consensus::computeRoughness] %s.\n",
              faces.empty() ? "no faces" : "fewer than 3 neighbours asked for");
    return false;
  }
  try {
    // Only finite reference points (and their normals) enter the tree.
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    std::vector<Eigen::Vector3f> ref;
    std::vector<Eigen::Vector3f> ref_normals;
    ref.reserve(reference.size());
    for (std::size_t i = 0; i < reference.size(); ++i)
      if (reference[i].allFinite()) {
        ref.push_back(reference[i]);
        if (reference_normals)
          ref_normals.push_back((*reference_normals)[i]);
      }
    if (ref.size() < 3) {
      PCL_ERROR("[pcl_consensus::computeRoughness] fewer than 3 finite reference "
                "points.\n");
      return false;
    }
    cloud->resize(ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i)
      (*cloud)[i].getVector3fMap() = ref[i];
    pcl::KdTreeFLANN<pcl::PointXYZ> tree(false); // order of the neighbours is irrelevant
    tree.setInputCloud(cloud);
    const int k = static_cast<int>(std::min<std::size_t>(options.neighbours, ref.size()));

    // A seeded sample when asked for: a partial Fisher–Yates shuffle driven by splitmix64
    // (the same faces on every platform), sorted back into face order for locality. Not
    // a stride: faces come out of the extraction in spatial runs, which a stride aliases
    // (200k of the 668k faces of a mesh of the bunny scans: median 26.38° by stride,
    // 26.52° seeded, 26.51° on every face).
    const std::size_t n_faces = faces.size();
    const bool sampled = options.max_faces > 0 && options.max_faces < n_faces;
    const std::size_t n_measured = sampled ? options.max_faces : n_faces;
    std::vector<std::uint32_t> chosen;
    if (sampled) {
      chosen.resize(n_faces);
      std::iota(chosen.begin(), chosen.end(), std::uint32_t(0));
      std::uint64_t state = 1;
      for (std::size_t i = 0; i < n_measured; ++i) {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        z ^= z >> 31;
        std::swap(chosen[i], chosen[i + z % (n_faces - i)]);
      }
      chosen.resize(n_measured);
      std::sort(chosen.begin(), chosen.end());
    }
    std::vector<double> angles(n_measured);
    const std::vector<Eigen::Vector3f>* normals
      = reference_normals ? &ref_normals : nullptr;
    const int nthreads = threadCount(options.threads, n_measured / 256 + 1);
#pragma omp parallel num_threads(nthreads)
    {
      pcl::Indices found;
      std::vector<float> d2;
      pcl::PointXYZ query;
#pragma omp for schedule(dynamic, 256)
      for (std::ptrdiff_t s = 0; s < static_cast<std::ptrdiff_t>(n_measured); ++s) {
        const std::size_t f = sampled ? chosen[s] : static_cast<std::size_t>(s);
        const Eigen::Vector3d a = positions[faces[f][0]].cast<double>(),
                              b = positions[faces[f][1]].cast<double>(),
                              c = positions[faces[f][2]].cast<double>();
        Eigen::Vector3d fn = (b - a).cross(c - a);
        const double len = fn.norm();
        const Eigen::Vector3d centroid = (a + b + c) / 3.0;
        if (!(len > 0.0) || !std::isfinite(len) || !centroid.allFinite()) {
          angles[s] = 90.0; // degenerate or non-finite face: no direction
          continue;
        }
        fn /= len;
        query.getVector3fMap() = centroid.cast<float>();
        if (tree.nearestKSearch(query, k, found, d2) < 3) {
          angles[s] = 90.0;
          continue;
        }
        angles[s] = faceAngle(fn, found, ref, normals);
      }
    }

    std::size_t over_45 = 0, over_90 = 0;
    for (const double a : angles) {
      over_45 += a > 45.0;
      over_90 += a > 90.0;
    }
    const double n = static_cast<double>(n_measured);
    stats.frac_over_45 = static_cast<double>(over_45) / n;
    stats.frac_over_90 = static_cast<double>(over_90) / n;
    // numpy's median: the mean of the two middle values of an even count.
    const std::size_t mid = n_measured / 2;
    std::nth_element(angles.begin(), angles.begin() + mid, angles.end());
    stats.median_deg = angles[mid];
    if (n_measured % 2 == 0)
      stats.median_deg
        = 0.5
          * (stats.median_deg + *std::max_element(angles.begin(), angles.begin() + mid));
    stats.faces_measured = n_measured;
    stats.oriented = reference_normals != nullptr;
  } catch (...) { // bad_alloc: never throw across the API
    stats = RoughnessStats();
    PCL_ERROR("[pcl_consensus::computeRoughness] out of memory.\n");
    return false;
  }
  return true;
}

} // namespace pcl_consensus
