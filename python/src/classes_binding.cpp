/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The classes, for those who compose their own run: the samplers (BallPivotingSampler,
 * TangentDelaunaySampler, OrganizedGridSampler), ConsensusExtractor settings,
 * ConsensusReconstruction and TiledConsensusReconstruction, all over pcl::PointNormal
 * (the explicitly instantiated versions). Settings are Python properties, and every
 * constructor takes them as keyword arguments. Enumerations are their option-table
 * words ("votes", "islands", "octree").
 */
#include "arrays.h"
#include "bindings.h"
#include "run_watcher.h"

#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/geometry.h>
#include <pcl_consensus/organized_grid_sampler.h>
#include <pcl_consensus/pipeline_options.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include <pybind11/functional.h>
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
using Cloud = pcl::PointCloud<PN>;
using Sampler = MeshSampler<PN>;
using Bps = BallPivotingSampler<PN>;
using Tsd = TangentDelaunaySampler<PN>;
using Grid = OrganizedGridSampler<PN>;
using Cr = ConsensusReconstruction<PN>;
using Tiled = TiledConsensusReconstruction<PN>;

/** Sets every keyword as an attribute of \a self: TypeError for a name the class has
 * no attribute of, as Python's own constructors do. */
void
applyKeywords(const py::object& self, const py::kwargs& kw, const char* cls)
{
  const py::object type = py::type::of(self);
  for (const auto& item : kw) {
    const std::string name = py::str(item.first);
    if (name.empty() || name[0] == '_' || !py::hasattr(type, name.c_str()))
      throw py::type_error(std::string(cls) + "() got an unexpected keyword argument '"
                           + name + "'");
    py::setattr(self, item.first, item.second);
  }
}

/** A py::init factory making a T with its keyword settings. */
template <typename T>
auto
keywordInit(const char* cls)
{
  return py::init([cls](const py::kwargs& kw) {
    auto object = std::make_shared<T>();
    if (kw.size() > 0)
      applyKeywords(py::cast(object), kw, cls);
    return object;
  });
}

template <std::size_t N>
std::size_t
pick(const std::string& value, const char* const (&names)[N], const char* what)
{
  for (std::size_t i = 0; i < N; ++i)
    if (value == names[i])
      return i;
  std::string expected;
  for (std::size_t i = 0; i < N; ++i)
    expected += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + names[i];
  throw py::value_error("invalid value '" + value + "' for " + what + " (expected "
                        + expected + ")");
}

const char* const kSpacings[] = {"linear", "geometric", "quadratic"};
const char* const kScalings[] = {"absolute", "local", "automatic"};
const char* const kSeedModes[] = {"grow", "islands"};
const char* const kScoreModes[] = {"votes", "quality", "votes-quality"};
const char* const kTilingModes[] = {"octree", "slabs", "grid"};

/** The result of a reconstruction class: faces into the given points, their scores,
 * and for tiled runs each face's cell. */
struct ClassMesh
{
  py::object faces, scores, origins = py::none();
  std::vector<std::pair<std::string, double>> stage_seconds;
  py::object points, normals; ///< the arrays given (to_open3d)
};

/** Radius ratio over the reconstruction's own input: the quality of the score modes,
 * as the pipeline sets it. */
void
setRadiusRatioQuality(Cr& cr)
{
  if (cr.getExtractor().getScoreMode() == ScoreMode::Frequency)
    return;
  const Cr* own = &cr;
  cr.getExtractor().setQualityFunction([own](const Triangle& t) {
    const Cloud& c = *own->getInputCloud();
    const Eigen::Vector3f a = c[t.v[0]].getVector3fMap();
    const Eigen::Vector3f b = c[t.v[1]].getVector3fMap();
    const Eigen::Vector3f d = c[t.v[2]].getVector3fMap();
    return static_cast<float>(geometry::radiusRatio(a, b, d));
  });
}

/** Runs \a rec over (points, normals) watched (RunWatcher): the cloud is copied off
 * the GIL, faces come back as input indices. */
template <typename Rec>
ClassMesh
reconstructWith(Rec& rec, const py::object& points_object,
                const py::object& normals_object, const py::object& progress,
                const char* cls)
{
  const PointArray points = checkPointArray(points_object, "points");
  if (points.organized)
    throw py::value_error(std::string(cls)
                          + " takes (N, 3) points; organized (H, W, 3) "
                            "input: use mesh() or MeshingPipeline");
  if (normals_object.is_none())
    throw py::value_error(std::string(cls)
                          + " needs consistently oriented normals; "
                            "mesh() estimates them when missing");
  const PointArray normals = checkPointArray(normals_object, "normals");
  if (normals.rows != points.rows || normals.organized)
    throw py::value_error("normals must have the shape of points");
  QuietConsole quiet;
  RunControl::Ptr control = rec.getRunControl();
  if (!control) {
    control = std::make_shared<RunControl>();
    rec.setRunControl(control);
  }
  control->reset();
  RunWatcher watcher(control, progress);
  control->setProgressCallback(watcher.callback());
  struct ClearCallback // the watcher ends with this call
  {
    RunControl& c;
    ~ClearCallback() { c.setProgressCallback({}); }
  } clear{*control};
  Cloud::Ptr cloud(new Cloud);
  watcher.run([&] {
    copyInto(points, &normals, *cloud);
    rec.setInputCloud(cloud);
    Cloud out_points;
    std::vector<pcl::Vertices> polygons;
    rec.reconstruct(out_points, polygons);
  });
  if (control->stopRequested())
    raiseCancelled(std::string(cls) + ": cancelled (request_stop())");
  if (rec.getTriangles().empty())
    raiseNoMesh(
      std::string(cls)
      + ": no mesh produced (too few usable points or "
        "normals; after set_verbosity('error') runs print the library's message)");
  ClassMesh mesh;
  std::vector<std::int32_t> faces = faceIndices(rec.getTriangles(), nullptr);
  const auto f = static_cast<py::ssize_t>(faces.size() / 3);
  mesh.faces = ownedArray(std::move(faces), {f, 3});
  std::vector<float> scores = rec.getFaceScores();
  const auto s = static_cast<py::ssize_t>(scores.size());
  mesh.scores = ownedArray(std::move(scores), {s});
  mesh.stage_seconds = rec.getStageSeconds();
  mesh.points = points.array;
  mesh.normals = normals.array;
  return mesh;
}

/** The cell (and band) reconstructions of a tiled run: new ones with \a model's
 * samplers (shared: MeshSampler::voteOn runs concurrent users on copies) and
 * extraction settings. */
Tiled::Factory
cellFactory(const std::shared_ptr<Cr>& model)
{
  return [model]() {
    auto cell = std::make_shared<Cr>();
    cell->setSamplers(model->getSamplers());
    cell->setClashRejection(model->getClashRejection());
    const ConsensusExtractor& from = model->getExtractor();
    ConsensusExtractor& to = cell->getExtractor();
    to.setSeedMode(from.getSeedMode());
    to.setPairExtraction(from.getPairExtraction());
    to.setClosingPairs(from.getClosingPairs());
    to.setHoleFilling(from.getHoleFilling());
    to.setPairWindow(from.getPairWindow());
    to.setMinVotes(from.getMinVotes());
    to.setScoreMode(from.getScoreMode());
    setRadiusRatioQuality(*cell);
    return cell;
  };
}

/** A TiledConsensusReconstruction with its cell model (Python side). */
struct TiledHolder
{
  std::shared_ptr<Tiled> tiled = std::make_shared<Tiled>();
  std::shared_ptr<Cr> cell = std::make_shared<Cr>();
};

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

void
bindReconstructions(py::module_& m)
{
  py::class_<ClassMesh>(m, "Mesh",
                        "The mesh of a reconstruction class: faces into the "
                        "given points.")
    .def_readonly("faces", &ClassMesh::faces, "int32 (F, 3): indices into the points")
    .def_readonly("scores", &ClassMesh::scores, "float32 (F,): consensus score per face")
    .def_readonly("origins", &ClassMesh::origins,
                  "tiled: uint32 (F,) cell (or stitch) of each face; else None")
    .def_readonly("stage_seconds", &ClassMesh::stage_seconds,
                  "[(stage, seconds)] of the run")
    .def_readonly("points", &ClassMesh::points, "the points given")
    .def_readonly("normals", &ClassMesh::normals, "the normals given")
    .def("__len__", [](const ClassMesh& mesh) { return py::len(mesh.faces); });

  py::class_<Cr, std::shared_ptr<Cr>>(m, "ConsensusReconstruction", R"doc(
Consensus meshing as a PCL reconstruction class: runs every sampler over the cloud
(each sample mesh votes for its triangles), then extracts the manifold, consistently
oriented mesh the samples agree on most. With no sampler, one TangentDelaunaySampler.
Normals must be oriented consistently. Results are identical for any thread count.
Keyword arguments set the properties (including the extraction settings, e.g.
min_votes=2).)doc")
    .def(keywordInit<Cr>("ConsensusReconstruction"))
    .def_property("samplers", &Cr::getSamplers, &Cr::setSamplers,
                  "The samplers (a list); [] = one TangentDelaunaySampler.")
    .def("add_sampler", &Cr::addSampler, py::arg("sampler"))
    .def_property("clash_rejection", &Cr::getClashRejection, &Cr::setClashRejection,
                  "Reject candidates intersecting the mesh so far. Default True.")
    .def_property("threads", &Cr::getNumberOfThreads, &Cr::setNumberOfThreads,
                  "Threads for the samplers (0 = all, the default).")
    .def_property(
      "seed_mode",
      [](Cr& c) { return kSeedModes[static_cast<int>(c.getExtractor().getSeedMode())]; },
      [](Cr& c, const std::string& v) {
        c.getExtractor().setSeedMode(
          static_cast<SeedMode>(pick(v, kSeedModes, "seed_mode")));
      },
      "Extraction: 'grow' (default; components grow from seeds) or 'islands'.")
    .def_property(
      "pairs", [](Cr& c) { return c.getExtractor().getPairExtraction(); },
      [](Cr& c, bool v) { c.getExtractor().setPairExtraction(v); },
      "Extraction: gap-crossing pairs. Default True.")
    .def_property(
      "closing_pairs", [](Cr& c) { return c.getExtractor().getClosingPairs(); },
      [](Cr& c, bool v) { c.getExtractor().setClosingPairs(v); },
      "Extraction: closing pairs where growth fronts meet. Default True.")
    .def_property(
      "hole_filling", [](Cr& c) { return c.getExtractor().getHoleFilling(); },
      [](Cr& c, std::size_t v) { c.getExtractor().setHoleFilling(v); },
      "Extraction: close boundary loops of at most this many edges. Default 16; < 3 off.")
    .def_property(
      "pair_window", [](Cr& c) { return c.getExtractor().getPairWindow(); },
      [](Cr& c, float v) { c.getExtractor().setPairWindow(v); },
      "Extraction: pair partner score window. Default 0.9, in (0, 1].")
    .def_property(
      "min_votes", [](Cr& c) { return c.getExtractor().getMinVotes(); },
      [](Cr& c, std::uint32_t v) { c.getExtractor().setMinVotes(v); },
      "Extraction: candidates with fewer votes are ignored. Default 1.")
    .def_property(
      "score", [](Cr& c) { return toString(c.getExtractor().getScoreMode()); },
      [](Cr& c, const std::string& v) {
        c.getExtractor().setScoreMode(
          static_cast<ScoreMode>(pick(v, kScoreModes, "score")));
      },
      "Candidate order: 'votes' (default), 'quality' (radius ratio) or 'votes-quality'.")
    .def(
      "set_constraints",
      [](Cr& c, const py::object& faces, std::size_t points) {
        c.setConstraints(toTriangles(faces, points, "constraints"));
      },
      py::arg("faces"), py::arg("points"),
      "Triangles (F, 3) into the points (of which there are points), added first and "
      "kept exactly.")
    .def_property_readonly(
      "extraction_stats",
      [](const Cr& c) {
        const ExtractionStats& s = c.getExtractionStats();
        py::dict d;
        d["candidates"] = s.candidates;
        d["below_min_votes"] = s.below_min_votes;
        d["added"] = s.added;
        d["seeds"] = s.seeds;
        d["pairs"] = s.pairs;
        d["closing_pairs"] = s.closing_pairs;
        d["holes_filled"] = s.holes_filled;
        d["fill_triangles"] = s.fill_triangles;
        d["discarded"] = s.discarded;
        d["filtered"] = s.filtered;
        d["skipped"] = s.skipped;
        d["constraints_added"] = s.constraints_added;
        d["constraints_rejected"] = s.constraints_rejected;
        return d;
      },
      "Statistics of the last extraction.")
    .def_property_readonly(
      "candidates", [](const Cr& c) { return c.getVotes().size(); },
      "Distinct candidate triangles of the last run.")
    .def(
      "reconstruct",
      [](Cr& c, const py::object& points, const py::object& normals,
         const py::object& progress) {
        setRadiusRatioQuality(c);
        return reconstructWith(c, points, normals, progress, "ConsensusReconstruction");
      },
      py::arg("points"), py::arg("normals"), py::kw_only(),
      py::arg("progress") = py::none(), R"doc(
Meshes points (N, 3) with their oriented normals (N, 3), float32 or float64: a Mesh
whose faces index the points. The GIL is released; Ctrl-C raises KeyboardInterrupt
within about a second; progress: a callable taking a ProgressEvent.)doc")
    .def(
      "request_stop",
      [](const Cr& c) {
        if (c.getRunControl())
          c.getRunControl()->requestStop();
      },
      "Asks the run in progress to stop (CancelledError).");

  py::class_<TiledHolder, std::shared_ptr<TiledHolder>>(m, "TiledConsensusReconstruction",
                                                        R"doc(
Tiled consensus meshing: cells meshed independently and in parallel, then stitched by
constrained consensus in thin bands along the faces between cells. The output is the
same for any number of threads; memory is bounded by the cells in flight. Each cell is
meshed by a ConsensusReconstruction with the samplers and extraction settings of
`cell` (a ConsensusReconstruction used as a model). Keyword arguments set the
properties.)doc")
    .def(py::init([](const py::kwargs& kw) {
      auto t = std::make_shared<TiledHolder>();
      if (kw.size() > 0)
        applyKeywords(py::cast(t), kw, "TiledConsensusReconstruction");
      return t;
    }))
    .def_property(
      "cell", [](const TiledHolder& t) { return t.cell; },
      [](TiledHolder& t, const std::shared_ptr<Cr>& c) {
        if (!c)
          throw py::value_error("cell must be a ConsensusReconstruction");
        t.cell = c;
      },
      "The model of every cell's (and band's) reconstruction.")
    .def_property(
      "tiling_mode",
      [](const TiledHolder& t) {
        return kTilingModes[static_cast<int>(t.tiled->getTilingMode())];
      },
      [](TiledHolder& t, const std::string& v) {
        t.tiled->setTilingMode(
          static_cast<TilingMode>(pick(v, kTilingModes, "tiling_mode")));
      },
      "'octree' (default), 'slabs' or 'grid'.")
    .def_property(
      "target_points_per_cell",
      [](const TiledHolder& t) { return t.tiled->getTargetPointsPerCell(); },
      [](TiledHolder& t, std::size_t n) { t.tiled->setTargetPointsPerCell(n); },
      "Target points per cell. Default 50000.")
    .def_property(
      "band_width", [](const TiledHolder& t) { return t.tiled->getBandWidth(); },
      [](TiledHolder& t, double w) { t.tiled->setBandWidth(w); },
      "Band width as a fraction of the cell size. Default 0.075; in (0, 0.5].")
    .def_property(
      "seam_zipping", [](const TiledHolder& t) { return t.tiled->getSeamZipping(); },
      [](TiledHolder& t, bool z) { t.tiled->setSeamZipping(z); },
      "Zip the cracks stitches leave. Default True.")
    .def_property(
      "threads", [](const TiledHolder& t) { return t.tiled->getNumberOfThreads(); },
      [](TiledHolder& t, unsigned n) { t.tiled->setNumberOfThreads(n); },
      "Threads over cells (0 = all, the default).")
    .def_property_readonly(
      "cells", [](const TiledHolder& t) { return t.tiled->getCells().size(); },
      "Cells of the last run.")
    .def(
      "reconstruct",
      [](TiledHolder& t, const py::object& points, const py::object& normals,
         const py::object& progress) {
        t.tiled->setCellFactory(cellFactory(t.cell));
        ClassMesh mesh = reconstructWith(*t.tiled, points, normals, progress,
                                         "TiledConsensusReconstruction");
        std::vector<std::uint32_t> origins = t.tiled->getTriangleOrigins();
        const auto n = static_cast<py::ssize_t>(origins.size());
        mesh.origins = ownedArray(std::move(origins), {n});
        return mesh;
      },
      py::arg("points"), py::arg("normals"), py::kw_only(),
      py::arg("progress") = py::none(),
      "As ConsensusReconstruction.reconstruct(); the Mesh also has origins.")
    .def(
      "request_stop",
      [](const TiledHolder& t) {
        if (t.tiled->getRunControl())
          t.tiled->getRunControl()->requestStop();
      },
      "Asks the run in progress to stop (CancelledError).");
}

} // namespace

void
bindClasses(py::module_& m)
{
  bindSamplers(m);
  bindReconstructions(m);
}

} // namespace python
} // namespace pcl_consensus
