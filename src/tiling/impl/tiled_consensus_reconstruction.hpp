/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "core/disjoint_sets.h"
#include "core/parallel.h"
#include "core/triangle_clash_filter.h"
#include "reconstruction/impl/consensus_reconstruction.hpp"
#include "tiling/seam_zipper.h"
#include <pcl_consensus/export.h>
#include <pcl_consensus/manifold_builder.h>
#include <pcl_consensus/mesh_list_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include <pcl/common/time.h>
#include <pcl/console/print.h>

#include <omp.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

namespace pcl_consensus {

template <typename PointNT>
TiledConsensusReconstruction<PointNT>::TiledConsensusReconstruction()
{
  check_tree_ = false; // cells and bands build their own search structures
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::meshRegion(
  const Factory& factory, const std::vector<std::uint32_t>& points,
  const Triangles& constraints, const std::vector<Triangles>& given, Triangles& out,
  std::vector<float>& out_scores) const
{
  if (points.size() < 3)
    return true;
  TileJob job;
  makeRegionJob(points, constraints, given, job);
  TileJobResult result;
  if (!solveRegionJob(factory, job, result))
    return false;
  appendGlobal(job.global, result, out, out_scores);
  return true;
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::makeRegionJob(
  const std::vector<std::uint32_t>& points, const Triangles& constraints,
  const std::vector<Triangles>& given, TileJob& job) const
{
  static_assert(std::is_trivially_copyable<PointNT>::value,
                "a region's points travel as their bytes");
  // Local cloud: the region's points first (the samplers' indices), then the constraint
  // vertices outside the region, which only constraints may use.
  std::unordered_map<std::uint32_t, std::uint32_t> local;
  local.reserve(points.size() * 2);
  std::vector<std::uint32_t>& global = job.global;
  global = points;
  for (std::uint32_t i = 0; i < points.size(); ++i)
    local.emplace(points[i], i);
  const auto toLocal = [&](const Triangle& t) {
    Triangle l;
    for (int k = 0; k < 3; ++k) {
      const auto it = local.emplace(t.v[k], static_cast<std::uint32_t>(global.size()));
      if (it.second)
        global.push_back(t.v[k]);
      l.v[k] = it.first->second;
    }
    return l;
  };
  job.constraints.clear();
  job.constraints.reserve(constraints.size());
  for (const Triangle& t : constraints)
    job.constraints.push_back(toLocal(t));
  job.given.assign(given.size(), {});
  for (std::size_t g = 0; g < given.size(); ++g)
    for (const Triangle& t : given[g])
      job.given[g].push_back(toLocal(t)); // given triangles use region points only
  job.region = static_cast<std::uint32_t>(points.size());
  job.count = static_cast<std::uint32_t>(global.size());
  job.points.resize(global.size() * sizeof(PointNT));
  for (std::size_t i = 0; i < global.size(); ++i)
    std::memcpy(job.points.data() + i * sizeof(PointNT), &(*input_)[global[i]],
                sizeof(PointNT));
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::solveRegionJob(const Factory& factory,
                                                      const TileJob& job,
                                                      TileJobResult& out) const
{
  if (job.region < 3)
    return true;
  typename PointCloud::Ptr cloud(new PointCloud);
  cloud->resize(job.count);
  std::memcpy(static_cast<void*>(cloud->data()), job.points.data(),
              std::size_t{job.count} * sizeof(PointNT));
  pcl::IndicesPtr region(new pcl::Indices(job.region));
  for (std::size_t i = 0; i < job.region; ++i)
    (*region)[i] = static_cast<pcl::index_t>(i);

  const typename CellReconstruction::Ptr rec = factory();
  if (!rec)
    return false;
  rec->setInputCloud(cloud);
  rec->setIndices(region);
  rec->setConstraints(job.constraints);
  if (!job.given.empty()) {
    // The given meshes vote beside the reconstruction's own samplers.
    if (rec->getSamplers().empty())
      rec->addSampler(CellReconstruction::makeDefaultSampler());
    rec->addSampler(std::make_shared<MeshListSampler<PointNT>>(job.given));
  }
  PointCloud unused;
  std::vector<pcl::Vertices> polygons;
  rec->reconstruct(unused, polygons);
  const ExtractionStats& st = rec->getExtractionStats();
  if (st.constraints_rejected > 0) {
    // Cannot happen for constraints taken from a manifold mesh; if it does, adding the
    // band's triangles could break the global mesh, so the band stays open instead.
    PCL_WARN("[pcl_consensus::%s::reconstruct] a band rejected %zu constraints; its "
             "triangles are dropped.\n",
             getClassName().c_str(), st.constraints_rejected);
    return true;
  }
  const Triangles& tris = rec->getTriangles();
  const std::vector<float>& scores = rec->getFaceScores();
  out.tris.assign(tris.begin() + static_cast<std::ptrdiff_t>(st.constraints_added),
                  tris.end());
  out.scores.assign(scores.begin() + static_cast<std::ptrdiff_t>(st.constraints_added),
                    scores.end());
  // The closers are no sample's triangles: like the extraction's hole filling they need
  // the clash filter, or a three-edge "hole" over a fold of the constraints closes across
  // them (4 intersecting faces on the scans with tangent-Delaunay cells).
  if (!job.constraints.empty() && rec->getClashRejection())
    for (const Triangle& t : fillTriangularHoles(tris, job.region, *cloud)) {
      out.tris.push_back(t);
      out.scores.push_back(0.0f);
    }
  return true;
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::appendGlobal(
  const std::vector<std::uint32_t>& global, const TileJobResult& result, Triangles& out,
  std::vector<float>& scores)
{
  for (const Triangle& t : result.tris)
    out.push_back({global[t.v[0]], global[t.v[1]], global[t.v[2]]});
  scores.insert(scores.end(), result.scores.begin(), result.scores.end());
}

template <typename PointNT>
Triangles
TiledConsensusReconstruction<PointNT>::fillTriangularHoles(const Triangles& mesh,
                                                           std::size_t region,
                                                           const PointCloud& cloud)
{
  // Where a band meets its constraints, the samplers may lack the one triangle that
  // closes a three-edge hole. Every face of the region's vertices is in \a mesh, so the
  // builder's verdict on the closing face is the global one. The clash filter sees the
  // faces of \a mesh (those touching the region), which are the ones a closer of three
  // short edges can meet. O(F log F).
  ManifoldBuilder b(cloud.size());
  TriangleClashFilter clash(cloud);
  double edge_sum = 0.0;
  for (const Triangle& t : mesh)
    edge_sum += (cloud[t.v[0]].getVector3fMap() - cloud[t.v[1]].getVector3fMap()).norm();
  clash.setCellSize(mesh.empty() ? 0.0 : 2.0 * edge_sum / mesh.size());
  clash.reset({});
  for (const Triangle& t : mesh) {
    b.addConstraint(t);
    clash.insert(t);
  }
  std::vector<std::pair<VertexIndex, VertexIndex>> boundary; // directed, without twin
  for (const Triangle& t : mesh)
    for (int k = 0; k < 3; ++k)
      if (!b.hasDirectedEdge(t.v[(k + 1) % 3], t.v[k]))
        boundary.emplace_back(t.v[k], t.v[(k + 1) % 3]);
  std::sort(boundary.begin(), boundary.end());
  const auto next = [&](VertexIndex a, VertexIndex& out) {
    const auto it = std::lower_bound(boundary.begin(), boundary.end(),
                                     std::make_pair(a, VertexIndex{0}));
    if (it == boundary.end() || it->first != a
        || (it + 1 != boundary.end() && (it + 1)->first == a))
      return false; // none, or ambiguous at a bow-tie
    out = it->second;
    return true;
  };
  Triangles filled;
  for (const auto& e : boundary) {
    VertexIndex c, back;
    if (!next(e.second, c) || !next(c, back) || back != e.first)
      continue;
    const Triangle t(e.first, c, e.second); // reverses a->b, b->c, c->a
    if (t.v[0] >= region || t.v[1] >= region || t.v[2] >= region || t.isDegenerate())
      continue;
    if (b.classify(t).status == AddStatus::Addable && clash.accept(&t, 1)) {
      b.add(t);
      clash.insert(t);
      filled.push_back(t);
    }
  }
  return filled;
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::markBands(
  const std::vector<Eigen::Vector3f>& positions, double fraction,
  std::vector<std::uint8_t>& flags) const
{
  // A face's band holds points of its two cells and, at corners, of cells near it: each
  // cell tests its points against every face whose band its box reaches. Cells share no
  // point, so they run in parallel. O(n · faces near a cell).
  const int nthreads = threadCount(threads_, cells_.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (std::ptrdiff_t c = 0; c < static_cast<std::ptrdiff_t>(cells_.size()); ++c) {
    const TileCell& cell = cells_[c];
    for (const TileFace& f : faces_) {
      const double h = fraction * f.width;
      bool near = true;
      for (int a = 0; a < 3; ++a)
        near = near && cell.lo[a] <= f.hi[a] + h && cell.hi[a] >= f.lo[a] - h;
      if (near)
        for (std::uint32_t p : cell.points)
          flags[p] |= inTileBand(f, positions[p], h);
    }
  }
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::stitchFace(
  const Factory& factory, std::size_t fi, const std::vector<Chunk>& chunks,
  const std::vector<Triangles>& dropped, const std::vector<Eigen::Vector3f>& positions,
  std::vector<std::uint32_t>& stamp, Triangles& out, std::vector<float>& scores) const
{
  TileJob job;
  stitchJob(fi, chunks, dropped, positions, stamp, job);
  TileJobResult result;
  if (solveRegionJob(factory, job, result))
    appendGlobal(job.global, result, out, scores);
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::stitchJob(
  std::size_t fi, const std::vector<Chunk>& chunks, const std::vector<Triangles>& dropped,
  const std::vector<Eigen::Vector3f>& positions, std::vector<std::uint32_t>& stamp,
  TileJob& job) const
{
  const TileFace& f = faces_[fi];
  const double w = f.width;
  const Eigen::Vector3d lo = f.lo.array() - w, hi = f.hi.array() + w;
  const auto meets = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return (a.array() <= hi.array()).all() && (b.array() >= lo.array()).all();
  };
  // The doubled band's points, stamped with this face's mark (marks are unique per
  // face, so a thread's stamp array never needs clearing).
  const std::uint32_t mark = static_cast<std::uint32_t>(fi + 1);
  std::vector<std::uint32_t> points;
  for (const TileCell& cell : cells_)
    if (meets(cell.lo, cell.hi))
      for (std::uint32_t p : cell.points)
        if (inTileBand(f, positions[p], w)) {
          points.push_back(p);
          stamp[p] = mark;
        }
  // Constraints: every current triangle touching those points. Only cells and earlier
  // bands whose box meets this band can hold one.
  const auto touches = [&](const Triangle& t) {
    return stamp[t.v[0]] == mark || stamp[t.v[1]] == mark || stamp[t.v[2]] == mark;
  };
  Triangles constraints;
  for (const Chunk& ch : chunks)
    if (meets(ch.lo, ch.hi))
      for (const Triangle& t : *ch.tris)
        if (touches(t))
          constraints.push_back(t);
  // The cells' own (dropped) triangles inside the band vote too, one sample per cell:
  // they continue each side's kept mesh exactly, the band's samplers bridge the crack.
  std::vector<Triangles> given;
  for (std::uint32_t c = 0; c < cells_.size(); ++c) {
    if (!meets(cells_[c].lo, cells_[c].hi))
      continue;
    Triangles inside;
    for (const Triangle& t : dropped[c])
      if (stamp[t.v[0]] == mark && stamp[t.v[1]] == mark && stamp[t.v[2]] == mark)
        inside.push_back(t);
    if (!inside.empty())
      given.push_back(std::move(inside));
  }
  makeRegionJob(points, constraints, given, job);
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::repairCracks(
  const Factory& factory, const std::vector<Eigen::Vector3f>& positions,
  const std::vector<std::uint32_t>& valid, const std::vector<std::uint8_t>& settled,
  const std::vector<std::uint8_t>& near_band, std::uint32_t mark, std::size_t max_cracks,
  std::vector<Chunk>& chunks, std::vector<std::uint32_t>& stamp, Triangles& out,
  std::vector<float>& scores, std::size_t& cracks) const
{
  std::vector<const Triangles*> meshes;
  for (const Chunk& ch : chunks)
    meshes.push_back(ch.tris);
  const std::vector<std::uint32_t> crack
    = findBandCracks(meshes, positions, faces_, settled, near_band, threads_);
  PCL_DEBUG("[pcl_consensus::%s::reconstruct] %zu crack vertices left in the bands.\n",
            getClassName().c_str(), crack.size());
  cracks = crack.size();
  if (crack.empty() || crack.size() > max_cracks)
    return false;
  // Points near a crack vertex, by a hash grid of the crack vertices (cell = radius).
  const double radius = repairRadius();
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  for (std::uint32_t k = 0; k < crack.size(); ++k)
    grid[gridKey(positions[crack[k]], radius, 0, 0, 0)].push_back(k);
  // The crack vertex nearest to p (its index in crack) and its distance.
  const auto nearest = [&](const Eigen::Vector3f& p) {
    std::pair<double, std::uint32_t> best{std::numeric_limits<double>::max(), 0};
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(gridKey(p, radius, dx, dy, dz));
          if (it != grid.end())
            for (std::uint32_t k : it->second)
              best = std::min(
                best,
                std::make_pair(static_cast<double>((positions[crack[k]] - p).norm()), k));
        }
    return best;
  };
  // Crack vertices closer than 2 radii repair together: their neighbourhoods may touch.
  // Clusters further apart are independent problems (union-find; a constraint
  // triangle reaching two clusters joins them below). O(crack · its 2-radius neighbours).
  DisjointSets sets;
  sets.reset(crack.size());
  for (std::uint32_t k = 0; k < crack.size(); ++k)
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          const auto it = grid.find(gridKey(positions[crack[k]], radius, dx, dy, dz));
          if (it != grid.end())
            for (std::uint32_t m : it->second)
              if (m > k
                  && (positions[crack[m]] - positions[crack[k]]).norm() < 2.0 * radius)
                sets.unite(k, m);
        }
  // The cells next to a crack cell: a point elsewhere has no crack vertex within the
  // radius, so one lookup rules it out instead of 27 (millions of points, few cracks).
  std::unordered_set<std::int64_t> near_cells;
  for (const std::uint32_t v : crack)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          near_cells.insert(gridKey(positions[v], radius, dx, dy, dz));
  std::vector<std::uint32_t> points;
  std::vector<std::uint8_t> inner(positions.size(), 0);
  std::vector<std::uint32_t> crack_of(positions.size(), 0);
  for (std::uint32_t p : valid) {
    if (!near_cells.count(gridKey(positions[p], radius, 0, 0, 0)))
      continue;
    const auto near = nearest(positions[p]);
    if (near.first < radius) {
      points.push_back(p);
      stamp[p] = mark;
      inner[p] = near.first < 0.5 * radius;
      crack_of[p] = near.second;
    }
  }
  // Un-mesh the inner neighbourhood, keep the rest as constraints. (The un-meshed
  // triangles do not vote: they would only propose the crack again.)
  Triangles constraints;
  for (const Chunk& ch : chunks) {
    Triangles& tris = *ch.tris;
    std::vector<float>& tri_scores = *ch.scores;
    std::size_t w = 0;
    for (std::size_t i = 0; i < tris.size(); ++i) {
      const Triangle t = tris[i];
      if (inner[t.v[0]] || inner[t.v[1]] || inner[t.v[2]])
        continue;
      if (stamp[t.v[0]] == mark || stamp[t.v[1]] == mark || stamp[t.v[2]] == mark) {
        constraints.push_back(t);
        std::uint32_t first = std::numeric_limits<std::uint32_t>::max();
        for (const VertexIndex v : t.v)
          if (stamp[v] == mark) {
            if (first == std::numeric_limits<std::uint32_t>::max())
              first = crack_of[v];
            else
              sets.unite(first, crack_of[v]);
          }
      }
      tri_scores[w] = tri_scores[i];
      tris[w++] = t;
    }
    tris.resize(w);
    tri_scores.resize(w);
  }
  // One region per cluster, numbered by its first point; regions share no point, so they
  // run in parallel (largest first) and give the same triangles for any thread count.
  std::vector<std::uint32_t> region_of_root(crack.size(),
                                            std::numeric_limits<std::uint32_t>::max());
  std::vector<std::vector<std::uint32_t>> region_points;
  for (std::uint32_t p : points) {
    std::uint32_t& r = region_of_root[sets.find(crack_of[p])];
    if (r == std::numeric_limits<std::uint32_t>::max()) {
      r = static_cast<std::uint32_t>(region_points.size());
      region_points.emplace_back();
    }
    region_points[r].push_back(p);
  }
  std::vector<Triangles> region_constraints(region_points.size());
  for (const Triangle& t : constraints)
    for (const VertexIndex v : t.v)
      if (stamp[v] == mark) {
        region_constraints[region_of_root[sets.find(crack_of[v])]].push_back(t);
        break;
      }
  std::vector<std::uint32_t> order(region_points.size());
  for (std::uint32_t r = 0; r < order.size(); ++r)
    order[r] = r;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return region_points[a].size() > region_points[b].size();
  });
  std::vector<Triangles> region_tris(region_points.size());
  std::vector<std::vector<float>> region_scores(region_points.size());
  const int nthreads = threadCount(threads_, region_points.size());
  // One region: the threads go to its samplers instead.
  const Factory region_factory = withThreads(factory, nthreads > 1 ? 1u : threads_);
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(order.size()); ++k) {
    const std::uint32_t r = order[k];
    try { // no exception may leave the OpenMP region: keep the first
      meshRegion(region_factory, region_points[r], region_constraints[r], {},
                 region_tris[r], region_scores[r]);
    } catch (...) {
#pragma omp critical(pcl_consensus_tiled_error)
      if (!error)
        error = std::current_exception();
    }
  }
  if (error)
    std::rethrow_exception(error);
  for (std::size_t r = 0; r < region_tris.size(); ++r) {
    out.insert(out.end(), region_tris[r].begin(), region_tris[r].end());
    scores.insert(scores.end(), region_scores[r].begin(), region_scores[r].end());
  }
  return true;
}

template <typename PointNT>
double
TiledConsensusReconstruction<PointNT>::repairRadius() const
{
  double radius = std::numeric_limits<double>::max();
  for (const TileFace& f : faces_)
    radius = std::min(radius, f.width);
  return radius;
}

template <typename PointNT>
std::int64_t
TiledConsensusReconstruction<PointNT>::gridKey(const Eigen::Vector3f& p, double cell,
                                               int dx, int dy, int dz)
{
  return geometry::gridCellKey(p, cell, dx, dy, dz);
}

template <typename PointNT>
std::vector<std::uint8_t>
TiledConsensusReconstruction<PointNT>::dataHoleVertices(
  const std::vector<Eigen::Vector3f>& positions, const std::vector<std::uint32_t>& valid,
  const std::vector<Triangles>& cell_tris, std::vector<std::uint8_t>& open) const
{
  // Open vertices: on a boundary edge of their cell's mesh, or unused by it.
  // Cells share no vertex: they run in parallel.
  open.assign(positions.size(), 1);
  const int nthreads = threadCount(threads_, cell_tris.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (std::ptrdiff_t c = 0; c < static_cast<std::ptrdiff_t>(cell_tris.size()); ++c) {
    const Triangles& tris = cell_tris[c];
    std::vector<std::pair<VertexIndex, VertexIndex>> directed;
    directed.reserve(3 * tris.size());
    for (const Triangle& t : tris)
      for (int k = 0; k < 3; ++k)
        directed.emplace_back(t.v[k], t.v[(k + 1) % 3]);
    std::sort(directed.begin(), directed.end());
    for (const auto& e : directed)
      open[e.first] = 0;
    for (const auto& e : directed)
      if (!std::binary_search(directed.begin(), directed.end(),
                              std::make_pair(e.second, e.first)))
        open[e.first] = open[e.second] = 1;
  }
  // A block (4 repair radii) whose cell meshes were closed away from the faces (under
  // kOpenFraction of its points open, the faces' own borders not counted) can only
  // have cracks from the tiling; elsewhere the data has holes of its own, and
  // re-meshing them would not close them. O(n).
  std::vector<std::uint8_t> near_face(positions.size(), 0);
  markBands(positions, 0.25, near_face);
  const double block = 4.0 * repairRadius();
  std::unordered_map<std::int64_t, std::pair<std::size_t, std::size_t>> counts;
  for (std::uint32_t p : valid)
    if (!near_face[p]) {
      auto& c = counts[gridKey(positions[p], block, 0, 0, 0)];
      c.first += open[p];
      ++c.second;
    }
  std::vector<std::uint8_t> settled(positions.size(), 0);
  for (std::uint32_t p : valid) {
    const auto it = counts.find(gridKey(positions[p], block, 0, 0, 0));
    settled[p] = it != counts.end()
                 && static_cast<double>(it->second.first)
                      > kOpenFraction * static_cast<double>(it->second.second);
  }
  return settled;
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::checkParameters() const
{
  const std::string name = "[pcl_consensus::" + getClassName() + "::reconstruct]";
  if (!input_ || input_->empty()) {
    PCL_ERROR("%s the input cloud is empty.\n", name.c_str());
    return false;
  }
  if (!(band_ > 0.0 && band_ <= 0.5)) {
    PCL_ERROR("%s band width %g is not in (0, 0.5].\n", name.c_str(), band_);
    return false;
  }
  if (target_points_ < 16) {
    PCL_ERROR("%s target points per cell %zu is below 16.\n", name.c_str(),
              target_points_);
    return false;
  }
  return true;
}

template <typename PointNT>
typename TiledConsensusReconstruction<PointNT>::Factory
TiledConsensusReconstruction<PointNT>::withThreads(const Factory& factory,
                                                   unsigned threads)
{
  return [factory, threads] {
    typename CellReconstruction::Ptr r = factory();
    if (r)
      r->setNumberOfThreads(threads);
    return r;
  };
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::run()
{
  clearResults();
  if (executor_ && executor_->servesJobs())
    return serveJobs();
  if (!checkParameters())
    return false;
  Work w;
  pcl::StopWatch watch;
  const auto timed = [this, &watch](const char* stage) {
    stage_seconds_.emplace_back(stage, watch.getTimeSeconds());
    watch.reset();
  };
  prepare(w);
  meshCells(w);
  timed("cells");
  if (cancelled())
    return false;
  dropBands(w);
  stitchBands(w);
  w.executor->endJobs(); // the serving processes are done
  timed("stitching");
  if (cancelled())
    return false;
  if (!w.executor->finishesRun()) { // another process assembles the mesh
    for (TileCell& c : cells_)
      c.points = {};
    return true;
  }
  repairStitches(w);
  assemble(w);
  if (zip_seams_) {
    timed("repair");
    zipCracks(w);
  }
  timed(zip_seams_ ? "zipping" : "repair");
  if (cancelled())
    return false;
  for (TileCell& c : cells_) {
    c.points.clear();
    c.points.shrink_to_fit();
  }
  return true;
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::runGuarded()
{
  try {
    return run();
  } catch (const std::exception& e) {
    PCL_ERROR("[pcl_consensus::%s::reconstruct] %s; no mesh.\n", getClassName().c_str(),
              e.what());
  }
  clearResults();
  return false;
}

template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::cancelled()
{
  if (!stopRequested(control_.get()))
    return false;
  PCL_ERROR("[pcl_consensus::%s::reconstruct] cancelled.\n", getClassName().c_str());
  clearResults();
  return true;
}

/** Factories, thread count, positions, the valid points, the cells and their faces. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::prepare(Work& w)
{
  prepareFactories(w);
  w.positions.resize(input_->size());
  for (std::size_t i = 0; i < input_->size(); ++i)
    w.positions[i] = (*input_)[i].getVector3fMap();
  w.valid.reserve(indices_->size());
  for (const pcl::index_t i : *indices_)
    if (w.positions[static_cast<std::size_t>(i)].allFinite())
      w.valid.push_back(static_cast<std::uint32_t>(i));
  cells_ = computeTileCells(w.positions, w.valid, mode_, target_points_, grid_);
  faces_ = computeTileFaces(cells_);
}

/** The factories (with the run control), the executor and the thread count. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::prepareFactories(Work& w) const
{
  // Default cells and stitches: a ConsensusReconstruction with its defaults (the
  // tangent-Delaunay sampler, as an untiled run).
  w.cell_factory = cell_factory_ ? cell_factory_
                                 : [] { return std::make_shared<CellReconstruction>(); };
  w.stitch_factory = stitch_factory_ ? stitch_factory_ : w.cell_factory;
  w.executor = executor_ ? executor_ : std::make_shared<LocalTileExecutor>();
  if (control_) {
    // Every nested reconstruction stops with this run; only this class reports progress.
    const RunControl::Ptr nested = control_->child();
    for (Factory* f : {&w.cell_factory, &w.stitch_factory})
      *f = [inner = *f, nested] {
        typename CellReconstruction::Ptr r = inner();
        if (r)
          r->setRunControl(nested);
        return r;
      };
  }
  // Clamped to 4 per core: an absurd request would make OpenMP start that many threads
  // (or, cast to int, ask for a negative team). Results do not depend on it.
  w.threads = threadCount(threads_, std::numeric_limits<std::size_t>::max());
}

/** Stage 1: the executor's cells in parallel, largest first (the dynamic schedule then
 * balances the tail); each result lands in its own slot, so the output order is fixed.
 * The executor then brings the other processes' cells. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::meshCells(Work& w)
{
  std::vector<std::size_t> weights(cells_.size());
  for (std::size_t c = 0; c < cells_.size(); ++c)
    weights[c] = cells_[c].points.size();
  const std::vector<std::uint32_t> by_size = w.executor->assign(weights);
  // Shipping executors send the other processes their cells' points now.
  w.executor->dispatch(TileJobKind::Cell, {}, [this](std::uint32_t c, TileJob& job) {
    makeRegionJob(cells_[c].points, {}, {}, job);
  });
  const std::size_t nc = by_size.size(); // this process's cells
  w.cell_tris.assign(cells_.size(), {});
  w.cell_scores.assign(cells_.size(), {});
  std::size_t done = 0;
  const Factory single = withThreads(w.cell_factory, 1);
  if (control_)
    control_->progress("cells", 0, nc);
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(w.threads)
  for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(nc); ++k) {
    if (stopRequested(control_.get()))
      continue;
    const std::uint32_t c = by_size[k];
    // No exception may leave the OpenMP region (std::terminate): keep the first.
    try {
      meshRegion(single, cells_[c].points, {}, {}, w.cell_tris[c], w.cell_scores[c]);
    } catch (...) {
#pragma omp critical(pcl_consensus_tiled_error)
      if (!error)
        error = std::current_exception();
    }
#pragma omp critical(pcl_consensus_tiled_progress)
    {
      ++done; // serialised: the reported counts rise monotonically
      if (progress_)
        progress_(done, nc);
      if (control_)
        control_->progress("cells", done, nc);
    }
  }
  rethrowJobError(*w.executor, error);
  w.executor->share(by_size, w.cell_tris, w.cell_scores);
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::rethrowJobError(TileExecutor& executor,
                                                       const std::exception_ptr& error)
{
  if (!error)
    return;
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    executor.fail(e.what());
  } catch (...) {
    executor.fail("unknown exception");
  }
  std::rethrow_exception(error);
}

/** A process that only meshes shipped jobs (TileExecutor::servesJobs()): batches of cells
 * or stitches, in parallel as reconstruct() would run them here. */
template <typename PointNT>
bool
TiledConsensusReconstruction<PointNT>::serveJobs()
{
  Work w;
  prepareFactories(w);
  const TileJobSolver solve
    = [this, &w](TileJobKind kind, const std::vector<TileJob>& jobs,
                 std::vector<TileJobResult>& results) {
        results.assign(jobs.size(), {});
        const bool cells = kind == TileJobKind::Cell;
        // As in meshCells() and stitchBands(): threads over the jobs, unless a batch of
        // stitches is too small, then inside them.
        const bool wide = cells || (jobs.size() >= 2 && w.threads > 1);
        const Factory factory
          = withThreads(cells ? w.cell_factory : w.stitch_factory, wide ? 1u : threads_);
        std::size_t done = 0;
        if (cells && control_)
          control_->progress("cells", 0, jobs.size());
        std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(wide ? w.threads : 1)
        for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(jobs.size()); ++k) {
          if (stopRequested(control_.get()))
            continue;
          try { // no exception may leave the OpenMP region: keep the first
            solveRegionJob(factory, jobs[k], results[k]);
          } catch (...) {
#pragma omp critical(pcl_consensus_tiled_error)
            if (!error)
              error = std::current_exception();
          }
          if (cells) {
#pragma omp critical(pcl_consensus_tiled_progress)
            {
              ++done;
              if (progress_)
                progress_(done, jobs.size());
              if (control_)
                control_->progress("cells", done, jobs.size());
            }
          }
        }
        rethrowJobError(*w.executor, error);
      };
  const int code
    = w.executor->serve(solve, [this] { return stopRequested(control_.get()); });
  if (code == 130 && cancelled())
    return false;
  return code == 0;
}

/** Stage 2: band widths, then every triangle with a vertex in a band B (half width
 * w/2) is dropped from its cell (and kept aside: it votes in the stitch). */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::dropBands(Work& w)
{
  // Band width per face: the fraction of the cell size, but never under a few mesh edge
  // lengths, or a thin cell's band could not hold the rows that close the crack.
  double edge_sum = 0.0;
  std::size_t edge_count = 0;
  for (const Triangles& tris : w.cell_tris)
    for (const Triangle& t : tris)
      for (int k = 0; k < 3; ++k, ++edge_count)
        edge_sum += (w.positions[t.v[k]] - w.positions[t.v[(k + 1) % 3]]).norm();
  w.mean_edge = edge_count ? edge_sum / edge_count : 0.0;
  const double min_width = kMinBandEdges * w.mean_edge;
  for (TileFace& f : faces_)
    f.width = std::max(band_ * f.size, min_width);

  std::vector<std::uint8_t> in_band(input_->size(), 0);
  markBands(w.positions, 0.5, in_band);
  w.settled = dataHoleVertices(w.positions, w.valid, w.cell_tris, w.open);
  const std::size_t nc = cells_.size();
  w.dropped.assign(nc, {});
  for (std::size_t c = 0; c < nc; ++c) {
    Triangles& tris = w.cell_tris[c];
    std::vector<float>& scores = w.cell_scores[c];
    std::size_t kept = 0;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const Triangle tri = tris[t];
      if (in_band[tri.v[0]] || in_band[tri.v[1]] || in_band[tri.v[2]]) {
        w.dropped[c].push_back(tri);
        continue;
      }
      tris[kept] = tri;
      scores[kept++] = scores[t];
    }
    tris.resize(kept);
    scores.resize(kept);
  }
}

/** Stage 3: the faces class by class (colourTileFaces): the faces of a class touch
 * disjoint points, so they run in parallel (over threads and the executor's processes)
 * and give what a sequential run would; a face sees the cells and the bands of earlier
 * classes. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::stitchBands(Work& w)
{
  for (std::size_t c = 0; c < cells_.size(); ++c)
    w.chunks.push_back({cells_[c].lo, cells_[c].hi, &w.cell_tris[c], &w.cell_scores[c]});
  w.band_tris.assign(faces_.size(), {});
  w.band_scores.assign(faces_.size(), {});
  w.stamps.assign(static_cast<std::size_t>(w.threads), {});
  const std::vector<std::vector<std::uint32_t>> classes = colourTileFaces(faces_);
  if (control_)
    control_->progress("stitching", 0, classes.size());
  std::size_t classes_done = 0;
  std::exception_ptr error;
  for (const std::vector<std::uint32_t>& cls : classes) {
    if (stopRequested(control_.get()))
      return;
    // This process's faces of the class, weighted by the points of their two cells.
    std::vector<std::size_t> weights(cls.size());
    for (std::size_t k = 0; k < cls.size(); ++k)
      weights[k]
        = cells_[faces_[cls[k]].i].points.size() + cells_[faces_[cls[k]].j].points.size();
    std::vector<std::uint32_t> mine = w.executor->assign(weights);
    w.executor->dispatch(
      TileJobKind::Stitch, cls, [this, &w](std::uint32_t fi, TileJob& job) {
        if (w.stamps[0].empty())
          w.stamps[0].assign(input_->size(), 0);
        stitchJob(fi, w.chunks, w.dropped, w.positions, w.stamps[0], job);
      });
    for (std::uint32_t& k : mine)
      k = cls[k];
    // Few faces in a class: the threads go to the samplers inside each stitch instead.
    const bool wide = mine.size() >= 2 && w.threads > 1;
    const Factory factory = withThreads(w.stitch_factory, wide ? 1u : threads_);
#pragma omp parallel for schedule(dynamic, 1) num_threads(wide ? w.threads : 1)
    for (std::ptrdiff_t k = 0; k < static_cast<std::ptrdiff_t>(mine.size()); ++k) {
      std::vector<std::uint32_t>& stamp
        = w.stamps[static_cast<std::size_t>(omp_get_thread_num())];
      if (stamp.empty())
        stamp.assign(input_->size(), 0);
      const std::uint32_t fi = mine[k];
      try { // no exception may leave the OpenMP region: keep the first
        stitchFace(factory, fi, w.chunks, w.dropped, w.positions, stamp, w.band_tris[fi],
                   w.band_scores[fi]);
      } catch (...) {
#pragma omp critical(pcl_consensus_tiled_error)
        if (!error)
          error = std::current_exception();
      }
    }
    rethrowJobError(*w.executor, error);
    w.executor->share(mine, w.band_tris, w.band_scores);
    if (control_)
      control_->progress("stitching", ++classes_done, classes.size());
    for (const std::uint32_t fi : cls) {
      const TileFace& f = faces_[fi];
      w.chunks.push_back({f.lo.array() - f.width, f.hi.array() + f.width,
                          &w.band_tris[fi], &w.band_scores[fi]});
    }
  }
}

/** Stage 4: where bands cross, a stitch can leave a crack it cannot close from its
 * side. Each pass un-meshes a neighbourhood of the remaining band cracks and meshes it
 * again, the crack now in the middle of the region, with everything around it as
 * constraints. The passes stop when one finds more than half the crack vertices of the
 * pass before: what is left re-meshing does not close (a data hole at a band), and each
 * pass costs a scan of the bands' edges. On the shared scans: 1,804, 131, 136, 141 crack
 * vertices in four passes, and the same boundary loops after two. O(T log T) per pass. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::repairStitches(Work& w)
{
  w.repair_tris.assign(kRepairPasses, {});
  w.repair_scores.assign(kRepairPasses, {});
  if (w.stamps[0].empty())
    w.stamps[0].assign(input_->size(), 0);
  if (!faces_.empty()) {
    w.near_band.assign(input_->size(), 0);
    markBands(w.positions, 2.0, w.near_band);
  }
  std::size_t max_cracks = std::numeric_limits<std::size_t>::max();
  for (int pass = 0; pass < kRepairPasses && !faces_.empty(); ++pass) {
    if (stopRequested(control_.get()))
      return;
    const std::uint32_t mark = static_cast<std::uint32_t>(faces_.size() + 1 + pass);
    std::size_t cracks = 0;
    if (!repairCracks(w.stitch_factory, w.positions, w.valid, w.settled, w.near_band,
                      mark, max_cracks, w.chunks, w.stamps[0], w.repair_tris[pass],
                      w.repair_scores[pass], cracks))
      break;
    max_cracks = cracks / 2;
    w.chunks.push_back({Eigen::Vector3d::Constant(-std::numeric_limits<double>::max()),
                        Eigen::Vector3d::Constant(std::numeric_limits<double>::max()),
                        &w.repair_tris[pass], &w.repair_scores[pass]});
  }
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::append(const Triangles& tris,
                                              const std::vector<float>& scores,
                                              std::size_t origin)
{
  triangles_.insert(triangles_.end(), tris.begin(), tris.end());
  scores_.insert(scores_.end(), scores.begin(), scores.end());
  origins_.insert(origins_.end(), tris.size(), static_cast<std::uint32_t>(origin));
}

/** The output: kept cell triangles in cell order, then repairs, then band triangles in
 * face order; origins_ numbers cells, then faces, then repair passes. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::assemble(Work& w)
{
  const std::size_t nc = cells_.size();
  for (std::size_t c = 0; c < nc; ++c)
    append(w.cell_tris[c], w.cell_scores[c], c);
  for (int pass = 0; pass < kRepairPasses; ++pass)
    append(w.repair_tris[pass], w.repair_scores[pass], nc + faces_.size() + pass);
  for (std::size_t fi = 0; fi < faces_.size(); ++fi)
    append(w.band_tris[fi], w.band_scores[fi], nc + fi);
  // Dropping band faces can leave a vertex just outside a band with two fans; when the
  // stitch did not join them again, keep the largest so the mesh stays manifold.
  const std::vector<std::uint32_t> keep = largestFanFaces(triangles_);
  if (keep.size() != triangles_.size()) {
    for (std::size_t k = 0; k < keep.size(); ++k) {
      triangles_[k] = triangles_[keep[k]];
      scores_[k] = scores_[keep[k]];
      origins_[k] = origins_[keep[k]];
    }
    triangles_.resize(keep.size());
    scores_.resize(keep.size());
    origins_.resize(keep.size());
  }
}

/** Stage 5: zip what is still a crack between two cells' meshes (noisy data: no pair of
 * candidates crosses it) with short triangles of the seam's own boundary vertices. */
template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::zipCracks(Work& w)
{
  if (faces_.empty() || !(w.mean_edge > 0.0))
    return;
  const std::size_t nc = cells_.size();
  std::vector<std::uint32_t> region_of(input_->size(),
                                       std::numeric_limits<std::uint32_t>::max());
  for (std::uint32_t c = 0; c < nc; ++c)
    for (const std::uint32_t p : cells_[c].points)
      region_of[p] = c;
  std::vector<std::uint8_t> seam(input_->size(), 0);
  markBands(w.positions, 1.0, seam);
  std::vector<Eigen::Vector3f> normals(input_->size());
  for (std::size_t i = 0; i < input_->size(); ++i)
    normals[i] = (*input_)[i].getNormalVector3fMap();
  SeamZipOptions zip;
  zip.max_edge = kZipEdges * w.mean_edge;
  // Interior to their cell's own mesh: a hole of such vertices is the bands', not the
  // data's, and may be zipped within one cell.
  for (std::uint8_t& o : w.open)
    o = !o;
  const Triangles zipped
    = zipSeams(w.positions, normals, region_of, seam, triangles_, zip, w.open);
  // No sample voted for them: score 0, like the closers of fillTriangularHoles().
  append(zipped, std::vector<float>(zipped.size(), 0.f),
         nc + faces_.size() + kRepairPasses);
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::clearResults()
{
  cells_.clear();
  faces_.clear();
  triangles_.clear();
  scores_.clear();
  origins_.clear();
  stage_seconds_.clear();
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::performReconstruction(pcl::PolygonMesh& output)
{
  output.polygons.clear();
  if (runGuarded())
    trianglesToPolygons(triangles_, output.polygons);
}

template <typename PointNT>
void
TiledConsensusReconstruction<PointNT>::performReconstruction(
  PointCloud& points, std::vector<pcl::Vertices>& polygons)
{
  points = *input_;
  polygons.clear();
  if (runGuarded())
    trianglesToPolygons(triangles_, polygons);
}

} // namespace pcl_consensus

#define PCL_INSTANTIATE_TiledConsensusReconstruction(T)                                  \
  template class PCL_CONSENSUS_EXPORTS pcl_consensus::TiledConsensusReconstruction<T>;
