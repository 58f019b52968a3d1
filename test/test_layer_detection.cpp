/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * detectLayers: the decision on every shared cloud (the multi-layer bunny scans layered;
 * the 35k bunny, kitten, noisy sphere, bun0 and the Kinect frame not), on generated
 * single sheets with small noise, on generated misregistered copies of a surface, on an
 * aerial-like terrain with trees and roofs; invariance to scale, threads and point type;
 * bad input.
 */
#include "pipeline/layer_detection.h"
#include <pcl_consensus/cloud_io.h>

#include <cloud_generators.h>
#include <shared_data.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

using namespace pcl_consensus;
using test::Cloud;

namespace {

/** \a copies copies of \a cloud, copy c moved along the normal by (c − (copies−1)/2) ·
 * offset · spacing, every point also by Gaussian noise of σ = sigma · spacing: the
 * layers of misregistered scans (copies > 1) or a noisy single scan (copies = 1). */
Cloud::Ptr
layered(const Cloud& cloud, int copies, double offset, double sigma, double spacing,
        unsigned seed = 9)
{
  Cloud::Ptr out(new Cloud);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int c = 0; c < copies; ++c)
    for (const pcl::PointNormal& p : cloud) {
      pcl::PointNormal q = p;
      const double d
        = (c - 0.5 * (copies - 1)) * offset * spacing + sigma * spacing * gauss(rng);
      q.getVector3fMap() += static_cast<float>(d) * p.getNormalVector3fMap();
      out->push_back(q);
    }
  return out;
}

LayerStats
statsOf(const Cloud& cloud, const LayerDetectionOptions& options = {})
{
  LayerStats s;
  EXPECT_TRUE(detectLayers(cloud, s, options));
  return s;
}

std::string
dataDir()
{
  return PCL_CONSENSUS_TEST_DATA_DIR;
}

/** Reads a shared cloud; false (and the test should skip) when it is missing. */
bool
readShared(const std::string& path, Cloud& cloud)
{
  if (!std::filesystem::exists(path))
    return false;
  CloudReadInfo info;
  EXPECT_TRUE(readCloud(path, cloud, info)) << info.error;
  return true;
}

void
print(const std::string& name, const LayerStats& s)
{
  std::printf("%-36s ratio %.3f  flatness %.3f  volumetric %.2f  thickness %.3g  "
              "spacing %.3g  %s\n",
              name.c_str(), s.ratio, s.flatness, s.volumetric_fraction, s.thickness,
              s.spacing,
              s.layered      ? "layered"
              : s.volumetric ? "volumetric"
                             : "single");
}

} // namespace

// ==================================================================== shared clouds

TEST(LayerDetection, SharedSingleLayerClouds)
{
  if (!std::filesystem::exists(dataDir()))
    GTEST_SKIP() << "shared data missing: " << dataDir();
  // Real single scans and reconstructions: ratio well below the threshold 0.2.
  for (const char* name : {"bunny_34834_normals.ply", "kitten.xyz", "bun0.pcd",
                           "office1_kinect_organized.pcd"}) {
    Cloud cloud;
    ASSERT_TRUE(readShared(dataDir() + "/" + name, cloud)) << name;
    const LayerStats s = statsOf(cloud);
    print(name, s);
    EXPECT_FALSE(s.layered) << name;
    EXPECT_LT(s.ratio, 0.15) << name;
    EXPECT_GT(s.sampled_points, std::min<std::size_t>(cloud.size(), 4000) * 9 / 10)
      << name;
  }
  // The synthetic sphere has radial noise of σ ≈ 1.4 spacing: a shell of points, no
  // sheet; thick, but reported volumetric and not layered.
  Cloud sphere;
  ASSERT_TRUE(readShared(dataDir() + "/sphere_20k_normal.xyz", sphere));
  const LayerStats s = statsOf(sphere);
  print("sphere_20k_normal.xyz", s);
  EXPECT_TRUE(s.volumetric);
  EXPECT_FALSE(s.layered);
}

TEST(LayerDetection, SharedMultiLayerScans)
{
  Cloud scans;
  const test::XzRead read
    = test::readXzCloud(dataDir() + "/bunny_scans_362272_normals.ply.xz", scans);
  if (!read.skip.empty())
    GTEST_SKIP() << read.skip;
  ASSERT_TRUE(read.ok) << read.error;
  ASSERT_EQ(scans.size(), 362272u);
  const LayerStats s = statsOf(scans);
  print("bunny_scans_362272_normals.ply", s);
  EXPECT_TRUE(s.layered);
  EXPECT_GT(s.ratio, 0.28);
  EXPECT_FALSE(s.volumetric);
  EXPECT_EQ(s.sampled_points, 4000u);
}

// ==================================================================== generated clouds

TEST(LayerDetection, GeneratedSingleSheetsWithSmallNoise)
{
  const double sphere_spacing = std::sqrt(4.0 * M_PI / 40000.0);
  const double torus_spacing = 2.0 * M_PI * 0.35 / 100.0;
  const Cloud::Ptr sphere = test::evenSphere(40000, 1.f, 0.3f);
  const Cloud::Ptr torus = test::torus(300, 100);
  const Cloud::Ptr patch = test::openPatch(1.f, 0.01f);
  for (const double sigma : {0.0, 0.05, 0.1}) {
    const std::string tag = " noise " + std::to_string(sigma);
    for (const auto& [name, s] :
         {std::make_pair("sphere" + tag,
                         statsOf(*layered(*sphere, 1, 0.0, sigma, sphere_spacing))),
          std::make_pair("torus" + tag,
                         statsOf(*layered(*torus, 1, 0.0, sigma, torus_spacing))),
          std::make_pair("patch" + tag,
                         statsOf(*layered(*patch, 1, 0.0, sigma, 0.01)))}) {
      print(name, s);
      EXPECT_FALSE(s.layered) << name;
      EXPECT_LT(s.ratio, 0.15) << name;
      // Noise of σ gives a thickness of about σ (the measure is calibrated to it).
      if (sigma > 0.0) {
        EXPECT_NEAR(s.ratio, sigma, 0.3 * sigma + 0.01) << name;
      }
    }
  }
  // Density varying 10× along the strip (flat): no thickness at all.
  const LayerStats strip = statsOf(*test::variableDensityStrip());
  print("variable density strip", strip);
  EXPECT_FALSE(strip.layered);
  EXPECT_LT(strip.ratio, 0.01);
}

TEST(LayerDetection, GeneratedMisregisteredCopies)
{
  // Copies of a surface along its normal, as misregistered scans of it: each copy has
  // the single cloud's spacing; offsets of 0.5–1 spacing and noise of 0.05 spacing.
  struct Case
  {
    int copies;
    double offset;
  };
  for (const Case c : {Case{2, 0.5}, Case{2, 0.75}, Case{2, 1.0}, Case{3, 0.5}}) {
    const std::size_t n = 40000 / c.copies;
    const double spacing = std::sqrt(4.0 * M_PI / static_cast<double>(n));
    const Cloud::Ptr sphere = test::evenSphere(n, 1.f, 0.3f, 11);
    const Cloud::Ptr patch = test::openPatch(1.f, 0.01f);
    char name[64];
    std::snprintf(name, sizeof(name), "%d copies, offset %.2f", c.copies, c.offset);
    const LayerStats a = statsOf(*layered(*sphere, c.copies, c.offset, 0.05, spacing));
    const LayerStats b = statsOf(*layered(*patch, c.copies, c.offset, 0.05, 0.01));
    print(std::string("sphere, ") + name, a);
    print(std::string("patch, ") + name, b);
    EXPECT_TRUE(a.layered) << name;
    EXPECT_TRUE(b.layered) << name;
    EXPECT_GT(a.ratio, 0.5) << name;
    EXPECT_GT(b.ratio, 0.5) << name;
  }
}

namespace {

/** Like an aerial LiDAR tile: a gently rolling terrain (spacing 0.5, noise 0.03), flat
 * roofs 6 above it, and trees — points filling 40 crowns of radius 2.5 — that hold
 * \a tree_share of all points. */
Cloud
aerialTile(double tree_share)
{
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> unit(0.f, 1.f);
  std::normal_distribution<float> noise(0.f, 0.03f);
  Cloud tile;
  auto ground
    = [](float x, float y) { return 2.f * std::sin(0.05f * x) * std::cos(0.04f * y); };
  for (float x = 0.f; x < 100.f; x += 0.5f)
    for (float y = 0.f; y < 100.f; y += 0.5f) {
      const float px = x + 0.4f * (unit(rng) - 0.5f), py = y + 0.4f * (unit(rng) - 0.5f);
      const bool roof = std::fmod(px, 25.f) < 8.f && std::fmod(py, 25.f) < 8.f;
      tile.push_back(test::makePoint(
        px, py, ground(px, py) + (roof ? 6.f : 0.f) + noise(rng), 0.f, 0.f, 1.f));
    }
  const auto tree_points = static_cast<std::size_t>(static_cast<double>(tile.size())
                                                    * tree_share / (1.0 - tree_share));
  for (std::size_t i = 0; i < tree_points; ++i) {
    std::mt19937 place(static_cast<unsigned>(i % 40) + 100); // crown i % 40
    const float cx = 12.5f + 75.f * unit(place), cy = 12.5f + 75.f * unit(place);
    float dx, dy, dz;
    do {
      dx = 2.f * unit(rng) - 1.f;
      dy = 2.f * unit(rng) - 1.f;
      dz = 2.f * unit(rng) - 1.f;
    } while (dx * dx + dy * dy + dz * dz > 1.f);
    tile.push_back(test::makePoint(cx + 2.5f * dx, cy + 2.5f * dy,
                                   ground(cx, cy) + 5.f + 2.5f * dz, 0.f, 0.f, 1.f));
  }
  return tile;
}

} // namespace

TEST(LayerDetection, AerialTerrainWithTreesAndRoofsIsNotLayered)
{
  // Trees are thick, but while most points lie on sheets (terrain, roofs) the medians are
  // theirs; when trees hold most points the cloud is volumetric. Never layered.
  for (const double share : {0.0, 0.33, 0.45, 0.5, 0.55, 0.6, 0.8}) {
    const LayerStats s = statsOf(aerialTile(share));
    print("aerial-like tile, trees " + std::to_string(share), s);
    EXPECT_FALSE(s.layered) << share;
  }
}

// ==================================================================== invariances

TEST(LayerDetection, ScaleThreadsAndPointType)
{
  const double spacing = std::sqrt(4.0 * M_PI / 20000.0);
  const Cloud::Ptr cloud
    = layered(*test::evenSphere(20000, 1.f, 0.3f), 2, 0.5, 0.05, spacing);
  LayerDetectionOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const LayerStats a = statsOf(*cloud, one), b = statsOf(*cloud, two);
  EXPECT_EQ(a.ratio, b.ratio);
  EXPECT_EQ(a.thickness, b.thickness);
  EXPECT_EQ(a.flatness, b.flatness);
  EXPECT_TRUE(a.layered);
  // A thousand times larger: lengths scale, ratios do not.
  Cloud big = *cloud;
  for (pcl::PointNormal& p : big)
    p.getVector3fMap() *= 1000.f;
  const LayerStats c = statsOf(big, one);
  EXPECT_NEAR(c.ratio, a.ratio, 1e-4 * a.ratio);
  EXPECT_NEAR(c.flatness, a.flatness, 1e-4);
  EXPECT_NEAR(c.spacing, 1000.0 * a.spacing, 1e-3 * c.spacing);
  // Positions only: the same answer from a cloud without normals.
  pcl::PointCloud<pcl::PointXYZ> xyz;
  for (const pcl::PointNormal& p : *cloud)
    xyz.push_back(pcl::PointXYZ(p.x, p.y, p.z));
  LayerStats d;
  ASSERT_TRUE(detectLayers(xyz, d, one));
  EXPECT_EQ(d.ratio, a.ratio);
  // A sample of 1000 estimates the same ratio.
  LayerDetectionOptions few = one;
  few.samples = 1000;
  const LayerStats e = statsOf(*cloud, few);
  EXPECT_EQ(e.sampled_points, 1000u);
  EXPECT_NEAR(e.ratio, a.ratio, 0.1 * a.ratio);
}

TEST(LayerDetection, NonFinitePointsOfACloudAreSkipped)
{
  Cloud::Ptr cloud = test::openPatch(1.f, 0.02f);
  const LayerStats clean = statsOf(*cloud);
  cloud->push_back(test::makePoint(std::nanf(""), 0.f, 0.f, 0.f, 0.f, 1.f));
  const LayerStats s = statsOf(*cloud);
  EXPECT_EQ(s.ratio, clean.ratio);
}

TEST(LayerDetection, BadInput)
{
  LayerStats s;
  const Cloud::Ptr small = test::evenSphere(24);
  EXPECT_FALSE(detectLayers(*small, s)); // no more points than neighbours
  const Cloud::Ptr cloud = test::evenSphere(1000);
  LayerDetectionOptions o;
  o.neighbours = 9;
  EXPECT_FALSE(detectLayers(*cloud, s, o));
  o = LayerDetectionOptions();
  o.samples = 0;
  EXPECT_FALSE(detectLayers(*cloud, s, o));
  o = LayerDetectionOptions();
  o.threshold = std::nan("");
  EXPECT_FALSE(detectLayers(*cloud, s, o));
  // The flat-array overload rejects non-finite points.
  std::vector<Eigen::Vector3f> points;
  for (const pcl::PointNormal& p : *cloud)
    points.push_back(p.getVector3fMap());
  points[5].x() = std::nanf("");
  EXPECT_FALSE(detectLayers(points, s));
  EXPECT_EQ(s.sampled_points, 0u);
  // All points on a line: nothing measurable.
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 100; ++i)
    line.emplace_back(static_cast<float>(i), 0.f, 0.f);
  EXPECT_FALSE(detectLayers(line, s));
}
