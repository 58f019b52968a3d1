#!/usr/bin/env bash
# Cross-builds pcl_consensus for aarch64 (arm64) with Debian's cross toolchain and runs the
# SIMD-kernel tests, a few unit tests and the meshing app under qemu-user-static
# (docs/platforms.md). It never changes the host's package set beyond installing the cross
# toolchain and qemu (amd64 packages): the arm64 libraries (PCL 1.13 and what it needs at
# run time) are resolved by a private apt instance whose native architecture is arm64 and
# whose dpkg status is empty, downloaded as .deb files and unpacked with `dpkg -x` into a
# sysroot. The host's dpkg database and architecture list are not touched.
#
# Usage: .ci/cross_aarch64.sh [sysroot] [build dir] [data dir]
#   sysroot   default /opt/sysroot-arm64 (created once, ~1 GB, reused when present)
#   build dir default build-aarch64
#   data dir  default ../shared/data; when it holds bunny_34834_normals.ply the aarch64
#             app's mesh of it is compared byte for byte with the x86-64 build's (build/)
#             when build/apps/pcl_consensus_mesh exists.
# Steps can be skipped with SKIP_SYSROOT=1 / SKIP_BUILD=1.
set -euo pipefail
cd "$(dirname "$0")/.."
SYSROOT=${1:-/opt/sysroot-arm64}
BUILD=${2:-build-aarch64}
DATA=${3:-../shared/data}
QEMU="qemu-aarch64-static -L $SYSROOT"

# ------------------------------------------------------------------ toolchain (amd64)
if ! command -v aarch64-linux-gnu-g++ >/dev/null || ! command -v qemu-aarch64-static >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update && apt-get install -y --no-install-recommends g++-aarch64-linux-gnu qemu-user-static
fi

# ------------------------------------------------------------------ sysroot (arm64 .debs)
# The runtime closure of the PCL components the library uses, plus the headers and CMake
# configs (libpcl-dev alone, without its -dev dependencies: VTK, Qt, OpenNI are optional
# for these components and are not needed to build or run the library).
ARM64_PACKAGES="libpcl-common1.13 libpcl-search1.13 libpcl-kdtree1.13 libpcl-octree1.13
  libpcl-features1.13 libpcl-surface1.13 libpcl-io1.13 libpcl-sample-consensus1.13
  libpcl-filters1.13 libflann-dev libboost-dev libeigen3-dev liblz4-dev libgomp1
  libstdc++6 libc6-dev libgtest-dev"
ARM64_NODEPS="libpcl-dev"
if [ "${SKIP_SYSROOT:-0}" != 1 ] && [ ! -f "$SYSROOT/.complete" ]; then
  APTROOT="$SYSROOT.apt"
  mkdir -p "$APTROOT/lists/partial" "$APTROOT/cache/archives/partial" "$APTROOT/etc" "$SYSROOT"
  : >"$APTROOT/status"
  APT_OPTS=(-o APT::Architecture=arm64 -o APT::Architectures::=arm64
    -o Dir::State::status="$APTROOT/status" -o Dir::State::Lists="$APTROOT/lists"
    -o Dir::Cache="$APTROOT/cache" -o Dir::Etc::Preferences=/dev/null
    -o Dir::Etc::PreferencesParts="$APTROOT/etc" -o Debug::NoLocking=1
    -o APT::Get::AllowUnauthenticated=false)
  apt-get "${APT_OPTS[@]}" update
  # shellcheck disable=SC2086
  apt-get "${APT_OPTS[@]}" install -y --download-only --no-install-recommends $ARM64_PACKAGES
  (cd "$APTROOT/cache/archives" && apt-get "${APT_OPTS[@]}" download $ARM64_NODEPS)
  for deb in "$APTROOT"/cache/archives/*.deb; do
    dpkg -x "$deb" "$SYSROOT"
  done
  # Debian's usrmerge: /lib -> usr/lib so that the loader and absolute links resolve.
  for d in lib lib64 bin sbin; do
    if [ -d "$SYSROOT/$d" ] && [ ! -L "$SYSROOT/$d" ]; then
      cp -a "$SYSROOT/$d/." "$SYSROOT/usr/$d/" && rm -rf "${SYSROOT:?}/$d"
    fi
    if [ ! -e "$SYSROOT/$d" ] && [ -d "$SYSROOT/usr/$d" ]; then ln -s "usr/$d" "$SYSROOT/$d"; fi
  done
  touch "$SYSROOT/.complete"
fi
