/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include <pcl_consensus/manifold_builder.h>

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
  triangles_.clear();
}

bool
ManifoldBuilder::mergeFan(const VertexFan& fan, const Corner* arcs, int n, VertexFan& out)
{
  out.first = fan.first;
  out.last = fan.last;
  out.state = fan.state;
  if (fan.state == Fan::Closed)
    return false;
  // Reduce the new arcs to fragments: chains of new faces around the vertex.
  VertexIndex p1 = arcs[0].x, q1 = arcs[0].y, p2 = 0, q2 = 0;
  bool two_fragments = false;
  if (n == 2) {
    const Corner& a = arcs[0];
    const Corner& b = arcs[1];
    if (a.y == b.x && b.y == a.x)
      return false; // the faces are each other's reverse around this vertex
    if (a.y == b.x) {
      p1 = a.x;
      q1 = b.y;
    } else if (b.y == a.x) {
      p1 = b.x;
      q1 = a.y;
    } else {
      two_fragments = true;
      p2 = b.x;
      q2 = b.y;
    }
  }
  if (!two_fragments) {
    if (fan.state == Fan::Empty) {
      out.first = p1;
      out.last = q1;
      out.state = Fan::Open;
      return true;
    }
    const bool at_back = p1 == fan.last;
    const bool at_front = q1 == fan.first;
    if (at_back && at_front)
      out.state = Fan::Closed;
    else if (at_back)
      out.last = q1;
    else if (at_front)
      out.first = p1;
    else
      return false; // a second fan: bow-tie
    return true;
  }
  // Two separate fragments must fill both ends of an open fan.
  if (fan.state == Fan::Empty)
    return false;
  if (p1 == fan.last && q2 == fan.first) {
    out.first = p2;
    out.last = q1;
    return true;
  }
  if (p2 == fan.last && q1 == fan.first) {
    out.first = p1;
    out.last = q2;
    return true;
  }
  return false;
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
    const Corner arc{x, y, kNoCorner};
    VertexFan merged;
    if (!mergeFan(fans_[v], &arc, 1, merged)) {
      ++r.fan_failures;
      r.fan_failure_vertex = v;
    }
  }
  r.status = r.fan_failures ? AddStatus::NotYet : AddStatus::Addable;
  return r;
}

bool
ManifoldBuilder::canAddPair(const Triangle& t1, const Triangle& t2) const
{
  if (t1.isDegenerate() || t2.isDegenerate() || sameVertexSet(t1, t2))
    return false;
  for (const Triangle* t : {&t1, &t2}) {
    bool shares = false;
    for (int i = 0; i < 3; ++i) {
      assert(t->v[i] < fans_.size());
      if (fans_[t->v[i]].state == Fan::Closed || !edgeTestsAt(*t, i, shares))
        return false;
    }
  }
  for (int i = 0; i < 3; ++i)
    if (t1.hasDirectedEdge(t2.v[i], t2.v[(i + 1) % 3]))
      return false; // the two clash with each other
  // Every vertex of the union must end with one fan.
  for (const Triangle* t : {&t1, &t2})
    for (int i = 0; i < 3; ++i) {
      const VertexIndex v = t->v[i];
      if (t == &t2 && t1.contains(v))
        continue; // already merged with both arcs
      Corner arcs[2];
      int n = 0;
      for (const Triangle* s : {&t1, &t2})
        for (int j = 0; j < 3; ++j)
          if (s->v[j] == v)
            arcs[n++] = Corner{s->v[(j + 1) % 3], s->v[(j + 2) % 3], kNoCorner};
      VertexFan merged;
      if (!mergeFan(fans_[v], arcs, n, merged))
        return false;
    }
  return true;
}

void
ManifoldBuilder::commit(VertexIndex v, const VertexFan& merged, VertexIndex x,
                        VertexIndex y)
{
  VertexFan& r = fans_[v];
  r.first = merged.first;
  r.last = merged.last;
  r.state = merged.state;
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
  for (int i = 0; i < 3; ++i) {
    VertexIndex v, x, y;
    arcAt(t, i, v, x, y);
    const Corner arc{x, y, kNoCorner};
    VertexFan merged;
    const bool ok = mergeFan(fans_[v], &arc, 1, merged);
    assert(ok);
    (void)ok;
    commit(v, merged, x, y);
  }
  triangles_.push_back(t);
}

void
ManifoldBuilder::addPair(const Triangle& t1, const Triangle& t2)
{
  assert(canAddPair(t1, t2));
  // Merge every vertex's fan with all its new arcs, then record the corners.
  for (const Triangle* t : {&t1, &t2})
    for (int i = 0; i < 3; ++i) {
      const VertexIndex v = t->v[i];
      if (t == &t2 && t1.contains(v))
        continue;
      Corner arcs[2];
      int n = 0;
      for (const Triangle* s : {&t1, &t2})
        for (int j = 0; j < 3; ++j)
          if (s->v[j] == v)
            arcs[n++] = Corner{s->v[(j + 1) % 3], s->v[(j + 2) % 3], kNoCorner};
      VertexFan merged;
      const bool ok = mergeFan(fans_[v], arcs, n, merged);
      assert(ok);
      (void)ok;
      for (int a = 0; a < n; ++a)
        commit(v, merged, arcs[a].x, arcs[a].y);
    }
  triangles_.push_back(t1);
  triangles_.push_back(t2);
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
