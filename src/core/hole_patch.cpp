/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * A hole's patch: Liepa's refinement (centroid splits, Delaunay swaps) and the
 * finite-element thin-plate fairing (HoleFiller steps b, c).
 */
#include "core/hole_patch.h"

#include "core/geometry.h"

#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <cmath>

namespace pcl_consensus {
namespace hole {

namespace {
using Vec = Eigen::Vector3d;
} // namespace

/** Liepa's edge relaxation: swaps (a, b) for the other diagonal of its two faces
 * when the two angles facing it sum to more than π (not locally Delaunay). */
bool
PatchShaper::relax(Patch& p, std::uint32_t a, std::uint32_t b) const
{
  const auto it = p.edge_faces.find(edgeKey(a, b));
  if (it == p.edge_faces.end() || it->second[0] == kNone || it->second[1] == kNone)
    return false;
  std::uint32_t f = it->second[0], g = it->second[1];
  // f holds x → y, g holds y → x; c and d are their third vertices.
  const auto third = [&p](std::uint32_t face, std::uint32_t x, std::uint32_t y) {
    const Triangle& t = p.faces[face];
    for (int i = 0; i < 3; ++i)
      if (t.v[i] == x && t.v[(i + 1) % 3] == y)
        return t.v[(i + 2) % 3];
    return kNone;
  };
  std::uint32_t x = a, y = b, c = third(f, a, b);
  if (c == kNone) {
    std::swap(f, g);
    c = third(f, a, b);
    if (c == kNone)
      return false;
  }
  const std::uint32_t d = third(g, y, x);
  if (d == kNone || c == d || edgeUsed(p, c, d))
    return false;
  const Vec px = at(p, x), py = at(p, y), pc = at(p, c), pd = at(p, d);
  const auto angle = [](const Vec& apex, const Vec& u, const Vec& v) {
    const Vec e = u - apex, h = v - apex;
    return std::atan2(e.cross(h).norm(), e.dot(h));
  };
  if (angle(pc, px, py) + angle(pd, px, py) <= M_PI + 1e-9)
    return false;
  const Vec n_old = (py - px).cross(pc - px) + (px - py).cross(pd - py);
  const Vec n1 = (pd - px).cross(pc - px), n2 = (py - pd).cross(pc - pd);
  if (n1.dot(n_old) <= 0.0 || n2.dot(n_old) <= 0.0)
    return false; // the quad is not convex enough: the swap would fold it
  p.faces[f] = Triangle(x, d, c);
  p.faces[g] = Triangle(d, y, c);
  p.edge_faces.erase(it);
  p.relink(x, d, g, f);
  p.relink(y, c, f, g);
  p.link(c, d, f);
  p.link(c, d, g);
  return true;
}

/** Liepa's refinement: centroid splits while a triangle is coarser than its
 * corners' scale by the density factor, each followed by relaxations. */
void
PatchShaper::refine(Patch& p) const
{
  const double alpha = options.density;
  const std::size_t max_added = 200000; // a guard, far above any sane hole
  for (int pass = 0; pass < 100; ++pass) {
    bool split = false;
    const std::size_t nf = p.faces.size();
    for (std::size_t fi = 0; fi < nf && p.added.size() < max_added; ++fi) {
      const Triangle t = p.faces[fi];
      const Vec a = at(p, t.v[0]), b = at(p, t.v[1]), c = at(p, t.v[2]);
      const Vec centre = (a + b + c) / 3.0;
      const double s
        = (scaleOf(p, t.v[0]) + scaleOf(p, t.v[1]) + scaleOf(p, t.v[2])) / 3.0;
      bool coarse = true;
      for (int i = 0; i < 3 && coarse; ++i) {
        const double d = alpha * (centre - at(p, t.v[i])).norm();
        coarse = d > s && d > scaleOf(p, t.v[i]);
      }
      if (!coarse)
        continue;
      const auto x = static_cast<std::uint32_t>(p.base + p.added.size());
      p.added.push_back(centre);
      p.added_scale.push_back(s);
      const auto f = static_cast<std::uint32_t>(fi);
      const auto f1 = static_cast<std::uint32_t>(p.faces.size());
      p.faces[fi] = Triangle(t.v[0], t.v[1], x);
      p.faces.push_back(Triangle(t.v[1], t.v[2], x));
      p.faces.push_back(Triangle(t.v[2], t.v[0], x));
      p.relink(t.v[1], t.v[2], f, f1);
      p.relink(t.v[2], t.v[0], f, f1 + 1);
      p.link(t.v[0], x, f);
      p.link(t.v[0], x, f1 + 1);
      p.link(t.v[1], x, f);
      p.link(t.v[1], x, f1);
      p.link(t.v[2], x, f1);
      p.link(t.v[2], x, f1 + 1);
      for (int i = 0; i < 3; ++i)
        relax(p, t.v[i], t.v[(i + 1) % 3]);
      split = true;
    }
    if (!split)
      break;
    relaxAll(p);
  }
}

bool
PatchShaper::relaxAll(Patch& p) const
{
  bool any = false;
  for (int round = 0; round < 50; ++round) {
    bool swapped = false;
    std::vector<std::uint64_t> keys;
    keys.reserve(p.edge_faces.size());
    for (const auto& e : p.edge_faces)
      keys.push_back(e.first);
    for (const std::uint64_t k : keys)
      swapped |= relax(p, static_cast<std::uint32_t>(k >> 32),
                       static_cast<std::uint32_t>(k & 0xFFFFFFFFu));
    any |= swapped;
    if (!swapped)
      break;
  }
  return any;
}

/** Thin-plate fairing: L²x = 0 at the new vertices (umbrella L), the loop and the
 * ring of mesh vertices around it fixed. False when the solve fails. */
bool
PatchShaper::fair(Patch& p, const std::vector<char>* pinned) const
{
  // Unknowns: the new vertices but the pinned ones (kept where they are).
  std::vector<int> col(p.added.size(), -1);
  std::size_t u = 0;
  for (std::size_t r = 0; r < p.added.size(); ++r)
    if (!pinned || !(*pinned)[r])
      col[r] = static_cast<int>(u++);
  if (u == 0)
    return true;
  // Weighted neighbours of the region (loop and new vertices): each edge's weight is
  // half the sum of the cotangents facing it (clamped positive), or 1 (umbrella).
  std::unordered_map<std::uint32_t, std::vector<std::pair<std::uint32_t, double>>> nb;
  const auto region = [&p](std::uint32_t v) { return v >= p.base || p.onLoop(v); };
  const auto addNb = [&nb](std::uint32_t a, std::uint32_t b, double w) {
    auto& l = nb[a];
    for (auto& e : l)
      if (e.first == b) {
        e.second += w;
        return;
      }
    l.emplace_back(b, w);
  };
  const bool cot = options.cotangent_weights;
  std::unordered_map<std::uint32_t, double> area_of;
  const auto addFace = [&](const Triangle& t) {
    // Mixed Voronoi areas (Meyer et al. 2003): the Voronoi share of each corner when
    // the triangle is not obtuse, else half the area to the obtuse corner and a
    // quarter to the others.
    const Vec q[3] = {at(p, t.v[0]), at(p, t.v[1]), at(p, t.v[2])};
    const double area = 0.5 * (q[1] - q[0]).cross(q[2] - q[0]).norm();
    int obtuse = -1;
    double cot_at[3];
    for (int i = 0; i < 3; ++i) {
      const Vec e = q[(i + 1) % 3] - q[i], h = q[(i + 2) % 3] - q[i];
      if (e.dot(h) < 0.0)
        obtuse = i;
      cot_at[i] = e.dot(h) / std::max(e.cross(h).norm(), 1e-300);
    }
    for (int i = 0; i < 3; ++i) {
      double share;
      if (obtuse >= 0)
        share = (i == obtuse ? 0.5 : 0.25) * area;
      else {
        const int j = (i + 1) % 3, k = (i + 2) % 3;
        share = 0.125
                * ((q[j] - q[i]).squaredNorm() * cot_at[k]
                   + (q[k] - q[i]).squaredNorm() * cot_at[j]);
      }
      area_of[t.v[i]] += share;
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = t.v[i], b = t.v[(i + 1) % 3], c = t.v[(i + 2) % 3];
      double w = 1.0;
      if (cot) {
        const Vec e = at(p, a) - at(p, c), h = at(p, b) - at(p, c);
        w = 0.5 * e.dot(h) / std::max(e.cross(h).norm(), 1e-300);
      } else
        w = 0.5; // two faces per edge: 1 in all
      if (region(a))
        addNb(a, b, w);
      if (region(b))
        addNb(b, a, w);
    }
  };
  for (const Triangle& t : p.faces)
    addFace(t);
  // The mesh faces around the loop: the fixed ring, each face once.
  std::vector<std::uint32_t> ring;
  for (const std::uint32_t v : p.loop) {
    if (v + 1 >= index.offsets.size())
      continue;
    for (std::uint32_t i = index.offsets[v]; i < index.offsets[v + 1]; ++i)
      ring.push_back(index.vertex_faces[i]);
  }
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  for (const std::uint32_t f : ring)
    addFace(faces[f]);
  // Rows (L M⁻¹ L x)_u = 0: L the (clamped) cotangent weights, M the mixed Voronoi
  // vertex areas, the finite-element thin plate. Its
  // unknowns' block is symmetric positive definite: SimplicialLDLT, SparseLU when
  // that fails.
  std::unordered_map<std::uint32_t, double> inv_mass;
  for (auto& e : nb) {
    double sum = 0.0;
    for (auto& w : e.second)
      sum += (w.second = std::max(w.second, 1e-3));
    inv_mass[e.first] = 1.0 / std::max(area_of[e.first], 1e-300);
  }
  using SpMat = Eigen::SparseMatrix<double>;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(u), 3);
  std::unordered_map<std::uint32_t, double> row;
  for (std::size_t k = 0; k < p.added.size(); ++k) {
    if (col[k] < 0)
      continue;
    const auto r = static_cast<std::size_t>(col[k]);
    const auto v = static_cast<std::uint32_t>(p.base + k);
    row.clear();
    // Σ_w L_vw (M⁻¹ L x)_w over w ∈ {v} ∪ N(v).
    const auto lapOf = [&](std::uint32_t w, double c) {
      const double m = inv_mass[w];
      double sum = 0.0;
      for (const auto& [z, wz] : nb[w]) {
        row[z] += c * m * wz;
        sum += wz;
      }
      row[w] -= c * m * sum;
    };
    double sum_v = 0.0;
    for (const auto& [w, ww] : nb[v]) {
      lapOf(w, ww);
      sum_v += ww;
    }
    lapOf(v, -sum_v);
    for (const auto& [z, c] : row) {
      if (z >= p.base && col[z - p.base] >= 0)
        triplets.emplace_back(static_cast<int>(r), col[z - p.base], c);
      else
        rhs.row(static_cast<Eigen::Index>(r)) -= c * at(p, z).transpose();
    }
  }
  SpMat a(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(u));
  a.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::MatrixXd x;
  Eigen::SimplicialLDLT<SpMat> ldlt(a);
  if (ldlt.info() == Eigen::Success)
    x = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) {
    Eigen::SparseLU<SpMat> lu;
    lu.analyzePattern(a);
    lu.factorize(a);
    if (lu.info() != Eigen::Success)
      return false;
    x = lu.solve(rhs);
    if (lu.info() != Eigen::Success || !x.allFinite())
      return false;
  }
  for (std::size_t k = 0; k < p.added.size(); ++k)
    if (col[k] >= 0)
      p.added[k] = x.row(col[k]).transpose();
  return true;
}

} // namespace hole
} // namespace pcl_consensus
