/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The samplers over pcl::PointNormal (the explicitly instantiated versions):
 * BallPivotingSampler, TangentDelaunaySampler, OrganizedGridSampler, and their base
 * MeshSampler. Settings are properties, also keyword arguments of the constructors.
 */
#include "bindings.h"
#include "keywords.h"

#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/organized_grid_sampler.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>

#include <pybind11/stl.h>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace pcl_consensus {
namespace python {

namespace {

using PN = pcl::PointNormal;
using Sampler = MeshSampler<PN>;
using Bps = BallPivotingSampler<PN>;
using Tsd = TangentDelaunaySampler<PN>;
using Grid = OrganizedGridSampler<PN>;

const char* const kSpacings[] = {"linear", "geometric", "quadratic"};
const char* const kScalings[] = {"absolute", "local", "automatic"};

} // namespace

void
bindSamplers(py::module_& m)
{
  py::class_<Sampler, std::shared_ptr<Sampler>>(m, "MeshSampler", R"doc(
A source of sample meshes over one point set (the consensus votes on their triangles).
Samplers are settings objects: one may serve several reconstructions at once.)doc")
    .def_property_readonly("class_name", &Sampler::getClassName)
    .def_property_readonly("number_of_samples", &Sampler::getNumberOfSamples,
                           "Samples of the last run (0 before one).");

  py::class_<Bps, Sampler, std::shared_ptr<Bps>>(m, "BallPivotingSampler", R"doc(
Radius sweep over ball pivoting: sample i is one single-radius BallPivoting run with
radius r_i. Unless radii are given, each point's neighbourhood radius is its distance to
its k-th nearest neighbour (neighbour_count, default 6); r_min is their lower
percentile (default 1st) times 0.75 and r_max their upper percentile (99th) times 1
(radius_scales); number_of_radii radii (default 10) are spread over [r_min, r_max]
(spacing: 'geometric' default, 'linear', 'quadratic'). Where the density varies the
balls scale with the local spacing (radius_scaling 'automatic'). Keyword arguments set
the properties.)doc")
    .def(keywordInit<Bps>("BallPivotingSampler"))
    .def_property("number_of_radii", &Bps::getNumberOfRadii, &Bps::setNumberOfRadii,
                  "Radii (= samples) when derived. Default 10; in [1, 100000].")
    .def_property(
      "spacing", [](const Bps& s) { return kSpacings[static_cast<int>(s.getSpacing())]; },
      [](Bps& s, const std::string& v) {
        s.setSpacing(static_cast<Bps::Spacing>(pick(v, kSpacings, "spacing")));
      },
      "How derived radii are spread: 'linear', 'geometric' (default), 'quadratic'.")
    .def_property("neighbour_count", &Bps::getNeighbourCount, &Bps::setNeighbourCount,
                  "k of the k-th nearest neighbour distance. Default 6; >= 1.")
    .def_property(
      "percentiles",
      [](const Bps& s) {
        return std::make_pair(s.getLowerPercentile(), s.getUpperPercentile());
      },
      [](Bps& s, std::pair<double, double> p) { s.setPercentiles(p.first, p.second); },
      "(lo, hi) in [0, 1] of the neighbourhood radii giving r_min, r_max. Default "
      "(0.01, 0.99).")
    .def_property(
      "radius_scales",
      [](const Bps& s) {
        return std::make_pair(s.getMinRadiusScale(), s.getMaxRadiusScale());
      },
      [](Bps& s, std::pair<double, double> p) { s.setRadiusScales(p.first, p.second); },
      "Factors (> 0) on the two percentiles. Default (0.75, 1.0).")
    .def("set_radius_range", &Bps::setRadiusRange, py::arg("r_min"), py::arg("r_max"),
         "Use [r_min, r_max] (cloud units) instead of deriving it; (0, 0) derives again.")
    .def("set_radii", &Bps::setRadii, py::arg("radii"),
         "Explicit radii (cloud units), one sample each; [] derives them (default).")
    .def_property("max_spacing_ratio", &Bps::getMaxSpacingRatio, &Bps::setMaxSpacingRatio,
                  "Cap of each ball at ratio x the local spacing; 0 off. Default 3.")
    .def_property(
      "radius_scaling",
      [](const Bps& s) { return kScalings[static_cast<int>(s.getRadiusScaling())]; },
      [](Bps& s, const std::string& v) {
        s.setRadiusScaling(
          static_cast<Bps::RadiusScaling>(pick(v, kScalings, "radius_scaling")));
      },
      "'absolute', 'local' or 'automatic' (default: local where the spacing varies).")
    .def_property_readonly("sample_radii", &Bps::getSampleRadii,
                           "The radii of the last run's samples (cloud units).")
    .def_property_readonly("scales_with_spacing", &Bps::getScalesWithSpacing)
    .def_property_readonly("overfull_pivots", &Bps::getOverfullPivots,
                           "Pivots that read far more points than a ball should (the "
                           "slow case), summed over the last run.");

  py::class_<Tsd, Sampler, std::shared_ptr<Tsd>>(m, "TangentDelaunaySampler", R"doc(
Local Delaunay meshes in discrete-exponential-map tangent spaces (the default sampler):
sample i is the local mesh of seed i, its k surface neighbours parameterised and
triangulated in the seed's tangent plane, keeping the triangles well inside the mapped
disk. Seeds: a cover (seed_cover m = 2 by default: every point among the first
cover_fraction * k points of m seeds), or every point (seed_cover 0). Keyword arguments
set the properties.)doc")
    .def(keywordInit<Tsd>("TangentDelaunaySampler"))
    .def_property("k", &Tsd::getK, &Tsd::setK,
                  "Points per neighbourhood (seed included). Default 200; >= 3.")
    .def_property("seed_cover", &Tsd::getSeedCover, &Tsd::setSeedCover,
                  "Seed cover m. Default 2; 0 = every seed_stride-th point a seed.")
    .def_property("cover_fraction", &Tsd::getCoverFraction, &Tsd::setCoverFraction,
                  "beta of the seed cover, a fraction of k. Default 0.25.")
    .def_property("cover_normal_angle", &Tsd::getCoverNormalAngle,
                  &Tsd::setCoverNormalAngle,
                  "Normal guard of the cover (radians). Default pi/6; pi: off.")
    .def_property("seed_stride", &Tsd::getSeedStride, &Tsd::setSeedStride,
                  "With seed_cover 0: seed every stride-th point. Default 1.")
    .def_property("graph_neighbours", &Tsd::getGraphNeighbours, &Tsd::setGraphNeighbours,
                  "Neighbours per point of the Dijkstra graph. Default 10; >= 2.")
    .def_property("disk_fraction", &Tsd::getDiskFraction, &Tsd::setDiskFraction,
                  "alpha of the circumdisk test. Default 0.8; in (0, 1].")
    .def_property("max_normal_angle", &Tsd::getMaxNormalAngle, &Tsd::setMaxNormalAngle,
                  "Largest angle (radians) between a triangle's and its vertex normals. "
                  "Default pi/2.")
    .def_property("star", &Tsd::getStarMode, &Tsd::setStarMode,
                  "Only triangles incident to the seed. Default False.");

  py::class_<Grid, Sampler, std::shared_ptr<Grid>>(m, "OrganizedGridSampler", R"doc(
Grid triangulations of a depth image's pixel lattice as samples (organized input). The
points given to the reconstruction are the finite pixels; set_lattice(width, height,
pixel_of_point) says where each is (pixel_of_point[i] = row * width + col). mesh() and
MeshingPipeline do this for (H, W, 3) input by themselves (sampler='grid').)doc")
    .def(keywordInit<Grid>("OrganizedGridSampler"))
    .def("set_lattice", &Grid::setLattice, py::arg("width"), py::arg("height"),
         py::arg("pixel_of_point"))
    .def_property("steps", &Grid::getSteps, &Grid::setSteps,
                  "Pixel steps of the lattices (each in [1, 16]). Default [1, 2, 3].")
    .def_property(
      "depth_jump_ratios", &Grid::getDepthJumpRatios, &Grid::setDepthJumpRatios,
      "Depth-jump thresholds tau (pixel footprints, each > 0). Default [4, 12].")
    .def_property(
      "viewpoint",
      [](const Grid& g) {
        const Eigen::Vector3f v = g.getViewpoint();
        return py::make_tuple(v.x(), v.y(), v.z());
      },
      [](Grid& g, const std::array<float, 3>& v) {
        g.setViewpoint(Eigen::Vector3f(v[0], v[1], v[2]));
      },
      "The sensor position (x, y, z); default: the origin.")
    .def_property("alternate_diagonals", &Grid::getAlternateDiagonals,
                  &Grid::setAlternateDiagonals,
                  "Also the diagonals the quad would not choose. Default False.");
}

} // namespace python
} // namespace pcl_consensus
