#!/usr/bin/env bash
# Every bundled scene parses, voxelises and renders (direct and indirect) at a tiny size.
set -u
BIN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
# Figure 6 loads data/volumes/tank.vdb, which data/make-tank.sh voxelises from the
# mathematical tank model (about a second; kept when up to date).
bash "$SRC/data/make-tank.sh" "$BIN" > /dev/null || { echo "FAIL: data/make-tank.sh"; fails=$((fails + 1)); }
for scene in "$SRC"/data/scenes/*.cvg; do
  name=$(basename "$scene" .cvg)
  # Scenes on the head CT need data/fetch-ct-head.sh to have run (CI runs it).
  # (directly or through include/glass_head.cvg: Figures 5(c), 5(d)).
  if grep -Eq 'include/(ct_head|glass_head)\.cvg' "$scene" && [ ! -f "$SRC/data/ct/head.nhdr" ]; then
    echo "skip $name: no data/ct/head.nhdr (run data/fetch-ct-head.sh)"
    continue
  fi
  "$BIN/voxelize" -q "$scene" -o "$TMP/$name.vdb" --res 24 || { echo "FAIL: voxelize $name"; fails=$((fails + 1)); continue; }
  "$BIN/render" -q "$scene" -o "$TMP/$name.png" --res 16x16 || { echo "FAIL: render $name"; fails=$((fails + 1)); }
  "$BIN/render" -q "$scene" --volume "$TMP/$name.vdb" -o "$TMP/$name-i.png" --res 16x16 || { echo "FAIL: render --volume $name"; fails=$((fails + 1)); }
done
[ $fails -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "all bundled scenes voxelise and render"
