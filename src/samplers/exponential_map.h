/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include "samplers/neighbour_graph.h"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Robust discrete exponential map (DEM) around a seed point (docs/design.md §5.2;
 * Schmidt, Grimm, Wyvill 2006 with the upwind averaging of Schmidt's later work).
 *
 * Parameterises the k points nearest to the seed *along the surface* in the seed's
 * tangent plane: Dijkstra over a NeighbourGraph from the seed (graph distance d), and
 * when point i is frozen its coordinates are the weighted average
 *
 *   u_i = Σ_q w_q (u_q + F_q·(x_i − x_q)) / Σ_q w_q,   w_q = 1 / (|x_i − x_q|² + ε),
 *
 * over its already-frozen graph neighbours q. F_q projects onto q's tangent plane and
 * reads the result in the seed frame (e1, e2) carried to q by the minimal rotation taking
 * n_s to n_q (for a developable surface this is exact parallel transport). Guards:
 * - a point within the duplicate tolerance of a frozen neighbour takes that neighbour's u
 *   (no division by ~0, no spurious scatter);
 * - neighbours whose normal points away from the seed's (n_q·n_s < 0: flipped normals,
 *   or the other side of a thin part) are not used; a point with no usable neighbour is
 *   placed from its Dijkstra parent in the seed frame;
 * - if |u_i| leaves [lo, hi]·d_i (default [0.5, 1.3]) it is rescaled to length d_i.
 * The map is CCW-consistent with the seed normal: (e1, e2, n_s) is right-handed.
 *
 * One object per thread: compute() reuses its buffers (the per-vertex Dijkstra state is
 * sized to the graph once and reset by a stamp, not cleared), so after the first call
 * there is no allocation. Cost per seed: O(k · deg · log(k · deg)), ~55 µs for k = 200
 * on the bunny. The graph, points and normals are referenced, not copied: they must
 * outlive the object (or the next setSurface()).
 */
class ExponentialMap
{
public:
  /** \brief The surface to walk: graph over \a points, unit \a normals (same size as
   * the graph). Pointers are kept; nothing is copied. */
  void setSurface(const NeighbourGraph* graph, const std::vector<Eigen::Vector3f>* points,
                  const std::vector<Eigen::Vector3f>* normals);

  /** \brief Number of points to parameterise, seed included (k of the paper). Default
   * 200; the map stops earlier when the seed's graph component is smaller. */
  void setMaxPoints(std::size_t k) { max_points_ = k; }
  std::size_t getMaxPoints() const { return max_points_; }

  /** \brief Bounds of the distortion guard, as fractions of the graph distance: |u_i|
   * outside [lo·d_i, hi·d_i] is rescaled to d_i. Defaults 0.5 and 1.3. Graph distance
   * overestimates the geodesic by a few percent (zig-zag), hence the asymmetric range. */
  void setDistortionBounds(double lo, double hi)
  {
    distortion_lo_ = lo;
    distortion_hi_ = hi;
  }
  double getDistortionLow() const { return distortion_lo_; }
  double getDistortionHigh() const { return distortion_hi_; }

  /** \brief Duplicate tolerance relative to the graph's median edge length. Default
   * 1e-5: two points closer than that are the same sample for the map. */
  void setDuplicateTolerance(double relative) { duplicate_tolerance_ = relative; }
  double getDuplicateTolerance() const { return duplicate_tolerance_; }

  /** \brief Parameterise around \a seed (a graph vertex). Returns false when no surface
   * is set, the seed is out of range, its normal is not unit length or the graph has
   * 2^31 points or more (the per-vertex state packs a position in 31 bits); then size()
   * is 0. */
  bool compute(std::uint32_t seed);

  /** \brief Only the Dijkstra part of compute(): getIndices(), getDistances() and
   * getParents() are filled (same order as compute() gives), getCoordinates() is empty.
   * About a third of compute()'s cost; the tangent sampler's seed cover uses it. */
  bool computeDistances(std::uint32_t seed);

  /** \brief Points parameterised by the last compute(), in freezing order (the seed
   * first). */
  std::size_t size() const { return indices_.size(); }

  /** \brief Graph vertex of each parameterised point (freezing order; [0] is the seed).
   */
  const std::vector<std::uint32_t>& getIndices() const { return indices_; }

  /** \brief Tangent coordinates u of each point in the seed frame (cloud units). */
  const std::vector<Eigen::Vector2d>& getCoordinates() const { return coordinates_; }

  /** \brief Graph (Dijkstra) distance of each point from the seed (cloud units). */
  const std::vector<double>& getDistances() const { return distances_; }

  /** \brief Position in the freezing order of each point's Dijkstra parent (the seed is
   * its own parent). */
  const std::vector<std::uint32_t>& getParents() const { return parents_; }

  /** \brief The seed frame: unit e1, e2 with (e1, e2, n_s) right-handed. */
  const Eigen::Vector3d& getSeedAxisU() const { return e1_; }
  const Eigen::Vector3d& getSeedAxisV() const { return e2_; }

  /** \brief Points of the last map rescaled by the distortion guard. */
  std::size_t getNumberRescaled() const { return rescaled_; }
  /** \brief Points of the last map that copied a duplicate neighbour's u. */
  std::size_t getNumberDuplicates() const { return duplicates_; }
  /** \brief Points of the last map placed from their parent alone (no usable
   * neighbour). */
  std::size_t getNumberUnsupported() const { return unsupported_; }

  /** \brief A unit vector perpendicular to unit \a n, deterministic (built from the
   * coordinate axis least aligned with n). */
  static Eigen::Vector3d perpendicular(const Eigen::Vector3d& n);

private:
  bool run(std::uint32_t seed, bool coordinates);
  void freeze(std::uint32_t v, double d, std::uint32_t parent);
  void freezeDistance(std::uint32_t v, double d, std::uint32_t parent);

  const NeighbourGraph* graph_ = nullptr;
  const std::vector<Eigen::Vector3f>* points_ = nullptr;
  const std::vector<Eigen::Vector3f>* normals_ = nullptr;

  std::size_t max_points_ = 200;
  double distortion_lo_ = 0.5;
  double distortion_hi_ = 1.3;
  double duplicate_tolerance_ = 1e-5;

  /** Per-vertex Dijkstra state, valid where stamp == stamp_now_; 8 bytes, so that a
   * neighbour costs one cache miss. A reached vertex is either frozen (slot = kFrozen |
   * its freezing position) or open, in the heap (slot = its heap position; its
   * tentative distance is that heap entry's). */
  struct VertexState
  {
    std::uint32_t stamp;
    std::uint32_t slot;
  };
  static constexpr std::uint32_t kFrozen = 0x80000000u;
  std::vector<VertexState> state_;
  std::uint32_t stamp_now_ = 0;
  /** Open vertex with its tentative distance and the frozen vertex it came from. */
  struct HeapEntry
  {
    double distance;
    std::uint32_t vertex;
    std::uint32_t parent;
  };
  /** Binary min-heap of the open vertices by (distance, index), one entry per vertex
   * (decrease-key, not lazy deletion: one pop per frozen point, a smaller heap).
   * (distance, index) is a strict total order, so the freezing order is the unique
   * Dijkstra order with ties by index, whatever the queue. */
  std::vector<HeapEntry> heap_;
  void siftUp(std::size_t i);
  void siftDown(std::size_t i);

  // Results and per-point frames, in freezing order.
  std::vector<std::uint32_t> indices_;
  std::vector<Eigen::Vector2d> coordinates_;
  std::vector<double> distances_;
  std::vector<std::uint32_t> parents_;
  std::vector<Eigen::Vector3d> axis_u_, axis_v_; ///< seed frame carried to each point
  std::vector<char> usable_;                     ///< n_q · n_s ≥ 0

  Eigen::Vector3d seed_point_, seed_normal_, e1_, e2_;
  double duplicate2_ = 0.0; ///< squared absolute duplicate tolerance
  double epsilon_ = 0.0;    ///< ε of the weights (squared cloud units)
  std::size_t rescaled_ = 0, duplicates_ = 0, unsupported_ = 0;
};

} // namespace pcl_consensus
