/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_report MESH [--no-intersections] [--summary]
 *
 * Prints the mesh report of docs/design.md §9 (topology, coverage, triangle quality,
 * faces intersecting another face, agreement with the vertex normals when the mesh has
 * them) as one JSON object on stdout, or a one-line summary with --summary. MESH is .ply,
 * .obj, .off or .vtk (read by cloud_io.h's readMeshFile, which rejects malformed files
 * with a message); coverage is against the mesh's own points.
 *
 * Exit codes: 0 ok; 2 bad usage; 3 unreadable or invalid mesh.
 */
#include "version_option.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/mesh_report.h>

#include <pcl/console/print.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

namespace {

/** Prints the usage line (to stderr after a problem, else to stdout); the exit code. */
int
usage(const char* argv0, const char* problem)
{
  std::FILE* out = problem ? stderr : stdout;
  if (problem)
    std::fprintf(out, "%s: %s\n", argv0, problem);
  std::fprintf(out,
               "usage: %s MESH.{ply,obj,off,vtk} [--no-intersections] [--summary] "
               "[--version]\n",
               argv0);
  return problem ? 2 : 0;
}

} // namespace

int
main(int argc, char** argv)
{
  if (pcl_consensus::apps::printVersionIfAsked(argc, argv, "pcl_consensus_report"))
    return 0;
  std::string path;
  bool summary = false;
  pcl_consensus::MeshReportOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h")
      return usage(argv[0], nullptr);
    if (a == "--summary")
      summary = true;
    else if (a == "--no-intersections")
      options.compute_intersections = false;
    else if (!a.empty() && a[0] == '-')
      return usage(argv[0], ("unknown option " + a).c_str());
    else if (path.empty())
      path = a;
    else
      return usage(argv[0], ("unexpected argument " + a).c_str());
  }
  if (path.empty())
    return usage(argv[0], "no mesh given");

  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  using pcl_consensus::FileFormat;
  const FileFormat format = pcl_consensus::fileFormatFromPath(path);
  if (format != FileFormat::Ply && format != FileFormat::Obj && format != FileFormat::Off
      && format != FileFormat::Vtk)
    return usage(argv[0], ("unsupported mesh format: " + path).c_str());
  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<pcl::Vertices> polygons;
  std::string error;
  if (!pcl_consensus::readMeshFile(path, positions, normals, polygons, error)) {
    std::fprintf(stderr, "%s: cannot read a mesh: %s\n", argv[0], error.c_str());
    return 3;
  }
  if (positions.empty()) {
    std::fprintf(stderr, "%s: cannot read a mesh from %s: no vertices\n", argv[0],
                 path.c_str());
    return 3;
  }
  pcl_consensus::Triangles triangles;
  pcl_consensus::polygonsToTriangles(polygons, triangles);
  pcl_consensus::MeshReport report;
  if (!pcl_consensus::computeMeshReport(positions, normals.empty() ? nullptr : &normals,
                                        triangles, report, options)) {
    std::fprintf(stderr, "%s: invalid mesh %s: %s\n", argv[0], path.c_str(),
                 report.error.c_str());
    return 3;
  }
  if (summary)
    std::cout << pcl_consensus::summaryLine(report) << '\n';
  else
    pcl_consensus::writeJson(std::cout, report);
  return 0;
}
