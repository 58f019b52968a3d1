/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * --version for every app: "NAME VERSION" on stdout, exit 0 (docs/app.md "Exit codes").
 * The version is the project()'s in CMakeLists.txt, through the generated version.h.
 */
#pragma once

#include <pcl_consensus/version.h>

#include <cstdio>
#include <cstring>

namespace pcl_consensus {
namespace apps {

/** True (after printing "\a name VERSION") when an argument is --version. */
inline bool
printVersionIfAsked(int argc, const char* const* argv, const char* name)
{
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--version") == 0) {
      std::printf("%s %s\n", name, PCL_CONSENSUS_VERSION_STRING);
      return true;
    }
  return false;
}

} // namespace apps
} // namespace pcl_consensus
