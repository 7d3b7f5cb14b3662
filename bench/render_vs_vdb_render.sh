#!/usr/bin/env bash
# Side by side against vdb_render (OpenVDB's reference ray marcher), same camera, light
# and coefficients (vdb_render's -gain 0: no in-scattering hack on shadow rays, so both
# integrate the same single-scattering model). Time of each renderer's defaults and
# RMSE against converged references (each renderer at a very small step).
#   [RES="512x512 1024x1024 1920x1080"] [RUNS=3] bench/render_vs_vdb_render.sh BUILD_BIN_DIR [OUT_DIR]
# RES: one or more image sizes (vdb_render's own default is 1920x1080). vdb_render's
# -fov is the horizontal field of view, ours (--fov) the vertical one: ours is converted
# for non-square images so that both see the same frame. Times are wall clock, best of
# RUNS, ours and vdb_render's interleaved in the same run; the load average is printed.
set -euo pipefail
BIN=${1:-build/bin}
OUT=${2:-$(mktemp -d)}
mkdir -p "$OUT"
DATA=$(cd "$(dirname "$0")/../../shared/data/vdb" 2>/dev/null && pwd || true)
RES=${RES:-256x256}
RUNS=${RUNS:-3}
FOV_VR=44.8
LIGHT_OURS="dir=-0.3,-0.3,0,color=0.7,0.7,0.7"
timeit() { local s e; s=$(date +%s.%N); "$@" > /dev/null 2>&1; e=$(date +%s.%N); echo "$e - $s" | bc; }
best() { local b=999999 t; for ((i = 0; i < RUNS; ++i)); do t=$(timeit "$@"); b=$(echo "if ($t < $b) $t else $b" | bc); done; echo "$b"; }
rmse() { "$BIN/vdbtools" compare "$1" "$2" | awk '{print $2}'; }
# vertical fov (degrees) for vdb_render's horizontal FOV_VR at W x H
vfov() { awk -v f=$FOV_VR -v r="$1" 'BEGIN { split(r, d, "x"); t = sin(f * 3.14159265358979 / 360) / cos(f * 3.14159265358979 / 360);
  a = atan2(t * d[2] / d[1], 1); printf "%.6f", 2 * a * 180 / 3.14159265358979 }'; }

vdb_tool -sphere dim=256 radius=1 -ls2fog -write "$OUT/sphere_fog.vdb" > /dev/null
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| case | res | renderer | settings | time s | RMSE vs our converged | RMSE vs vdb_render converged |"
echo "|---|---|---|---|---|---|---|"
for RES in $RES; do
# --- fog sphere (cubic voxels): both renderers ---
F="$OUT/sphere_fog.vdb"
CAM_OURS=(--eye 0,0,5.5 --look-at 0,0,0 --fov "$(vfov $RES)")
CAM_VR=(-translate 0,0,5.5 -lookat 0,0,0 -fov $FOV_VR)
"$BIN/render" "$F" -o "$OUT/ref_ours_$RES.exr" --res $RES "${CAM_OURS[@]}" --light $LIGHT_OURS \
  --step-voxels 0.2 --spp 4 --exact-shadows --shadow-step 1 -q
vdb_render "$F" "$OUT/ref_vr_$RES.exr" -res $RES "${CAM_VR[@]}" -gain 0 -step 0.2 -shadowstep 0.2 -cutoff 0.0001 > /dev/null
OURS=("$BIN/render" "$F" -o "$OUT/ours_$RES.exr" --res $RES "${CAM_OURS[@]}" --light $LIGHT_OURS -q)
VR=(vdb_render "$F" "$OUT/vr_$RES.exr" -res $RES "${CAM_VR[@]}" -gain 0)
# interleaved: ours, vdb_render, ours, ... (both see the same load)
t=999999; tv=999999
for ((i = 0; i < RUNS; ++i)); do
  x=$(timeit "${OURS[@]}"); t=$(echo "if ($x < $t) $x else $t" | bc)
  x=$(timeit "${VR[@]}"); tv=$(echo "if ($x < $tv) $x else $tv" | bc)
done
echo "| fog sphere 256 | $RES | fieldvol render | defaults | $t | $(rmse "$OUT/ours_$RES.exr" "$OUT/ref_ours_$RES.exr") | $(rmse "$OUT/ours_$RES.exr" "$OUT/ref_vr_$RES.exr") |"
echo "| fog sphere 256 | $RES | vdb_render | defaults (-gain 0) | $tv | $(rmse "$OUT/vr_$RES.exr" "$OUT/ref_ours_$RES.exr") | $(rmse "$OUT/vr_$RES.exr" "$OUT/ref_vr_$RES.exr") |"
echo "| fog sphere 256 | $RES | references | our converged vs vdb_render converged | - | 0 | $(rmse "$OUT/ref_ours_$RES.exr" "$OUT/ref_vr_$RES.exr") |"
# --- Blender smoke (non-cubic voxels): vdb_render refuses it ---
if [ -n "$DATA" ] && [ -f "$DATA/openusd_smoke_000002.vdb" ]; then
  S="$DATA/openusd_smoke_000002.vdb"
  "$BIN/render" "$S" -o "$OUT/smoke_ref_$RES.exr" --res $RES --light $LIGHT_OURS --step-voxels 0.2 --spp 4 --exact-shadows --shadow-step 1 -q
  t=$(best "$BIN/render" "$S" -o "$OUT/smoke_$RES.exr" --res $RES --light $LIGHT_OURS -q)
  echo "| smoke_000002 (non-cubic) | $RES | fieldvol render | defaults | $t | $(rmse "$OUT/smoke_$RES.exr" "$OUT/smoke_ref_$RES.exr") | (vdb_render refuses non-cubic voxels) |"
  if vdb_render "$S" "$OUT/smoke_vr.exr" -res 64x64 > "$OUT/vr_smoke.log" 2>&1; then
    echo "| smoke_000002 | $RES | vdb_render | | rendered | | |"
  else
    echo "| smoke_000002 | $RES | vdb_render | | refused: $(grep -o 'only supports uniform voxels' "$OUT/vr_smoke.log" || echo error) | | |"
  fi
fi
done
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "images in $OUT"
