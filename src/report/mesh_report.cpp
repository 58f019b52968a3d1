/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/disjoint_sets.h"
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/atomic_file.h>
#include <pcl_consensus/mesh_report.h>

#include "json_writer.h"

#include <pcl/PCLPointField.h>
#include <pcl/console/print.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <numeric>
#include <ostream>
#include <sstream>

namespace pcl_consensus {

namespace {

using Vec3 = Eigen::Vector3d;

/** Statistics of \a values (reordered: nth_element for the median, O(n)). numpy's
 * median averages the two middle values of an even count; so does this. */
QualityStats
statsOf(std::vector<double>& values)
{
  QualityStats s;
  const std::size_t n = values.size();
  if (n == 0)
    return s;
  double sum = 0.0;
  for (double v : values) {
    sum += v;
    s.below_0_1 += v < 0.1;
  }
  s.mean = sum / static_cast<double>(n);
  double sq = 0.0;
  for (double v : values)
    sq += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(sq / static_cast<double>(n));
  const std::size_t mid = n / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  s.median = values[mid];
  if (n % 2 == 0) // the largest of the lower half is the other middle value
    s.median = 0.5 * (s.median + *std::max_element(values.begin(), values.begin() + mid));
  return s;
}

inline std::uint64_t
edgeKey(VertexIndex a, VertexIndex b)
{
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

/** Vertex k of half-edge h = k·m + f (the checker's order: all first edges, then all
 * second edges, then all third edges) is faces[f][k]; its end is faces[f][(k+1)%3]. */
struct HalfEdges
{
  const Triangles& faces;
  std::size_t m;
  VertexIndex from(std::size_t h) const { return faces[h % m][h / m]; }
  VertexIndex to(std::size_t h) const { return faces[h % m][(h / m + 1) % 3]; }
};

/** Degenerate and duplicate faces; duplicates compare sorted index triples, so both
 * orientations and all rotations of a face are the same. O(F log F). */
void
countFaceClasses(const Triangles& faces, MeshReport& r)
{
  std::vector<std::array<VertexIndex, 3>> sorted(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    r.degenerate_faces += faces[f].isDegenerate();
    sorted[f] = faces[f].v;
    std::sort(sorted[f].begin(), sorted[f].end());
  }
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t f = 1; f < sorted.size(); ++f)
    r.duplicate_faces += sorted[f] == sorted[f - 1];
}

/** Same-direction half-edge pairs: distinct directed edges with more than one half-edge.
 */
void
countDirectedConflicts(const HalfEdges& he, MeshReport& r)
{
  const std::size_t n_he = 3 * he.m;
  std::vector<std::uint64_t> keys(n_he);
  for (std::size_t h = 0; h < n_he; ++h)
    keys[h] = edgeKey(he.from(h), he.to(h));
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < n_he;) {
    std::size_t j = i + 1;
    while (j < n_he && keys[j] == keys[i])
      ++j;
    r.same_direction_halfedge_pairs += j - i > 1;
    i = j;
  }
}

/** Undirected edges: edges, boundary and non-manifold edges, face components; marks
 * the boundary half-edges (those whose edge has a single half-edge) in \a boundary. */
void
countEdges(const HalfEdges& he, MeshReport& r, std::vector<std::uint8_t>& boundary)
{
  const std::size_t n_he = 3 * he.m;
  // (key, half-edge) pairs sorted by key: each run of equal keys is one edge.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> und(n_he);
  for (std::size_t h = 0; h < n_he; ++h) {
    const VertexIndex a = he.from(h), b = he.to(h);
    und[h] = {edgeKey(std::min(a, b), std::max(a, b)), static_cast<std::uint32_t>(h)};
  }
  std::sort(und.begin(), und.end());
  boundary.assign(n_he, 0);
  DisjointSets sets;
  sets.reset(he.m);
  for (std::size_t i = 0; i < n_he;) {
    std::size_t j = i + 1;
    while (j < n_he && und[j].first == und[i].first)
      ++j;
    ++r.edges;
    if (j - i == 1) {
      ++r.boundary_edges;
      boundary[und[i].second] = 1;
    }
    r.nonmanifold_edges += j - i > 2;
    const std::uint32_t f0 = static_cast<std::uint32_t>(und[i].second % he.m);
    for (std::size_t k = i + 1; k < j; ++k)
      sets.unite(f0, static_cast<std::uint32_t>(und[k].second % he.m));
    i = j;
  }
  r.components = sets.countRoots();
}

/** Vertices used and non-manifold vertices. For each vertex v with two or more
 * incidences, the faces holding v exactly once each give a link edge between their two
 * other vertices; v is non-manifold when that link graph has more than one component.
 * A vertex-to-face incidence table (CSR, counting sort) keeps it O(F + V) plus a small
 * sort per vertex: O(F log F) overall. */
void
countVertices(const Triangles& faces, std::size_t n_points, MeshReport& r)
{
  std::vector<std::uint32_t> offset(n_points + 1, 0);
  for (const Triangle& t : faces)
    for (int k = 0; k < 3; ++k)
      ++offset[t[k] + 1];
  for (std::size_t v = 0; v < n_points; ++v) {
    r.vertices_used += offset[v + 1] > 0;
    offset[v + 1] += offset[v];
  }
  std::vector<std::uint32_t> incident(3 * faces.size());
  {
    std::vector<std::uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (int k = 0; k < 3; ++k)
        incident[fill[faces[f][k]]++] = static_cast<std::uint32_t>(f);
  }
  std::vector<std::pair<VertexIndex, VertexIndex>> links;
  std::vector<VertexIndex> nodes;
  DisjointSets sets;
  for (std::size_t v = 0; v < n_points; ++v) {
    if (offset[v + 1] - offset[v] < 2)
      continue;
    links.clear();
    nodes.clear();
    for (std::uint32_t i = offset[v]; i < offset[v + 1]; ++i) {
      const Triangle& t = faces[incident[i]];
      const int held = (t[0] == v) + (t[1] == v) + (t[2] == v);
      if (held != 1)
        continue; // v repeated in a degenerate face: no link edge (as meshcheck)
      const int k = t[0] == v ? 0 : (t[1] == v ? 1 : 2);
      const VertexIndex a = t[(k + 1) % 3], b = t[(k + 2) % 3];
      links.emplace_back(a, b);
      nodes.push_back(a);
      nodes.push_back(b);
    }
    if (links.size() < 2)
      continue; // one link edge is one component
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    auto local = [&](VertexIndex x) {
      return static_cast<std::uint32_t>(std::lower_bound(nodes.begin(), nodes.end(), x)
                                        - nodes.begin());
    };
    sets.reset(nodes.size());
    for (const auto& l : links)
      sets.unite(local(l.first), local(l.second));
    r.nonmanifold_vertices += sets.countRoots() > 1;
  }
}

/** Boundary loops by meshcheck's walk: take the boundary half-edges in half-edge order;
 * from each unvisited one, walk on, at each end vertex taking the first unvisited
 * boundary half-edge leaving it (in half-edge order), until none is left; each walk is
 * one loop. A per-vertex cursor skips visited half-edges, so the walk is O(B) in total.
 */
void
countBoundaryLoops(const HalfEdges& he, std::size_t n_points,
                   const std::vector<std::uint8_t>& is_boundary, MeshReport& r)
{
  std::vector<std::uint32_t> bhe; // boundary half-edges, in half-edge order
  bhe.reserve(r.boundary_edges);
  for (std::size_t h = 0; h < is_boundary.size(); ++h)
    if (is_boundary[h])
      bhe.push_back(static_cast<std::uint32_t>(h));
  // Leaving each vertex: the boundary half-edges (as positions in bhe), in bhe order.
  std::vector<std::uint32_t> offset(n_points + 1, 0);
  for (std::uint32_t h : bhe)
    ++offset[he.from(h) + 1];
  for (std::size_t v = 0; v < n_points; ++v)
    offset[v + 1] += offset[v];
  std::vector<std::uint32_t> leaving(bhe.size());
  std::vector<std::uint32_t> cursor(offset.begin(), offset.end() - 1);
  for (std::uint32_t i = 0; i < bhe.size(); ++i)
    leaving[cursor[he.from(bhe[i])]++] = i;
  std::copy(offset.begin(), offset.end() - 1, cursor.begin());
  std::vector<std::uint8_t> visited(bhe.size(), 0);
  for (std::uint32_t start = 0; start < bhe.size(); ++start) {
    if (visited[start])
      continue;
    ++r.boundary_loops;
    std::uint32_t cur = start;
    for (;;) {
      visited[cur] = 1;
      const VertexIndex v = he.to(bhe[cur]);
      std::uint32_t& p = cursor[v];
      while (p < offset[v + 1] && visited[leaving[p]])
        ++p;
      if (p == offset[v + 1])
        break;
      cur = leaving[p];
    }
  }
}

bool
finite(const Eigen::Vector3f& p)
{
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

/** Quality statistics, area, mean edge and normal agreement: one pass over the faces. */
void
measureFaces(const std::vector<Eigen::Vector3f>& positions,
             const std::vector<Eigen::Vector3f>* normals, const Triangles& faces,
             MeshReport& r)
{
  const std::size_t m = faces.size();
  std::vector<double> rr(m, 0.0), mr(m, 0.0);
  const bool with_normals = normals && normals->size() == positions.size() && m > 0;
  if (normals && normals->size() != positions.size())
    PCL_WARN("[pcl_consensus::computeMeshReport] %zu normals for %zu points: normal "
             "agreement not computed.\n",
             normals->size(), positions.size());
  std::size_t agree = 0;
  double area = 0.0, edge_sum = 0.0;
  for (std::size_t f = 0; f < m; ++f) {
    const Triangle& t = faces[f];
    if (!finite(positions[t[0]]) || !finite(positions[t[1]]) || !finite(positions[t[2]]))
      continue; // quality 0, no area, never agrees (meshcheck gives NaN → 0 too)
    const Vec3 a = positions[t[0]].cast<double>();
    const Vec3 b = positions[t[1]].cast<double>();
    const Vec3 c = positions[t[2]].cast<double>();
    rr[f] = geometry::radiusRatio(a, b, c);
    mr[f] = geometry::meanRatio(a, b, c);
    area += geometry::triangleArea(a, b, c);
    edge_sum += (b - c).norm() + (c - a).norm() + (a - b).norm();
    if (with_normals) {
      const Vec3 n = (*normals)[t[0]].cast<double>() + (*normals)[t[1]].cast<double>()
                     + (*normals)[t[2]].cast<double>();
      agree += (b - a).cross(c - a).dot(n) > 0.0;
    }
  }
  r.radius_ratio = statsOf(rr);
  r.mean_ratio = statsOf(mr);
  r.area = area;
  r.mean_edge = m > 0 ? edge_sum / static_cast<double>(3 * m) : 0.0;
  r.has_normal_agreement = with_normals;
  r.faces_agree_with_normals
    = with_normals ? static_cast<double>(agree) / static_cast<double>(m) : 0.0;
}

bool
fail(MeshReport& report, const char* why)
{
  const std::size_t points = report.points, faces = report.faces;
  report = MeshReport();
  report.points = points;
  report.faces = faces;
  report.error = why;
  PCL_ERROR("[pcl_consensus::computeMeshReport] %s.\n", why);
  return false;
}

} // namespace

// ================================================================ report

double
MeshReport::totalSeconds() const
{
  double s = 0.0;
  for (const auto& stage : stage_seconds)
    s += stage.second;
  return s;
}

bool
computeMeshReport(const std::vector<Eigen::Vector3f>& positions,
                  const std::vector<Eigen::Vector3f>* normals, const Triangles& faces,
                  MeshReport& report, const MeshReportOptions& options)
{
  report = MeshReport();
  report.points = positions.size();
  report.faces = faces.size();
  // Half-edge ids are 32-bit and vertex ids are VertexIndex (32-bit).
  if (3 * faces.size() >= std::size_t(0xFFFFFFFFu)
      || positions.size() > std::size_t(0xFFFFFFFFu))
    return fail(report, "mesh too large for 32-bit indices");
  for (const Triangle& t : faces)
    if (t[0] >= positions.size() || t[1] >= positions.size() || t[2] >= positions.size())
      return fail(report, "face index out of range");
  try {
    countFaceClasses(faces, report);
    if (!faces.empty()) {
      const HalfEdges he{faces, faces.size()};
      countDirectedConflicts(he, report);
      std::vector<std::uint8_t> boundary;
      countEdges(he, report, boundary);
      countBoundaryLoops(he, positions.size(), boundary, report);
    }
    countVertices(faces, positions.size(), report);
    report.vertex_coverage
      = static_cast<double>(report.vertices_used)
        / static_cast<double>(std::max<std::size_t>(positions.size(), 1));
    report.raw_vertex_coverage = report.vertex_coverage;
    report.euler = static_cast<long long>(report.vertices_used)
                   - static_cast<long long>(report.edges)
                   + static_cast<long long>(report.faces);
    measureFaces(positions, normals, faces, report);
    if (options.compute_roughness && !faces.empty()) {
      // Reference: the given cloud, else the mesh's own points; normals that belong to
      // it.
      const std::vector<Eigen::Vector3f>& ref
        = options.roughness_positions ? *options.roughness_positions : positions;
      const std::vector<Eigen::Vector3f>* ref_normals = options.roughness_normals;
      if (!options.roughness_positions && !ref_normals && normals
          && normals->size() == positions.size())
        ref_normals = normals;
      RoughnessOptions ro;
      ro.max_faces = options.roughness_max_faces;
      ro.threads = options.threads;
      // Not measurable (fewer than 3 finite reference points, normals of another size):
      // left out quietly, a report is not the place for computeRoughness's errors.
      const std::size_t finite = static_cast<std::size_t>(std::count_if(
        ref.begin(), ref.end(), [](const Eigen::Vector3f& p) { return p.allFinite(); }));
      if (finite >= 3 && (!ref_normals || ref_normals->size() == ref.size()))
        report.roughness_computed
          = computeRoughness(positions, faces, ref, ref_normals, report.roughness, ro);
    }
    if (options.compute_intersections) {
      // Degenerate faces are skipped by the clash counter anyway (and already counted
      // here); leaving them out spares its warning about them.
      Triangles proper;
      if (report.degenerate_faces > 0) {
        proper.reserve(faces.size() - report.degenerate_faces);
        for (const Triangle& t : faces)
          if (!t.isDegenerate())
            proper.push_back(t);
      }
      report.faces_intersecting
        = countClashingFaces(positions, report.degenerate_faces > 0 ? proper : faces,
                             nullptr, options.fold_angle, 0.0, options.threads);
      report.faces_intersecting_computed = true;
    }
  } catch (...) { // bad_alloc: never throw across the API
    return fail(report, "out of memory");
  }
  report.peak_memory_bytes = peakMemoryBytes();
  return true;
}

namespace {

/** Reads float field \a name of every point of \a cloud (FLOAT32 or FLOAT64) into
 * component \a k of \a out (already sized). False when absent or of another type. */
bool
readField(const pcl::PCLPointCloud2& cloud, const char* name, int k,
          std::vector<Eigen::Vector3f>& out)
{
  const pcl::PCLPointField* field = nullptr;
  for (const pcl::PCLPointField& f : cloud.fields)
    if (f.name == name)
      field = &f;
  if (!field
      || (field->datatype != pcl::PCLPointField::FLOAT32
          && field->datatype != pcl::PCLPointField::FLOAT64))
    return false;
  const bool is_double = field->datatype == pcl::PCLPointField::FLOAT64;
  const std::size_t size = is_double ? 8 : 4;
  for (std::size_t row = 0, i = 0; row < cloud.height; ++row)
    for (std::size_t col = 0; col < cloud.width; ++col, ++i) {
      const std::size_t at
        = row * cloud.row_step + col * cloud.point_step + field->offset;
      if (at + size > cloud.data.size())
        return false;
      if (is_double) {
        double d;
        std::memcpy(&d, &cloud.data[at], 8);
        out[i][k] = static_cast<float>(d);
      } else
        std::memcpy(&out[i][k], &cloud.data[at], 4);
    }
  return true;
}

} // namespace

bool
computeMeshReport(const pcl::PolygonMesh& mesh, MeshReport& report,
                  const MeshReportOptions& options)
{
  std::vector<Eigen::Vector3f> positions, normals;
  Triangles triangles;
  try {
    const std::size_t n = std::size_t(mesh.cloud.width) * mesh.cloud.height;
    positions.resize(n);
    if (!readField(mesh.cloud, "x", 0, positions)
        || !readField(mesh.cloud, "y", 1, positions)
        || !readField(mesh.cloud, "z", 2, positions)) {
      report = MeshReport();
      return fail(report, "mesh cloud has no float x, y, z fields");
    }
    normals.resize(n);
    if (!readField(mesh.cloud, "normal_x", 0, normals)
        || !readField(mesh.cloud, "normal_y", 1, normals)
        || !readField(mesh.cloud, "normal_z", 2, normals))
      normals.clear();
    polygonsToTriangles(mesh.polygons, triangles);
  } catch (...) {
    report = MeshReport();
    return fail(report, "out of memory");
  }
  return computeMeshReport(positions, normals.empty() ? nullptr : &normals, triangles,
                           report, options);
}

std::size_t
peakMemoryBytes()
{
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f)
    return 0;
  char line[256];
  std::size_t bytes = 0;
  while (std::fgets(line, sizeof(line), f)) {
    unsigned long long kb = 0;
    if (std::sscanf(line, "VmHWM: %llu kB", &kb) == 1) {
      bytes = static_cast<std::size_t>(kb) * 1024;
      break;
    }
  }
  std::fclose(f);
  return bytes;
}

// ================================================================ JSON

namespace {

using detail::JsonWriter;

void
writeStats(JsonWriter& w, const char* key, const QualityStats& s)
{
  w.begin(key);
  w.field("mean", s.mean);
  w.field("median", s.median);
  w.field("std", s.stddev);
  w.field("below_0_1", s.below_0_1);
  w.end();
}

} // namespace

namespace detail {

void
writeMeshReportMembers(JsonWriter& w, const MeshReport& r)
{
  w.field("points", r.points);
  w.field("vertices_used", r.vertices_used);
  w.field("vertex_coverage", r.vertex_coverage);
  w.field("raw_vertex_coverage", r.raw_vertex_coverage);
  w.field("duplicate_points", r.duplicate_points);
  w.field("faces", r.faces);
  w.field("degenerate_faces", r.degenerate_faces);
  w.field("duplicate_faces", r.duplicate_faces);
  w.field("edges", r.edges);
  w.field("boundary_edges", r.boundary_edges);
  w.field("nonmanifold_edges", r.nonmanifold_edges);
  w.field("nonmanifold_vertices", r.nonmanifold_vertices);
  w.field("same_direction_halfedge_pairs", r.same_direction_halfedge_pairs);
  w.field("boundary_loops", r.boundary_loops);
  w.field("components", r.components);
  w.field("euler", r.euler);
  if (r.faces_intersecting_computed)
    w.field("faces_intersecting", r.faces_intersecting);
  else
    w.null("faces_intersecting");
  w.begin("quality");
  writeStats(w, "radius_ratio", r.radius_ratio);
  writeStats(w, "mean_ratio", r.mean_ratio);
  w.field("area", r.area);
  w.field("mean_edge", r.mean_edge);
  w.end();
  if (r.has_normal_agreement)
    w.field("faces_agree_with_normals", r.faces_agree_with_normals);
  else
    w.null("faces_agree_with_normals");
  if (r.roughness_computed) {
    w.begin("roughness");
    w.field("median_deg", r.roughness.median_deg);
    w.field("frac_over_45", r.roughness.frac_over_45);
    w.field("frac_over_90", r.roughness.frac_over_90);
    w.field("faces_measured", r.roughness.faces_measured);
    w.field("oriented", r.roughness.oriented);
    w.end();
  } else
    w.null("roughness");
  w.field("candidates", r.candidates);
  w.field("samples", r.samples);
  w.begin("stage_seconds");
  for (const auto& stage : r.stage_seconds)
    w.field(stage.first, stage.second);
  w.end();
  w.field("total_seconds", r.totalSeconds());
  w.field("peak_memory_bytes", r.peak_memory_bytes);
  w.field("points_moved", r.points_moved);
  if (!r.error.empty())
    w.field("error", r.error);
}

} // namespace detail

void
writeJson(std::ostream& out, const MeshReport& r, int indent)
{
  JsonWriter w(out, indent);
  w.begin();
  detail::writeMeshReportMembers(w, r);
  w.end();
  if (indent > 0)
    out << '\n';
}

std::string
toJson(const MeshReport& report, int indent)
{
  std::ostringstream s;
  writeJson(s, report, indent);
  return s.str();
}

bool
saveJson(const std::string& path, const MeshReport& report)
{
  std::string error;
  if (!writeFileAtomically(path, toJson(report), error)) {
    PCL_ERROR("[pcl_consensus::saveJson] %s.\n", error.c_str());
    return false;
  }
  return true;
}

std::string
summaryLine(const MeshReport& r)
{
  char buf[256];
  if (!r.error.empty()) {
    std::snprintf(buf, sizeof(buf), "points %zu, faces %zu, invalid mesh: %s", r.points,
                  r.faces, r.error.c_str());
    return buf;
  }
  char raw[96] = "";
  if (r.duplicate_points > 0)
    std::snprintf(raw, sizeof(raw), " (raw %.2f%%, %zu duplicate points)",
                  100.0 * r.raw_vertex_coverage, r.duplicate_points);
  std::snprintf(
    buf, sizeof(buf),
    "points %zu, faces %zu, coverage %.2f%%%s, non-manifold %zu (%zu edges, %zu "
    "vertices), %.2f s",
    r.points, r.faces, 100.0 * r.vertex_coverage, raw,
    r.nonmanifold_edges + r.nonmanifold_vertices, r.nonmanifold_edges,
    r.nonmanifold_vertices, r.totalSeconds());
  return buf;
}

} // namespace pcl_consensus

#ifndef PCL_NO_PRECOMPILE
#include "report/impl/mesh_report.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#define PCL_INSTANTIATE_computeMeshReport(T)                                             \
  template bool pcl_consensus::computeMeshReport<T>(                                     \
    const pcl::PointCloud<T>&, const std::vector<pcl::Vertices>&,                        \
    pcl_consensus::MeshReport&, const pcl_consensus::MeshReportOptions&);
PCL_INSTANTIATE(computeMeshReport, (pcl::PointXYZ)(pcl::PointNormal)(
                                     pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
#endif
