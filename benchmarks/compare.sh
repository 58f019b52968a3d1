#!/usr/bin/env bash
# Regenerates the README's "How it compares" tables in one command:
#
#   benchmarks/compare.sh            # from the repository root, or from anywhere
#
# 1. configures and builds bench_compare with the peers (-DPCL_CONSENSUS_BENCH_PEERS=ON:
#    Debian's libopen3d-dev and libcgal-dev must be installed; the library never needs
#    them) and pcl_consensus_mesh in $BUILD;
# 2. runs bench_compare on the 35k bunny, a generated 200k cloud ($GENERATED, made by
#    example_generate_big_cloud if missing) and the 362k bunny scans (decompressed to
#    $SCANS if missing): every method in its own child process, same order, same cloud,
#    every mesh scored by mesh_report; writes $OUT/compare.md (the tables, with this
#    machine's description) and $OUT/compare.json (every row's full report);
# 3. checks that our rows equal what `pcl_consensus_mesh ... --report` prints for the
#    same settings on the bunny (every mesh measure; times and memory excepted);
# 4. runs the independent checkers meshcheck.py and roughness.py on every written mesh
#    (TOOLS, default ../shared/tools): $OUT/checks.md, one row per mesh.
#
# Environment: BUILD (default build-compare), OUT (default $BUILD/compare), DATA
# (default ../shared/data), SCANS (default /tmp/bunny_scans_362272_normals.ply),
# GENERATED (default /tmp/generated_200k.ply), CLOUDS
# (override the cloud list; the app check needs the bunny in it), JOBS (default 2). The
# whole run takes ~6 minutes on 2 cores; docs/images/render.sh then makes the pictures.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${BUILD:-$ROOT/build-compare}
OUT=${OUT:-$BUILD/compare}
DATA=${DATA:-$ROOT/../shared/data}
SCANS=${SCANS:-/tmp/bunny_scans_362272_normals.ply}
GENERATED=${GENERATED:-/tmp/generated_200k.ply}
JOBS=${JOBS:-2}
BUNNY=$DATA/bunny_34834_normals.ply

cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DPCL_CONSENSUS_BUILD_BENCHMARKS=ON \
  -DPCL_CONSENSUS_BENCH_PEERS=ON >/dev/null
cmake --build "$BUILD" -j"$JOBS" --target bench_compare pcl_consensus_mesh \
  example_generate_big_cloud
if [ -z "${CLOUDS:-}" ]; then
  [ -f "$SCANS" ] || xz -dc "$DATA/bunny_scans_362272_normals.ply.xz" >"$SCANS"
  [ -f "$GENERATED" ] || "$BUILD/examples/example_generate_big_cloud" "$GENERATED" 200000
  CLOUDS="$BUNNY $GENERATED $SCANS"
fi
mkdir -p "$OUT"

{
  echo "Machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores," \
    "$(free -g | awk '/^Mem:/ {print $2}') GiB, $(uname -sr);" \
    "$(date -u +%Y-%m-%d); load average at start $(cut -d' ' -f1-3 /proc/loadavg)."
  echo
  # shellcheck disable=SC2086
  "$BUILD/benchmarks/bench_compare" --json "$OUT/compare.json" \
    --write-meshes "$OUT/meshes" $CLOUDS
} | tee "$OUT/compare.md.tmp"
mv "$OUT/compare.md.tmp" "$OUT/compare.md"

# ------------------------------------------------------------------ independent checkers
# Every written mesh through shared/tools/meshcheck.py (topology, coverage) and
# roughness.py (the lean of the faces against the input cloud's surface: median angle,
# shares above 45° and 90°; against the raw input even when a method moved the points):
# $OUT/checks.md. mesh_report's own "roughness" is the same measure on every face.
TOOLS=${TOOLS:-$ROOT/../shared/tools}
{
  echo "| mesh | faces | coverage | non-manifold edges / vertices | components |" \
    "roughness median | > 45° | > 90° |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
  for cloud in $CLOUDS; do
    stem=$(basename "${cloud%.*}")
    for mesh in "$OUT/meshes/${stem}"_*.ply; do
      [ -f "$mesh" ] || continue
      /usr/bin/python3 - "$mesh" \
        "$(/usr/bin/python3 "$TOOLS/meshcheck.py" "$mesh")" \
        "$(/usr/bin/python3 "$TOOLS/roughness.py" "$mesh" "$cloud")" <<'PY'
import json, os, sys
m, r = json.loads(sys.argv[2]), json.loads(sys.argv[3])
print(f"| {os.path.basename(sys.argv[1])} | {m['faces']:,} | {100 * m['vertex_coverage']:.2f}% |"
      f" {m['nonmanifold_edges']} / {m['nonmanifold_vertices']} | {m['components']:,} |"
      f" {r['median_deg']:.2f}° | {100 * r['frac_over_45']:.2f}% |"
      f" {100 * r['frac_over_90_backfacing']:.2f}% |")
PY
    done
  done
} | tee "$OUT/checks.md"

# ------------------------------------------------------------------ check against the app
APP=$BUILD/apps/pcl_consensus_mesh
CHECK=$OUT/app_check
mkdir -p "$CHECK"
"$APP" "$BUNNY" "$CHECK/consensus.ply" --report "$CHECK/consensus.json" --quiet
"$APP" "$BUNNY" "$CHECK/consensus_bpa.ply" --sampler bpa --report "$CHECK/consensus_bpa.json" --quiet
"$APP" "$BUNNY" "$CHECK/tiled.ply" --method tiled --report "$CHECK/tiled.json" --quiet
"$APP" "$BUNNY" "$CHECK/bpa.ply" --method bpa --report "$CHECK/bpa.json" --quiet
python3 - "$OUT/compare.json" "$CHECK" "$(basename "$BUNNY")" <<'PY'
import json, sys
rows, check, cloud = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
skip = {"stage_seconds", "total_seconds", "peak_memory_bytes", "candidates", "samples",
        "points_moved", "run"}
bad = 0
for method in ("consensus", "consensus_bpa", "tiled", "bpa"):
    mine = [r["report"] for r in rows if r["cloud"] == cloud and r["method"] == method]
    if not mine:
        print(f"app check: {method}: no bench_compare row for {cloud}"); bad += 1; continue
    app = json.load(open(f"{check}/{method}.json"))
    diff = [k for k in mine[0] if k not in skip and mine[0][k] != app.get(k)]
    print(f"app check: {method}: " + ("identical to pcl_consensus_mesh --report" if not diff
          else "DIFFERS in " + ", ".join(f"{k} ({mine[0][k]} vs {app.get(k)})" for k in diff)))
    bad += bool(diff)
sys.exit(1 if bad else 0)
PY
python3 "$(dirname "$0")/headline.py" "$OUT/compare.md" > "$OUT/headline.md"
echo "tables: $OUT/compare.md, $OUT/headline.md (the README table), checkers: $OUT/checks.md"
