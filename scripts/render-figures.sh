#!/usr/bin/env bash
# Render the paper's figure scenes both ways for docs/figures.md: directly from the
# live fields and indirectly from a voxelisation, and measure how far apart they are.
#   scripts/render-figures.sh [BUILD_BIN_DIR] [OUT_DIR]      (defaults: build/bin docs/figures)
# Writes OUT_DIR/NAME.png (direct), OUT_DIR/NAME-indirect.png and OUT_DIR/table.md.
# Figure 6 loads data/volumes/tank.vdb: data/make-tank.sh voxelises it first.
set -euo pipefail
BIN=${1:-build/bin}
OUT=${2:-docs/figures}
SRC=$(cd "$(dirname "$0")/.." && pwd)
RES=${RES:-384x384}
VOXRES=${VOXRES:-256}
mkdir -p "$OUT"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# Extra render options of some figures (both paths): Figure 6 is about hard shadows,
# which the cached light transmittance bands on sharp surfaces.
declare -A OPTS=([fig6]="--exact-shadows")
bash "$SRC/data/make-tank.sh" "$BIN" > /dev/null
t() { local s e; s=$(date +%s.%N); "$@" > /dev/null; e=$(date +%s.%N); printf '%.2f' "$(echo "$e - $s" | bc)"; }
{
  echo "| figure | scene | direct s | voxelise s ($VOXRES³) | indirect s | RMSE direct vs indirect |"
  echo "|---|---|---|---|---|---|"
  for fig in ${FIGURES:-1a:fig1a 1b:fig1b 1c:smoke 1d:marble 2a:fig2a 2b:fig2b 2c:fig2c 2d:fig2d 3:fig3 4:fig4 5a:fig5a 5c:fig5c 5d:fig5d 6:fig6}; do
    label=${fig%%:*}
    name=${fig#*:}
    scene="$SRC/data/scenes/$name.cvg"
    if grep -Eq 'include/(ct_head|glass_head)\.cvg' "$scene" && [ ! -f "$SRC/data/ct/head.nhdr" ]; then
      echo "| $label | $name.cvg | skipped: run data/fetch-ct-head.sh | | | |"
      continue
    fi
    opts=${OPTS[$name]:-}
    # shellcheck disable=SC2086
    td=$(t "$BIN/render" -q "$scene" -o "$TMP/$name.exr" --res "$RES" $opts)
    "$BIN/render" -q "$scene" -o "$OUT/$name.png" --res "$RES" $opts
    tv=$(t "$BIN/voxelize" -q "$scene" -o "$TMP/$name.vdb" --res "$VOXRES")
    # shellcheck disable=SC2086
    ti=$(t "$BIN/render" -q "$scene" --volume "$TMP/$name.vdb" -o "$TMP/$name-indirect.exr" --res "$RES" $opts)
    "$BIN/render" -q "$scene" --volume "$TMP/$name.vdb" -o "$OUT/$name-indirect.png" --res "$RES" $opts
    rmse=$("$BIN/vdbtools" compare "$TMP/$name.exr" "$TMP/$name-indirect.exr" | awk '{print $2; exit}')
    echo "| $label | $name.cvg | $td | $tv | $ti | $rmse |"
  done
} | tee "$OUT/table.md"
