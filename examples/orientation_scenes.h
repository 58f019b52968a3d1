/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Scenes whose true orientation is known, for the orientation tests (issue 28,
 * docs/orientation.md) and example_generate_orientation_scenes: an aerial town block, a
 * room scanned from inside, closed objects. Every point carries its TRUE normal (unit,
 * on the side the surface is seen from); strip the normals to test orientation.
 * Header-only, PCL point types only; deterministic for a seed (std::mt19937's raw output,
 * no library distribution).
 */
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace pcl_consensus {
namespace examples {

/** \brief Uniform numbers in [0, 1) from a seeded std::mt19937 (portable). */
class SceneRandom
{
public:
  explicit SceneRandom(std::uint32_t seed) : rng_(seed) {}
  double unit() { return (static_cast<double>(rng_()) + 0.5) / 4294967296.0; }
  double range(double lo, double hi) { return lo + (hi - lo) * unit(); }

private:
  std::mt19937 rng_;
};

/** \brief A convex solid as half-spaces n·x ≤ d; \a inverted: the free space inside it
 * (a room: rays hit its faces from within). */
struct ConvexSolid
{
  std::vector<Eigen::Vector4d> planes; ///< (n, d), n unit, outward
  bool inverted = false;
  /** Openings of an inverted solid (a door): boxes through which rays leave. */
  std::vector<Eigen::Vector3d> hole_lo, hole_hi;

  static ConvexSolid box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
  {
    ConvexSolid s;
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[a] = 1.0;
      s.planes.emplace_back(n.x(), n.y(), n.z(), hi[a]);
      s.planes.emplace_back(-n.x(), -n.y(), -n.z(), -lo[a]);
    }
    return s;
  }

  /** First hit of the ray o + t·d (t > 0): t and the normal facing the ray. */
  bool hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t,
           Eigen::Vector3d& normal) const
  {
    double t_in = 0.0, t_out = std::numeric_limits<double>::max();
    Eigen::Vector3d n_in = Eigen::Vector3d::Zero(), n_out = n_in;
    for (const Eigen::Vector4d& p : planes) {
      const Eigen::Vector3d n = p.head<3>();
      const double denom = n.dot(d), dist = p[3] - n.dot(o);
      if (std::abs(denom) < 1e-15) {
        if (dist < 0.0)
          return false;
        continue;
      }
      const double tt = dist / denom;
      if (denom < 0.0) {
        if (tt > t_in) {
          t_in = tt;
          n_in = n;
        }
      } else if (tt < t_out) {
        t_out = tt;
        n_out = n;
      }
    }
    if (t_in > t_out)
      return false;
    if (!inverted) {
      if (t_in <= 1e-9 || n_in.isZero())
        return false;
      t = t_in;
      normal = n_in;
      return true;
    }
    const Eigen::Vector3d at = o + t_out * d;
    for (std::size_t h = 0; h < hole_lo.size(); ++h)
      if ((at.array() >= hole_lo[h].array()).all()
          && (at.array() <= hole_hi[h].array()).all())
        return false;
    t = t_out;
    normal = -n_out;
    return true;
  }
};

/** \brief A sphere (tree crowns are unions of a few). */
struct SceneSphere
{
  Eigen::Vector3d centre;
  double radius;
  bool hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t,
           Eigen::Vector3d& normal) const
  {
    const Eigen::Vector3d oc = o - centre;
    const double b = oc.dot(d), c = oc.squaredNorm() - radius * radius;
    const double disc = b * b - c;
    if (disc < 0.0)
      return false;
    const double tt = -b - std::sqrt(disc);
    if (tt <= 1e-9)
      return false;
    t = tt;
    normal = (o + tt * d - centre) / radius;
    return true;
  }
};

/** \brief Solids and spheres a simulated scanner's rays hit; a hit's true normal faces
 * the ray's origin. */
struct Scene
{
  std::vector<ConvexSolid> solids;
  std::vector<SceneSphere> spheres;

  bool cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d& point,
            Eigen::Vector3d& normal) const
  {
    double best = std::numeric_limits<double>::max(), t = 0.0;
    Eigen::Vector3d n;
    bool any = false;
    for (const ConvexSolid& s : solids)
      if (s.hit(o, d, t, n) && t < best) {
        best = t;
        normal = n;
        any = true;
      }
    for (const SceneSphere& s : spheres)
      if (s.hit(o, d, t, n) && t < best) {
        best = t;
        normal = n;
        any = true;
      }
    if (any)
      point = o + best * d;
    return any;
  }
};

inline pcl::PointNormal
scenePoint(const Eigen::Vector3d& p, const Eigen::Vector3d& n)
{
  pcl::PointNormal q;
  q.getVector3fMap() = p.cast<float>();
  q.getNormalVector3fMap() = n.normalized().cast<float>();
  q.curvature = 0.f;
  return q;
}

/** \brief An aerial LiDAR scan of a town block: ground (z = 0, 130 × 130 m), 24 box and
 * gabled buildings of 5–24 m on a jittered 4 × 6 lot grid (every third lot's building
 * touches its neighbour), 5 tree crowns (unions of three spheres), seen by two flight
 * lines at 160 m altitude, scan lines across the flight every \a spacing metres, ±22°
 * swath, a return every ~\a spacing m on the ground, range noise ±\a spacing / 50. True
 * normals face the scanner (up on roofs and ground). About 1.3 × (130 / spacing)² points.
 */
inline pcl::PointCloud<pcl::PointNormal>
aerialTown(double spacing = 0.7, std::uint32_t seed = 28)
{
  SceneRandom rnd(seed);
  Scene scene;
  const double half = 65.0;
  scene.solids.push_back(ConvexSolid::box(Eigen::Vector3d(-half, -half, -1.0),
                                          Eigen::Vector3d(half, half, 0.0)));
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 6; ++col) {
      const double x0 = -57.0 + col * 19.0 + rnd.range(0.0, 2.0);
      const double y0 = -57.0 + row * 29.0 + rnd.range(0.0, 3.0);
      const bool touch = (row * 6 + col) % 3 == 1; // reaches the next lot's building
      const double w = touch ? 19.0 + 2.0 : rnd.range(9.0, 14.0);
      const double dpt = rnd.range(10.0, 18.0);
      const double h = rnd.range(5.0, 24.0);
      ConvexSolid b = ConvexSolid::box(Eigen::Vector3d(x0, y0, -0.5),
                                       Eigen::Vector3d(x0 + w, y0 + dpt, h));
      if ((row + col) % 2 == 0) { // gabled: two roof planes meeting over the middle
        const double ridge = rnd.range(3.0, 6.0), hw = dpt / 2.0, yc = y0 + hw;
        b.planes.erase(b.planes.begin() + 4); // the flat top (z ≤ h)
        b.planes.erase(b.planes.begin() + 4); // and the bottom; re-add the bottom
        b.planes.emplace_back(0.0, 0.0, -1.0, 0.5);
        const double s = ridge / hw; // z ≤ h + ridge − s·|y − yc|
        const Eigen::Vector3d n1 = Eigen::Vector3d(0.0, s, 1.0).normalized();
        const Eigen::Vector3d n2 = Eigen::Vector3d(0.0, -s, 1.0).normalized();
        const double len = std::sqrt(s * s + 1.0);
        b.planes.emplace_back(n1.x(), n1.y(), n1.z(), (h + ridge + s * yc) / len);
        b.planes.emplace_back(n2.x(), n2.y(), n2.z(), (h + ridge - s * yc) / len);
      }
      scene.solids.push_back(b);
    }
  for (int t = 0; t < 5; ++t) { // crowns between the rows
    const Eigen::Vector3d c(rnd.range(-55.0, 55.0), -32.0 + 29.0 * (t % 3),
                            rnd.range(6.0, 9.0));
    const double r = rnd.range(2.5, 4.0);
    scene.spheres.push_back({c, r});
    scene.spheres.push_back({c + Eigen::Vector3d(r * 0.6, 0.3 * r, -0.3 * r), 0.7 * r});
    scene.spheres.push_back({c + Eigen::Vector3d(-r * 0.5, -0.4 * r, 0.2 * r), 0.6 * r});
  }
  pcl::PointCloud<pcl::PointNormal> cloud;
  const double altitude = 160.0, swath = 22.0 * M_PI / 180.0;
  const double step = spacing / altitude;
  for (const double line_y : {-33.0, 33.0})
    for (double x = -half; x <= half; x += spacing) {
      const Eigen::Vector3d o(x, line_y, altitude);
      for (double a = -swath; a <= swath; a += step) {
        const Eigen::Vector3d d(0.0, std::sin(a), -std::cos(a));
        Eigen::Vector3d p, n;
        if (!scene.cast(o, d, p, n))
          continue;
        if (std::abs(p.x()) > half || std::abs(p.y()) > half)
          continue;
        p += d * (spacing / 50.0) * (2.0 * rnd.unit() - 1.0);
        cloud.push_back(scenePoint(p, n));
      }
    }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

/** \brief Where roomScan() puts its scanner. */
inline Eigen::Vector3f
roomSensor()
{
  return Eigen::Vector3f(0.4f, 0.3f, 1.45f);
}

/** \brief A 5 × 4 × 2.6 m room scanned from roomSensor() inside: walls, floor, ceiling, a
 * door opening (0.9 × 2.0 m), a table (top and four legs), three boxes and a cabinet;
 * rays every \a step radians in azimuth and elevation, range noise ±2 mm. Every return
 * is stored twice (a scanner writing each point twice), and \a ring_points returns of
 * the scanner's own body lie on a 0.12 m ring 0.08 m under the sensor. True normals face
 * the sensor (so walls face into the room). */
inline pcl::PointCloud<pcl::PointNormal>
roomScan(double step = 0.02, std::size_t ring_points = 400, std::uint32_t seed = 28)
{
  SceneRandom rnd(seed);
  Scene scene;
  ConvexSolid room
    = ConvexSolid::box(Eigen::Vector3d(-2.5, -2.0, 0.0), Eigen::Vector3d(2.5, 2.0, 2.6));
  room.inverted = true;
  room.hole_lo.emplace_back(0.8, -2.1, -0.1); // the door in the y = −2 wall
  room.hole_hi.emplace_back(1.7, -1.9, 2.0);
  scene.solids.push_back(room);
  const auto box
    = [&scene](double x0, double y0, double z0, double x1, double y1, double z1) {
        scene.solids.push_back(
          ConvexSolid::box(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)));
      };
  box(-1.6, 0.6, 0.72, -0.2, 1.5, 0.76); // table top
  for (const double x : {-1.55, -0.3})
    for (const double y : {0.65, 1.4})
      box(x, y, 0.0, x + 0.06, y + 0.06, 0.72);
  box(1.2, 0.8, 0.0, 1.8, 1.4, 0.5);  // boxes
  box(1.4, 1.0, 0.5, 1.7, 1.3, 0.75); // stacked
  box(-2.2, -1.6, 0.0, -1.6, -1.0, 0.4);
  box(-2.5, -0.5, 0.0, -2.0, 0.7, 1.9); // cabinet against the x = −2.5 wall
  pcl::PointCloud<pcl::PointNormal> cloud;
  const Eigen::Vector3d o = roomSensor().cast<double>();
  for (double el = -M_PI / 2 + step / 2; el < M_PI / 2; el += step) {
    const double ce = std::cos(el), az_step = step / std::max(ce, 0.05);
    for (double az = 0.0; az < 2.0 * M_PI; az += az_step) {
      const Eigen::Vector3d d(ce * std::cos(az), ce * std::sin(az), std::sin(el));
      Eigen::Vector3d p, n;
      if (!scene.cast(o, d, p, n))
        continue;
      p += d * 0.002 * (2.0 * rnd.unit() - 1.0);
      const pcl::PointNormal q = scenePoint(p, n);
      cloud.push_back(q);
      cloud.push_back(q); // stored twice
    }
  }
  for (std::size_t i = 0; i < ring_points; ++i) {
    const double a
      = 2.0 * M_PI * (i + rnd.unit()) / std::max<std::size_t>(ring_points, 1);
    const Eigen::Vector3d p
      = o + Eigen::Vector3d(0.12 * std::cos(a), 0.12 * std::sin(a), -0.08);
    cloud.push_back(scenePoint(p, o - p));
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

/** \brief \a n points on a torus (major radius \a R, minor \a r) by stratified random
 * (u, v), area-uniform; true normals outward. */
inline pcl::PointCloud<pcl::PointNormal>
orientationTorus(std::size_t n = 20000, double R = 1.0, double r = 0.35,
                 std::uint32_t seed = 28)
{
  SceneRandom rnd(seed);
  pcl::PointCloud<pcl::PointNormal> cloud;
  while (cloud.size() < n) {
    const double u = 2.0 * M_PI * rnd.unit(), v = 2.0 * M_PI * rnd.unit();
    if (rnd.unit() * (R + r) > R + r * std::cos(v)) // density ∝ the area element
      continue;
    const Eigen::Vector3d nrm(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u),
                              std::sin(v));
    const Eigen::Vector3d c(R * std::cos(u), R * std::sin(u), 0.0);
    cloud.push_back(scenePoint(c + r * nrm, nrm));
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

/** \brief Two unit spheres 1 apart (centres at x = ±1.5), \a n points each (Fibonacci,
 * jittered by 0.2 spacing); true normals outward. */
inline pcl::PointCloud<pcl::PointNormal>
twoSpheres(std::size_t n = 8000, std::uint32_t seed = 28)
{
  SceneRandom rnd(seed);
  pcl::PointCloud<pcl::PointNormal> cloud;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double jitter = 0.2 * std::sqrt(4.0 * M_PI / n);
  for (const double cx : {-1.5, 1.5})
    for (std::size_t i = 0; i < n; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
      Eigen::Vector3d d(r * std::cos(golden * i), r * std::sin(golden * i), z);
      d += jitter * Eigen::Vector3d(rnd.unit() - 0.5, rnd.unit() - 0.5, rnd.unit() - 0.5);
      d.normalize();
      cloud.push_back(scenePoint(Eigen::Vector3d(cx, 0.0, 0.0) + d, d));
    }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

/** \brief A closed thin plate 1.2 × 0.8 × (2 × \a spacing), every face sampled on a grid
 * of \a spacing jittered by ±0.15 spacing; true normals outward. */
inline pcl::PointCloud<pcl::PointNormal>
thinPlate(double spacing = 0.02, std::uint32_t seed = 28)
{
  SceneRandom rnd(seed);
  pcl::PointCloud<pcl::PointNormal> cloud;
  const Eigen::Vector3d size(1.2, 0.8, 2.0 * spacing);
  for (int a = 0; a < 3; ++a)
    for (const double side : {-1.0, 1.0}) {
      const int u = (a + 1) % 3, v = (a + 2) % 3;
      const int nu = std::max(1, static_cast<int>(std::round(size[u] / spacing)));
      const int nv = std::max(1, static_cast<int>(std::round(size[v] / spacing)));
      for (int i = 0; i <= nu; ++i)
        for (int j = 0; j <= nv; ++j) {
          // Each edge line belongs to one face only: skip the lower-axis faces' rims.
          if ((i == 0 || i == nu) && u < a)
            continue;
          if ((j == 0 || j == nv) && v < a)
            continue;
          Eigen::Vector3d p, n = Eigen::Vector3d::Zero();
          n[a] = side;
          p[a] = side * size[a] / 2;
          const double ju = (i == 0 || i == nu) ? 0.0 : 0.3 * (rnd.unit() - 0.5);
          const double jv = (j == 0 || j == nv) ? 0.0 : 0.3 * (rnd.unit() - 0.5);
          p[u] = -size[u] / 2 + size[u] * (i + ju) / nu;
          p[v] = -size[v] / 2 + size[v] * (j + jv) / nv;
          cloud.push_back(scenePoint(p, n));
        }
    }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

} // namespace examples
} // namespace pcl_consensus
