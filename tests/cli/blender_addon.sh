#!/usr/bin/env bash
# The Blender add-on (blender/fieldvol_import, issue 16), headless: File > Import >
# fieldvol scene on fig1a.cvg, smoke.cvg and marble.cvg (the add-on runs voxelize at
# --res 96 and sets up material, camera, lights, world, view transform), a Cycles render
# at 96x96, 16 samples, against `render SCENE --volume` of the same file; then a bad
# scene and a missing voxelize (tests/blender/addon_check.py has the checks and the
# per-scene tolerances). Measured (2026-12-18, Blender 3.4.1):
#   scene    alpha RMSE   largest tile chromaticity difference   Blender / ours brightness
#   fig1a    0.066        0.083 (0.127 without the attribute apron)   1.04
#   smoke    0.044        0.004 (0.021 without the attribute apron)   0.93
#   marble   0.028        0.0005                                       1.03
# Skips (77) when Blender is absent.
set -u
BIN=$1
SRC=$2
. "$SRC/tests/support/blender_checks.sh"
S="$SRC/data/scenes"
blender_check "Blender add-on check" "$tmp/log.txt" '^(ok|FAIL|info|all|[0-9]+ add-on)' \
  "all add-on checks passed" addon_check.py "$SRC/blender" "$BIN" "$tmp" 96 16 \
  "$S/fig1a.cvg" "$S/smoke.cvg" "$S/marble.cvg"
mkdir -p "$BIN/../test-output" &&
  cp "$tmp"/*_blender.png "$tmp"/*_ours.png "$BIN/../test-output/" 2>/dev/null
exit 0
