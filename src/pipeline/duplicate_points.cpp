/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "pipeline/duplicate_points.h"

#include <cmath>
#include <cstring>
#include <unordered_map>

namespace pcl_consensus {

namespace {

std::uint64_t
cellKey(std::int64_t x, std::int64_t y, std::int64_t z)
{
  // 21 bits per axis (wrapping): a collision only costs a distance test.
  const auto m = [](std::int64_t v) { return static_cast<std::uint64_t>(v) & 0x1fffffu; };
  return (m(x) << 42) | (m(y) << 21) | m(z);
}

} // namespace

std::size_t
findDuplicatePoints(const std::vector<Eigen::Vector3f>& points, double tolerance,
                    std::vector<std::uint32_t>& representative)
{
  representative.resize(points.size());
  std::size_t repeats = 0;
  if (!(tolerance > 0.0)) { // exact duplicates only
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> seen;
    for (std::uint32_t i = 0; i < points.size(); ++i) {
      representative[i] = i;
      const Eigen::Vector3f& p = points[i];
      std::uint32_t bits[3];
      for (int a = 0; a < 3; ++a)
        std::memcpy(&bits[a], &p[a], sizeof(float));
      std::vector<std::uint32_t>& bucket
        = seen[(std::uint64_t(bits[0]) * 0x9e3779b97f4a7c15ull)
               ^ (std::uint64_t(bits[1]) << 21) ^ bits[2]];
      for (const std::uint32_t j : bucket)
        if (points[j] == p) {
          representative[i] = j;
          break;
        }
      if (representative[i] == i)
        bucket.push_back(i);
      else
        ++repeats;
    }
    return repeats;
  }
  // A flat hash grid of the representatives: open addressing over the cell keys, each
  // cell's points an intrusive list in insertion (= index) order. The cells and the
  // points in them are visited exactly as a map of per-cell vectors would visit them,
  // without a node and a vector allocation per point (that was ~40% of a depth frame's
  // whole app run). Cost: 27 probes per point, 24 bytes per point.
  const double cell = tolerance;
  const double t2 = tolerance * tolerance;
  constexpr std::uint64_t kEmpty = ~std::uint64_t(0); // cellKey() never sets bit 63
  constexpr std::uint32_t kNone = ~std::uint32_t(0);
  std::size_t capacity = 16;
  while (capacity < 2 * points.size())
    capacity <<= 1;
  const std::size_t mask = capacity - 1;
  std::vector<std::uint64_t> keys(capacity, kEmpty);
  std::vector<std::uint32_t> head(capacity, kNone), tail(capacity, kNone);
  std::vector<std::uint32_t> next(points.size(), kNone);
  const auto slot = [&](std::uint64_t key) {
    std::size_t h = static_cast<std::size_t>((key * 0x9e3779b97f4a7c15ull) >> 20) & mask;
    while (keys[h] != kEmpty && keys[h] != key)
      h = (h + 1) & mask;
    return h;
  };
  for (std::uint32_t i = 0; i < points.size(); ++i) {
    representative[i] = i;
    const Eigen::Vector3f& p = points[i];
    const std::int64_t cx = static_cast<std::int64_t>(std::floor(p.x() / cell));
    const std::int64_t cy = static_cast<std::int64_t>(std::floor(p.y() / cell));
    const std::int64_t cz = static_cast<std::int64_t>(std::floor(p.z() / cell));
    for (std::int64_t dx = -1; dx <= 1 && representative[i] == i; ++dx)
      for (std::int64_t dy = -1; dy <= 1 && representative[i] == i; ++dy)
        for (std::int64_t dz = -1; dz <= 1 && representative[i] == i; ++dz) {
          const std::size_t h = slot(cellKey(cx + dx, cy + dy, cz + dz));
          for (std::uint32_t j = keys[h] == kEmpty ? kNone : head[h]; j != kNone;
               j = next[j])
            if ((points[j] - p).cast<double>().squaredNorm() <= t2) {
              representative[i] = j;
              break;
            }
        }
    if (representative[i] != i) {
      ++repeats;
      continue;
    }
    const std::uint64_t key = cellKey(cx, cy, cz);
    const std::size_t h = slot(key);
    if (keys[h] == kEmpty) {
      keys[h] = key;
      head[h] = i;
    } else
      next[tail[h]] = i;
    tail[h] = i;
  }
  return repeats;
}

} // namespace pcl_consensus
