/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * pcl_consensus_report MESH [--no-intersections] [--summary]
 *
 * Prints the mesh report of DESIGN §9 (topology, coverage, triangle quality, faces
 * intersecting another face, agreement with the vertex normals when the mesh has them)
 * as one JSON object on stdout, or a one-line summary with --summary. MESH is .ply,
 * .obj or .vtk; coverage is against the mesh's own points.
 *
 * Exit codes: 0 ok; 2 bad usage; 3 unreadable or invalid mesh.
 */
#include <pcl_consensus/mesh_report.h>

#include <pcl/console/print.h>
#include <pcl/io/obj_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/vtk_lib_io.h>

#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

namespace {

bool
endsWith(const std::string& s, const char* suffix)
{
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

/** Prints the usage line (to stderr after a problem, else to stdout); the exit code. */
int
usage(const char* argv0, const char* problem)
{
  std::FILE* out = problem ? stderr : stdout;
  if (problem)
    std::fprintf(out, "%s: %s\n", argv0, problem);
  std::fprintf(out, "usage: %s MESH.{ply,obj,vtk} [--no-intersections] [--summary]\n",
               argv0);
  return problem ? 2 : 0;
}

} // namespace

int
main(int argc, char** argv)
{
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
  pcl::PolygonMesh mesh;
  int rc = -1;
  if (endsWith(path, ".ply"))
    rc = pcl::io::loadPLYFile(path, mesh);
  else if (endsWith(path, ".obj"))
    rc = pcl::io::loadOBJFile(path, mesh);
  else if (endsWith(path, ".vtk"))
    rc = pcl::io::loadPolygonFileVTK(path, mesh) > 0 ? 0 : -1;
  else
    return usage(argv[0], ("unsupported mesh format: " + path).c_str());
  if (rc < 0 || mesh.cloud.width * mesh.cloud.height == 0) {
    std::fprintf(stderr, "%s: cannot read a mesh from %s\n", argv[0], path.c_str());
    return 3;
  }

  pcl_consensus::MeshReport report;
  if (!pcl_consensus::computeMeshReport(mesh, report, options)) {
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
