/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl_consensus/mesh_sampler.h>

#include <pcl/console/print.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {

/** \brief Meshes made elsewhere as samples: sample i is meshes[i], as given
 * (docs/design.md §3).
 *
 * For a consensus of existing meshes over one point set (other tools' outputs, or the
 * cell meshes around a tiling band). Triangles must index the input cloud; prepare()
 * fails when one does not.
 */
template <typename PointT> class MeshListSampler : public MeshSampler<PointT>
{
public:
  using Ptr = std::shared_ptr<MeshListSampler<PointT>>; ///< shared pointer
  /// Shared pointer to const
  using ConstPtr = std::shared_ptr<const MeshListSampler<PointT>>;

  /** \brief No meshes (no samples). */
  MeshListSampler() = default;
  /** \brief The sampler of \a meshes (see setMeshes()).
   * \param[in] meshes the sample meshes, indices into the input cloud (moved in) */
  explicit MeshListSampler(std::vector<Triangles> meshes)
  {
    setMeshes(std::move(meshes));
  }

  /** \brief The sample meshes; default none. Held immutable, so that cloneSettings()
   * shares them.
   * \param[in] meshes the sample meshes, indices into the input cloud (moved in) */
  void setMeshes(std::vector<Triangles> meshes)
  {
    meshes_ = std::make_shared<const std::vector<Triangles>>(std::move(meshes));
  }
  /** \brief The sample meshes. \return them, empty by default */
  const std::vector<Triangles>& getMeshes() const { return *meshes_; }

  bool prepare() override
  {
    if (!input_) {
      PCL_ERROR("[pcl_consensus::MeshListSampler::prepare] no input cloud.\n");
      return false;
    }
    for (const Triangles& m : *meshes_)
      for (const Triangle& t : m)
        if (t.v[0] >= input_->size() || t.v[1] >= input_->size()
            || t.v[2] >= input_->size()) {
          PCL_ERROR("[pcl_consensus::MeshListSampler::prepare] a triangle indexes a "
                    "point outside the input cloud.\n");
          return false;
        }
    return true;
  }

  std::size_t getNumberOfSamples() const override { return meshes_->size(); }

  void generateSample(std::size_t i, Triangles& out) const override
  {
    out = (*meshes_)[i];
  }

  std::string getClassName() const override { return "MeshListSampler"; }

  typename MeshSampler<PointT>::Ptr cloneSettings() const override
  {
    return MeshSampler<PointT>::copySettings(*this);
  }

protected:
  using MeshSampler<PointT>::input_;

private:
  std::shared_ptr<const std::vector<Triangles>> meshes_
    = std::make_shared<const std::vector<Triangles>>();
};

} // namespace pcl_consensus
