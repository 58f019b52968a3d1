/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * A cloud whose density varies strongly (issue 19), written as a binary PLY with
 * oriented normals: an open, gently curved patch sampled evenly (the reference),
 * as two regions 100:1 in density, or as scan lines 8 spacings apart with dense points
 * along them. Deterministic for a seed.
 *
 *   example_generate_variable_density_cloud OUT.ply [even|regions|lines] [POINTS=200000]
 *                                           [NOISE=0] [SEED=19]
 *
 * NOISE moves each point along its normal by up to ±NOISE × the local spacing. Then:
 *   pcl_consensus_mesh OUT.ply mesh.ply --sampler bpa --report r.json
 */
#include "variable_density_cloud.h"

#include <pcl/io/ply_io.h>

#include <cstdio>
#include <cstdlib>
#include <string>

int
main(int argc, char** argv)
{
  using pcl_consensus::examples::DensityLayout;
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s OUT.ply [even|regions|lines] [POINTS=200000] [NOISE=0] "
                 "[SEED=19]\n",
                 argv[0]);
    return 2;
  }
  const std::string mode = argc > 2 ? argv[2] : "regions";
  DensityLayout layout = DensityLayout::regions;
  if (mode == "even")
    layout = DensityLayout::even;
  else if (mode == "lines")
    layout = DensityLayout::scan_lines;
  else if (mode != "regions") {
    std::fprintf(stderr, "%s: unknown layout '%s' (even, regions, lines)\n", argv[0],
                 mode.c_str());
    return 2;
  }
  const long points = argc > 3 ? std::atol(argv[3]) : 200000;
  const double noise = argc > 4 ? std::atof(argv[4]) : 0.0;
  const long seed = argc > 5 ? std::atol(argv[5]) : 19;
  if (points < 3 || points > 100000000 || !(noise >= 0.0) || seed < 0) {
    std::fprintf(stderr, "%s: need 3 <= POINTS <= 1e8, NOISE >= 0, SEED >= 0\n", argv[0]);
    return 2;
  }
  const auto cloud = pcl_consensus::examples::variableDensityCloud(
    static_cast<std::size_t>(points), layout, noise, static_cast<std::uint32_t>(seed));
  if (pcl::io::savePLYFileBinary(argv[1], cloud) != 0) {
    std::fprintf(stderr, "%s: cannot write %s\n", argv[0], argv[1]);
    return 1;
  }
  std::printf("%s: %zu points (%s, noise %g, seed %ld)\n", argv[1], cloud.size(),
              mode.c_str(), noise, seed);
  return 0;
}
