/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "tiling/seam_zipper.h"
#include "core/geometry.h"
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/manifold_builder.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <utility>

namespace pcl_consensus {

namespace {

using Edge = std::pair<VertexIndex, VertexIndex>;

/** A proposed zipping triangle and its cost (longest edge); sorted cheapest first. */
struct Candidate
{
  double cost;
  Triangle t; // canonical
  bool operator<(const Candidate& o) const
  {
    return cost != o.cost ? cost < o.cost : t < o.t;
  }
};

class Zipper
{
public:
  Zipper(const std::vector<Eigen::Vector3f>& positions,
         const std::vector<Eigen::Vector3f>& normals,
         const std::vector<std::uint32_t>& region_of,
         const std::vector<std::uint8_t>& seam, const Triangles& mesh,
         const SeamZipOptions& o, const std::vector<std::uint8_t>& covered) :
    pos_(positions),
    nrm_(normals), region_(region_of), seam_(seam), covered_(covered), o_(o),
    clash_(positions)
  {
    // Only faces touching the seam can decide whether a seam triangle fits: the builder
    // holds just those, over their vertices renumbered densely (its 64 bytes per vertex
    // would otherwise be paid for the whole cloud).
    local_.assign(positions.size(), kNone);
    Triangles near;
    for (const Triangle& t : mesh)
      if (seam_[t.v[0]] || seam_[t.v[1]] || seam_[t.v[2]]) {
        near.push_back(t);
        for (const VertexIndex v : t.v)
          if (local_[v] == kNone) {
            local_[v] = static_cast<VertexIndex>(global_.size());
            global_.push_back(v);
          }
      }
    builder_.reset(global_.size());
    clash_.setCellSize(2.0 * o.max_edge);
    clash_.reset({});
    for (const Triangle& t : near) {
      builder_.addConstraint(toLocal(t));
      clash_.insert(t);
    }
  }

  Triangles run()
  {
    for (int pass = 0; pass < o_.passes; ++pass)
      if (!zipPass())
        break;
    return added_;
  }

private:
  /** One round over the current seam boundary; false when nothing was added. */
  static constexpr VertexIndex kNone = std::numeric_limits<VertexIndex>::max();

  Triangle toLocal(const Triangle& t) const
  {
    return {local_[t.v[0]], local_[t.v[1]], local_[t.v[2]]};
  }

  /** The seam boundary: directed edges a->b of the builder's faces without a twin, both
   * ends on the seam, in cloud indices; sorted. O(T) over the faces near the seam. */
  std::vector<Edge> seamBoundary() const
  {
    std::vector<Edge> out;
    for (const Triangle& t : builder_.getTriangles())
      for (int k = 0; k < 3; ++k) {
        const VertexIndex x = t.v[k], y = t.v[(k + 1) % 3];
        if (seam_[global_[x]] && seam_[global_[y]] && !builder_.hasDirectedEdge(y, x))
          out.emplace_back(global_[x], global_[y]);
      }
    std::sort(out.begin(), out.end());
    return out;
  }

  bool zipPass()
  {
    boundary_ = seamBoundary();
    incoming_.assign(boundary_.begin(), boundary_.end());
    for (Edge& e : incoming_)
      std::swap(e.first, e.second); // (to, from), sorted by the edge's end
    std::sort(incoming_.begin(), incoming_.end());
    // Boundary vertices by grid cell (cell = max_edge, so neighbours are in 27 cells).
    std::unordered_map<std::int64_t, std::vector<VertexIndex>> grid;
    for (std::size_t i = 0; i < boundary_.size(); ++i)
      if (i == 0 || boundary_[i].first != boundary_[i - 1].first)
        grid[geometry::gridCellKey(pos_[boundary_[i].first], o_.max_edge, 0, 0, 0)]
          .push_back(boundary_[i].first);
    std::vector<Candidate> cands;
    const double max2 = o_.max_edge * o_.max_edge;
    for (const Edge& e : boundary_) {
      const Eigen::Vector3f mid = 0.5f * (pos_[e.first] + pos_[e.second]);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it
              = grid.find(geometry::gridCellKey(mid, o_.max_edge, dx, dy, dz));
            if (it == grid.end())
              continue;
            for (const VertexIndex c : it->second) {
              if (c == e.first || c == e.second)
                continue;
              const double la = (pos_[c] - pos_[e.first]).squaredNorm();
              const double lb = (pos_[c] - pos_[e.second]).squaredNorm();
              if (la > max2 || lb > max2)
                continue;
              const Triangle t(e.second, e.first, c); // holds b->a: the twin
              if (oneRegion(t) || !agreesWithNormals(t))
                continue;
              const double ab = (pos_[e.first] - pos_[e.second]).squaredNorm();
              cands.push_back({std::sqrt(std::max({la, lb, ab})), t.canonical()});
            }
          }
    }
    std::sort(cands.begin(), cands.end());
    cands.erase(
      std::unique(cands.begin(), cands.end(),
                  [](const Candidate& x, const Candidate& y) { return x.t == y.t; }),
      cands.end());
    const std::size_t before = added_.size();
    for (const Candidate& cand : cands)
      tryAdd(cand.t);
    return added_.size() > before;
  }

  /** All in one region, and not a hole the cutting made (three covered vertices). */
  bool oneRegion(const Triangle& t) const
  {
    if (!covered_.empty() && covered_[t.v[0]] && covered_[t.v[1]] && covered_[t.v[2]])
      return false;
    return region_[t.v[0]] == region_[t.v[1]] && region_[t.v[1]] == region_[t.v[2]];
  }

  /** The face normal points the way of the vertex normals (true without normals). */
  bool agreesWithNormals(const Triangle& t) const
  {
    const Eigen::Vector3f n
      = (pos_[t.v[1]] - pos_[t.v[0]]).cross(pos_[t.v[2]] - pos_[t.v[0]]);
    if (!(n.squaredNorm() > 0.f))
      return false; // degenerate
    if (nrm_.empty())
      return true;
    const Eigen::Vector3f s = nrm_[t.v[0]] + nrm_[t.v[1]] + nrm_[t.v[2]];
    return !s.allFinite() || n.dot(s) > 0.f;
  }

  void tryAdd(const Triangle& t)
  {
    const Classification cl = builder_.classify(toLocal(t));
    if (cl.status == AddStatus::Addable) {
      if (clash_.accept(&t, 1)) {
        builder_.add(toLocal(t));
        clash_.insert(t);
        added_.push_back(t);
      }
      return;
    }
    if (cl.status != AddStatus::NotYet || cl.fan_failures != 1)
      return;
    // The first triangle joining two sheets gives its far vertex c a second fan; the
    // quad it forms with a triangle over one of c's boundary edges does not.
    const VertexIndex c = global_[cl.fan_failure_vertex];
    int k = 0;
    while (t.v[k] != c)
      ++k;
    const VertexIndex a = t.v[(k + 1) % 3], b = t.v[(k + 2) % 3]; // t = (c, a, b)
    Triangle partners[4];
    int n = 0;
    // t = (c, a, b) holds c->a and b->c. Over c's outgoing boundary edge c->d the
    // partner (d, c, b) holds d->c and c->b; over its incoming e->c, (c, e, a) holds c->e
    // and a->c: either joins c's fan to t's.
    for (auto it = std::lower_bound(boundary_.begin(), boundary_.end(), Edge(c, 0));
         it != boundary_.end() && it->first == c && n < 2; ++it)
      partners[n++] = Triangle(it->second, c, b);
    for (auto it = std::lower_bound(incoming_.begin(), incoming_.end(), Edge(c, 0));
         it != incoming_.end() && it->first == c && n < 4; ++it)
      partners[n++] = Triangle(c, it->second, a);
    for (int i = 0; i < n; ++i) {
      const Triangle& u = partners[i];
      if (u.isDegenerate() || oneRegion(u) || !agreesWithNormals(u) || !shortEnough(u))
        continue;
      if (!builder_.canAddPair(toLocal(t), toLocal(u)))
        continue;
      const Triangle both[2] = {t, u};
      if (!clash_.accept(both, 2))
        continue;
      builder_.addPair(toLocal(t), toLocal(u));
      clash_.insert(t);
      clash_.insert(u);
      added_.push_back(t);
      added_.push_back(u);
      return;
    }
  }

  bool shortEnough(const Triangle& t) const
  {
    const double max2 = o_.max_edge * o_.max_edge;
    for (int k = 0; k < 3; ++k)
      if ((pos_[t.v[k]] - pos_[t.v[(k + 1) % 3]]).squaredNorm() > max2)
        return false;
    return true;
  }

  const std::vector<Eigen::Vector3f>& pos_;
  const std::vector<Eigen::Vector3f>& nrm_;
  const std::vector<std::uint32_t>& region_;
  const std::vector<std::uint8_t>& seam_;
  const std::vector<std::uint8_t>& covered_;
  SeamZipOptions o_;
  std::vector<VertexIndex> local_;  ///< cloud index -> builder index (kNone: off seam)
  std::vector<VertexIndex> global_; ///< builder index -> cloud index
  ManifoldBuilder builder_;
  TriangleClashFilter clash_;
  std::vector<Edge> boundary_, incoming_;
  Triangles added_;
};

} // namespace

Triangles
zipSeams(const std::vector<Eigen::Vector3f>& positions,
         const std::vector<Eigen::Vector3f>& normals,
         const std::vector<std::uint32_t>& region_of,
         const std::vector<std::uint8_t>& seam, const Triangles& mesh,
         const SeamZipOptions& options, const std::vector<std::uint8_t>& covered)
{
  if (!(options.max_edge > 0.0) || positions.empty()
      || region_of.size() != positions.size() || seam.size() != positions.size()
      || (!normals.empty() && normals.size() != positions.size())
      || (!covered.empty() && covered.size() != positions.size()))
    return {};
  return Zipper(positions, normals, region_of, seam, mesh, options, covered).run();
}

} // namespace pcl_consensus
