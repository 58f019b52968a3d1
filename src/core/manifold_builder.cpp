/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/manifold_builder.h>

#include <algorithm>
#include <cassert>

namespace pcl_consensus {

namespace {
/** The arc of t seen from its vertex in slot i: (next, previous). */
inline void
arcAt(const Triangle& t, int i, VertexIndex& v, VertexIndex& x, VertexIndex& y)
{
  v = t.v[i];
  x = t.v[(i + 1) % 3];
  y = t.v[(i + 2) % 3];
}

inline bool
sameVertexSet(const Triangle& a, const Triangle& b)
{
  return b.contains(a.v[0]) && b.contains(a.v[1]) && b.contains(a.v[2]);
}
} // namespace

void
ManifoldBuilder::reset(std::size_t num_vertices)
{
  fans_.assign(num_vertices, VertexFan{});
  overflow_.clear();
  multi_fans_.clear();
  triangles_.clear();
}

bool
ManifoldBuilder::attachFast(const VertexFan& fan, VertexIndex p, VertexIndex q, Ends& out,
                            Fan& state)
{
  // One open fan or none, one new arc p -> q: the hot path of classify() and add().
  out = {fan.first, fan.last};
  state = fan.state;
  if (fan.state == Fan::Closed)
    return false;
  if (fan.state == Fan::Empty) {
    out = {p, q};
    state = Fan::Open;
    return true;
  }
  const bool at_back = p == fan.last;
  const bool at_front = q == fan.first;
  if (at_back && at_front)
    state = Fan::Closed;
  else if (at_back)
    out.last = q;
  else if (at_front)
    out.first = p;
  else
    return false; // a second fan: bow-tie
  return true;
}

bool
ManifoldBuilder::attach(FanSet& f, VertexIndex p, VertexIndex q, bool allow_new)
{
  if (f.closed)
    return false;
  int i = -1, j = -1;
  for (int k = 0; k < f.count; ++k) {
    if (f.ends[k].last == p)
      i = k;
    if (f.ends[k].first == q)
      j = k;
  }
  if (i >= 0 && j >= 0) {
    if (i == j) { // closes the fan: only if it is the vertex's only one
      if (f.count != 1)
        return false;
      f.closed = true;
      return true;
    }
    const Ends joined{f.ends[i].first, f.ends[j].last};
    f.ends[std::min(i, j)] = joined;
    f.ends[std::max(i, j)] = f.ends[--f.count];
    return true;
  }
  if (i >= 0)
    f.ends[i].last = q;
  else if (j >= 0)
    f.ends[j].first = p;
  else if (f.count == 0 || (allow_new && f.count < kMaxFans))
    f.ends[f.count++] = {p, q};
  else
    return false; // a new separate fan: bow-tie
  return true;
}

void
ManifoldBuilder::loadFans(VertexIndex v, FanSet& f) const
{
  const VertexFan& r = fans_[v];
  f.closed = r.state == Fan::Closed;
  if (r.multi) {
    const std::vector<Ends>& list = multi_fans_.at(v);
    f.count = static_cast<int>(list.size());
    std::copy(list.begin(), list.end(), f.ends);
  } else {
    f.count = r.state == Fan::Empty ? 0 : 1;
    f.ends[0] = {r.first, r.last};
  }
}

void
ManifoldBuilder::storeFans(VertexIndex v, const FanSet& f)
{
  VertexFan& r = fans_[v];
  r.state = f.closed ? Fan::Closed : (f.count == 0 ? Fan::Empty : Fan::Open);
  if (f.count > 1) {
    r.multi = true;
    multi_fans_[v].assign(f.ends, f.ends + f.count);
    return;
  }
  if (r.multi) {
    r.multi = false;
    multi_fans_.erase(v);
  }
  r.first = f.ends[0].first;
  r.last = f.ends[0].last;
}

bool
ManifoldBuilder::mergeAt(VertexIndex v, const Corner* arcs, int n, bool allow_new,
                         FanSet& out) const
{
  loadFans(v, out);
  if (n == 1)
    return attach(out, arcs[0].x, arcs[0].y, allow_new);
  // Two arcs: one chain when they share an edge at v, else two separate fragments.
  const Corner& a = arcs[0];
  const Corner& b = arcs[1];
  if (a.y == b.x && b.y == a.x)
    return false; // the faces are each other's reverse around this vertex
  if (a.y == b.x)
    return attach(out, a.x, b.y, allow_new);
  if (b.y == a.x)
    return attach(out, b.x, a.y, allow_new);
  // Separate fragments each attach on their own; the order does not change the result.
  return attach(out, a.x, a.y, allow_new) && attach(out, b.x, b.y, allow_new);
}

bool
ManifoldBuilder::edgeTestsAt(const Triangle& t, int i, bool& shares_edge) const
{
  VertexIndex v, x, y;
  arcAt(t, i, v, x, y);
  // t has v->x and y->v. A face (v, cx, cy) of M has v->cx and cy->v.
  return forEachCorner(v, [&](VertexIndex cx, VertexIndex cy) {
    if (cx == x || cy == y)
      return false; // same-direction edge: orientation clash (or an interior edge)
    if (cx == y && cy == x)
      return false; // t is in M with the opposite orientation
    if (cy == x || cx == y)
      shares_edge = true;
    return true;
  });
}

Classification
ManifoldBuilder::classify(const Triangle& t) const
{
  Classification r;
  if (t.isDegenerate())
    return r;
  for (int i = 0; i < 3; ++i) {
    assert(t.v[i] < fans_.size());
    if (fans_[t.v[i]].state == Fan::Closed)
      return r; // interior vertex
  }
  for (int i = 0; i < 3; ++i)
    if (!edgeTestsAt(t, i, r.shares_edge))
      return r;
  for (int i = 0; i < 3; ++i) {
    VertexIndex v, x, y;
    arcAt(t, i, v, x, y);
    bool ok;
    if (!fans_[v].multi) {
      Ends ends;
      Fan state;
      ok = attachFast(fans_[v], x, y, ends, state);
    } else {
      const Corner arc{x, y, kNoCorner};
      FanSet merged;
      ok = mergeAt(v, &arc, 1, false, merged);
    }
    if (!ok) {
      ++r.fan_failures;
      r.fan_failure_vertex = v;
    }
  }
  r.status = r.fan_failures ? AddStatus::NotYet : AddStatus::Addable;
  return r;
}

bool
ManifoldBuilder::compatibleWithM(const Triangle& t) const
{
  if (t.isDegenerate())
    return false;
  bool shares = false;
  for (int i = 0; i < 3; ++i) {
    assert(t.v[i] < fans_.size());
    if (fans_[t.v[i]].state == Fan::Closed || !edgeTestsAt(t, i, shares))
      return false;
  }
  return true;
}

template <typename F>
bool
ManifoldBuilder::forEachVertexArcs(const Triangle* tris, int n, F&& f)
{
  // Every vertex of the union once, with its arcs from both faces.
  for (int t = 0; t < n; ++t)
    for (int i = 0; i < 3; ++i) {
      const VertexIndex v = tris[t].v[i];
      if (t == 1 && tris[0].contains(v))
        continue;
      Corner arcs[2];
      int m = 0;
      for (int s = 0; s < n; ++s)
        for (int j = 0; j < 3; ++j)
          if (tris[s].v[j] == v)
            arcs[m++] = Corner{tris[s].v[(j + 1) % 3], tris[s].v[(j + 2) % 3], kNoCorner};
      if (!f(v, arcs, m))
        return false;
    }
  return true;
}

bool
ManifoldBuilder::canMergeAll(const Triangle* tris, int n, bool allow_new) const
{
  return forEachVertexArcs(tris, n, [&](VertexIndex v, const Corner* arcs, int m) {
    FanSet merged;
    return mergeAt(v, arcs, m, allow_new, merged);
  });
}

void
ManifoldBuilder::applyAll(const Triangle* tris, int n, bool allow_new)
{
  forEachVertexArcs(tris, n, [&](VertexIndex v, const Corner* arcs, int m) {
    FanSet merged;
    const bool ok = mergeAt(v, arcs, m, allow_new, merged);
    assert(ok);
    (void)ok;
    storeFans(v, merged);
    for (int k = 0; k < m; ++k)
      pushCorner(v, arcs[k].x, arcs[k].y);
    return true;
  });
  triangles_.insert(triangles_.end(), tris, tris + n);
}

bool
ManifoldBuilder::canAddPair(const Triangle& t1, const Triangle& t2) const
{
  if (sameVertexSet(t1, t2) || !compatibleWithM(t1) || !compatibleWithM(t2))
    return false;
  for (int i = 0; i < 3; ++i)
    if (t1.hasDirectedEdge(t2.v[i], t2.v[(i + 1) % 3]))
      return false; // the two clash with each other
  const Triangle both[2] = {t1, t2};
  return canMergeAll(both, 2, false);
}

void
ManifoldBuilder::pushCorner(VertexIndex v, VertexIndex x, VertexIndex y)
{
  VertexFan& r = fans_[v];
  if (r.count < kInline) {
    r.x[r.count] = x;
    r.y[r.count] = y;
    ++r.count;
    return;
  }
  overflow_.push_back(Corner{x, y, r.overflow});
  r.overflow = static_cast<std::uint32_t>(overflow_.size() - 1);
}

void
ManifoldBuilder::add(const Triangle& t)
{
  assert(classify(t).status == AddStatus::Addable);
  if (fans_[t.v[0]].multi || fans_[t.v[1]].multi || fans_[t.v[2]].multi) {
    applyAll(&t, 1, false);
    return;
  }
  for (int i = 0; i < 3; ++i) {
    VertexIndex v, x, y;
    arcAt(t, i, v, x, y);
    Ends ends;
    Fan state;
    const bool ok = attachFast(fans_[v], x, y, ends, state);
    assert(ok);
    (void)ok;
    fans_[v].first = ends.first;
    fans_[v].last = ends.last;
    fans_[v].state = state;
    pushCorner(v, x, y);
  }
  triangles_.push_back(t);
}

void
ManifoldBuilder::addPair(const Triangle& t1, const Triangle& t2)
{
  assert(canAddPair(t1, t2));
  const Triangle both[2] = {t1, t2};
  applyAll(both, 2, false);
}

bool
ManifoldBuilder::addConstraint(const Triangle& t)
{
  if (!compatibleWithM(t) || !canMergeAll(&t, 1, true))
    return false;
  applyAll(&t, 1, true);
  return true;
}

bool
ManifoldBuilder::hasDirectedEdge(VertexIndex a, VertexIndex b) const
{
  return !forEachCorner(a, [b](VertexIndex x, VertexIndex) { return x != b; });
}

bool
ManifoldBuilder::contains(const Triangle& t) const
{
  return !forEachCorner(
    t.v[0], [&t](VertexIndex x, VertexIndex y) { return !(x == t.v[1] && y == t.v[2]); });
}

int
ManifoldBuilder::getNumberOfFans(VertexIndex v) const
{
  const VertexFan& r = fans_[v];
  if (r.multi)
    return static_cast<int>(multi_fans_.at(v).size());
  return r.state == Fan::Empty ? 0 : 1;
}

std::vector<VertexIndex>
ManifoldBuilder::getFanNeighbors(VertexIndex v) const
{
  std::vector<VertexIndex> ring;
  const VertexFan& f = fans_[v];
  if (f.state == Fan::Empty)
    return ring;
  VertexIndex cur = f.state == Fan::Open ? f.first : f.x[0];
  const VertexIndex start = cur;
  ring.push_back(cur);
  for (;;) {
    bool found = false;
    forEachCorner(v, [&](VertexIndex x, VertexIndex y) {
      if (x != cur)
        return true;
      cur = y;
      found = true;
      return false;
    });
    if (!found || cur == start)
      break;
    ring.push_back(cur);
  }
  return ring;
}

} // namespace pcl_consensus
