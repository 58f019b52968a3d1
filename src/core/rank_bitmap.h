/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace pcl_consensus {

/** \brief A set of ranks in [0, n) with O(log64 n) insert, erase and "smallest member".
 *
 * The extractor keeps its addable candidates here: the smallest rank is the reference
 * algorithm's "first addable candidate". Levels of 64-bit words: bit j of a word at level
 * l+1 says word j of level l is non-zero, so first() reads one word per level (3 levels
 * cover 262,144 ranks, 4 cover 16.7 M). Flat arrays, no allocation after construction.
 */
class RankBitmap
{
public:
  static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();

  explicit RankBitmap(std::size_t n = 0) { reset(n); }

  /** \brief Empty set over [0, n). */
  void reset(std::size_t n)
  {
    levels_.clear();
    std::size_t words = (n + 63) / 64;
    do {
      levels_.emplace_back(words == 0 ? 1 : words, 0);
      words = (words + 63) / 64;
    } while (levels_.back().size() > 1);
  }

  void insert(std::size_t i)
  {
    for (std::vector<std::uint64_t>& level : levels_) {
      std::uint64_t& w = level[i >> 6];
      const bool was_empty = w == 0;
      w |= std::uint64_t{1} << (i & 63);
      if (!was_empty)
        return;
      i >>= 6;
    }
  }

  void erase(std::size_t i)
  {
    for (std::vector<std::uint64_t>& level : levels_) {
      std::uint64_t& w = level[i >> 6];
      w &= ~(std::uint64_t{1} << (i & 63));
      if (w != 0)
        return;
      i >>= 6;
    }
  }

  bool contains(std::size_t i) const { return (levels_[0][i >> 6] >> (i & 63)) & 1u; }

  /** \brief Smallest member, or npos when empty. */
  std::size_t first() const
  {
    if (levels_.back()[0] == 0)
      return npos;
    std::size_t i = 0;
    for (std::size_t l = levels_.size(); l-- > 0;)
      i = (i << 6) | static_cast<std::size_t>(__builtin_ctzll(levels_[l][i]));
    return i;
  }

private:
  std::vector<std::vector<std::uint64_t>> levels_;
};

} // namespace pcl_consensus
