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
  libstdc++6 libc6-dev libgtest-dev libboost-system-dev libboost-filesystem-dev
  libboost-date-time-dev libboost-iostreams-dev libboost-serialization-dev"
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
# Absolute library paths in the unpacked CMake configs (FLANN's exported targets name
# "/usr/lib/aarch64-linux-gnu/liblz4.so") point into the sysroot (idempotent).
grep -rlZ '"/usr/lib/aarch64-linux-gnu/' "$SYSROOT/usr/lib/cmake" "$SYSROOT/usr/lib/aarch64-linux-gnu/cmake" 2>/dev/null |
  xargs -0 -r sed -i "s|\"/usr/lib/aarch64-linux-gnu/|\"$SYSROOT/usr/lib/aarch64-linux-gnu/|g" || true

# ------------------------------------------------------------------ build (aarch64)
# The library, the app and the tests of the kernels and the core layer (no ROS, MPI,
# examples: their arm64 dependencies are not in the sysroot). Unity build: the quickest
# cold build.
TESTS="test_ball_pivoting_kernels test_ball_pivoting_seed_kernels
  test_ball_pivoting_index_kernels test_geometry test_triangle_votes test_ball_pivoting"
if [ "${SKIP_BUILD:-0}" != 1 ]; then
  cmake -S . -B "$BUILD" -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
    -DPCL_CONSENSUS_ARM64_SYSROOT="$SYSROOT" -DCMAKE_BUILD_TYPE=Release \
    -DPCL_CONSENSUS_UNITY_BUILD=ON -DPCL_CONSENSUS_BUILD_ROS=OFF \
    -DPCL_CONSENSUS_BUILD_MPI=OFF -DPCL_CONSENSUS_BUILD_EXAMPLES=OFF \
    -DPCL_CONSENSUS_TEST_DATA_DIR="$(cd "$DATA" 2>/dev/null && pwd || echo "$DATA")"
  # shellcheck disable=SC2086
  cmake --build "$BUILD" -j"${JOBS:-2}" --target pcl_consensus_mesh $TESTS
fi
file "$BUILD/apps/pcl_consensus_mesh" | grep -q 'ARM aarch64' || {
  echo "cross_aarch64: FAIL: $BUILD/apps/pcl_consensus_mesh is not an aarch64 executable" >&2
  exit 1
}

# ------------------------------------------------------------------ run under qemu
# Each GoogleTest binary directly under qemu (ctest's entries run through a shell wrapper,
# which would need binfmt_misc to start an aarch64 binary).
tests_failed=0
for t in $TESTS; do
  echo "== $t (aarch64, qemu)"
  $QEMU "$BUILD/test/$t" --gtest_brief=1 || { echo "cross_aarch64: FAIL: $t" >&2; tests_failed=1; }
done

# The aarch64 app's meshes against the x86-64 build's, byte for byte, where both exist.
if [ -d "$DATA" ] && [ -x build/apps/pcl_consensus_mesh ]; then
  WORK=$(mktemp -d /tmp/cross_aarch64.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
  status=0
  compare() {
    local name=$1 input=$2
    shift 2
    build/apps/pcl_consensus_mesh "$input" "$WORK/$name.x86_64.ply" --quiet "$@"
    $QEMU "$BUILD/apps/pcl_consensus_mesh" "$input" "$WORK/$name.aarch64.ply" --quiet "$@"
    if cmp -s "$WORK/$name.x86_64.ply" "$WORK/$name.aarch64.ply"; then
      echo "same       $name"
    else
      echo "DIFFERENT  $name ($(stat -c %s "$WORK/$name.x86_64.ply") / $(stat -c %s "$WORK/$name.aarch64.ply") bytes)"
      status=1
    fi
  }
  compare bunny_34834 "$DATA/bunny_34834_normals.ply"
  compare bun0 "$DATA/bun0.pcd"
  compare kitten "$DATA/kitten.xyz"
  compare kinect "$DATA/office1_kinect_organized.pcd"
  compare sphere_20k "$DATA/sphere_20k_normal.xyz"
  compare bun_zipper "$DATA/bun_zipper.ply"
  compare bunny_34834_bpa "$DATA/bunny_34834_normals.ply" --sampler bpa
  compare kitten_bpa "$DATA/kitten.xyz" --sampler bpa
  compare kinect_bpa "$DATA/office1_kinect_organized.pcd" --method bpa
  if [ "$status" = 0 ]; then
    echo "cross_aarch64: every aarch64 mesh is byte-identical to the x86-64 one"
  else
    echo "cross_aarch64: some aarch64 meshes differ from the x86-64 ones (docs/platforms.md)"
  fi
fi
exit "$tests_failed"
