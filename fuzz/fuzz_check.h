/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace pcl_consensus {
namespace fuzz {

/** Aborts (libFuzzer then saves the input as a crash) when an invariant fails. */
inline void
require(bool ok, const char* what, const std::string& detail = {})
{
  if (!ok) {
    std::fprintf(stderr, "invariant violated: %s %s\n", what, detail.c_str());
    std::abort();
  }
}

} // namespace fuzz
} // namespace pcl_consensus
