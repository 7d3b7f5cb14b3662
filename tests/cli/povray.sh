#!/usr/bin/env bash
# Renders the Figure 5(b) scene (data/scenes/fig5b.cvg) with fieldvol and with POV-Ray
# 3.7 (data/peers/povray/fig5b.pov, the same scene) and checks that they agree: the RGB
# RMSE of the linear EXRs below a tolerance, for two variants -- the glass sphere (the
# paper's figure: refraction, ior 1.5) and the opaque Phong-shaded sphere (shading;
# fig5b.cvg --set glass=0, POV-Ray Declare=Glass=0) -- each in the scene's view
# (camera, checker texture, shadow) and a close-up of the sphere. Skips (77) when
# povray is absent. See data/peers/povray/README.md.
#
# Measured (160x120, no antialiasing): glass full 0.00006, close-up 0.00011; opaque full
# 0.00008, close-up 0.0026 (a few silhouette pixels; the rest agrees to 1e-4). Before
# the interval bisection resolved a surface's edge to a 16th of the step (the shell
# below that): 0.0061, 0.0031, 0.0042 and 0.0040, from checker-edge and silhouette
# pixels whose centre fell within a ray step of an edge. One such pixel more adds
# about 0.0015 to these RMSEs.
# Tolerances: glass 0.003 (ior 1.45 or 1.55 instead of 1.5 gives 0.041 / 0.144 at
# least, ior 1.3 0.073, ior 1 -- no refraction -- 0.090), opaque 0.005 (a 0.5 degree
# fov change gives 0.10, the camera moved by 0.01 gives 0.035, shadows off 0.048,
# POV-Ray's assumed_gamma 2.2 gives 0.18, and in the close-up ambient 0.12 instead of
# 0.1 gives 0.0125).
# EXTRA="..." adds options to our render (e.g. EXTRA="--set ior=1.3" must fail).
set -u
BIN=$1
SRC=$2
TOL_GLASS=0.003
TOL_OPAQUE=0.005
RES=160x120
if ! command -v povray >/dev/null 2>&1; then
  echo "povray not installed: skipped (scripts/install-deps.sh --test installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$SRC/data/peers/povray/fig5b.pov" "$tmp/"
fail=0
for variant in glass opaque; do
  glass=1 tol=$TOL_GLASS
  [ $variant = opaque ] && glass=0 tol=$TOL_OPAQUE
  for view in full close; do
    fov=40
    [ $view = close ] && fov=10
    tag=povray_${variant}_${view}
    # shellcheck disable=SC2086
    "$BIN/render" "$SRC/data/scenes/fig5b.cvg" --res $RES --exact-shadows --shadow-step 64 \
      --fov $fov --set glass=$glass ${EXTRA:-} -q -o "$tmp/${tag}_ours.exr" ||
      { echo "FAIL: render ($variant, $view)"; exit 1; }
    # POV-Ray writes only below the current directory (and /tmp): run it in $tmp.
    (cd "$tmp" && povray +Ifig5b.pov +O${tag}_pov.exr +FE +W${RES%x*} +H${RES#*x} -A -D -GA +GF \
       Declare=FovV=$fov Declare=Glass=$glass > povray.log 2>&1) ||
      { echo "FAIL: povray ($variant, $view)"; cat "$tmp/povray.log"; exit 1; }
    out=$("$BIN/vdbtools" compare "$tmp/${tag}_ours.exr" "$tmp/${tag}_pov.exr" --tolerance $tol \
          --diff "$tmp/${tag}_diff.png")
    rc=$?
    echo "$variant sphere, $view view (fov $fov, $RES): $out (tolerance $tol)"
    if [ $rc -ne 0 ]; then
      echo "FAIL: $variant, $view view: fieldvol and POV-Ray differ by more than $tol (exit $rc)"
      fail=1
    fi
  done
done
mkdir -p "$BIN/../test-output" && cp "$tmp"/povray_* "$BIN/../test-output/" 2>/dev/null
exit $fail
