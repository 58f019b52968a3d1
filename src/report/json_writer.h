/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Internal (not installed): used by mesh_report.cpp and pipeline_report.cpp.
 */
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

namespace pcl_consensus {

struct MeshReport;

namespace detail {

/** \brief Minimal streaming JSON writer: the module's one writer of JSON (mesh report,
 * pipeline report). Members are written in call order; commas, indentation and string
 * escaping are handled here. Reals use 10 significant digits, non-finite ones are null.
 */
class JsonWriter
{
public:
  JsonWriter(std::ostream& out, int indent) : out_(out), indent_(indent) {}

  void begin(const char* key = nullptr)
  {
    if (key)
      this->key(key);
    else
      separate();
    out_ << '{';
    first_.push_back(true);
  }

  void end()
  {
    const bool empty = first_.back();
    first_.pop_back();
    if (!empty && indent_ > 0)
      out_ << '\n' << std::string(first_.size() * indent_, ' ');
    out_ << '}';
  }

  void field(const char* key, std::size_t v)
  {
    this->key(key);
    out_ << v;
  }
  void field(const char* key, long long v)
  {
    this->key(key);
    out_ << v;
  }
  void field(const char* key, bool v)
  {
    this->key(key);
    out_ << (v ? "true" : "false");
  }
  void field(const char* key, double v)
  {
    this->key(key);
    number(v);
  }
  void field(const std::string& key, double v)
  {
    this->key(key);
    number(v);
  }
  void field(const char* key, const std::string& v)
  {
    this->key(key);
    string(v);
  }
  void field(const char* key, unsigned v) { field(key, static_cast<std::size_t>(v)); }
  void field(const char* key, const char* v) { field(key, std::string(v)); }
  void null(const char* key)
  {
    this->key(key);
    out_ << "null";
  }

private:
  /** Comma before every member but the first, then a new line (or a space). */
  void separate()
  {
    if (first_.empty())
      return;
    const bool first = first_.back();
    first_.back() = false;
    if (!first)
      out_ << ',';
    if (indent_ > 0)
      out_ << '\n' << std::string(first_.size() * indent_, ' ');
    else if (!first)
      out_ << ' ';
  }

  void key(const std::string& k)
  {
    separate();
    string(k);
    out_ << ": ";
  }

  void number(double v)
  {
    if (!std::isfinite(v)) {
      out_ << "null";
      return;
    }
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.10g", v);
    out_ << buf;
  }

  void string(const std::string& s)
  {
    out_ << '"';
    for (unsigned char c : s) {
      if (c == '"' || c == '\\')
        out_ << '\\' << c;
      else if (c < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof(buf), "\\u%04x", c);
        out_ << buf;
      } else
        out_ << c;
    }
    out_ << '"';
  }

  std::ostream& out_;
  int indent_;
  std::vector<bool> first_;
};

/** \brief The members of a MeshReport (writeJson() of mesh_report.h without the braces),
 * for writers that add their own sections (the pipeline report). */
void writeMeshReportMembers(JsonWriter& writer, const MeshReport& report);

} // namespace detail
} // namespace pcl_consensus
