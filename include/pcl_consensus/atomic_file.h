/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <atomic>
#include <cstddef>
#include <string>

namespace pcl_consensus {

/** \brief A file that appears whole or not at all (issue 17.1).
 *
 * The bytes go to a temporary `.NAME.tmp.PID.XXXXXX` (mkstemp) in the directory of
 * `DIR/NAME`, so that the final rename() stays on one file system. commit() checks
 * every write, fsync()s, closes, checks the close, and renames the temporary over the
 * target (then fsyncs the directory, best effort): readers see the old file or the
 * complete new one, never a truncated one. Any failure — a short write (disk full,
 * RLIMIT_FSIZE with SIGXFSZ ignored: EFBIG), an I/O error at fsync or close, a stop
 * request — removes the temporary and leaves the target as it was; so does destroying
 * an uncommitted AtomicFile. Only a process killed outright (SIGKILL, power loss)
 * leaves its temporary behind, under that recognisable name; the target is intact.
 * Not thread-safe (one writer per object); distinct objects are independent.
 */
class AtomicFile
{
public:
  /** \brief Creates the temporary for \a path; check isOpen().
   * \param[in] path the target file; its directory must exist and be writable */
  explicit AtomicFile(const std::string& path);
  /** \brief An uncommitted file is discarded (the temporary removed). */
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /** \brief The temporary exists and no write has failed yet.
   * \return true while writing can go on */
  bool isOpen() const { return fd_ >= 0 && error_.empty(); }

  /** \brief Appends \a size bytes (retrying partial writes and EINTR); false, with
   * error() set and everything later ignored, on the first failure.
   * \param[in] data the bytes
   * \param[in] size their count
   * \return true when every byte was written */
  bool write(const void* data, std::size_t size);

  /** \brief Makes the file the target: false (error() set, temporary removed, target
   * untouched) when anything failed or \a *cancel (may be null) is true.
   * \param[in] cancel a stop flag checked before the rename; may be null (default)
   * \return true when the target now holds the complete file */
  bool commit(const std::atomic<bool>* cancel = nullptr);

  /** \brief Removes the temporary without touching the target. */
  void discard();

  /** \brief One line saying what failed ("cannot write out.ply: File too large").
   * \return the error, empty while nothing failed */
  const std::string& error() const { return error_; }

  /** \brief The temporary's path (empty when it could not be created).
   * \return the path, or empty */
  const std::string& temporaryPath() const { return tmp_; }

private:
  void failWith(const std::string& what);

  std::string path_;
  std::string tmp_;
  int fd_ = -1;
  std::string error_;
};

/** \brief The directory of \a path ("." for a bare name, "/" at the root): where an
 * AtomicFile for it puts its temporary.
 * \param[in] path a file path
 * \return its directory */
std::string directoryOf(const std::string& path);

/** \brief Writes \a contents to \a path through an AtomicFile; false with \a error set
 * (and \a path as it was) on failure.
 * \param[in] path the target file
 * \param[in] contents the bytes written
 * \param[out] error the reason on failure
 * \return true when \a path holds \a contents */
bool writeFileAtomically(const std::string& path, const std::string& contents,
                         std::string& error);

} // namespace pcl_consensus
