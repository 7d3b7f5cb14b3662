#!/usr/bin/env bash
# Voxelise fig1a.cvg and check the file in headless Blender (import, grids, bounds,
# Cycles CPU render through a Principled Volume). Then a red box beside a blue box
# (issue 16): Cycles samples the colour with plain trilinear weights, so where the blue
# box's apron held the scene's field there (the red box's colour, CVG's union on a tie)
# the box rendered purple; its half of the image must be blue, the other red. Then a
# sequence (issue 16): `voxelize --frames 1-3` of the moving ball, imported in one go,
# must be one volume object, a sequence of 3 frames reading each file in turn, the ball
# moving (check_sequence.py; no render). Skips (77) when Blender is absent.
set -u
BIN=$1
SRC=$2
# The skip and blender_check (tests/support/blender_checks.sh); $tmp, removed on exit.
. "$SRC/tests/support/blender_checks.sh"
"$BIN/voxelize" -q "$SRC/data/scenes/fig1a.cvg" -o "$tmp/fig1a.vdb" --res 96 || exit 1
# Scene bounds and voxel size as voxelize recorded them.
bounds="-0.8,-1.65,-0.55,0.8,0.55,0.55"
voxel=$(python3 -c "print(2.2/96)")
blender_check "Blender check" "$tmp/log.txt" '^(ok|FAIL|grids|object|covered|all|[0-9]+ check)' \
  "all Blender checks passed" check_vdb.py "$tmp/fig1a.vdb" "$tmp/fig1a_blender.png" "$bounds" "$voxel"
cat > "$tmp/boxes.cvg" <<'EOF'
object red_box {
  opacity = abs(x + 0.36) <= 0.26 && abs(y) <= 0.3 && abs(z) <= 0.3 ? 0.8 : 0
  red = 1  green = 0  blue = 0
}
object blue_box {
  opacity = abs(x - 0.36) <= 0.26 && abs(y) <= 0.3 && abs(z) <= 0.3 ? 0.8 : 0
  red = 0  green = 0  blue = 1
}
scene = union(red_box, blue_box)
render { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }
EOF
"$BIN/voxelize" -q "$tmp/boxes.cvg" -o "$tmp/boxes.vdb" --res 48 || exit 1
timeout 600 blender -b --factory-startup --python "$SRC/tests/blender/render_vdb.py" -- \
  "$tmp/boxes.vdb" "$tmp/boxes_blender.png" 0,0.9,2.4 0,0,0 40 -0.3,-1,-0.5 96 8 > "$tmp/boxes.txt" 2>&1
rc=$?
grep '^half' "$tmp/boxes.txt"
# Mean colour of the covered pixels per half: the red box left, the blue one right.
if [ $rc -ne 0 ] || ! awk '$1 == "half" { n++; r[$2] = $4; b[$2] = $6 }
    END { exit !(n == 2 && r["left"] > 0.2 && b["left"] < 0.1 * r["left"] &&
                 b["right"] > 0.2 && r["right"] < 0.1 * b["right"]) }' "$tmp/boxes.txt"; then
  echo "FAIL the boxes are not red and blue in Blender (a fringe of the other colour?); log:"
  tail -30 "$tmp/boxes.txt"
  exit 1
fi
echo "ok   two boxes: red left, blue right, no fringe of the other colour"
mkdir -p "$tmp/seq"
"$BIN/voxelize" -q "$SRC/tests/data/moving_ball.cvg" --res 40 --frames 1-3 -o "$tmp/seq/ball.vdb" || exit 1
blender_check "Blender sequence check" "$tmp/seq.txt" '^(ok|FAIL|sequence|bounds)' \
  "all Blender sequence checks passed" check_sequence.py 0.4 \
  "$tmp/seq/ball_0001.vdb" "$tmp/seq/ball_0002.vdb" "$tmp/seq/ball_0003.vdb"
mkdir -p "$BIN/../test-output" &&
  cp "$tmp/fig1a_blender.png" "$tmp/boxes_blender.png" "$BIN/../test-output/" 2>/dev/null
exit 0
