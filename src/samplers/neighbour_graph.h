/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pcl_consensus {

/** \brief Symmetrised k-nearest-neighbour graph of a point set, stored flat (CSR).
 *
 * Edge (i, j) exists when j is one of the k nearest neighbours of i or i one of j's, so
 * the graph is undirected: sparse regions next to dense ones stay connected (a plain
 * k-NN graph is directed and can strand a sparse point). Each adjacency list is sorted
 * by index, so everything built on the graph is deterministic. Used by the exponential
 * map (docs/design.md §5.2) as its Dijkstra graph. Edge lengths are stored beside the
 * adjacency (float, 4 bytes per directed edge): Dijkstra's relaxation then never loads
 * the neighbour's position, which is a cache miss per edge.
 *
 * Cost of build(): n k-NN queries on a FLANN k-d tree (parallel, OpenMP), then a
 * counting-sort symmetrisation (each directed edge bucketed into both lists, each short
 * list sorted and deduplicated in parallel; no global sort): ~2.4 CPU s for 362k points
 * and k = 10, mostly the k-d tree. Memory ~12·n·k bytes while building, 4·(n + 1) +
 * ~11·n·k bytes after.
 */
class NeighbourGraph
{
public:
  /** \brief Build from \a points (finite; the caller checks) with \a k neighbours each
   * (≥ 1). Exact duplicates of a point are neighbours like any other point (at distance
   * 0). \a threads: OpenMP threads, 0 = all.
   * \return false when \a points is empty, k is 0, or there are ≥ 2^32 points.
   */
  bool build(const std::vector<Eigen::Vector3f>& points, unsigned k,
             unsigned threads = 0);

  /** \brief Number of vertices. */
  std::size_t size() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }

  /** \brief First neighbour of \a i (the list is [begin(i), end(i)), sorted by index). */
  const std::uint32_t* begin(std::uint32_t i) const
  {
    return adjacency_.data() + offsets_[i];
  }
  const std::uint32_t* end(std::uint32_t i) const
  {
    return adjacency_.data() + offsets_[i + 1];
  }
  std::size_t degree(std::uint32_t i) const { return offsets_[i + 1] - offsets_[i]; }

  /** \brief Length of the edge to *(begin(i) + k), in cloud units (parallel to the
   * adjacency: lengths(i)[k]). */
  const float* lengths(std::uint32_t i) const { return lengths_.data() + offsets_[i]; }

  /** \brief Median length of the graph's edges (cloud units); 0 for an empty graph. The
   * natural length scale of the sampling, used for the duplicate tolerance. */
  double getMedianEdgeLength() const { return median_edge_; }

  /** \brief Number of undirected edges. */
  std::size_t getNumberOfEdges() const { return adjacency_.size() / 2; }

  void clear();

private:
  std::vector<std::uint32_t> offsets_;
  std::vector<std::uint32_t> adjacency_;
  std::vector<float> lengths_;
  double median_edge_ = 0.0;
};

} // namespace pcl_consensus
