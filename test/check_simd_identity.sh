#!/usr/bin/env bash
# The SIMD kernels give the scalar kernels' meshes byte for byte (docs/platforms.md):
# builds pcl_consensus_mesh a second time with PCL_CONSENSUS_SIMD=OFF (unity build; no
# tests, examples, MPI or ROS, so only the library and the app), meshes the shared clouds
# with both apps and compares the output files with cmp. Exit 0 when every mesh is the
# same; 1 on a difference, a failed run or a missing data file.
#
# Usage: test/check_simd_identity.sh DATA_DIR SIMD_BUILD_DIR [SCALAR_BUILD_DIR]
#   DATA_DIR          the shared clouds (CI: ../shared/data)
#   SIMD_BUILD_DIR    a build of the default configuration holding apps/pcl_consensus_mesh
#   SCALAR_BUILD_DIR  where the PCL_CONSENSUS_SIMD=OFF build goes (default build-nosimd)
# Run from anywhere; the source tree is this script's parent folder.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 DATA_DIR SIMD_BUILD_DIR [SCALAR_BUILD_DIR]" >&2
  exit 2
fi
SRC=$(cd "$(dirname "$0")/.." && pwd)
for dir in "$1" "$2"; do
  if [ ! -d "$dir" ]; then
    echo "check_simd_identity: FAIL: no folder $dir" >&2
    exit 1
  fi
done
DATA=$(cd "$1" && pwd)
SIMD_APP=$(cd "$2" && pwd)/apps/pcl_consensus_mesh
SCALAR_BUILD=${3:-$SRC/build-nosimd}
JOBS=${JOBS:-2}

if [ ! -x "$SIMD_APP" ]; then
  echo "check_simd_identity: FAIL: $SIMD_APP not found (build the default configuration first)" >&2
  exit 1
fi
# The clouds, each run with the app's defaults (tangent-space Delaunay consensus; grid
# samplers for the organized Kinect frame), and the ball-pivoting runs that exercise
# every SSE2 kernel (pivot hits, empty ball, seed pre-test, the index's searches).
CLOUDS="bunny_34834_normals.ply bun0.pcd kitten.xyz office1_kinect_organized.pcd
  sphere_20k_normal.xyz bun_zipper.ply bunny_scans_362272_normals.ply.xz"
missing=0
for f in $CLOUDS; do
  if [ ! -f "$DATA/$f" ]; then
    echo "check_simd_identity: FAIL: missing data file $DATA/$f" >&2
    missing=1
  fi
done
[ "$missing" = 0 ] || exit 1

start=$(date +%s)
cmake -S "$SRC" -B "$SCALAR_BUILD" -DCMAKE_BUILD_TYPE=Release -DPCL_CONSENSUS_SIMD=OFF \
  -DPCL_CONSENSUS_UNITY_BUILD=ON -DPCL_CONSENSUS_BUILD_TESTS=OFF \
  -DPCL_CONSENSUS_BUILD_EXAMPLES=OFF -DPCL_CONSENSUS_BUILD_ROS=OFF \
  -DPCL_CONSENSUS_BUILD_MPI=OFF -DPCL_CONSENSUS_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$SCALAR_BUILD" -j"$JOBS" --target pcl_consensus_mesh >/dev/null
SCALAR_APP=$SCALAR_BUILD/apps/pcl_consensus_mesh
built=$(date +%s)

WORK=$(mktemp -d /tmp/simd_identity.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
xz -dc "$DATA/bunny_scans_362272_normals.ply.xz" >"$WORK/bunny_scans_362272_normals.ply"

failed=0
# run NAME INPUT [app options]: both apps, then cmp of the two meshes.
run() {
  local name=$1 input=$2
  shift 2
  for variant in simd scalar; do
    local app=$SIMD_APP
    [ "$variant" = scalar ] && app=$SCALAR_APP
    if ! "$app" "$input" "$WORK/$name.$variant.ply" --quiet "$@" 2>"$WORK/$name.$variant.err"; then
      echo "check_simd_identity: FAIL: $variant app failed on $name:" >&2
      cat "$WORK/$name.$variant.err" >&2
      failed=1
      return
    fi
  done
  if cmp "$WORK/$name.simd.ply" "$WORK/$name.scalar.ply"; then
    echo "same  $(md5sum <"$WORK/$name.simd.ply" | cut -c1-32)  $name"
  else
    echo "check_simd_identity: FAIL: $name: the SIMD and scalar meshes differ" >&2
    failed=1
  fi
}
run bunny_34834 "$DATA/bunny_34834_normals.ply"
run bun0 "$DATA/bun0.pcd"
run kitten "$DATA/kitten.xyz"
run kinect "$DATA/office1_kinect_organized.pcd"
run sphere_20k "$DATA/sphere_20k_normal.xyz"
run bun_zipper "$DATA/bun_zipper.ply"
run bunny_scans "$WORK/bunny_scans_362272_normals.ply"
run bunny_34834_bpa "$DATA/bunny_34834_normals.ply" --sampler bpa
run kitten_bpa "$DATA/kitten.xyz" --sampler bpa
run kinect_bpa "$DATA/office1_kinect_organized.pcd" --method bpa
run bun0_both "$DATA/bun0.pcd" --sampler both
done_at=$(date +%s)
echo "check_simd_identity: scalar build $((built - start)) s, meshing $((done_at - built)) s"
if [ "$failed" != 0 ]; then
  echo "check_simd_identity: FAILED" >&2
  exit 1
fi
echo "check_simd_identity: all meshes byte-identical"
