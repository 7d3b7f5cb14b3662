#!/usr/bin/env bash
# Renders the Figure 5(b) scene (data/scenes/fig5b.cvg, for now with an opaque sphere)
# with fieldvol and with POV-Ray 3.7 (data/peers/povray/fig5b.pov, the same scene) and
# checks that they agree: the RGB RMSE of the linear EXRs below a tolerance, for the
# scene's view (camera, checker texture, shadow) and a close-up of the sphere
# (shading). Skips (77) when povray is absent. See data/peers/povray/README.md.
#
# Measured (160x120, no antialiasing): full view 0.0042, close-up 0.0040 (a few
# checker-edge and silhouette pixels where a pixel centre falls within a ray step of an
# edge; the rest agrees to 1e-4). One such pixel more adds about 0.0015 to these
# RMSEs. Tolerance 0.008 for both: a 0.5 degree fov change gives 0.10, the camera
# moved by 0.01 gives 0.035, shadows off 0.048, POV-Ray's assumed_gamma 2.2 gives 0.18,
# and in the close-up ambient 0.12 instead of 0.1 gives 0.0125.
set -u
BIN=$1
SRC=$2
TOL=0.008
RES=160x120
if ! command -v povray >/dev/null 2>&1; then
  echo "povray not installed: skipped (scripts/install-deps.sh --test installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$SRC/data/peers/povray/fig5b.pov" "$tmp/"
fail=0
for view in full close; do
  fov=40
  [ $view = close ] && fov=10
  "$BIN/render" "$SRC/data/scenes/fig5b.cvg" --res $RES --exact-shadows --shadow-step 64 \
    --fov $fov -q -o "$tmp/povray_${view}_ours.exr" || { echo "FAIL: render ($view)"; exit 1; }
  # POV-Ray writes only below the current directory (and /tmp): run it in $tmp.
  (cd "$tmp" && povray +Ifig5b.pov +Opovray_${view}_pov.exr +FE +W${RES%x*} +H${RES#*x} -A -D -GA +GF \
     Declare=FovV=$fov > povray.log 2>&1) || { echo "FAIL: povray ($view)"; cat "$tmp/povray.log"; exit 1; }
  out=$("$BIN/vdbtools" compare "$tmp/povray_${view}_ours.exr" "$tmp/povray_${view}_pov.exr" --tolerance $TOL \
        --diff "$tmp/povray_${view}_diff.png")
  rc=$?
  echo "$view view (fov $fov, $RES): $out (tolerance $TOL)"
  if [ $rc -ne 0 ]; then
    echo "FAIL: $view view: fieldvol and POV-Ray differ by more than $TOL (exit $rc)"
    fail=1
  fi
done
mkdir -p "$BIN/../test-output" && cp "$tmp"/povray_* "$BIN/../test-output/" 2>/dev/null
exit $fail
