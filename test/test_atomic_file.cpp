/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * AtomicFile (atomic_file.h): a target appears whole or not at all; a failed write
 * (RLIMIT_FSIZE, a stop request) leaves an earlier file byte-identical and no
 * temporary behind.
 */
#include <pcl_consensus/atomic_file.h>
#include <pcl_consensus/cloud_io.h>

#include "cloud_generators.h"

#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include <dirent.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace pcl_consensus;

namespace {

std::string
scratchDir()
{
  char templ[] = "/tmp/pcl_consensus_atomic_XXXXXX";
  const char* d = ::mkdtemp(templ);
  return d ? d : "/tmp";
}

std::string
slurp(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/** Names in \a dir other than . and .. */
std::vector<std::string>
entries(const std::string& dir)
{
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
        names.push_back(e->d_name);
    ::closedir(d);
  }
  return names;
}

} // namespace

TEST(AtomicFile, WritesWholeAndLeavesNoTemporary)
{
  const std::string dir = scratchDir(), path = dir + "/out.txt";
  std::string error;
  ASSERT_TRUE(writeFileAtomically(path, "first\n", error)) << error;
  EXPECT_EQ(slurp(path), "first\n");
  ASSERT_TRUE(writeFileAtomically(path, "second\n", error)) << error;
  EXPECT_EQ(slurp(path), "second\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  {
    AtomicFile f(path);
    ASSERT_TRUE(f.isOpen());
    EXPECT_EQ(
      f.temporaryPath().rfind(dir + "/.out.txt.tmp." + std::to_string(getpid()), 0), 0u)
      << f.temporaryPath();
    f.write("partial", 7);
    // Destroyed uncommitted: the target keeps its content, the temporary goes.
  }
  EXPECT_EQ(slurp(path), "second\n");
  EXPECT_EQ(entries(dir).size(), 1u);
}

TEST(AtomicFile, CancelledCommitKeepsTheTarget)
{
  const std::string dir = scratchDir(), path = dir + "/m.ply";
  const auto cloud = test::evenSphere(500);
  Triangles tris = {Triangle(0, 1, 2)};
  std::string error;
  ASSERT_TRUE(writeMesh(path, *cloud, tris, MeshWriteOptions(), error)) << error;
  const std::string before = slurp(path);
  std::atomic<bool> stop{true};
  MeshWriteOptions o;
  o.cancel = &stop;
  o.ascii = true;
  EXPECT_FALSE(writeMesh(path, *cloud, tris, o, error));
  EXPECT_NE(error.find("cancelled"), std::string::npos) << error;
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(entries(dir).size(), 1u);
}

/** In a child process under RLIMIT_FSIZE (SIGXFSZ ignored: the write fails with
 * EFBIG), a mesh larger than the limit is refused and the earlier file survives. */
TEST(AtomicFile, FileSizeLimitLeavesTheEarlierFileByteIdentical)
{
  const std::string dir = scratchDir(), path = dir + "/big.ply";
  const auto cloud = test::evenSphere(20000);
  std::string error;
  ASSERT_TRUE(writeMesh(path, *cloud, {}, MeshWriteOptions(), error)) << error;
  const std::string before = slurp(path);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{64 * 1024, 64 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    MeshWriteOptions o;
    o.ascii = true; // several MB
    std::string e;
    const bool ok = writeMesh(path, *cloud, {}, o, e);
    ::_exit(ok ? 0 : (e.find("File too large") != std::string::npos ? 3 : 4));
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3); // failed, and said why
  EXPECT_EQ(slurp(path), before);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"big.ply"});
}

TEST(AtomicFile, UnwritableDirectoryIsAnError)
{
  std::string error;
  EXPECT_FALSE(writeFileAtomically("/nonexistent_dir_xyz/out.json", "x", error));
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
}
