/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * AtomicFile: temporary in the target's directory, checked writes, fsync, rename.
 */
#include <pcl_consensus/atomic_file.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace pcl_consensus {

std::string
directoryOf(const std::string& path)
{
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos)
    return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

namespace {

std::string
baseNameOf(const std::string& path)
{
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

} // namespace

AtomicFile::AtomicFile(const std::string& path) : path_(path)
{
  // ".NAME.tmp.PID.XXXXXX": hidden, names its target and its writer; mkstemp makes it
  // unique (0600, O_EXCL), so concurrent writers of one target never share a file.
  const std::string dir = directoryOf(path);
  std::string templ = (dir == "." && path.find('/') == std::string::npos ? "" : dir + "/")
                      + "." + baseNameOf(path) + ".tmp."
                      + std::to_string(static_cast<long>(::getpid())) + ".XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  fd_ = ::mkstemp(buf.data());
  if (fd_ < 0) {
    error_
      = "cannot create " + path + " (temporary in " + dir + "): " + std::strerror(errno);
    return;
  }
  tmp_ = buf.data();
  // mkstemp creates 0600; a mesh is an ordinary file: 0666 less the umask.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd_, 0666 & ~mask);
}

AtomicFile::~AtomicFile()
{
  discard();
}

void
AtomicFile::failWith(const std::string& what)
{
  if (error_.empty())
    error_ = what;
}

bool
AtomicFile::write(const void* data, std::size_t size)
{
  if (!isOpen())
    return false;
  const char* p = static_cast<const char*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd_, p, size);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0) {
      // EFBIG (RLIMIT_FSIZE, SIGXFSZ ignored), ENOSPC, EIO, EDQUOT.
      failWith("cannot write " + path_ + ": " + std::strerror(n < 0 ? errno : ENOSPC));
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool
AtomicFile::commit(const std::atomic<bool>* cancel)
{
  if (fd_ < 0) {
    failWith("cannot write " + path_);
    return false;
  }
  if (cancel && cancel->load())
    failWith("cancelled writing " + path_);
  // Data on disk before the rename: else a crash right after it could leave an empty
  // file under the target's name on some file systems.
  if (error_.empty() && ::fsync(fd_) != 0)
    failWith("cannot write " + path_ + ": fsync: " + std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0)
    failWith("cannot write " + path_ + ": close: " + std::strerror(errno));
  if (error_.empty() && ::rename(tmp_.c_str(), path_.c_str()) != 0)
    failWith("cannot write " + path_ + ": rename: " + std::strerror(errno));
  if (!error_.empty()) {
    ::unlink(tmp_.c_str());
    tmp_.clear();
    return false;
  }
  tmp_.clear();
  // The rename itself durable (best effort: some file systems refuse O_RDONLY dirs).
  const int dfd = ::open(directoryOf(path_).c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return true;
}

void
AtomicFile::discard()
{
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!tmp_.empty()) {
    ::unlink(tmp_.c_str());
    tmp_.clear();
  }
}

bool
writeFileAtomically(const std::string& path, const std::string& contents,
                    std::string& error)
{
  AtomicFile file(path);
  if (file.write(contents.data(), contents.size()) && file.commit()) {
    error.clear();
    return true;
  }
  error = file.error();
  return false;
}

} // namespace pcl_consensus
