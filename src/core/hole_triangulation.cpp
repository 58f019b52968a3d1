/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Liepa's minimum-weight triangulation of a boundary loop (Liepa 2003, §3.1; Barequet
 * and Sharir 1995), with a shortest-waist split for long loops.
 */
#include "core/hole_triangulation.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <climits>
#include <cmath>

namespace pcl_consensus {
namespace hole {

namespace {

/** Liepa's weight of a partial triangulation, compared lexicographically. The dihedral
 * angle is carried as 1 − cos (monotone in the angle, no acos in the O(k³) loop). */
struct Weight
{
  int bad = 0;        ///< diagonals that repeat an edge of the mesh
  double angle = 0.0; ///< largest 1 − cos(dihedral angle), in [0, 2]
  double area = 0.0;
};

inline bool
lighter(const Weight& a, const Weight& b)
{
  if (a.bad != b.bad)
    return a.bad < b.bad;
  if (a.angle != b.angle)
    return a.angle < b.angle;
  return a.area < b.area;
}

/** 1 − cos of the angle between unit normals; 0 when the neighbour is unknown. */
inline double
bend(const Eigen::Vector3d& n, const Eigen::Vector3d& neighbour)
{
  if (neighbour.squaredNorm() == 0.0)
    return 0.0;
  return 1.0 - n.dot(neighbour);
}

/** The dynamic programme over the polygon ids[0..k−1] (indices into p). */
std::size_t
solvePiece(const std::vector<Eigen::Vector3d>& p, const std::vector<int>& ids,
           const std::vector<Eigen::Vector3d>& outer,
           const std::function<bool(int, int)>& edge_exists,
           std::vector<LocalTriangle>& out)
{
  const int k = static_cast<int>(ids.size());
  if (k == 3) {
    out.push_back({ids[0], ids[1], ids[2]});
    return 0;
  }
  const std::size_t kk = static_cast<std::size_t>(k);
  std::vector<Weight> w(kk * kk);
  std::vector<int> best(kk * kk, -1);
  std::vector<Eigen::Vector3d> normal(kk * kk, Eigen::Vector3d::Zero());
  const auto at = [kk](int i, int j) { return static_cast<std::size_t>(i) * kk + j; };
  for (int i = 0; i + 1 < k; ++i)
    normal[at(i, i + 1)] = outer[i];
  for (int len = 2; len < k; ++len)
    for (int i = 0; i + len < k; ++i) {
      const int j = i + len;
      const Eigen::Vector3d& pi = p[ids[i]];
      const Eigen::Vector3d& pj = p[ids[j]];
      const bool top = i == 0 && j == k - 1;
      Weight chosen;
      chosen.bad = INT_MAX;
      int chosen_m = -1;
      Eigen::Vector3d chosen_n = Eigen::Vector3d::Zero();
      for (int m = i + 1; m < j; ++m) {
        const Weight& a = w[at(i, m)];
        const Weight& b = w[at(m, j)];
        Eigen::Vector3d n = (p[ids[m]] - pi).cross(pj - pi);
        const double twice_area = n.norm();
        double angle = 2.0; // a flat triangle is the worst fold
        if (twice_area > 0.0) {
          n /= twice_area;
          angle = std::max(bend(n, normal[at(i, m)]), bend(n, normal[at(m, j)]));
          if (top)
            angle = std::max(angle, bend(n, outer[k - 1]));
        } else
          n.setZero();
        Weight c;
        c.bad = a.bad + b.bad;
        c.angle = std::max(angle, std::max(a.angle, b.angle));
        c.area = a.area + b.area + 0.5 * twice_area;
        if (chosen_m < 0 || lighter(c, chosen)) {
          chosen = c;
          chosen_m = m;
          chosen_n = n;
        }
      }
      if (!top && edge_exists(ids[i], ids[j]))
        ++chosen.bad;
      w[at(i, j)] = chosen;
      best[at(i, j)] = chosen_m;
      normal[at(i, j)] = chosen_n;
    }
  std::vector<std::pair<int, int>> stack{{0, k - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const int m = best[at(i, j)];
    out.push_back({ids[i], ids[m], ids[j]});
    if (m - i > 1)
      stack.emplace_back(i, m);
    if (j - m > 1)
      stack.emplace_back(m, j);
  }
  return static_cast<std::size_t>(w[at(0, k - 1)].bad);
}

/** Splits ids at its narrowest waist while longer than max_dp, then solves. */
std::size_t
solve(const std::vector<Eigen::Vector3d>& p, const std::vector<int>& ids,
      const std::vector<Eigen::Vector3d>& outer,
      const std::function<bool(int, int)>& edge_exists, std::size_t max_dp,
      std::vector<LocalTriangle>& out)
{
  const int k = static_cast<int>(ids.size());
  if (ids.size() <= std::max<std::size_t>(max_dp, 3))
    return solvePiece(p, ids, outer, edge_exists, out);
  std::vector<double> arc(ids.size() + 1, 0.0); // arc[i]: length from ids[0] to ids[i]
  for (int i = 0; i < k; ++i)
    arc[i + 1] = arc[i] + (p[ids[(i + 1) % k]] - p[ids[i]]).norm();
  const int min_gap = std::max(2, k / 8);
  const int stride = std::max(1, k / 1000); // O((k / stride)²) candidate chords
  int best_a = -1, best_b = -1;
  bool best_exists = true;
  double best_ratio = 0.0;
  for (int a = 0; a < k; a += stride)
    for (int b = a + min_gap; b <= a + k - min_gap && b < k; b += stride) {
      const double inner = arc[b] - arc[a];
      const double shorter = std::min(inner, arc[k] - inner);
      const double ratio = (p[ids[a]] - p[ids[b]]).norm() / std::max(shorter, 1e-300);
      const bool exists = edge_exists(ids[a], ids[b]);
      if (best_a < 0 || (best_exists && !exists)
          || (exists == best_exists && ratio < best_ratio)) {
        best_a = a;
        best_b = b;
        best_ratio = ratio;
        best_exists = exists;
      }
    }
  const Eigen::Vector3d unknown = Eigen::Vector3d::Zero();
  std::vector<int> first(ids.begin() + best_a, ids.begin() + best_b + 1);
  std::vector<Eigen::Vector3d> first_outer(outer.begin() + best_a,
                                           outer.begin() + best_b);
  first_outer.push_back(unknown); // the chord b → a
  std::vector<int> second(ids.begin() + best_b, ids.end());
  second.insert(second.end(), ids.begin(), ids.begin() + best_a + 1);
  std::vector<Eigen::Vector3d> second_outer(outer.begin() + best_b, outer.end());
  second_outer.insert(second_outer.end(), outer.begin(), outer.begin() + best_a);
  second_outer.push_back(unknown); // the chord a → b
  return (best_exists ? 1 : 0) + solve(p, first, first_outer, edge_exists, max_dp, out)
         + solve(p, second, second_outer, edge_exists, max_dp, out);
}

} // namespace

std::size_t
triangulateLoop(const std::vector<Eigen::Vector3d>& p,
                const std::vector<Eigen::Vector3d>& outer,
                const std::function<bool(int, int)>& edge_exists, std::size_t max_dp,
                std::vector<LocalTriangle>& out)
{
  out.clear();
  if (p.size() < 3 || outer.size() != p.size())
    return 0;
  std::vector<int> ids(p.size());
  for (std::size_t i = 0; i < ids.size(); ++i)
    ids[i] = static_cast<int>(i);
  return solve(p, ids, outer, edge_exists, max_dp, out);
}

} // namespace hole
} // namespace pcl_consensus
