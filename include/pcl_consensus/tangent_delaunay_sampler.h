/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/mesh_sampler.h>

#include <Eigen/Core>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief Settings of the tangent-space Delaunay sampler (see TangentDelaunaySampler). */
struct TangentDelaunayOptions
{
  /** Points per neighbourhood, seed included (k of the paper). Default 200; ≥ 3. */
  std::size_t k = 200;
  /** Neighbours per point of the Dijkstra graph (before symmetrisation). Default 10;
   * ≥ 2. More makes graph distances closer to geodesics and the map smoother, at a
   * linear cost. */
  unsigned graph_neighbours = 10;
  /** α of the circumdisk test |c| + r ≤ α·d_max (d_max: graph distance of the farthest
   * mapped point). Default 0.8; in (0, 1]. Smaller keeps fewer, safer triangles. */
  double disk_fraction = 0.8;
  /** Largest angle (radians) between a kept triangle's normal and each of its vertex
   * normals. Default π/2 (every vertex normal on the triangle's front side); in (0, π].
   */
  double max_normal_angle = 1.5707963267948966;
  /** Only triangles incident to the seed (the paper's cheaper "star" mode). Default
   * false. */
  bool star = false;
  /** Distortion guard of the map, see ExponentialMap::setDistortionBounds(). */
  double distortion_lo = 0.5, distortion_hi = 1.3; ///< lower (0.5) and upper (1.3) bound
  /** Seed cover m: seeds are chosen so that every point is among the first
   * cover_fraction · k points (along the surface) of at least m seeds whose normal is
   * within cover_normal_angle of its own, or is a seed. 0: every point is a seed (the
   * paper's setting; then the sampler's seed stride applies). Default 2: ~8x fewer
   * samples than every point, and as good (bunny: 4 boundary loops, as every point;
   * MLS-denoised scans: 107 loops against 109, 99.95% both). */
  std::size_t seed_cover = 2;
  /** β of the seed cover, a fraction of k; in (0, disk_fraction²]. Default 0.25: for an
   * even sampling the disk of radius 0.5·d_max, well inside the α·d_max disk where
   * triangles are kept. */
  double cover_fraction = 0.25;
  /** Normal guard of the seed cover (radians, in (0, π]): a seed counts for a point only
   * when their normals differ by at most this angle, so creases and tight bends get
   * seeds of their own (a map across a crease is distorted, and its triangles there lose
   * to wrong ones). Default π/6 (30°); π: off. */
  double cover_normal_angle = 0.5235987755982988;
};

/** \brief Local Delaunay meshes in discrete-exponential-map tangent spaces
 * (docs/design.md §5.2): the paper's second sampler, which makes consensus meshing
 * local-to-global.
 *
 * Sample i is the local mesh of seed i: the k points nearest to the seed along the
 * surface are parameterised by the robust ExponentialMap, triangulated by Delaunay2D in
 * the seed's tangent plane, and the triangles kept are those
 * - whose circumdisk lies well inside the parameterised disk, |c| + r ≤ α·d_max (near
 *   the rim the neighbourhood is incomplete and Delaunay triangles are wrong);
 * - not folded: their 3D normal points to the seed normal's side (they are CCW in u);
 * - whose normal is within the max normal angle of each of their vertex normals;
 * - incident to the seed, in star mode.
 * Triangles are oriented counter-clockwise in u, i.e. along n_s. The consensus glues the
 * overlapping local meshes into one.
 *
 * \code
 * auto tsd = std::make_shared<pcl_consensus::TangentDelaunaySampler<pcl::PointNormal>>();
 * tsd->setK(200);
 * pcl_consensus::ConsensusReconstruction<pcl::PointNormal> cr;
 * cr.addSampler(tsd);
 * cr.setInputCloud(cloud_with_oriented_normals);
 * cr.reconstruct(mesh);
 * \endcode
 *
 * Points without a finite position and a non-zero finite normal are skipped (PCL_WARN);
 * prepare() fails (PCL_ERROR) when fewer than three remain or a setting is out of range.
 * Normals are normalised; they must be consistently oriented.
 *
 * Seeds (setSeedCover()): by default a cover, or every point (setSeedCover(0), the
 * paper's setting). A local mesh is only trustworthy well inside its disk, so every
 * point a seed meshes each part of the surface ~100 times over. The cover (m = 2) picks
 * seeds greedily in Morton order so that every point is among the first β·k points
 * (β = 0.25: for an even sampling the disk of radius 0.5·d_max, well inside the kept
 * α·d_max = 0.8·d_max) of at least m seeds whose normal is within 30° of its own
 * (setCoverNormalAngle(): a map across a crease is distorted, so creases get seeds of
 * their own), or is a seed: ~n/10 seeds, each point in ~4 kept local meshes. On the 35k
 * bunny: 3,546 samples instead of 34,834, coverage 100%, 4 boundary loops (the same as
 * every point; without the normal guard 6, from folds on the base's rim), mean radius
 * ratio 0.817 (the same).
 *
 * Cost: prepare() builds the k-NN graph once (O(n log n), parallel) and the cover
 * (sequential, one Dijkstra of β·k points per seed: ~0.3 s for 362k points); each
 * sample is one map + one Delaunay of the ~0.64·k points inside α·d_max, ~0.6 M
 * instructions (~0.15 ms) for k = 200, independent of n. The cover is sequential and
 * samples are independent, so votes are the same for any thread count.
 */
template <typename PointNT> class TangentDelaunaySampler : public MeshSampler<PointNT>
{
public:
  using Ptr = std::shared_ptr<TangentDelaunaySampler<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const TangentDelaunaySampler<PointNT>>;

  /** \brief A sampler with the default TangentDelaunayOptions. */
  TangentDelaunaySampler();
  /** \brief A copy of \a other's settings (no run state, see MeshSampler).
   * \param[in] other the sampler whose settings are copied */
  TangentDelaunaySampler(const TangentDelaunaySampler& other);
  /** \brief Take \a other's settings (the run state is cleared, see MeshSampler).
   * \param[in] other the sampler whose settings are copied
   * \return *this */
  TangentDelaunaySampler& operator=(const TangentDelaunaySampler& other);
  /** \brief Frees the run state (what prepare() built). */
  ~TangentDelaunaySampler() override;

  /** \brief Points per neighbourhood (seed included). Default 200; ≥ 3.
   * \param[in] k points per neighbourhood */
  void setK(std::size_t k) { options_.k = k; }
  /** \brief Points per neighbourhood. \return k, default 200 */
  std::size_t getK() const { return options_.k; }

  /** \brief Seed cover m: every point is among the first cover fraction · k points
   * (along the surface) of at least m seeds of about its normal, or is a seed. Default 2
   * (~10× fewer seeds and ~4× less time than every point); 0 = every stride-th point is
   * a seed (the paper's setting).
   * \param[in] m how many seeds must cover each point; 0 for the strided seeds */
  void setSeedCover(std::size_t m) { options_.seed_cover = m; }
  /** \brief Seed cover m. \return m, default 2 (0: strided seeds) */
  std::size_t getSeedCover() const { return options_.seed_cover; }

  /** \brief β of the seed cover, as a fraction of k (dimensionless). Default 0.25; in
   * (0, disk fraction²].
   * \param[in] beta the fraction of k */
  void setCoverFraction(double beta) { options_.cover_fraction = beta; }
  /** \brief β of the seed cover. \return β, default 0.25 */
  double getCoverFraction() const { return options_.cover_fraction; }

  /** \brief Normal guard of the seed cover in radians (see
   * TangentDelaunayOptions::cover_normal_angle). Default π/6; in (0, π], π: off.
   * \param[in] radians the angle in radians */
  void setCoverNormalAngle(double radians) { options_.cover_normal_angle = radians; }
  /** \brief Normal guard of the seed cover. \return the angle in radians, default π/6 */
  double getCoverNormalAngle() const { return options_.cover_normal_angle; }

  /** \brief With seed cover 0: seed every stride-th usable point (index order). Default
   * 1 (every point); ≥ 1.
   * \param[in] stride seed every stride-th usable point */
  void setSeedStride(std::size_t stride) { stride_ = stride; }
  /** \brief Seed stride (seed cover 0 only). \return the stride, default 1 */
  std::size_t getSeedStride() const { return stride_; }

  /** \brief Neighbours per point of the Dijkstra graph. Default 10; ≥ 2.
   * \param[in] k neighbours per point */
  void setGraphNeighbours(unsigned k) { options_.graph_neighbours = k; }
  /** \brief Neighbours per point of the Dijkstra graph. \return the count, default 10 */
  unsigned getGraphNeighbours() const { return options_.graph_neighbours; }

  /** \brief α of the circumdisk test (dimensionless). Default 0.8; in (0, 1].
   * \param[in] alpha the fraction of d_max */
  void setDiskFraction(double alpha) { options_.disk_fraction = alpha; }
  /** \brief α of the circumdisk test. \return α, default 0.8 */
  double getDiskFraction() const { return options_.disk_fraction; }

  /** \brief Largest triangle/vertex normal angle in radians. Default π/2; in (0, π].
   * \param[in] radians the angle in radians */
  void setMaxNormalAngle(double radians) { options_.max_normal_angle = radians; }
  /** \brief Largest triangle/vertex normal angle. \return the angle in radians, default
   * π/2 */
  double getMaxNormalAngle() const { return options_.max_normal_angle; }

  /** \brief Star mode: keep only the triangles incident to the seed. Default false.
   * \param[in] star true for star mode */
  void setStarMode(bool star) { options_.star = star; }
  /** \brief Whether star mode is on. \return the setting, default false */
  bool getStarMode() const { return options_.star; }

  /** \brief Distortion guard of the map (fractions of the graph distance). Defaults 0.5
   * and 1.3; 0 < lo ≤ 1 ≤ hi.
   * \param[in] lo the lower bound, default 0.5
   * \param[in] hi the upper bound, default 1.3 */
  void setDistortionBounds(double lo, double hi)
  {
    options_.distortion_lo = lo;
    options_.distortion_hi = hi;
  }

  /** \brief All settings at once.
   * \param[in] options every setting, copied (the seed stride is separate); checked by
   * prepare() */
  void setOptions(const TangentDelaunayOptions& options) { options_ = options; }
  /** \brief All settings. \return the options (defaults: TangentDelaunayOptions{}) */
  const TangentDelaunayOptions& getOptions() const { return options_; }

  bool prepare() override;

  std::size_t getNumberOfSamples() const override;

  void generateSample(std::size_t i, Triangles& out) const override;

  std::string getClassName() const override { return "TangentDelaunaySampler"; }

  typename MeshSampler<PointNT>::Ptr cloneSettings() const override
  {
    return MeshSampler<PointNT>::copySettings(*this);
  }

  /** \brief Input-cloud index of the seed of sample \a i (after prepare()).
   * \param[in] i the sample, < getNumberOfSamples() (not checked)
   * \return the seed's index into the input cloud */
  VertexIndex getSeed(std::size_t i) const;

  /** \brief Number of points used (valid position and normal), after prepare().
   * \return the count; 0 before prepare() */
  std::size_t getNumberOfUsablePoints() const;

protected:
  using MeshSampler<PointNT>::input_;
  using MeshSampler<PointNT>::indices_;

private:
  TangentDelaunayOptions options_;
  std::size_t stride_ = 1;

  /** What prepare() builds (not copied: MeshSampler). */
  struct Run; // defined with the template's members: the core stays internal
  SamplerRunState<Run> run_;
};

} // namespace pcl_consensus
