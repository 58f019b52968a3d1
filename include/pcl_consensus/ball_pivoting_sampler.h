/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/mesh_sampler.h>

#include <atomic>
#include <string>
#include <vector>

namespace pcl_consensus {

class BallPivotingIndex; // internal: src/samplers/ball_pivoting_index.h

/** \brief Radius sweep over ball pivoting: sample i is one single-radius BallPivoting run
 * with radius r_i (docs/design.md §5.1).
 *
 * Radius rule (used unless an explicit list or range is given): each point's
 * neighbourhood radius is its distance to its k-th nearest neighbour (k =
 * setNeighbourCount(), default 6: the first ring of a surface triangulation). r_min is
 * their lower percentile (default 1st) times 0.75 and r_max their upper percentile
 * (default 99th) times 1 (setRadiusScales). On an even sampling of spacing s the 6th
 * neighbour is at s..1.4 s, so the sweep starts near s — above the circumradius s/√3 of
 * the local triangles — and ends where the sparsest ordinary neighbourhoods are bridged;
 * a cloud whose density varies gets a range spanning its dense and sparse parts, and
 * merged scans are not pulled down by the tiny gaps between overlapping layers (bunny:
 * [1.2, 2.4] mm; its 362k merged scans: [0.32, 1.03] mm). N radii are spread over
 * [r_min, r_max] linearly, geometrically (default: constant ratio, denser at small radii)
 * or quadratically (denser still at small radii).
 *
 * Where the density varies (the smoothed spacing spreads by more than
 * kAutomaticScaleSpread), the radii are those of the density-normalised cloud and each
 * ball scales with the local spacing of the points it rests on (setRadiusScaling): every
 * pass then meshes every part of the cloud at the ratio r/s of an even sampling, instead
 * of rolling balls many spacings wide over the dense parts (slow: O((r/s)²) points per
 * query) and balls too small to reach anything over the sparse ones. Each ball is also
 * capped at 3 × the neighbourhood radius of the points it rests on (setMaxSpacingRatio),
 * which never binds on an even sampling.
 *
 * prepare() builds the flat index once (O(n log n)) and computes the radii (O(n k log
 * n)); generateSample() only reads them, so samples run concurrently and each sample's
 * triangles depend on its radius alone: the votes are the same for any thread count.
 */
template <typename PointNT> class BallPivotingSampler : public MeshSampler<PointNT>
{
public:
  using Ptr = std::shared_ptr<BallPivotingSampler<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const BallPivotingSampler<PointNT>>;

  /** \brief A sampler with the defaults below (10 geometric radii by the spacing rule).
   */
  BallPivotingSampler();
  /** \brief A copy of \a other's settings (no run state, see MeshSampler).
   * \param[in] other the sampler whose settings are copied */
  BallPivotingSampler(const BallPivotingSampler& other);
  /** \brief Take \a other's settings (the run state is cleared, see MeshSampler).
   * \param[in] other the sampler whose settings are copied
   * \return *this */
  BallPivotingSampler& operator=(const BallPivotingSampler& other);
  /** \brief Frees the run state (what prepare() built). */
  ~BallPivotingSampler() override;

  /** \brief How the N radii are spread over [r_min, r_max]. */
  enum class Spacing
  {
    linear,    ///< r_i = r_min + (r_max − r_min)·t_i
    geometric, ///< r_i = r_min·(r_max/r_min)^t_i (constant ratio)
    quadratic  ///< r_i = r_min + (r_max − r_min)·t_i²
  };

  /** \brief Largest number of derived radii: each is a full BPA run, so more is a
   * mistake (and SIZE_MAX would not even fit in memory). */
  static constexpr std::size_t kMaxNumberOfRadii = 100000;

  /** \brief Number of radii (= samples) when they are derived. Default 10; in [1,
   * kMaxNumberOfRadii], prepare() fails otherwise.
   * \param[in] n the number of derived radii */
  void setNumberOfRadii(std::size_t n) { num_radii_ = n; }
  /** \brief Number of derived radii. \return the count, default 10 */
  std::size_t getNumberOfRadii() const { return num_radii_; }

  /** \brief Spacing of the derived radii. Default Spacing::geometric.
   * \param[in] spacing how the radii are spread over [r_min, r_max] */
  void setSpacing(Spacing spacing) { spacing_ = spacing; }
  /** \brief Spacing of the derived radii. \return the spacing, Spacing::geometric by
   * default */
  Spacing getSpacing() const { return spacing_; }

  /** \brief k of the k-th nearest neighbour distance. Default 6; ≥ 1.
   * \param[in] k the neighbour whose distance is a point's neighbourhood radius */
  void setNeighbourCount(unsigned k) { k_ = k; }
  /** \brief The k of the neighbourhood radius. \return k, default 6 */
  unsigned getNeighbourCount() const { return k_; }

  /** \brief Percentiles (in [0, 1], lo <= hi) of the neighbourhood radii that give r_min
   * and r_max. Default 0.01 and 0.99.
   * \param[in] lo the percentile giving r_min, in [0, 1]
   * \param[in] hi the percentile giving r_max, in [lo, 1]
   */
  void setPercentiles(double lo, double hi)
  {
    percentile_lo_ = lo;
    percentile_hi_ = hi;
  }
  /** \brief The percentile giving r_min. \return it, in [0, 1]; default 0.01 */
  double getLowerPercentile() const { return percentile_lo_; }
  /** \brief The percentile giving r_max. \return it, in [0, 1]; default 0.99 */
  double getUpperPercentile() const { return percentile_hi_; }

  /** \brief Factors applied to the two percentiles (> 0). Default 0.75 and 1.
   * \param[in] min_scale factor of the lower percentile, giving r_min
   * \param[in] max_scale factor of the upper percentile, giving r_max */
  void setRadiusScales(double min_scale, double max_scale)
  {
    min_scale_ = min_scale;
    max_scale_ = max_scale;
  }
  /** \brief Factor of the lower percentile. \return it, default 0.75 */
  double getMinRadiusScale() const { return min_scale_; }
  /** \brief Factor of the upper percentile. \return it, default 1 */
  double getMaxRadiusScale() const { return max_scale_; }

  /** \brief Use [r_min, r_max] (cloud units, 0 < r_min ≤ r_max) instead of deriving it.
   * Pass (0, 0) to derive again (the default).
   * \param[in] r_min the smallest radius (cloud units)
   * \param[in] r_max the largest radius (cloud units)
   */
  void setRadiusRange(double r_min, double r_max)
  {
    range_min_ = r_min;
    range_max_ = r_max;
  }

  /** \brief Explicit radii (cloud units), one sample each, in the given order; overrides
   * the range and the rule. An empty list (default) means: derive them.
   * \param[in] radii the radii, each finite and > 0; empty to derive them
   */
  void setRadii(const std::vector<double>& radii) { explicit_radii_ = radii; }

  /** \brief Cap of each ball at \a ratio × the local spacing (the k-th neighbour
   * distance of setNeighbourCount()) of the points it rests on; 0 turns it off. Default
   * 3 (kDefaultMaxSpacingRatio). The derived radii of an evenly sampled cloud lie
   * within 0.6–1.5 × that distance (they are its percentiles), so the cap never binds
   * there (bunny: 1.7 at the 99.9th percentile; merged scans 2.75); where the density
   * varies it keeps the large radii, chosen for the sparse parts, from rolling balls many
   * spacings wide over the dense parts: those cost O((r/s)²) per query, rarely find an
   * empty seed on noisy data, and the smaller radii of the sweep mesh those parts
   * anyway. Same as setOptions() with BallPivotingOptions::max_spacing_ratio.
   * \param[in] ratio the cap as a multiple of the local spacing, >= 0; 0 = off
   */
  void setMaxSpacingRatio(double ratio) { options_.max_spacing_ratio = ratio; }
  /** \brief The spacing cap of the balls. \return the ratio, default 3; 0 = off */
  double getMaxSpacingRatio() const { return options_.max_spacing_ratio; }

  /** \brief Default of setMaxSpacingRatio(): balls at most 3 local spacings wide. */
  static constexpr double kDefaultMaxSpacingRatio = 3.0;

  /** \brief Whether the balls of a sample keep its radius everywhere or scale with the
   * local spacing (BallPivotingOptions::scale_with_spacing). */
  enum class RadiusScaling
  {
    absolute, ///< every ball of sample i has radius r_i (the plain sweep)
    local,    ///< r_i is the radius where the density is the cloud's median; elsewhere
              ///< the ball is r_i × the local scale (BallPivotingIndex::computeScale)
    automatic ///< local when the smoothed spacing varies by more than
              ///< kAutomaticScaleSpread over the cloud, else absolute
  };

  /** \brief Radius scaling of the derived radii. Default RadiusScaling::automatic.
   * Explicit radii or an explicit range are cloud units: automatic keeps them absolute
   * (local still applies them as radii at the median density).
   *
   * Why: with absolute radii spread over the density range of the whole cloud, most
   * points meet balls many of their own spacings wide (a Kinect frame's spacing varies
   * ~9× with depth): each query reads O((r/s)²) points and the large balls rarely seed
   * on the dense, noisy parts. With local scaling every pass meshes every part of the
   * cloud at the same ratio r/s as the sweep of an even sampling, and costs about the
   * same.
   * \param[in] scaling absolute, local or automatic */
  void setRadiusScaling(RadiusScaling scaling) { scaling_ = scaling; }
  /** \brief Radius scaling. \return the mode, RadiusScaling::automatic by default */
  RadiusScaling getRadiusScaling() const { return scaling_; }

  /** \brief Spread (ratio of the upper to the lower percentile of setPercentiles()) of
   * the smoothed local spacing above which RadiusScaling::automatic scales the balls.
   * Measured: 35k bunny 1.32, the generated even, 100:1 regions and scan-line clouds
   * 1.07–1.09 (the regions' sparse half holds < 1% of the points, so the percentiles of
   * the sweep's rule do not see it either), the Kinect frame 4.33, a strip whose spacing
   * grows 10× ~6 (test). */
  static constexpr double kAutomaticScaleSpread = 2.5;

  /** \brief Whether the samples of the last prepare() scale their balls with the local
   * spacing (the choice RadiusScaling::automatic made).
   * \return true when the balls scale; false before prepare() */
  bool getScalesWithSpacing() const;

  /** \brief The spread of the smoothed local spacing measured by the last prepare() (see
   * kAutomaticScaleSpread); 0 when it was not measured (absolute scaling, explicit
   * radii).
   * \return the spread (dimensionless ratio, >= 1), or 0 */
  double getScaleSpread() const;

  /** \brief Options of every BallPivoting run (normal angle, retries, spacing cap).
   * \param[in] options the options, copied; their BallPivotingOptions::control is
   * replaced by each sample's stop request */
  void setOptions(const BallPivotingOptions& options) { options_ = options; }
  /** \brief Options of every run. \return them; by default BallPivotingOptions with
   * max_spacing_ratio = kDefaultMaxSpacingRatio */
  const BallPivotingOptions& getOptions() const { return options_; }

  /** \brief The radii of the samples (cloud units; sample i has radius [i]), valid after
   * prepare(). Derived radii are stored largest first (the costliest sample is
   * dispatched first); explicit ones in the given order. When getScalesWithSpacing(),
   * each is the radius where the local scale is 1 (the median density).
   * \return one radius per sample; empty before prepare() */
  const std::vector<double>& getSampleRadii() const;

  /** \brief Pivots and seed attempts, summed over the samples generated since the last
   * prepare(), that read more than BallPivotingStats::kOverfullReads points (a ball far
   * larger than the local spacing: see BallPivotingStats). The first sample with any
   * says so once in a PCL_WARN. Safe to read while samples run; the total does not
   * depend on the thread count.
   * \return the count since the last prepare()
   */
  std::size_t getOverfullPivots() const;

  bool prepare() override;

  std::size_t getNumberOfSamples() const override;

  void generateSample(std::size_t i, Triangles& out) const override;

  /** \brief Same, the ball pivoting polling \a control (may be null).
   * \param[in] i the sample, 0 <= i < getNumberOfSamples()
   * \param[out] out the sample's triangles, indices into the input cloud
   * \param[in] control the stop request polled by the pivoting; may be null */
  void generateSample(std::size_t i, Triangles& out,
                      const RunControl* control) const override;

  std::string getClassName() const override { return "BallPivotingSampler"; }

  typename MeshSampler<PointNT>::Ptr cloneSettings() const override
  {
    return MeshSampler<PointNT>::copySettings(*this);
  }

  /** \brief The radius rule alone: [r_min, r_max] from \a index by the settings above.
   * With \a scaled (the index must hold scales) the rule reads each point's spacing
   * divided by its local scale, so the range is that of the density-normalised cloud.
   * Returns false when the index has fewer than two points.
   * \param[in] index the built index
   * \param[out] r_min the smallest radius (cloud units)
   * \param[out] r_max the largest radius (cloud units)
   * \param[in] scaled read the density-normalised spacings (default false)
   * \return true on success; false when the index has fewer than two points
   */
  bool deriveRadiusRange(const BallPivotingIndex& index, double& r_min, double& r_max,
                         bool scaled = false) const;

  /** \brief N values spread over [r_min, r_max] by \a spacing (N = 1 gives r_min).
   * \param[in] r_min the first radius
   * \param[in] r_max the last radius
   * \param[in] n how many values
   * \param[in] spacing linear, geometric or quadratic
   * \return n ascending values from r_min to r_max (empty for n = 0) */
  static std::vector<double> spreadRadii(double r_min, double r_max, std::size_t n,
                                         Spacing spacing);

protected:
  using MeshSampler<PointNT>::input_;
  using MeshSampler<PointNT>::indices_;

private:
  std::size_t num_radii_ = 10;
  Spacing spacing_ = Spacing::geometric;
  unsigned k_ = 6;
  double percentile_lo_ = 0.01;
  double percentile_hi_ = 0.99;
  double min_scale_ = 0.75;
  double max_scale_ = 1.0;
  double range_min_ = 0.0;
  double range_max_ = 0.0;
  std::vector<double> explicit_radii_;
  RadiusScaling scaling_ = RadiusScaling::automatic;
  BallPivotingOptions options_ = defaultOptions();

  /** Upper over lower percentile of the index's scales (0 when undefined). */
  double scaleSpread(const BallPivotingIndex& index) const;

  static BallPivotingOptions defaultOptions()
  {
    BallPivotingOptions o;
    o.max_spacing_ratio = kDefaultMaxSpacingRatio;
    return o;
  }

  /** What prepare() builds and the samples count (not copied: MeshSampler); defined
   * with the template's members, so the index stays internal. */
  struct Run;
  SamplerRunState<Run> run_;
};

} // namespace pcl_consensus
