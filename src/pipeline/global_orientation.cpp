/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * orientNormalsGlobally (docs/orientation.md): regions by a crease-aware spanning forest,
 * each region's side by visibility through a voxel grid, the regions' signs by a second
 * spanning forest over the region graph.
 */
#include "core/parallel.h"
#include "pipeline/normal_orientation.h"
#include "samplers/neighbour_graph.h"

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <new>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace pcl_consensus {

namespace {

/** Union-find whose members carry a parity (0: same orientation as the root, 1:
 * opposite); path compression keeps the parities relative to the new parent. */
class SignedSets
{
public:
  explicit SignedSets(std::size_t n) : parent_(n), parity_(n, 0), rank_(n, 0)
  {
    std::iota(parent_.begin(), parent_.end(), 0u);
  }
  std::uint32_t find(std::uint32_t x, std::uint8_t& parity)
  {
    std::uint32_t r = x;
    std::uint8_t acc = 0;
    while (parent_[r] != r) {
      acc ^= parity_[r];
      r = parent_[r];
    }
    parity = acc;
    for (std::uint32_t y = x; parent_[y] != y;) { // compress
      const std::uint32_t next = parent_[y];
      const std::uint8_t old = parity_[y];
      parent_[y] = r;
      parity_[y] = acc;
      acc ^= old;
      y = next;
    }
    return r;
  }
  /** Joins a and b with parity(a) ^ parity(b) == rel; false when already joined. */
  bool unite(std::uint32_t a, std::uint32_t b, std::uint8_t rel)
  {
    std::uint8_t pa = 0, pb = 0;
    std::uint32_t ra = find(a, pa), rb = find(b, pb);
    if (ra == rb)
      return false;
    if (rank_[ra] < rank_[rb])
      std::swap(ra, rb);
    parent_[rb] = ra;
    parity_[rb] = pa ^ pb ^ rel;
    if (rank_[ra] == rank_[rb])
      ++rank_[ra];
    return true;
  }

private:
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint8_t> parity_, rank_;
};

/** n_j reflected across the bisector plane of p_i p_j, against n_i: 1 for the two
 * sides of a symmetric fold (plane, sphere, 90° box crease, the two faces of a sheet
 * straight across), −1 for opposite orientations. Coincident points: n_i·n_j. */
float
foldAgreement(const Eigen::Vector3f& pi, const Eigen::Vector3f& ni,
              const Eigen::Vector3f& pj, const Eigen::Vector3f& nj)
{
  const Eigen::Vector3f d = pj - pi;
  const float l2 = d.squaredNorm();
  float a = ni.dot(nj);
  if (l2 > 1e-30f)
    a -= 2.f * ni.dot(d) * nj.dot(d) / l2;
  return std::max(-1.f, std::min(1.f, a));
}

struct Edge
{
  std::uint32_t a, b;
  float agreement; ///< signed fold agreement (negative: opposite orientation)
};

/** Edges in descending |agreement| by a counting sort on 1024 buckets (O(E)). */
std::vector<Edge>
sortByStrength(const std::vector<Edge>& edges)
{
  constexpr int kBuckets = 1024;
  std::vector<std::size_t> start(kBuckets + 1, 0);
  const auto bucket = [](float a) {
    return kBuckets - 1
           - std::min(kBuckets - 1, static_cast<int>(std::abs(a) * kBuckets));
  };
  for (const Edge& e : edges)
    ++start[bucket(e.agreement) + 1];
  for (int b = 0; b < kBuckets; ++b)
    start[b + 1] += start[b];
  std::vector<Edge> sorted(edges.size());
  for (const Edge& e : edges)
    sorted[start[bucket(e.agreement)]++] = e;
  return sorted;
}

/** Occupancy of the points' cells, dilated by one cell (6-neighbourhood) so that a ray
 * stepping cell by cell cannot slip through a sampled surface between its points. */
class VoxelGrid
{
public:
  VoxelGrid(const std::vector<Eigen::Vector3f>& points, float cell)
  {
    lo_ = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
    Eigen::Vector3f hi = -lo_;
    for (const Eigen::Vector3f& p : points) {
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    cell = std::max(cell, 1e-30f);
    for (;;) { // at most 2^26 cells (8 MB of bits): coarser cells for huge extents
      const Eigen::Vector3f ext = (hi - lo_) / cell;
      const double total = (double(ext.x()) + 5) * (ext.y() + 5) * (ext.z() + 5);
      if (total <= double(1 << 26))
        break;
      cell *= 1.26f;
    }
    cell_ = cell;
    lo_ -= Eigen::Vector3f::Constant(2.f * cell);
    for (int a = 0; a < 3; ++a)
      dims_[a] = static_cast<int>(std::floor((hi[a] - lo_[a]) / cell)) + 3;
    std::vector<std::uint64_t> raw(words(), 0);
    for (const Eigen::Vector3f& p : points) {
      const int x = coord(p, 0), y = coord(p, 1), z = coord(p, 2);
      set(raw, index(x, y, z));
    }
    occupied_ = raw;
    for (int z = 0; z < dims_[2]; ++z)
      for (int y = 0; y < dims_[1]; ++y)
        for (int x = 0; x < dims_[0]; ++x) {
          if (!get(raw, index(x, y, z)))
            continue;
          const int nb[6][3] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z},
                                {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
          for (const auto& q : nb)
            if (inside(q[0], q[1], q[2]))
              set(occupied_, index(q[0], q[1], q[2]));
        }
    raw_ = std::move(raw);
  }

  float cell() const { return cell_; }
  int dim(int a) const { return dims_[a]; }
  /** The undilated occupancy of cell (x, y, z). */
  bool rawAt(int x, int y, int z) const { return get(raw_, index(x, y, z)); }
  bool occupiedAt(const Eigen::Vector3f& p) const
  {
    const int x = coord(p, 0), y = coord(p, 1), z = coord(p, 2);
    return inside(x, y, z) && get(occupied_, index(x, y, z));
  }

  /** Walks the cells from \a o + t0·d along the unit direction \a d (Amanatides–Woo)
   * up to length \a t1: 1 when it leaves the grid without meeting an occupied cell, 0
   * when it meets one, 2 when it reaches t1 first. */
  int march(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t0, float t1,
            std::size_t* hit = nullptr) const
  {
    const Eigen::Vector3f s = (o + t0 * d - lo_) / cell_;
    int c[3], step[3];
    float t_max[3], t_delta[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int>(std::floor(s[a]));
      if (c[a] < 0 || c[a] >= dims_[a])
        return 1;
      if (d[a] > 0.f) {
        step[a] = 1;
        t_max[a] = (c[a] + 1 - s[a]) / d[a];
        t_delta[a] = 1.f / d[a];
      } else if (d[a] < 0.f) {
        step[a] = -1;
        t_max[a] = (s[a] - c[a]) / -d[a];
        t_delta[a] = -1.f / d[a];
      } else {
        step[a] = 0;
        t_max[a] = t_delta[a] = std::numeric_limits<float>::infinity();
      }
    }
    const float limit = (t1 - t0) / cell_;
    for (;;) {
      if (get(occupied_, index(c[0], c[1], c[2]))) {
        if (hit)
          *hit = index(c[0], c[1], c[2]);
        return 0;
      }
      const int a = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2)
                                        : (t_max[1] < t_max[2] ? 1 : 2);
      if (t_max[a] > limit)
        return 2;
      c[a] += step[a];
      if (c[a] < 0 || c[a] >= dims_[a])
        return 1;
      t_max[a] += t_delta[a];
    }
  }

  /** The cell of \a p (inside the grid: every point is). */
  std::size_t cellOf(const Eigen::Vector3f& p) const
  {
    return index(coord(p, 0), coord(p, 1), coord(p, 2));
  }
  /** The cell \a cell moved by one along axis \a a (sign \a s); false outside. */
  bool neighbour(std::size_t cell, int a, int s, std::size_t& out) const
  {
    int c[3] = {int(cell % dims_[0]), int((cell / dims_[0]) % dims_[1]),
                int(cell / (std::size_t(dims_[0]) * dims_[1]))};
    c[a] += s;
    if (!inside(c[0], c[1], c[2]))
      return false;
    out = index(c[0], c[1], c[2]);
    return true;
  }

private:
  std::size_t words() const
  {
    return (std::size_t(dims_[0]) * dims_[1] * dims_[2] + 63) / 64;
  }
  int coord(const Eigen::Vector3f& p, int a) const
  {
    return static_cast<int>(std::floor((p[a] - lo_[a]) / cell_));
  }
  bool inside(int x, int y, int z) const
  {
    return x >= 0 && y >= 0 && z >= 0 && x < dims_[0] && y < dims_[1] && z < dims_[2];
  }
  std::size_t index(int x, int y, int z) const
  {
    return (std::size_t(z) * dims_[1] + y) * dims_[0] + x;
  }
  static void set(std::vector<std::uint64_t>& bits, std::size_t i)
  {
    bits[i >> 6] |= std::uint64_t{1} << (i & 63);
  }
  static bool get(const std::vector<std::uint64_t>& bits, std::size_t i)
  {
    return (bits[i >> 6] >> (i & 63)) & 1u;
  }

  Eigen::Vector3f lo_;
  float cell_ = 1.f;
  int dims_[3] = {0, 0, 0};
  std::vector<std::uint64_t> raw_, occupied_;
};

/** Fibonacci points on the unit sphere. */
std::vector<Eigen::Vector3f>
sphereDirections(unsigned count)
{
  std::vector<Eigen::Vector3f> dirs(count);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (unsigned i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs[i] = Eigen::Vector3f(float(r * std::cos(golden * i)),
                              float(r * std::sin(golden * i)), float(z));
  }
  return dirs;
}

/** 2.5-D data: the share of occupied columns (x, y) whose occupied cells form one run
 * (gaps of ≥ 2 empty cells split runs) is at least 85%. O(cells). */
bool
seenFromAbove(const VoxelGrid& grid)
{
  std::size_t columns = 0, single = 0;
  for (int y = 0; y < grid.dim(1); ++y)
    for (int x = 0; x < grid.dim(0); ++x) {
      int runs = 0, gap = 2;
      for (int z = 0; z < grid.dim(2); ++z) {
        if (grid.rawAt(x, y, z)) {
          runs += gap >= 2 ? 1 : 0;
          gap = 0;
        } else
          ++gap;
      }
      columns += runs > 0 ? 1 : 0;
      single += runs == 1 ? 1 : 0;
    }
  return columns > 0 && single >= 0.85 * columns;
}

/** One region's evidence for its side (relative to its canonical normals). */
struct SideVote
{
  double escaped[2] = {0, 0}; ///< rays that escaped on the + and − side
  double rays[2] = {0, 0};
  double toward = 0, away = 0; ///< inside scenes: free sight lines to the centroid
};

bool
orientGlobally(pcl::PointCloud<pcl::PointNormal>& cloud,
               const GlobalOrientationOptions& o, GlobalOrientationStats& stats)
{
  std::vector<std::uint32_t> ids;
  std::vector<Eigen::Vector3f> all; // every finite point occludes
  ids.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!pcl::isFinite(cloud[i]))
      continue;
    all.push_back(cloud[i].getVector3fMap());
    if (validNormal(cloud[i]))
      ids.push_back(static_cast<std::uint32_t>(i));
  }
  stats.skipped = cloud.size() - ids.size();
  const auto n = static_cast<std::uint32_t>(ids.size());
  if (n == 0)
    return true;
  std::vector<Eigen::Vector3f> pts(n), nrm(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    pts[i] = cloud[ids[i]].getVector3fMap();
    nrm[i] = cloud[ids[i]].getNormalVector3fMap().normalized();
  }

  // 1. Regions: the maximum spanning forest by |fold agreement|, joined above crease.
  NeighbourGraph knn;
  const unsigned kk = std::min<unsigned>(o.k, n - 1);
  std::vector<Edge> edges;
  double cell = 0.0;
  if (kk > 0) {
    if (!knn.build(pts, kk, o.threads))
      return false;
    cell = knn.getMedianEdgeLength();
    edges.reserve(knn.getNumberOfEdges());
    for (std::uint32_t i = 0; i < n; ++i)
      for (const std::uint32_t* j = knn.begin(i); j != knn.end(i); ++j)
        if (*j > i)
          edges.push_back({i, *j, foldAgreement(pts[i], nrm[i], pts[*j], nrm[*j])});
    knn.clear();
    edges = sortByStrength(edges);
  }
  // Regions stay smooth: an edge joins only when the normals are also nearly parallel
  // (|n_i·n_j| ≥ crease), so no region crosses a crease or a PCA-blended edge; the fold
  // agreement gives the sign (right across a thin sheet, where n_i·n_j is −1).
  SignedSets sets(n);
  for (const Edge& e : edges) {
    if (std::abs(e.agreement) < o.crease)
      break;
    if (std::abs(nrm[e.a].dot(nrm[e.b])) >= o.crease)
      sets.unite(e.a, e.b, e.agreement < 0.f ? 1 : 0);
  }
  std::vector<std::uint32_t> region(n);
  std::vector<std::uint32_t> region_of_root(n, std::numeric_limits<std::uint32_t>::max());
  std::uint32_t regions = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint8_t parity = 0;
    const std::uint32_t r = sets.find(i, parity);
    if (region_of_root[r] == std::numeric_limits<std::uint32_t>::max())
      region_of_root[r] = regions++;
    region[i] = region_of_root[r];
    if (parity)
      nrm[i] = -nrm[i]; // canonical: consistent within the region
  }
  std::vector<std::uint32_t>().swap(region_of_root);
  stats.regions = regions;
  std::vector<std::uint32_t> first(regions + 1, 0), members(n);
  for (std::uint32_t i = 0; i < n; ++i)
    ++first[region[i] + 1];
  for (std::uint32_t r = 0; r < regions; ++r)
    first[r + 1] += first[r];
  {
    std::vector<std::uint32_t> fill(first.begin(), first.end() - 1);
    for (std::uint32_t i = 0; i < n; ++i)
      members[fill[region[i]]++] = i;
  }

  // Borders: the summed agreement (of the canonical normals) between two regions.
  std::unordered_map<std::uint64_t, double> border;
  for (const Edge& e : edges) {
    const std::uint32_t ra = region[e.a], rb = region[e.b];
    if (ra == rb)
      continue;
    const std::uint64_t key = (std::uint64_t(std::min(ra, rb)) << 32) | std::max(ra, rb);
    border[key] += foldAgreement(pts[e.a], nrm[e.a], pts[e.b], nrm[e.b]);
  }
  std::vector<Edge>().swap(edges);

  // 2. The scene and each region's side by visibility.
  if (!(cell > 0.0)) { // all points coincide: a tiny scale still separates nothing
    Eigen::Vector3f lo = pts[0], hi = pts[0];
    for (const Eigen::Vector3f& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    cell = std::max(1e-6, double((hi - lo).norm()) / 100.0);
  }
  const VoxelGrid grid(all, static_cast<float>(1.5 * cell));
  std::vector<Eigen::Vector3f>().swap(all);
  const float h = grid.cell();
  const bool above = seenFromAbove(grid);
  const std::vector<Eigen::Vector3f> dirs = sphereDirections(std::max(8u, o.directions));
  constexpr std::uint32_t kMinRegion = 8; // smaller regions follow their neighbours
  std::vector<std::uint32_t> samples;     // the points that cast rays
  std::vector<std::uint32_t> sample_region;
  for (std::uint32_t r = 0; r < regions; ++r) {
    const std::uint32_t size = first[r + 1] - first[r];
    if (size < kMinRegion)
      continue;
    const std::uint32_t count = std::min<std::uint32_t>(
      std::max(1u, o.samples), std::max<std::uint32_t>(1, size / kMinRegion));
    for (std::uint32_t s = 0; s < count; ++s) {
      // Evenly strided members, offset by half a stride: not the region's first point.
      const std::uint64_t at = (std::uint64_t(2 * s + 1) * size) / (2 * count);
      samples.push_back(members[first[r] + static_cast<std::uint32_t>(at)]);
      sample_region.push_back(r);
    }
  }
  // And the scene's own sample, evenly strided over all points (the scene rule reads
  // it; its votes count for their regions too).
  const std::size_t per_region = samples.size();
  constexpr std::uint32_t kSceneSamples = 2048;
  for (std::uint32_t s = 0, count = std::min(n, kSceneSamples); s < count; ++s) {
    const std::uint32_t i
      = static_cast<std::uint32_t>((std::uint64_t(2 * s + 1) * n) / (2 * count));
    if (first[region[i] + 1] - first[region[i]] < kMinRegion)
      continue;
    samples.push_back(i);
    sample_region.push_back(region[i]);
  }
  // Outside rays of every sample: per sample, escaped/cast on each side.
  const auto m = static_cast<std::int64_t>(samples.size());
  std::vector<float> esc(2 * samples.size(), 0.f), cast(2 * samples.size(), 0.f);
  const float skip = 2.5f * h; // leave the point's own (dilated) surface first
  const int threads = threadCount(o.threads, samples.size());
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (std::int64_t s = 0; s < m; ++s) {
    const std::uint32_t i = samples[s];
    for (const Eigen::Vector3f& d : dirs) {
      const float c = d.dot(nrm[i]);
      if (std::abs(c) < 0.5f || (above && d.z() < 0.2f))
        continue;
      const int side = c > 0.f ? 0 : 1;
      cast[2 * s + side] += 1.f;
      esc[2 * s + side] += grid.march(pts[i], d, skip / std::abs(c),
                                      std::numeric_limits<float>::infinity())
                               == 1
                             ? 1.f
                             : 0.f;
    }
  }
  // Per sample: the escaped share of each side's rays; per region, their means.
  std::vector<SideVote> votes(regions);
  for (std::int64_t s = 0; s < m; ++s) {
    SideVote& v = votes[sample_region[s]];
    for (int side = 0; side < 2; ++side) {
      const float c = cast[2 * s + side];
      v.escaped[side] += c > 0.f ? esc[2 * s + side] / c : 0.0;
      v.rays[side] += 1.0;
    }
  }
  const auto fraction = [](const SideVote& v, int side) {
    return v.rays[side] > 0 ? v.escaped[side] / v.rays[side] : 0.0;
  };
  // 3. The regions' signs: strongest evidence first, to the viewer node `regions`.
  struct Link
  {
    std::uint32_t a, b;
    std::uint8_t rel;
    double weight;
  };
  std::vector<Link> border_links;
  border_links.reserve(border.size());
  for (const auto& kv : border)
    if (kv.second != 0.0)
      border_links.push_back({static_cast<std::uint32_t>(kv.first >> 32),
                              static_cast<std::uint32_t>(kv.first & 0xffffffffu),
                              std::uint8_t(kv.second < 0.0), std::abs(kv.second)});
  const auto byWeight = [](const Link& x, const Link& y) {
    return x.weight > y.weight
           || (x.weight == y.weight && (x.a < y.a || (x.a == y.a && x.b < y.b)));
  };
  // Components no evidence reaches: the highest point faces up (the seed rule).
  const auto seed = [&](SignedSets& s) {
    std::vector<std::uint32_t> top(regions + 1,
                                   std::numeric_limits<std::uint32_t>::max());
    for (std::uint32_t i = 0; i < n; ++i) {
      std::uint8_t p = 0;
      const std::uint32_t root = s.find(region[i], p);
      if (top[root] == std::numeric_limits<std::uint32_t>::max()
          || pts[i].z() > pts[top[root]].z())
        top[root] = i;
    }
    std::uint8_t pv = 0;
    const std::uint32_t viewer_root = s.find(regions, pv);
    for (std::uint32_t root = 0; root <= regions; ++root) {
      const std::uint32_t i = top[root];
      if (i == std::numeric_limits<std::uint32_t>::max() || root == viewer_root)
        continue;
      s.unite(region[i], regions, std::uint8_t(nrm[i].z() < 0.f));
    }
  };
  /** The flips of the regions from the border links and these votes' margins. */
  const auto solve = [&](const std::vector<double>& margin, std::size_t* voted) {
    std::vector<Link> links = border_links;
    for (std::uint32_t r = 0; r < regions; ++r) {
      // Weak margins are ambiguity (a sheet seen from both sides), not evidence.
      const double weight = (first[r + 1] - first[r]) * (std::abs(margin[r]) - 0.1);
      if (weight > 0.0)
        links.push_back({r, regions, std::uint8_t(margin[r] < 0.0), weight});
    }
    std::sort(links.begin(), links.end(), byWeight);
    SignedSets chosen(regions + 1);
    for (const Link& l : links)
      if (chosen.unite(l.a, l.b, l.rel) && l.b == regions && voted)
        ++*voted;
    seed(chosen);
    std::vector<std::uint8_t> flip(regions, 0);
    std::uint8_t pv = 0;
    chosen.find(regions, pv);
    for (std::uint32_t r = 0; r < regions; ++r) {
      std::uint8_t p = 0;
      chosen.find(r, p);
      flip[r] = p ^ pv;
    }
    return flip;
  };
  std::vector<double> outside_margin(regions, 0.0);
  for (std::uint32_t r = 0; r < regions; ++r)
    outside_margin[r] = fraction(votes[r], 0) - fraction(votes[r], 1);
  std::size_t voted = 0;
  std::vector<std::uint8_t> flip = solve(outside_margin, &voted);

  // Seen from inside? The centroid is enclosed (≥ 85% of its rays blocked) and at
  // least 2% of the scene's samples lie inside the volume the outside-oriented surface
  // encloses: their rays meet decisively oriented regions from behind (furniture in a
  // room; a closed object holds no surface in its own volume). Then a region faces the
  // centroid where the sight line to it is free.
  bool inside = false;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  if (!above) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : pts)
      sum += p.cast<double>();
    centroid = (sum / n).cast<float>();
    std::size_t blocked = 0;
    for (const Eigen::Vector3f& d : dirs)
      blocked
        += grid.march(centroid, d, 0.f, std::numeric_limits<float>::infinity()) == 0;
    if (blocked >= 0.85 * dirs.size()) {
      std::vector<std::pair<std::size_t, std::uint32_t>> cells(n);
      for (std::uint32_t i = 0; i < n; ++i)
        cells[i] = {grid.cellOf(pts[i]), i};
      std::sort(cells.begin(), cells.end());
      const auto pointIn = [&cells](std::size_t cell) {
        const auto it = std::lower_bound(cells.begin(), cells.end(),
                                         std::make_pair(cell, std::uint32_t{0}));
        return it != cells.end() && it->first == cell
                 ? it->second
                 : std::numeric_limits<std::uint32_t>::max();
      };
      std::vector<std::uint8_t> decisive(regions);
      for (std::uint32_t r = 0; r < regions; ++r)
        decisive[r]
          = first[r + 1] - first[r] >= kMinRegion && std::abs(outside_margin[r]) >= 0.5;
      std::vector<std::uint8_t> enclosed(samples.size(), 0);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
      for (std::int64_t s = static_cast<std::int64_t>(per_region); s < m; ++s) {
        const std::uint32_t i = samples[s];
        std::size_t back = 0, front = 0, rays[2] = {0, 0}, escaped[2] = {0, 0};
        for (const Eigen::Vector3f& d : dirs) {
          const int half = d.dot(nrm[i]) > 0.f ? 0 : 1;
          ++rays[half];
          std::size_t cell = 0;
          const int got
            = grid.march(pts[i], d, skip, std::numeric_limits<float>::infinity(), &cell);
          if (got != 0) {
            escaped[half] += got == 1;
            continue;
          }
          std::uint32_t j = pointIn(cell);
          for (int a = 0; a < 6 && j == std::numeric_limits<std::uint32_t>::max(); ++a) {
            std::size_t next = 0;
            if (grid.neighbour(cell, a / 2, a % 2 ? 1 : -1, next))
              j = pointIn(next);
          }
          if (j == std::numeric_limits<std::uint32_t>::max() || region[j] == region[i]
              || !decisive[region[j]])
            continue;
          const float side = d.dot(nrm[j]) * (flip[region[j]] ? -1.f : 1.f);
          (side > 0.f ? back : front) += 1;
        }
        // Shut in on both sides, and what it meets it meets from behind.
        const bool shut = escaped[0] < 0.2 * rays[0] && escaped[1] < 0.2 * rays[1];
        enclosed[s]
          = shut && back + front >= dirs.size() / 8 && back >= 0.8 * (back + front);
      }
      std::size_t count = 0;
      for (std::size_t s = per_region; s < samples.size(); ++s)
        count += enclosed[s];
      inside = count >= 0.02 * static_cast<double>(samples.size() - per_region);
    }
  }
  if (inside) {
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (std::int64_t s = 0; s < m; ++s) {
      const std::uint32_t i = samples[s];
      const Eigen::Vector3f v = centroid - pts[i];
      const float dist = v.norm();
      esc[2 * s] = esc[2 * s + 1] = 0.f;
      if (!(dist > 3.f * skip))
        continue;
      const Eigen::Vector3f d = v / dist;
      const float c = d.dot(nrm[i]);
      if (std::abs(c) < 0.2f)
        continue;
      if (grid.march(pts[i], d, skip / std::abs(c), dist - h) == 2)
        esc[2 * s + (c > 0.f ? 0 : 1)] = 1.f;
    }
    for (std::int64_t s = 0; s < m; ++s) {
      votes[sample_region[s]].toward += esc[2 * s];
      votes[sample_region[s]].away += esc[2 * s + 1];
    }
    std::vector<double> inside_margin(regions, 0.0);
    for (std::uint32_t r = 0; r < regions; ++r) {
      const double seen = votes[r].toward + votes[r].away;
      inside_margin[r]
        = seen > 0 ? (votes[r].toward - votes[r].away) / std::max(seen, 2.0) : 0.0;
    }
    voted = 0;
    flip = solve(inside_margin, &voted);
  }
  stats.scene = above ? "2.5-d" : inside ? "inside" : "outside";
  stats.by_visibility = voted;
  // The seed rule alone (borders, then highest points): what propagation would give.
  const std::vector<std::uint8_t> legacy
    = solve(std::vector<double>(regions, 0.0), nullptr);
  for (std::uint32_t r = 0; r < regions; ++r)
    if (flip[r] != legacy[r]) {
      ++stats.regions_flipped;
      stats.points_flipped += first[r + 1] - first[r];
    }
  for (std::uint32_t i = 0; i < n; ++i)
    cloud[ids[i]].getNormalVector3fMap() = flip[region[i]] ? -nrm[i] : nrm[i];
  return true;
}

} // namespace

bool
orientNormalsGlobally(pcl::PointCloud<pcl::PointNormal>& cloud,
                      const GlobalOrientationOptions& options,
                      GlobalOrientationStats* stats)
{
  if (options.k == 0) {
    PCL_ERROR("[pcl_consensus::orientNormalsGlobally] k must be >= 1.\n");
    return false;
  }
  if (cloud.size() >= std::numeric_limits<std::uint32_t>::max()) {
    PCL_ERROR("[pcl_consensus::orientNormalsGlobally] too many points.\n");
    return false;
  }
  GlobalOrientationStats local;
  pcl::PointCloud<pcl::PointNormal> work;
  try {
    work = cloud;
    if (!orientGlobally(work, options, local))
      return false;
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::orientNormalsGlobally] out of memory (%zu points).\n",
              cloud.size());
    return false;
  } catch (const std::exception& e) {
    PCL_ERROR("[pcl_consensus::orientNormalsGlobally] %s\n", e.what());
    return false;
  }
  for (std::size_t i = 0; i < cloud.size(); ++i)
    cloud[i].getNormalVector3fMap() = work[i].getNormalVector3fMap();
  if (stats)
    *stats = local;
  return true;
}

} // namespace pcl_consensus
