/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/progress.h>
#include <pcl_consensus/triangle.h>
#include <pcl_consensus/triangle_votes.h>

#include <pcl/pcl_base.h>
#include <pcl/point_cloud.h>

#include <memory>
#include <mutex>
#include <string>

namespace pcl_consensus {

/** \brief The run state of a sampler (what prepare() builds, the samples' statistics),
 * held apart from its settings: a copy starts with a new, empty T, so a sampler's copy
 * constructor copies its settings only (MeshSampler::cloneSettings()). One heap block.
 */
template <typename T> class SamplerRunState
{
public:
  /** \brief A new, value-initialised state (one allocation). */
  SamplerRunState() : state_(new T) {}
  /** \brief Copying gives a new, empty state: the run state is never copied. */
  SamplerRunState(const SamplerRunState&) : state_(new T) {}
  /** \brief Assignment replaces this state with a new, empty one.
   * \return *this */
  SamplerRunState& operator=(const SamplerRunState&)
  {
    state_.reset(new T);
    return *this;
  }
  /** \brief Member access to the state. \return the state, never null */
  T* operator->() { return state_.get(); }
  /** \brief Read-only member access to the state. \return the state, never null */
  const T* operator->() const { return state_.get(); }
  /** \brief The state. \return a reference to the state */
  T& operator*() { return *state_; }
  /** \brief The state, read-only. \return a reference to the state */
  const T& operator*() const { return *state_; }

private:
  std::unique_ptr<T> state_;
};

/** \brief A source of sample meshes over one fixed point set (docs/design.md §3, §5).
 *
 * A sampler is given the input cloud (and optionally indices, as PCL does); after
 * prepare() succeeds it can produce sample i for every i < getNumberOfSamples().
 * Triangles index the input cloud itself, never a copy, and use only points in the
 * indices. generateSample() must be safe to call concurrently for distinct i after
 * prepare(): vote() runs samples in parallel with thread-local vote tables merged in
 * thread order, which gives the same table for any thread count (TriangleVotes::merge).
 *
 * Sharing (issue 17): a sampler holds its settings and the state of one run (input,
 * indices, what prepare() built, statistics). Reconstructions run it through voteOn():
 * on the object itself when no other voteOn() is using it (its getters then describe
 * that run, as after prepare()), on a copy of its settings (cloneSettings()) when one
 * is. So one sampler object may serve any number of reconstructions at once, each
 * getting exactly the votes it would get alone, and never sharing run state with
 * another. Subclasses keep their run state in a SamplerRunState, so that their copy
 * constructor copies settings only (prepare() writes nothing else), and implement
 * cloneSettings() with copySettings().
 */
template <typename PointT> class MeshSampler
{
public:
  /** \brief Shared pointer to a sampler. */
  using Ptr = std::shared_ptr<MeshSampler<PointT>>;
  /** \brief Shared pointer to a const sampler. */
  using ConstPtr = std::shared_ptr<const MeshSampler<PointT>>;
  /** \brief The cloud type the samples mesh. */
  using PointCloud = pcl::PointCloud<PointT>;
  /** \brief Shared pointer to the input cloud. */
  using PointCloudConstPtr = typename PointCloud::ConstPtr;

  /** \brief A sampler without input or indices. */
  MeshSampler() = default;
  /** \brief A copy has no input and no indices: they belong to a run (and another
   * thread's voteOn() may be setting them while cloneSettings() copies). */
  MeshSampler(const MeshSampler&) {}
  /** \brief Assignment keeps this sampler's own input and indices (see the copy
   * constructor).
   * \return *this */
  MeshSampler& operator=(const MeshSampler&) { return *this; }
  /** \brief Virtual: samplers are held through MeshSampler::Ptr. */
  virtual ~MeshSampler() = default;

  /** \brief The point set every sample meshes.
   * \param[in] cloud the input cloud (shared, not copied); no default */
  virtual void setInputCloud(const PointCloudConstPtr& cloud) { input_ = cloud; }
  /** \brief The input cloud. \return the cloud set last, null before setInputCloud() */
  PointCloudConstPtr getInputCloud() const { return input_; }

  /** \brief Restrict the samples to these points (default: the whole cloud).
   * \param[in] indices indices into the input cloud; null means every point */
  virtual void setIndices(const pcl::IndicesConstPtr& indices) { indices_ = indices; }
  /** \brief The point restriction. \return the indices set last, null for the whole cloud
   */
  pcl::IndicesConstPtr getIndices() const { return indices_; }

  /** \brief Build whatever the samples share (search structures, radii).
   * \return true when the samples can be generated; false, after a PCL_ERROR, on
   * unusable input (no cloud, no usable points, invalid settings)
   */
  virtual bool prepare() = 0;

  /** \brief Number of samples available after prepare().
   * \return the count of valid sample indices i (0 before a successful prepare()) */
  virtual std::size_t getNumberOfSamples() const = 0;

  /** \brief Produce sample \a i into \a out (cleared first). Thread-safe for distinct i.
   * \param[in] i the sample, 0 <= i < getNumberOfSamples()
   * \param[out] out the sample's triangles, indices into the input cloud
   */
  virtual void generateSample(std::size_t i, Triangles& out) const = 0;

  /** \brief Same, polling \a control (may be null) inside a long sample; a sample cut
   * short by a stop may be partial (vote() then discards everything). Default: the
   * plain generateSample(), the stop then waits for the sample to end.
   * \param[in] i the sample, 0 <= i < getNumberOfSamples()
   * \param[out] out the sample's triangles, indices into the input cloud
   * \param[in] control the stop request and progress sink; may be null */
  virtual void generateSample(std::size_t i, Triangles& out,
                              const RunControl* control) const
  {
    (void)control;
    generateSample(i, out);
  }

  /** \brief Class name for messages.
   * \return the sampler's class name, e.g. "TangentDelaunaySampler" */
  virtual std::string getClassName() const = 0;

  /** \brief prepare(), then run every sample on \a threads threads (0 = all) and add them
   * to \a votes. Returns false when prepare() fails, or when \a control (may be null)
   * asks to stop: \a votes are then left as they were. Reports "sampling" progress
   * (samples done of getNumberOfSamples(), detail getClassName()) to \a control after
   * each sample, polls the stop request before each. Rethrows, after the parallel
   * region, the first exception a sample threw (std::bad_alloc).
   * \param[in,out] votes the table the samples' triangles are added to
   * \param[in] threads worker threads, 0 = all hardware threads (default)
   * \param[in] control the stop request and progress sink; may be null (default)
   * \return true when every sample was voted; false on a failed prepare() or a stop
   */
  bool vote(TriangleVotes& votes, unsigned threads = 0,
            const RunControl* control = nullptr);

  /** \brief A new sampler of the same class with this one's settings and no input,
   * indices or run state; null when the class cannot make one. Every sampler of the
   * module makes one (O(settings): a MeshListSampler's meshes are shared, not copied);
   * the default null is for subclasses written before it, which voteOn() then runs in
   * place, one run at a time.
   * \return the new sampler, or null when the class cannot copy its settings */
  virtual Ptr cloneSettings() const { return nullptr; }

  /** \brief vote() over \a cloud (restricted to \a indices, may be null), safe to
   * call from any number of threads on one sampler at once: each call gets the votes
   * a sequential run would give. The first caller runs on this object (its getters
   * then describe that run); a caller that finds it in use runs on cloneSettings(),
   * or, for a class without one, waits for the object. Returns what vote() returns;
   * what vote() rethrows passes through. ConsensusReconstruction calls this.
   * \param[in] cloud the point set to mesh
   * \param[in] indices the points to use, null for the whole cloud
   * \param[in,out] votes the table the samples' triangles are added to
   * \param[in] threads worker threads, 0 = all hardware threads (default)
   * \param[in] control the stop request and progress sink; may be null (default)
   * \return true when every sample was voted; false on a failed prepare() or a stop */
  bool voteOn(const PointCloudConstPtr& cloud, const pcl::IndicesConstPtr& indices,
              TriangleVotes& votes, unsigned threads = 0,
              const RunControl* control = nullptr);

protected:
  /** \brief For cloneSettings(): a copy of \a self by its copy constructor (settings,
   * a fresh SamplerRunState, no input or indices).
   * \tparam Derived the concrete sampler class
   * \param[in] self the sampler whose settings are copied
   * \return the copy, as a MeshSampler::Ptr */
  template <typename Derived> static Ptr copySettings(const Derived& self)
  {
    return std::make_shared<Derived>(self);
  }

  PointCloudConstPtr input_; ///< the cloud of the current run (null: none set)
  /// The points of the current run (null: the whole cloud)
  pcl::IndicesConstPtr indices_;
  /** \brief Threads a prepare() may use: set by vote() from its request (threadCount())
   * just before it calls prepare(); 1 until then. A prepare() whose result does not
   * depend on it may run its per-point passes on that many threads. */
  unsigned prepare_threads_ = 1;
  /** \brief The run's control during prepare(): set by vote() just before it calls
   * prepare(), null otherwise. A long prepare() polls stopRequested(prepare_control_)
   * and returns false when it is set, so a stop request is answered within its units of
   * work rather than after the whole preparation. */
  const RunControl* prepare_control_ = nullptr;

private:
  std::mutex in_place_; ///< held by the voteOn() running on this object
};

} // namespace pcl_consensus
