/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * HoleFiller beside CGAL's Polygon_mesh_processing::triangulate_refine_and_fair_hole
 * (Liepa 2003 both) on holes punched into surfaces whose truth is known: a sphere, a
 * torus, and the Stanford bunny's reference mesh (the removed faces are the truth). Both
 * close every loop of at most 1,000 edges of the same meshes; the table (Markdown, on
 * stdout) gives time, loops closed, the patch faces' radius ratio, faces clashing
 * (countClashingFaces over the whole result, the same measure for both) and the
 * distance of the patch (new vertices and patch face centroids) to the truth over the
 * mesh's mean edge. benchmarks/results/hole_filling.md is this program's output:
 *   build/benchmarks/bench_hole_filling > benchmarks/results/hole_filling.md
 */
#include "core/geometry.h"
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/cloud_io.h>
#include <pcl_consensus/hole_filler.h>

#include "hole_meshes.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <pcl/common/time.h>

#include <cstdio>
#include <functional>
#include <set>
#include <string>

using namespace pcl_consensus;
using namespace pcl_consensus::test;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Distance = std::function<double(const Eigen::Vector3f&)>;

struct Result
{
  double seconds = 0.0;
  std::size_t loops = 0, closed = 0, clashing = 0;
  double ratio = 0.0, mean = 0.0, max = 0.0;
};

/** Metrics of a filled mesh: patch faces from first_patch_face, new vertices from n. */
void
measure(const GeneratedMesh& m, std::size_t n, std::size_t first_patch_face,
        std::size_t input_clashing, double spacing, const Distance& distance,
        const Eigen::Vector3f& centre, float near, Result& r)
{
  r.clashing = countClashingFaces(m.positions, m.faces) - input_clashing;
  std::size_t faces = 0, count = 0;
  const auto add = [&](const Eigen::Vector3f& p) {
    if ((p - centre).norm() > near)
      return; // another hole of the input (the bunny's base): no truth there
    const double d = distance(p) / spacing;
    r.mean += d;
    r.max = std::max(r.max, d);
    ++count;
  };
  for (std::size_t f = first_patch_face; f < m.faces.size(); ++f) {
    const Triangle& t = m.faces[f];
    const Eigen::Vector3f a = m.positions[t.v[0]], b = m.positions[t.v[1]],
                          c = m.positions[t.v[2]];
    r.ratio += geometry::radiusRatio(a, b, c);
    ++faces;
    add((a + b + c) / 3.f);
  }
  for (std::size_t v = n; v < m.positions.size(); ++v)
    add(m.positions[v]);
  r.ratio /= std::max<std::size_t>(faces, 1);
  r.mean /= std::max<std::size_t>(count, 1);
}

Result
runOurs(GeneratedMesh m, std::size_t input_clashing, double spacing, const Distance& d,
        const Eigen::Vector3f& centre, float near)
{
  Result r;
  HoleFillingOptions o;
  o.max_hole_edges = 1000;
  HoleFillingReport rep;
  const std::size_t n = m.positions.size();
  pcl::StopWatch watch;
  HoleFiller(o).fill(m.positions, m.faces, rep);
  r.seconds = watch.getTimeSeconds();
  r.loops = rep.loops.size();
  r.closed = rep.holes_closed;
  measure(m, n, rep.first_patch_face, input_clashing, spacing, d, centre, near, r);
  return r;
}

Result
runCgal(const GeneratedMesh& in, std::size_t input_clashing, double spacing,
        const Distance& d, const Eigen::Vector3f& centre, float near)
{
  Result r;
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vs;
  for (const auto& p : in.positions)
    vs.push_back(sm.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
  for (const Triangle& t : in.faces)
    sm.add_face(vs[t.v[0]], vs[t.v[1]], vs[t.v[2]]);
  // One border halfedge per loop of at most 1,000 edges.
  std::vector<SurfaceMesh::Halfedge_index> holes;
  std::set<SurfaceMesh::Halfedge_index> seen;
  for (const auto h : sm.halfedges()) {
    if (!sm.is_border(h) || seen.count(h))
      continue;
    std::size_t k = 0;
    for (auto g = h; seen.insert(g).second; g = sm.next(g))
      ++k;
    ++r.loops;
    if (k <= 1000)
      holes.push_back(h);
  }
  std::vector<SurfaceMesh::Face_index> patch;
  std::vector<SurfaceMesh::Vertex_index> added;
  pcl::StopWatch watch;
  for (const auto h : holes) {
    const std::size_t before = patch.size();
    CGAL::Polygon_mesh_processing::triangulate_refine_and_fair_hole(
      sm, h, std::back_inserter(patch), std::back_inserter(added));
    r.closed += patch.size() > before ? 1 : 0;
  }
  r.seconds = watch.getTimeSeconds();
  GeneratedMesh out;
  for (const auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    out.positions.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z()));
  }
  const std::set<SurfaceMesh::Face_index> is_patch(patch.begin(), patch.end());
  Triangles patch_faces;
  for (const auto f : sm.faces()) {
    Triangle t;
    int i = 0;
    for (const auto v : CGAL::vertices_around_face(sm.halfedge(f), sm))
      t.v[i++] = static_cast<VertexIndex>(v.idx());
    (is_patch.count(f) ? patch_faces : out.faces).push_back(t);
  }
  const std::size_t first = out.faces.size();
  out.faces.insert(out.faces.end(), patch_faces.begin(), patch_faces.end());
  measure(out, in.positions.size(), first, input_clashing, spacing, d, centre, near, r);
  return r;
}

/** Distance to the triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5). */
double
pointTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
              const Eigen::Vector3d& b, const Eigen::Vector3d& c)
{
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0)
    return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3)
    return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0)
    return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6)
    return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0)
    return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * vb * denom + ac * vc * denom)).norm();
}

void
row(const char* name, std::size_t edges, const char* method, const Result& r)
{
  std::printf("| %s | %zu | %s | %.2f | %zu/%zu | %.3f | %zu | %.3f | %.3f |\n", name,
              edges, method, 1e3 * r.seconds, r.closed, r.loops, r.ratio, r.clashing,
              r.mean, r.max);
}

void
compare(const char* name, const GeneratedMesh& m, const Distance& d,
        const Eigen::Vector3f& centre, float near, int runs = 3)
{
  const double spacing = meanEdge(m.positions, m.faces);
  const std::size_t clashing = countClashingFaces(m.positions, m.faces);
  std::size_t edges = 0; // the punched loop's edges (the longest loop near the centre)
  for (const BoundaryLoop& l : HoleFiller::findBoundaryLoops(m.positions, m.faces))
    if ((m.positions[l.vertices[0]] - centre).norm() < near)
      edges = std::max(edges, l.vertices.size());
  // Best of three for the time (the machine is shared); results are deterministic.
  Result ours, cgal;
  for (int i = 0; i < runs; ++i) {
    Result o = runOurs(m, clashing, spacing, d, centre, near);
    Result c = runCgal(m, clashing, spacing, d, centre, near);
    if (i == 0 || o.seconds < ours.seconds)
      ours = o;
    if (i == 0 || c.seconds < cgal.seconds)
      cgal = c;
  }
  row(name, edges, "HoleFiller", ours);
  row(name, edges, "CGAL", cgal);
}

} // namespace

int
main()
{
  std::printf(
    "| mesh, hole | hole edges | method | time ms | loops closed | patch radius "
    "ratio | faces clashing | error mean / spacing | error max / spacing |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const auto sphere = [](const Eigen::Vector3f& p) { return sphereDistance(p, 1.0); };
  for (const float radius : {0.25f, 0.5f, 0.8f}) {
    GeneratedMesh m = icosphere(5, 1.f, 0.2f);
    const Eigen::Vector3f c = Eigen::Vector3f(0.f, 0.6f, 0.8f);
    punchHole(m, c, radius);
    const std::string name = "sphere 10k faces, r " + std::to_string(radius).substr(0, 4);
    compare(name.c_str(), m, sphere, c, 10.f);
  }
  {
    GeneratedMesh m = icosphere(6, 1.f, 0.1f);
    const Eigen::Vector3f c(0.f, 0.f, 1.f);
    punchHole(m, c, 0.9f);
    compare("sphere 41k faces, r 0.9", m, sphere, c, 10.f);
  }
  {
    // A fine mesh and a long, jagged loop (733 edges).
    GeneratedMesh m = icosphere(8, 1.f, 0.1f);
    const Eigen::Vector3f c(0.f, 0.f, 1.f);
    punchHole(m, c, 0.5f);
    compare("sphere 1.2M faces, r 0.5", m, sphere, c, 10.f, 1);
  }
  {
    GeneratedMesh m = torusMesh(120, 40);
    const Eigen::Vector3f c(1.35f, 0.f, 0.f);
    punchHole(m, c, 0.25f);
    compare(
      "torus 9.6k faces, outer r 0.25", m,
      [](const Eigen::Vector3f& p) { return torusDistance(p, 1.0, 0.35); }, c, 10.f);
  }
  {
    GeneratedMesh m = torusMesh(120, 40);
    const Eigen::Vector3f c(-0.65f, 0.f, 0.f);
    punchHole(m, c, 0.15f);
    compare(
      "torus 9.6k faces, inner r 0.15", m,
      [](const Eigen::Vector3f& p) { return torusDistance(p, 1.0, 0.35); }, c, 10.f);
  }
  std::vector<pcl::Vertices> polygons;
  GeneratedMesh bunny;
  std::string error;
  if (readMeshFile(std::string(PCL_CONSENSUS_TEST_DATA_DIR) + "/bun_zipper.ply",
                   bunny.positions, polygons, error)) {
    for (const auto& p : polygons)
      bunny.faces.emplace_back(p.vertices[0], p.vertices[1], p.vertices[2]);
    for (const float radius : {0.006f, 0.015f}) {
      // A patch of the back (the vertex of largest z), the removed faces are the truth.
      std::size_t top = 0;
      for (std::size_t i = 0; i < bunny.positions.size(); ++i)
        if (bunny.positions[i].z() > bunny.positions[top].z())
          top = i;
      const Eigen::Vector3f c = bunny.positions[top];
      GeneratedMesh m = bunny;
      Triangles removed;
      for (const Triangle& t : bunny.faces)
        for (int i = 0; i < 3; ++i)
          if ((bunny.positions[t.v[i]] - c).norm() < radius) {
            removed.push_back(t);
            break;
          }
      punchHole(m, c, radius);
      const auto truth = [&](const Eigen::Vector3f& p) {
        double best = 1e300;
        for (const Triangle& t : removed)
          best = std::min(best, pointTriangle(p.cast<double>(),
                                              bunny.positions[t.v[0]].cast<double>(),
                                              bunny.positions[t.v[1]].cast<double>(),
                                              bunny.positions[t.v[2]].cast<double>()));
        return best;
      };
      const std::string name
        = "bunny 69k faces, r " + std::to_string(radius).substr(0, 5);
      compare(name.c_str(), m, truth, c, 2.f * radius);
    }
  } else
    std::fprintf(stderr, "bench_hole_filling: no bunny (%s)\n", error.c_str());
  return 0;
}
