/*
 * pcl_consensus — consensus meshing for the Point Cloud Library.
 * SPDX-License-Identifier: BSD-3-Clause
 */
#pragma once

/* Which SIMD kernels exist and which ones the library calls (docs/platforms.md).
 * Internal: not part of the API.
 *
 * PCL_CONSENSUS_HAVE_SSE2  1 when the compiler targets SSE2 (every x86-64 compiler:
 *                          GCC/Clang define __SSE2__, MSVC _M_X64): the SSE2 kernels are
 *                          compiled, so the tests can compare them with the scalar ones
 *                          in every configuration of such a machine.
 * PCL_CONSENSUS_USE_SSE2   1 when, in addition, the library dispatches to them: the CMake
 *                          option PCL_CONSENSUS_SIMD is ON (it defines
 *                          PCL_CONSENSUS_NO_SIMD when OFF).
 *
 * Elsewhere (aarch64, 32-bit ARM, POWER, RISC-V, ...) the scalar kernels are used. Every
 * SIMD kernel performs the scalar kernel's IEEE operations in the same order on each
 * lane, and the library is compiled without floating-point contraction
 * (-ffp-contract=off), so both give the same bits, hence the same meshes.
 */

#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#define PCL_CONSENSUS_HAVE_SSE2 1
#include <emmintrin.h>
#else
#define PCL_CONSENSUS_HAVE_SSE2 0
#endif

#if PCL_CONSENSUS_HAVE_SSE2 && !defined(PCL_CONSENSUS_NO_SIMD)
#define PCL_CONSENSUS_USE_SSE2 1
#else
#define PCL_CONSENSUS_USE_SSE2 0
#endif
