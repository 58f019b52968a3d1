/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * MeshingPipeline::run, stage by stage (docs/design.md §12). Each stage is one method of
 * Run, which owns the timings, the progress events and the notes of one run.
 */
#include "core/geometry.h"
#include "pipeline/denoise.h"
#include "pipeline/layer_detection.h"
#include "pipeline/normal_orientation.h"
#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_list_sampler.h>
#include <pcl_consensus/organized_grid_sampler.h>
#include <pcl_consensus/pipeline.h>
#include <pcl_consensus/reconstruction_sampler.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include "pipeline/depth_denoise.h"
#include "pipeline/duplicate_points.h"
#include "pipeline/lattice_normals.h"
#include "pipeline/outlier_points.h"

#include <pcl/common/time.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <exception>
#include <new>
#include <thread>

namespace pcl_consensus {

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

/** A failed stage: the status and its one-line message. */
struct Failure
{
  PipelineStatus status;
  std::string message;
};

/** Samplers and extractor options of a consensus run; unset options keep the library
 * defaults. Given meshes, when there are any, replace the samplers. Returns the BPA
 * sweep when one was added (its overfull count goes into the report), else null. */
std::shared_ptr<BallPivotingSampler<pcl::PointNormal>>
configureConsensus(const PipelineOptions& o, SamplerKind kind,
                   ConsensusReconstruction<pcl::PointNormal>& cr)
{
  std::shared_ptr<BallPivotingSampler<pcl::PointNormal>> added;
  const bool bpa = kind == SamplerKind::Bpa || kind == SamplerKind::Both;
  const bool tsd = kind == SamplerKind::TangentDelaunay || kind == SamplerKind::Both;
  if (bpa) {
    auto sweep = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
    if (o.samples)
      sweep->setNumberOfRadii(*o.samples);
    if (!o.radii.empty())
      sweep->setRadii(o.radii);
    cr.addSampler(sweep);
    added = sweep;
  }
  if (kind == SamplerKind::GreedyProjection)
    cr.addSampler(makeGreedyProjectionSweep<pcl::PointNormal>());
  if (tsd) {
    auto sampler = std::make_shared<TangentDelaunaySampler<pcl::PointNormal>>();
    if (o.k)
      sampler->setK(*o.k);
    if (o.seed_cover)
      sampler->setSeedCover(*o.seed_cover);
    cr.addSampler(sampler);
  }
  return added;
}

/** Extractor options; the quality score modes rank by the radius ratio over \a cloud. */
void
configureExtraction(const PipelineOptions& o, ScoreMode score,
                    const Cloud::ConstPtr& cloud,
                    ConsensusReconstruction<pcl::PointNormal>& cr)
{
  ConsensusExtractor& ex = cr.getExtractor();
  ex.setScoreMode(score);
  if (score != ScoreMode::Frequency)
    ex.setQualityFunction([cloud](const Triangle& t) {
      const Eigen::Vector3f a = (*cloud)[t.v[0]].getVector3fMap();
      const Eigen::Vector3f b = (*cloud)[t.v[1]].getVector3fMap();
      const Eigen::Vector3f c = (*cloud)[t.v[2]].getVector3fMap();
      return static_cast<float>(geometry::radiusRatio(a, b, c));
    });
  if (o.pairs)
    ex.setPairExtraction(*o.pairs);
  if (o.islands)
    ex.setSeedMode(*o.islands ? SeedMode::Islands : SeedMode::Grow);
  if (o.min_votes)
    ex.setMinVotes(*o.min_votes);
  if (o.clash)
    cr.setClashRejection(*o.clash);
  cr.setNumberOfThreads(o.threads);
}

} // namespace

/** One run: the stages in order, their timings, progress events and notes. */
class MeshingPipeline::Run
{
public:
  Run(const MeshingPipeline& p, const PipelineInput& in, PipelineResult& r) :
    p_(p), o_(p.options_), in_(in), r_(r), stage_count_(p.stageCount(in)),
    nested_(p.control_->child())
  {
    // The classes' own stages ("sampling", "extraction", "cells", ...) become stages
    // of the run; their events arrive serialised (RunControl::progress).
    nested_->setProgressCallback([this](const ProgressEvent& e) { substage(e); });
  }

  void execute()
  {
    if (p_.executor_ && p_.executor_->servesJobs()) {
      // This process meshes the cells and stitches another one ships to it
      // (TileExecutor::servesJobs()): no input, no stage of its own but those.
      r_.cloud.reset(new Cloud);
      meshTiled();
      return;
    }
    filterFinite();
    if (!in_.meshes.empty())
      matchMeshes();
    prepareNormals();
    if (o_.denoise != DenoiseMode::None)
      denoise();
    if (!in_.meshes.empty())
      orientMeshes();
    if (in_.meshes.empty() && faces_.empty())
      setDuplicatesAside();
    const std::string& how = r_.report.run.orientation;
    if (!o_.keep_outliers && in_.cloud->height <= 1 && how != "input"
        && how != "mesh-faces")
      setOutliersAside();
    mesh();
    restoreDuplicates();
    if (o_.close_holes > 0 || o_.watertight)
      closeHoles();
    if (p_.report_level_ != ReportLevel::None)
      report();
    checkStop(); // a stop during the report still gives no mesh
  }

private:
  // ------------------------------------------------------------ bookkeeping
  void begin(const char* name, const std::string& detail = {})
  {
    checkStop();
    name_ = name;
    detail_ = detail;
    watch_.reset();
    emit(0, 1);
  }
  void end(bool timed = true)
  {
    if (timed)
      r_.report.mesh.stage_seconds.emplace_back(name_, watch_.getTimeSeconds());
    if (last_done_ != last_total_) // a class's stage has sent its last event itself
      emit(last_total_, last_total_);
    ++stage_index_;
  }
  /** A stop request ends the run here (a relaxed atomic load). */
  void checkStop() const
  {
    if (p_.control_->stopRequested())
      fail(PipelineStatus::Cancelled, "cancelled");
  }
  /** An event of a class's stage: a new name closes the open stage (the class times its
   * stages itself) and opens the next; with two samplers, the second's samples count on
   * from the first's, so that done never goes back within a stage. */
  void substage(const ProgressEvent& e)
  {
    if (e.stage != name_) {
      if (open_)
        end(false);
      name_ = e.stage;
      detail_ = e.detail;
      offset_ = 0;
      open_ = true;
    } else if (e.detail != detail_) {
      detail_ = e.detail;
      offset_ = last_total_;
    }
    emit(offset_ + e.done, offset_ + e.total);
  }
  /** Closes the last stage a class opened. */
  void endSubstages()
  {
    if (open_)
      end(false);
    open_ = false;
  }
  void emit(std::size_t done, std::size_t total)
  {
    last_done_ = done;
    last_total_ = total;
    if (!p_.progress_)
      return;
    ProgressEvent e;
    e.stage = name_;
    e.detail = detail_;
    e.done = done;
    e.total = total;
    e.stage_index = stage_index_;
    e.stage_count = stage_count_;
    p_.progress_(e);
  }
  void note(const char* fmt, ...) const
  {
    if (!p_.note_)
      return;
    char buf[512];
    va_list args;
    va_start(args, fmt);
    std::vsnprintf(buf, sizeof(buf), fmt, args);
    va_end(args);
    p_.note_(buf);
  }
  [[noreturn]] void fail(PipelineStatus status, const std::string& message) const
  {
    throw Failure{status, message};
  }

  // ------------------------------------------------------------ stages
  /** Stage 1: finite points in input order, and where each came from. O(n). */
  void filterFinite()
  {
    const Cloud& in = *in_.cloud;
    r_.cloud.reset(new Cloud);
    Cloud& cloud = *r_.cloud;
    cloud.reserve(in.size());
    r_.kept_indices.reserve(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
      if (!in[i].getVector3fMap().allFinite())
        continue;
      pcl::PointNormal p = in[i];
      if (!in_.has_normals)
        p.normal_x = p.normal_y = p.normal_z = std::numeric_limits<float>::quiet_NaN();
      p.curvature = 0.f;
      cloud.push_back(p);
      r_.kept_indices.push_back(static_cast<std::uint32_t>(i));
    }
    if (!in_.polygons.empty()) { // the input's faces over the kept points
      std::vector<std::uint32_t> kept_of(in.size(), kNone);
      for (std::size_t k = 0; k < r_.kept_indices.size(); ++k)
        kept_of[r_.kept_indices[k]] = static_cast<std::uint32_t>(k);
      Triangles all;
      polygonsToTriangles(in_.polygons, all);
      for (const Triangle& t : all) {
        if (t.v[0] >= in.size() || t.v[1] >= in.size() || t.v[2] >= in.size())
          continue;
        const Triangle m(kept_of[t.v[0]], kept_of[t.v[1]], kept_of[t.v[2]]);
        if (m.v[0] != kNone && m.v[1] != kNone && m.v[2] != kNone && !m.isDegenerate())
          faces_.push_back(m);
      }
    }
    cloud.width = static_cast<std::uint32_t>(cloud.size());
    cloud.height = 1;
    cloud.is_dense = true;
    cloud.sensor_origin_.head<3>() = in_.sensor_origin;
    cloud.sensor_origin_[3] = 0.f;
    PipelineRunInfo& run = r_.report.run;
    run.points_in_file = in.size();
    run.dropped_non_finite = in.size() - cloud.size();
    if (run.dropped_non_finite > 0)
      note("dropped %zu of %zu points with NaN/Inf coordinates; OUTPUT keeps the other "
           "%zu in input order",
           run.dropped_non_finite, in.size(), cloud.size());
    if (cloud.size() < 3)
      fail(PipelineStatus::InvalidInput, in_.name + ": only "
                                           + std::to_string(cloud.size())
                                           + " finite points, at least 3 are needed");
  }

  /** Stage 2 (given meshes): vertices onto the points. O(V log n). */
  void matchMeshes()
  {
    begin("matching", std::to_string(in_.meshes.size()) + " meshes");
    MatchedMeshes& m = r_.report.run.matched;
    std::string error;
    if (!matchMeshesToCloud(in_.meshes, *r_.cloud, m, error))
      fail(PipelineStatus::InvalidInput, error);
    end();
    if (m.dropped_unmatched + m.dropped_degenerate > 0)
      note("--from-meshes: dropped %zu of %zu triangles with a vertex matching no INPUT "
           "point within %.3g, %zu collapsed",
           m.dropped_unmatched, m.triangles_in, m.tolerance, m.dropped_degenerate);
  }

  /** Stage 3: normals by the policy. */
  void prepareNormals()
  {
    Cloud& cloud = *r_.cloud;
    std::string& how = r_.report.run.normals;
    const std::size_t invalid = in_.has_normals ? countInvalidNormals(cloud) : 0;
    if (o_.normals == NormalsPolicy::Keep) {
      if (!in_.has_normals)
        fail(PipelineStatus::InvalidInput, in_.name + " has no normals (--normals keep)");
      if (invalid > 0)
        fail(PipelineStatus::InvalidInput,
             in_.name + ": " + std::to_string(invalid) + " of "
               + std::to_string(cloud.size())
               + " normals are NaN or zero (--normals keep)");
    }
    if (o_.normals != NormalsPolicy::Estimate && in_.has_normals && invalid == 0) {
      begin("normals", "keeping the input's");
      normalizeNormals(cloud);
      end();
      how = "kept";
      r_.report.run.orientation = "input";
      return;
    }
    if (o_.normals == NormalsPolicy::Auto && !faces_.empty()) {
      // A mesh brings its own normals; vertices no face uses are not on its surface
      // (a retiling re-meshes the surface), so they stay unmeshed.
      begin("normals", "from the mesh's faces");
      const std::size_t given = normalsFromFaces(cloud, faces_);
      how = "from the input mesh's faces (area-weighted)";
      r_.report.run.orientation = "mesh-faces";
      if (given < cloud.size())
        note("%zu of %zu vertices are on no face of the input mesh: they are not meshed",
             cloud.size() - given, cloud.size());
      end();
      return;
    }
    if (o_.normals == NormalsPolicy::Auto && samplerKind() == SamplerKind::Grid) {
      begin("normals", "from the pixel lattice");
      latticeNormalsOfFrame();
      how = "from the pixel lattice, oriented toward the sensor origin";
      // A depth frame is seen from one point: --viewpoint if given, else its sensor.
      r_.report.run.orientation = o_.viewpoint ? "viewpoint" : "sensor";
      end();
      return;
    }
    if (o_.normals == NormalsPolicy::Auto && in_.has_normals)
      note("%zu of %zu input normals are NaN or zero: estimating all (k = %u)", invalid,
           cloud.size(), o_.normal_k);
    else if (o_.normals == NormalsPolicy::Auto)
      note("%s has no normals: estimating them (k = %u)", in_.name.c_str(), o_.normal_k);
    begin("normals", "estimating, k = " + std::to_string(o_.normal_k));
    if (!estimateNormals(cloud, o_.normal_k, o_.threads))
      fail(PipelineStatus::InvalidInput, in_.name + ": normal estimation failed ("
                                           + std::to_string(cloud.size()) + " points)");
    orient();
    const std::size_t bad = countInvalidNormals(cloud);
    if (bad > 0)
      note("%zu points have no estimable normal (too few distinct neighbours); they are "
           "not meshed",
           bad);
    end();
  }

  /** The sides of estimated normals (docs/orientation.md): toward --viewpoint, the
   * --viewpoints, the input's sensor origin, else decided globally. */
  void orient()
  {
    Cloud& cloud = *r_.cloud;
    PipelineRunInfo& run = r_.report.run;
    std::string& how = run.normals;
    if (o_.viewpoint) {
      orientNormalsTowardViewpoint(cloud, *o_.viewpoint);
      how = "estimated, oriented toward --viewpoint";
      run.orientation = "viewpoint";
    } else if (!o_.viewpoints.empty()) {
      const std::size_t oriented
        = orientNormalsTowardViewpoints(cloud, o_.viewpoints, &r_.kept_indices);
      how = "estimated, oriented toward the --viewpoints";
      run.orientation = "viewpoints";
      if (oriented < cloud.size() - countInvalidNormals(cloud))
        note("--viewpoints: %zu points are in no scan's range; their normals keep PCA's "
             "sign",
             cloud.size() - countInvalidNormals(cloud) - oriented);
    } else if (in_.has_sensor_origin) {
      orientNormalsTowardViewpoint(cloud, in_.sensor_origin);
      how = "estimated, oriented toward the sensor origin";
      run.orientation = "sensor";
    } else {
      GlobalOrientationOptions go;
      go.k = std::min(o_.normal_k, 10u);
      go.threads = o_.threads;
      GlobalOrientationStats stats;
      pcl::StopWatch watch;
      if (!orientNormalsGlobally(cloud, go, &stats))
        fail(PipelineStatus::InvalidInput, in_.name + ": normal orientation failed");
      how = "estimated, oriented globally";
      run.orientation = "global";
      run.orientation_scene = stats.scene;
      run.orientation_regions = stats.regions;
      run.orientation_flipped = stats.regions_flipped;
      note("orientation: global, scene %s, %zu regions, %zu flipped against the seed "
           "rule (%.2f s)",
           stats.scene.c_str(), stats.regions, stats.regions_flipped,
           watch.getTimeSeconds());
    }
  }

  /** Stage 4: the MLS projection moves the points onto one surface — asked for, or
   * (auto) when the cloud is layered: overlapping registered scans, whose sheets a
   * single interpolating mesh can only zig-zag between (docs/design.md §12). A mesh
   * input or given meshes are never moved by auto: their vertices are the surface. */
  void denoise()
  {
    PipelineRunInfo& run = r_.report.run;
    run.denoise_requested = o_.denoise;
    if (o_.denoise == DenoiseMode::Depth
        || (o_.denoise == DenoiseMode::Auto && in_.meshes.empty() && faces_.empty()
            && samplerKind() == SamplerKind::Grid)) {
      denoiseDepth();
      return;
    }
    if (o_.denoise == DenoiseMode::Auto) {
      if (!faces_.empty() || !in_.meshes.empty())
        return;
      begin("layers", "measuring");
      LayerStats layers;
      LayerDetectionOptions lo;
      lo.threads = o_.threads;
      const bool measured = detectLayers(*r_.cloud, layers, lo);
      end();
      run.layers_measured = measured;
      run.layer_ratio = layers.ratio;
      run.layer_thickness = layers.thickness;
      if (!measured || !layers.layered)
        return;
      ++stage_count_; // the MLS stage the options could not foresee
      note("denoise: auto -> mls, the cloud is layered (thickness %.3g, %.2f x the "
           "spacing)",
           layers.thickness, layers.ratio);
    }
    // The raw points stay the reference of the roughness (what the mesh approximates).
    raw_positions_.resize(r_.cloud->size());
    raw_normals_.resize(r_.cloud->size());
    for (std::size_t i = 0; i < r_.cloud->size(); ++i) {
      raw_positions_[i] = (*r_.cloud)[i].getVector3fMap();
      raw_normals_[i] = (*r_.cloud)[i].getNormalVector3fMap();
    }
    begin("denoise", "MLS projection");
    MlsResult mls;
    if (!projectMovingLeastSquares(r_.cloud, o_.mls_radius ? *o_.mls_radius : 0.0,
                                   o_.threads, mls))
      fail(PipelineStatus::InvalidInput,
           in_.name + ": cannot derive an MLS radius (duplicate points?)");
    end();
    run.denoise = DenoiseMode::Mls;
    run.mls_radius = mls.radius;
    run.mls_points_moved = mls.moved;
    r_.report.mesh.points_moved = true;
    note("MLS (radius %.4g) moved %zu of %zu points", mls.radius, mls.moved,
         r_.cloud->size());
  }

  /** The lattice of the frame (kept points' input indices are their pixels). */
  const PointLattice& lattice()
  {
    if (lattice_.width == 0
        && !lattice_.build(in_.cloud->width, in_.cloud->height, r_.kept_indices))
      fail(PipelineStatus::InvalidInput,
           in_.name + ": the pixel lattice is inconsistent");
    return lattice_;
  }
  /** Where a depth frame was seen from: --viewpoint, else the input's sensor origin,
   * else the frame's origin. */
  Eigen::Vector3f viewpoint() const
  {
    if (o_.viewpoint)
      return *o_.viewpoint;
    return in_.has_sensor_origin ? in_.sensor_origin : Eigen::Vector3f::Zero();
  }
  void latticeNormalsOfFrame()
  {
    latticeNormals(*r_.cloud, lattice(), r_.kept_indices, viewpoint(), o_.threads);
  }

  /** Denoise "depth" (asked, or auto on a depth frame): every point along its ray onto
   * an edge-preserving fit of the depth image (depth_denoise.h); the lattice normals
   * are then taken again over the smoothed points. */
  void denoiseDepth()
  {
    if (!imageLattice())
      fail(PipelineStatus::InvalidInput,
           in_.name + ": --denoise depth needs an organized cloud (a depth image)");
    PipelineRunInfo& run = r_.report.run;
    raw_positions_.resize(r_.cloud->size());
    raw_normals_.resize(r_.cloud->size());
    for (std::size_t i = 0; i < r_.cloud->size(); ++i) {
      raw_positions_[i] = (*r_.cloud)[i].getVector3fMap();
      raw_normals_[i] = (*r_.cloud)[i].getNormalVector3fMap();
    }
    begin("denoise", "along the viewing rays");
    DepthDenoiseOptions dopt;
    if (o_.depth_step)
      dopt.depth_step = *o_.depth_step;
    dopt.threads = o_.threads;
    DepthDenoiseStats stats;
    DepthDenoiseScratch scratch;
    denoiseDepthAlongRays(*r_.cloud, lattice(), r_.kept_indices, viewpoint(), dopt, stats,
                          scratch);
    if (r_.report.run.normals.rfind("from the pixel lattice", 0) == 0)
      latticeNormalsOfFrame();
    end();
    run.denoise = DenoiseMode::Depth;
    run.depth_step = dopt.depth_step;
    run.depth_points_moved = stats.moved;
    run.depth_mean_shift = stats.mean_shift;
    r_.report.mesh.points_moved = stats.moved > 0;
    note("depth denoise (steps %.3g z^2) moved %zu of %zu points along their rays, by "
         "%.3g on average",
         dopt.depth_step, stats.moved, r_.cloud->size(), stats.mean_shift);
  }

  /** After the normals (and MLS): given meshes agree with them. */
  void orientMeshes()
  {
    orientMeshesLikeNormals(*r_.cloud, r_.report.run.matched);
    if (r_.report.run.matched.flipped_meshes > 0)
      note("--from-meshes: reversed %zu meshes whose faces disagreed with the normals",
           r_.report.run.matched.flipped_meshes);
  }

  /** The extractor's candidate order: as asked, else votes. A mesh input (retiling)
   * needs no other order: its face normals and its own vertices are what raise the
   * quality (docs/design.md §12); votes × radius ratio also closes the data's holes. */
  ScoreMode scoreMode() const { return o_.score ? *o_.score : ScoreMode::Frequency; }

  /** The samplers of a consensus run: as asked, else grid triangulations for a depth
   * image (an organized cloud: its pixel lattice is the best mesh there is, in a small
   * fraction of tangent Delaunay's time), else tangent Delaunay. */
  SamplerKind samplerKind() const
  {
    if (o_.sampler_given || o_.method != MeshingMethod::Consensus || !imageLattice())
      return o_.sampler;
    return SamplerKind::Grid;
  }

  /** Whether the input is organized and its lattice is an image's: neighbouring pixels
   * are near neighbours in space (median length of the horizontal pixel edges at most
   * 3x the median nearest-neighbour distance). An organized cloud that is not a depth
   * image (points merely stored in rows) gets tangent Delaunay. O(n + m log n). */
  bool imageLattice() const
  {
    if (!image_lattice_)
      image_lattice_ = measureImageLattice();
    return *image_lattice_;
  }
  bool measureImageLattice() const
  {
    const Cloud& in = *in_.cloud;
    if (!(in.height > 1 && std::size_t{in.width} * in.height == in.size()))
      return false;
    std::vector<float> edges;
    const std::size_t stride = std::max<std::size_t>(1, in.size() / 20000);
    for (std::size_t i = 0; i + 1 < in.size(); i += stride) {
      if ((i + 1) % in.width == 0)
        continue;
      const Eigen::Vector3f a = in[i].getVector3fMap(), b = in[i + 1].getVector3fMap();
      if (a.allFinite() && b.allFinite())
        edges.push_back((a - b).norm());
    }
    const double nearest = medianNeighbourSpacing(*r_.cloud, 1);
    if (edges.empty() || !(nearest > 0.0))
      return false;
    const auto mid = edges.begin() + static_cast<std::ptrdiff_t>(edges.size() / 2);
    std::nth_element(edges.begin(), mid, edges.end());
    return *mid <= 3.0 * nearest;
  }

  /** OrganizedGridSampler over the input's lattice: the kept points' input indices are
   * their pixels. Seen from one viewpoint, triangles of disjoint pixel footprints
   * cannot intersect, so the clash filter (3x the time, vetoes nothing) is off unless
   * asked for. Closing pairs are off: the lattice already offers every connection a
   * frame has, so a gap the extraction leaves is a depth jump, and a closing pair can
   * only bridge it (Kinect frame: +24k faces, +6 m² of risers, 40 → 780 holes). */
  void addGridSampler(ConsensusReconstruction<pcl::PointNormal>& cr)
  {
    const Cloud& in = *in_.cloud;
    if (!imageLattice())
      fail(PipelineStatus::InvalidInput,
           in_.name
             + ": --sampler grid needs an organized cloud whose rows and columns "
               "are neighbours (a depth image)");
    auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
    grid->setLattice(in.width, in.height, r_.kept_indices);
    grid->setViewpoint(o_.viewpoint            ? *o_.viewpoint
                       : in_.has_sensor_origin ? in_.sensor_origin
                                               : Eigen::Vector3f::Zero());
    cr.addSampler(grid);
    cr.setClashRejection(false);
    cr.getExtractor().setClosingPairs(false);
    grid_ = grid;
  }

  /** The grid sampler's consensus without the vote table: its candidates straight from
   * the lattice (OrganizedGridSampler::getCandidates(), the same list as the table's),
   * then the extractor configured as ConsensusReconstruction would run it without the
   * clash filter (no hole filling: a filled ear is checked by that filter only). The
   * same mesh as reconstruct(cr) (test_pipeline), at a fraction of the sampling time. */
  void meshLattice(ConsensusReconstruction<pcl::PointNormal>& cr)
  {
    begin("sampling", "lattice votes");
    grid_->setInputCloud(r_.cloud);
    std::vector<VotedTriangle> candidates;
    if (!grid_->prepare() || !grid_->getCandidates(candidates))
      fail(PipelineStatus::InvalidInput, in_.name
                                           + ": the pixel lattice has nothing to "
                                             "triangulate");
    end();
    begin("extraction");
    ConsensusExtractor& ex = cr.getExtractor();
    ex.setHoleFilling(0);
    ex.setNumberOfThreads(o_.threads);
    ex.setRunControl(nested_);
    const bool ok = ex.extract(candidates, r_.triangles, r_.scores);
    ex.setRunControl(RunControl::Ptr());
    checkStop();
    if (!ok)
      r_.triangles.clear();
    end();
    r_.report.mesh.candidates = candidates.size();
    r_.report.mesh.samples = grid_->getNumberOfSamples();
  }

  /** Stage 5: the method. */
  void mesh()
  {
    PipelineRunInfo& run = r_.report.run;
    run.method = toString(o_.method);
    if (o_.method != MeshingMethod::Bpa)
      run.score = toString(scoreMode());
    if (o_.method == MeshingMethod::Bpa)
      meshBallPivoting();
    else if (o_.method == MeshingMethod::Tiled)
      meshTiled();
    else
      meshConsensus();
    checkStop();
    if (r_.triangles.empty() && !meshedElsewhere())
      fail(PipelineStatus::NoMesh, "no mesh produced from " + in_.name + " ("
                                     + std::to_string(r_.cloud->size()) + " points, "
                                     + std::to_string(r_.report.mesh.candidates)
                                     + " candidate triangles)");
  }

  /** The guard of issue 19 in the report and as one note (the app silences the
   * library's PCL_WARN): balls far larger than the local spacing, the slow case. */
  void reportOverfull(std::size_t overfull)
  {
    r_.report.run.ball_pivoting = true;
    r_.report.run.overfull_pivots = overfull;
    if (overfull > 0)
      note("ball pivoting: %zu pivots or seed attempts read more than %zu points each "
           "(balls far larger than the local spacing, which is slow; smaller radii or "
           "BallPivotingSampler::setMaxSpacingRatio bound it)",
           overfull, BallPivotingStats::kOverfullReads);
  }

  /** A tiled run whose mesh another process assembles (TileExecutor::finishesRun). */
  bool meshedElsewhere() const
  {
    return o_.method == MeshingMethod::Tiled && p_.executor_
           && !p_.executor_->finishesRun();
  }

  void meshBallPivoting()
  {
    std::vector<double> radii = o_.radii;
    if (radii.empty()) {
      begin("radii");
      BallPivotingSampler<pcl::PointNormal> sweep;
      sweep.setNumberOfRadii(o_.samples ? *o_.samples : 3);
      // Plain passes take cloud units: the sweep's rule on the cloud as it is.
      sweep.setRadiusScaling(
        BallPivotingSampler<pcl::PointNormal>::RadiusScaling::absolute);
      sweep.setInputCloud(r_.cloud);
      if (!sweep.prepare())
        fail(PipelineStatus::InvalidInput, in_.name + ": cannot derive ball radii");
      radii = sweep.getSampleRadii();
      end();
    }
    begin("ball_pivoting", std::to_string(radii.size()) + " radii");
    BallPivoting<pcl::PointNormal> bpa;
    bpa.setRunControl(p_.control_->child());
    bpa.setInputCloud(r_.cloud);
    bpa.setRadii(radii);
    if (!bpa.reconstructTriangles(r_.triangles))
      r_.triangles.clear();
    end();
    reportOverfull(bpa.getOverfullPivots());
    r_.report.mesh.samples = 1;
    r_.report.mesh.candidates = r_.triangles.size();
  }

  void meshTiled()
  {
    TiledConsensusReconstruction<pcl::PointNormal> tiled;
    if (o_.tile_points)
      tiled.setTargetPointsPerCell(*o_.tile_points);
    const PipelineOptions& o = o_;
    const Cloud::ConstPtr cloud = r_.cloud;
    const ScoreMode score = scoreMode();
    // Unset: tangent Delaunay, as untiled (TiledConsensusReconstruction's default).
    const SamplerKind sampler = o.sampler;
    r_.report.run.sampler = toString(sampler);
    tiled.setCellFactory([&o, score, cloud, sampler]() {
      auto cell = std::make_shared<ConsensusReconstruction<pcl::PointNormal>>();
      configureConsensus(o, sampler, *cell);
      configureExtraction(o, score, cloud, *cell);
      if (score != ScoreMode::Frequency) {
        // A cell meshes its own local cloud (cell or band points first): the radius
        // ratio must read that cloud, not the input (which a process serving shipped
        // jobs does not even hold).
        cell->setRadiusRatioQuality();
      }
      return cell;
    });
    tiled.setNumberOfThreads(o_.threads);
    tiled.setExecutor(p_.executor_);
    reconstruct(tiled);
    r_.origins = tiled.getTriangleOrigins();
    r_.report.run.cells = tiled.getCells().size();
    note("tiled: %zu cells, %zu faces stitched", tiled.getCells().size(),
         tiled.getFaces().size());
  }

  /** Runs a consensus class (plain or tiled) over the points: its stages become the
   * pipeline's, its triangles and scores the result. */
  template <typename Reconstruction> void reconstruct(Reconstruction& rec)
  {
    rec.setRunControl(nested_);
    rec.setInputCloud(r_.cloud);
    checkStop();
    Cloud points;
    std::vector<pcl::Vertices> polygons;
    rec.reconstruct(points, polygons);
    endSubstages();
    r_.triangles = rec.getTriangles();
    r_.scores = rec.getFaceScores();
    for (const auto& s : rec.getStageSeconds())
      r_.report.mesh.stage_seconds.push_back(s);
  }

  void meshConsensus()
  {
    const bool given = !in_.meshes.empty();
    ConsensusReconstruction<pcl::PointNormal> cr;
    if (given) {
      r_.report.run.method = "from-meshes";
      r_.report.run.meshes = in_.meshes.size();
      cr.addSampler(std::make_shared<MeshListSampler<pcl::PointNormal>>(
        std::move(r_.report.run.matched.meshes)));
    }
    std::shared_ptr<BallPivotingSampler<pcl::PointNormal>> sweep;
    if (!given) {
      const SamplerKind kind = samplerKind();
      r_.report.run.sampler = toString(kind);
      if (kind == SamplerKind::Grid)
        addGridSampler(cr);
      else
        sweep = configureConsensus(o_, kind, cr);
    }
    configureExtraction(o_, scoreMode(), r_.cloud, cr);
    if (grid_ && !cr.getClashRejection()) {
      meshLattice(cr);
      return;
    }
    reconstruct(cr);
    if (sweep)
      reportOverfull(sweep->getOverfullPivots());
    r_.report.mesh.candidates = cr.getVotes().size();
    r_.report.mesh.samples = cr.getVotes().getNumberOfSamples();
  }

  /** Points repeating an earlier one (within 1e-6 of the median 6th-neighbour
   * distance): one of each group is meshed, the others are unusable to the samplers
   * (NaN normal) until restoreDuplicates(). Vertex i stays point i. O(n). */
  void setDuplicatesAside()
  {
    Cloud& cloud = *r_.cloud;
    std::vector<Eigen::Vector3f> positions(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i)
      positions[i] = cloud[i].getVector3fMap();
    const double spacing = medianNeighbourSpacing(cloud);
    std::vector<std::uint32_t> representative;
    duplicates_ = findDuplicatePoints(positions, 1e-6 * spacing, representative);
    if (duplicates_ == 0)
      return;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::uint32_t i = 0; i < cloud.size(); ++i)
      if (representative[i] != i) {
        set_aside_.emplace_back(i, cloud[i].getNormalVector3fMap());
        cloud[i].normal_x = cloud[i].normal_y = cloud[i].normal_z = nan;
      }
    note("%zu of %zu points repeat an earlier point: one of each is meshed", duplicates_,
         cloud.size());
  }

  /** Estimated normals of an unorganized cloud: points that are not surface
   * (findNonSurfacePoints: curve-like or isolated neighbourhoods, e.g. a ring of returns
   * from the scanner's body) are left out of the mesh like duplicates. */
  void setOutliersAside()
  {
    Cloud& cloud = *r_.cloud;
    std::vector<Eigen::Vector3f> positions;
    std::vector<std::uint32_t> ids;
    for (std::uint32_t i = 0; i < cloud.size(); ++i)
      if (cloud[i].getNormalVector3fMap().allFinite()) {
        positions.push_back(cloud[i].getVector3fMap());
        ids.push_back(i);
      }
    std::vector<std::uint8_t> outlier;
    const std::size_t count
      = findNonSurfacePoints(positions, o_.normal_k, o_.threads, outlier);
    r_.report.run.outliers_left_out = count;
    if (count == 0)
      return;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t j = 0; j < ids.size(); ++j)
      if (outlier[j]) {
        pcl::PointNormal& p = cloud[ids[j]];
        set_aside_.emplace_back(ids[j], p.getNormalVector3fMap());
        p.normal_x = p.normal_y = p.normal_z = nan;
      }
    note("%zu points are not surface (curve-like or isolated neighbourhoods): left out "
         "(--keep-outliers meshes them)",
         count);
  }

  /** The set-aside duplicates get their normals back (the output keeps every point). */
  void restoreDuplicates()
  {
    for (const auto& kept : set_aside_)
      (*r_.cloud)[kept.first].getNormalVector3fMap() = kept.second;
  }

  /** Stage 5b (asked for): HoleFiller's patches. New vertices follow the points (their
   * normals the patch's), patch faces follow the mesh's with score 0. A depth image is
   * one view: none of its components is meant to be closed (--watertight). */
  void closeHoles()
  {
    begin("holes");
    Cloud& cloud = *r_.cloud;
    std::vector<Eigen::Vector3f> positions(cloud.size()), normals(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      positions[i] = cloud[i].getVector3fMap();
      normals[i] = cloud[i].getNormalVector3fMap();
    }
    HoleFillingOptions ho;
    ho.max_hole_edges = o_.close_holes;
    ho.watertight = o_.watertight;
    ho.single_view = o_.watertight && imageLattice();
    HoleFillingReport& holes = r_.report.run.holes;
    if (!HoleFiller(ho).fill(positions, r_.triangles, holes, &normals))
      fail(PipelineStatus::NoMesh, "hole filling failed on " + in_.name);
    for (std::size_t i = cloud.size(); i < positions.size(); ++i) {
      pcl::PointNormal p;
      p.getVector3fMap() = positions[i];
      p.getNormalVector3fMap() = normals[i];
      p.curvature = 0.f;
      cloud.push_back(p);
    }
    if (!r_.scores.empty())
      r_.scores.resize(r_.triangles.size(), 0.f);
    if (!r_.origins.empty())
      r_.origins.resize(r_.triangles.size(), kNone);
    r_.report.run.holes_filled = true;
    end();
    note("holes: %zu closed (%zu vertices, %zu faces added), %zu left",
         holes.holes_closed, holes.added_vertices, holes.patch_faces, holes.holes_left);
  }

  /** Stage 6: the report of the mesh over the points it was made of. */
  void report()
  {
    begin("report");
    const Cloud& cloud = *r_.cloud;
    std::vector<Eigen::Vector3f> positions(cloud.size()), normals(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      positions[i] = cloud[i].getVector3fMap();
      normals[i] = cloud[i].getNormalVector3fMap();
    }
    MeshReport& m = r_.report.mesh;
    MeshReport measured;
    MeshReportOptions ro;
    ro.compute_intersections = p_.report_level_ == ReportLevel::Full;
    ro.compute_roughness = p_.report_level_ == ReportLevel::Full;
    ro.threads = o_.threads;
    if (!raw_positions_.empty()) { // denoised: roughness against the points as given
      ro.roughness_positions = &raw_positions_;
      ro.roughness_normals = &raw_normals_;
    }
    computeMeshReport(positions, &normals, r_.triangles, measured, ro);
    // Keep what the stages filled (pipeline fields), take the mesh measures.
    measured.candidates = m.candidates;
    measured.samples = m.samples;
    measured.points_moved = m.points_moved;
    measured.duplicate_points = duplicates_;
    measured.vertex_coverage
      = static_cast<double>(measured.vertices_used)
        / static_cast<double>(std::max<std::size_t>(cloud.size() - duplicates_, 1));
    measured.stage_seconds = std::move(m.stage_seconds);
    m = std::move(measured);
    end();
    m.peak_memory_bytes = peakMemoryBytes();
  }

  const MeshingPipeline& p_;
  const PipelineOptions& o_;
  const PipelineInput& in_;
  PipelineResult& r_;
  std::size_t stage_count_;
  std::size_t stage_index_ = 0;
  std::string name_, detail_;
  pcl::StopWatch watch_;
  Triangles faces_; ///< the input's own faces over the kept points (a mesh input)
  mutable std::optional<bool> image_lattice_; ///< imageLattice(), once measured
  PointLattice lattice_;                      ///< lattice(), once built
  std::shared_ptr<OrganizedGridSampler<pcl::PointNormal>> grid_; ///< the grid run's
  /** The finite points and normals before denoising (empty when not denoised). */
  std::vector<Eigen::Vector3f> raw_positions_, raw_normals_;
  std::size_t duplicates_ = 0; ///< points repeating an earlier one (setDuplicatesAside)
  std::vector<std::pair<std::uint32_t, Eigen::Vector3f>>
    set_aside_; ///< and their normals
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  RunControl::Ptr nested_;     ///< shares the pipeline's stop request, reports here
  bool open_ = false;          ///< a class's stage is open (substage())
  std::size_t offset_ = 0;     ///< substage(): done of the earlier samplers
  std::size_t last_done_ = 0;  ///< the last event's done
  std::size_t last_total_ = 0; ///< the last event's total
};

std::uint64_t
estimatePeakMemoryBytes(const PipelineOptions& o, std::size_t points)
{
  // Least-squares fits of the peak RSS (--report peak_memory_bytes, 2 threads) on the
  // bunny (34,834 points) and 90k/180k subsets of the 362k scans, times 1.25 as a margin
  // for other data: consensus (BPA sweep) 53.9 MB + 1045 B/point (within 5% of the three
  // peaks), plain BPA 55.3 MB + 322 B/point; the tangent-Delaunay sampler peaked within
  // 3% of the sweep at 35k points, so it shares its cost; both samplers vote twice.
  constexpr double kBase = 70e6;
  const double per_point = o.sampler == SamplerKind::Both ? 2600.0 : 1300.0;
  const double n = static_cast<double>(points);
  if (o.method == MeshingMethod::Bpa)
    return static_cast<std::uint64_t>(kBase + 400.0 * n); // 1.25 × 322
  if (o.method == MeshingMethod::Tiled) {
    const double cell = static_cast<double>(o.tile_points ? *o.tile_points : 50000);
    const double threads = static_cast<double>(
      o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency()));
    // Whole-cloud arrays of the tiled class, plus one cell's consensus per thread.
    return static_cast<std::uint64_t>(kBase + 600.0 * n
                                      + threads * per_point * std::min(cell, n));
  }
  return static_cast<std::uint64_t>(kBase + per_point * n);
}

std::size_t
MeshingPipeline::stageCount(const PipelineInput& input) const
{
  const bool given = !input.meshes.empty();
  std::size_t n = 2; // normals, mesh
  n += given ? 1 : 0;
  // Auto: the layer test, and MLS when it says so (counted: the bar is an estimate).
  n += options_.denoise == DenoiseMode::Mls || options_.denoise == DenoiseMode::Depth ? 1
                                                                                      : 0;
  n += options_.denoise == DenoiseMode::Auto && input.polygons.empty() && !given ? 1 : 0;
  n += options_.method == MeshingMethod::Bpa && options_.radii.empty() ? 1 : 0; // radii
  // consensus: sampling, extraction; tiled: cells, stitching; bpa: ball_pivoting.
  n += options_.method == MeshingMethod::Bpa ? 0 : 1;
  n += report_level_ != ReportLevel::None ? 1 : 0;
  n += options_.close_holes > 0 || options_.watertight ? 1 : 0;
  return n;
}

bool
MeshingPipeline::run(const PipelineInput& input, PipelineResult& result) const
{
  result = PipelineResult();
  result.report.run.seed = options_.seed;
  result.report.run.input = input.name;
  const auto failed = [&result](PipelineStatus status, const std::string& message) {
    const PipelineRunInfo run = result.report.run;
    result = PipelineResult();
    result.report.run = run;
    result.status = status;
    result.error = message;
    return false;
  };
  std::string error;
  if (!validatePipelineOptions(options_, !input.meshes.empty(), error))
    return failed(PipelineStatus::InvalidOptions, error);
  if (!input.cloud)
    return failed(PipelineStatus::InvalidInput, input.name + ": no cloud");
  try {
    Run(*this, input, result).execute();
    return true;
  } catch (const Failure& f) {
    return failed(f.status, f.message);
  } catch (const std::bad_alloc&) {
    return failed(PipelineStatus::NoMesh, "out of memory meshing " + input.name);
  } catch (const std::exception& e) {
    return failed(PipelineStatus::InvalidInput, input.name + ": " + e.what());
  }
}

} // namespace pcl_consensus
