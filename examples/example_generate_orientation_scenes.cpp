/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * example_generate_orientation_scenes DIR [SEED [DENSITY]]
 *
 * Writes the orientation test scenes of orientation_scenes.h (docs/orientation.md) into
 * DIR, each twice: NAME.pcd with the points only (what a scanner delivers: mesh it to
 * test the orientation) and NAME_true.pcd with the true normals. town (aerial LiDAR),
 * room (one scan from inside, every point twice, a ring of returns of the scanner's
 * body; its sensor is printed for --viewpoint), torus, spheres, plate. DENSITY (default
 * 1) multiplies the town's and the room's point counts (e.g. 4: ~200k and ~250k points,
 * for timing). Exit 1 when a file cannot be written.
 */
#include "orientation_scenes.h"

#include <pcl/io/pcd_io.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

int
main(int argc, char** argv)
{
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: %s DIR [SEED [DENSITY]]\n", argv[0]);
    return 1;
  }
  const std::string dir = argv[1];
  const auto seed
    = static_cast<std::uint32_t>(argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 28);
  const double density = argc > 3 ? std::strtod(argv[3], nullptr) : 1.0;
  if (!(density > 0.0 && density <= 100.0)) {
    std::fprintf(stderr, "%s: DENSITY must be in (0, 100]\n", argv[0]);
    return 1;
  }
  const double scale = 1.0 / std::sqrt(density);
  namespace ex = pcl_consensus::examples;
  const struct
  {
    const char* name;
    pcl::PointCloud<pcl::PointNormal> cloud;
  } scenes[] = {{"town", ex::aerialTown(0.7 * scale, seed)},
                {"room", ex::roomScan(0.02 * scale, 400, seed)},
                {"torus", ex::orientationTorus(20000, 1.0, 0.35, seed)},
                {"spheres", ex::twoSpheres(8000, seed)},
                {"plate", ex::thinPlate(0.02, seed)}};
  for (const auto& s : scenes) {
    pcl::PointCloud<pcl::PointXYZ> xyz;
    for (const pcl::PointNormal& p : s.cloud)
      xyz.push_back(pcl::PointXYZ(p.x, p.y, p.z));
    const std::string bare = dir + "/" + s.name + ".pcd",
                      truth = dir + "/" + s.name + "_true.pcd";
    if (pcl::io::savePCDFileBinary(bare, xyz) != 0
        || pcl::io::savePCDFileBinary(truth, s.cloud) != 0) {
      std::fprintf(stderr, "%s: cannot write %s\n", argv[0], bare.c_str());
      return 1;
    }
    std::printf("%s: %zu points\n", bare.c_str(), s.cloud.size());
  }
  const Eigen::Vector3f v = ex::roomSensor();
  std::printf("room sensor: --viewpoint %g,%g,%g\n", v.x(), v.y(), v.z());
  return 0;
}
