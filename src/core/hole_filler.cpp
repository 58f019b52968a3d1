/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * HoleFiller: boundary loops closed by triangulated, refined and faired patches
 * (Liepa 2003). docs/hole-filling.md describes the method and the loop rule.
 */
#include "core/geometry.h"
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/hole_filler.h>

#include "core/hole_boundary.h"
#include "core/hole_patch.h"
#include "core/hole_triangulation.h"

#include <pcl/PCLPointField.h>
#include <pcl/console/print.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>

namespace pcl_consensus {

// Named, so that a unity build's other anonymous helpers cannot collide.
namespace hole_fill {
namespace {

using Vec = Eigen::Vector3d;
using hole::edgeKey;
using hole::kNone;
using hole::MeshIndex;
} // namespace
/** The reason of a loop whose every patch clashes (fill() widens such holes). */
const char* const kClashReason = "patch would intersect the mesh";
/** The reason of a loop of a small open fragment (watertight: removed). */
const char* const kDebrisReason = "open fragment (removed)";
namespace {

/** Everything fill() shares between loops. */
struct FillContext
{
  const HoleFillingOptions& options;
  std::vector<Eigen::Vector3f>& positions;
  Triangles& faces;
  MeshIndex index;
  std::vector<double> scale;      ///< per input vertex: mean length of its edges
  TriangleBoxGrid grid;           ///< boxes of faces (input and accepted patches)
  bool use_grid = false;          ///< many loops: grid holds the faces near all of them
  std::vector<TriangleBox> boxes; ///< without the grid: every face's box
  TriangleBoxGrid near;           ///< without the grid: the faces near one patch
  std::vector<std::uint32_t> found;

  /** Whether the patch faces clash with the mesh (grid) or with each other; the new
   * positions must already be appended to positions. */
  bool clashes(const std::vector<Triangle>& patch, std::vector<char>* marks = nullptr)
  {
    if (marks)
      marks->assign(patch.size(), 0);
    bool any = false;
    // Few loops: the faces whose box meets the patch's, by one scan of the boxes,
    // into a small grid (cheaper than a grid of the whole mesh). Many: the grid.
    TriangleBoxGrid* mesh_grid = &grid;
    if (!use_grid) {
      TriangleBox all = TriangleBox::of(patch[0], positions);
      for (const Triangle& t : patch) {
        const TriangleBox b = TriangleBox::of(t, positions);
        for (int c = 0; c < 3; ++c) {
          all.min[c] = std::min(all.min[c], b.min[c]);
          all.max[c] = std::max(all.max[c], b.max[c]);
        }
      }
      const float margin = 1e-3f * all.extent();
      near.reset(grid.getCellSize(), positions[patch[0].v[0]].cast<double>());
      for (std::uint32_t f = 0; f < boxes.size(); ++f) {
        const TriangleBox& b = boxes[f];
        if (b.max[0] + margin >= all.min[0] && b.min[0] - margin <= all.max[0]
            && b.max[1] + margin >= all.min[1] && b.min[1] - margin <= all.max[1]
            && b.max[2] + margin >= all.min[2] && b.min[2] - margin <= all.max[2])
          near.insert(f, b);
      }
      mesh_grid = &near;
    }
    TriangleBoxGrid local;
    local.reset(grid.getCellSize(), positions[patch[0].v[0]].cast<double>());
    for (std::uint32_t i = 0; i < patch.size(); ++i) {
      const TriangleBox box = TriangleBox::of(patch[i], positions);
      mesh_grid->query(box, found);
      for (const std::uint32_t f : found)
        if (geometry::trianglesClash(patch[i], faces[f], positions)) {
          if (!marks)
            return true;
          (*marks)[i] = 1;
          any = true;
        }
      local.query(box, found);
      for (const std::uint32_t j : found)
        if (geometry::trianglesClash(patch[i], patch[j], positions)) {
          if (!marks)
            return true;
          (*marks)[i] = (*marks)[j] = 1;
          any = true;
        }
      local.insert(i, box);
    }
    return any;
  }

  /** Closes one loop, or says why not. */
  void close(const BoundaryLoop& loop, HoleRecord& record)
  {
    const std::vector<std::uint32_t>& lv = loop.vertices;
    const std::size_t k = lv.size();
    std::vector<Vec> p(k), outer(k);
    for (std::size_t i = 0; i < k; ++i) {
      p[i] = positions[lv[i]].cast<double>();
      // The mesh face beyond edge i → i+1 holds it reversed.
      const std::uint32_t f = index.faceOf(lv[(i + 1) % k], lv[i]);
      outer[i] = f == kNone ? Vec::Zero()
                            : geometry::triangleNormal(positions[faces[f].v[0]],
                                                       positions[faces[f].v[1]],
                                                       positions[faces[f].v[2]]);
    }
    std::vector<hole::LocalTriangle> local;
    const std::size_t bad = hole::triangulateLoop(
      p, outer, [&](int i, int j) { return index.hasEdge(lv[i], lv[j]); },
      options.max_dp_edges, local);
    if (bad > 0 || local.size() + 2 != k) {
      record.reason = "no triangulation avoiding the mesh's edges";
      return;
    }
    const hole::PatchShaper shaper{options, positions, faces, index, scale};
    hole::Patch patch;
    patch.base = static_cast<std::uint32_t>(positions.size());
    patch.loop = lv;
    std::sort(patch.loop.begin(), patch.loop.end());
    for (const auto& t : local)
      patch.addFace(Triangle(lv[t[0]], lv[t[1]], lv[t[2]]));
    const std::vector<Triangle> coarse = patch.faces;
    std::vector<Vec> flat;
    std::vector<Triangle> flat_faces;
    if (options.refine) {
      shaper.refine(patch);
      flat = patch.added;
      flat_faces = patch.faces;
    }
    bool faired = options.fair && options.refine && shaper.fair(patch);
    // A faired patch that clashes (at a notch of the loop the smooth solution can cross
    // the mesh's wedge): the new vertices of the clashing faces and their neighbours go
    // back to their flat positions and stay there while the rest is faired again, at
    // most three times.
    std::vector<char> marks, pinned(patch.added.size(), 0);
    for (int retry = 0; faired && retry < 3; ++retry) {
      positions.resize(patch.base);
      for (const Vec& v : patch.added)
        positions.push_back(v.cast<float>());
      if (!clashes(patch.faces, &marks))
        break;
      std::vector<char> near_clash(patch.added.size(), 0);
      for (std::size_t f = 0; f < patch.faces.size(); ++f)
        if (marks[f])
          for (const std::uint32_t v : patch.faces[f].v)
            if (v >= patch.base)
              near_clash[v - patch.base] = 1;
      for (const Triangle& t : patch.faces) // one ring more
        if ((t.v[0] >= patch.base && near_clash[t.v[0] - patch.base] == 1)
            || (t.v[1] >= patch.base && near_clash[t.v[1] - patch.base] == 1)
            || (t.v[2] >= patch.base && near_clash[t.v[2] - patch.base] == 1))
          for (const std::uint32_t v : t.v)
            if (v >= patch.base && !near_clash[v - patch.base])
              near_clash[v - patch.base] = 2;
      for (std::size_t i = 0; i < pinned.size(); ++i)
        if (near_clash[i] && !pinned[i]) {
          pinned[i] = 1;
          patch.added[i] = flat[i];
        }
      faired = shaper.fair(patch, &pinned);
    }
    // Try the faired patch, then the flat refined one, then the coarse triangulation.
    for (int attempt = faired ? 0 : 1; attempt < 3; ++attempt) {
      const std::vector<Triangle>& tris = attempt == 0   ? patch.faces
                                          : attempt == 1 ? flat_faces
                                                         : coarse;
      const std::vector<Vec>& added = attempt == 0 ? patch.added : flat;
      if (attempt == 2)
        positions.resize(patch.base);
      else {
        positions.resize(patch.base);
        for (const Vec& v : added)
          positions.push_back(v.cast<float>());
      }
      if (attempt < 2 && !options.refine)
        continue;
      if (clashes(tris))
        continue;
      for (const Triangle& t : tris) {
        const auto id = static_cast<std::uint32_t>(faces.size());
        faces.push_back(t);
        boxes.push_back(TriangleBox::of(t, positions));
        if (use_grid)
          grid.insert(id, boxes.back());
        for (int i = 0; i < 3; ++i)
          index.added.insert(edgeKey(t.v[i], t.v[(i + 1) % 3]));
        record.patch_area += geometry::triangleArea(positions[t.v[0]], positions[t.v[1]],
                                                    positions[t.v[2]]);
      }
      record.closed = true;
      record.patch_faces = tris.size();
      record.added_vertices = positions.size() - patch.base;
      return;
    }
    positions.resize(patch.base);
    record.reason = kClashReason;
  }
};

} // namespace
} // namespace hole_fill

std::vector<BoundaryLoop>
HoleFiller::findBoundaryLoops(const std::vector<Eigen::Vector3f>& positions,
                              const Triangles& faces,
                              std::vector<std::uint32_t>* components)
{
  for (const Triangle& t : faces)
    for (int i = 0; i < 3; ++i)
      if (t.v[i] >= positions.size()) {
        PCL_ERROR("[pcl_consensus::HoleFiller::findBoundaryLoops] face index %u out of "
                  "range (%zu positions)\n",
                  t.v[i], positions.size());
        return {};
      }
  hole::MeshIndex index;
  index.build(positions.size(), faces);
  std::vector<std::uint32_t> comp = hole::faceComponents(faces, index);
  std::vector<BoundaryLoop> loops = hole::loopsOf(positions, index, comp);
  if (components)
    *components = std::move(comp);
  return loops;
}

bool
HoleFiller::isClosedSurface(const std::vector<BoundaryLoop>& loops,
                            std::uint32_t component, double area) const
{
  if (options_.single_view || !(area > 0.0))
    return false;
  const BoundaryLoop* widest = nullptr;
  for (const BoundaryLoop& l : loops)
    if (l.component == component && (!widest || l.vector_area > widest->vector_area))
      widest = &l;
  if (!widest)
    return true; // already closed
  return widest->vector_area <= options_.closed_area_ratio * area
         && widest->length <= options_.closed_length_ratio * std::sqrt(area);
}

bool
HoleFiller::fill(std::vector<Eigen::Vector3f>& positions, Triangles& faces,
                 HoleFillingReport& report, std::vector<Eigen::Vector3f>* normals) const
{
  const std::size_t n = positions.size(), input_faces = faces.size();
  report = HoleFillingReport();
  report.first_patch_face = input_faces;
  std::vector<char> patch(faces.size(), 0);
  std::vector<HoleRecord> closed;
  HoleFillingReport round;
  std::vector<BoundaryLoop> loops;
  for (std::size_t r = 0;; ++r) {
    if (!fillRound(positions, faces, round, loops))
      return false; // only the first round can fail (bad input), before any change
    patch.resize(faces.size(), 1);
    for (const HoleRecord& rec : round.loops)
      if (rec.closed)
        closed.push_back(rec);
    // Widening serves --watertight only: a widened hole may outgrow max_hole_edges.
    if (r >= options_.widen_rounds || !options_.watertight)
      break;
    // Loops whose every patch crosses the mesh (a fold or flap at the hole's rim): the
    // faces around them go, and the wider hole is tried again.
    std::vector<char> on_loop;
    for (std::size_t l = 0; l < loops.size(); ++l) {
      if (round.loops[l].reason != hole_fill::kClashReason
          && round.loops[l].reason != hole_fill::kDebrisReason)
        continue;
      on_loop.resize(positions.size(), 0);
      for (const std::uint32_t v : loops[l].vertices)
        on_loop[v] = 1;
    }
    if (on_loop.empty())
      break;
    std::size_t kept = 0;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      const Triangle& t = faces[f];
      if (on_loop[t.v[0]] || on_loop[t.v[1]] || on_loop[t.v[2]]) {
        ++report.removed_faces;
        continue;
      }
      faces[kept] = t;
      patch[kept++] = patch[f];
    }
    faces.resize(kept);
    patch.resize(kept);
  }
  // The input's faces first (in order), then the patches'.
  Triangles ordered;
  ordered.reserve(faces.size());
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t f = 0; f < faces.size(); ++f)
      if (patch[f] == pass)
        ordered.push_back(faces[f]);
  report.first_patch_face
    = faces.size()
      - static_cast<std::size_t>(std::count(patch.begin(), patch.end(), char{1}));
  faces.swap(ordered);
  report.loops = std::move(closed);
  for (const HoleRecord& rec : round.loops)
    if (!rec.closed)
      report.loops.push_back(rec);
  report.holes_closed = report.loops.size() - round.holes_left;
  report.holes_left = round.holes_left;
  report.added_vertices = positions.size() - n;
  report.patch_faces = faces.size() - report.first_patch_face;
  for (std::size_t f = report.first_patch_face; f < faces.size(); ++f)
    report.patch_area += geometry::triangleArea(
      positions[faces[f].v[0]], positions[faces[f].v[1]], positions[faces[f].v[2]]);
  if (normals && normals->size() == n) {
    std::vector<Eigen::Vector3d> sum(positions.size() - n, Eigen::Vector3d::Zero());
    for (std::size_t f = report.first_patch_face; f < faces.size(); ++f) {
      const Triangle& t = faces[f];
      const Eigen::Vector3d a = geometry::triangleAreaVector(
        positions[t.v[0]].cast<double>(), positions[t.v[1]].cast<double>(),
        positions[t.v[2]].cast<double>());
      for (int i = 0; i < 3; ++i)
        if (t.v[i] >= n)
          sum[t.v[i] - n] += a;
    }
    for (const Eigen::Vector3d& s : sum)
      normals->push_back(s.normalized().cast<float>());
  }
  return true;
}

bool
HoleFiller::fillRound(std::vector<Eigen::Vector3f>& positions, Triangles& faces,
                      HoleFillingReport& report,
                      std::vector<BoundaryLoop>& loops_out) const
{
  report = HoleFillingReport();
  report.first_patch_face = faces.size();
  if (positions.size() >= hole_fill::kNone - 1) {
    PCL_ERROR("[pcl_consensus::HoleFiller::fill] too many vertices (%zu)\n",
              positions.size());
    return false;
  }
  try {
    for (const Triangle& t : faces)
      for (int i = 0; i < 3; ++i)
        if (t.v[i] >= positions.size()) {
          PCL_ERROR("[pcl_consensus::HoleFiller::fill] face index %u out of range (%zu "
                    "positions)\n",
                    t.v[i], positions.size());
          return false;
        }
    const std::size_t n = positions.size();
    hole_fill::FillContext ctx{options_, positions, faces, {}, {}, {}, false, {}, {}, {}};
    ctx.index.build(n, faces);
    // Components matter only to the watertight rule.
    std::vector<std::uint32_t> comp = options_.watertight
                                        ? hole::faceComponents(faces, ctx.index)
                                        : std::vector<std::uint32_t>(faces.size(), 0);
    loops_out = hole::loopsOf(positions, ctx.index, comp);
    const std::vector<BoundaryLoop>& loops = loops_out;
    if (loops.empty())
      return true;
    // Scale of each loop vertex (Liepa's σ): the mean length of its edges.
    ctx.scale.assign(n, 0.0);
    double total_edge = 0.0;
    std::size_t edge_count = 0;
    for (const BoundaryLoop& loop : loops)
      for (const std::uint32_t v : loop.vertices) {
        double sum = 0.0;
        std::size_t count = 0;
        for (std::uint32_t i = ctx.index.offsets[v]; i < ctx.index.offsets[v + 1]; ++i) {
          const Triangle& t = faces[ctx.index.vertex_faces[i]];
          for (int j = 0; j < 3; ++j)
            if (t.v[j] != v) {
              sum += (positions[t.v[j]] - positions[v]).norm();
              ++count;
            }
        }
        ctx.scale[v] = count > 0 ? sum / count : 0.0;
        total_edge += sum;
        edge_count += count;
      }
    const double mean_edge = total_edge / std::max<std::size_t>(1, edge_count);
    std::vector<double> comp_area;
    if (options_.watertight)
      for (std::size_t f = 0; f < faces.size(); ++f) {
        const Triangle& t = faces[f];
        if (comp[f] >= comp_area.size())
          comp_area.resize(comp[f] + 1, 0.0);
        comp_area[comp[f]] += geometry::triangleArea(positions[t.v[0]], positions[t.v[1]],
                                                     positions[t.v[2]]);
      }
    std::vector<char> closed_comp(comp_area.size(), 0);
    if (options_.watertight)
      for (std::uint32_t c = 0; c < comp_area.size(); ++c)
        closed_comp[c] = isClosedSurface(loops, c, comp_area[c]) ? 1 : 0;
    // Fragments are measured against the largest component meant to be closed: without
    // one (a depth frame, a terrain) nothing is a fragment.
    double largest_closed = 0.0;
    for (std::size_t c = 0; c < comp_area.size(); ++c)
      if (closed_comp[c])
        largest_closed = std::max(largest_closed, comp_area[c]);
    const double debris_area = options_.debris_area_ratio * largest_closed;
    // The loops to close, and the reason of the others.
    report.loops.resize(loops.size());
    std::vector<std::size_t> chosen;
    for (std::size_t l = 0; l < loops.size(); ++l) {
      HoleRecord& rec = report.loops[l];
      rec.edges = loops[l].vertices.size();
      rec.length = loops[l].length;
      const bool by_size = rec.edges <= options_.max_hole_edges;
      const bool by_rule = options_.watertight && closed_comp[loops[l].component];
      const bool debris = options_.watertight && !closed_comp[loops[l].component]
                          && comp_area[loops[l].component] < debris_area;
      if (!by_size && debris)
        rec.reason = hole_fill::kDebrisReason;
      else if (!by_size && !by_rule)
        rec.reason = options_.watertight           ? "border of an open surface"
                     : options_.max_hole_edges > 0 ? "more edges than the limit"
                                                   : "not selected";
      else if (rec.edges > options_.max_loop_edges)
        rec.reason = "too long";
      else
        chosen.push_back(l);
    }
    // Clash candidates: with few loops, every face's box (each patch scans them); with
    // many, a grid of the faces near the chosen loops: each loop's box grown by its own
    // extent (a faired patch bulges at most about that far) and two edges.
    ctx.grid.reset(mean_edge > 0.0 ? 2.0 * mean_edge : 1.0,
                   positions[faces[0].v[0]].cast<double>());
    ctx.use_grid = chosen.size() > 32;
    if (!ctx.use_grid && !chosen.empty()) {
      ctx.boxes.resize(faces.size());
      for (std::size_t f = 0; f < faces.size(); ++f)
        ctx.boxes[f] = TriangleBox::of(faces[f], positions);
    }
    std::vector<TriangleBox> near;
    for (const std::size_t l : chosen) {
      if (!ctx.use_grid)
        break;
      TriangleBox b;
      for (int c = 0; c < 3; ++c) {
        b.min[c] = std::numeric_limits<float>::max();
        b.max[c] = -b.min[c];
      }
      for (const std::uint32_t v : loops[l].vertices)
        for (int c = 0; c < 3; ++c) {
          b.min[c] = std::min(b.min[c], positions[v][c]);
          b.max[c] = std::max(b.max[c], positions[v][c]);
        }
      const float grow = b.extent() + static_cast<float>(2.0 * mean_edge);
      for (int c = 0; c < 3; ++c) {
        b.min[c] -= grow;
        b.max[c] += grow;
      }
      near.push_back(b);
    }
    for (std::uint32_t f = 0; f < faces.size() && ctx.use_grid; ++f) {
      const TriangleBox box = TriangleBox::of(faces[f], positions);
      bool inside = near.size() > 256;
      for (std::size_t i = 0; i < near.size() && !inside; ++i) {
        const TriangleBox& b = near[i];
        inside = box.max[0] >= b.min[0] && box.min[0] <= b.max[0]
                 && box.max[1] >= b.min[1] && box.min[1] <= b.max[1]
                 && box.max[2] >= b.min[2] && box.min[2] <= b.max[2];
      }
      if (inside)
        ctx.grid.insert(f, box);
    }
    for (const std::size_t l : chosen)
      ctx.close(loops[l], report.loops[l]);
    for (const HoleRecord& rec : report.loops) {
      if (rec.closed) {
        ++report.holes_closed;
        report.added_vertices += rec.added_vertices;
        report.patch_faces += rec.patch_faces;
        report.patch_area += rec.patch_area;
      } else
        ++report.holes_left;
    }
    return true;
  } catch (const std::bad_alloc&) {
    PCL_ERROR("[pcl_consensus::HoleFiller::fill] out of memory\n");
    return false;
  }
}

bool
HoleFiller::fill(pcl::PolygonMesh& mesh, HoleFillingReport& report) const
{
  pcl::PCLPointCloud2& cloud = mesh.cloud;
  int offset[6] = {-1, -1, -1, -1, -1, -1};
  const char* names[6] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (const pcl::PCLPointField& field : cloud.fields)
    for (int i = 0; i < 6; ++i)
      if (field.name == names[i] && field.datatype == pcl::PCLPointField::FLOAT32)
        offset[i] = static_cast<int>(field.offset);
  if (offset[0] < 0 || offset[1] < 0 || offset[2] < 0) {
    PCL_ERROR("[pcl_consensus::HoleFiller::fill] the mesh's cloud has no FLOAT32 x, y, z "
              "fields\n");
    return false;
  }
  const bool has_normals = offset[3] >= 0 && offset[4] >= 0 && offset[5] >= 0;
  const std::size_t n = std::size_t{cloud.width} * cloud.height;
  if (cloud.data.size() < n * cloud.point_step) {
    PCL_ERROR("[pcl_consensus::HoleFiller::fill] the mesh's cloud data is too short\n");
    return false;
  }
  const auto get = [&cloud](std::size_t i, int off) {
    float v;
    std::memcpy(&v, &cloud.data[i * cloud.point_step + off], sizeof v);
    return v;
  };
  std::vector<Eigen::Vector3f> positions(n), normals(n);
  for (std::size_t i = 0; i < n; ++i) {
    positions[i] = {get(i, offset[0]), get(i, offset[1]), get(i, offset[2])};
    if (has_normals)
      normals[i] = {get(i, offset[3]), get(i, offset[4]), get(i, offset[5])};
  }
  Triangles faces;
  for (const pcl::Vertices& poly : mesh.polygons)
    for (std::size_t i = 1; i + 1 < poly.vertices.size(); ++i)
      faces.emplace_back(poly.vertices[0], poly.vertices[i], poly.vertices[i + 1]);
  if (!fill(positions, faces, report, &normals))
    return false;
  cloud.data.resize(positions.size() * cloud.point_step, 0);
  for (std::size_t i = n; i < positions.size(); ++i)
    for (int c = 0; c < 6; ++c) {
      if (offset[c] < 0 || (c >= 3 && !has_normals))
        continue;
      const float v = c < 3 ? positions[i][c] : normals[i][c - 3];
      std::memcpy(&cloud.data[i * cloud.point_step + offset[c]], &v, sizeof v);
    }
  cloud.width = static_cast<std::uint32_t>(positions.size());
  cloud.height = 1;
  cloud.row_step = cloud.point_step * cloud.width;
  mesh.polygons.resize(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    mesh.polygons[f].vertices.assign(faces[f].v.begin(), faces[f].v.end());
  return true;
}

} // namespace pcl_consensus
