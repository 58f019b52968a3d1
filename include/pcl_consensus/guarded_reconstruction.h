/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <pcl/PolygonMesh.h>
#include <pcl/Vertices.h>
#include <pcl/console/print.h>
#include <pcl/surface/reconstruction.h>

#include <string>
#include <vector>

namespace pcl_consensus {
namespace detail {

/** \brief PCL's SurfaceReconstruction::reconstruct() reads the input's header before it
 * checks that there is an input, so a null input crashes there. The reconstruction
 * classes call this first: true, after a PCL_ERROR and with \a output emptied, when
 * \a input is null. */
template <typename CloudConstPtr>
bool
missingInput(const CloudConstPtr& input, const std::string& class_name,
             pcl::PolygonMesh& output)
{
  if (input)
    return false;
  PCL_ERROR("[pcl_consensus::%s::reconstruct] No input cloud set.\n", class_name.c_str());
  output = pcl::PolygonMesh();
  return true;
}

/** \brief The same for the (points, polygons) form: both are emptied. */
template <typename CloudConstPtr, typename PointCloud>
bool
missingInput(const CloudConstPtr& input, const std::string& class_name,
             PointCloud& points, std::vector<pcl::Vertices>& polygons)
{
  if (input)
    return false;
  PCL_ERROR("[pcl_consensus::%s::reconstruct] No input cloud set.\n", class_name.c_str());
  points.clear();
  polygons.clear();
  return true;
}

} // namespace detail
} // namespace pcl_consensus

namespace pcl_consensus {

/** \brief The base of the module's reconstruction classes: pcl::SurfaceReconstruction
 * whose reconstruct() (both forms) answers a missing input with a PCL_ERROR, an empty
 * output and clearResults(), instead of the crash of PCL's, which reads the input's
 * header before it checks that there is an input. O(1) over the base.
 */
template <typename PointT>
class GuardedReconstruction : public pcl::SurfaceReconstruction<PointT>
{
public:
  using PointCloud = pcl::PointCloud<PointT>; ///< the input cloud type

  /** \brief Mesh the input (PCL's reconstruct()), or, without an input, a PCL_ERROR
   * and an empty \a output.
   * \param[out] output the mesh; empty on failure */
  void reconstruct(pcl::PolygonMesh& output) override
  {
    if (detail::missingInput(this->input_, this->getClassName(), output)) {
      clearResults();
      return;
    }
    pcl::SurfaceReconstruction<PointT>::reconstruct(output);
  }

  /** \brief Mesh the input into points and polygons (PCL's reconstruct()), or, without
   * an input, a PCL_ERROR and both outputs emptied.
   * \param[out] points the mesh's vertices
   * \param[out] polygons the triangles, indices into \a points; empty on failure */
  void reconstruct(PointCloud& points, std::vector<pcl::Vertices>& polygons) override
  {
    if (detail::missingInput(this->input_, this->getClassName(), points, polygons)) {
      clearResults();
      return;
    }
    pcl::SurfaceReconstruction<PointT>::reconstruct(points, polygons);
  }

protected:
  /** \brief Forget the results of an earlier run (called when there is no input). */
  virtual void clearResults() {}
};

} // namespace pcl_consensus
