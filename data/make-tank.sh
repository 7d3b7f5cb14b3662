#!/usr/bin/env bash
# Voxelise the mathematically defined stand-in tank (data/scenes/include/tank_model.cvg)
# with our own voxelize into data/volumes/tank.vdb, the "voxelised dataset" that
# data/scenes/fig6.cvg (the paper's Figure 6) loads. The file is generated, not
# committed (.gitignore); this script is quick (a few seconds) and rewrites it only when
# it is missing or older than the model (or with --force).
#   data/make-tank.sh [BUILD_BIN_DIR] [--force]        (default: build/bin)
set -euo pipefail
BIN=${1:-build/bin}
SRC=$(cd "$(dirname "$0")/.." && pwd)
MODEL="$SRC/data/scenes/include/tank_model.cvg"
OUT="$SRC/data/volumes/tank.vdb"
RES=${TANK_RES:-256}
if [ "${2:-}" != "--force" ] && [ -f "$OUT" ] && [ "$OUT" -nt "$MODEL" ]; then
  exit 0
fi
"$BIN/voxelize" -q "$MODEL" -o "$OUT" --res "$RES"
echo "wrote $OUT ($RES voxels along the tank's length)"
