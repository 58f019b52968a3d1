/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/organized_grid_sampler.h>

#include <pcl/console/print.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace pcl_consensus {
namespace detail {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kSqrt2 = 1.41421356237f;

/** \brief Which diagonal of a quad to split along: the one keeping more triangles, ties
 * to the smaller worse ratio of the kept ones, then to the shorter diagonal (smaller
 * ratio), then to the anti-diagonal. \a t1, \a t2: anti-diagonal triangles' ratios;
 * \a t3, \a t4: main diagonal's. Returns true for the anti-diagonal. */
inline bool
chooseAnti(float t1, float t2, float t3, float t4, float anti, float main, float tau)
{
  const int na = (t1 <= tau) + (t2 <= tau);
  const int nm = (t3 <= tau) + (t4 <= tau);
  if (na != nm)
    return na > nm;
  const float wa = std::max(t1 <= tau ? t1 : 0.0f, t2 <= tau ? t2 : 0.0f);
  const float wm = std::max(t3 <= tau ? t3 : 0.0f, t4 <= tau ? t4 : 0.0f);
  if (wa != wm)
    return wa < wm;
  return anti <= main;
}

/** \brief The triangles quad (t, anti, main) keeps at ratio \a tau: bits 0..3 for
 * T1..T4 (see OrganizedGridCore::forEachQuad). */
inline unsigned
quadMask(const std::array<float, 4>& t, float anti, float main, float tau, bool alternate)
{
  if (!(t[0] <= tau || t[1] <= tau || t[2] <= tau || t[3] <= tau))
    return 0;
  if (chooseAnti(t[0], t[1], t[2], t[3], anti, main, tau) != alternate)
    return (t[0] <= tau ? 1u : 0u) | (t[1] <= tau ? 2u : 0u);
  return (t[2] <= tau ? 4u : 0u) | (t[3] <= tau ? 8u : 0u);
}
} // namespace

void
OrganizedGridCore::clear()
{
  width_ = height_ = 0;
  vertex_.clear();
  offset_.clear();
  range_.clear();
  right_.clear();
  down_.clear();
  main_.clear();
  anti_.clear();
  pixel_angle_ = 0.0;
  inv_pixel_angle_ = 0.0f;
  flipped_ = false;
}

float
OrganizedGridCore::edgeRatio(std::uint32_t p, std::uint32_t q, float lattice_length) const
{
  if (vertex_[p] == kNone || vertex_[q] == kNone)
    return kInf;
  const float footprint = lattice_length * std::min(range_[p], range_[q]);
  const float len = (offset_[p] - offset_[q]).norm();
  // A point at the viewpoint has no footprint: any edge to it is a jump.
  return footprint > 0.0f ? len * inv_pixel_angle_ / footprint : kInf;
}

bool
OrganizedGridCore::build(std::uint32_t width, std::uint32_t height,
                         std::vector<std::uint32_t>&& vertex,
                         std::vector<Eigen::Vector3f>&& position,
                         const Eigen::Vector3f& viewpoint)
{
  clear();
  width_ = width;
  height_ = height;
  vertex_ = std::move(vertex);
  offset_ = std::move(position);
  const std::size_t n = vertex_.size();
  range_.assign(n, 0.0f);
  for (std::size_t p = 0; p < n; ++p)
    if (vertex_[p] != kNone) {
      offset_[p] -= viewpoint;
      range_[p] = offset_[p].norm();
    }

  // Angular pixel spacing: median chord between the unit rays of lattice neighbours
  // (row and column neighbours pooled), per pixel of lattice distance. Neighbours at
  // distance 1 when there are any, else 2, else 3 (a lattice sparser than the finest
  // step). O(W·H) with nth_element.
  std::vector<float> chords;
  chords.reserve(n);
  for (std::uint32_t d = 1; d <= 3 && chords.empty(); ++d) {
    const auto chord = [&](std::size_t p, std::size_t q) {
      if (vertex_[p] == kNone || vertex_[q] == kNone || range_[p] <= 0.0f
          || range_[q] <= 0.0f)
        return;
      chords.push_back((offset_[p] / range_[p] - offset_[q] / range_[q]).norm()
                       / static_cast<float>(d));
    };
    for (std::uint32_t r = 0; r < height_; ++r)
      for (std::uint32_t c = 0; c < width_; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * width_ + c;
        if (c + d < width_)
          chord(p, p + d);
        if (r + d < height_)
          chord(p, p + static_cast<std::size_t>(d) * width_);
      }
  }
  if (chords.empty()) {
    PCL_ERROR("[pcl_consensus::OrganizedGridSampler::prepare] No two pixels within 3 "
              "rows or columns of the %u x %u lattice hold points; nothing to "
              "triangulate.\n",
              width_, height_);
    clear();
    return false;
  }
  auto mid = chords.begin() + static_cast<std::ptrdiff_t>(chords.size() / 2);
  std::nth_element(chords.begin(), mid, chords.end());
  pixel_angle_ = *mid;
  if (!(pixel_angle_ > 0.0)) {
    PCL_ERROR("[pcl_consensus::OrganizedGridSampler::prepare] Neighbouring pixels see "
              "the same direction (median angle 0): not a depth image from the "
              "viewpoint.\n");
    clear();
    return false;
  }
  inv_pixel_angle_ = static_cast<float>(1.0 / pixel_angle_);

  // Step-1 edge ratios, shared by every step-1 sample.
  right_.assign(n, kInf);
  down_.assign(n, kInf);
  main_.assign(n, kInf);
  anti_.assign(n, kInf);
  for (std::uint32_t r = 0; r < height_; ++r)
    for (std::uint32_t c = 0; c < width_; ++c) {
      const std::uint32_t p = r * width_ + c;
      if (c + 1 < width_)
        right_[p] = edgeRatio(p, p + 1, 1.0f);
      if (r + 1 < height_)
        down_[p] = edgeRatio(p, p + width_, 1.0f);
      if (c + 1 < width_ && r + 1 < height_) {
        main_[p] = edgeRatio(p, p + width_ + 1, kSqrt2);
        anti_[p] = edgeRatio(p + 1, p + width_, kSqrt2);
      }
    }

  // The winding that faces the viewpoint: majority over the lattice triangles
  // (r, c), (r, c+d), (r+d, c) (d = 1, else 2, else 3), each facing o when
  // det(a − o, b − o, c − o) < 0. A majority, not a per-triangle test, so that grazing
  // triangles cannot break the mesh's consistent orientation.
  std::size_t facing = 0, away = 0;
  for (std::uint32_t d = 1; d <= 3 && facing + away == 0; ++d)
    for (std::uint32_t r = 0; r + d < height_; ++r)
      for (std::uint32_t c = 0; c + d < width_; ++c) {
        const std::uint32_t p = r * width_ + c, q = p + d, t = p + d * width_;
        if (vertex_[p] == kNone || vertex_[q] == kNone || vertex_[t] == kNone)
          continue;
        const float det = offset_[p].dot(offset_[q].cross(offset_[t]));
        facing += det < 0.0f;
        away += det > 0.0f;
      }
  flipped_ = away > facing;
  return true;
}

void
OrganizedGridCore::emit(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                        Triangles& out) const
{
  if (flipped_)
    out.emplace_back(vertex_[a], vertex_[c], vertex_[b]);
  else
    out.emplace_back(vertex_[a], vertex_[b], vertex_[c]);
}

void
OrganizedGridCore::emitQuad(const std::array<std::uint32_t, 4>& q, unsigned mask,
                            Triangles& out) const
{
  if (mask & 1u)
    emit(q[0], q[1], q[2], out);
  if (mask & 2u)
    emit(q[1], q[3], q[2], out);
  if (mask & 4u)
    emit(q[0], q[1], q[3], out);
  if (mask & 8u)
    emit(q[0], q[3], q[2], out);
}

template <typename F>
void
OrganizedGridCore::forEachQuad(unsigned s, F&& f) const
{
  if (s == 1) {
    // Quad (r, c): a = (r, c), b = (r, c+1), c = (r+1, c), d = (r+1, c+1). Anti-diagonal
    // b-c gives T1 = (a, b, c), T2 = (b, d, c); the main diagonal a-d gives T3 = (a, b,
    // d), T4 = (a, d, c). All four are wound the same way in the image. A missing corner
    // makes its edges infinite, so its triangles fail every test.
    for (std::uint32_t r = 0; r + 1 < height_; ++r) {
      const std::uint32_t row = r * width_;
      for (std::uint32_t c = 0; c + 1 < width_; ++c) {
        const std::uint32_t a = row + c, b = a + 1, cc = a + width_, d = cc + 1;
        const float t1 = std::max({right_[a], down_[a], anti_[a]});
        const float t2 = std::max({down_[b], right_[cc], anti_[a]});
        const float t3 = std::max({right_[a], down_[b], main_[a]});
        const float t4 = std::max({main_[a], right_[cc], down_[a]});
        f(std::array<std::uint32_t, 4>{a, b, cc, d}, std::array<float, 4>{t1, t2, t3, t4},
          anti_[a], main_[a]);
      }
    }
    return;
  }
  const float ls = static_cast<float>(s), ld = ls * kSqrt2;
  for (std::uint32_t r = 0; r + s < height_; r += s) {
    for (std::uint32_t c = 0; c + s < width_; c += s) {
      const std::uint32_t a = r * width_ + c, b = a + s, cc = a + s * width_, d = cc + s;
      const bool va = vertex_[a] != kNone, vb = vertex_[b] != kNone,
                 vc = vertex_[cc] != kNone, vd = vertex_[d] != kNone;
      if (va + vb + vc + vd < 3)
        continue;
      // Valid pixels other than the corners in each triangle's closed footprint: T1 =
      // (a, b, c) is dr + dc ≤ s, T2 = (b, d, c) dr + dc ≥ s, T3 = (a, b, d) dr ≤ dc,
      // T4 = (a, d, c) dr ≥ dc. O(s²) per quad, so O(W·H) per sample.
      bool e1 = true, e2 = true, e3 = true, e4 = true;
      for (unsigned dr = 0; dr <= s && (e1 || e2 || e3 || e4); ++dr)
        for (unsigned dc = 0; dc <= s; ++dc) {
          const bool corner = (dr == 0 || dr == s) && (dc == 0 || dc == s);
          if (corner || vertex_[a + dr * width_ + dc] == kNone)
            continue;
          e1 = e1 && dr + dc > s;
          e2 = e2 && dr + dc < s;
          e3 = e3 && dr > dc;
          e4 = e4 && dr < dc;
        }
      if (!(e1 || e2 || e3 || e4))
        continue;
      const float ab = edgeRatio(a, b, ls), ac = edgeRatio(a, cc, ls),
                  bd = edgeRatio(b, d, ls), cd = edgeRatio(cc, d, ls),
                  bc = edgeRatio(b, cc, ld), ad = edgeRatio(a, d, ld);
      const float t1 = e1 ? std::max({ab, ac, bc}) : kInf;
      const float t2 = e2 ? std::max({bd, cd, bc}) : kInf;
      const float t3 = e3 ? std::max({ab, bd, ad}) : kInf;
      const float t4 = e4 ? std::max({ad, cd, ac}) : kInf;
      f(std::array<std::uint32_t, 4>{a, b, cc, d}, std::array<float, 4>{t1, t2, t3, t4},
        bc, ad);
    }
  }
}

void
OrganizedGridCore::generate(unsigned step, float tau, bool alternate,
                            Triangles& out) const
{
  if (vertex_.empty() || step == 0)
    return;
  if (step == 1)
    out.reserve(out.size() + 2 * static_cast<std::size_t>(width_) * height_);
  forEachQuad(step, [&](const std::array<std::uint32_t, 4>& q,
                        const std::array<float, 4>& t, float anti, float main) {
    emitQuad(q, quadMask(t, anti, main, tau, alternate), out);
  });
}

void
OrganizedGridCore::vote(const std::vector<unsigned>& steps,
                        const std::vector<float>& ratios, bool alternate,
                        std::vector<VotedTriangle>& out, VoteScratch& scratch) const
{
  out.clear();
  std::vector<VotedTriangle>& found = scratch.found;
  found.clear();
  if (vertex_.empty() || ratios.empty())
    return;
  const float largest = *std::max_element(ratios.begin(), ratios.end());
  // The samples of one step value (a repeated step votes its samples again).
  std::vector<unsigned> distinct(steps.begin(), steps.end());
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  std::uint32_t max_votes = 0;
  for (const unsigned s : distinct) {
    if (s == 0)
      continue;
    const auto repeats
      = static_cast<std::uint32_t>(std::count(steps.begin(), steps.end(), s));
    forEachQuad(s, [&](const std::array<std::uint32_t, 4>& q,
                       const std::array<float, 4>& t, float anti, float main) {
      std::uint32_t votes[4] = {0, 0, 0, 0};
      const auto count = [&](unsigned mask) {
        for (int k = 0; k < 4; ++k)
          votes[k] += (mask >> k) & 1u;
      };
      for (const float tau : ratios)
        count(quadMask(t, anti, main, tau, false));
      if (alternate)
        count(quadMask(t, anti, main, largest, true));
      static constexpr int corners[4][3] = {{0, 1, 2}, {1, 3, 2}, {0, 1, 3}, {0, 3, 2}};
      for (int k = 0; k < 4; ++k) {
        if (votes[k] == 0)
          continue;
        const std::uint32_t a = vertex_[q[corners[k][0]]], b = vertex_[q[corners[k][1]]],
                            c = vertex_[q[corners[k][2]]];
        const Triangle tri = flipped_ ? Triangle(a, c, b) : Triangle(a, b, c);
        const std::uint32_t v = votes[k] * repeats;
        max_votes = std::max(max_votes, v);
        found.push_back({tri.canonical(), v});
      }
    });
  }
  // Key order: a counting sort over the smallest vertex, then the few keys of each
  // vertex (≤ ~12) by insertion; then votes descending, stably. O(V + C · max votes).
  std::uint32_t nv = 0;
  for (const VotedTriangle& c : found)
    nv = std::max(nv, c.triangle.v[0] + 1);
  std::vector<std::uint32_t>& bucket = scratch.bucket;
  bucket.assign(static_cast<std::size_t>(nv) + 1, 0);
  for (const VotedTriangle& c : found)
    ++bucket[c.triangle.v[0] + 1];
  for (std::uint32_t v = 0; v < nv; ++v)
    bucket[v + 1] += bucket[v];
  out.resize(found.size());
  for (const VotedTriangle& c : found)
    out[bucket[c.triangle.v[0]]++] = c;
  // bucket[v] is now the end of vertex v's keys (the start of v + 1's).
  std::uint32_t begin = 0;
  for (std::uint32_t v = 0; v < nv; ++v) {
    const std::uint32_t end = bucket[v];
    for (std::uint32_t i = begin + 1; i < end; ++i) {
      const VotedTriangle x = out[i];
      std::uint32_t j = i;
      for (; j > begin && x.triangle < out[j - 1].triangle; --j)
        out[j] = out[j - 1];
      out[j] = x;
    }
    begin = end;
  }
  if (max_votes > 1) {
    found.swap(out);
    out.clear();
    for (std::uint32_t v = max_votes; v >= 1; --v)
      for (const VotedTriangle& c : found)
        if (c.votes == v)
          out.push_back(c);
  }
}

} // namespace detail
} // namespace pcl_consensus

#ifndef PCL_NO_PRECOMPILE
#include "samplers/impl/organized_grid_sampler.hpp"

#include <pcl/impl/instantiate.hpp>
#include <pcl/point_types.h>

// Explicit instantiation for the normal-bearing point types (docs/design.md §6); other
// types use the header-only path with PCL_NO_PRECOMPILE.
PCL_INSTANTIATE(OrganizedGridSampler,
                (pcl::PointNormal)(pcl::PointXYZRGBNormal)(pcl::PointXYZINormal))
#endif
