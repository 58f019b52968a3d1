/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Bad-input battery (issue 8) through the library: every case goes through every
 * reconstruction class (and the readers of cloud_io.h), and the outcome must be either an
 * empty output or a mesh indexing the input that is manifold with no orientation
 * conflict. Nothing may throw, crash or hang (ctest TIMEOUT); clouds are small so each
 * case runs in well under a second.
 */
#include "pipeline/normal_orientation.h"
#include <pcl_consensus/ball_pivoting.h>
#include <pcl_consensus/ball_pivoting_sampler.h>
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/tangent_delaunay_sampler.h>
#include <pcl_consensus/tiled_consensus_reconstruction.h>

#include "cloud_generators.h"
#include "mesh_checks.h"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <unistd.h>

using namespace pcl_consensus;
using pcl_consensus::test::Cloud;
using pcl_consensus::test::makePoint;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

/** The reconstruction paths of the library. */
enum class Path
{
  ConsensusBpa,
  ConsensusTsd,
  ConsensusBoth,
  Bpa,
  Tiled
};

const char*
pathName(Path p)
{
  switch (p) {
    case Path::ConsensusBpa:
      return "consensus(bpa)";
    case Path::ConsensusTsd:
      return "consensus(tsd)";
    case Path::ConsensusBoth:
      return "consensus(bpa+tsd)";
    case Path::Bpa:
      return "bpa";
    case Path::Tiled:
      return "tiled";
  }
  return "?";
}

/** Parameters a case may spoil; unset ones keep the defaults of the small test setup. */
struct Params
{
  std::vector<double> radii; ///< BPA radii (sweep radii for consensus); empty: derived
  std::size_t samples = 4;   ///< BPA sweep radii
  std::size_t k = 30;        ///< tangent-Delaunay k
  unsigned threads = 1;
  std::size_t tile_points = 0; ///< 0: a quarter of the cloud
};

/** What a run gave: the triangles and the size of the cloud they must index. */
struct Outcome
{
  Triangles triangles;
  std::size_t cloud_size = 0;
  std::size_t polygons = 0;
};

Triangles
toTriangles(const std::vector<pcl::Vertices>& polygons, bool& all_triangles)
{
  Triangles t;
  all_triangles = true;
  for (const pcl::Vertices& p : polygons) {
    if (p.vertices.size() != 3) {
      all_triangles = false;
      continue;
    }
    t.emplace_back(p.vertices[0], p.vertices[1], p.vertices[2]);
  }
  return t;
}

typename ConsensusReconstruction<pcl::PointNormal>::Ptr
makeConsensus(Path path, const Params& p)
{
  auto cr = std::make_shared<ConsensusReconstruction<pcl::PointNormal>>();
  if (path == Path::ConsensusBpa || path == Path::ConsensusBoth || path == Path::Tiled) {
    auto bpa = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
    bpa->setNumberOfRadii(p.samples);
    bpa->setRadii(p.radii);
    cr->addSampler(bpa);
  }
  if (path == Path::ConsensusTsd || path == Path::ConsensusBoth) {
    auto tsd = std::make_shared<TangentDelaunaySampler<pcl::PointNormal>>();
    tsd->setK(p.k);
    cr->addSampler(tsd);
  }
  cr->setNumberOfThreads(p.threads);
  return cr;
}

/** Runs \a path on \a cloud through the PolygonMesh form of reconstruct(). */
Outcome
reconstructWith(Path path, const Cloud::Ptr& cloud, const Params& p)
{
  pcl::PolygonMesh mesh;
  if (path == Path::Bpa) {
    BallPivoting<pcl::PointNormal> bpa;
    bpa.setInputCloud(cloud);
    bpa.setRadii(p.radii);
    bpa.reconstruct(mesh);
  } else if (path == Path::Tiled) {
    TiledConsensusReconstruction<pcl::PointNormal> tiled;
    tiled.setCellFactory([p]() { return makeConsensus(Path::Tiled, p); });
    tiled.setTargetPointsPerCell(
      p.tile_points ? p.tile_points : std::max<std::size_t>(1, cloud->size() / 4));
    tiled.setNumberOfThreads(p.threads);
    tiled.setInputCloud(cloud);
    tiled.reconstruct(mesh);
  } else {
    auto cr = makeConsensus(path, p);
    cr->setInputCloud(cloud);
    cr->reconstruct(mesh);
  }
  Outcome out;
  out.cloud_size = static_cast<std::size_t>(mesh.cloud.width) * mesh.cloud.height;
  out.polygons = mesh.polygons.size();
  bool all_triangles = true;
  out.triangles = toTriangles(mesh.polygons, all_triangles);
  EXPECT_TRUE(all_triangles) << pathName(path) << ": a polygon is not a triangle";
  return out;
}

/** The battery's invariant: an empty mesh, or one whose faces index the cloud and form
 * a manifold with consistent orientation. Returns the number of faces. */
std::size_t
expectValid(const Outcome& o, const std::string& what)
{
  for (const Triangle& t : o.triangles)
    for (VertexIndex v : t.v)
      if (v >= o.cloud_size) {
        ADD_FAILURE() << what << ": face index " << v << " outside the " << o.cloud_size
                      << "-point output cloud";
        return o.triangles.size();
      }
  const test::TopologyCounts c = test::countTopology(o.triangles);
  EXPECT_EQ(c.degenerate_faces, 0u) << what;
  EXPECT_EQ(c.nonmanifold_edges, 0u) << what;
  EXPECT_EQ(c.nonmanifold_vertices, 0u) << what;
  EXPECT_EQ(c.same_direction_pairs, 0u) << what << " (orientation conflicts)";
  return o.triangles.size();
}

const Path kUntiled[]
  = {Path::ConsensusBpa, Path::ConsensusTsd, Path::ConsensusBoth, Path::Bpa};

/** Runs every untiled path on \a cloud; each must give a valid (possibly empty) mesh.
 * With \a must_mesh the consensus and BPA paths must produce faces. Plain BPA gets the
 * radii of \a p, or \a bpa_radius when they are empty. */
void
battery(const std::string& name, const Cloud::Ptr& cloud, const Params& p,
        double bpa_radius, bool must_mesh = false)
{
  for (Path path : kUntiled) {
    Params q = p;
    if (path == Path::Bpa && q.radii.empty())
      q.radii = {bpa_radius};
    const std::string what = name + " / " + pathName(path);
    const std::size_t faces = expectValid(reconstructWith(path, cloud, q), what);
    if (must_mesh) {
      EXPECT_GT(faces, 0u) << what << ": no mesh";
    }
  }
}

/** Expected-empty cases: every untiled path (or those of \a paths) gives no face. */
void
expectEmptyEverywhere(const std::string& name, const Cloud::Ptr& cloud, const Params& p,
                      std::vector<Path> paths
                      = {std::begin(kUntiled), std::end(kUntiled)})
{
  for (Path path : paths) {
    Params q = p;
    if (q.radii.empty())
      q.radii = {0.1};
    const Outcome o = reconstructWith(path, cloud, q);
    EXPECT_EQ(o.polygons, 0u) << name << " / " << pathName(path);
  }
}

Cloud::Ptr
flatPatch(float spacing = 0.05f, float size = 1.f, std::uint32_t seed = 11)
{
  return test::openPatch(size, spacing, 0.f, 0.3f, seed);
}

/** Spacing of flatPatch(): a radius that meshes it with plain BPA. */
constexpr double kPatchRadius = 0.06;

Cloud::Ptr
smallSphere(std::size_t n = 400)
{
  return test::evenSphere(n, 1.f, 0.2f, 5);
}

/** Radius that meshes smallSphere(400) with plain BPA (spacing ≈ 0.18). */
constexpr double kSphereRadius = 0.2;

Cloud::Ptr
transformed(const Cloud& in, double scale, double offset)
{
  Cloud::Ptr out(new Cloud(in));
  for (auto& q : *out) {
    q.x = static_cast<float>(q.x * scale + offset);
    q.y = static_cast<float>(q.y * scale + offset);
    q.z = static_cast<float>(q.z * scale + offset);
  }
  return out;
}

// ---------------------------------------------------------------- tiny clouds

TEST(RobustnessClouds, NoPointsGiveEmptyOutput)
{
  expectEmptyEverywhere("0 points", Cloud::Ptr(new Cloud), Params{});
}

TEST(RobustnessClouds, OneTwoThreePoints)
{
  Cloud::Ptr c(new Cloud);
  const pcl::PointNormal pts[]
    = {makePoint(0, 0, 0, 0, 0, 1), makePoint(1, 0, 0, 0, 0, 1),
       makePoint(0, 1, 0, 0, 0, 1)};
  for (const pcl::PointNormal& q : pts) {
    c->push_back(q);
    Params p;
    p.radii = {1.0};
    battery(std::to_string(c->size()) + " points", c, p, 1.0);
    // Derived radii as well (not enough neighbours to derive them: empty output).
    battery(std::to_string(c->size()) + " points, derived radii", c, Params{}, 1.0);
  }
  // Three points and a ball that fits: at most the one triangle, facing the normals.
  BallPivoting<pcl::PointNormal> bpa;
  bpa.setInputCloud(c);
  bpa.setRadius(1.0);
  Triangles t;
  ASSERT_TRUE(bpa.reconstructTriangles(t));
  ASSERT_LE(t.size(), 1u);
}

TEST(RobustnessClouds, CollinearPoints)
{
  Cloud::Ptr c(new Cloud);
  for (int i = 0; i < 60; ++i)
    c->push_back(makePoint(0.05f * static_cast<float>(i), 0, 0, 0, 0, 1));
  Params p;
  battery("collinear", c, p, 0.1);
  p.radii = {0.06, 0.2};
  battery("collinear, explicit radii", c, p, 0.1);
  // Collinear points have no triangle with a finite circumcircle.
  Outcome o = reconstructWith(Path::Bpa, c, p);
  EXPECT_EQ(o.triangles.size(), 0u);
}

TEST(RobustnessClouds, FlatPatchMeshes)
{
  battery("coplanar patch", flatPatch(), Params{}, kPatchRadius, true);
}

// ---------------------------------------------------------------- duplicates

TEST(RobustnessClouds, ExactDuplicatePoints)
{
  const Cloud::Ptr base = flatPatch();
  Cloud::Ptr c(new Cloud);
  for (const auto& q : *base) {
    c->push_back(q);
    c->push_back(q);
  }
  battery("every point twice", c, Params{}, kPatchRadius, true);
  // All points at one place.
  Cloud::Ptr same(new Cloud);
  for (int i = 0; i < 50; ++i)
    same->push_back(makePoint(0.5f, 0.5f, 0.5f, 0, 0, 1));
  battery("50 copies of one point", same, Params{}, 0.1);
}

TEST(RobustnessClouds, NearDuplicatePoints)
{
  // 1e-12 apart: representable near the origin only; elsewhere one float step apart.
  const Cloud::Ptr base = flatPatch();
  Cloud::Ptr near_origin(new Cloud), one_ulp(new Cloud);
  for (const auto& q : *base) {
    pcl::PointNormal a = q;
    a.x *= 1e-9f; // a 1e-9-sized patch: 1e-12 is a thousandth of its spacing
    a.y *= 1e-9f;
    near_origin->push_back(a);
    a.x += 1e-12f;
    near_origin->push_back(a);
    one_ulp->push_back(q);
    pcl::PointNormal b = q;
    b.x = std::nextafter(b.x, 2.f);
    b.y = std::nextafter(b.y, 2.f);
    one_ulp->push_back(b);
  }
  battery("pairs 1e-12 apart", near_origin, Params{}, kPatchRadius * 1e-9);
  battery("pairs one float step apart", one_ulp, Params{}, kPatchRadius, true);
}

// ---------------------------------------------------------------- bad values

TEST(RobustnessClouds, NaNAndInfCoordinates)
{
  Cloud::Ptr c = smallSphere();
  for (std::size_t i = 0; i < c->size(); i += 7)
    (*c)[i].x = kNaN;
  for (std::size_t i = 3; i < c->size(); i += 11)
    (*c)[i].y = (i % 2) ? kInf : -kInf;
  battery("NaN/Inf coordinates", c, Params{}, kSphereRadius, true);
  // Every coordinate NaN: nothing usable.
  Cloud::Ptr all(new Cloud(*c));
  for (auto& q : *all)
    q.z = kNaN;
  expectEmptyEverywhere("all NaN", all, Params{});
}

TEST(RobustnessClouds, MissingAndZeroNormals)
{
  Cloud::Ptr missing = smallSphere();
  for (auto& q : *missing)
    q.normal_x = q.normal_y = q.normal_z = kNaN;
  expectEmptyEverywhere("missing normals", missing, Params{});
  Cloud::Ptr zero = smallSphere();
  for (auto& q : *zero)
    q.normal_x = q.normal_y = q.normal_z = 0.f;
  expectEmptyEverywhere("zero-length normals", zero, Params{});
  // Half of them zero: the other half is still meshed, validly.
  Cloud::Ptr half = smallSphere();
  for (std::size_t i = 0; i < half->size(); i += 2)
    (*half)[i].normal_x = (*half)[i].normal_y = (*half)[i].normal_z = 0.f;
  battery("half the normals zero", half, Params{}, 2 * kSphereRadius);
}

TEST(RobustnessClouds, HalfTheNormalsFlipped)
{
  Cloud::Ptr c = smallSphere();
  std::mt19937 rng(8);
  for (auto& q : *c)
    if (rng() % 2) {
      q.normal_x = -q.normal_x;
      q.normal_y = -q.normal_y;
      q.normal_z = -q.normal_z;
    }
  battery("half the normals flipped", c, Params{}, kSphereRadius);
}

// ---------------------------------------------------------------- scales, layouts

TEST(RobustnessClouds, HugeAndTinyCoordinates)
{
  const Cloud::Ptr base = flatPatch();
  battery("patch scaled to 1e6", transformed(*base, 1e6, 0.0), Params{},
          kPatchRadius * 1e6, true);
  battery("patch moved to 1e6 (spacing 5)", transformed(*base, 100.0, 1e6), Params{},
          kPatchRadius * 100.0);
  battery("patch scaled to 1e-6", transformed(*base, 1e-6, 0.0), Params{},
          kPatchRadius * 1e-6, true);
  battery("patch moved to 1e-6 (spacing 5e-8)", transformed(*base, 1e-6, 1e-6), Params{},
          kPatchRadius * 1e-6, true);
}

TEST(RobustnessClouds, FarApartClustersAndOutlier)
{
  Cloud::Ptr two = smallSphere();
  const Cloud::Ptr other = transformed(*smallSphere(), 1.0, 1e4);
  *two += *other;
  battery("two clusters 1e4 apart", two, Params{}, kSphereRadius, true);
  Cloud::Ptr outlier = smallSphere();
  outlier->push_back(makePoint(1e5f, -1e5f, 1e5f, 0, 0, 1));
  battery("one outlier at 1e5", outlier, Params{}, kSphereRadius, true);
}

// ---------------------------------------------------------------- parameters

TEST(RobustnessParams, BadRadii)
{
  const Cloud::Ptr c = smallSphere();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double r : {-1.0, 0.0, nan, inf, -inf}) {
    // Every path that uses radii fails as a whole (tangent Delaunay alone has none).
    const std::vector<Path> with_radii
      = {Path::ConsensusBpa, Path::ConsensusBoth, Path::Bpa};
    Params p;
    p.radii = {r};
    expectEmptyEverywhere("radius " + std::to_string(r), c, p, with_radii);
    p.radii = {0.2, r};
    expectEmptyEverywhere("radii {0.2, " + std::to_string(r) + "}", c, p, with_radii);
  }
  // Absurdly large but finite: one ball spans the cloud; a valid (maybe empty) mesh.
  for (double r : {1e6, 1e30, 1e300}) {
    Params p;
    p.radii = {r};
    battery("radius " + std::to_string(r), c, p, r);
  }
  // Absurdly small: nothing fits.
  Params tiny;
  tiny.radii = {1e-30};
  battery("radius 1e-30", c, tiny, 1e-30);
}

TEST(RobustnessParams, BadSampleCounts)
{
  const Cloud::Ptr c = smallSphere();
  Params zero;
  zero.samples = 0;
  for (Path path : {Path::ConsensusBpa, Path::ConsensusBoth})
    EXPECT_EQ(reconstructWith(path, c, zero).polygons, 0u) << pathName(path);
  Params huge;
  huge.samples = std::numeric_limits<std::size_t>::max();
  for (Path path : {Path::ConsensusBpa, Path::ConsensusBoth})
    EXPECT_EQ(reconstructWith(path, c, huge).polygons, 0u) << pathName(path);
  huge.samples = std::size_t(1) << 40;
  EXPECT_EQ(reconstructWith(Path::ConsensusBpa, c, huge).polygons, 0u);
}

TEST(RobustnessParams, BadNeighbourhoodSizes)
{
  const Cloud::Ptr c = smallSphere();
  for (std::size_t k : {std::size_t(0), std::size_t(1), std::size_t(2)}) {
    Params p;
    p.k = k;
    EXPECT_EQ(reconstructWith(Path::ConsensusTsd, c, p).polygons, 0u) << "k " << k;
  }
  // Larger than the cloud: every neighbourhood is the whole cloud; still valid.
  for (std::size_t k : {std::size_t(1000), std::size_t(1) << 40,
                        std::numeric_limits<std::size_t>::max()}) {
    Params p;
    p.k = k;
    expectValid(reconstructWith(Path::ConsensusTsd, c, p), "k " + std::to_string(k));
  }
  // The BPA sweep's neighbour count too.
  for (unsigned k : {0u, 100000u, std::numeric_limits<unsigned>::max()}) {
    auto bpa = std::make_shared<BallPivotingSampler<pcl::PointNormal>>();
    bpa->setNeighbourCount(k);
    bpa->setNumberOfRadii(3);
    ConsensusReconstruction<pcl::PointNormal> cr;
    cr.addSampler(bpa);
    cr.setInputCloud(c);
    pcl::PolygonMesh mesh;
    cr.reconstruct(mesh);
    Outcome o;
    o.cloud_size = c->size();
    bool tri = true;
    o.triangles = toTriangles(mesh.polygons, tri);
    expectValid(o, "BPA sweep neighbour count " + std::to_string(k));
  }
}

TEST(RobustnessParams, AbsurdThreadCounts)
{
  const Cloud::Ptr c = smallSphere();
  Params one;
  one.threads = 1;
  const Outcome reference = reconstructWith(Path::ConsensusBpa, c, one);
  ASSERT_GT(reference.triangles.size(), 0u);
  for (unsigned threads : {0u, 3u, 1000000u, std::numeric_limits<unsigned>::max()}) {
    Params p;
    p.threads = threads;
    for (Path path : {Path::ConsensusBpa, Path::ConsensusTsd}) {
      const Outcome o = reconstructWith(path, c, p);
      expectValid(o,
                  std::string(pathName(path)) + ", threads " + std::to_string(threads));
      if (path == Path::ConsensusBpa) {
        EXPECT_EQ(o.triangles, reference.triangles) << "threads " << threads;
      }
    }
  }
}

TEST(RobustnessParams, NoInputAndBadIndices)
{
  // No input set at all.
  {
    ConsensusReconstruction<pcl::PointNormal> cr;
    pcl::PolygonMesh mesh;
    cr.reconstruct(mesh);
    EXPECT_TRUE(mesh.polygons.empty());
    BallPivoting<pcl::PointNormal> bpa;
    bpa.setRadius(1.0);
    bpa.reconstruct(mesh);
    EXPECT_TRUE(mesh.polygons.empty());
  }
  // Indices beyond the cloud.
  const Cloud::Ptr c = smallSphere();
  pcl::IndicesPtr idx(new pcl::Indices);
  for (int i = 0; i < static_cast<int>(c->size()); ++i)
    idx->push_back(i);
  idx->push_back(static_cast<int>(c->size()) + 10);
  for (Path path : kUntiled) {
    pcl::PolygonMesh mesh;
    if (path == Path::Bpa) {
      BallPivoting<pcl::PointNormal> bpa;
      bpa.setRadius(kSphereRadius);
      bpa.setInputCloud(c);
      bpa.setIndices(idx);
      bpa.reconstruct(mesh);
    } else {
      auto cr = makeConsensus(path, Params{});
      cr->setInputCloud(c);
      cr->setIndices(idx);
      cr->reconstruct(mesh);
    }
    Outcome o;
    o.cloud_size = c->size();
    bool tri = true;
    o.triangles = toTriangles(mesh.polygons, tri);
    expectValid(o, std::string("out-of-range index / ") + pathName(path));
  }
}

// ---------------------------------------------------------------- real data

TEST(RobustnessClouds, OrganizedKinectFrame)
{
  const std::string file
    = std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/office1_kinect_organized.pcd";
  if (access(file.c_str(), R_OK) != 0)
    GTEST_SKIP() << "shared data not found: " << file;
  // As a raw organized cloud (NaN pixels, no normals): nothing to mesh.
  Cloud::Ptr raw(new Cloud);
  ASSERT_EQ(pcl::io::loadPCDFile(file, *raw), 0);
  ASSERT_GT(raw->height, 1u);
  expectEmptyEverywhere("organized Kinect, raw", raw, Params{});
  // Through readCloud (NaN dropped), normals estimated and oriented to the sensor; a
  // 1-in-16 subsample keeps the case short.
  Cloud::Ptr read(new Cloud);
  CloudReadInfo info;
  ASSERT_TRUE(readCloud(file, *read, info)) << info.error;
  EXPECT_TRUE(info.organized);
  EXPECT_GT(info.dropped_non_finite, 0u);
  Cloud::Ptr sub(new Cloud);
  for (std::size_t i = 0; i < read->size(); i += 16)
    sub->push_back((*read)[i]);
  ASSERT_TRUE(estimateNormals(*sub, 16, 1));
  orientNormalsTowardViewpoint(*sub, info.sensor_origin);
  Params p;
  p.k = 20;
  battery("organized Kinect, 1/16", sub, p, 0.03, true);
}

// ---------------------------------------------------------------- tiled

// Tiled reconstruction over the same cases (kept apart: its code is changed elsewhere,
// so a failure here names the tiled class alone).
// Each case runs in a child process (a gtest death test, "threadsafe" style: re-executed,
// not forked under live OpenMP threads), so that one crash fails its own case and the
// others still run: the child exits 0 only when the mesh is empty or valid.
bool
tiledValid(const Cloud::Ptr& cloud, const Params& p)
{
  const Outcome o = reconstructWith(Path::Tiled, cloud, p);
  for (const Triangle& t : o.triangles)
    for (VertexIndex v : t.v)
      if (v >= o.cloud_size)
        return false;
  const test::TopologyCounts c = test::countTopology(o.triangles);
  return c.degenerate_faces + c.nonmanifold_edges + c.nonmanifold_vertices
           + c.same_direction_pairs
         == 0;
}

TEST(RobustnessTiled, BadCloudsAndParameters)
{
  const auto check
    = [](const std::string& name, const Cloud::Ptr& cloud, const Params& p) {
        EXPECT_EXIT(std::_Exit(tiledValid(cloud, p) ? 0 : 1),
                    ::testing::ExitedWithCode(0), "")
          << name << " / tiled: crashed or gave an invalid mesh";
      };
  check("0 points", Cloud::Ptr(new Cloud), Params{});
  Cloud::Ptr three(new Cloud);
  three->push_back(makePoint(0, 0, 0, 0, 0, 1));
  three->push_back(makePoint(1, 0, 0, 0, 0, 1));
  three->push_back(makePoint(0, 1, 0, 0, 0, 1));
  check("3 points", three, Params{});
  Cloud::Ptr line(new Cloud);
  for (int i = 0; i < 60; ++i)
    line->push_back(makePoint(0.05f * static_cast<float>(i), 0, 0, 0, 0, 1));
  check("collinear", line, Params{});
  check("coplanar patch", flatPatch(), Params{});
  Cloud::Ptr dup(new Cloud);
  const Cloud::Ptr patch = flatPatch(); // held: a temporary would die before the loop
  for (const auto& q : *patch) {
    dup->push_back(q);
    dup->push_back(q);
  }
  check("every point twice", dup, Params{});
  Cloud::Ptr nan = smallSphere();
  for (std::size_t i = 0; i < nan->size(); i += 7)
    nan->at(i).x = kNaN;
  check("NaN coordinates", nan, Params{});
  Cloud::Ptr missing = smallSphere();
  for (auto& q : *missing)
    q.normal_x = q.normal_y = q.normal_z = kNaN;
  check("missing normals", missing, Params{});
  check("patch scaled to 1e6", transformed(*flatPatch(), 1e6, 0.0), Params{});
  check("patch scaled to 1e-6", transformed(*flatPatch(), 1e-6, 0.0), Params{});
  Cloud::Ptr two = smallSphere();
  *two += *transformed(*smallSphere(), 1.0, 1e4);
  check("two clusters", two, Params{});
  Cloud::Ptr outlier = smallSphere();
  outlier->push_back(makePoint(1e5f, -1e5f, 1e5f, 0, 0, 1));
  check("one outlier", outlier, Params{});
  Params bad;
  bad.radii = {-1.0};
  check("negative radius", smallSphere(), bad);
  Params threads;
  threads.threads = 1000000;
  check("a million threads", smallSphere(), threads);
  Params one_per_cell;
  one_per_cell.tile_points = 1;
  check("one point per cell", smallSphere(), one_per_cell);
  Params huge_cells;
  huge_cells.tile_points = std::numeric_limits<std::size_t>::max();
  check("unbounded cells", smallSphere(), huge_cells);
}

// No input set at all: an error and an empty mesh. Run in a child process, so that a
// crash fails this test instead of ending the whole battery.
TEST(RobustnessTiled, NoInputSet)
{
  EXPECT_EXIT(
    {
      TiledConsensusReconstruction<pcl::PointNormal> tiled;
      pcl::PolygonMesh mesh;
      tiled.reconstruct(mesh);
      std::_Exit(mesh.polygons.empty() ? 0 : 1);
    },
    ::testing::ExitedWithCode(0), "");
}

// ---------------------------------------------------------------- readers

class RobustnessReaders : public ::testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/pcl_consensus_robust_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override
  {
    for (const std::string& f : files_)
      std::remove(f.c_str());
    rmdir(dir_.c_str());
  }
  std::string write(const std::string& name, const std::string& bytes)
  {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    files_.push_back(path);
    return path;
  }
  /** readCloud and readMeshFile on \a path: false with a one-line error, or a cloud of
   * finite points; a mesh's faces index its vertices. Returns readCloud's result. */
  bool readBoth(const std::string& path)
  {
    Cloud cloud;
    CloudReadInfo info;
    const bool ok = readCloud(path, cloud, info);
    if (ok) {
      EXPECT_TRUE(info.error.empty()) << path;
      EXPECT_GT(cloud.size(), 0u) << path;
      for (const auto& q : cloud)
        EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z));
    } else {
      EXPECT_TRUE(cloud.empty()) << path;
      EXPECT_FALSE(info.error.empty()) << path;
      EXPECT_EQ(info.error.find('\n'), std::string::npos) << info.error;
    }
    std::vector<Eigen::Vector3f> positions;
    std::vector<pcl::Vertices> polygons;
    std::string error;
    if (readMeshFile(path, positions, polygons, error)) {
      for (const pcl::Vertices& poly : polygons)
        for (auto v : poly.vertices)
          EXPECT_LT(static_cast<std::size_t>(v), positions.size()) << path;
    } else {
      EXPECT_TRUE(positions.empty() && polygons.empty()) << path;
      EXPECT_FALSE(error.empty()) << path;
    }
    return ok;
  }

  std::string dir_;
  std::vector<std::string> files_;
};

const char* const kExtensions[] = {"ply", "pcd", "xyz", "obj", "off", "vtk"};

std::string
plyHeader(std::size_t vertices, const char* format = "ascii")
{
  return std::string("ply\nformat ") + format + " 1.0\nelement vertex "
         + std::to_string(vertices)
         + "\nproperty float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string
pcdHeader(std::size_t points, const char* data = "ascii")
{
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH "
         + std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
         + std::to_string(points) + "\nDATA " + data + "\n";
}

TEST_F(RobustnessReaders, EmptyFiles)
{
  for (const char* ext : kExtensions)
    EXPECT_FALSE(readBoth(write(std::string("empty.") + ext, ""))) << ext;
}

TEST_F(RobustnessReaders, HeaderOnlyAndTruncated)
{
  EXPECT_FALSE(readBoth(write("header_only.ply", plyHeader(100))));
  EXPECT_FALSE(
    readBoth(write("header_only_bin.ply", plyHeader(100, "binary_little_endian"))));
  EXPECT_FALSE(readBoth(write("header_only.pcd", pcdHeader(100))));
  EXPECT_FALSE(readBoth(write("header_only_bin.pcd", pcdHeader(100, "binary"))));
  // Cut in the middle of the header, of a line and of the binary data.
  const std::string ascii_ply
    = plyHeader(3) + "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n";
  for (std::size_t cut :
       {std::size_t(10), std::size_t(60), ascii_ply.size() - 30, ascii_ply.size() - 5})
    readBoth(write("cut" + std::to_string(cut) + ".ply", ascii_ply.substr(0, cut)));
  std::string bin_ply = plyHeader(1000, "binary_little_endian");
  bin_ply += std::string(1000 * 24 / 2, '\x01'); // half the vertex data
  EXPECT_FALSE(readBoth(write("truncated_bin.ply", bin_ply)));
  std::string bin_pcd = pcdHeader(1000, "binary");
  bin_pcd += std::string(1000 * 12 / 2, '\x02');
  EXPECT_FALSE(readBoth(write("truncated_bin.pcd", bin_pcd)));
  std::string ascii_pcd = pcdHeader(5) + "0 0 0\n1 0 0\n0 1";
  readBoth(write("truncated_ascii.pcd", ascii_pcd));
  readBoth(write("truncated.xyz", "0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0"));
  readBoth(write("truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n"));
  readBoth(write("truncated.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n"));
  // A malformed SIZE (found by fuzz_cloud_io, verbatim): the fields lay outside PCL's
  // point step and reading them ran past the data. Any outcome but that is fine.
  readBoth(write("size_mismatch.pcd",
                 "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal_x normal_y normal_z\n"
                 "SIZE 4 4 41/1/1 4 4 4\nTYPE F F F F F F\nCOUNT 1 1 1 1 1 1\nWIDTH 2\n"
                 "HEIGHT 2\nVIEWPOINT 0 0 1 1 0 0 0\nPOINTS 4\nDATA asc`i\n5 0 0 0 0 1\n"
                 "1 0 0 0 0 1\n0 1 0 0 0 1\nnan nan nan nan nan nan\n"));
  // Absurd counts in headers: no attempt to allocate them.
  readBoth(write("huge.ply", plyHeader(std::numeric_limits<std::uint32_t>::max())));
  readBoth(write("huge.pcd", pcdHeader(std::numeric_limits<std::uint32_t>::max())));
  readBoth(write("huge.off", "OFF\n4000000000 4000000000 0\n0 0 0\n"));
  readBoth(write("negative.off", "OFF\n-3 -1 0\n0 0 0\n"));
}

TEST_F(RobustnessReaders, RandomBytes)
{
  std::mt19937 rng(99);
  for (int trial = 0; trial < 8; ++trial)
    for (const char* ext : kExtensions) {
      std::string bytes(64 + rng() % 4096, '\0');
      for (char& b : bytes)
        b = static_cast<char>(rng());
      EXPECT_FALSE(readBoth(write("random" + std::to_string(trial) + "." + ext, bytes)))
        << ext;
    }
  // A valid header followed by random bytes.
  for (int trial = 0; trial < 4; ++trial) {
    std::string tail(2000, '\0');
    for (char& b : tail)
      b = static_cast<char>(rng());
    readBoth(write("ply_tail" + std::to_string(trial) + ".ply",
                   plyHeader(50, "binary_little_endian") + tail));
    readBoth(
      write("pcd_tail" + std::to_string(trial) + ".pcd", pcdHeader(50, "binary") + tail));
    readBoth(write("pcd_comp_tail" + std::to_string(trial) + ".pcd",
                   pcdHeader(50, "binary_compressed") + tail));
  }
}

} // namespace

int
main(int argc, char** argv)
{
  // The battery provokes every error path on purpose; their messages are noise here.
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::GTEST_FLAG(death_test_style) = "threadsafe";
  return RUN_ALL_TESTS();
}
