#!/usr/bin/env bash
# Renders the Figure 5(b) scene with fieldvol's renderer (data/scenes/fig5b.cvg) and
# with POV-Ray 3.7 (data/peers/povray/fig5b.pov, the same scene), at the same size,
# and compares them with `vdbtools compare` (RGB RMSE / PSNR / max error of the linear
# images) and a difference image. Two variants of the sphere: `glass` (the paper's
# figure: refraction, ior 1.5; the scenes' default) and `opaque` (Phong-shaded;
# fig5b.cvg --set glass=0, POV-Ray Declare=Glass=0). Two views: the scene's camera (fov 40: sphere,
# shadow and checkerboard, i.e. the camera and texture mapping) and a close-up of the
# same camera (fov 10: mostly sphere, i.e. the shading). See data/peers/povray/README.md.
#
# Usage: bench/povray_compare.sh BUILD_BIN_DIR [OUT_DIR]
#   environment: RES=WxH (default 320x240); AA=1 to antialias both (POV-Ray +A0 +AM1
#   +R3, ours 9 spp; their filters differ, so this agrees less); SHADOW_STEP (default
#   64); STEP (ray step, default the scene's); DIFF_SCALE (default 10); EXTRA="..."
#   more `render` options (e.g. "--set delta=0.001"); VARIANTS (default "glass opaque").
# Writes OUT_DIR (default ./povray-compare): for VAR in glass, opaque and VIEW in full,
#   close: fig5b_VAR_VIEW_ours.exr/.png, fig5b_VAR_VIEW_pov.exr/.png, fig5b_VAR_VIEW_diff.png
#   (|ours - pov| x DIFF_SCALE), and compare.txt. Both EXRs are linear (fieldvol
#   writes linear EXR; POV-Ray's +FE output is linear under assumed_gamma 1); the PNGs
#   (8-bit sRGB in both) are for looking at and compared too.
set -euo pipefail
if [ $# -lt 1 ]; then
  sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
BIN=$(cd "$1" && pwd)
OUT=${2:-povray-compare}
SRC=$(cd "$(dirname "$0")/.." && pwd)
RES=${RES:-320x240}
W=${RES%x*}
H=${RES#*x}
DIFF_SCALE=${DIFF_SCALE:-10}
if ! command -v povray >/dev/null 2>&1; then
  echo "povray not installed (apt-get install povray, or scripts/install-deps.sh --test)" >&2
  exit 1
fi
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

# Ours. --exact-shadows: one shadow ray per sample (the default light cache
# interpolates transmittance on a lattice and blurs the hard shadow edge).
# --shadow-step 64: the first shadow sample lies 32 steps from the shaded sample, out
# of the object's own surface shell (a sample lies up to a step below the surface;
# with short shadow steps its shadow ray runs through the object itself near the
# terminator, where the light grazes the surface, and darkens it).
ours_opts=(--res "$RES" --exact-shadows --shadow-step "${SHADOW_STEP:-64}" -q)
[ -n "${STEP:-}" ] && ours_opts+=(--step "$STEP")
pov_aa=(-A)
if [ "${AA:-0}" = 1 ]; then
  ours_opts+=(--spp 9)
  pov_aa=(+A0.0 +AM1 +R3 -J)   # threshold 0: every pixel supersampled
fi
# shellcheck disable=SC2206
ours_opts+=(${EXTRA:-})

# POV-Ray restricts file I/O to the current directory (and /tmp; see
# /etc/povray/3.7/povray.conf), so it runs in OUT on a copy of the scene.
cp "$SRC/data/peers/povray/fig5b.pov" "$OUT/fig5b.pov"
: > "$OUT/compare.txt"
: > "$OUT/povray.log"
for variant in ${VARIANTS:-glass opaque}; do
  glass=1
  [ "$variant" = opaque ] && glass=0
  for view in full close; do
    fov=40
    [ $view = close ] && fov=10
    t0=$(date +%s.%N)
    for ext in exr png; do
      "$BIN/render" "$SRC/data/scenes/fig5b.cvg" "${ours_opts[@]}" --fov $fov --set glass=$glass \
        -o "$OUT/fig5b_${variant}_${view}_ours.$ext"
    done
    t1=$(date +%s.%N)
    (
      cd "$OUT"
      # -D no display, -GA no console streams but errors (+GF), +FE OpenEXR (linear),
      # +FN PNG (8-bit; File_Gamma defaults to sRGB in 3.7). Declare=FovV: the fov.
      for fmt in E:exr N:png; do
        povray +Ifig5b.pov +Ofig5b_${variant}_${view}_pov.${fmt#*:} +F${fmt%:*} +W"$W" +H"$H" "${pov_aa[@]}" \
          -D -GA +GF Declare=FovV=$fov Declare=Glass=$glass >> povray.log 2>&1 || { cat povray.log >&2; exit 1; }
      done
    )
    t2=$(date +%s.%N)
    {
      echo "== $variant sphere, $view view (fov $fov), $RES, antialiasing $([ "${AA:-0}" = 1 ] && echo on || echo off)"
      printf 'render %.2f s, povray %.2f s (each for .exr and .png)\n' \
        "$(awk "BEGIN{print $t1 - $t0}")" "$(awk "BEGIN{print $t2 - $t1}")"
      echo -n "linear EXR:      "
      "$BIN/vdbtools" compare "$OUT/fig5b_${variant}_${view}_ours.exr" "$OUT/fig5b_${variant}_${view}_pov.exr" \
        --diff "$OUT/fig5b_${variant}_${view}_diff.png" --diff-scale "$DIFF_SCALE"
      echo -n "8-bit sRGB PNG:  "
      "$BIN/vdbtools" compare "$OUT/fig5b_${variant}_${view}_ours.png" "$OUT/fig5b_${variant}_${view}_pov.png"
    } | tee -a "$OUT/compare.txt"
  done
done
echo "images in $OUT"
