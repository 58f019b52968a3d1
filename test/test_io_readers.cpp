/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * The file readers behind readCloud() / readMeshFile() (src/io/readers.h, internal).
 * Reference: PCL's and VTK's own readers, which must agree bit for bit on every file they
 * read correctly (the shared data and files PCL writes in all its modes); hand-built
 * files for what PCL does not write (big-endian PLY, BINARY and 5.1 VTK, strips); and
 * every malformed case failing with its one-line error.
 */
#include "io/readers.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/io/vtk_io.h>
#include <pcl/io/vtk_lib_io.h>
#include <pcl/point_types.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using pcl_consensus::io::RawCloud;

const std::string kData = PCL_CONSENSUS_TEST_DATA_DIR;

/** Under AddressSanitizer Eigen uses its own aligned malloc (Memory.h, with
 * __SANITIZE_ADDRESS__) while prebuilt PCL uses plain malloc: pcl::io::loadPolygonFileVTK
 * builds a PointCloud<PointXYZ> inside libpcl_io whose buffer this sanitized file's
 * inline code allocates, and ASan reports the mismatched free. So the comparisons with
 * VTK's reader run in every non-sanitized build only; our reader's own checks run
 * everywhere. (The same mismatch as the GP3 skip in test_reconstruction_sampler.) */
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kVtkReferenceUsable = false;
#else
constexpr bool kVtkReferenceUsable = true;
#endif

std::string
slurp(const std::string& p)
{
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/** Equal as stored: the same bits, so NaN == NaN and -0 != +0. */
bool
sameBits(float a, float b)
{
  return std::memcmp(&a, &b, sizeof(float)) == 0;
}

/** Positions, and normals when the reference has them, equal bit for bit. */
template <typename PointT>
void
expectSamePoints(const RawCloud& raw, const pcl::PointCloud<PointT>& ref, bool normals,
                 const std::string& what)
{
  ASSERT_EQ(raw.positions.size(), ref.size()) << what;
  ASSERT_EQ(raw.normals.size(), normals ? ref.size() : 0u) << what;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const float* r = ref[i].data;
    for (int k = 0; k < 3; ++k)
      bad += !sameBits(raw.positions[i][k], r[k]);
    if constexpr (pcl::traits::has_normal_v<PointT>)
      if (normals)
        for (int k = 0; k < 3; ++k)
          bad += !sameBits(raw.normals[i][k], ref[i].normal[k]);
  }
  EXPECT_EQ(bad, 0u) << what;
}

void
expectSameFaces(const std::vector<pcl::Vertices>& a, const std::vector<pcl::Vertices>& b,
                const std::string& what)
{
  ASSERT_EQ(a.size(), b.size()) << what;
  std::size_t bad = 0;
  for (std::size_t f = 0; f < a.size(); ++f)
    bad += a[f].vertices != b[f].vertices;
  EXPECT_EQ(bad, 0u) << what;
}

class IoReaders : public ::testing::Test
{
protected:
  void SetUp() override
  {
    dir_ = fs::temp_directory_path()
           / ("pcl_consensus_test_io_readers_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override
  {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static bool haveData()
  {
    if (fs::exists(kData + "/bun0.pcd"))
      return true;
    std::cout << "[  SKIPPED ] no shared data at " << kData << "\n";
    return false;
  }

  /** A seeded cloud with NaN holes, values of every magnitude and unit normals. */
  static pcl::PointCloud<pcl::PointNormal> randomCloud(std::size_t n, unsigned seed)
  {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    pcl::PointCloud<pcl::PointNormal> c;
    for (std::size_t i = 0; i < n; ++i) {
      pcl::PointNormal p;
      const float scale
        = std::pow(10.f, static_cast<float>(static_cast<int>(i % 13) - 6));
      p.x = u(rng) * scale, p.y = u(rng) * scale, p.z = u(rng) * scale;
      Eigen::Vector3f nrm(u(rng), u(rng), u(rng));
      p.getNormalVector3fMap() = nrm.normalized();
      p.curvature = u(rng);
      if (i % 17 == 5)
        p.y = std::numeric_limits<float>::quiet_NaN();
      c.push_back(p);
    }
    c.is_dense = false;
    return c;
  }

  fs::path dir_;
};

// ---------------------------------------------------------------- PLY

TEST_F(IoReaders, PlyMatchesPclOnSharedData)
{
  if (!haveData())
    GTEST_SKIP();
  // bun_zipper: ASCII with faces and extra properties; bunny_34834: binary with normals.
  for (const char* name : {"bun_zipper.ply", "bunny_34834_normals.ply"}) {
    const std::string p = kData + "/" + name;
    pcl::PolygonMesh mesh;
    ASSERT_EQ(pcl::io::loadPLYFile(p, mesh), 0) << name;
    pcl::PointCloud<pcl::PointNormal> ref;
    pcl::fromPCLPointCloud2(mesh.cloud, ref);
    RawCloud raw;
    std::string error;
    ASSERT_TRUE(pcl_consensus::io::readPly(p, slurp(p), true, raw, error)) << error;
    const bool normals = std::string(name) != "bun_zipper.ply";
    expectSamePoints(raw, ref, normals, name);
    expectSameFaces(raw.polygons, mesh.polygons, name);
  }
}

TEST_F(IoReaders, PlyMatchesPclOnEveryModePclWrites)
{
  const auto cloud = randomCloud(2000, 7);
  for (const bool binary : {false, true}) {
    const std::string p = path(binary ? "b.ply" : "a.ply");
    ASSERT_EQ(pcl::io::savePLYFile(p, cloud, binary), 0);
    pcl::PointCloud<pcl::PointNormal> ref;
    ASSERT_EQ(pcl::io::loadPLYFile(p, ref), 0);
    RawCloud raw;
    std::string error;
    ASSERT_TRUE(pcl_consensus::io::readPly(p, slurp(p), false, raw, error)) << error;
    expectSamePoints(raw, ref, true, p);
  }
  // A PolygonMesh with quads and triangles, both encodings.
  pcl::PolygonMesh mesh;
  pcl::toPCLPointCloud2(cloud, mesh.cloud);
  std::mt19937 rng(3);
  for (int f = 0; f < 500; ++f) {
    pcl::Vertices v;
    for (int k = 0; k < 3 + f % 2; ++k)
      v.vertices.push_back(static_cast<pcl::index_t>(rng() % cloud.size()));
    mesh.polygons.push_back(v);
  }
  for (const bool binary : {false, true}) {
    const std::string p = path(binary ? "mb.ply" : "ma.ply");
    ASSERT_EQ(
      binary ? pcl::io::savePLYFileBinary(p, mesh) : pcl::io::savePLYFile(p, mesh), 0);
    RawCloud raw;
    std::string error;
    ASSERT_TRUE(pcl_consensus::io::readPly(p, slurp(p), true, raw, error)) << error;
    expectSameFaces(raw.polygons, mesh.polygons, p);
    ASSERT_EQ(raw.positions.size(), cloud.size());
    pcl::PolygonMesh back;
    ASSERT_EQ(pcl::io::loadPLYFile(p, back), 0);
    pcl::PointCloud<pcl::PointNormal> ref;
    pcl::fromPCLPointCloud2(back.cloud, ref);
    expectSamePoints(raw, ref, true, p);
  }
}

/** Appends \a v to \a out as big-endian bytes. */
template <typename T>
void
putBigEndian(std::string& out, T v)
{
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out.push_back(static_cast<char>(b[sizeof(T) - 1 - i]));
}

TEST_F(IoReaders, PlyBigEndianMixedTypesAndSkippedElements)
{
  // x as double, y as short, z as uchar, a skipped int list inside the vertex, normals
  // as float; faces with a uint count; an element after the faces that is never read.
  std::string f
    = "ply\r\nformat binary_big_endian 1.0\r\ncomment made by hand\r\n"
      "element vertex 3\r\nproperty double x\r\nproperty int16 y\r\n"
      "property list uchar int tags\r\nproperty uchar z\r\nproperty float nx\r\n"
      "property float ny\r\nproperty float nz\r\n"
      "element face 1\r\nproperty list uint int vertex_indices\r\n"
      "element edge 1\r\nproperty int vertex1\r\nend_header\r\n";
  for (int i = 0; i < 3; ++i) {
    putBigEndian<double>(f, 0.5 + i);
    putBigEndian<std::int16_t>(f, static_cast<std::int16_t>(-1000 * i));
    f.push_back(static_cast<char>(i)); // i tags
    for (int t = 0; t < i; ++t)
      putBigEndian<std::int32_t>(f, 99);
    f.push_back(static_cast<char>(200 + i));
    putBigEndian<float>(f, 0.f);
    putBigEndian<float>(f, 1.f);
    putBigEndian<float>(f, static_cast<float>(-i));
  }
  putBigEndian<std::uint32_t>(f, 3);
  for (const std::int32_t v : {2, 0, 1})
    putBigEndian<std::int32_t>(f, v);
  // (edge data left out: it is after everything asked for and must not be needed)
  RawCloud raw;
  std::string error;
  ASSERT_TRUE(pcl_consensus::io::readPly("be.ply", f, true, raw, error)) << error;
  ASSERT_EQ(raw.positions.size(), 3u);
  ASSERT_EQ(raw.normals.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(raw.positions[i], Eigen::Vector3f(0.5f + i, -1000.f * i, 200.f + i));
    EXPECT_EQ(raw.normals[i], Eigen::Vector3f(0.f, 1.f, static_cast<float>(-i)));
  }
  ASSERT_EQ(raw.polygons.size(), 1u);
  EXPECT_EQ(raw.polygons[0].vertices, (std::vector<pcl::index_t>{2, 0, 1}));
}

TEST_F(IoReaders, PlyAsciiValuesMayWrapLines)
{
  const std::string f = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                        "property float y\nproperty float z\nelement face 1\n"
                        "property list uchar int vertex_index\nend_header\n"
                        "1 2\n3 4 5 6\n3 0 1\n1\n";
  RawCloud raw;
  std::string error;
  ASSERT_TRUE(pcl_consensus::io::readPly("w.ply", f, true, raw, error)) << error;
  ASSERT_EQ(raw.positions.size(), 2u);
  EXPECT_TRUE(raw.normals.empty());
  EXPECT_EQ(raw.positions[1], Eigen::Vector3f(4, 5, 6));
  ASSERT_EQ(raw.polygons.size(), 1u);
  EXPECT_EQ(raw.polygons[0].vertices, (std::vector<pcl::index_t>{0, 1, 1}));
}

/** \a file must fail with an error that names the file and contains \a why. */
template <typename Reader>
void
expectError(Reader read, const std::string& file, const std::string& why)
{
  RawCloud raw;
  std::string error;
  EXPECT_FALSE(read(file, raw, error)) << "accepted: " << file;
  EXPECT_NE(error.find(why), std::string::npos) << "error '" << error << "' for " << file;
  EXPECT_EQ(error.rfind("bad.", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
}

TEST_F(IoReaders, PlyErrors)
{
  auto ply = [](const std::string& f, RawCloud& raw, std::string& error) {
    return pcl_consensus::io::readPly("bad.ply", f, true, raw, error);
  };
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                           "property float y\nproperty float z\n";
  expectError(ply, "", "not a PLY file");
  expectError(ply, "plyx\n", "not a PLY file");
  expectError(ply, "ply\nformat xml 1.0\nend_header\n", "unknown format");
  expectError(ply, "ply\nformat ascii 2.0\nend_header\n", "unsupported version");
  expectError(ply, "ply\nelement vertex 1\nend_header\n", "no format line");
  expectError(ply, "ply\nformat ascii 1.0\nproperty float x\n", "before any element");
  expectError(ply, "ply\nformat ascii 1.0\nelement vertex -1\n", "bad element line");
  expectError(ply, head + "property list float int i\n", "bad list count type");
  expectError(ply, head + "property quad q\n", "unknown property type");
  expectError(ply, head + "wobble\n", "unknown keyword");
  expectError(ply, head, "no end_header");
  expectError(ply, head + "element vertex 1\nend_header\n", "two vertex elements");
  expectError(
    ply, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
    "no vertex x, y, z");
  expectError(ply, head + "end_header\n0 0 0\n1 1\n", "truncated");
  expectError(ply, head + "end_header\n0 0 0\n1 1 x\n", "expected a number");
  expectError(ply, head + "end_header\n0 0 0\n1 1 1e\n", "expected a number");
  expectError(ply,
              head
                + "element face 1\nproperty list uchar int vertex_indices\n"
                  "end_header\n0 0 0\n1 1 1\n3 0 -1 1\n",
              "bad vertex index");
  // A claim of 4e9 vertices in a tiny file is refused before anything is allocated.
  expectError(ply,
              "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
              "property float x\nproperty float y\nproperty float z\nend_header\n"
              "0123456789ab",
              "more vertices than 32-bit indices");
  expectError(ply,
              "ply\nformat binary_little_endian 1.0\nelement vertex 2\n"
              "property float x\nproperty float y\nproperty float z\nend_header\n"
              "0123456789ab",
              "ends inside vertex 0 of 2");
  std::string list = "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
                     "property float x\nproperty float y\nproperty float z\n"
                     "element face 1\nproperty list int int vertex_indices\nend_header\n";
  list.append(12, '\0');
  list += std::string("\xff\xff\xff\x7f", 4); // 2^31 - 1 corners
  expectError(ply, list, "ends inside face 0");
}

// ---------------------------------------------------------------- PCD

TEST_F(IoReaders, PcdMatchesPclOnSharedData)
{
  if (!haveData())
    GTEST_SKIP();
  {
    const std::string p = kData + "/bun0.pcd"; // ascii with normals
    pcl::PointCloud<pcl::PointNormal> ref;
    ASSERT_EQ(pcl::io::loadPCDFile(p, ref), 0);
    RawCloud raw;
    std::string error;
    ASSERT_TRUE(pcl_consensus::io::readPcd(p, slurp(p), raw, error)) << error;
    expectSamePoints(raw, ref, true, p);
    EXPECT_EQ(raw.height, 1u);
  }
  {
    // Kinect frame: binary_compressed, organized, NaN pixels kept in place here.
    const std::string p = kData + "/office1_kinect_organized.pcd";
    pcl::PointCloud<pcl::PointXYZ> ref;
    ASSERT_EQ(pcl::io::loadPCDFile(p, ref), 0);
    RawCloud raw;
    std::string error;
    ASSERT_TRUE(pcl_consensus::io::readPcd(p, slurp(p), raw, error)) << error;
    expectSamePoints(raw, ref, false, p);
    EXPECT_EQ(raw.height, 480u);
    EXPECT_EQ(raw.origin, ref.sensor_origin_.head<3>());
  }
}

TEST_F(IoReaders, PcdMatchesPclOnEveryModePclWrites)
{
  auto cloud = randomCloud(3000, 11);
  cloud.width = 60;
  cloud.height = 50; // organized
  cloud.sensor_origin_ = Eigen::Vector4f(1.5f, -2.f, 3.f, 0.f);
  // PointXYZRGBNormal adds padding and a packed colour between the fields we read.
  pcl::PointCloud<pcl::PointXYZRGBNormal> rgb;
  pcl::copyPointCloud(cloud, rgb);
  for (std::size_t i = 0; i < rgb.size(); ++i)
    rgb[i].rgba = static_cast<std::uint32_t>(i * 2654435761u);
  for (int mode = 0; mode < 3; ++mode) {
    for (const bool with_rgb : {false, true}) {
      const std::string p
        = path("m" + std::to_string(mode) + (with_rgb ? "rgb" : "") + ".pcd");
      pcl::PCDWriter writer;
      const int rc = with_rgb ? (mode == 0   ? writer.writeASCII(p, rgb, 9)
                                 : mode == 1 ? writer.writeBinary(p, rgb)
                                             : writer.writeBinaryCompressed(p, rgb))
                              : (mode == 0   ? writer.writeASCII(p, cloud, 9)
                                 : mode == 1 ? writer.writeBinary(p, cloud)
                                             : writer.writeBinaryCompressed(p, cloud));
      ASSERT_EQ(rc, 0) << p;
      pcl::PointCloud<pcl::PointNormal> ref;
      ASSERT_EQ(pcl::io::loadPCDFile(p, ref), 0) << p;
      RawCloud raw;
      std::string error;
      ASSERT_TRUE(pcl_consensus::io::readPcd(p, slurp(p), raw, error)) << error;
      expectSamePoints(raw, ref, true, p);
      EXPECT_EQ(raw.height, 50u) << p;
      EXPECT_EQ(raw.origin, Eigen::Vector3f(1.5f, -2.f, 3.f)) << p;
    }
  }
}

TEST_F(IoReaders, PcdOldHeadersAndWideTypes)
{
  // v0.5 style: no WIDTH (POINTS gives it); x as double, y as int16, z U8, a
  // 3-value field before them.
  const std::string f = "# old\nVERSION .5\nFIELDS a x y z\nSIZE 4 8 2 1\nTYPE F F I U\n"
                        "COUNT 3 1 1 1\nPOINTS 2\nDATA ascii\n1 2 3 0.25 -7 255\n\n"
                        "4 5 6 nan 8 0\n";
  RawCloud raw;
  std::string error;
  ASSERT_TRUE(pcl_consensus::io::readPcd("o.pcd", f, raw, error)) << error;
  ASSERT_EQ(raw.positions.size(), 2u);
  EXPECT_EQ(raw.positions[0], Eigen::Vector3f(0.25f, -7.f, 255.f));
  EXPECT_TRUE(std::isnan(raw.positions[1].x()));
  EXPECT_TRUE(raw.normals.empty());
}

TEST_F(IoReaders, PcdErrors)
{
  auto pcd = [](const std::string& f, RawCloud& raw, std::string& error) {
    return pcl_consensus::io::readPcd("bad.pcd", f, raw, error);
  };
  const std::string fields = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  expectError(pcd, "", "no DATA line");
  expectError(pcd, "garbage\n", "not a PCD file");
  expectError(pcd, fields + "WIDTH 1\nDATA xml\n", "unknown DATA");
  expectError(pcd, "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n",
              "disagree");
  expectError(pcd, "FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nDATA ascii\n0 0 0\n",
              "bad SIZE/TYPE/COUNT for field 'z'");
  expectError(pcd, "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nDATA ascii\n0 0 0\n",
              "bad SIZE/TYPE/COUNT");
  expectError(pcd, "FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n0 0 0\n",
              "no x, y, z fields");
  expectError(pcd, fields + "WIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n", "is not POINTS");
  expectError(pcd, fields + "WIDTH -2\nDATA ascii\n", "bad WIDTH");
  expectError(pcd, fields + "WIDTH 3000000000\nHEIGHT 3000000000\nDATA ascii\n",
              "too large");
  expectError(pcd, fields + "WIDTH 2\nDATA ascii\n0 0 0\n", "1 of 2 points");
  expectError(pcd, fields + "WIDTH 1\nDATA ascii\n0 0\n", "expected 3 numbers");
  expectError(pcd, fields + "WIDTH 1\nDATA ascii\n0 0 0 0\n", "more than 3 numbers");
  // A header claiming more points than the data can hold allocates nothing.
  expectError(pcd, fields + "WIDTH 100000000\nDATA binary\n0123456789ab",
              "more than the file's data can hold");
  expectError(pcd, fields + "WIDTH 100000000\nDATA binary_compressed\n0123456789ab",
              "more than the file's data can hold");
  expectError(pcd, fields + "WIDTH 2\nDATA binary\n0123456789ab0123",
              "more than the file's data can hold");
  expectError(pcd, fields + "WIDTH 1\nDATA binary_compressed\n1234", "no size header");
  std::string sizes = fields + "WIDTH 1\nDATA binary_compressed\n";
  putBigEndian<std::uint32_t>(sizes, 0x0c000000u); // (little-endian 12)
  putBigEndian<std::uint32_t>(sizes, 0x0d000000u); // 13 != 12 = 1 point x 12 bytes
  sizes.append(12, 'x');
  expectError(pcd, sizes, "sizes disagree");
  std::string corrupt = fields + "WIDTH 1\nDATA binary_compressed\n";
  putBigEndian<std::uint32_t>(corrupt, 0x02000000u); // 2 bytes of LZF
  putBigEndian<std::uint32_t>(corrupt, 0x0c000000u); // to 12 bytes
  corrupt += std::string("\x20\x05", 2);             // a back-reference before the start
  expectError(pcd, corrupt, "corrupt");
}

// ---------------------------------------------------------------- LZF

TEST(Lzf, DecodesWhatPclCompresses)
{
  std::mt19937 rng(5);
  for (int round = 0; round < 40; ++round) {
    // Runs, repeats at every distance and random bytes: all three LZF record kinds.
    std::vector<unsigned char> data(1 + rng() % 20000);
    for (std::size_t i = 0; i < data.size(); ++i) {
      const unsigned kind = (i / 97 + round) % 3;
      data[i] = kind == 0   ? static_cast<unsigned char>(rng())
                : kind == 1 ? static_cast<unsigned char>(i % 7)
                            : (i > 300 ? data[i - 1 - rng() % 300] : 42);
    }
    std::vector<unsigned char> packed(data.size() * 2 + 64);
    const unsigned n
      = pcl::lzfCompress(data.data(), static_cast<unsigned>(data.size()), packed.data(),
                         static_cast<unsigned>(packed.size()));
    ASSERT_GT(n, 0u);
    std::vector<unsigned char> out(data.size());
    ASSERT_TRUE(pcl_consensus::io::lzfDecode(packed.data(), n, out.data(), out.size()));
    EXPECT_EQ(out, data) << "round " << round;
    // One byte more or less expected, or a cut stream: refused, never overrun.
    std::vector<unsigned char> longer(data.size() + 1);
    EXPECT_FALSE(
      pcl_consensus::io::lzfDecode(packed.data(), n, longer.data(), longer.size()));
    if (data.size() > 1) {
      EXPECT_FALSE(
        pcl_consensus::io::lzfDecode(packed.data(), n, out.data(), out.size() - 1));
    }
    EXPECT_FALSE(
      pcl_consensus::io::lzfDecode(packed.data(), n - 1, out.data(), out.size()));
  }
}

TEST(Lzf, RejectsMalformedStreams)
{
  unsigned char out[16];
  const unsigned char literal_past_input[] = {5, 'a', 'b'};
  EXPECT_FALSE(pcl_consensus::io::lzfDecode(literal_past_input, 3, out, 6));
  const unsigned char ref_before_start[] = {0, 'a', 0x20, 0x01}; // distance 2 > 1 byte
  EXPECT_FALSE(pcl_consensus::io::lzfDecode(ref_before_start, 4, out, 4));
  const unsigned char ref_cut[] = {0, 'a', 0xe0};
  EXPECT_FALSE(pcl_consensus::io::lzfDecode(ref_cut, 3, out, 12));
  const unsigned char run[] = {0, 'a', 0x20, 0x00}; // "a" then 3 copies of it
  ASSERT_TRUE(pcl_consensus::io::lzfDecode(run, 4, out, 4));
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out), 4), "aaaa");
}

// ---------------------------------------------------------------- VTK

TEST_F(IoReaders, VtkMatchesVtkOnWhatPclWrites)
{
  if (!kVtkReferenceUsable)
    GTEST_SKIP() << "VTK's reader through prebuilt PCL mixes Eigen allocators under ASan";
  const auto cloud = randomCloud(400, 2);
  pcl::PolygonMesh mesh;
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(cloud, xyz);
  for (auto& p : xyz)
    if (!std::isfinite(p.y))
      p.y = 0.f; // VTK's ASCII reader does not parse "nan"
  pcl::toPCLPointCloud2(xyz, mesh.cloud);
  for (int f = 0; f < 300; ++f) {
    pcl::Vertices v;
    for (int k = 0; k < 3 + f % 3; ++k)
      v.vertices.push_back(static_cast<pcl::index_t>((f * 7 + k * 13) % xyz.size()));
    mesh.polygons.push_back(v);
  }
  // PCL's own ASCII writer (classic cells) and VTK's writer through PCL, ASCII and
  // BINARY (VTK 9 writes the 5.1 OFFSETS/CONNECTIVITY layout).
  for (int writer = 0; writer < 3; ++writer) {
    const std::string p = path("w" + std::to_string(writer) + ".vtk");
    if (writer == 0)
      ASSERT_EQ(pcl::io::saveVTKFile(p, mesh, 9), 0);
    else
      ASSERT_TRUE(pcl::io::savePolygonFileVTK(p, mesh, writer == 2));
    pcl::PolygonMesh back; // through VTK's own legacy reader
    ASSERT_GT(pcl::io::loadPolygonFileVTK(p, back), 0);
    RawCloud raw;
    std::string error;
    ASSERT_TRUE(pcl_consensus::io::readVtk(p, slurp(p), true, raw, error)) << error;
    pcl::PointCloud<pcl::PointXYZ> ref;
    pcl::fromPCLPointCloud2(back.cloud, ref);
    expectSamePoints(raw, ref, false, p);
    expectSameFaces(raw.polygons, back.polygons, p);
    expectSameFaces(raw.polygons, mesh.polygons, p);
    if (writer == 2) // binary: the exact floats
      expectSamePoints(raw, xyz, false, p);
  }
}

/** A two-triangle square in legacy VTK, classic or 5.1 cells, ASCII or BINARY, with
 * normals, the attributes a reader must skip, and one strip. */
std::string
squareVtk(bool binary, bool v51)
{
  std::string f = std::string("# vtk DataFile Version ") + (v51 ? "5.1" : "3.0")
                  + "\nsquare\n" + (binary ? "BINARY" : "ASCII") + "\nDATASET POLYDATA\n";
  auto ints = [&](const std::vector<long long>& v, bool wide) {
    for (const long long x : v)
      if (!binary)
        f += std::to_string(x) + " ";
      else if (wide)
        putBigEndian<std::int64_t>(f, x);
      else
        putBigEndian<std::int32_t>(f, static_cast<std::int32_t>(x));
    f += "\n";
  };
  auto floats = [&](const std::vector<float>& v) {
    for (const float x : v)
      if (binary)
        putBigEndian<float>(f, x);
      else
        f += std::to_string(x) + " ";
    f += "\n";
  };
  f += "POINTS 4 float\n";
  floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.5f});
  if (v51) {
    f += "POLYGONS 3 6\nOFFSETS vtktypeint64\n";
    ints({0, 3, 6}, true);
    f += "CONNECTIVITY vtktypeint64\n";
    ints({0, 1, 2, 0, 2, 3}, true);
    f += "TRIANGLE_STRIPS 2 4\nOFFSETS vtktypeint64\n";
    ints({0, 4}, true);
    f += "CONNECTIVITY vtktypeint64\n";
    ints({0, 1, 3, 2}, true);
  } else {
    f += "LINES 1 3\n";
    ints({2, 0, 2}, false);
    f += "POLYGONS 2 8\n";
    ints({3, 0, 1, 2, 3, 0, 2, 3}, false);
    f += "TRIANGLE_STRIPS 1 5\n";
    ints({4, 0, 1, 3, 2}, false);
  }
  f += "POINT_DATA 4\nSCALARS height float 1\nLOOKUP_TABLE default\n";
  floats({0, 0, 0, 0.5f});
  f += "NORMALS normals float\n";
  floats({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  f += "FIELD extra 1\nweights 2 4 float\n";
  floats({1, 2, 3, 4, 5, 6, 7, 8});
  // Cells: 2 polygons + 1 strip, and the classic file's line.
  const int cells = v51 ? 3 : 4;
  f += "CELL_DATA " + std::to_string(cells) + "\nCOLOR_SCALARS rgb 3\n";
  for (int c = 0; c < cells; ++c)
    if (binary)
      f += std::string("\x10\x80\xff", 3);
    else
      f += "0.1 0.5 1\n";
  f += "\n";
  return f;
}

TEST_F(IoReaders, VtkBinaryAnd51LayoutsMatchVtk)
{
  for (const bool binary : {false, true})
    for (const bool v51 : {false, true}) {
      const std::string name = std::string(binary ? "b" : "a") + (v51 ? "51" : "30");
      const std::string text = squareVtk(binary, v51);
      RawCloud raw;
      std::string error;
      ASSERT_TRUE(pcl_consensus::io::readVtk(name, text, true, raw, error))
        << name << ": " << error;
      ASSERT_EQ(raw.positions.size(), 4u) << name;
      EXPECT_EQ(raw.positions[3], Eigen::Vector3f(0, 1, 0.5f)) << name;
      ASSERT_EQ(raw.normals.size(), 4u) << name;
      EXPECT_EQ(raw.normals[2], Eigen::Vector3f(0, 0, 1)) << name;
      raw.normals.clear(); // (the reference below is positions only)
      // Two polygons, then the strip 0 1 3 2 as (0 1 3) and (3 1 2): same orientation.
      const std::vector<std::vector<pcl::index_t>> expected
        = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {3, 1, 2}};
      ASSERT_EQ(raw.polygons.size(), expected.size()) << name;
      for (std::size_t k = 0; k < expected.size(); ++k)
        EXPECT_EQ(raw.polygons[k].vertices, expected[k]) << name << " cell " << k;
      // VTK's own reader (through PCL) sees the same points and cells.
      if (!kVtkReferenceUsable)
        continue;
      std::ofstream(path(name + ".vtk"), std::ios::binary) << text;
      pcl::PolygonMesh mesh;
      ASSERT_GT(pcl::io::loadPolygonFileVTK(path(name + ".vtk"), mesh), 0) << name;
      pcl::PointCloud<pcl::PointXYZ> ref;
      pcl::fromPCLPointCloud2(mesh.cloud, ref);
      expectSamePoints(raw, ref, false, name);
      ASSERT_GE(mesh.polygons.size(), 2u) << name;
      for (std::size_t k = 0; k < 2; ++k)
        EXPECT_EQ(mesh.polygons[k].vertices, expected[k]) << name;
    }
}

TEST_F(IoReaders, VtkErrors)
{
  auto vtk = [](const std::string& f, RawCloud& raw, std::string& error) {
    return pcl_consensus::io::readVtk("bad.vtk", f, true, raw, error);
  };
  const std::string head = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\n";
  expectError(vtk, "", "not a legacy VTK file");
  expectError(vtk, "# vtk DataFile Version 3.0\nt\nXML\n", "expected ASCII or BINARY");
  expectError(vtk, "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n",
              "only DATASET POLYDATA");
  expectError(vtk, head, "no POINTS section");
  expectError(vtk, head + "POINTS 2 float\n0 0 0 1 1\n", "file ends inside");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOINTS 1 float\n0 0 0\n", "two POINTS");
  expectError(vtk, head + "POINTS 1 quaternion\n", "bad POINTS line");
  expectError(vtk, head + "POINTS 4000000000 float\n0 0 0\n", "more points than 32-bit");
  expectError(vtk, head + "POINTS 99999 float\n0 0 0\n", "more points than the file");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOLYGONS 1 4\n3 0 0\n",
              "file ends inside");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOLYGONS 1 3\n3 0 0\n",
              "records do not match");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOLYGONS 2 4\n3 0 0 0\n",
              "records do not match");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOLYGONS 1 4\n3 0 -1 0\n",
              "bad point index");
  expectError(vtk,
              head
                + "POINTS 1 float\n0 0 0\nPOLYGONS 2 3\nOFFSETS vtktypeint64\n0 3\n"
                  "CONNECTIVITY vtktypeint64\n0 0\n",
              "file ends inside");
  expectError(vtk,
              head
                + "POINTS 1 float\n0 0 0\nPOLYGONS 2 3\nOFFSETS vtktypeint64\n0 4\n"
                  "CONNECTIVITY vtktypeint64\n0 0 0\n",
              "out of order or out of range");
  expectError(vtk,
              head + "POINTS 1 float\n0 0 0\nPOLYGONS 2 3\nOFFSETS vtktypeint64\n0 3\n",
              "OFFSETS without CONNECTIVITY");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nSPLINES 3\n", "unknown section");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOINT_DATA 99999999\n",
              "bad POINT_DATA");
  expectError(vtk, head + "POINTS 1 float\n0 0 0\nPOINT_DATA 1\nSCALARS s float 9\n",
              "bad SCALARS component count");
  // 64-bit ids are read exactly: INT64_MAX is an offset out of range, not a double
  // converted back to an integer (undefined behaviour, found by the fuzzer).
  std::string wide = "# vtk DataFile Version 5.1\nt\nBINARY\nDATASET POLYDATA\n"
                     "POINTS 1 float\n";
  wide.append(12, '\0');
  wide += "\nPOLYGONS 2 3\nOFFSETS vtktypeint64\n";
  putBigEndian<std::int64_t>(wide, 0);
  putBigEndian<std::int64_t>(wide, std::numeric_limits<std::int64_t>::max());
  wide += "\nCONNECTIVITY vtktypeint64\n";
  for (int k = 0; k < 3; ++k)
    putBigEndian<std::int64_t>(wide, 0);
  expectError(vtk, wide, "out of order or out of range");
  std::string huge_id = wide.substr(0, wide.size() - 8);
  putBigEndian<std::uint64_t>(huge_id, ~0ULL);
  huge_id.replace(huge_id.find("CONNECTIVITY vtktypeint64"), 25,
                  "CONNECTIVITY vtktypeuint64");
  expectError(vtk, huge_id, "bad integer");
  std::string binary = "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET POLYDATA\n"
                       "POINTS 2 float\n";
  binary.append(20, '\0'); // 5 of the 6 floats
  expectError(vtk, binary, "data ends inside a block of 6 values");
}

} // namespace
