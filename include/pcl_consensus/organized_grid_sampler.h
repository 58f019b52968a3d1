/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/mesh_sampler.h>
#include <pcl_consensus/triangle_votes.h>

#include <pcl/common/point_tests.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

namespace detail {

/** \brief The non-template part of OrganizedGridSampler: the image lattice with the
 * points' positions per pixel, and the grid triangulation of one sample. Thread-safe
 * after build() (generate() only reads).
 */
class OrganizedGridCore
{
public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  /** \brief Take the lattice: \a vertex[p] is the vertex (input-cloud index) at pixel p
   * or kNone, \a position[p] its position (unused where vertex[p] is kNone). Estimates
   * the angular pixel spacing and the winding that faces \a viewpoint. False (PCL_ERROR)
   * when no two lattice neighbours are valid.
   */
  bool build(std::uint32_t width, std::uint32_t height,
             std::vector<std::uint32_t>&& vertex, std::vector<Eigen::Vector3f>&& position,
             const Eigen::Vector3f& viewpoint);

  /** \brief The grid triangulation at pixel \a step (≥ 1) keeping triangles whose edge
   * ratios (see OrganizedGridSampler) are ≤ \a max_ratio, appended to \a out; with
   * \a alternate, every quad split along the diagonal it would not choose. */
  void generate(unsigned step, float max_ratio, bool alternate, Triangles& out) const;

  /** \brief Buffers of vote() kept between calls (no allocation in steady state). */
  struct VoteScratch
  {
    std::vector<VotedTriangle> found;  ///< candidates in lattice order
    std::vector<std::uint32_t> bucket; ///< counting sort over the smallest vertex
    std::vector<std::uint8_t> counts;  ///< per quad of one step: votes of T1..T4
  };

  /** \brief The candidates of the samples (step, ratio) for every step of \a steps and
   * ratio of \a ratios (plus, with \a alternate, one alternate-diagonal sample per step
   * at the largest ratio) straight from the lattice, into \a out: exactly the table
   * TriangleVotes would hold after voting those samples, in its candidate order
   * (TriangleVotes::getCandidates(): votes descending, canonical key ascending). No
   * hashing: a lattice triangle is determined by its step, quad and type, so votes are
   * counted per quad, and the key order is a counting sort over the smallest vertex
   * (vertex indices follow the pixel order) with a few keys per vertex to order.
   * O(W·H·samples + C), ~2 triangles per valid pixel. */
  void vote(const std::vector<unsigned>& steps, const std::vector<float>& ratios,
            bool alternate, std::vector<VotedTriangle>& out, VoteScratch& scratch) const;

  /** \brief Angular pixel spacing (radians per pixel, median over neighbours). */
  double getPixelAngle() const { return pixel_angle_; }

  /** \brief True when the listed winding was flipped to face the viewpoint. */
  bool isFlipped() const { return flipped_; }

  void clear();

private:
  /** \brief Edge ratio |p − q| / (L · pixel angle · min range) of pixels \a p, \a q at
   * lattice distance \a lattice_length; infinity when either is missing. */
  float edgeRatio(std::uint32_t p, std::uint32_t q, float lattice_length) const;

  /** \brief Calls \a f(q, t, anti, main) for every quad of the step-\a step lattice
   * that may keep a triangle, in row-major order: q = (a, b, c, d) (corners (r, c),
   * (r, c+s), (r+s, c), (r+s, c+s)) whose triangles T1 = (a, b, c), T2 = (b, d, c)
   * (anti-diagonal b-c) and T3 = (a, b, d), T4 = (a, d, c) (main diagonal) have worst
   * edge ratios t (infinite for a coarse triangle over a finer valid pixel); anti,
   * main: the diagonals' own ratios. Defined in the .cpp (its only user). */
  template <typename F> void forEachQuad(unsigned step, F&& f) const;

  /** \brief Emits the triangles of quad \a q whose bits (T1..T4 = bits 0..3) are in
   * \a mask. */
  void emitQuad(const std::array<std::uint32_t, 4>& q, unsigned mask,
                Triangles& out) const;

  /** \brief Emits (a, b, c) in the winding facing the viewpoint. */
  void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c, Triangles& out) const;

  std::uint32_t width_ = 0, height_ = 0;
  std::vector<std::uint32_t> vertex_;   ///< pixel -> input-cloud index or kNone
  std::vector<Eigen::Vector3f> offset_; ///< pixel -> position − viewpoint
  std::vector<float> range_;            ///< pixel -> |offset|
  std::vector<float> right_, down_;     ///< step-1 edge ratios to (r, c+1), (r+1, c)
  std::vector<float> main_, anti_;      ///< (r, c)-(r+1, c+1) and (r, c+1)-(r+1, c)
  double pixel_angle_ = 0.0;
  float inv_pixel_angle_ = 0.0f;
  bool flipped_ = false;
};

} // namespace detail

/** \brief Grid triangulations of an organized cloud's image lattice (a depth frame) as
 * the samples of consensus meshing: the organized counterpart of the BPA sweep.
 *
 * The lattice is given separately from the cloud, because the cloud holds only the
 * finite points (the pipeline drops NaN pixels and keeps their order):
 * setLattice(width, height, pixel_of_point), pixel_of_point[i] = row·width + col of
 * input point i. finitePointsOfOrganizedCloud() builds both from an organized cloud with
 * NaNs.
 *
 * Sample (s, τ), for every pixel step s of setSteps() and every ratio τ of
 * setDepthJumpRatios(): the quads of the step-s lattice, each split along one diagonal,
 * keeping the triangles whose three edges pass the depth-jump test
 *   |p − q| ≤ τ · L · ω · min(|p − o|, |q − o|),
 * where L is the edge's lattice length in pixels (s or s√2), ω the angular pixel spacing
 * (estimated: the median angle between neighbouring pixels' rays) and o the viewpoint.
 * ω·|p − o| is the pixel footprint at that range, so the test is scale- and
 * resolution-free: a surface seen at incidence θ has ratio ≈ 1/cos θ, a depth jump Δ at
 * range r has ratio ≈ Δ/(ω r) (a 10 cm jump at 2 m on a Kinect is ≈ 30). Each quad takes
 * the diagonal that keeps more triangles at that τ, ties to the one whose worse triangle
 * has the smaller ratio; so across the sweep a quad's two diagonals both appear when the
 * choice changes with τ, and the consensus keeps the one most samples chose. A triangle
 * accepted at more thresholds has more votes, so the extraction grows the mesh over
 * smooth, front-facing surface first and adds the steep or noisy triangles last.
 *
 * Steps > 1 only fill where the lattice is sparse: a coarse triangle is emitted only when
 * its image footprint holds no valid pixel but its corners. Step-1 triangles of one
 * sample tile the image plane without overlap, and the extraction (one diagonal per
 * quad: the two diagonals' triangles share a directed edge) keeps that property; seen
 * from one viewpoint, triangles with disjoint image footprints cannot intersect. So for
 * a depth frame (points on their pixels' rays from the viewpoint) the consensus needs no
 * clash rejection: ConsensusReconstruction::setClashRejection(false) gives the same mesh
 * (tested) at a third of the time (Kinect frame: 1.6–1.8 s → 0.56–0.59 s CPU). Turn the
 * extractor's closing pairs off too (ConsensusExtractor::setClosingPairs(false), as the
 * pipeline does): the lattice offers every connection the frame has, so a gap left after
 * the extraction is a depth jump, and a closing pair can only bridge it (Kinect frame:
 * 24k more faces, 6 m² of bridging area, 40 → 780 boundary loops).
 *
 * Orientation: every triangle is wound to face the viewpoint (the winding of the lattice
 * is the majority of its triangles' facing test, so the mesh is consistently
 * oriented even where single triangles are grazing). With normals oriented toward the
 * sensor (orientNormalsTowardViewpoint()) the triangles agree with them.
 *
 * \code
 * pcl::PointCloud<pcl::PointNormal>::Ptr finite(new pcl::PointCloud<pcl::PointNormal>);
 * std::vector<std::uint32_t> pixel_of_point;
 * pcl_consensus::finitePointsOfOrganizedCloud(organized, *finite, pixel_of_point);
 * auto grid = std::make_shared<pcl_consensus::OrganizedGridSampler<pcl::PointNormal>>();
 * grid->setLattice(organized.width, organized.height, pixel_of_point);
 * pcl_consensus::ConsensusReconstruction<pcl::PointNormal> cr;
 * cr.addSampler(grid);
 * cr.setInputCloud(finite);
 * cr.reconstruct(mesh);
 * \endcode
 *
 * Cost: prepare() O(W·H) (one pass for the edge ratios, one partial sort for ω); a
 * sample O(W·H) with no allocation beyond its output (~2 triangles per valid pixel at
 * step 1, a few at coarser steps). The sampler itself is ~1% of a consensus run; the
 * vote table and the extraction of the ~500k candidates of a 640×480 frame are the rest
 * (bench_organized). getCandidates() gives the vote table's candidates without the
 * table (~20 ms instead of ~200 ms for the sampling and the candidate sort of a
 * 640×480 frame), which MeshingPipeline uses for depth frames. Normals are not used (a
 * depth frame's orientation is the sensor's).
 */
template <typename PointT> class OrganizedGridSampler : public MeshSampler<PointT>
{
public:
  using Ptr = std::shared_ptr<OrganizedGridSampler<PointT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const OrganizedGridSampler<PointT>>;

  /** \brief The image lattice: \a pixel_of_point[i] = row·width + col of input point i
   * (one entry per input point, distinct, < width·height). Default: none (prepare()
   * fails).
   * \param[in] width the lattice's columns
   * \param[in] height the lattice's rows
   * \param[in] pixel_of_point the pixel of every input point (moved in) */
  void setLattice(std::uint32_t width, std::uint32_t height,
                  std::vector<std::uint32_t> pixel_of_point)
  {
    width_ = width;
    height_ = height;
    pixel_of_point_ = std::move(pixel_of_point);
  }
  /** \brief Lattice columns. \return the width given, 0 by default */
  std::uint32_t getLatticeWidth() const { return width_; }
  /** \brief Lattice rows. \return the height given, 0 by default */
  std::uint32_t getLatticeHeight() const { return height_; }
  /** \brief The pixel of every input point. \return the list given, empty by default */
  const std::vector<std::uint32_t>& getPixelOfPoint() const { return pixel_of_point_; }

  /** \brief Pixel steps of the grids (each ≥ 1, at most 16). Default {1, 2, 3}.
   * \param[in] steps the pixel steps, one set of samples each */
  void setSteps(const std::vector<unsigned>& steps) { steps_ = steps; }
  /** \brief Pixel steps of the grids. \return the steps, {1, 2, 3} by default */
  const std::vector<unsigned>& getSteps() const { return steps_; }

  /** \brief Depth-jump ratios τ of the sweep (dimensionless, edge length over the pixel
   * footprint, each > 0, see the class comment). Default {4, 12}. 4 is about
   * pcl::OrganizedFastMesh's shadow test (an edge within 12.5° of the viewing ray, ratio
   * 4.6), surfaces up to 76° of incidence: those triangles get every vote and are
   * extracted first. 12 (85°) also keeps the quantisation terraces of a structured-light
   * sensor (one depth step is ≈ 1.6·z footprints at z metres on a Kinect) out to its
   * ~5 m range, and still cuts every jump of more than 12 footprints (2.3% of the range
   * at a Kinect's 1/525 rad pixels: 4.6 cm at 2 m), so separate objects stay separate.
   * Each further ratio costs one more full-frame sample.
   * \param[in] ratios the thresholds τ, one sample per step each */
  void setDepthJumpRatios(const std::vector<float>& ratios) { ratios_ = ratios; }
  /** \brief Depth-jump ratios τ. \return the ratios, {4, 12} by default */
  const std::vector<float>& getDepthJumpRatios() const { return ratios_; }

  /** \brief The sensor position triangles face. Default: the input cloud's
   * sensor_origin_ (a PCD's VIEWPOINT; the origin for a Kinect frame).
   * \param[in] viewpoint the sensor position (cloud units, cloud frame) */
  void setViewpoint(const Eigen::Vector3f& viewpoint)
  {
    viewpoint_ = viewpoint;
    has_viewpoint_ = true;
  }
  /** \brief The viewpoint used (after prepare() when none was set).
   * \return the viewpoint set, else the one prepare() took from the cloud (the origin
   * before prepare()) */
  Eigen::Vector3f getViewpoint() const
  {
    return has_viewpoint_ ? viewpoint_ : run_->viewpoint;
  }

  /** \brief Also one sample per step, at the largest ratio, of every quad split along
   * the other diagonal. Default false. Those triangles have one vote (two where a quad's
   * choice changes with the ratio) against the chosen diagonal's one per ratio, so they
   * only fill where the chosen ones cannot be added (a bow-tie at a vertex). On the
   * shared Kinect frame they double the candidates (496k → 989k) for +1,800 faces and
   * +0.01% coverage, at ~30% more CPU time.
   * \param[in] enabled true to add the other-diagonal samples */
  void setAlternateDiagonals(bool enabled) { alternate_ = enabled; }
  /** \brief Whether other-diagonal samples are added. \return the setting, default false
   */
  bool getAlternateDiagonals() const { return alternate_; }

  bool prepare() override;

  std::size_t getNumberOfSamples() const override
  {
    return run_->prepared ? steps_.size() * samplesPerStep() : 0;
  }

  void generateSample(std::size_t i, Triangles& out) const override;

  /** \brief The candidates of all samples, straight from the lattice (after prepare()):
   * the same triangles, votes and order as voting every sample into a TriangleVotes
   * and calling TriangleVotes::getCandidates(), at a fraction of the cost (no hashing,
   * no sort of arbitrary keys; ~10 ms instead of ~150 ms for a 640 × 480 frame).
   * \a out is overwritten (its capacity reused, as are the sampler's own buffers:
   * no allocation in steady state for frames of one size). Not safe to call on one
   * object from two threads at once.
   * \param[out] out the candidates, votes descending then key ascending
   * \return false (PCL_ERROR) before prepare() */
  bool getCandidates(std::vector<VotedTriangle>& out) const
  {
    out.clear();
    if (!run_->prepared) {
      PCL_ERROR(
        "[pcl_consensus::OrganizedGridSampler::getCandidates] prepare() first.\n");
      return false;
    }
    run_->core.vote(steps_, ratios_, alternate_, out, run_->scratch);
    return true;
  }

  std::string getClassName() const override { return "OrganizedGridSampler"; }

  typename MeshSampler<PointT>::Ptr cloneSettings() const override
  {
    return MeshSampler<PointT>::copySettings(*this);
  }

  /** \brief Angular pixel spacing ω in radians per pixel, after prepare().
   * \return ω; 0 before prepare() */
  double getPixelAngle() const { return run_->core.getPixelAngle(); }

  /** \brief Points on the lattice (finite, in the indices), after prepare().
   * \return the count; 0 before prepare() */
  std::size_t getNumberOfUsablePoints() const { return run_->usable; }

protected:
  using MeshSampler<PointT>::input_;
  using MeshSampler<PointT>::indices_;

private:
  std::size_t samplesPerStep() const { return ratios_.size() + (alternate_ ? 1 : 0); }

  std::uint32_t width_ = 0, height_ = 0;
  std::vector<std::uint32_t> pixel_of_point_;
  bool alternate_ = false;
  std::vector<unsigned> steps_{1, 2, 3};
  std::vector<float> ratios_{4.0f, 12.0f};
  Eigen::Vector3f viewpoint_ = Eigen::Vector3f::Zero();
  bool has_viewpoint_ = false;

  /** What prepare() builds (not copied: MeshSampler). */
  struct Run
  {
    detail::OrganizedGridCore core;
    bool prepared = false;
    std::size_t usable = 0;
    Eigen::Vector3f viewpoint = Eigen::Vector3f::Zero();    ///< the one used
    mutable detail::OrganizedGridCore::VoteScratch scratch; ///< getCandidates()' buffers
  };
  SamplerRunState<Run> run_;
};

/** \brief The pixel of every finite point of \a organized, in order: pixel_of_point[i] =
 * row·width + col of the i-th finite point (the cloud's points are stored row by row).
 * Returns false (PCL_ERROR, empty output) when the cloud is not organized (height ≤ 1 or
 * size ≠ width·height). Header-only: works for any point type with x, y, z. O(W·H).
 * \tparam PointT any point type with x, y, z
 * \param[in] organized the organized cloud, NaN points included
 * \param[out] pixel_of_point the pixel of each finite point
 * \return true on success; false when the cloud is not organized
 */
template <typename PointT>
bool
latticeOfOrganizedCloud(const pcl::PointCloud<PointT>& organized,
                        std::vector<std::uint32_t>& pixel_of_point)
{
  pixel_of_point.clear();
  if (organized.height <= 1 || organized.width == 0
      || organized.size() != static_cast<std::size_t>(organized.width) * organized.height
      || organized.size() > 0xFFFFFFFFull) {
    PCL_ERROR("[pcl_consensus::latticeOfOrganizedCloud] The cloud is not organized "
              "(%u x %u, %zu points).\n",
              organized.width, organized.height, organized.size());
    return false;
  }
  for (std::size_t p = 0; p < organized.size(); ++p)
    if (pcl::isXYZFinite(organized[p]))
      pixel_of_point.push_back(static_cast<std::uint32_t>(p));
  return true;
}

/** \brief The finite points of \a organized, in order, as an unorganized cloud (height
 * 1, sensor origin and orientation kept) into \a finite, and their pixels (see
 * latticeOfOrganizedCloud()). Returns false (PCL_ERROR, empty outputs) when the cloud is
 * not organized. Header-only, any point type; \a finite may not alias \a organized.
 * \tparam PointT any point type with x, y, z
 * \param[in] organized the organized cloud, NaN points included
 * \param[out] finite its finite points, in order
 * \param[out] pixel_of_point the pixel of each point of \a finite
 * \return true on success; false when the cloud is not organized
 */
template <typename PointT>
bool
finitePointsOfOrganizedCloud(const pcl::PointCloud<PointT>& organized,
                             pcl::PointCloud<PointT>& finite,
                             std::vector<std::uint32_t>& pixel_of_point)
{
  finite.clear();
  if (!latticeOfOrganizedCloud(organized, pixel_of_point))
    return false;
  finite.reserve(pixel_of_point.size());
  for (const std::uint32_t p : pixel_of_point)
    finite.push_back(organized[p]);
  finite.width = static_cast<std::uint32_t>(finite.size());
  finite.height = 1;
  finite.is_dense = true;
  finite.sensor_origin_ = organized.sensor_origin_;
  finite.sensor_orientation_ = organized.sensor_orientation_;
  finite.header = organized.header;
  return true;
}

} // namespace pcl_consensus
