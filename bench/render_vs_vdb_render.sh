#!/usr/bin/env bash
# Side by side against vdb_render (OpenVDB's reference ray marcher), same camera, light
# and coefficients (vdb_render's -gain 0: no in-scattering hack on shadow rays, so both
# integrate the same single-scattering model). Time of each renderer's defaults and
# RMSE against converged references (each renderer at a very small step).
#   bench/render_vs_vdb_render.sh BUILD_BIN_DIR [OUT_DIR]
set -euo pipefail
BIN=${1:-build/bin}
OUT=${2:-$(mktemp -d)}
mkdir -p "$OUT"
DATA=$(cd "$(dirname "$0")/../../shared/data/vdb" 2>/dev/null && pwd || true)
RES=${RES:-256x256}
LIGHT_OURS="dir=-0.3,-0.3,0,color=0.7,0.7,0.7"
timeit() { local s e; s=$(date +%s.%N); "$@" > /dev/null 2>&1; e=$(date +%s.%N); echo "$e - $s" | bc; }
best() { local b=999999 t; for i in 1 2 3; do t=$(timeit "$@"); b=$(echo "if ($t < $b) $t else $b" | bc); done; echo "$b"; }
rmse() { "$BIN/vdbtools" compare "$1" "$2" | awk '{print $2}'; }

vdb_tool -sphere dim=256 radius=1 -ls2fog -write "$OUT/sphere_fog.vdb" > /dev/null
echo "| case | renderer | settings | time s | RMSE vs our converged | RMSE vs vdb_render converged |"
echo "|---|---|---|---|---|---|"
# --- fog sphere (cubic voxels): both renderers ---
F="$OUT/sphere_fog.vdb"
CAM_OURS=(--eye 0,0,5.5 --look-at 0,0,0 --fov 44.8)
CAM_VR=(-translate 0,0,5.5 -lookat 0,0,0 -fov 44.8)
"$BIN/render" "$F" -o "$OUT/ref_ours.exr" --res $RES "${CAM_OURS[@]}" --light $LIGHT_OURS \
  --step-voxels 0.2 --spp 4 --exact-shadows --shadow-step 1 -q
vdb_render "$F" "$OUT/ref_vr.exr" -res $RES "${CAM_VR[@]}" -gain 0 -step 0.2 -shadowstep 0.2 -cutoff 0.0001 > /dev/null
t=$(best "$BIN/render" "$F" -o "$OUT/ours.exr" --res $RES "${CAM_OURS[@]}" --light $LIGHT_OURS -q)
echo "| fog sphere 256 | fieldvol render | defaults | $t | $(rmse "$OUT/ours.exr" "$OUT/ref_ours.exr") | $(rmse "$OUT/ours.exr" "$OUT/ref_vr.exr") |"
t=$(best vdb_render "$F" "$OUT/vr.exr" -res $RES "${CAM_VR[@]}" -gain 0)
echo "| fog sphere 256 | vdb_render | defaults (-gain 0) | $t | $(rmse "$OUT/vr.exr" "$OUT/ref_ours.exr") | $(rmse "$OUT/vr.exr" "$OUT/ref_vr.exr") |"
echo "| fog sphere 256 | references | our converged vs vdb_render converged | - | 0 | $(rmse "$OUT/ref_ours.exr" "$OUT/ref_vr.exr") |"
# --- Blender smoke (non-cubic voxels): vdb_render refuses it ---
if [ -n "$DATA" ] && [ -f "$DATA/openusd_smoke_000002.vdb" ]; then
  S="$DATA/openusd_smoke_000002.vdb"
  "$BIN/render" "$S" -o "$OUT/smoke_ref.exr" --res $RES --light $LIGHT_OURS --step-voxels 0.2 --spp 4 --exact-shadows --shadow-step 1 -q
  t=$(best "$BIN/render" "$S" -o "$OUT/smoke.exr" --res $RES --light $LIGHT_OURS -q)
  echo "| smoke_000002 (non-cubic) | fieldvol render | defaults | $t | $(rmse "$OUT/smoke.exr" "$OUT/smoke_ref.exr") | (vdb_render refuses non-cubic voxels) |"
  if vdb_render "$S" "$OUT/smoke_vr.exr" -res 64x64 > "$OUT/vr_smoke.log" 2>&1; then
    echo "| smoke_000002 | vdb_render | | rendered | | |"
  else
    echo "| smoke_000002 | vdb_render | | refused: $(grep -o 'only supports uniform voxels' "$OUT/vr_smoke.log" || echo error) | | |"
  fi
fi
echo
echo "images in $OUT"
