/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The depth-frame helpers of src/pipeline: lattice normals and the denoise along rays.
 */
#include "pipeline/depth_denoise.h"
#include "pipeline/lattice_normals.h"

#include <pcl_consensus/consensus_reconstruction.h>
#include <pcl_consensus/mesh_report.h>
#include <pcl_consensus/organized_grid_sampler.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace {

using namespace pcl_consensus;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

/** A structured-light frame, W × H pixels, focal length f, sensor at the origin looking
 * along +z: a floor (y = 1.2, seen at grazing incidence), a back wall at ~4 m tilted
 * 35° about the vertical axis, a wall tilted 60°, and a box face at 1.6 m in front (depth
 * jumps around it). Depth is quantised as a Kinect's is: the disparity K / z rounded to
 * whole units (K = 1 / step, steps of step · z²), plus a little noise. truth: the exact
 * unit normal toward the sensor of each pixel's surface; surface: its id (-1 none). */
struct DepthFrame
{
  Cloud organized;
  std::vector<Eigen::Vector3f> truth;
  std::vector<int> surface;
  std::vector<float> exact_range;
};

DepthFrame
makeDepthFrame(std::uint32_t W, std::uint32_t H, float f, double step, std::uint32_t seed)
{
  DepthFrame fr;
  fr.organized.width = W;
  fr.organized.height = H;
  fr.organized.resize(static_cast<std::size_t>(W) * H);
  fr.truth.assign(fr.organized.size(), Eigen::Vector3f::Zero());
  fr.surface.assign(fr.organized.size(), -1);
  fr.exact_range.assign(fr.organized.size(), 0.0f);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(-0.5f, 0.5f);
  const float cx = 0.5f * (W - 1), cy = 0.5f * (H - 1);
  // Planes n·x = d (n toward the sensor has n·x < 0 in front: d < 0).
  struct Plane
  {
    Eigen::Vector3f n;
    float d;
  };
  const float a35 = 35.0f * static_cast<float>(M_PI) / 180.0f,
              a60 = 60.0f * static_cast<float>(M_PI) / 180.0f;
  const Plane planes[3]
    = {{Eigen::Vector3f(0, -1, 0), -1.2f},                               // floor
       {Eigen::Vector3f(std::sin(a35), 0, -std::cos(a35)), -4.0f},       // back wall
       {Eigen::Vector3f(-std::sin(a60), 0, -std::cos(a60)).normalized(), // side wall
        -1.6f}};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t r = 0; r < H; ++r)
    for (std::uint32_t c = 0; c < W; ++c) {
      const std::size_t p = static_cast<std::size_t>(r) * W + c;
      const Eigen::Vector3f u((c - cx) / f, (r - cy) / f, 1.0f);
      float best = std::numeric_limits<float>::infinity();
      int id = -1;
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      for (int k = 0; k < 3; ++k) {
        const float t = planes[k].d / planes[k].n.dot(u);
        if (t > 0.0f && t < best && t * u.z() < 6.0f) {
          best = t;
          id = k;
          n = planes[k].n;
        }
      }
      // The box face: z = 1.6 over a window of pixels.
      if (c > W / 5 && c < 2 * W / 5 && r > H / 3 && r < 2 * H / 3 && 1.6f < best) {
        best = 1.6f;
        id = 3;
        n = Eigen::Vector3f(0, 0, -1);
      }
      pcl::PointNormal& q = fr.organized[p];
      q.normal_x = q.normal_y = q.normal_z = nan;
      if (id < 0) {
        q.x = q.y = q.z = nan;
        continue;
      }
      const double z = best * u.z();
      const double disparity = std::round(1.0 / (step * z) + 0.15 * uni(rng));
      const auto zq = static_cast<float>(1.0 / (step * disparity));
      q.getVector3fMap() = zq * u;
      fr.truth[p] = n;
      fr.surface[p] = id;
      fr.exact_range[p] = best * u.norm();
    }
  return fr;
}

/** Fraction of points whose lattice normal is more than 45° off the truth. */
double
fractionOver45(const Cloud& cloud, const std::vector<std::uint32_t>& pixel_of_point,
               const DepthFrame& fr)
{
  std::size_t over = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    over += cloud[i].getNormalVector3fMap().dot(fr.truth[pixel_of_point[i]])
            < std::cos(static_cast<float>(M_PI) / 4.0f);
  return static_cast<double>(over) / static_cast<double>(cloud.size());
}

struct Finite
{
  Cloud cloud;
  std::vector<std::uint32_t> pixel_of_point;
  PointLattice lattice;
};

Finite
finiteOf(const DepthFrame& fr)
{
  Finite f;
  EXPECT_TRUE(finitePointsOfOrganizedCloud(fr.organized, f.cloud, f.pixel_of_point));
  EXPECT_TRUE(f.lattice.build(fr.organized.width, fr.organized.height, f.pixel_of_point));
  return f;
}

TEST(LatticeNormals, FaceTheSensorAndFollowTheSurfaces)
{
  // Unquantised (a tiny step): the lattice normals are the surfaces' normals.
  const DepthFrame fr = makeDepthFrame(320, 240, 290.0f, 1e-6, 3);
  Finite f = finiteOf(fr);
  const std::size_t from_tangents
    = latticeNormals(f.cloud, f.lattice, f.pixel_of_point, Eigen::Vector3f::Zero(), 2);
  EXPECT_GT(from_tangents, f.cloud.size() * 99 / 100);
  std::size_t close = 0, facing = 0;
  for (std::size_t i = 0; i < f.cloud.size(); ++i) {
    const Eigen::Vector3f n = f.cloud[i].getNormalVector3fMap();
    EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
    facing += n.dot(-f.cloud[i].getVector3fMap()) > 0.0f;
    close += n.dot(fr.truth[f.pixel_of_point[i]]) > std::cos(0.1f);
  }
  EXPECT_EQ(facing, f.cloud.size());
  // All but the pixels at the depth jumps' rims (one-sided tangents there).
  EXPECT_GT(close, f.cloud.size() * 97 / 100);
}

TEST(LatticeNormals, IsolatedPixelFacesTheViewpoint)
{
  Cloud organized;
  organized.width = 5;
  organized.height = 5;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  organized.resize(25);
  for (auto& p : organized)
    p.x = p.y = p.z = nan;
  organized[12].getVector3fMap() = Eigen::Vector3f(0.1f, 0.2f, 2.0f);
  Cloud cloud;
  std::vector<std::uint32_t> pixels;
  ASSERT_TRUE(finitePointsOfOrganizedCloud(organized, cloud, pixels));
  PointLattice lattice;
  ASSERT_TRUE(lattice.build(5, 5, pixels));
  EXPECT_EQ(latticeNormals(cloud, lattice, pixels, Eigen::Vector3f(0, 0, 0), 1), 0u);
  EXPECT_TRUE(cloud[0].getNormalVector3fMap().isApprox(
    -Eigen::Vector3f(0.1f, 0.2f, 2.0f).normalized(), 1e-5f));
  // A pixel used twice is refused.
  EXPECT_FALSE(lattice.build(5, 5, {3, 3}));
  EXPECT_FALSE(lattice.build(5, 5, {25}));
}

TEST(DepthDenoise, SmoothsQuantisationAlongTheRaysAndKeepsJumps)
{
  const double step = 3.0e-3;
  const DepthFrame fr = makeDepthFrame(640, 480, 580.0f, step, 5);
  Finite f = finiteOf(fr);
  const Cloud raw = f.cloud;
  latticeNormals(f.cloud, f.lattice, f.pixel_of_point, Eigen::Vector3f::Zero(), 2);
  const double before = fractionOver45(f.cloud, f.pixel_of_point, fr);
  DepthDenoiseOptions o;
  o.depth_step = step;
  o.threads = 2;
  DepthDenoiseStats stats;
  DepthDenoiseScratch scratch;
  ASSERT_TRUE(denoiseDepthAlongRays(f.cloud, f.lattice, f.pixel_of_point,
                                    Eigen::Vector3f::Zero(), o, stats, scratch));
  // The median angle between neighbouring rays: 1/f at the centre, less off it.
  EXPECT_NEAR(stats.pixel_angle, 1.0 / 580.0, 0.15 / 580.0);
  EXPECT_GT(stats.moved, f.cloud.size() / 2);
  latticeNormals(f.cloud, f.lattice, f.pixel_of_point, Eigen::Vector3f::Zero(), 2);
  const double after = fractionOver45(f.cloud, f.pixel_of_point, fr);
  std::printf("lattice normals > 45 deg off the truth: %.2f%% raw, %.2f%% denoised\n",
              100.0 * before, 100.0 * after);
  EXPECT_LT(after, 0.25 * before);
  // Along the rays, by at most a step, and closer to the exact surface on average.
  double err_raw = 0.0, err_new = 0.0;
  for (std::size_t i = 0; i < f.cloud.size(); ++i) {
    const Eigen::Vector3f a = raw[i].getVector3fMap(), b = f.cloud[i].getVector3fMap();
    EXPECT_LT(a.normalized().cross(b.normalized()).norm(), 1e-5f);
    const float q = static_cast<float>(step) * a.squaredNorm();
    EXPECT_LE(std::abs(b.norm() - a.norm()), 1.0001f * q);
    const float exact = fr.exact_range[f.pixel_of_point[i]];
    err_raw += std::abs(a.norm() - exact);
    err_new += std::abs(b.norm() - exact);
  }
  EXPECT_LT(err_new, 0.8 * err_raw);
  // Depth jumps kept: no point of the box (1.6 m) moves toward the walls behind, and
  // none behind moves toward the box (each stays within a step of where it was, which
  // is far from the other side of a jump).
  // Same result on one thread.
  Finite g = finiteOf(fr);
  o.threads = 1;
  ASSERT_TRUE(denoiseDepthAlongRays(g.cloud, g.lattice, g.pixel_of_point,
                                    Eigen::Vector3f::Zero(), o, stats, scratch));
  for (std::size_t i = 0; i < g.cloud.size(); ++i)
    ASSERT_EQ(g.cloud[i].getVector3fMap(), f.cloud[i].getVector3fMap());
}

TEST(DepthDenoise, ZeroStepMovesNothing)
{
  const DepthFrame fr = makeDepthFrame(64, 48, 58.0f, 3e-3, 1);
  Finite f = finiteOf(fr);
  const Cloud raw = f.cloud;
  DepthDenoiseOptions o;
  o.depth_step = 0.0;
  DepthDenoiseStats stats;
  DepthDenoiseScratch scratch;
  EXPECT_FALSE(denoiseDepthAlongRays(f.cloud, f.lattice, f.pixel_of_point,
                                     Eigen::Vector3f::Zero(), o, stats, scratch));
  EXPECT_EQ(stats.moved, 0u);
  for (std::size_t i = 0; i < f.cloud.size(); ++i)
    EXPECT_EQ(raw[i].getVector3fMap(), f.cloud[i].getVector3fMap());
}

/** The grid consensus of a frame's finite points (the pipeline's settings). */
Triangles
gridMesh(const Cloud& finite, const std::vector<std::uint32_t>& pixel_of_point,
         std::uint32_t W, std::uint32_t H)
{
  auto grid = std::make_shared<OrganizedGridSampler<pcl::PointNormal>>();
  grid->setLattice(W, H, pixel_of_point);
  ConsensusReconstruction<pcl::PointNormal> cr;
  cr.addSampler(grid);
  cr.setClashRejection(false);
  cr.getExtractor().setClosingPairs(false);
  cr.setInputCloud(Cloud::Ptr(new Cloud(finite)));
  std::vector<pcl::Vertices> polygons;
  Cloud points;
  cr.reconstruct(points, polygons);
  return cr.getTriangles();
}

double
over45(const Cloud& mesh_points, const Triangles& faces, const Cloud& reference)
{
  std::vector<Eigen::Vector3f> pos, ref, nrm;
  for (const auto& p : mesh_points)
    pos.push_back(p.getVector3fMap());
  for (const auto& p : reference) {
    ref.push_back(p.getVector3fMap());
    nrm.push_back(p.getNormalVector3fMap());
  }
  RoughnessStats stats;
  EXPECT_TRUE(computeRoughness(pos, faces, ref, &nrm, stats));
  return stats.frac_over_45;
}

TEST(DepthDenoise, MeshRoughnessOfAQuantisedFrame)
{
  // The mesh of the raw frame, of the denoised frame and of the exact (unquantised)
  // surface, each measured against the raw points (as shared/tools/roughness.py is
  // asked to) and against the exact surface's points.
  const double step = 3.0e-3;
  const std::uint32_t W = 320, H = 240;
  const DepthFrame fr = makeDepthFrame(W, H, 290.0f, step, 9);
  Finite raw = finiteOf(fr);
  latticeNormals(raw.cloud, raw.lattice, raw.pixel_of_point, Eigen::Vector3f::Zero(), 2);
  Finite smooth = raw;
  DepthDenoiseOptions o;
  o.depth_step = step;
  DepthDenoiseStats stats;
  DepthDenoiseScratch scratch;
  ASSERT_TRUE(denoiseDepthAlongRays(smooth.cloud, smooth.lattice, smooth.pixel_of_point,
                                    Eigen::Vector3f::Zero(), o, stats, scratch));
  Finite exact = raw;
  for (std::size_t i = 0; i < exact.cloud.size(); ++i) {
    const Eigen::Vector3f x = raw.cloud[i].getVector3fMap();
    exact.cloud[i].getVector3fMap()
      = x.normalized() * fr.exact_range[raw.pixel_of_point[i]];
  }
  const Triangles m_raw = gridMesh(raw.cloud, raw.pixel_of_point, W, H);
  const Triangles m_smooth = gridMesh(smooth.cloud, smooth.pixel_of_point, W, H);
  const Triangles m_exact = gridMesh(exact.cloud, exact.pixel_of_point, W, H);
  const double raw_vs_raw = over45(raw.cloud, m_raw, raw.cloud);
  const double smooth_vs_raw = over45(smooth.cloud, m_smooth, raw.cloud);
  const double exact_vs_raw = over45(exact.cloud, m_exact, raw.cloud);
  const double raw_vs_exact = over45(raw.cloud, m_raw, exact.cloud);
  const double smooth_vs_exact = over45(smooth.cloud, m_smooth, exact.cloud);
  std::printf("faces > 45 deg off, against the raw points: raw mesh %.2f%%, denoised "
              "%.2f%%, exact surface %.2f%%; against the exact surface: raw %.2f%%, "
              "denoised %.2f%%\n",
              100 * raw_vs_raw, 100 * smooth_vs_raw, 100 * exact_vs_raw,
              100 * raw_vs_exact, 100 * smooth_vs_exact);
  EXPECT_LT(smooth_vs_exact, 0.25 * raw_vs_exact);
  EXPECT_LT(smooth_vs_raw, raw_vs_raw);
  // The denoised mesh keeps the jumps: no face joins the box to what lies behind it.
  std::size_t across = 0;
  for (const Triangle& t : m_smooth) {
    const int s0 = fr.surface[smooth.pixel_of_point[t[0]]];
    across += (s0 == 3) != (fr.surface[smooth.pixel_of_point[t[1]]] == 3)
              || (s0 == 3) != (fr.surface[smooth.pixel_of_point[t[2]]] == 3);
  }
  EXPECT_EQ(across, 0u);
  EXPECT_GE(m_smooth.size(), m_raw.size() * 99 / 100);
}

} // namespace
