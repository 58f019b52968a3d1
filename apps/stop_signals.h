/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 *
 * Signal set-up of the command-line front ends (pcl_consensus_mesh and the MPI driver).
 * Header-only.
 */
#pragma once

#include <csignal>
#include <cstring>

#include <signal.h>

namespace pcl_consensus {
namespace app {

/** \brief SIGINT/SIGTERM call \a handler, which asks the library to stop (a second one
 * kills: SA_RESETHAND); SIGXFSZ is ignored so that a write over RLIMIT_FSIZE fails
 * (EFBIG) and is reported as one line instead of killing the process. */
inline void
installStopSignals(void (*handler)(int))
{
  struct sigaction sa;
  std::memset(&sa, 0, sizeof(sa));
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGXFSZ, SIG_IGN);
}

} // namespace app
} // namespace pcl_consensus
