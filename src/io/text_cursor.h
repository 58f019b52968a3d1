/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (not installed): the tokenizer shared by the text formats' readers.
 */
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <string>
#include <system_error>

namespace pcl_consensus {
namespace io {

/** \brief A cursor over a text buffer: tokens are separated by spaces, tabs and CR, lines
 * by LF. Every read checks the buffer end, so a truncated or binary file only fails a
 * read. No allocation except readWord(). */
struct TextCursor
{
  const char* p;
  const char* end;
  std::size_t line = 1;

  TextCursor(const char* begin, const char* stop) : p(begin), end(stop) {}

  bool atEnd() const { return p >= end; }
  void skipBlanks()
  {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r'))
      ++p;
  }
  /** Skips blanks and line breaks (formats whose values may wrap across lines). */
  void skipSpace()
  {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) {
      if (*p == '\n')
        ++line;
      ++p;
    }
  }
  bool atLineEnd()
  {
    skipBlanks();
    return p >= end || *p == '\n';
  }
  void nextLine()
  {
    while (p < end && *p != '\n')
      ++p;
    if (p < end) {
      ++p;
      ++line;
    }
  }
  /** One real on this line; "nan" and "inf" are accepted (from_chars does), a leading
   * '+' is allowed, and a value beyond the float range saturates to ±inf or 0. */
  bool readFloat(float& v)
  {
    double d = 0.0;
    skipBlanks();
    if (p < end && *p == '+')
      ++p;
    const std::from_chars_result r = std::from_chars(p, end, v);
    if (r.ec == std::errc::result_out_of_range) {
      if (!readDouble(d))
        return false;
      v = static_cast<float>(d);
      return true;
    }
    if (r.ec != std::errc())
      return false;
    p = r.ptr;
    return true;
  }
  /** One real on this line in double precision (same rules as readFloat()). */
  bool readDouble(double& v)
  {
    skipBlanks();
    if (p < end && *p == '+')
      ++p;
    const std::from_chars_result r = std::from_chars(p, end, v);
    if (r.ec == std::errc::result_out_of_range) {
      // from_chars reports overflow and underflow alike; strtod (on a bounded copy, the
      // buffer is not NUL-terminated) saturates each the right way.
      char copy[128];
      const std::size_t n = static_cast<std::size_t>(r.ptr - p);
      if (n >= sizeof(copy))
        return false;
      for (std::size_t i = 0; i < n; ++i)
        copy[i] = p[i];
      copy[n] = '\0';
      v = std::strtod(copy, nullptr);
      p = r.ptr;
      return true;
    }
    if (r.ec != std::errc())
      return false;
    p = r.ptr;
    return true;
  }
  bool readLong(long long& v)
  {
    skipBlanks();
    if (p < end && *p == '+')
      ++p;
    const std::from_chars_result r = std::from_chars(p, end, v);
    if (r.ec != std::errc())
      return false;
    p = r.ptr;
    return true;
  }
  /** Whether the next characters on this line end a token (blank, line end, buffer end):
   * "12abc" is not the number 12. */
  bool atTokenEnd() const
  {
    return p >= end || *p == ' ' || *p == '\t' || *p == '\r' || *p == '\n';
  }
  /** The next whitespace-delimited token on this line (empty at line end). */
  std::string readWord()
  {
    skipBlanks();
    const char* b = p;
    while (!atTokenEnd())
      ++p;
    return std::string(b, p);
  }
  /** Skips the next token on this line; false at line end. */
  bool skipWord()
  {
    skipBlanks();
    const char* b = p;
    while (!atTokenEnd())
      ++p;
    return p != b;
  }
};

/** "path:line", the prefix of a text reader's error. */
inline std::string
where(const std::string& path, std::size_t line)
{
  return path + ":" + std::to_string(line);
}

/** Reads the whole of \a path into \a bytes; false with \a error ("cannot open/read
 * path") otherwise. Cost: one read of the file. */
bool readWholeFile(const std::string& path, std::string& bytes, std::string& error);

} // namespace io
} // namespace pcl_consensus
