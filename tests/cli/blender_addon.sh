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
if ! command -v blender >/dev/null 2>&1; then
  echo "blender not installed: skipped (scripts/install-deps.sh --test installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
S="$SRC/data/scenes"
timeout 600 blender -b --factory-startup --python "$SRC/tests/blender/addon_check.py" -- \
  "$SRC/blender" "$BIN" "$tmp" 96 16 "$S/fig1a.cvg" "$S/smoke.cvg" "$S/marble.cvg" \
  > "$tmp/log.txt" 2>&1
rc=$?
grep -E '^(ok|FAIL|info|all|[0-9]+ add-on)' "$tmp/log.txt"
if [ $rc -ne 0 ] || ! grep -q "all add-on checks passed" "$tmp/log.txt"; then
  echo "Blender add-on check failed (exit $rc); log:"
  tail -30 "$tmp/log.txt"
  exit 1
fi
mkdir -p "$BIN/../test-output" &&
  cp "$tmp"/*_blender.png "$tmp"/*_ours.png "$BIN/../test-output/" 2>/dev/null
exit 0
