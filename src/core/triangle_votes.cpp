/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/parallel.h"
#include <pcl_consensus/triangle_votes.h>

#include <algorithm>
#include <limits>
#include <utility>

namespace pcl_consensus {

namespace {
// An empty slot holds a degenerate key, which is never stored.
constexpr VertexIndex kEmptySlot = std::numeric_limits<VertexIndex>::max();
const Triangle kEmpty{kEmptySlot, kEmptySlot, kEmptySlot};

bool
isEmpty(const Triangle& t)
{
  return t.v[0] == kEmptySlot && t.v[1] == kEmptySlot;
}

bool
byCandidateOrder(const VotedTriangle& a, const VotedTriangle& b)
{
  if (a.votes != b.votes)
    return a.votes > b.votes;
  return a.triangle < b.triangle;
}
} // namespace

void
TriangleVotes::addSample(const Triangles& sample)
{
  // A sample counts a triangle once: its slot remembers the last sample that voted for
  // it, so a repeat within this sample is skipped. O(m) expected, no sort (which was
  // ~10% of a ball-pivoting sample's cost on 300k triangles).
  const std::uint32_t stamp = ++stamp_;
  for (const Triangle& t : sample) {
    if (t.isDegenerate())
      continue;
    if (2 * (size_ + 1) > keys_.size())
      grow();
    const Triangle key = t.canonical();
    const std::size_t s = findSlot(key);
    if (isEmpty(keys_[s])) {
      keys_[s] = key;
      ++size_;
    } else if (stamps_[s] == stamp)
      continue;
    stamps_[s] = stamp;
    max_votes_ = std::max(max_votes_, ++counts_[s]);
  }
  ++samples_;
}

void
TriangleVotes::merge(const TriangleVotes& other)
{
  if (&other == this)
    return;
  for (std::size_t i = 0; i < other.keys_.size(); ++i)
    if (!isEmpty(other.keys_[i]))
      addVotes(other.keys_[i], other.counts_[i]);
  samples_ += other.samples_;
}

void
TriangleVotes::merge(TriangleVotes&& other)
{
  if (&other == this)
    return;
  // Counts, keys and stamps move as they are; the slot layout differs from what a merge
  // into an empty table builds, which nothing reads (the candidate order is strict).
  if (size_ == 0 && samples_ == 0)
    std::swap(*this, other);
  else
    merge(static_cast<const TriangleVotes&>(other));
}

std::size_t
TriangleVotes::findSlot(const Triangle& key) const
{
  // Linear probing; capacity is a power of two and the table is never more than half
  // full, so the probe ends at the key or at an empty slot.
  const std::size_t mask = keys_.size() - 1;
  std::size_t i = TriangleHash{}(key)&mask;
  while (!isEmpty(keys_[i]) && keys_[i] != key)
    i = (i + 1) & mask;
  return i;
}

void
TriangleVotes::grow()
{
  std::vector<Triangle> old_keys(keys_.empty() ? 1024 : keys_.size() * 2, kEmpty);
  std::vector<std::uint32_t> old_counts(old_keys.size(), 0);
  std::vector<std::uint32_t> old_stamps(old_keys.size(), 0);
  old_keys.swap(keys_);
  old_counts.swap(counts_);
  old_stamps.swap(stamps_);
  for (std::size_t i = 0; i < old_keys.size(); ++i)
    if (!isEmpty(old_keys[i])) {
      const std::size_t s = findSlot(old_keys[i]);
      keys_[s] = old_keys[i];
      counts_[s] = old_counts[i];
      stamps_[s] = old_stamps[i];
    }
}

void
TriangleVotes::addVotes(const Triangle& key, std::uint32_t count)
{
  if (2 * (size_ + 1) > keys_.size())
    grow();
  const std::size_t s = findSlot(key);
  if (isEmpty(keys_[s])) {
    keys_[s] = key;
    ++size_;
  }
  counts_[s] += count;
  max_votes_ = std::max(max_votes_, counts_[s]);
}

std::uint32_t
TriangleVotes::getVotes(const Triangle& t) const
{
  if (t.isDegenerate() || keys_.empty())
    return 0;
  const std::size_t s = findSlot(t.canonical());
  return isEmpty(keys_[s]) ? 0 : counts_[s];
}

float
TriangleVotes::getFrequency(const Triangle& t) const
{
  return max_votes_ == 0
           ? 0.0f
           : static_cast<float>(getVotes(t)) / static_cast<float>(max_votes_);
}

std::vector<VotedTriangle>
TriangleVotes::getCandidates(unsigned threads) const
{
  // Keys are unique, so the candidate order is strict: sorting chunks on their own and
  // merging them gives the one sorted sequence, for any team. Chunk c holds the keys of
  // slot range c (≥ 64 Ki candidates per chunk on average).
  const int team = omp_in_parallel() ? 1 : threadCount(threads, size_ >> 16);
  if (team == 1) {
    std::vector<VotedTriangle> out;
    out.reserve(size_);
    for (std::size_t i = 0; i < keys_.size(); ++i)
      if (!isEmpty(keys_[i]))
        out.push_back({keys_[i], counts_[i]});
    std::sort(out.begin(), out.end(), byCandidateOrder);
    return out;
  }
  const auto chunks = static_cast<std::size_t>(team);
  const std::size_t slots = keys_.size();
  std::vector<std::size_t> bound(chunks + 1, 0);
#pragma omp parallel for num_threads(team) schedule(static, 1)
  for (int c = 0; c < team; ++c) {
    std::size_t count = 0;
    for (std::size_t i = slots * c / chunks; i < slots * (c + 1) / chunks; ++i)
      count += !isEmpty(keys_[i]);
    bound[static_cast<std::size_t>(c) + 1] = count;
  }
  for (std::size_t c = 0; c < chunks; ++c)
    bound[c + 1] += bound[c];
  std::vector<VotedTriangle> out(bound[chunks]);
  const auto at = [](std::vector<VotedTriangle>& v, std::size_t i) {
    return v.begin() + static_cast<std::ptrdiff_t>(i);
  };
#pragma omp parallel for num_threads(team) schedule(static, 1)
  for (int c = 0; c < team; ++c) {
    std::size_t w = bound[static_cast<std::size_t>(c)];
    for (std::size_t i = slots * c / chunks; i < slots * (c + 1) / chunks; ++i)
      if (!isEmpty(keys_[i]))
        out[w++] = {keys_[i], counts_[i]};
    std::sort(at(out, bound[static_cast<std::size_t>(c)]),
              at(out, bound[static_cast<std::size_t>(c) + 1]), byCandidateOrder);
  }
  // Pairwise merges, each level's merges in parallel, ping-ponging between two buffers.
  std::vector<VotedTriangle> other(out.size());
  for (std::size_t width = 1; width < chunks; width *= 2) {
    const auto pairs = static_cast<int>((chunks + 2 * width - 1) / (2 * width));
#pragma omp parallel for num_threads(std::min(team, pairs)) schedule(static, 1)
    for (int p = 0; p < pairs; ++p) {
      const auto q = static_cast<std::size_t>(p);
      const std::size_t lo = bound[std::min(2 * width * q, chunks)];
      const std::size_t mid = bound[std::min(2 * width * q + width, chunks)];
      const std::size_t hi = bound[std::min(2 * width * (q + 1), chunks)];
      std::merge(at(out, lo), at(out, mid), at(out, mid), at(out, hi), at(other, lo),
                 byCandidateOrder);
    }
    out.swap(other);
  }
  return out;
}

Triangles
TriangleVotes::getThresholdMesh(double r) const
{
  Triangles out;
  for (const VotedTriangle& c : getCandidates())
    if (static_cast<double>(c.votes) > r)
      out.push_back(c.triangle);
  return out;
}

Triangles
TriangleVotes::getThresholdMeshNormalized(double r) const
{
  return getThresholdMesh(r * static_cast<double>(max_votes_));
}

void
TriangleVotes::clear()
{
  keys_.clear();
  counts_.clear();
  stamps_.clear();
  stamp_ = 0;
  size_ = 0;
  samples_ = 0;
  max_votes_ = 0;
}

} // namespace pcl_consensus
