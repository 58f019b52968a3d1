/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/mesh_sampler.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/pcl_base.h>
#include <pcl/surface/reconstruction.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pcl_consensus {

/** \brief Black-box sampler (docs/design.md §5.3): any interpolating PCL mesher, run once
 * per sample with that sample's parameters.
 *
 * Sample i: the factory makes a fresh mesher (a `pcl::PCLSurfaceBase<PointNT>`, e.g.
 * pcl::GreedyProjectionTriangulation), the parameter setter configures it for i (it gets
 * i, the number of samples and the cloud's spacing), the mesher reconstructs a
 * pcl::PolygonMesh of the points, and its triangles (polygons fanned) become the sample.
 * A fresh mesher per sample keeps samples independent, so they run in parallel like any
 * other sampler's and the votes do not depend on the thread count.
 *
 * Vertices: the mesher sees only the sampler's points (the indices, if any, are copied
 * into a sub-cloud, because PCL meshers disagree on whether polygons index the cloud or
 * the indices). When its output cloud is that point set unchanged, polygons map directly;
 * otherwise every output vertex is mapped to the input point at the same position
 * (within the position tolerance), and a sample with a vertex that is no input point is
 * rejected (empty, with a PCL_WARN naming the sample). Triangles are oriented along the
 * input normals (flipped when their normal disagrees with the sum of the vertex normals)
 * unless disabled. A mesher that throws gives an empty sample and a warning: nothing
 * escapes.
 *
 * makeGreedyProjectionSweep() builds a ready GP3 sweep varying mu and the search radius.
 *
 * Cost: prepare() copies the points and builds a k-d tree (O(n log n)); each sample costs
 * one run of the mesher plus O(n) for the mapping check (O(n log n) when positions are
 * mapped).
 */
template <typename PointNT> class ReconstructionSampler : public MeshSampler<PointNT>
{
public:
  using Ptr = std::shared_ptr<ReconstructionSampler<PointNT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const ReconstructionSampler<PointNT>>;
  /// The PCL mesher interface run per sample
  using Mesher = pcl::PCLSurfaceBase<PointNT>;
  using MesherPtr = std::shared_ptr<Mesher>; ///< shared pointer to a mesher

  /** \brief What the parameter setter knows about the sample it configures. */
  struct SampleContext
  {
    std::size_t index = 0; ///< sample number, < count
    std::size_t count = 1; ///< number of samples
    double spacing = 0.0;  ///< median nearest-neighbour distance (cloud units)
  };
  /** \brief Makes a new mesher (called once per sample, possibly concurrently). */
  using MesherFactory = std::function<MesherPtr()>;
  /** \brief Sets the parameters of sample ctx.index on a fresh mesher. */
  using ParameterSetter = std::function<void(Mesher&, const SampleContext&)>;

  /** \brief The mesher factory (required). Must be safe to call from several threads.
   * \param[in] factory makes one fresh mesher per sample */
  void setMesherFactory(const MesherFactory& factory) { factory_ = factory; }

  /** \brief The per-sample parameter setter (default none: every sample uses the
   * factory's settings). Must be safe to call from several threads.
   * \param[in] setter configures the mesher of one sample; empty for none */
  void setParameterSetter(const ParameterSetter& setter) { setter_ = setter; }

  /** \brief Number of samples. Default 1; ≥ 1.
   * \param[in] n the number of samples */
  void setNumberOfSamples(std::size_t n) { samples_ = n; }
  std::size_t getNumberOfSamples() const override
  {
    return run_->prepared ? samples_ : 0;
  }

  /** \brief Largest distance between an output vertex and the input point it is mapped
   * to, relative to the cloud's bounding-box diagonal. Default 1e-6 (float rounding of
   * a copied point is ~6e-8).
   * \param[in] relative the tolerance as a fraction of the bounding-box diagonal */
  void setPositionTolerance(double relative) { tolerance_ = relative; }
  /** \brief Vertex mapping tolerance. \return the fraction of the diagonal, default 1e-6
   */
  double getPositionTolerance() const { return tolerance_; }

  /** \brief Orient every triangle along the input normals. Default true (the consensus
   * needs consistently oriented samples; many PCL meshers do not orient).
   * \param[in] orient true to orient the triangles along the normals */
  void setOrientAlongNormals(bool orient) { orient_ = orient; }
  /** \brief Whether triangles are oriented along the normals. \return the setting,
   * default true */
  bool getOrientAlongNormals() const { return orient_; }

  /** \brief Median nearest-neighbour distance of the points, after prepare().
   * \return the spacing in cloud units; 0 before prepare() */
  double getSpacing() const { return run_->spacing; }

  /** \brief Samples rejected so far (a vertex not an input point, or the mesher threw).
   * \return the count since the last prepare()
   */
  std::size_t getNumberOfRejectedSamples() const { return run_->rejected.load(); }

  bool prepare() override;

  void generateSample(std::size_t i, Triangles& out) const override;

  std::string getClassName() const override { return "ReconstructionSampler"; }

  typename MeshSampler<PointNT>::Ptr cloneSettings() const override
  {
    return MeshSampler<PointNT>::copySettings(*this);
  }

protected:
  using MeshSampler<PointNT>::input_;
  using MeshSampler<PointNT>::indices_;

private:
  /** \brief Map mesh vertices to sub-cloud points; false (sample rejected) if some
   * vertex is no input point. */
  bool mapVertices(const pcl::PolygonMesh& mesh, std::size_t sample,
                   std::vector<std::uint32_t>& map) const;

  MesherFactory factory_;
  ParameterSetter setter_;
  std::size_t samples_ = 1;
  double tolerance_ = 1e-6;
  bool orient_ = true;

  /** What prepare() builds and the samples count (not copied: MeshSampler). */
  struct Run
  {
    bool prepared = false;
    typename pcl::PointCloud<PointNT>::Ptr points; ///< the sampler's points (sub-cloud)
    std::vector<VertexIndex> cloud_index;          ///< sub-cloud -> input index
    pcl::KdTreeFLANN<PointNT> tree;                ///< over points, for position mapping
    double spacing = 0.0;
    double abs_tolerance = 0.0;
    mutable std::atomic<std::size_t> rejected{0};
  };
  SamplerRunState<Run> run_;
};

/** \brief Settings of makeGreedyProjectionSweep(). */
struct GreedyProjectionSweepOptions
{
  /** mu values (multiplier of the nearest-neighbour distance, GP3 setMu), spread
   * linearly over [mu_min, mu_max]. Defaults 2.5, 3.5 and 2 steps. */
  double mu_min = 2.5, mu_max = 3.5; ///< lower (2.5) and upper (3.5) end of the mu range
  std::size_t mu_steps = 2;          ///< number of mu values (default 2), >= 1
  /** Search radii (GP3 setSearchRadius: the longest edge) spread geometrically over
   * [radius_min, radius_max] in cloud units; 0 (default) derives them as 3 and 8 times
   * the median nearest-neighbour spacing. Default 4 steps. */
  double radius_min = 0.0, radius_max = 0.0; ///< lower and upper end (0: derived)
  std::size_t radius_steps = 4;              ///< number of search radii (default 4), >= 1
  /** GP3 neighbourhood size (setMaximumNearestNeighbors). Default 100. */
  int max_nearest_neighbours = 100;
  /** GP3 angles in radians: max surface angle (default π/4), min and max triangle angle
   * (defaults π/18 and 2π/3), as in PCL's tutorial. */
  double max_surface_angle = 0.7853981633974483;
  double min_angle = 0.17453292519943295; ///< GP3 setMinimumAngle, radians (default π/18)
  double max_angle = 2.0943951023931953; ///< GP3 setMaximumAngle, radians (default 2π/3)
  /** GP3 setNormalConsistency: true when the normals are oriented (default). */
  bool normal_consistency = true;
};

/** \brief A ReconstructionSampler running pcl::GreedyProjectionTriangulation over a grid
 * of mu × search radius (mu_steps · radius_steps samples; sample i has mu index
 * i % mu_steps and radius index i / mu_steps).
 * \tparam PointNT a point type with xyz and normal fields
 * \param[in] options the sweep's settings (default GreedyProjectionSweepOptions{})
 * \return the sampler, without input */
template <typename PointNT>
typename ReconstructionSampler<PointNT>::Ptr
makeGreedyProjectionSweep(const GreedyProjectionSweepOptions& options = {});

} // namespace pcl_consensus
