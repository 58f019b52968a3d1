/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Boundary loops and components of an index mesh (HoleFiller).
 */
#include "core/hole_boundary.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <unordered_map>

namespace pcl_consensus {
namespace hole {

namespace {

using Vec = Eigen::Vector3d;

std::uint32_t
findRoot(std::vector<std::uint32_t>& parent, std::uint32_t x)
{
  while (parent[x] != x)
    x = parent[x] = parent[parent[x]];
  return x;
}

} // namespace

std::vector<std::uint32_t>
faceComponents(const Triangles& faces, const MeshIndex& index)
{
  std::vector<std::uint32_t> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0u);
  for (std::uint32_t f = 0; f < faces.size(); ++f)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = faces[f].v[e], b = faces[f].v[(e + 1) % 3];
      for (std::uint32_t i = index.offsets[a]; i < index.offsets[a + 1]; ++i) {
        const std::uint32_t g = index.vertex_faces[i];
        if (g != f && faces[g].contains(b))
          parent[findRoot(parent, g)] = findRoot(parent, f);
      }
    }
  std::vector<std::uint32_t> id(faces.size(), kNone), comp(faces.size());
  std::uint32_t next = 0;
  for (std::uint32_t f = 0; f < faces.size(); ++f) {
    const std::uint32_t r = findRoot(parent, f);
    if (id[r] == kNone)
      id[r] = next++;
    comp[f] = id[r];
  }
  return comp;
}

std::vector<BoundaryLoop>
loopsOf(const std::vector<Eigen::Vector3f>& positions, const MeshIndex& index,
        const std::vector<std::uint32_t>& comp)
{
  // Patch edges (b → a) of the boundary half-edges (a → b), sorted by their origin.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out; // (from, to)
  // Vertex by vertex (each face read three times in all): a → b is a boundary
  // half-edge when b follows a in exactly one face around a and precedes it in none.
  const Triangles& faces = *index.faces;
  std::vector<std::uint32_t> next, prev;
  for (std::uint32_t a = 0; a + 1 < index.offsets.size(); ++a) {
    next.clear();
    prev.clear();
    for (std::uint32_t i = index.offsets[a]; i < index.offsets[a + 1]; ++i) {
      const Triangle& t = faces[index.vertex_faces[i]];
      for (int j = 0; j < 3; ++j)
        if (t.v[j] == a) {
          next.push_back(t.v[(j + 1) % 3]);
          prev.push_back(t.v[(j + 2) % 3]);
          break;
        }
    }
    for (const std::uint32_t b : next)
      if (b != a && std::count(next.begin(), next.end(), b) == 1
          && std::find(prev.begin(), prev.end(), b) == prev.end())
        out.emplace_back(b, a);
  }
  std::sort(out.begin(), out.end());
  std::vector<char> used(out.size(), 0);
  std::unordered_map<std::uint32_t, std::size_t> first; // vertex → first out edge
  for (std::size_t i = out.size(); i-- > 0;)
    first[out[i].first] = i;
  const auto take = [&](std::uint32_t v) -> std::uint32_t {
    const auto it = first.find(v);
    if (it == first.end())
      return kNone;
    for (std::size_t i = it->second; i < out.size() && out[i].first == v; ++i)
      if (!used[i]) {
        used[i] = 1;
        return out[i].second;
      }
    return kNone;
  };
  std::vector<BoundaryLoop> loops;
  std::vector<std::uint32_t> path;
  std::unordered_map<std::uint32_t, std::size_t> on_path;
  const auto emit = [&](std::size_t from) {
    BoundaryLoop loop;
    loop.vertices.assign(path.begin() + static_cast<std::ptrdiff_t>(from), path.end());
    const std::size_t k = loop.vertices.size();
    const Vec o = positions[loop.vertices[0]].cast<double>();
    Vec area = Vec::Zero();
    for (std::size_t i = 0; i < k; ++i) {
      const Vec a = positions[loop.vertices[i]].cast<double>();
      const Vec b = positions[loop.vertices[(i + 1) % k]].cast<double>();
      loop.length += (b - a).norm();
      area += (a - o).cross(b - o);
    }
    loop.vector_area = 0.5 * area.norm();
    const std::uint32_t f = index.faceOf(loop.vertices[1], loop.vertices[0]);
    loop.component = f == kNone ? 0 : comp[f];
    loops.push_back(std::move(loop));
  };
  for (std::size_t s = 0; s < out.size(); ++s) {
    if (used[s])
      continue;
    used[s] = 1;
    path.assign(1, out[s].first);
    on_path.clear();
    on_path[out[s].first] = 0;
    std::uint32_t cur = out[s].second;
    while (cur != kNone) {
      const auto hit = on_path.find(cur);
      if (hit != on_path.end()) { // a cycle closes at cur: cut it out
        const std::size_t from = hit->second;
        if (path.size() - from >= 3)
          emit(from);
        for (std::size_t i = from + 1; i < path.size(); ++i)
          on_path.erase(path[i]);
        path.resize(from + 1);
      } else {
        on_path[cur] = path.size();
        path.push_back(cur);
      }
      cur = take(path.back());
    }
  }
  return loops;
}

} // namespace hole
} // namespace pcl_consensus
