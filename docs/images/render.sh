#!/usr/bin/env bash
# Regenerates the README pictures in docs/images/ from the meshes benchmarks/compare.sh
# wrote (run it first), with pcl_consensus_render under xvfb-run (Debian's xvfb) when no
# display is set. PNGs are reduced to a 128-colour palette when Python's PIL is there,
# to keep each picture small in the repository.
#
#   docs/images/render.sh            # BUILD and OUT as for compare.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${BUILD:-$ROOT/build-compare}
OUT=${OUT:-$BUILD/compare}
DATA=${DATA:-$ROOT/../shared/data}
IMAGES=$ROOT/docs/images
MESHES=$OUT/meshes
STEM=bunny_scans_362272_normals
cmake --build "$BUILD" -j"${JOBS:-2}" --target pcl_consensus_render pcl_consensus_mesh
RENDER=("$BUILD/apps/pcl_consensus_render")
[ -n "${DISPLAY:-}" ] || RENDER=(xvfb-run -a "${RENDER[@]}")

# (a) consensus of the 362k scans coloured by consensus score (paper Fig. 5): red = few
# votes, blue = every sample agrees.
"${RENDER[@]}" "$MESHES/${STEM}_consensus.ply" "$IMAGES/consensus_score.png" \
  --size 560x560 --zoom 1.3
# (b) the same close-up of the flank and haunch: ours (both samplers) beside Open3D's BPA.
"${RENDER[@]}" "$MESHES/${STEM}_consensus.ply" "$MESHES/${STEM}_consensus_tsd.ply" \
  "$MESHES/${STEM}_open3d_bpa1.ply" "$IMAGES/closeup_vs_open3d.png" --size 330x330 \
  --focus -0.03,0.07,0.04 --zoom 3 --plain \
  --labels "consensus, BPA sweep;consensus, tangent Delaunay;Open3D BPA, 1 radius"
# (c) the tiled reconstruction of the 362k scans in the default cells (as in the table),
# one hue per cell, faces added by stitching grey.
SCANS_PLY=${SCANS:-/tmp/bunny_scans_362272_normals.ply}
"$BUILD/apps/pcl_consensus_mesh" "$SCANS_PLY" "$OUT/tiled_cells.ply" --method tiled \
  --color-by cell --quiet
"${RENDER[@]}" "$OUT/tiled_cells.ply" "$IMAGES/tiled_cells.png" --size 560x560 --zoom 1.3

if /usr/bin/python3 -c "import PIL" 2>/dev/null; then
  /usr/bin/python3 - "$IMAGES"/consensus_score.png "$IMAGES"/closeup_vs_open3d.png \
    "$IMAGES"/tiled_cells.png <<'PY'
import sys
from PIL import Image
for path in sys.argv[1:]:
    Image.open(path).convert("RGB").quantize(128).save(path, optimize=True)
PY
fi
ls -l "$IMAGES"/*.png
