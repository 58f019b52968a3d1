# Cross-compiling for aarch64 (arm64) Linux with Debian's cross toolchain
# (g++-aarch64-linux-gnu) against a sysroot of arm64 Debian packages unpacked with dpkg -x
# (.ci/cross_aarch64.sh builds one; docs/platforms.md).
#
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DPCL_CONSENSUS_ARM64_SYSROOT=/opt/sysroot-arm64 ...
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(PCL_CONSENSUS_ARM64_SYSROOT "/opt/sysroot-arm64" CACHE PATH
    "Root of the unpacked arm64 packages (PCL, Boost, FLANN, Eigen, libc)")
# try_compile projects see the cache only through this list.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES PCL_CONSENSUS_ARM64_SYSROOT)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_SYSROOT "${PCL_CONSENSUS_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH "${PCL_CONSENSUS_ARM64_SYSROOT}")
# Programs (moc, protoc, ...) from the host, everything else from the sysroot only.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
# pkg-config (PCL's FindFLANN, Eigen) must read the sysroot's .pc files and prefix their
# paths with it, or FLANN's liblz4 resolves to the host's /usr/lib/aarch64-linux-gnu.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR}
    "${PCL_CONSENSUS_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${PCL_CONSENSUS_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${PCL_CONSENSUS_ARM64_SYSROOT}")
# The unpacked libraries were never registered with ld.so: the linker resolves their own
# dependencies through the sysroot's library folders.
foreach(dir lib/aarch64-linux-gnu usr/lib/aarch64-linux-gnu)
  string(APPEND _pcl_consensus_rpath_link
         " -Wl,-rpath-link,${PCL_CONSENSUS_ARM64_SYSROOT}/${dir}")
endforeach()
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_pcl_consensus_rpath_link}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${_pcl_consensus_rpath_link}")
# Executables are run under qemu-user (ctest and add_test use this).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L ${PCL_CONSENSUS_ARM64_SYSROOT})
