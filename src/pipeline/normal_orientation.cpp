/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/normal_orientation.h"
#include "core/parallel.h"
#include "samplers/neighbour_graph.h"

#include <pcl/common/io.h>
#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>

#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/prim_minimum_spanning_tree.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <fstream>
#include <limits>
#include <locale>
#include <new>
#include <sstream>
#include <utility>
#include <vector>

namespace pcl_consensus {

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();

void
flip(pcl::PointNormal& p)
{
  p.normal_x = -p.normal_x;
  p.normal_y = -p.normal_y;
  p.normal_z = -p.normal_z;
}

float
dotNormals(const pcl::PointNormal& a, const pcl::PointNormal& b)
{
  return a.normal_x * b.normal_x + a.normal_y * b.normal_y + a.normal_z * b.normal_z;
}

struct EdgeWeight
{
  float weight;
};

using Graph
  = boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, EdgeWeight,
                                       boost::no_property, std::uint32_t, std::uint32_t>;

bool
orientByPropagation(pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k,
                    OrientationStats& stats)
{
  // The graph is over the points with valid normals only; `ids` maps back to the cloud.
  std::vector<std::uint32_t> ids;
  ids.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (validNormal(cloud[i]) && pcl::isFinite(cloud[i]))
      ids.push_back(static_cast<std::uint32_t>(i));
  stats.skipped = cloud.size() - ids.size();
  const auto n = static_cast<std::uint32_t>(ids.size());
  if (n == 0)
    return true;

  std::vector<Eigen::Vector3f> points(n);
  float z_min = std::numeric_limits<float>::max(), z_max = -z_min;
  for (std::uint32_t i = 0; i < n; ++i) {
    points[i] = cloud[ids[i]].getVector3fMap();
    z_min = std::min(z_min, points[i].z());
    z_max = std::max(z_max, points[i].z());
  }

  // The symmetrised k-NN graph (both directions of every edge, which is all Prim needs).
  NeighbourGraph knn;
  const unsigned kk = std::min<unsigned>(k, n - 1);
  if (kk > 0 && !knn.build(points, kk))
    return false;
  std::vector<Eigen::Vector3f>().swap(points);

  // Vertex n is the virtual root, joined to every point by a weight in [2, 3] (above any
  // real weight, which is ≤ 1): Prim from it takes each component's lowest-weight link,
  // i.e. its highest point, finishes that component through real edges, then the next.
  const std::size_t edge_count
    = 2 * (knn.getNumberOfEdges() + static_cast<std::size_t>(n));
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
  std::vector<EdgeWeight> weights;
  edges.reserve(edge_count);
  weights.reserve(edge_count);
  const float z_range = std::max(z_max - z_min, 1e-30f);
  for (std::uint32_t i = 0; i < n; ++i) {
    const pcl::PointNormal& pi = cloud[ids[i]];
    if (kk > 0)
      for (const std::uint32_t* j = knn.begin(i); j != knn.end(i); ++j) {
        edges.emplace_back(i, *j);
        weights.push_back(
          {std::max(0.f, 1.f - std::abs(dotNormals(pi, cloud[ids[*j]])))});
      }
    const float w_root = 2.f + (z_max - pi.z) / z_range;
    edges.emplace_back(n, i);
    weights.push_back({w_root});
    edges.emplace_back(i, n);
    weights.push_back({w_root});
  }
  knn.clear();

  const Graph graph(boost::edges_are_unsorted_multi_pass, edges.begin(), edges.end(),
                    weights.begin(), n + 1);
  std::vector<std::pair<std::uint32_t, std::uint32_t>>().swap(edges);
  std::vector<EdgeWeight>().swap(weights);

  std::vector<std::uint32_t> parent(n + 1);
  boost::prim_minimum_spanning_tree(
    graph, parent.data(),
    boost::root_vertex(n).weight_map(boost::get(&EdgeWeight::weight, graph)));

  // Children lists (CSR) in vertex order, then a breadth-first walk from the root so
  // every normal is fixed after its parent's.
  std::vector<std::uint32_t> first(n + 2, 0), child(n);
  for (std::uint32_t v = 0; v < n; ++v)
    ++first[parent[v] + 1];
  for (std::uint32_t v = 0; v <= n; ++v)
    first[v + 1] += first[v];
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::uint32_t v = 0; v < n; ++v)
      child[fill[parent[v]]++] = v;
  }
  std::vector<std::uint32_t> queue;
  queue.reserve(n + 1);
  queue.push_back(n);
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::uint32_t u = queue[head];
    for (std::uint32_t e = first[u]; e < first[u + 1]; ++e) {
      const std::uint32_t v = child[e];
      pcl::PointNormal& pv = cloud[ids[v]];
      if (u == n) {
        ++stats.components;
        // Seed: the component's highest point; its outward normal points up.
        if (pv.normal_z < 0.f) {
          flip(pv);
          ++stats.flipped;
        }
      } else if (dotNormals(pv, cloud[ids[u]]) < 0.f) {
        flip(pv);
        ++stats.flipped;
      }
      queue.push_back(v);
    }
  }
  return true;
}

} // namespace

std::size_t
countInvalidNormals(const pcl::PointCloud<pcl::PointNormal>& cloud)
{
  std::size_t bad = 0;
  for (const pcl::PointNormal& p : cloud)
    bad += validNormal(p) ? 0 : 1;
  return bad;
}

std::size_t
normalizeNormals(pcl::PointCloud<pcl::PointNormal>& cloud)
{
  std::size_t bad = 0;
  for (pcl::PointNormal& p : cloud) {
    if (!validNormal(p)) {
      p.normal_x = p.normal_y = p.normal_z = kNaN;
      ++bad;
      continue;
    }
    const float inv = 1.f
                      / std::sqrt(p.normal_x * p.normal_x + p.normal_y * p.normal_y
                                  + p.normal_z * p.normal_z);
    p.normal_x *= inv;
    p.normal_y *= inv;
    p.normal_z *= inv;
  }
  return bad;
}

bool
estimateNormals(pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k, unsigned threads)
{
  if (cloud.size() < 3 || k < 3) {
    PCL_ERROR("[pcl_consensus::estimateNormals] need at least 3 points and k >= 3 (have "
              "%zu points, k = %u).\n",
              cloud.size(), k);
    return false;
  }
  try {
    pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::copyPointCloud(cloud, *xyz);
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne(
      static_cast<unsigned>(threadCount(threads, cloud.size())));
    ne.setInputCloud(xyz);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(
      new pcl::search::KdTree<pcl::PointXYZ>(false)));
    ne.setKSearch(static_cast<int>(std::min<std::size_t>(k, cloud.size())));
    // The viewpoint flip inside PCL is meaningless here: orientation is a separate step.
    ne.setViewPoint(0.f, 0.f, 0.f);
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    if (normals.size() != cloud.size()) {
      PCL_ERROR("[pcl_consensus::estimateNormals] normal estimation failed.\n");
      return false;
    }
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      cloud[i].normal_x = normals[i].normal_x;
      cloud[i].normal_y = normals[i].normal_y;
      cloud[i].normal_z = normals[i].normal_z;
      cloud[i].curvature = normals[i].curvature;
    }
  } catch (const std::exception& e) {
    PCL_ERROR("[pcl_consensus::estimateNormals] %s\n", e.what());
    return false;
  }
  normalizeNormals(cloud);
  return true;
}

void
orientNormalsTowardViewpoint(pcl::PointCloud<pcl::PointNormal>& cloud,
                             const Eigen::Vector3f& viewpoint)
{
  for (pcl::PointNormal& p : cloud) {
    if (!validNormal(p))
      continue;
    const Eigen::Vector3f to_view = viewpoint - p.getVector3fMap();
    if (to_view.dot(p.getNormalVector3fMap()) < 0.f)
      flip(p);
  }
}

std::size_t
orientNormalsTowardViewpoints(pcl::PointCloud<pcl::PointNormal>& cloud,
                              const std::vector<ScanPosition>& positions,
                              const std::vector<std::uint32_t>* input_indices)
{
  std::size_t oriented = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    pcl::PointNormal& p = cloud[i];
    if (!validNormal(p))
      continue;
    const std::uint64_t index = input_indices && i < input_indices->size()
                                  ? std::uint64_t{(*input_indices)[i]}
                                  : std::uint64_t{i};
    bool ranged = false; // a range holding the point restricts the candidates to ranges
    for (const ScanPosition& s : positions)
      ranged = ranged || (s.has_range && index >= s.first && index <= s.last);
    float best = -1.f, side = 0.f;
    for (const ScanPosition& s : positions) {
      if (ranged ? !(s.has_range && index >= s.first && index <= s.last) : s.has_range)
        continue;
      const Eigen::Vector3f v = s.position - p.getVector3fMap();
      const float r2 = v.squaredNorm();
      const float c = v.dot(p.getNormalVector3fMap());
      // Sampling density of a scanner at v: |cos| / r², i.e. |n·v| / r³.
      const float density = r2 > 0.f ? std::abs(c) / (r2 * std::sqrt(r2)) : 0.f;
      if (density > best) {
        best = density;
        side = c;
      }
    }
    if (best < 0.f)
      continue;
    if (side < 0.f)
      flip(p);
    ++oriented;
  }
  return oriented;
}

bool
readScanPositions(const std::string& path, std::vector<ScanPosition>& positions,
                  std::string& error)
{
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot open the scan positions file";
    return false;
  }
  std::vector<ScanPosition> read;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#')
      continue;
    std::istringstream fields(line);
    fields.imbue(std::locale::classic());
    ScanPosition s;
    double x = 0, y = 0, z = 0;
    if (!(fields >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y)
        || !std::isfinite(z)) {
      error = path + ":" + std::to_string(number) + ": expected 'x y z [first last]'";
      return false;
    }
    s.position = Eigen::Vector3f(float(x), float(y), float(z));
    long long first = 0, last = 0;
    if (fields >> first) {
      if (!(fields >> last) || first < 0 || last < first) {
        error = path + ":" + std::to_string(number)
                + ": expected a point range 'first last' with 0 <= first <= last";
        return false;
      }
      s.has_range = true;
      s.first = static_cast<std::uint64_t>(first);
      s.last = static_cast<std::uint64_t>(last);
    }
    std::string rest;
    if (fields >> rest) {
      error = path + ":" + std::to_string(number) + ": expected 'x y z [first last]'";
      return false;
    }
    read.push_back(s);
  }
  if (read.empty()) {
    error = path + ": no scan position in the file";
    return false;
  }
  positions.swap(read);
  return true;
}

bool
orientNormalsByPropagation(pcl::PointCloud<pcl::PointNormal>& cloud, unsigned k,
                           OrientationStats* stats)
{
  OrientationStats local;
  if (k == 0) {
    PCL_ERROR("[pcl_consensus::orientNormalsByPropagation] k must be >= 1.\n");
    return false;
  }
  if (cloud.size() >= std::numeric_limits<std::uint32_t>::max()) {
    PCL_ERROR("[pcl_consensus::orientNormalsByPropagation] too many points.\n");
    return false;
  }
  // Work on a copy of the normals so a failure leaves them untouched.
  pcl::PointCloud<pcl::PointNormal> work;
  try {
    work = cloud;
    if (!orientByPropagation(work, k, local))
      return false;
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::orientNormalsByPropagation] out of memory (%zu points, k "
              "= %u).\n",
              cloud.size(), k);
    return false;
  } catch (const std::exception& e) {
    PCL_ERROR("[pcl_consensus::orientNormalsByPropagation] %s\n", e.what());
    return false;
  }
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud[i].normal_x = work[i].normal_x;
    cloud[i].normal_y = work[i].normal_y;
    cloud[i].normal_z = work[i].normal_z;
  }
  if (stats)
    *stats = local;
  return true;
}

std::size_t
normalsFromFaces(pcl::PointCloud<pcl::PointNormal>& cloud, const Triangles& faces)
{
  std::vector<Eigen::Vector3d> sum(cloud.size(), Eigen::Vector3d::Zero());
  for (const Triangle& t : faces) {
    if (t.v[0] >= cloud.size() || t.v[1] >= cloud.size() || t.v[2] >= cloud.size())
      continue;
    const Eigen::Vector3d a = cloud[t.v[0]].getVector3fMap().cast<double>();
    const Eigen::Vector3d n = (cloud[t.v[1]].getVector3fMap().cast<double>() - a)
                                .cross(cloud[t.v[2]].getVector3fMap().cast<double>() - a);
    if (!n.allFinite())
      continue;
    for (const VertexIndex v : t.v)
      sum[v] += n;
  }
  std::size_t given = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double len = sum[i].norm();
    const bool ok = len > 0.0 && std::isfinite(len);
    cloud[i].getNormalVector3fMap()
      = ok ? (sum[i] / len).cast<float>().eval() : Eigen::Vector3f::Constant(kNaN);
    given += ok ? 1 : 0;
  }
  return given;
}

std::size_t
orientNormalsLike(pcl::PointCloud<pcl::PointNormal>& cloud,
                  const pcl::PointCloud<pcl::PointNormal>& reference)
{
  if (cloud.size() != reference.size())
    return 0;
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (validNormal(cloud[i]) && validNormal(reference[i])
        && dotNormals(cloud[i], reference[i]) < 0.f) {
      flip(cloud[i]);
      ++flipped;
    }
  return flipped;
}

} // namespace pcl_consensus
