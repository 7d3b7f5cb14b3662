#!/usr/bin/env bash
# Behaviour unchanged, checked bit for bit: renders every bundled scene both ways
# (directly, and from its voxelisation) and every third-party .vdb file beside the
# project (../shared/data/vdb, when present), writes the images and grids to OUT_DIR,
# and, given a second directory made the same way by another build, compares them.
#   scripts/check-identical.sh BUILD_BIN_DIR OUT_DIR [REFERENCE_DIR]
# RES (default 96x96) and VOXRES (default 64) keep it to a few minutes on 2 cores;
# RENDER_OPTS (e.g. --fixed-steps) is passed to every render.
# Exit status 1 when any file differs from the reference or is missing from either.
# The .vdb files are compared by their grids (vdbtools diff --tolerance 0) and by
# `vdb_print -l` (metadata), not by bytes: the writer's UUIDs differ between runs. Text
# files (metadata listings, logs) are compared with directory names removed, since they
# name the checkout and the output directory.
set -uo pipefail
BIN=$(cd "${1:?usage: check-identical.sh BIN OUT [REF]}" && pwd)
OUT=${2:?usage: check-identical.sh BIN OUT [REF]}
REF=${3:-}
SRC=$(cd "$(dirname "$0")/.." && pwd)
RES=${RES:-96x96}
VOXRES=${VOXRES:-64}
RENDER_OPTS=${RENDER_OPTS:-}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
bash "$SRC/data/make-tank.sh" "$BIN" > /dev/null 2>&1 || echo "check-identical: no tank (fig6 skipped)"
declare -A OPTS=([fig6]="--exact-shadows")
for scene in "$SRC"/data/scenes/*.cvg; do
  name=$(basename "$scene" .cvg)
  if grep -Eq 'include/(ct_head|glass_head)\.cvg' "$scene" && [ ! -f "$SRC/data/ct/head.nhdr" ]; then
    echo "skip $name (no head CT)"; continue
  fi
  opts="${OPTS[$name]:-} $RENDER_OPTS"
  # shellcheck disable=SC2086
  "$BIN/render" -q "$scene" -o "$OUT/$name.exr" --res "$RES" $opts || echo "FAIL render $name"
  "$BIN/voxelize" -q "$scene" -o "$OUT/$name.vdb" --res "$VOXRES" || echo "FAIL voxelize $name"
  vdb_print -l "$OUT/$name.vdb" 2>&1 | grep -v -i uuid > "$OUT/$name.vdb.txt"
  # shellcheck disable=SC2086
  "$BIN/render" -q "$scene" --volume "$OUT/$name.vdb" -o "$OUT/$name-indirect.exr" --res "$RES" $opts ||
    echo "FAIL render --volume $name"
done
VDBDIR="$SRC/../shared/data/vdb"
if [ -d "$VDBDIR" ]; then
  for f in "$VDBDIR"/*.vdb; do
    name=$(basename "$f" .vdb)
    "$BIN/render" -q "$f" -o "$OUT/vdb-$name.exr" --res "$RES" $RENDER_OPTS > "$OUT/vdb-$name.log" 2>&1
    echo "exit $?" >> "$OUT/vdb-$name.log"
  done
  "$BIN/render" -q "$SRC/../shared/data/vdb/openusd_smoke_000002.vdb" --exact-shadows $RENDER_OPTS \
    -o "$OUT/vdb-smoke-exact.exr" --res "$RES" || echo "FAIL smoke exact"
else
  echo "check-identical: no ../shared/data/vdb: third-party files skipped"
fi
[ -n "$REF" ] || exit 0
status=0
for f in "$REF"/*; do
  b=$(basename "$f")
  [ -e "$OUT/$b" ] || { echo "missing in $OUT: $b"; status=1; continue; }
  case "$b" in
    *.vdb) "$BIN/vdbtools" diff "$f" "$OUT/$b" --tolerance 0 > /dev/null 2>&1 ||
             { echo "DIFFERS: $b"; status=1; } ;;
    *.txt|*.log) cmp -s <(sed -E 's#[^ ]*/##g' "$f") <(sed -E 's#[^ ]*/##g' "$OUT/$b") ||
             { echo "DIFFERS: $b"; status=1; } ;;
    *) cmp -s "$f" "$OUT/$b" || { echo "DIFFERS: $b"; status=1; } ;;
  esac
done
for f in "$OUT"/*; do
  [ -e "$REF/$(basename "$f")" ] || { echo "missing in $REF: $(basename "$f")"; status=1; }
done
[ $status -eq 0 ] && echo "check-identical: every file is identical to $REF"
exit $status
