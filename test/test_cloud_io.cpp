/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Cloud and mesh file I/O (cloud_io.h): every input format, NaN dropping and the output
 * vertex order, sensor origins, every output format read back (by our readers and by
 * PCL's), face values and colours, error paths.
 */
#include <pcl_consensus/cloud_io.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/vtk_lib_io.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <unistd.h>

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;
namespace fs = std::filesystem;

const float kNaN = std::numeric_limits<float>::quiet_NaN();

class CloudIo : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = fs::temp_directory_path()
           / ("pcl_consensus_test_cloud_io_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override
  {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const
  {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }
  static std::string slurp(const std::string& p)
  {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

pcl::PointNormal
point(float x, float y, float z, float nx = 0, float ny = 0, float nz = 1)
{
  pcl::PointNormal p;
  p.x = x, p.y = y, p.z = z;
  p.normal_x = nx, p.normal_y = ny, p.normal_z = nz;
  p.curvature = 0;
  return p;
}

/** A unit square of two triangles plus an unused fifth point. */
void
squareMesh(Cloud& cloud, pcl_consensus::Triangles& tris)
{
  cloud.clear();
  cloud.push_back(point(0, 0, 0));
  cloud.push_back(point(1, 0, 0));
  cloud.push_back(point(1, 1, 0));
  cloud.push_back(point(0, 1, 0));
  cloud.push_back(point(0.5f, 0.5f, 0.25f, 0, 1, 0));
  tris = {{0, 1, 2}, {0, 2, 3}};
}

TEST(FileFormat, FromExtension)
{
  using pcl_consensus::FileFormat;
  using pcl_consensus::fileFormatFromPath;
  EXPECT_EQ(fileFormatFromPath("a/b.PCD"), FileFormat::Pcd);
  EXPECT_EQ(fileFormatFromPath("x.ply"), FileFormat::Ply);
  EXPECT_EQ(fileFormatFromPath("x.xyz"), FileFormat::Xyz);
  EXPECT_EQ(fileFormatFromPath("x.pwn"), FileFormat::Xyz);
  EXPECT_EQ(fileFormatFromPath("x.Obj"), FileFormat::Obj);
  EXPECT_EQ(fileFormatFromPath("x.off"), FileFormat::Off);
  EXPECT_EQ(fileFormatFromPath("x.vtk"), FileFormat::Vtk);
  EXPECT_EQ(fileFormatFromPath("x.stl"), FileFormat::Unknown);
  EXPECT_EQ(fileFormatFromPath("dir.ply/noext"), FileFormat::Unknown);
}

TEST_F(CloudIo, XyzWithNormalsDropsNonFiniteKeepingOrder)
{
  const std::string p = write("a.xyz", "# comment\n"
                                       "0 0 0 0 0 1\n"
                                       "\n"
                                       "1 nan 0 0 0 1\n"
                                       "2 0 0 0 1 0\r\n"
                                       "inf 0 0 0 0 1\n"
                                       "3 0 0 1e40 0 0\n"
                                       "4 0 0 0 0 0\n");
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  ASSERT_TRUE(pcl_consensus::readCloud(p, cloud, info)) << info.error;
  EXPECT_EQ(info.format, pcl_consensus::FileFormat::Xyz);
  EXPECT_EQ(info.points_in_file, 6u);
  EXPECT_EQ(info.dropped_non_finite, 2u);
  EXPECT_TRUE(info.has_normals);
  EXPECT_EQ(info.invalid_normals, 2u); // 1e40 overflows to inf; the zero normal
  ASSERT_EQ(cloud.size(), 4u);
  EXPECT_EQ(cloud.width, 4u);
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_FLOAT_EQ(cloud[0].x, 0.f);
  EXPECT_FLOAT_EQ(cloud[1].x, 2.f);
  EXPECT_FLOAT_EQ(cloud[1].normal_y, 1.f);
  EXPECT_FLOAT_EQ(cloud[2].x, 3.f);
  EXPECT_FLOAT_EQ(cloud[3].x, 4.f);
  EXPECT_FALSE(info.has_sensor_origin);
}

TEST_F(CloudIo, XyzWithoutNormals)
{
  const std::string p = write("b.pwn", "0 0 0\n1 0 0\n0 1 0\n");
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  ASSERT_TRUE(pcl_consensus::readCloud(p, cloud, info)) << info.error;
  EXPECT_FALSE(info.has_normals);
  ASSERT_EQ(cloud.size(), 3u);
  EXPECT_TRUE(std::isnan(cloud[0].normal_x));
}

TEST_F(CloudIo, XyzErrorsNameTheLine)
{
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  EXPECT_FALSE(pcl_consensus::readCloud(write("c.xyz", "0 0 0\n1 0\n"), cloud, info));
  EXPECT_NE(info.error.find("c.xyz:2"), std::string::npos) << info.error;
  EXPECT_TRUE(cloud.empty());
  EXPECT_FALSE(pcl_consensus::readCloud(write("d.xyz", "0 0 0 1\n"), cloud, info));
  EXPECT_NE(info.error.find("d.xyz:1"), std::string::npos) << info.error;
  EXPECT_FALSE(pcl_consensus::readCloud(write("e.xyz", "0 0 zero\n"), cloud, info));
  EXPECT_FALSE(pcl_consensus::readCloud(write("f.xyz", "# nothing\n"), cloud, info));
  EXPECT_NE(info.error.find("no point"), std::string::npos) << info.error;
  EXPECT_FALSE(pcl_consensus::readCloud(write("g.xyz", "nan nan nan\n"), cloud, info));
}

TEST_F(CloudIo, MissingFileAndUnknownFormat)
{
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  EXPECT_FALSE(pcl_consensus::readCloud(path("missing.ply"), cloud, info));
  EXPECT_NE(info.error.find("missing.ply"), std::string::npos);
  EXPECT_FALSE(pcl_consensus::readCloud(write("h.txt", "0 0 0\n"), cloud, info));
  EXPECT_NE(info.error.find("unsupported"), std::string::npos) << info.error;
  EXPECT_FALSE(
    pcl_consensus::readCloud(write("bad.ply", "not a ply file\n"), cloud, info));
  EXPECT_FALSE(pcl_consensus::readCloud(write("bad.pcd", "garbage\n"), cloud, info));
}

TEST_F(CloudIo, OrganizedPcdWithNaNAndViewpoint)
{
  pcl::PointCloud<pcl::PointXYZ> organized(4, 3);
  for (std::size_t i = 0; i < organized.size(); ++i)
    organized[i] = pcl::PointXYZ(static_cast<float>(i), 0.f, 1.f);
  organized[1].x = kNaN;
  organized[6].z = kNaN;
  organized.is_dense = false;
  organized.sensor_origin_ = Eigen::Vector4f(0.f, 0.f, 0.f, 0.f);
  const std::string p = path("o.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinaryCompressed(p, organized), 0);
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  ASSERT_TRUE(pcl_consensus::readCloud(p, cloud, info)) << info.error;
  EXPECT_TRUE(info.organized);
  EXPECT_TRUE(info.has_sensor_origin); // organized: seen from its origin
  EXPECT_FALSE(info.has_normals);
  EXPECT_EQ(info.points_in_file, 12u);
  EXPECT_EQ(info.dropped_non_finite, 2u);
  ASSERT_EQ(cloud.size(), 10u);
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_TRUE(cloud.is_dense);
  const float expected[] = {0, 2, 3, 4, 5, 7, 8, 9, 10, 11};
  for (std::size_t i = 0; i < cloud.size(); ++i)
    EXPECT_FLOAT_EQ(cloud[i].x, expected[i]);

  // keep_non_finite: every pixel in file order, the lattice kept (MeshingPipeline
  // filters).
  Cloud kept;
  ASSERT_TRUE(pcl_consensus::readCloud(p, kept, info, true)) << info.error;
  EXPECT_EQ(info.dropped_non_finite, 2u);
  ASSERT_EQ(kept.size(), 12u);
  EXPECT_EQ(kept.width, organized.width);
  EXPECT_EQ(kept.height, organized.height);
  EXPECT_FALSE(kept.is_dense);
  EXPECT_FALSE(std::isfinite(kept[1].x));
  EXPECT_FALSE(std::isfinite(kept[6].z));
  EXPECT_FLOAT_EQ(kept[11].x, 11.f);

  Cloud with_normals;
  with_normals.push_back(point(1, 2, 3));
  with_normals.push_back(point(4, 5, 6, 1, 0, 0));
  with_normals.sensor_origin_ = Eigen::Vector4f(0.f, 0.f, 5.f, 0.f);
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("n.pcd"), with_normals), 0);
  ASSERT_TRUE(pcl_consensus::readCloud(path("n.pcd"), cloud, info)) << info.error;
  EXPECT_TRUE(info.has_normals);
  EXPECT_FALSE(info.organized);
  EXPECT_TRUE(info.has_sensor_origin);
  EXPECT_FLOAT_EQ(info.sensor_origin.z(), 5.f);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_FLOAT_EQ(cloud[1].normal_x, 1.f);

  // A VIEWPOINT at the origin with a rotation is a recorded sensor pose (the sensor at
  // the origin); PCL's default 0 0 0 1 0 0 0 says nothing.
  with_normals.sensor_origin_ = Eigen::Vector4f::Zero();
  with_normals.sensor_orientation_ = Eigen::Quaternionf(0.f, 1.f, 0.f, 0.f);
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("r.pcd"), with_normals), 0);
  ASSERT_TRUE(pcl_consensus::readCloud(path("r.pcd"), cloud, info)) << info.error;
  EXPECT_TRUE(info.has_sensor_origin);
  EXPECT_EQ(info.sensor_origin, Eigen::Vector3f::Zero());
  with_normals.sensor_orientation_ = Eigen::Quaternionf::Identity();
  ASSERT_EQ(pcl::io::savePCDFileASCII(path("d.pcd"), with_normals), 0);
  ASSERT_TRUE(pcl_consensus::readCloud(path("d.pcd"), cloud, info)) << info.error;
  EXPECT_FALSE(info.has_sensor_origin);
}

TEST_F(CloudIo, PlyFromPclWithNormalsAndDoubles)
{
  Cloud src;
  src.push_back(point(1, 2, 3, 0, 0, 1));
  src.push_back(point(4, 5, 6, 0, 1, 0));
  ASSERT_EQ(pcl::io::savePLYFileBinary(path("p.ply"), src), 0);
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  ASSERT_TRUE(pcl_consensus::readCloud(path("p.ply"), cloud, info)) << info.error;
  EXPECT_TRUE(info.has_normals);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_FLOAT_EQ(cloud[1].y, 5.f);
  EXPECT_FLOAT_EQ(cloud[1].normal_y, 1.f);

  // Double coordinates and nx/ny/nz names, as other tools write them.
  const std::string p = write("d.ply", "ply\nformat ascii 1.0\nelement vertex 2\n"
                                       "property double x\nproperty double y\n"
                                       "property double z\nproperty float nx\n"
                                       "property float ny\nproperty float nz\n"
                                       "end_header\n0.5 1.5 2.5 1 0 0\n3 4 5 0 0 -1\n");
  ASSERT_TRUE(pcl_consensus::readCloud(p, cloud, info)) << info.error;
  EXPECT_TRUE(info.has_normals);
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_FLOAT_EQ(cloud[0].z, 2.5f);
  EXPECT_FLOAT_EQ(cloud[1].normal_z, -1.f);
}

TEST_F(CloudIo, ObjAndOffVerticesBecomePoints)
{
  Cloud cloud;
  pcl_consensus::CloudReadInfo info;
  const std::string obj = write("m.obj", "# obj\nv 0 0 0\nv 1 0 0\nvn 0 0 1\nv 0 1 0\n"
                                         "f 1//1 2//1 3//1\n");
  ASSERT_TRUE(pcl_consensus::readCloud(obj, cloud, info)) << info.error;
  EXPECT_EQ(cloud.size(), 3u);
  EXPECT_FALSE(info.has_normals);
  const std::string off
    = write("m.off", "OFF\n# c\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  ASSERT_TRUE(pcl_consensus::readCloud(off, cloud, info)) << info.error;
  EXPECT_EQ(cloud.size(), 3u);
  const std::string noff = write("n.off", "NOFF\n2 0 0\n0 0 0 0 0 1\n1 0 0 0 1 0\n");
  ASSERT_TRUE(pcl_consensus::readCloud(noff, cloud, info)) << info.error;
  EXPECT_TRUE(info.has_normals);
  EXPECT_FLOAT_EQ(cloud[1].normal_y, 1.f);
  EXPECT_FALSE(
    pcl_consensus::readCloud(write("b.off", "OFF\n3 1 0\n0 0 0\n"), cloud, info));
  EXPECT_NE(info.error.find("vertex"), std::string::npos) << info.error;
}

TEST_F(CloudIo, EveryOutputFormatReadsBack)
{
  Cloud cloud;
  pcl_consensus::Triangles tris;
  squareMesh(cloud, tris);
  const std::vector<float> values = {0.f, 1.f};
  for (const char* name : {"o.ply", "a.ply", "o.obj", "o.off", "o.vtk"}) {
    pcl_consensus::MeshWriteOptions wo;
    wo.ascii = std::string(name) == "a.ply";
    if (std::string(name) != "o.obj") {
      wo.face_values = &values;
      wo.face_colors = true;
    }
    std::string error;
    ASSERT_TRUE(pcl_consensus::writeMesh(path(name), cloud, tris, wo, error)) << error;
    std::vector<Eigen::Vector3f> pos;
    std::vector<pcl::Vertices> polys;
    ASSERT_TRUE(pcl_consensus::readMeshFile(path(name), pos, polys, error))
      << name << ": " << error;
    ASSERT_EQ(pos.size(), cloud.size()) << name; // every point, used or not
    for (std::size_t i = 0; i < pos.size(); ++i)
      EXPECT_EQ(pos[i], cloud[i].getVector3fMap()) << name << " vertex " << i;
    ASSERT_EQ(polys.size(), tris.size()) << name;
    for (std::size_t f = 0; f < tris.size(); ++f)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(polys[f].vertices[k], static_cast<pcl::index_t>(tris[f].v[k])) << name;
  }
  // PCL's own readers accept our files (face properties included).
  // (A fresh mesh each time: PCL's PLY reader appends to existing polygons.)
  for (const char* name : {"o.ply", "a.ply"}) {
    pcl::PolygonMesh mesh;
    ASSERT_EQ(pcl::io::loadPLYFile(path(name), mesh), 0) << name;
    EXPECT_EQ(mesh.polygons.size(), 2u) << name;
    EXPECT_EQ(mesh.cloud.width * mesh.cloud.height, 5u) << name;
  }
#if !defined(__SANITIZE_ADDRESS__)
  // VTK's reader through prebuilt PCL mixes Eigen's aligned malloc (sanitized inline
  // code) with PCL's plain one under ASan (the mismatched free of test_io_readers' VTK
  // references); there our own reader checks the file instead.
  pcl::PolygonMesh vtk;
  EXPECT_GT(pcl::io::loadPolygonFileVTK(path("o.vtk"), vtk), 0);
  EXPECT_EQ(vtk.polygons.size(), 2u);
#else
  std::vector<Eigen::Vector3f> vtk_positions;
  std::vector<pcl::Vertices> vtk_polygons;
  std::string vtk_error;
  EXPECT_TRUE(
    pcl_consensus::readMeshFile(path("o.vtk"), vtk_positions, vtk_polygons, vtk_error))
    << vtk_error;
  EXPECT_EQ(vtk_polygons.size(), 2u);
  EXPECT_EQ(vtk_positions.size(), 5u);
#endif

  // Face properties: quality value and colour red (0) / blue (1).
  const std::string ascii = slurp(path("a.ply"));
  EXPECT_NE(ascii.find("property float quality\nproperty uchar red"), std::string::npos);
  EXPECT_NE(ascii.find("3 0 1 2 0 255 0 0\n"), std::string::npos) << ascii;
  EXPECT_NE(ascii.find("3 0 2 3 1 0 0 255\n"), std::string::npos) << ascii;
  const std::string binary = slurp(path("o.ply"));
  const std::size_t header = binary.find("end_header\n") + 11;
  EXPECT_EQ(binary.size(), header + 5 * 24 + 2 * (1 + 12 + 4 + 3));
  EXPECT_NE(slurp(path("o.off")).find("3 0 2 3 0 0 255"), std::string::npos);
  EXPECT_NE(slurp(path("o.vtk")).find("CELL_DATA 2\nSCALARS quality float 1"),
            std::string::npos);
}

TEST_F(CloudIo, WriteErrors)
{
  Cloud cloud;
  pcl_consensus::Triangles tris;
  squareMesh(cloud, tris);
  pcl_consensus::MeshWriteOptions wo;
  std::string error;
  EXPECT_FALSE(pcl_consensus::writeMesh(path("x.stl"), cloud, tris, wo, error));
  EXPECT_NE(error.find("unsupported"), std::string::npos);
  EXPECT_FALSE(
    pcl_consensus::writeMesh(path("no/such/dir/x.ply"), cloud, tris, wo, error));
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
  pcl_consensus::Triangles bad = {{0, 1, 7}};
  EXPECT_FALSE(pcl_consensus::writeMesh(path("x.ply"), cloud, bad, wo, error));
  const std::vector<float> values = {0.5f};
  wo.face_values = &values;
  EXPECT_FALSE(pcl_consensus::writeMesh(path("x.ply"), cloud, tris, wo, error));
  EXPECT_NE(error.find("face values"), std::string::npos) << error;
}

TEST_F(CloudIo, MeshReadErrors)
{
  std::vector<Eigen::Vector3f> pos;
  std::vector<pcl::Vertices> polys;
  std::string error;
  EXPECT_FALSE(
    pcl_consensus::readMeshFile(write("r.obj", "v 0 0 0\nf 1 2 3\n"), pos, polys, error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  EXPECT_TRUE(pos.empty());
  EXPECT_FALSE(
    pcl_consensus::readMeshFile(write("r.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"
                                               "3 0 1 5\n"),
                                pos, polys, error));
  EXPECT_FALSE(pcl_consensus::readMeshFile(path("none.ply"), pos, polys, error));
  EXPECT_FALSE(pcl_consensus::readMeshFile(write("r.xyz", "0 0 0\n"), pos, polys, error));
  // Negative OBJ indices count from the end; polygons keep their size.
  ASSERT_TRUE(pcl_consensus::readMeshFile(
    write("q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n"), pos, polys,
    error))
    << error;
  ASSERT_EQ(polys.size(), 1u);
  EXPECT_EQ(polys[0].vertices.size(), 4u);
  EXPECT_EQ(polys[0].vertices[3], 3);
}

TEST(ValueToColor, RedToBlue)
{
  unsigned char rgb[3];
  pcl_consensus::valueToColor(0.f, rgb);
  EXPECT_EQ(rgb[0], 255);
  EXPECT_EQ(rgb[1], 0);
  EXPECT_EQ(rgb[2], 0);
  pcl_consensus::valueToColor(1.f, rgb);
  EXPECT_EQ(rgb[0], 0);
  EXPECT_EQ(rgb[1], 0);
  EXPECT_EQ(rgb[2], 255);
  pcl_consensus::valueToColor(0.5f, rgb);
  EXPECT_EQ(rgb[0], 0);
  EXPECT_EQ(rgb[1], 255);
  EXPECT_EQ(rgb[2], 0);
  pcl_consensus::valueToColor(7.f, rgb); // clamped
  EXPECT_EQ(rgb[2], 255);
  pcl_consensus::valueToColor(kNaN, rgb);
  EXPECT_EQ(rgb[0], 128);
}

} // namespace
