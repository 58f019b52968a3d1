/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The option table every front end parses through: values, messages, validation.
 */
#include <pcl_consensus/pipeline_options.h>

#include <gtest/gtest.h>

using namespace pcl_consensus;

namespace {

std::string
errorOf(const std::string& name, const std::string& value, const std::string& shown = {})
{
  PipelineOptions o;
  std::string error;
  EXPECT_FALSE(setPipelineOption(o, name, value, error, shown)) << name << " " << value;
  return error;
}

std::string
validationOf(const PipelineOptions& o, bool given_meshes = false)
{
  std::string error;
  EXPECT_FALSE(validatePipelineOptions(o, given_meshes, error));
  return error;
}

} // namespace

TEST(PipelineOptions, EveryOptionParsesItsValues)
{
  PipelineOptions o;
  std::string e;
  ASSERT_TRUE(setPipelineOption(o, "method", "tiled", e));
  ASSERT_TRUE(setPipelineOption(o, "sampler", "both", e));
  ASSERT_TRUE(setPipelineOption(o, "samples", "7", e));
  ASSERT_TRUE(setPipelineOption(o, "k", "40", e));
  ASSERT_TRUE(setPipelineOption(o, "pairs", "off", e));
  ASSERT_TRUE(setPipelineOption(o, "clash", "on", e));
  ASSERT_TRUE(setPipelineOption(o, "seeds", "islands", e));
  ASSERT_TRUE(setPipelineOption(o, "min-votes", "2", e));
  ASSERT_TRUE(setPipelineOption(o, "threads", "3", e));
  ASSERT_TRUE(setPipelineOption(o, "tile_points", "5000", e)); // ROS spelling
  ASSERT_TRUE(setPipelineOption(o, "normals", "estimate", e));
  ASSERT_TRUE(setPipelineOption(o, "normal-k", "12", e));
  ASSERT_TRUE(setPipelineOption(o, "denoise", "mls", e));
  ASSERT_TRUE(setPipelineOption(o, "mls-radius", "0.25", e));
  ASSERT_TRUE(setPipelineOption(o, "seed", "18446744073709551615", e));
  EXPECT_EQ(o.method, MeshingMethod::Tiled);
  EXPECT_EQ(o.sampler, SamplerKind::Both);
  EXPECT_TRUE(o.sampler_given);
  EXPECT_EQ(*o.samples, 7u);
  EXPECT_EQ(*o.k, 40u);
  EXPECT_FALSE(*o.pairs);
  EXPECT_TRUE(*o.clash);
  EXPECT_TRUE(*o.islands);
  EXPECT_EQ(*o.min_votes, 2u);
  EXPECT_EQ(o.threads, 3u);
  EXPECT_EQ(*o.tile_points, 5000u);
  EXPECT_EQ(o.normals, NormalsPolicy::Estimate);
  EXPECT_EQ(o.normal_k, 12u);
  EXPECT_TRUE(o.normal_k_given);
  EXPECT_EQ(o.denoise, DenoiseMode::Mls);
  EXPECT_DOUBLE_EQ(*o.mls_radius, 0.25);
  EXPECT_EQ(o.seed, UINT64_MAX);
  ASSERT_TRUE(setPipelineOption(o, "radii", "0.5,1,2.5", e));
  EXPECT_EQ(o.radii, (std::vector<double>{0.5, 1.0, 2.5}));
}

TEST(PipelineOptions, BadValuesGiveOneLineNamingTheOption)
{
  EXPECT_EQ(errorOf("method", "fast"),
            "invalid value 'fast' for --method (expected consensus, bpa or tiled)");
  EXPECT_EQ(errorOf("sampler", "x", "~sampler"),
            "invalid value 'x' for ~sampler (expected bpa, tsd, both, gp3 or grid)");
  EXPECT_EQ(errorOf("samples", "0"),
            "invalid value '0' for --samples (expected an integer in [1, 1000])");
  EXPECT_EQ(errorOf("samples", "5000"),
            "invalid value '5000' for --samples (expected an integer in [1, 1000])");
  EXPECT_EQ(errorOf("k", "-3"),
            "invalid value '-3' for --k (expected an integer in [3, 100000])");
  EXPECT_EQ(errorOf("threads", "1.5"),
            "invalid value '1.5' for --threads (expected an integer in [0, 4096])");
  EXPECT_EQ(errorOf("pairs", "yes"),
            "invalid value 'yes' for --pairs (expected on or off)");
  EXPECT_EQ(errorOf("radii", "1,,2"), "invalid value '1,,2' for --radii (expected a "
                                      "comma-separated list of positive radii)");
  for (const char* r : {"nan", "inf", "-1", "0", ""})
    EXPECT_NE(errorOf("mls-radius", r).find("expected a positive radius"),
              std::string::npos);
  EXPECT_EQ(errorOf("colour", "red"), "unknown option --colour");
  EXPECT_EQ(findPipelineOption("tile_points"), findPipelineOption("tile-points"));
  EXPECT_EQ(findPipelineOption("nope"), nullptr);
}

TEST(PipelineOptions, CombinationsThatExcludeEachOther)
{
  PipelineOptions o;
  std::string e;
  EXPECT_TRUE(validatePipelineOptions(o, false, e)) << e;
  o.tile_points = 1000;
  EXPECT_EQ(validationOf(o), "--tile-points needs --method tiled");
  o = PipelineOptions();
  o.method = MeshingMethod::Bpa;
  EXPECT_EQ(validationOf(o, true), "--from-meshes needs --method consensus");
  o.k = 10;
  EXPECT_EQ(validationOf(o).rfind("--method bpa takes no consensus options", 0), 0u);
  o = PipelineOptions();
  o.samples = 3;
  o.radii = {1.0};
  EXPECT_EQ(validationOf(o), "give --samples or --radii, not both");
  o = PipelineOptions();
  o.sampler = SamplerKind::TangentDelaunay;
  o.samples = 3;
  EXPECT_EQ(validationOf(o), "--samples and --radii apply to --sampler bpa or both");
  o = PipelineOptions();
  o.k = 30;
  EXPECT_TRUE(validatePipelineOptions(o, false, e)) << e; // tsd is the default
  o.method = MeshingMethod::Tiled;                        // for tiled runs too
  EXPECT_TRUE(validatePipelineOptions(o, false, e)) << e;
  o.method = MeshingMethod::Bpa; // plain BPA takes no consensus option
  EXPECT_EQ(validationOf(o).rfind("--method bpa takes no consensus options", 0), 0u);
  o = PipelineOptions();
  o.method = MeshingMethod::Tiled;
  o.samples = 3; // the tiled default sampler is tsd: no sweep to size
  EXPECT_EQ(validationOf(o), "--samples and --radii apply to --sampler bpa or both");
  o = PipelineOptions();
  o.sampler = SamplerKind::Grid;
  o.method = MeshingMethod::Tiled;
  EXPECT_EQ(validationOf(o).rfind("--sampler grid needs --method consensus", 0), 0u);
  o = PipelineOptions();
  o.mls_radius = 1.0; // the default (auto) may run MLS: a radius is fine
  EXPECT_TRUE(validatePipelineOptions(o, false, e)) << e;
  o.denoise = DenoiseMode::None;
  EXPECT_EQ(validationOf(o), "--mls-radius needs --denoise mls or auto");
  o = PipelineOptions();
  o.normals = NormalsPolicy::Keep;
  o.normal_k_given = true;
  EXPECT_EQ(validationOf(o), "--normal-k has no effect with --normals keep");
  o = PipelineOptions();
  o.sampler_given = true;
  EXPECT_EQ(
    validationOf(o, true),
    "--from-meshes replaces the samplers: drop --sampler, --samples, --radii, --k");
}

TEST(PipelineOptions, UsageListsEveryOption)
{
  const std::string u = pipelineOptionsUsage();
  for (const PipelineOptionSpec& spec : pipelineOptionSpecs())
    EXPECT_NE(u.find(std::string("--") + spec.name), std::string::npos) << spec.name;
  EXPECT_STREQ(toString(MeshingMethod::Tiled), "tiled");
  EXPECT_STREQ(toString(SamplerKind::TangentDelaunay), "tsd");
  EXPECT_STREQ(toString(NormalsPolicy::Keep), "keep");
  EXPECT_STREQ(toString(DenoiseMode::Mls), "mls");
}

namespace pcl_consensus {
namespace {

TEST(PipelineOptions, ViewpointParsesThreeNumbersAndExcludesViewpoints)
{
  PipelineOptions o;
  std::string e;
  ASSERT_TRUE(setPipelineOption(o, "viewpoint", "1.5,-2,3e1", e)) << e;
  ASSERT_TRUE(o.viewpoint);
  EXPECT_EQ(*o.viewpoint, Eigen::Vector3f(1.5f, -2.f, 30.f));
  for (const char* bad : {"1,2", "1,2,3,4", "a,b,c", "1,,3", "", "1,2,nan"}) {
    EXPECT_FALSE(setPipelineOption(o, "viewpoint", bad, e)) << bad;
    EXPECT_NE(e.find("--viewpoint"), std::string::npos) << e;
  }
  EXPECT_FALSE(setPipelineOption(o, "viewpoints", "/nonexistent/scans.txt", e));
  EXPECT_EQ(e.find("--viewpoints: "), 0u) << e;
  o.viewpoints.resize(1);
  EXPECT_FALSE(validatePipelineOptions(o, false, e));
  EXPECT_EQ(e, "give --viewpoint or --viewpoints, not both");
  o.viewpoints.clear();
  o.normals = NormalsPolicy::Keep;
  EXPECT_FALSE(validatePipelineOptions(o, false, e));
  // --keep-outliers is a flag: no value, or on|off.
  ASSERT_TRUE(setPipelineOption(o, "keep-outliers", "", e)) << e;
  EXPECT_TRUE(o.keep_outliers);
  ASSERT_TRUE(setPipelineOption(o, "keep_outliers", "off", e)) << e;
  EXPECT_FALSE(o.keep_outliers);
  EXPECT_FALSE(setPipelineOption(o, "keep-outliers", "maybe", e));
}

} // namespace
} // namespace pcl_consensus
