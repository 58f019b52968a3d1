/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#include "core/triangle_clash_filter.h"
#include <pcl_consensus/consensus_extractor.h>

#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include "consensus_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using namespace pcl_consensus;
using geometry::ClashType;

namespace {

/** Positions and triangles built together. */
struct Soup
{
  std::vector<Eigen::Vector3f> p;
  Triangles t;

  /** Append a sheet of nx×ny quads at o + i·du + j·dv (fresh vertex indices), two
   * counter-clockwise triangles per quad; random diagonals when \a rng is given, each
   * vertex moved by up to \a noise along \a dn. Returns the index of its first triangle.
   */
  std::size_t addSheet(const Eigen::Vector3f& o, const Eigen::Vector3f& du,
                       const Eigen::Vector3f& dv, int nx, int ny,
                       std::mt19937* rng = nullptr, float noise = 0.0f,
                       const Eigen::Vector3f& dn = Eigen::Vector3f::UnitZ())
  {
    const std::size_t first = t.size();
    const auto base = static_cast<VertexIndex>(p.size());
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i)
        p.push_back(o + static_cast<float>(i) * du + static_cast<float>(j) * dv
                    + (rng ? noise * u(*rng) : 0.0f) * dn);
    auto id
      = [&](int i, int j) { return base + static_cast<VertexIndex>(j * (nx + 1) + i); };
    std::bernoulli_distribution diag(0.5);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const VertexIndex a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1),
                          d = id(i, j + 1);
        if (rng && diag(*rng)) {
          t.push_back({a, b, d});
          t.push_back({b, c, d});
        } else {
          t.push_back({a, b, c});
          t.push_back({a, c, d});
        }
      }
    return first;
  }

  VertexIndex add(float x, float y, float z)
  {
    p.emplace_back(x, y, z);
    return static_cast<VertexIndex>(p.size() - 1);
  }

  std::vector<VotedTriangle> voted(std::uint32_t votes = 1) const
  {
    std::vector<VotedTriangle> out;
    for (const Triangle& x : t)
      out.push_back({x, votes});
    return out;
  }
};

bool
acceptOne(TriangleClashFilter& f, const Triangle& t)
{
  return f.accept(&t, 1);
}

/** Independent brute force: does t clash with any of m[0..n)? */
bool
clashesWithAny(const Triangle& t, const Triangles& m,
               const std::vector<Eigen::Vector3f>& p,
               double fold = geometry::kDefaultFoldAngle)
{
  for (std::size_t i = 0; i < m.size(); ++i)
    if (geometry::classifyClash(t, m[i], p, fold) != ClashType::None)
      return true;
  return false;
}

/** Random soup: sheets (some crossing, some noisy) plus random triangles over nearby
 * vertices, so that every kind of pair (disjoint, crossing, shared vertex/edge, fold,
 * duplicate) occurs. */
Soup
randomSoup(unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Soup s;
  const int sheets = 1 + static_cast<int>(seed % 3);
  for (int k = 0; k < sheets; ++k) {
    const Eigen::Vector3f o(u(rng) * 2.0f, u(rng) * 2.0f, u(rng) - 0.5f);
    const Eigen::Vector3f axis
      = Eigen::Vector3f(u(rng) - 0.5f, u(rng) - 0.5f, 2.0f * u(rng)).normalized();
    const Eigen::Vector3f du = axis.unitOrthogonal() * (0.15f + 0.1f * u(rng));
    const Eigen::Vector3f dv = axis.cross(du);
    s.addSheet(o, du, dv, 6 + static_cast<int>(seed % 5), 6, &rng, 0.02f, axis);
  }
  // Random triangles over vertices with nearby indices (local, often sharing).
  const auto nv = static_cast<VertexIndex>(s.p.size());
  std::uniform_int_distribution<VertexIndex> base(0, nv - 1);
  std::uniform_int_distribution<int> off(-12, 12);
  for (int i = 0; i < 150; ++i) {
    const long a = base(rng);
    auto clampv = [nv](long x) {
      return static_cast<VertexIndex>(std::min<long>(std::max<long>(x, 0), nv - 1));
    };
    const Triangle t(clampv(a), clampv(a + off(rng)), clampv(a + off(rng)));
    if (!t.isDegenerate())
      s.t.push_back(t);
  }
  // A few exact duplicates and folds of sheet triangles.
  for (int i = 0; i < 5; ++i)
    s.t.push_back(s.t[static_cast<std::size_t>(base(rng)) % s.t.size()].flipped());
  std::shuffle(s.t.begin(), s.t.end(), rng);
  return s;
}

} // namespace

// ---------------------------------------------------------------- TriangleBoxGrid

TEST(TriangleBoxGrid, QueryListsEveryOverlappingBoxOnce)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 10.0f), size(0.0f, 0.5f), big(0.0f, 6.0f);
  for (const std::size_t max_cells : {std::size_t(512), std::size_t(8)}) {
    std::vector<TriangleBox> boxes(600);
    TriangleBoxGrid grid;
    grid.setMaxCellsPerBox(max_cells);
    grid.reset(0.4, Eigen::Vector3d(0, 0, 0));
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        boxes[i].min[k] = u(rng);
        boxes[i].max[k] = boxes[i].min[k] + (i % 50 == 0 ? big(rng) : size(rng));
      }
      grid.insert(static_cast<std::uint32_t>(i), boxes[i]);
    }
    EXPECT_EQ(grid.size(), boxes.size());
    std::vector<std::uint32_t> out;
    for (int q = 0; q < 300; ++q) {
      TriangleBox box;
      for (int k = 0; k < 3; ++k) {
        box.min[k] = u(rng);
        box.max[k] = box.min[k] + (q % 30 == 0 ? big(rng) : size(rng));
      }
      grid.query(box, out);
      std::vector<std::uint32_t> sorted = out;
      std::sort(sorted.begin(), sorted.end());
      ASSERT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end())
        << "an id listed twice";
      for (std::size_t i = 0; i < boxes.size(); ++i) {
        bool overlap = true;
        for (int k = 0; k < 3; ++k)
          overlap &= boxes[i].min[k] <= box.max[k] && box.min[k] <= boxes[i].max[k];
        if (overlap) {
          ASSERT_TRUE(std::binary_search(sorted.begin(), sorted.end(), i))
            << "box " << i << " missed (max cells " << max_cells << ")";
        }
      }
    }
  }
}

// ---------------------------------------------------------------- filter unit tests

TEST(TriangleClashFilter, AcceptsEveryTriangleOfAProperMesh)
{
  std::mt19937 rng(1);
  Soup s;
  s.addSheet({0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, 30, 30, &rng, 0.01f);
  // A bent strip (quarter cylinder) elsewhere, sharp but proper dihedrals.
  const std::size_t first = s.t.size();
  const auto base = static_cast<VertexIndex>(s.p.size());
  for (int j = 0; j <= 10; ++j)
    for (int i = 0; i <= 20; ++i) {
      const float a = 1.5707963f * static_cast<float>(j) / 10.0f;
      s.p.emplace_back(5.0f + 0.1f * static_cast<float>(i), std::cos(a), std::sin(a));
    }
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 20; ++i) {
      const VertexIndex a = base + static_cast<VertexIndex>(j * 21 + i);
      s.t.push_back({a, a + 1, a + 22});
      s.t.push_back({a, a + 22, a + 21});
    }
  ASSERT_GT(s.t.size(), first);
  TriangleClashFilter filter(s.p);
  filter.reset(s.voted());
  for (const Triangle& t : s.t) {
    ASSERT_TRUE(acceptOne(filter, t)) << t[0] << " " << t[1] << " " << t[2];
    filter.insert(t);
  }
  EXPECT_EQ(filter.getNumberOfRejections(), 0u);
  EXPECT_EQ(filter.getMesh().size(), s.t.size());
  EXPECT_EQ(countClashingFacesBruteForce(s.p, s.t), 0u);
  // ~O(1) per call: a few tens of pair tests per triangle, not O(|M|).
  EXPECT_LT(filter.getNumberOfPairTests(), 40u * s.t.size());
}

TEST(TriangleClashFilter, AcceptsEveryTriangleOfAClosedSphere)
{
  // UV spheres: thin sliver fans at the poles, every dihedral near 180°, float positions;
  // once exact and once with radial noise of 20% of the ring spacing.
  for (const float noise : {0.0f, 0.2f}) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<Eigen::Vector3f> p;
    const int rings = 40, cols = 80;
    const float spacing = 3.14159265f / static_cast<float>(rings + 1);
    auto radius = [&]() { return 1.0f + noise * spacing * u(rng); };
    p.emplace_back(0.0f, 0.0f, radius());
    p.emplace_back(0.0f, 0.0f, -radius());
    for (int r = 0; r < rings; ++r)
      for (int c = 0; c < cols; ++c) {
        const float th = spacing * static_cast<float>(r + 1);
        const float ph = 6.2831853f * static_cast<float>(c) / static_cast<float>(cols);
        p.push_back(radius()
                    * Eigen::Vector3f(std::sin(th) * std::cos(ph),
                                      std::sin(th) * std::sin(ph), std::cos(th)));
      }
    std::mt19937 tri_rng(3);
    const Triangles tris = test::sphereTriangulation(rings, cols, tri_rng, 0.0);
    EXPECT_EQ(test::checkMesh(tris), "");
    TriangleClashFilter filter(p);
    std::vector<VotedTriangle> voted;
    for (const Triangle& t : tris)
      voted.push_back({t, 1});
    filter.reset(voted);
    std::size_t rejected = 0;
    for (const Triangle& t : tris) {
      if (acceptOne(filter, t))
        filter.insert(t);
      else
        ++rejected;
    }
    EXPECT_EQ(rejected, 0u) << "noise " << noise;
    EXPECT_EQ(countClashingFaces(p, tris), 0u) << "noise " << noise;
  }
}

TEST(TriangleClashFilter, RejectsIntersectionsOverlapsAndFolds)
{
  Soup s;
  s.addSheet({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 10, 10); // vertices 0..120, z = 0
  const Triangles sheet = s.t;
  // Vertex (i, j) of the sheet has index j*11 + i; (10, 5) is on its boundary x = 10.
  const VertexIndex b0 = 5 * 11 + 10, b1 = 6 * 11 + 10, inner = 5 * 11 + 5;
  const VertexIndex d = s.add(5.5f, 5.5f, -1), e = s.add(5.5f, 5.5f, 1),
                    f = s.add(6.5f, 4.0f, 0.3f); // crossing
  const VertexIndex g = s.add(50, 50, 5), h = s.add(51, 50, 5), i = s.add(50, 51, 5);
  const VertexIndex out = s.add(11, 5.5f, 0);       // beyond boundary
  const VertexIndex in = s.add(9.5f, 5.5f, 0.001f); // folded back inside
  const VertexIndex w1 = s.add(5.7f, 5.2f, 0.0f), w2 = s.add(5.2f, 5.7f, 0.0f);
  const VertexIndex o1 = s.add(11, 6.5f, 0), o2 = s.add(10.5f, 5.6f, 0.002f);

  TriangleClashFilter filter(s.p);
  EXPECT_EQ(filter.getClassName(), "TriangleClashFilter");
  filter.reset(s.voted());
  for (const Triangle& t : sheet) {
    ASSERT_TRUE(acceptOne(filter, t));
    filter.insert(t);
  }
  EXPECT_FALSE(acceptOne(filter, {d, e, f}));
  EXPECT_EQ(filter.getLastClash(), ClashType::Intersection);
  EXPECT_TRUE(acceptOne(filter, {g, h, i}));
  // Boundary edge b0->b1 is used by the sheet as b0->b1; a proper neighbour runs b1->b0.
  EXPECT_TRUE(acceptOne(filter, {b1, b0, out}));
  // Folded back over the boundary triangle (and so overlapping its neighbours too).
  EXPECT_FALSE(acceptOne(filter, {b1, b0, in}));
  EXPECT_NE(filter.getLastClash(), ClashType::None);
  const Triangle boundary
    = *std::find_if(sheet.begin(), sheet.end(),
                    [&](const Triangle& t) { return t.hasDirectedEdge(b0, b1); });
  EXPECT_EQ(geometry::classifyClash(boundary, {b1, b0, in}, s.p), ClashType::Fold);
  // Sharing an interior vertex and lying on the sheet around it.
  EXPECT_FALSE(acceptOne(filter, {inner, w1, w2}));
  EXPECT_EQ(filter.getLastClash(), ClashType::SharedVertexOverlap);
  EXPECT_FALSE(acceptOne(filter, sheet[7].flipped()));
  EXPECT_EQ(filter.getLastClash(), ClashType::Duplicate);

  // Pairs sharing edge b1-out: with o1 on the far side the pair is flat; with o2 on b0's
  // side (0.1° above) each is fine alone but folded onto the other.
  const Triangle p1(b1, b0, out), p2(b1, out, o1), p3(out, b1, o2);
  const Triangle ok_pair[2] = {p1, p2};
  EXPECT_TRUE(filter.accept(ok_pair, 2));
  EXPECT_TRUE(acceptOne(filter, p3));
  const Triangle folded_pair[2] = {p1, p3};
  EXPECT_FALSE(filter.accept(folded_pair, 2));
  EXPECT_EQ(filter.getLastClash(), ClashType::Fold);
  const Triangle crossing_pair[2] = {p1, {d, e, f}};
  EXPECT_FALSE(filter.accept(crossing_pair, 2));

  // Bad input: rejected, never a crash.
  const std::size_t rejections = filter.getNumberOfRejections();
  EXPECT_FALSE(filter.accept(nullptr, 1));
  EXPECT_FALSE(filter.accept(ok_pair, 0));
  EXPECT_FALSE(filter.accept(ok_pair, 3));
  EXPECT_FALSE(acceptOne(filter, {0, 1, 100000}));
  EXPECT_EQ(filter.getNumberOfRejections(), rejections + 4);
  const std::size_t before = filter.getMesh().size();
  filter.insert({0, 1, 100000}); // ignored
  EXPECT_EQ(filter.getMesh().size(), before);

  // reset() empties M.
  filter.reset(s.voted());
  EXPECT_TRUE(filter.getMesh().empty());
  EXPECT_TRUE(acceptOne(filter, {d, e, f}));
  EXPECT_EQ(filter.getNumberOfRejections(), 0u);
}

TEST(TriangleClashFilter, NonFinitePositionsAreRejected)
{
  Soup s;
  s.add(0, 0, 0);
  s.add(1, 0, 0);
  s.add(std::nanf(""), 0, 0);
  s.add(0, 1, 0);
  TriangleClashFilter filter(s.p);
  filter.reset({});
  EXPECT_FALSE(acceptOne(filter, {0, 1, 2}));
  EXPECT_TRUE(acceptOne(filter, {0, 1, 3}));
  filter.insert({0, 1, 2});
  EXPECT_TRUE(filter.getMesh().empty());
}

TEST(TriangleClashFilter, LargeTrianglesAreStillFound)
{
  // Cells far smaller than the triangles: every box exceeds the per-box cell limit and
  // takes the large-box path, on both the insert and the query side.
  Soup s;
  s.addSheet({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 6, 6);
  const Triangles sheet = s.t;
  const VertexIndex d = s.add(2.5f, 2.5f, -1), e = s.add(2.5f, 2.5f, 1),
                    f = s.add(3.5f, 1, 0.3f);
  const VertexIndex g = s.add(-50, -50, 0.5f), h = s.add(80, -50, 0.5f),
                    i = s.add(0, 80, 0.5f);
  const VertexIndex j = s.add(-50, 3.3f, -50), k = s.add(80, 3.3f, -50),
                    l = s.add(0, 3.3f, 80);
  TriangleClashFilter filter(s.p);
  filter.setCellSize(0.01);
  filter.reset(s.voted());
  EXPECT_DOUBLE_EQ(filter.getEffectiveCellSize(), 0.01);
  for (const Triangle& t : sheet) {
    ASSERT_TRUE(acceptOne(filter, t));
    filter.insert(t);
  }
  EXPECT_FALSE(acceptOne(filter, {d, e, f}));
  EXPECT_TRUE(acceptOne(filter, {g, h, i}));  // huge, parallel above the sheet
  EXPECT_FALSE(acceptOne(filter, {j, k, l})); // huge, vertical through the sheet
  filter.insert({g, h, i});
  const VertexIndex m = s.add(10, 10, 0), n = s.add(10, 10, 1), o = s.add(11, 10, 1);
  TriangleClashFilter filter2(s.p); // positions changed: a new filter
  filter2.setCellSize(0.5);
  filter2.reset({});
  filter2.insert({g, h, i});
  EXPECT_FALSE(acceptOne(filter2, {m, n, o})); // small, crossing the huge one
  EXPECT_TRUE(acceptOne(filter2, sheet[0]));
}

TEST(TriangleClashFilter, SettersAndDefaults)
{
  Soup s;
  s.addSheet({0, 0, 0}, {0.5f, 0, 0}, {0, 0.5f, 0}, 4, 4);
  TriangleClashFilter filter(s.p);
  EXPECT_DOUBLE_EQ(filter.getFoldAngle(), geometry::kDefaultFoldAngle);
  EXPECT_DOUBLE_EQ(filter.getCellSize(), 0.0);
  EXPECT_DOUBLE_EQ(filter.getCellSizeFactor(), 2.0);
  filter.reset(s.voted());
  // Mean edge of the sheet: (0.5 + 0.5 + 0.5·√2) / 3.
  const double mean = (1.0 + 0.5 * std::sqrt(2.0)) / 3.0;
  EXPECT_NEAR(filter.getEffectiveCellSize(), 2.0 * mean, 1e-6);
  filter.setCellSizeFactor(3.0);
  filter.reset(s.voted());
  EXPECT_NEAR(filter.getEffectiveCellSize(), 3.0 * mean, 1e-6);
  filter.setCellSizeFactor(-1.0); // invalid: back to the default
  EXPECT_DOUBLE_EQ(filter.getCellSizeFactor(), 2.0);
  filter.setCellSize(0.25);
  filter.reset(s.voted());
  EXPECT_DOUBLE_EQ(filter.getEffectiveCellSize(), 0.25);
  filter.setFoldAngle(0.1);
  EXPECT_DOUBLE_EQ(filter.getFoldAngle(), 0.1);
  filter.setFoldAngle(-1.0);
  EXPECT_DOUBLE_EQ(filter.getFoldAngle(), 0.0);
  filter.setFoldAngle(4.0);
  EXPECT_DOUBLE_EQ(filter.getFoldAngle(), 1.5707963267948966);
}

TEST(TriangleClashFilter, FromPointCloud)
{
  pcl::PointCloud<pcl::PointNormal> cloud;
  for (int i = 0; i < 5; ++i) {
    pcl::PointNormal p;
    p.x = static_cast<float>(i);
    p.y = 2.0f * static_cast<float>(i);
    p.z = -1.0f;
    cloud.push_back(p);
  }
  TriangleClashFilter filter(cloud);
  ASSERT_EQ(filter.getPositions().size(), 5u);
  EXPECT_EQ(filter.getPositions()[3], Eigen::Vector3f(3, 6, -1));
  TriangleFilter::Ptr as_base = std::make_shared<TriangleClashFilter>(cloud);
  EXPECT_EQ(as_base->getClassName(), "TriangleClashFilter");
}

// ---------------------------------------------------------------- property tests

TEST(TriangleClashFilter, GreedyDecisionsEqualBruteForceOnRandomSoups)
{
  std::size_t total_rejected = 0, total_accepted = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    const Soup s = randomSoup(seed);
    TriangleClashFilter filter(s.p);
    if (seed % 4 == 1)
      filter.setCellSize(0.01); // everything on the large-box path
    if (seed % 4 == 2)
      filter.setCellSize(100.0); // one cell
    if (seed % 4 == 3)
      filter.setFoldAngle(0.0);
    filter.reset(s.voted());
    const double fold = filter.getFoldAngle();
    Triangles m;
    for (const Triangle& t : s.t) {
      const bool brute = !clashesWithAny(t, m, s.p, fold);
      ASSERT_EQ(acceptOne(filter, t), brute) << "seed " << seed << ", |M| " << m.size();
      if (brute) {
        filter.insert(t);
        m.push_back(t);
        ++total_accepted;
      } else
        ++total_rejected;
    }
    ASSERT_EQ(countClashingFacesBruteForce(s.p, m, nullptr, fold), 0u) << "seed " << seed;
  }
  EXPECT_GT(total_rejected, 500u);
  EXPECT_GT(total_accepted, 2000u);
}

TEST(TriangleClashFilter, ClashTableDecisionsEqualTheLazyFilterAndBruteForce)
{
  // Same decisions with and without the table, against the brute force, on every path:
  // candidates by id, the id-free accept() of an ear, a wrong id, foreign insert()s,
  // pairs.
  std::size_t rejected = 0, accepted = 0, pairs = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    const Soup s = randomSoup(seed);
    const std::vector<VotedTriangle> cands = s.voted();
    TriangleClashFilter lazy(s.p), table(s.p);
    table.setThreads(2);
    table.setMaxTableCandidatesPerFace(std::numeric_limits<double>::infinity());
    for (TriangleClashFilter* f : {&lazy, &table}) {
      if (seed % 4 == 1)
        f->setCellSize(0.01);
      if (seed % 4 == 2)
        f->setCellSize(100.0);
      if (seed % 4 == 3)
        f->setFoldAngle(0.0);
      f->reset(cands);
    }
    ASSERT_FALSE(lazy.hasClashTable());
    ASSERT_TRUE(table.hasClashTable());
    const double fold = lazy.getFoldAngle();
    std::vector<std::uint32_t> order(cands.size());
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = static_cast<std::uint32_t>(i);
    std::mt19937 rng(seed + 100);
    std::shuffle(order.begin(), order.end(), rng);
    Triangles m;
    for (std::size_t step = 0; step < order.size(); ++step) {
      const std::uint32_t id = order[step];
      const Triangle& t = cands[id].triangle;
      if (step % 11 == 3 && step + 1 < order.size()) { // a pair, not added
        const std::uint32_t ids[2] = {id, order[step + 1]};
        const Triangle both[2] = {t, cands[ids[1]].triangle};
        const bool brute = !geometry::trianglesClash(both[0], both[1], s.p, fold)
                           && !clashesWithAny(both[0], m, s.p, fold)
                           && !clashesWithAny(both[1], m, s.p, fold);
        ASSERT_EQ(lazy.accept(both, 2), brute) << "seed " << seed;
        ASSERT_EQ(table.acceptCandidates(both, ids, 2), brute) << "seed " << seed;
        ++pairs;
      }
      const bool brute = !clashesWithAny(t, m, s.p, fold);
      ASSERT_EQ(lazy.accept(&t, 1), brute) << "seed " << seed << ", |M| " << m.size();
      const std::uint32_t wrong = (id + 1) % static_cast<std::uint32_t>(cands.size());
      const bool by_table = step % 5 == 0    ? table.accept(&t, 1)
                            : step % 13 == 0 ? table.acceptCandidates(&t, &wrong, 1)
                                             : table.acceptCandidates(&t, &id, 1);
      ASSERT_EQ(by_table, brute) << "seed " << seed << ", |M| " << m.size();
      if (!brute) {
        EXPECT_NE(table.getLastClash(), ClashType::None);
        ++rejected;
        continue;
      }
      ++accepted;
      m.push_back(t);
      lazy.insert(t);
      if (step % 7 == 0)
        table.insert(t); // foreign: tested through the grid from now on
      else
        table.insertCandidate(t, id);
    }
    EXPECT_EQ(table.getMesh(), m);
  }
  EXPECT_GT(rejected, 500u);
  EXPECT_GT(accepted, 2000u);
  EXPECT_GT(pairs, 300u);
}

TEST(CountClashingFaces, GridEqualsBruteForceOnRandomSoups)
{
  std::size_t total = 0, faces = 0;
  for (unsigned seed = 100; seed < 160; ++seed) {
    Soup s = randomSoup(seed);
    if (seed % 20 == 0) { // invalid faces are skipped by both (one PCL_WARN each)
      s.t.push_back({0, 0, 1});
      s.t.push_back({0, 1, static_cast<VertexIndex>(s.p.size() + 5)});
    }
    const double fold = seed % 3 == 0 ? 0.0 : geometry::kDefaultFoldAngle;
    std::vector<std::uint8_t> brute_flags, grid_flags;
    const std::size_t brute = countClashingFacesBruteForce(s.p, s.t, &brute_flags, fold);
    for (const double cell : {0.0, 0.003, 0.05, 50.0}) {
      const std::size_t grid = countClashingFaces(s.p, s.t, &grid_flags, fold, cell);
      ASSERT_EQ(grid, brute) << "seed " << seed << ", cell " << cell;
      ASSERT_EQ(grid_flags, brute_flags) << "seed " << seed << ", cell " << cell;
    }
    total += brute;
    faces += s.t.size();
  }
  EXPECT_GT(total, faces / 10);     // the soups do clash ...
  EXPECT_LT(total, faces * 9 / 10); // ... but not everywhere
}

TEST(CountClashingFaces, ThreadsGiveTheSameFlags)
{
  // 40 soups side by side (~10k faces, enough for several threads' chunks): the flags
  // of 2 and 3 threads equal one thread's, which equal the brute force per soup above.
  Soup all;
  for (unsigned seed = 0; seed < 40; ++seed) {
    const Soup s = randomSoup(200 + seed);
    const auto base = static_cast<VertexIndex>(all.p.size());
    const Eigen::Vector3f shift(3.0f * static_cast<float>(seed % 8),
                                3.0f * static_cast<float>(seed / 8), 0.0f);
    for (const Eigen::Vector3f& p : s.p)
      all.p.push_back(p + shift);
    for (const Triangle& t : s.t)
      all.t.push_back({t.v[0] + base, t.v[1] + base, t.v[2] + base});
  }
  ASSERT_GT(all.t.size(), 8192u);
  std::vector<std::uint8_t> one, many;
  const std::size_t n1
    = countClashingFaces(all.p, all.t, &one, geometry::kDefaultFoldAngle, 0.0, 1);
  EXPECT_GT(n1, all.t.size() / 10);
  for (const unsigned threads : {2u, 3u, 0u}) {
    EXPECT_EQ(
      countClashingFaces(all.p, all.t, &many, geometry::kDefaultFoldAngle, 0.0, threads),
      n1)
      << threads << " threads";
    EXPECT_EQ(many, one) << threads << " threads";
  }
}

TEST(TriangleBoxGrid, ConstQueryWithOwnStampsEqualsQuery)
{
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 5.0f), size(0.0f, 0.4f);
  TriangleBoxGrid grid;
  grid.reset(0.3, Eigen::Vector3d(0, 0, 0));
  for (std::uint32_t i = 0; i < 400; ++i) {
    TriangleBox b;
    for (int k = 0; k < 3; ++k) {
      b.min[k] = u(rng);
      b.max[k] = b.min[k] + size(rng);
    }
    grid.insert(i, b);
  }
  TriangleBoxGrid::QueryStamps stamps;
  std::vector<std::uint32_t> a, b;
  for (int q = 0; q < 200; ++q) {
    TriangleBox box;
    for (int k = 0; k < 3; ++k) {
      box.min[k] = u(rng);
      box.max[k] = box.min[k] + size(rng);
    }
    grid.query(box, a);
    static_cast<const TriangleBoxGrid&>(grid).query(box, b, stamps);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    ASSERT_EQ(a, b) << "query " << q;
  }
}

TEST(CountClashingFaces, CrossingSheetsAndEdgeCases)
{
  Soup s;
  s.addSheet({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 10, 10);
  EXPECT_EQ(countClashingFaces(s.p, s.t), 0u);
  EXPECT_EQ(countClashingFaces(s.p, {}), 0u);
  EXPECT_EQ(countClashingFaces({}, s.t), 0u); // every face out of range: skipped
  s.addSheet({0.3f, 5.4f, -4}, {1, 0, 0}, {0, 0.6f, 0.8f}, 10, 10);
  std::vector<std::uint8_t> flags;
  const std::size_t n = countClashingFaces(s.p, s.t, &flags);
  EXPECT_EQ(n, countClashingFacesBruteForce(s.p, s.t));
  ASSERT_EQ(flags.size(), s.t.size());
  // The second sheet crosses the first along y ≈ 8.4: one strip of faces on each.
  EXPECT_GT(n, 20u);
  EXPECT_LT(n, 100u);
}

// ---------------------------------------------------------------- with the extractor

namespace {

/** Two planar triangulated grids crossing each other at 53°, distinct vertex indices,
 * generic placement (no vertex of one on the other). */
Soup
crossingSheets(int n)
{
  Soup s;
  const float step = 20.0f / static_cast<float>(n);
  s.addSheet({0, 0, 0}, {step, 0, 0}, {0, step, 0}, n, n);
  s.addSheet({0.37f, 4.1f, -9.3f}, {step, 0, 0}, {0, 0.6f * step, 0.8f * step}, n, n);
  return s;
}

} // namespace

TEST(ClashRejection, CrossingSheetsGiveANonIntersectingLargeMesh)
{
  const Soup s = crossingSheets(20);
  const std::vector<VotedTriangle> soup = s.voted(3);
  ASSERT_GT(countClashingFacesBruteForce(s.p, s.t), 0u) << "the soup must clash";

  // Option off: the plain extractor's result, which stacks both sheets (clashes).
  ConsensusExtractor plain;
  Triangles off;
  std::vector<float> off_scores;
  ASSERT_TRUE(plain.extract(soup, off, off_scores));
  EXPECT_EQ(test::checkMesh(off), "");
  EXPECT_GT(countClashingFacesBruteForce(s.p, off), 0u);

  // Option on.
  ConsensusExtractor ex;
  auto filter = std::make_shared<TriangleClashFilter>(s.p);
  ex.setFilter(filter);
  Triangles on;
  std::vector<float> scores;
  ASSERT_TRUE(ex.extract(soup, on, scores));
  EXPECT_EQ(test::checkMesh(on), "");
  EXPECT_EQ(countClashingFacesBruteForce(s.p, on), 0u) << "no clashing pair";
  EXPECT_EQ(countClashingFaces(s.p, on), 0u);
  EXPECT_GT(ex.getStats().filtered, 0u);
  // Still a large mesh: everything but a strip along the crossing line.
  EXPECT_GE(on.size(), s.t.size() * 9 / 10) << on.size() << " of " << s.t.size();
  EXPECT_LT(on.size(), s.t.size());
  EXPECT_EQ(filter->getMesh().size(), on.size());

  // Removing the filter again restores the plain result exactly (nothing sticky).
  ex.setFilter(nullptr);
  Triangles again;
  ASSERT_TRUE(ex.extract(soup, again, scores));
  EXPECT_EQ(again, off);
}

TEST(ClashRejection, SmallCrossingSheetsMatchTheReferenceWithAndWithoutFilter)
{
  const Soup s = crossingSheets(8);
  const std::vector<VotedTriangle> soup = s.voted(2);
  for (const bool with_filter : {false, true}) {
    ConsensusExtractor ex;
    if (with_filter)
      ex.setFilter(std::make_shared<TriangleClashFilter>(s.p));
    Triangles fast;
    std::vector<float> fast_scores;
    ASSERT_TRUE(ex.extract(soup, fast, fast_scores));

    ConsensusExtractor ref_cfg;
    if (with_filter)
      ref_cfg.setFilter(std::make_shared<TriangleClashFilter>(s.p));
    test::ReferenceExtractor ref(ref_cfg);
    std::vector<float> ref_scores;
    const Triangles slow = ref.run(test::rankCandidates(soup, ref_cfg), ref_scores);
    EXPECT_EQ(fast, slow) << "filter " << with_filter;
    EXPECT_EQ(test::checkMesh(fast), "");
    if (with_filter)
      EXPECT_EQ(countClashingFacesBruteForce(s.p, fast), 0u);
    else
      EXPECT_GT(countClashingFacesBruteForce(s.p, fast), 0u);
  }
}

TEST(ClashRejection, InterleavedNoisyScanLayers)
{
  // Two scans of one plane: independent samplings, z noise larger than their offset, so
  // the two triangulations intersect each other everywhere (docs/design.md §4.3: stacked
  // sheets).
  std::mt19937 rng(21);
  Soup s;
  s.addSheet({0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, 20, 20, &rng, 0.01f);
  s.addSheet({0.05f, 0.043f, 0.002f}, {0.1f, 0, 0}, {0, 0.1f, 0}, 20, 20, &rng, 0.01f);
  const std::vector<VotedTriangle> soup = s.voted(2);
  ASSERT_GT(countClashingFacesBruteForce(s.p, s.t), s.t.size() / 4);
  ConsensusExtractor ex;
  ex.setFilter(std::make_shared<TriangleClashFilter>(s.p));
  Triangles out;
  std::vector<float> scores;
  ASSERT_TRUE(ex.extract(soup, out, scores));
  EXPECT_EQ(test::checkMesh(out), "");
  EXPECT_EQ(countClashingFacesBruteForce(s.p, out), 0u);
  EXPECT_GE(out.size(), s.t.size() * 45 / 100); // about one layer's worth
  // Without the filter the stack is kept.
  ConsensusExtractor plain;
  ASSERT_TRUE(plain.extract(soup, out, scores));
  EXPECT_GT(countClashingFacesBruteForce(s.p, out), out.size() / 4);
}

TEST(ClashRejection, FilterIsNeutralWhenNothingClashes)
{
  // Parallel sheets 0.3 apart and a noisy one: the filter must veto nothing.
  std::mt19937 rng(5);
  Soup s;
  s.addSheet({0, 0, 0}, {0.5f, 0, 0}, {0, 0.5f, 0}, 16, 16, &rng, 0.02f);
  s.addSheet({0, 0, 0.3f}, {0.5f, 0, 0}, {0, 0.5f, 0}, 16, 16, &rng, 0.02f);
  s.addSheet({20, 0, 0}, {0.5f, 0, 0}, {0, 0.5f, 0}, 16, 16, &rng, 0.1f);
  ASSERT_EQ(countClashingFacesBruteForce(s.p, s.t), 0u);
  const std::vector<VotedTriangle> soup = s.voted();
  ConsensusExtractor plain, ex;
  ex.setFilter(std::make_shared<TriangleClashFilter>(s.p));
  Triangles a, b;
  std::vector<float> sa, sb;
  ASSERT_TRUE(plain.extract(soup, a, sa));
  ASSERT_TRUE(ex.extract(soup, b, sb));
  EXPECT_EQ(a, b);
  EXPECT_EQ(ex.getStats().filtered, 0u);
  EXPECT_EQ(a.size(), s.t.size());
}

TEST(ClashRejection, TheClashTableGivesTheSameMesh)
{
  // The extractor with the filter's table (2 threads) and without (1) on soups where the
  // filter decides a lot: crossing sheets, interleaved noisy layers, random soups with
  // uneven votes; with constraints (inserted without ids) and hole filling (ears asked
  // without ids).
  std::vector<std::pair<Soup, std::vector<VotedTriangle>>> cases;
  {
    const Soup s = crossingSheets(20);
    cases.emplace_back(s, s.voted(3));
  }
  {
    std::mt19937 rng(21);
    Soup s;
    s.addSheet({0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, 20, 20, &rng, 0.01f);
    s.addSheet({0.05f, 0.043f, 0.002f}, {0.1f, 0, 0}, {0, 0.1f, 0}, 20, 20, &rng, 0.01f);
    cases.emplace_back(s, s.voted(2));
  }
  for (unsigned seed = 0; seed < 8; ++seed) {
    const Soup s = randomSoup(seed);
    std::vector<VotedTriangle> v = s.voted();
    std::mt19937 rng(seed);
    std::uniform_int_distribution<std::uint32_t> votes(1, 6);
    for (VotedTriangle& c : v)
      c.votes = votes(rng);
    cases.emplace_back(s, v);
  }
  std::size_t filtered = 0, with_constraints = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const Soup& s = cases[c].first;
    for (const bool constrained : {false, true}) {
      Triangles mesh[2];
      std::vector<float> scores[2];
      ExtractionStats stats[2];
      for (const unsigned threads : {1u, 2u}) {
        ConsensusExtractor ex;
        auto filter = std::make_shared<TriangleClashFilter>(s.p);
        filter->setThreads(threads);
        filter->setMaxTableCandidatesPerFace(std::numeric_limits<double>::infinity());
        ex.setFilter(filter);
        if (constrained)
          ex.setConstraints(Triangles(s.t.begin(), s.t.begin() + 12));
        ASSERT_TRUE(ex.extract(cases[c].second, mesh[threads - 1], scores[threads - 1]));
        ASSERT_EQ(filter->hasClashTable(), threads == 2);
        stats[threads - 1] = ex.getStats();
      }
      EXPECT_EQ(mesh[0], mesh[1]) << "case " << c << ", constraints " << constrained;
      EXPECT_EQ(scores[0], scores[1]);
      EXPECT_EQ(stats[0].filtered, stats[1].filtered);
      EXPECT_EQ(stats[0].fill_triangles, stats[1].fill_triangles);
      if (!constrained) { // constraints are taken as given, clashing or not
        EXPECT_EQ(countClashingFacesBruteForce(s.p, mesh[1]), 0u) << "case " << c;
      }
      filtered += stats[1].filtered;
      with_constraints += constrained ? stats[1].constraints_added : 0;
    }
  }
  EXPECT_GT(filtered, 100u);
  EXPECT_GT(with_constraints, 50u);
}

TEST(TriangleClashFilter, ClashTableOnlyWhenItPays)
{
  // One clean sheet: 2·20² faces over 21² vertices, below one candidate per expected
  // face. With both diagonals of every quad: two per face, above the default 1.2.
  Soup clean;
  clean.addSheet({0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, 20, 20);
  Soup both = clean;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 20; ++i) {
      const auto id = [](int x, int y) { return static_cast<VertexIndex>(y * 21 + x); };
      both.t.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      both.t.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  TriangleClashFilter filter(clean.p);
  EXPECT_EQ(filter.getMaxTableCandidatesPerFace(), 1.2);
  filter.reset(clean.voted());
  EXPECT_FALSE(filter.hasClashTable()) << "one thread: never";
  filter.setThreads(2);
  filter.reset(clean.voted());
  EXPECT_TRUE(filter.hasClashTable());
  filter.reset(both.voted());
  EXPECT_FALSE(filter.hasClashTable()) << "too many candidates per face";
  filter.setMaxTableCandidatesPerFace(0.0);
  filter.reset(clean.voted());
  EXPECT_FALSE(filter.hasClashTable());
  filter.setMaxTableCandidatesPerFace(1.2);
  bool inside = true;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    {
      TriangleClashFilter nested(clean.p);
      nested.setThreads(2);
      nested.reset(clean.voted());
      inside = nested.hasClashTable();
    }
  }
  EXPECT_FALSE(inside) << "inside a parallel region: no table";
}
