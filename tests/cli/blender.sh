#!/usr/bin/env bash
# Voxelise fig1a.cvg and check the file in headless Blender (import, grids, bounds,
# Cycles CPU render through a Principled Volume). Skips (77) when Blender is absent.
set -u
BIN=$1
SRC=$2
if ! command -v blender >/dev/null 2>&1; then
  echo "blender not installed: skipped (scripts/install-deps.sh --test installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$BIN/voxelize" -q "$SRC/data/scenes/fig1a.cvg" -o "$tmp/fig1a.vdb" --res 96 || exit 1
# Scene bounds and voxel size as voxelize recorded them.
bounds="-0.8,-1.65,-0.55,0.8,0.55,0.55"
voxel=$(python3 -c "print(2.2/96)")
timeout 600 blender -b --factory-startup --python "$SRC/tests/blender/check_vdb.py" -- \
  "$tmp/fig1a.vdb" "$tmp/fig1a_blender.png" "$bounds" "$voxel" > "$tmp/log.txt" 2>&1
rc=$?
grep -E '^(ok|FAIL|grids|object|covered|all|[0-9]+ check)' "$tmp/log.txt"
if [ $rc -ne 0 ] || ! grep -q "all Blender checks passed" "$tmp/log.txt"; then
  echo "Blender check failed (exit $rc); log:"
  tail -30 "$tmp/log.txt"
  exit 1
fi
mkdir -p "$BIN/../test-output" && cp "$tmp/fig1a_blender.png" "$BIN/../test-output/" 2>/dev/null
exit 0
