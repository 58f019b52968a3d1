/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The reconstruction classes, for those who compose their own run:
 * ConsensusReconstruction (with the ConsensusExtractor settings) and
 * TiledConsensusReconstruction over pcl::PointNormal (the explicitly instantiated
 * versions), and the Mesh they return; the samplers are in samplers_binding.cpp.
 * Settings are Python properties, and every constructor takes them as keyword
 * arguments. Enumerations are their option-table words ("votes", "islands", "octree").
 */
#include "arrays.h"
#include "bindings.h"
#include "keywords.h"
#include "run_watcher.h"

#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/pipeline_options.h>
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
using Cr = ConsensusReconstruction<PN>;
using Tiled = TiledConsensusReconstruction<PN>;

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
  if (cr.getExtractor().getScoreMode() != ScoreMode::Frequency)
    cr.setRadiusRatioQuality();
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
  bindReconstructions(m);
}

} // namespace python
} // namespace pcl_consensus
