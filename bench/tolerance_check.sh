#!/usr/bin/env bash
# Is the default render within its tolerance? Each bundled scene (those that need no
# fetched data, unless it is there) on the direct path at the defaults against a
# brute-force reference of the same representation: the fixed lattice, unjittered, at
# 1/16 of the scene's step, with exact shadow rays. With INDIRECT=1, the indirect path
# too: the scene voxelised at voxelize's default, the grids rendered at the defaults
# against the same brute force on the same grids. With ../shared/data/vdb present (or
# VDBS="a.vdb ..."), the third-party .vdb files as well: the defaults (the cell walk)
# against the fixed lattice at 1/8 voxel with exact shadow rays at the same step.
# With POST="fig1a:F ..." (scene:field pairs), the post-classified path too: the field
# stored by voxelize --store-fields at voxelize's default, rendered with --field at the
# defaults against the same brute force with the same grid.
# Prints RMSE and p99 (the 99th percentile of a pixel's largest premultiplied RGBA
# error; vdbtools compare) against the tolerance E: the goal is RMSE <= E and p99 <= 4 E.
#   [RES=64x64] [SCENES="fig1a fig1b ..."] [INDIRECT=1] [POST="fig1a:F"] [VDBS=...] bench/tolerance_check.sh BUILD_BIN_DIR [OUT_DIR]
set -euo pipefail
BIN=${1:-build/bin}
OUT=${2:-$(mktemp -d)}
SRC=$(cd "$(dirname "$0")/.." && pwd)
RES=${RES:-64x64}
E=$(python3 -c "print(1 / 255)")
SCENES=${SCENES:-"fig1a fig1b fig2a fig2b fig2c fig2d fig3 fig4 fig6 marble smoke"}
mkdir -p "$OUT"
step_of() {  # the scene's sampling distance: its render block's number, else its delta param
  local f=$1 d
  d=$(grep -o "sampling_distance *= *[0-9.e-]*" "$f" | grep -o "[0-9.e-]*$" || true)
  [ -n "$d" ] || d=$(grep -o "param delta *= *[0-9.e-]*" "$f" | grep -o "[0-9.e-]*$")
  echo "$d"
}
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg); $RES; E = $E"
echo "| scene | default s | reference s | RMSE | p99 | RMSE <= E | p99 <= 4E |"
echo "|---|---|---|---|---|---|---|"
# row NAME DEFAULT_S REFERENCE_S A.exr B.exr
row() {
  "$BIN/vdbtools" compare "$4" "$5" |
    awk -v s="$1" -v a="$2" -v b="$3" -v E="$E" '{
      for (i = 1; i < NF; ++i) { if ($i == "rmse") r = $(i + 1); if ($i == "p99") p = $(i + 1) }
      printf "| %s | %.1f | %.1f | %.4f | %.4f | %s | %s |\n", s, a, b, r, p, r <= E ? "yes" : "no", p <= 4 * E ? "yes" : "no" }'
}
for s in $SCENES; do
  f="$SRC/data/scenes/$s.cvg"
  if grep -q -E 'ct_head|glass_head|tank_model' "$f" && [ ! -f "$SRC/data/ct/head.nhdr" ]; then
    echo "| $s | skipped: needs data/fetch-ct-head.sh |  |  |  |  |  |"
    continue
  fi
  h=$(python3 -c "print($(step_of "$f") / 16)")
  # check LABEL TAG ARGS...: the scene with ARGS at the defaults against the brute force
  # (step h, exact shadows) with the same ARGS, as one row.
  check() {
    local label=$1 tag=$2 t0 t1 t2
    shift 2
    t0=$(date +%s.%N)
    "$BIN/render" "$f" "$@" --res "$RES" -q -o "$OUT/$s.$tag.exr"
    t1=$(date +%s.%N)
    "$BIN/render" "$f" "$@" --res "$RES" -q --step "$h" --exact-shadows -o "$OUT/$s.$tag-reference.exr"
    t2=$(date +%s.%N)
    row "$label" "$(echo "$t1 - $t0" | bc)" "$(echo "$t2 - $t1" | bc)" "$OUT/$s.$tag.exr" "$OUT/$s.$tag-reference.exr"
  }
  check "$s" default
  if [ "${INDIRECT:-0}" = 1 ]; then
    "$BIN/voxelize" "$f" -q -o "$OUT/$s.vdb"
    check "$s (indirect)" indirect --volume "$OUT/$s.vdb"
  fi
  for pair in ${POST:-}; do
    [ "${pair%%:*}" = "$s" ] || continue
    F=${pair#*:}
    "$BIN/voxelize" "$f" -q --store-fields "$F" -o "$OUT/$s.$F.vdb"
    check "$s (--field $F)" post --field "$F=$OUT/$s.$F.vdb"
  done
done
DATA="$SRC/../shared/data/vdb"
VDBS=${VDBS:-$(ls "$DATA"/*.vdb 2>/dev/null || true)}
for v in $VDBS; do
  n=$(basename "$v" .vdb)
  t0=$(date +%s.%N)
  if ! "$BIN/render" "$v" --res "$RES" -q -o "$OUT/$n.default.exr" 2>"$OUT/$n.log"; then
    echo "| $n.vdb | not rendered: $(head -c 120 "$OUT/$n.log") |  |  |  |  |  |"
    continue
  fi
  t1=$(date +%s.%N)
  "$BIN/render" "$v" --res "$RES" -q --step-voxels 0.125 --exact-shadows --shadow-step 1 -o "$OUT/$n.reference.exr"
  t2=$(date +%s.%N)
  row "$n.vdb" "$(echo "$t1 - $t0" | bc)" "$(echo "$t2 - $t1" | bc)" "$OUT/$n.default.exr" "$OUT/$n.reference.exr"
done
