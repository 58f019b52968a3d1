/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/geometry.h"
#include "samplers/ball_pivoting_index.h"

#include "samplers/ball_pivoting_kernels.h"
#include "samplers/ball_pivoting_seed_kernels.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace pcl_consensus {

namespace {

using Vec3 = Eigen::Vector3d;

constexpr std::uint32_t kNone = 0xFFFFFFFFu;
// Rotation angles are compared through a pseudo-angle in [0, 4) that increases with the
// true angle (no atan2 in the pivot loop, which was ~15% of a pass).
constexpr double kFullTurn = 4.0;
// A point closer to a ball's centre than r·(1 − 1e-5) is inside it. Points on the sphere
// (co-spherical samples, e.g. a regular grid) are not inside; the tolerance only absorbs
// the rounding of float input.
constexpr double kInsideScale = (1.0 - 1e-5) * (1.0 - 1e-5);
// Pseudo-angles closer than this (≈ 1e-6 rad) are the same hit (co-spherical points):
// all of them are tried, in angle order, before the edge is given up.
constexpr double kAngleTie = 1e-6;

/** Half-edge a->b of the triangle (a, b, opp), waiting to be pivoted. */
struct FrontEdge
{
  std::uint32_t a, b, opp;
  /// Times it went back to the queue after a topological failure.
  std::uint32_t deferrals;
};

// A hit that fails topologically (a third face on an edge, or closing one of several fans
// of a vertex) often glues cleanly once the neighbouring front edges have been pivoted,
// so the edge goes back to the end of the queue up to this many times before it waits
// for the end-of-radius retry sweep.
constexpr std::uint32_t kMaxDeferrals = 3;

/** Thrown out of the pivot loops by a stop request; ballPivot() catches it. */
struct Stopped
{
};

// A seed triangle is searched among pairs of the this many unused points nearest to v.
// An empty ball through v meets the surface in an empty disc with v on its rim, so its
// other two points are among v's natural neighbours: ~6 on an even sampling, and still
// among the nearest 32 where the sampling is anisotropic up to ~10:1 (scan lines). A
// seed attempt then costs at most 496 pair tests instead of O(k²) for the k points
// within 2r — on dense, noisy parts, where most attempts fail, that was the whole cost.
constexpr std::size_t kSeedCandidates = 32;

// The seed pair pre-test (bpaSeedPairsFail) tests this many of v's nearest points: a
// seed ball through v that is not empty nearly always holds one of them, and testing
// more would cost what it saves (the exact test that follows reads all of them anyway).
constexpr std::size_t kSeedPreTest = 8;

// Under scale_with_spacing a point whose own spacing is below 1/this of the seed ball's
// radius seeds nothing: the ball would rest on a part of the cloud sampled more finely
// than the pass is for (a point finer than its smoothed scale: the inside of a Kinect
// depth terrace, noise under the surface), where an empty ball through it is rare and
// each failing attempt reads O((r/s)²) points; the finer passes of the sweep seed there,
// and this pass's fronts still reach it. Never binds on an even sampling (r/s ≤ 1.5).
constexpr double kSeedSpacingRatio = 2.0;

// Smallest first turn (radians) of the pivot's grown query: at most 7 doublings to π.
constexpr double kMinStartTurn = 1.0 / 32.0;

/** A point the pivoting ball touches, at rotation angle theta from its start. */
using Hit = detail::BpaHit;
static_assert(kFullTurn == detail::kBpaFullTurn && kAngleTie == detail::kBpaAngleTie,
              "the kernels use the same angle constants");

enum class PivotResult
{
  added,
  geometric_failure,  ///< nothing hit, or the hit gives a bad triangle: a true border
  topological_failure ///< the hit triangle would break the manifold: may work later
};

/** Pseudo-angle of (x, y): monotone in atan2(y, x) taken in [0, 2π), mapped to [0, 4). */
inline double
pseudoAngle(double x, double y)
{
  const double p = x / (std::abs(x) + std::abs(y));
  return y < 0.0 ? 3.0 + p : 1.0 - p;
}

/** All working state of one run. Everything is flat and reused across pivots, so the
 * pivot loop itself never allocates once the buffers have reached their working size.
 */
class Pivoter
{
public:
  Pivoter(const BallPivotingIndex& index, const BallPivotingOptions& options) :
    idx_(index), cos_max_(std::cos(options.max_normal_angle)),
    retry_(options.retry_topological_failures),
    spacing_ratio_(index.hasSpacing() ? options.max_spacing_ratio : 0.0),
    scaled_(options.scale_with_spacing && index.hasScale()), control_(options.control),
    corner_head_(index.size(), kNone), border_count_(index.size(), 0),
    used_(index.size(), 0)
  {}

  void run(const std::vector<double>& radii)
  {
    for (double r : radii) {
      r_pass_ = r_ = r;
      // Bernardini's multi-radius pass: the border left by the smaller balls is pivoted
      // again with this one, then seeds are searched over the points still unused.
      queue_.swap(border_);
      border_.clear();
      head_ = 0;
      expandFront();
      for (std::uint32_t v = 0; v < idx_.size(); ++v)
        if ((v & 4095u) == 0 && stopRequested(control_))
          throw Stopped();
        else if (!used_[v] && trySeed(v))
          expandFront();
      // Edges that failed only because a join would have broken the manifold get another
      // chance now that the fronts around them have moved (bounded: two sweeps).
      for (int sweep = 0; sweep < 2 && !retry_list_.empty(); ++sweep) {
        queue_.swap(retry_list_);
        retry_list_.clear();
        head_ = 0;
        sweeping_ = sweep == 1;
        expandFront();
      }
      sweeping_ = false;
      border_.insert(border_.end(), retry_list_.begin(), retry_list_.end());
      retry_list_.clear();
    }
    removeBowTies();
  }

  const BallPivotingStats& stats() const { return stats_; }

  void output(Triangles& out) const
  {
    out.clear();
    out.reserve(tris_.size());
    for (std::size_t i = 0; i < tris_.size(); ++i)
      if (!removed_[i])
        out.emplace_back(idx_.cloudIndex(tris_[i][0]), idx_.cloudIndex(tris_[i][1]),
                         idx_.cloudIndex(tris_[i][2]));
  }

private:
  Vec3 pos(std::uint32_t i) const { return idx_.point(i).cast<double>(); }

  /** The ball radius at points with local spacing up to \a spacing and local scale up
   * to \a scale: the pass radius (times \a scale under scale_with_spacing), capped at
   * max_spacing_ratio × spacing when that option is on (a spacing of 0, a stack of
   * duplicates, sets no cap). */
  double localRadius(float spacing, float scale) const
  {
    const double r = scaled_ ? r_pass_ * static_cast<double>(scale) : r_pass_;
    if (spacing_ratio_ <= 0.0 || !(spacing > 0.f))
      return r;
    return std::min(r, spacing_ratio_ * static_cast<double>(spacing));
  }

  bool normalsAgree(const Vec3& unit_normal, std::uint32_t a, std::uint32_t b,
                    std::uint32_t c) const
  {
    return unit_normal.dot(idx_.normal(a).cast<double>()) > cos_max_
           && unit_normal.dot(idx_.normal(b).cast<double>()) > cos_max_
           && unit_normal.dot(idx_.normal(c).cast<double>()) > cos_max_;
  }

  /** True when no point of the last pivot query other than a, b, c is inside the ball.
   * Reads pts_ (that query without a, b and the edge's opposite vertex, filled by
   * collectHits()) two points at a time, and the opposite vertex on its own when the
   * query held it: the same points the plain loop over nbrs_ tested. */
  bool ballEmpty(const Vec3& center, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                 std::uint32_t opp) const
  {
    const double limit = r_ * r_ * kInsideScale;
    if (opp_read_ && opp != a && opp != b && opp != c
        && (pos(opp) - center).squaredNorm() < limit)
      return false;
    const double cc[3] = {center.x(), center.y(), center.z()};
    return detail::bpaBallEmpty(pts_, cc, limit, c);
  }

  /** ballEmpty() for a seed ball through v: reads seed_near_ (v's 2r neighbourhood,
   * nearest first, without v), so a ball that is not empty is usually rejected after a
   * few points. */
  bool ballEmptyNear(const Vec3& center, std::uint32_t a, std::uint32_t b) const
  {
    const double limit = r_ * r_ * kInsideScale;
    for (const Hit& h : seed_near_) {
      if (h.k == a || h.k == b)
        continue;
      if ((pos(h.k) - center).squaredNorm() < limit)
        return false;
    }
    return true;
  }

  /** Number of faces on the undirected edge {u, v} (0, 1 or 2) and whether one of them
   * holds the directed edge u->v. Walks u's corner list: O(valence).
   */
  int edgeFaces(std::uint32_t u, std::uint32_t v, bool& has_uv) const
  {
    int count = 0;
    has_uv = false;
    for (std::uint32_t c = corner_head_[u]; c != kNone; c = corner_next_[c]) {
      const auto& t = tris_[c / 3];
      const std::uint32_t slot = c % 3;
      if (t[(slot + 1) % 3] == v) {
        ++count;
        has_uv = true;
      } else if (t[(slot + 2) % 3] == v)
        ++count;
    }
    return count;
  }

  /** Vertices left with several fans once every radius is done (fronts that met at a
   * vertex and never closed around it) keep their largest fan; the faces of the others
   * are dropped, and the vertices of dropped faces are checked again, since dropping a
   * face can split another vertex's fan. Only runs where border_count_ > 2, i.e. at the
   * rare multi-fan vertices; O(valence²) each.
   */
  void removeBowTies()
  {
    removed_.assign(tris_.size(), 0);
    std::vector<std::uint32_t> work;
    for (std::uint32_t v = 0; v < idx_.size(); ++v)
      if (border_count_[v] > 2)
        work.push_back(v);
    std::vector<std::uint32_t> faces, parent;
    while (!work.empty()) {
      const std::uint32_t v = work.back();
      work.pop_back();
      faces.clear();
      for (std::uint32_t c = corner_head_[v]; c != kNone; c = corner_next_[c])
        if (!removed_[c / 3])
          faces.push_back(c / 3);
      if (faces.size() < 2)
        continue;
      std::sort(faces.begin(), faces.end());
      parent.resize(faces.size());
      for (std::uint32_t i = 0; i < parent.size(); ++i)
        parent[i] = i;
      auto find = [&](std::uint32_t x) {
        while (parent[x] != x)
          x = parent[x] = parent[parent[x]];
        return x;
      };
      for (std::size_t i = 0; i < faces.size(); ++i)
        for (std::size_t j = i + 1; j < faces.size(); ++j) {
          int common = 0;
          for (std::uint32_t p : tris_[faces[i]])
            for (std::uint32_t q : tris_[faces[j]])
              common += p == q;
          if (common >= 2) // they share v and one more vertex: an edge at v
            parent[find(static_cast<std::uint32_t>(i))]
              = find(static_cast<std::uint32_t>(j));
        }
      std::vector<std::uint32_t> size(faces.size(), 0);
      for (std::uint32_t i = 0; i < faces.size(); ++i)
        ++size[find(i)];
      // Keep the largest fan; ties go to the fan with the oldest face (deterministic).
      std::uint32_t keep = find(0);
      for (std::uint32_t i = 1; i < faces.size(); ++i)
        if (size[find(i)] > size[keep])
          keep = find(i);
      for (std::uint32_t i = 0; i < faces.size(); ++i) {
        if (find(i) == keep)
          continue;
        removed_[faces[i]] = 1;
        for (std::uint32_t p : tris_[faces[i]])
          if (p != v)
            work.push_back(p);
      }
    }
  }

  /** The face holding the directed edge u->w, or kNone. O(valence of u). */
  std::uint32_t faceWith(std::uint32_t u, std::uint32_t w) const
  {
    for (std::uint32_t c = corner_head_[u]; c != kNone; c = corner_next_[c])
      if (tris_[c / 3][(c % 3 + 1) % 3] == w)
        return c / 3;
    return kNone;
  }

  /** Walk the fan of \a v that starts at its border half-edge v->p and return the vertex
   * x of the border half-edge x->v that ends it. O(valence²), only run at vertices that
   * have more than one fan.
   */
  std::uint32_t fanEnd(std::uint32_t v, std::uint32_t p) const
  {
    std::uint32_t cur = p;
    for (std::uint32_t guard = 0; guard < tris_.size(); ++guard) {
      const std::uint32_t t = faceWith(v, cur);
      if (t == kNone)
        break;
      const auto& tri = tris_[t];
      std::uint32_t z = tri[0];
      for (int i = 0; i < 3; ++i)
        if (tri[i] == cur)
          z = tri[(i + 1) % 3]; // tri is (v, cur, z) up to rotation
      if (faceWith(v, z) == kNone)
        return z; // z->v has no twin: the fan's other border
      cur = z;
    }
    return kNone;
  }

  /** The edge tests of docs/design.md §4.3 for the oriented triangle (a, b, c), plus the
   * fan rules at its vertices. \a shared receives, per edge (a,b), (b,c), (c,a), whether
   * it glues onto an existing face.
   *
   * Like Bernardini's join, a triangle may touch a front vertex through no edge (two
   * fronts meeting must first meet at a vertex); that vertex then has two open fans
   * until the fronts close around it, and removeBowTies() drops any that stay. Never
   * allowed: a third face on an edge, a same-direction half-edge, a face at an interior
   * vertex, or closing one fan of a vertex that has another (that could never be
   * repaired).
   */
  bool canAdd(std::uint32_t a, std::uint32_t b, std::uint32_t c,
              std::array<bool, 3>& shared) const
  {
    const std::array<std::uint32_t, 3> v{{a, b, c}};
    for (int e = 0; e < 3; ++e) {
      bool same_dir = false;
      const int n = edgeFaces(v[e], v[(e + 1) % 3], same_dir);
      if (n >= 2 || same_dir)
        return false; // third face, or orientation clash
      shared[e] = n == 1;
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t x = v[i];
      if (!used_[x])
        continue;
      if (border_count_[x] == 0)
        return false; // closed fan: an interior vertex takes no more faces
      // Gluing both edges at x closes a fan when both belong to the same fan; with only
      // that fan (two border edges) x becomes interior, with more it is a lasting
      // bow-tie.
      if (shared[i] && shared[(i + 2) % 3] && border_count_[x] > 2
          && fanEnd(x, v[(i + 2) % 3]) == v[(i + 1) % 3])
        return false;
    }
    return true;
  }

  void addTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                   const std::array<bool, 3>& shared)
  {
    const auto t = static_cast<std::uint32_t>(tris_.size());
    tris_.push_back({{a, b, c}});
    const std::array<std::uint32_t, 3> v{{a, b, c}};
    for (std::uint32_t i = 0; i < 3; ++i) {
      corner_next_.push_back(corner_head_[v[i]]);
      corner_head_[v[i]] = 3 * t + i;
      used_[v[i]] = 1;
    }
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t p = v[e], q = v[(e + 1) % 3];
      if (shared[e]) {
        --border_count_[p];
        --border_count_[q];
      } else {
        ++border_count_[p];
        ++border_count_[q];
        queue_.push_back({p, q, v[(e + 2) % 3], 0});
      }
    }
  }

  /** True when an interior vertex lies within \a radius of v: then v sits on (or just
   * off) that vertex's closed fan and seeds nothing (trySeed's rule). Reads only the
   * points within \a radius. */
  bool nearInterior(std::uint32_t v, double radius)
  {
    query(v, idx_.point(v), static_cast<float>(radius));
    stats_.points_read += nbrs_.size();
    const Vec3 pv = pos(v);
    const double r2 = radius * radius;
    for (std::uint32_t p : nbrs_)
      if (used_[p] && border_count_[p] == 0 && (pos(p) - pv).squaredNorm() < r2)
        return true;
    return false;
  }

  bool trySeed(std::uint32_t v)
  {
    const Vec3 pv = pos(v);
    r_ = localRadius(idx_.spacing(v), idx_.scale(v));
    if (scaled_ && idx_.spacing(v) > 0.f
        && r_ > kSeedSpacingRatio * static_cast<double>(idx_.spacing(v)))
      return false;
    ++stats_.seed_attempts;
    // Most failed seeds of a large ball are points just off an already meshed surface
    // (noise, overlapping layers), rejected by the interior rule below, which needs only
    // the points within r: check it on those (a quarter of the 2r neighbourhood) before
    // reading the whole 2r neighbourhood. Same result, the rule is only checked earlier.
    if (nearInterior(v, r_))
      return false;
    query(v, idx_.point(v), static_cast<float>(2.0 * r_));
    stats_.points_read += nbrs_.size();
    stats_.overfull += nbrs_.size() > BallPivotingStats::kOverfullReads;
    // Neighbours by increasing distance (Bernardini): the closest pairs are the most
    // likely to have an empty ball, so most seeds are found in the first tries, and a
    // ball that is not empty usually holds a point close to v, which the emptiness test
    // below then meets first.
    seed_near_.clear();
    const double r2 = r_ * r_;
    for (std::uint32_t p : nbrs_) {
      const double d2 = (pos(p) - pv).squaredNorm();
      // A point within r of an interior vertex lies on (or just off) that vertex's closed
      // fan: the surface there is already meshed, so it starts no new sheet. This is what
      // keeps the second and later layers of overlapping scans from being seeded, and it
      // skips the pair search for them.
      if (used_[p] && border_count_[p] == 0 && d2 < r2)
        return false;
      if (p != v)
        seed_near_.push_back({d2, p, 0.0, 0.0});
    }
    std::sort(seed_near_.begin(), seed_near_.end(), [](const Hit& x, const Hit& y) {
      return x.theta < y.theta || (x.theta == y.theta && x.k < y.k);
    });
    const std::size_t pre = std::min<std::size_t>(seed_near_.size(), kSeedPreTest);
    seed_pre_.resize(pre);
    for (std::size_t i = 0; i < pre; ++i) {
      const Vec3 d = pos(seed_near_[i].k) - pv;
      seed_pre_.set(i, d.x(), d.y(), d.z());
    }
    // Pairs only among the kSeedCandidates nearest unused points. Exact duplicates of v
    // can never form a triangle with it (skipping them keeps a stack of duplicates from
    // filling the list).
    seed_cands_.clear();
    for (const Hit& h : seed_near_)
      if (!used_[h.k] && h.theta > 0.0) {
        seed_cands_.push_back(h);
        if (seed_cands_.size() == kSeedCandidates)
          break;
      }
    const Vec3 nv = idx_.normal(v).cast<double>();
    // Positions and normals of the candidates, converted once instead of once per pair,
    // and their positions relative to v for the pair pre-test.
    seed_pos_.clear();
    seed_nrm_.clear();
    seed_rel_.resize(seed_cands_.size());
    for (std::size_t i = 0; i < seed_cands_.size(); ++i) {
      const Hit& h = seed_cands_[i];
      seed_pos_.push_back(pos(h.k));
      seed_nrm_.push_back(idx_.normal(h.k).cast<double>());
      const Vec3 d = seed_pos_.back() - pv;
      seed_rel_.set(i, d.x(), d.y(), d.z());
    }
    seed_fail_.resize(seed_cands_.size());
    // The pre-test's margin (1e-6 r², far above the rounding of either computation)
    // keeps it from rejecting a pair the exact tests below would accept.
    const detail::BpaSeedTest pretest{r2, r2 * kInsideScale - 1e-6 * r2, 1e-6 * r2,
                                      &seed_pre_};
    for (std::size_t i = 0; i < seed_cands_.size(); ++i) {
      detail::bpaSeedPairsFail(seed_rel_, i, pretest, seed_fail_.data());
      for (std::size_t j = i + 1; j < seed_cands_.size(); ++j) {
        if (seed_fail_[j]) // ~90% of the pairs: read the flag before any position
          continue;
        std::uint32_t a = seed_cands_[i].k, b = seed_cands_[j].k;
        Vec3 pa = seed_pos_[i], pb = seed_pos_[j];
        if ((pa - pb).squaredNorm() > 4.0 * r2)
          continue;
        Vec3 n = (pa - pv).cross(pb - pv);
        const double len = n.norm();
        if (len == 0.0)
          continue;
        n /= len;
        if (n.dot(nv + seed_nrm_[i] + seed_nrm_[j]) < 0) {
          std::swap(a, b);
          std::swap(pa, pb);
          n = -n;
        }
        if (!normalsAgree(n, v, a, b))
          continue;
        Vec3 cc;
        if (!geometry::circumcenter(pv, pa, pb, cc))
          continue;
        const double h2 = r2 - (cc - pv).squaredNorm();
        if (h2 < 0.0)
          continue; // circumradius > r: the ball cannot touch all three
        const Vec3 center = cc + std::sqrt(h2) * n;
        if (!ballEmptyNear(center, a, b))
          continue;
        // All three are unused, so the seed is always a valid manifold start.
        addTriangle(v, a, b, {{false, false, false}});
        return true;
      }
    }
    return false;
  }

  void expandFront()
  {
    while (head_ < queue_.size()) {
      if ((head_ & 4095u) == 0 && stopRequested(control_))
        throw Stopped();
      const FrontEdge e = queue_[head_++];
      bool same_dir = false;
      if (edgeFaces(e.a, e.b, same_dir) != 1)
        continue; // glued since it was queued
      switch (pivot(e)) {
        case PivotResult::added:
          break;
        case PivotResult::geometric_failure:
          border_.push_back(e);
          break;
        case PivotResult::topological_failure:
          if (e.deferrals < kMaxDeferrals)
            queue_.push_back({e.a, e.b, e.opp, e.deferrals + 1});
          else
            (retry_ && !sweeping_ ? retry_list_ : border_).push_back(e);
          break;
      }
    }
    queue_.clear();
    head_ = 0;
  }

  /** nbrs_ = the hinted radius query (BallPivotingIndex::radiusSearchInto). */
  void query(std::uint32_t hint, const Eigen::Vector3f& center, float radius)
  {
    nbrs_.n = idx_.radiusSearchInto(hint, center, radius, nbrs_.buffer);
  }

  /** Hits of the ball pivoting about \a axis through \a m (centre circle of squared
   * radius \a rho2 in the (u, w) plane) on the points of nbrs_; returns the smallest
   * pseudo-angle (kFullTurn when nothing is hit) and leaves in hits_ every hit within
   * kAngleTie of it that comes at most at \a keep (plus a few earlier leaders, which
   * the partition in pivot() drops). O(|nbrs_|).
   */
  double collectHits(const FrontEdge& e, const Vec3& m, const Vec3& axis, const Vec3& u,
                     const Vec3& w, double rho2, double keep)
  {
    hits_.clear();
    // The query's points as three arrays of doubles without a, b and opp (which never
    // hit), then the hit arithmetic two points at a time (bpaPivotHits: the same
    // operations as the scalar loop, the same hits bit for bit).
    pts_.resize(nbrs_.size());
    double *x = pts_.x.data(), *y = pts_.y.data(), *z = pts_.z.data();
    std::uint32_t* id = pts_.k.data();
    std::size_t n = 0;
    bool opp_read = false;
    for (std::uint32_t k : nbrs_) {
      if (k == e.a || k == e.b || k == e.opp) {
        opp_read = opp_read || k == e.opp;
        continue;
      }
      // From the arrays the query has just scanned (in cache), not from point(k).
      x[n] = idx_.coordinate(0, k);
      y[n] = idx_.coordinate(1, k);
      z[n] = idx_.coordinate(2, k);
      id[n] = k;
      ++n;
    }
    opp_read_ = opp_read;
    pts_.n = n;
    const detail::BpaPivotFrame frame{{m.x(), m.y(), m.z()},
                                      {axis.x(), axis.y(), axis.z()},
                                      {u.x(), u.y(), u.z()},
                                      {w.x(), w.y(), w.z()},
                                      r_ * r_,
                                      rho2};
    return detail::bpaPivotHits(pts_, frame, keep, hits_);
  }

  /** Rotate the r-ball resting on the triangle (a, b, opp) about the edge a->b, away from
   * opp; the first point it touches forms the new triangle (b, a, k).
   */
  PivotResult pivot(const FrontEdge& e)
  {
    const Vec3 pa = pos(e.a), pb = pos(e.b), po = pos(e.opp);
    // The largest spacing and scale of the three: where a dense region meets a sparse
    // one the ball may grow to bridge into the sparse side. (The radius is a function of
    // the edge and its triangle alone, so a run stays deterministic; the ball resting on
    // the old triangle is that of this radius, and a triangle too big for it ends the
    // pivot below as a border edge.)
    r_
      = localRadius(std::max({idx_.spacing(e.a), idx_.spacing(e.b), idx_.spacing(e.opp)}),
                    std::max({idx_.scale(e.a), idx_.scale(e.b), idx_.scale(e.opp)}));
    const double r2 = r_ * r_;
    const Vec3 m = 0.5 * (pa + pb);
    Vec3 axis = pb - pa;
    const double edge_len = axis.norm();
    axis /= edge_len;
    Vec3 cc;
    // geometry.h's rule: false only for zero area; a nearly collinear triangle has a
    // circumradius far above r, which the h2 test below rejects.
    if (!geometry::circumcenter(pa, pb, po, cc))
      return PivotResult::geometric_failure;
    const Vec3 n_old = (pb - pa).cross(po - pa).normalized();
    const double h2 = r2 - (cc - pa).squaredNorm();
    if (h2 < 0.0)
      return PivotResult::geometric_failure; // triangle too big for this ball
    // Start centre s; the centre moves on the circle of radius rho about m in the plane
    // normal to the edge. (u, w) spans that plane with w = axis × u, so a positive
    // rotation about the axis moves the ball from above the old face outward.
    const Vec3 s = cc + std::sqrt(h2) * n_old - m;
    const double rho = s.norm();
    if (rho < 1e-9 * r_)
      return PivotResult::geometric_failure; // diametral ball: it cannot roll
    const Vec3 u = s / rho;
    const Vec3 w = axis.cross(u);
    const double rho2 = rho * rho;

    // The first hit is found from a partial neighbourhood, grown until it is exact.
    // Every point the ball touches while it turns by phi <= π lies in the union of the
    // balls along that arc of centres, and (Thales: the arc lies in the disc on its
    // chord) that union lies in the ball of radius r + chord/2 about the chord's
    // midpoint. So the first hit among the points of that query is the true first hit
    // as soon as it comes at an angle <= phi, and the ball there holds only queried
    // points (ballEmpty reads the same list). phi starts where the centre has moved about
    // one edge length — where a ball much larger than the spacing meets the next point —
    // and doubles; past π the query is the whole ball of radius rho + r about m that the
    // centre circle sweeps. A ball far larger than the local spacing then reads the
    // O(r/s) points near its contact cap instead of the O((r/s)²) within 2r of the edge.
    // The start is at least kMinStartTurn: past ~60 edge lengths a smaller start no
    // longer shrinks the query much, and a ball absurdly larger than the cloud (r = 1e30)
    // would otherwise double a hundred times, each query reading every point.
    double phi
      = rho > edge_len ? std::max(kMinStartTurn, 2.0 * std::asin(edge_len / rho)) : M_PI;
    double best = kFullTurn;
    std::size_t read = 0;
    for (;;) {
      const bool full = phi >= M_PI;
      double limit = kFullTurn;
      Vec3 qc = m;
      double qr = rho + r_;
      if (!full) {
        const double c = std::cos(phi), sn = std::sin(phi);
        qc = m + 0.5 * rho * ((1.0 + c) * u + sn * w);
        qr = r_ + rho * std::sin(0.5 * phi);
        limit = pseudoAngle(c, sn);
      }
      // The margin absorbs the float query; extra points only cost a test.
      query(e.a, qc.cast<float>(), static_cast<float>(qr * (1.0 + 1e-5)));
      read += nbrs_.size();
      // Only the hits up to limit can be used: the loop ends when the first hit comes
      // before limit - kAngleTie, and the tied hits all come before best + kAngleTie;
      // the full turn keeps all (limit = kFullTurn).
      best = collectHits(e, m, axis, u, w, rho2, limit);
      if (full || best + kAngleTie <= limit)
        break;
      phi = std::min(2.0 * phi, M_PI);
    }
    ++stats_.pivots;
    stats_.points_read += read;
    stats_.overfull += read > BallPivotingStats::kOverfullReads;
    if (hits_.empty())
      return PivotResult::geometric_failure;
    // The first hit wins. Ties (co-spherical points) are tried in angle order: they share
    // one empty ball, so any of them is a correct triangle.
    auto tied_end = std::partition(hits_.begin(), hits_.end(), [&](const Hit& hit) {
      return hit.theta <= best + kAngleTie;
    });
    std::sort(hits_.begin(), tied_end, [](const Hit& x, const Hit& y) {
      return x.theta < y.theta || (x.theta == y.theta && x.k < y.k);
    });
    PivotResult result = PivotResult::geometric_failure;
    for (auto it = hits_.begin(); it != tied_end; ++it) {
      const std::uint32_t k = it->k;
      const Vec3 center = m + it->pu * u + it->pw * w;
      const Vec3 pk = pos(k);
      Vec3 n = (pa - pb).cross(pk - pb); // normal of (b, a, k)
      const double len = n.norm();
      if (len == 0.0)
        continue;
      n /= len;
      if (n.dot(center - m) <= 0.0 || !normalsAgree(n, e.a, e.b, k)
          || !ballEmpty(center, e.a, e.b, k, e.opp))
        continue;
      std::array<bool, 3> shared;
      if (!canAdd(e.b, e.a, k, shared)) {
        result = PivotResult::topological_failure;
        continue;
      }
      addTriangle(e.b, e.a, k, shared);
      return PivotResult::added;
    }
    return result;
  }

  const BallPivotingIndex& idx_;
  const double cos_max_;
  const bool retry_;
  const double spacing_ratio_; ///< 0: no cap at a multiple of the spacing
  const bool scaled_;          ///< balls scale with the local scale (scale_with_spacing)
  double r_pass_ = 0.0;        ///< radius of the current pass
  double r_ = 0.0;             ///< radius of the current pivot or seed
  bool sweeping_ = false;      ///< last retry sweep: failures become border edges
  const RunControl* control_;  ///< polled every 4096 seeds and pivots (may be null)

  // Per vertex: first incident corner (3·triangle + slot), border-edge count, in-mesh
  // flag.
  std::vector<std::uint32_t> corner_head_;
  std::vector<std::uint16_t> border_count_;
  std::vector<std::uint8_t> used_;
  // Per corner: next corner of the same vertex (singly linked lists in one flat array).
  std::vector<std::uint32_t> corner_next_;
  std::vector<std::array<std::uint32_t, 3>> tris_;
  std::vector<std::uint8_t> removed_; ///< per face, set by removeBowTies()

  std::vector<FrontEdge> queue_; ///< front edges to pivot, FIFO from head_
  std::size_t head_ = 0;
  std::vector<FrontEdge> border_;     ///< edges that failed at the current radius
  std::vector<FrontEdge> retry_list_; ///< topological failures awaiting a retry sweep

  BallPivotingStats stats_;

  // Scratch reused by every query.
  /** The last query's points: buffer[0, n) (the buffer only grows). */
  struct Neighbours
  {
    std::vector<std::uint32_t> buffer;
    std::size_t n = 0;
    std::size_t size() const { return n; }
    const std::uint32_t* begin() const { return buffer.data(); }
    const std::uint32_t* end() const { return buffer.data() + n; }
  } nbrs_;
  detail::BpaPoints pts_; ///< the last pivot query without a, b, opp (collectHits)
  bool opp_read_ = false; ///< whether that query held the edge's opposite vertex
  std::vector<Hit> hits_;
  std::vector<Hit> seed_cands_;
  std::vector<Hit> seed_near_;
  std::vector<Vec3> seed_pos_;          ///< positions of seed_cands_
  std::vector<Vec3> seed_nrm_;          ///< normals of seed_cands_
  detail::BpaSeedPoints seed_pre_;      ///< the first few of seed_near_, relative to v
  detail::BpaSeedPoints seed_rel_;      ///< seed_cands_ relative to v
  std::vector<std::uint8_t> seed_fail_; ///< per candidate j: pair (i, j) pre-rejected
};

} // namespace

bool
ballPivot(const BallPivotingIndex& index, const std::vector<double>& radii,
          const BallPivotingOptions& options, Triangles& out, BallPivotingStats* stats)
{
  out.clear();
  if (stats)
    *stats = BallPivotingStats();
  if (radii.empty())
    return false;
  for (std::size_t i = 0; i < radii.size(); ++i)
    if (!std::isfinite(radii[i]) || radii[i] <= 0.0
        || (i > 0 && radii[i] <= radii[i - 1]))
      return false;
  if (index.size() < 3)
    return true;
  try {
    Pivoter pivoter(index, options);
    pivoter.run(radii);
    pivoter.output(out);
    if (stats)
      *stats = pivoter.stats();
  } catch (...) { // bad_alloc: report failure, never throw across the API
    out.clear();
    return false;
  }
  return true;
}

} // namespace pcl_consensus

#ifndef PCL_NO_PRECOMPILE
#include "samplers/impl/ball_pivoting.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

#define PCL_INSTANTIATE_BallPivoting(T)                                                  \
  template class pcl_consensus::BallPivoting<T>;                                         \
  template void pcl_consensus::buildBallPivotingIndex<T>(                                \
    const pcl::PointCloud<T>&, const pcl::Indices*, pcl_consensus::BallPivotingIndex&,   \
    std::size_t*, std::size_t*, unsigned);
PCL_INSTANTIATE(BallPivoting,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
#endif
