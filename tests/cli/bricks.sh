#!/usr/bin/env bash
# Voxelising in parts without MPI: bash bricks.sh BIN_DIR SOURCE_DIR
# `voxelize --brick i/N` parts joined by `vdbtools merge` are the file one voxelize run
# writes (tests/support/vdb_identity.sh: the same bytes after the header, diff zero, the
# same info): a multi-object scene with colour and geometry grids (fig1a), the smoke
# with more parts than bricks (empty parts) and at --res 256 (the support reaching
# bricks outside the index box), --half with --fields color (the density
# travels in the parts for the merge's apron only), --scene-axes. Then what merge
# refuses (another resolution, params, scene text, split; a duplicated or a missing
# part; a file that is not a part) and the --brick values voxelize refuses; no output
# file is left by any of them.
set -u
BIN="$1"
SRC="$2"
SCENES="$SRC/data/scenes"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
source "$SRC/tests/support/cli_checks.sh"   # fail, expect_error
source "$SRC/tests/support/vdb_identity.sh" # same_vdb

# parts_vs_one NAME SCENE N ARGS...: N parts merged (in reverse order) against one run.
parts_vs_one() {
  local name="$1" scene="$2" n="$3"; shift 3
  rm -f "$TMP"/part_*.vdb "$TMP/one.vdb" "$TMP/merged.vdb"
  "$BIN/voxelize" "$scene" "$@" -q -o "$TMP/one.vdb" || { fail "$name: voxelize"; return; }
  local parts=() i
  for ((i = n - 1; i >= 0; i--)); do
    "$BIN/voxelize" "$scene" "$@" --brick "$i/$n" -q -o "$TMP/part_$i.vdb" ||
      { fail "$name: voxelize --brick $i/$n"; return; }
    parts+=("$TMP/part_$i.vdb")
  done
  "$BIN/vdbtools" merge -q "${parts[@]}" -o "$TMP/merged.vdb" || { fail "$name: merge"; return; }
  same_vdb "$name" "$TMP/one.vdb" "$TMP/merged.vdb"
}

parts_vs_one "fig1a in 3 parts" "$SCENES/fig1a.cvg" 3 --res 120
parts_vs_one "fig1a --half --fields color in 2 parts" "$SCENES/fig1a.cvg" 2 --res 64 --half --fields color
parts_vs_one "fig1a --scene-axes in 4 parts" "$SCENES/fig1a.cvg" 4 --res 100 --scene-axes
parts_vs_one "fig1a --store-fields F,O in 3 parts" "$SCENES/fig1a.cvg" 3 --res 120 --store-fields F,O
# ... each part holding its own bricks of F only: the parts' active voxels add up.
F_of() { "$BIN/vdbtools" info "$1" --json | python3 -c "
import json, sys
print(sum(g['active_voxels'] for g in json.load(sys.stdin)['grids'] if g['name'] == 'F'))"; }
sum=0
for i in 0 1 2; do sum=$((sum + $(F_of "$TMP/part_$i.vdb"))); done
[ "$sum" -eq "$(F_of "$TMP/one.vdb")" ] || fail "--store-fields parts: F's active voxels add up to $sum, not $(F_of "$TMP/one.vdb")"
# smoke at --res 256: the index box starts on a brick's edge (-128), so the attribute
# support's dilation reaches into bricks outside it (dealt too: part_plan.h).
parts_vs_one "smoke --res 256 in 3 parts" "$SCENES/smoke.cvg" 3 --res 256
# smoke at --res 64: a handful of bricks, dealt to 12 parts: some get none.
parts_vs_one "smoke in 12 parts" "$SCENES/smoke.cvg" 12 --res 64
empty=0
for f in "$TMP"/part_*.vdb; do
  "$BIN/vdbtools" info "$f" --json | grep -q '"fieldvol_part_own_bricks": "0"' && empty=$((empty + 1))
done
[ "$empty" -gt 0 ] || fail "smoke in 12 parts: no part is empty (the check needs more parts than bricks)"

# What merge refuses, naming the file; no output.
S="$SCENES/fig1a.cvg"
"$BIN/voxelize" "$S" --res 48 --brick 0/2 -q -o "$TMP/a0.vdb"
"$BIN/voxelize" "$S" --res 48 --brick 1/2 -q -o "$TMP/a1.vdb"
"$BIN/voxelize" "$S" --res 56 --brick 1/2 -q -o "$TMP/res1.vdb"
"$BIN/voxelize" "$S" --res 48 --set a=0.3 --brick 1/2 -q -o "$TMP/set1.vdb"
"$BIN/voxelize" "$S" --res 48 --brick 1/3 -q -o "$TMP/of3.vdb"
# The same path, params and options, the text edited between the parts.
cp "$S" "$TMP/scene.cvg"
"$BIN/voxelize" "$TMP/scene.cvg" --res 48 --brick 0/2 -q -o "$TMP/text0.vdb"
{ echo "# another scene text, the same fields"; cat "$S"; } >"$TMP/scene.cvg"
"$BIN/voxelize" "$TMP/scene.cvg" --res 48 --brick 1/2 -q -o "$TMP/text1.vdb"
"$BIN/voxelize" "$S" --res 48 -q -o "$TMP/whole.vdb"
merge_error() {
  local name="$1" pattern="$2"; shift 2
  expect_error "merge: $name" vdbtools "$pattern" merge "$@" -o "$TMP/out.vdb"
  [ -e "$TMP/out.vdb" ] && fail "merge: $name: left $TMP/out.vdb"
  rm -f "$TMP/out.vdb"
}
merge_error "another resolution" "res1.vdb' is a part of another voxelisation.*fieldvol_resolution 56 against 48" "$TMP/a0.vdb" "$TMP/res1.vdb"
merge_error "other params" "set1.vdb' is a part of another voxelisation.*a=0.3" "$TMP/a0.vdb" "$TMP/set1.vdb"
merge_error "another scene text" "text1.vdb' is a part of another voxelisation.*scene's text" "$TMP/text0.vdb" "$TMP/text1.vdb"
merge_error "another split" "of3.vdb' is part 1/3.*different splits" "$TMP/a0.vdb" "$TMP/of3.vdb"
merge_error "a duplicated part" "are both part 0/2" "$TMP/a0.vdb" "$TMP/a0.vdb"
merge_error "a missing part" "part(s) 1 of 2 missing.*a0.vdb" "$TMP/a0.vdb"
merge_error "not a part" "whole.vdb' is not a part written by voxelize --brick" "$TMP/a0.vdb" "$TMP/whole.vdb"
merge_error "no such file" "nope.vdb" "$TMP/a0.vdb" "$TMP/nope.vdb"
"$BIN/vdbtools" merge -q "$TMP/a1.vdb" "$TMP/a0.vdb" -o "$TMP/ok.vdb" || fail "merge of a0 and a1"

# --brick values voxelize refuses, before any work; no output.
for b in 0/0 3/2 2/2 abc 1/ /2 -1/2 1/2x 1.5/2; do
  expect_error "--brick $b" voxelize "--brick: '$b'" "$S" --res 32 --brick "$b" -o "$TMP/x.vdb"
done
expect_error "--brick with --tolerance" voxelize "cannot be combined with --tolerance" "$S" --tolerance 0.05 --brick 0/2 -o "$TMP/x.vdb"
expect_error "--brick with --frames" voxelize "cannot be combined with --frames" "$SRC/tests/data/moving_ball.cvg" --frames 1-2 --brick 0/2 -o "$TMP/x.vdb"
expect_error "--brick to .nvdb" voxelize "a part (--brick) is a .vdb file" "$S" --res 32 --brick 0/2 -o "$TMP/x.nvdb"
ls "$TMP"/x.* >/dev/null 2>&1 && fail "a refused --brick left an output file"

if [ "$fails" -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "bricks: all checks passed"
