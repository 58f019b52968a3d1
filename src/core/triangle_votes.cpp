/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/triangle_votes.h>

#include <algorithm>
#include <limits>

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
TriangleVotes::getCandidates() const
{
  std::vector<VotedTriangle> out;
  out.reserve(size_);
  for (std::size_t i = 0; i < keys_.size(); ++i)
    if (!isEmpty(keys_[i]))
      out.push_back({keys_[i], counts_[i]});
  std::sort(out.begin(), out.end(), byCandidateOrder);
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
