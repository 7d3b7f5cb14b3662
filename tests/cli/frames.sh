#!/usr/bin/env bash
# Frame sequences (voxelize --frames, render --frames): bash frames.sh BIN_DIR SOURCE_DIR
#  - the moving ball (tests/data/moving_ball.cvg) over frames 1-3: three files
#    ball_0001.vdb ... whose density bounding boxes move 8 voxels along +x a frame;
#  - frames run together (--jobs 2) give the same grids (vdbtools diff --tolerance 0)
#    and metadata as each frame run alone, and as `--set frame=N` without --frames;
#  - `#` patterns and steps name the files; render --frames gives the images of single
#    renders with --set frame=N (byte for byte), from the live fields and, with
#    --volume ball_####.vdb, from each frame's grids; --field ball=sf_####.vdb, from each
#    frame's stored field;
#  - a warning every frame gives (--set with --volume) is printed once;
#  - a frame that fails stops the run with its number and leaves no file of it;
#  - bad ranges, a scene without `frame`, and other misuses are refused.
set -u
BIN="$1"
SRC="$2"
SCENE="$SRC/tests/data/moving_ball.cvg"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
source "$SRC/tests/support/cli_checks.sh"  # fail, expect_error
V=(--res 40 -q)

# density_min_x FILE: the density grid's active index bounding box, min x
density_min_x() {
  "$BIN/vdbtools" info "$1" --json | python3 -c '
import json, sys
g = [g for g in json.load(sys.stdin)["grids"] if g["name"] == "density"][0]
print(g["index_bbox"][0][0], g["index_bbox"][1][0])'
}

# same_file A B: the same grids (every voxel exact) and the same file metadata
same_file() {
  "$BIN/vdbtools" diff "$1" "$2" --tolerance 0 >"$TMP/diff" 2>&1 ||
    { fail "$1 and $2 differ"; cat "$TMP/diff"; }
  "$BIN/vdbtools" info "$1" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps(d["metadata"], sort_keys=True)); [print(g["name"], json.dumps(g["metadata"], sort_keys=True)) for g in d["grids"]]' >"$TMP/meta1"
  "$BIN/vdbtools" info "$2" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps(d["metadata"], sort_keys=True)); [print(g["name"], json.dumps(g["metadata"], sort_keys=True)) for g in d["grids"]]' >"$TMP/meta2"
  cmp -s "$TMP/meta1" "$TMP/meta2" || { fail "$1 and $2: other metadata"; diff "$TMP/meta1" "$TMP/meta2" | head; }
}

# --- three frames, run together
mkdir -p "$TMP/par" "$TMP/one"
"$BIN/voxelize" "$SCENE" "${V[@]}" --frames 1-3 --jobs 2 -o "$TMP/par/ball.vdb" 2>"$TMP/stderr" ||
  { fail "voxelize --frames 1-3 failed"; cat "$TMP/stderr"; }
files=$(cd "$TMP/par" && ls -A)
[ "$files" = "$(printf 'ball_0001.vdb\nball_0002.vdb\nball_0003.vdb')" ] ||
  fail "voxelize --frames 1-3 wrote: $files"
prev=""
for f in 1 2 3; do
  read -r lo hi < <(density_min_x "$TMP/par/ball_000$f.vdb")
  # centre -0.5 + 0.4 (f - 1), radius 0.28, voxel 0.05: matter (opacity > 0, inside
  # the radius) from voxel -15 + 8 (f - 1) to -5 + 8 (f - 1) along x
  want_lo=$((-15 + 8 * (f - 1))); want_hi=$((-5 + 8 * (f - 1)))
  [ "$lo" = "$want_lo" ] && [ "$hi" = "$want_hi" ] ||
    fail "frame $f: density x index range [$lo, $hi], expected [$want_lo, $want_hi]"
done
# The same frames one at a time, and frame 2 as a plain --set frame=2.
for f in 1 2 3; do
  "$BIN/voxelize" "$SCENE" "${V[@]}" --frames $f --jobs 1 -o "$TMP/one/ball.vdb" ||
    fail "voxelize --frames $f failed"
  same_file "$TMP/par/ball_000$f.vdb" "$TMP/one/ball_000$f.vdb"
done
"$BIN/voxelize" "$SCENE" "${V[@]}" --set frame=2 -o "$TMP/set2.vdb" || fail "--set frame=2 failed"
same_file "$TMP/par/ball_0002.vdb" "$TMP/set2.vdb"
# The default (auto) run and its report lines: one per frame, whole.
"$BIN/voxelize" "$SCENE" --res 40 --frames 1-3 -o "$TMP/auto.vdb" 2>"$TMP/stderr" ||
  fail "voxelize --frames 1-3 (auto) failed"
for f in 1 2 3; do
  grep -q "^frame $f: wrote $TMP/auto_000$f.vdb$" "$TMP/stderr" || { fail "no report line of frame $f"; cat "$TMP/stderr"; }
  same_file "$TMP/par/ball_000$f.vdb" "$TMP/auto_000$f.vdb"
done
grep -q "^voxelize: 3 frame(s) written" "$TMP/stderr" || fail "no sequence summary"

# --- names: a # pattern (padded to its length), a step
mkdir -p "$TMP/pat"
"$BIN/voxelize" "$SCENE" --res 16 -q --frames 8-10 -o "$TMP/pat/b_##.vdb" || fail "--frames 8-10 failed"
"$BIN/voxelize" "$SCENE" --res 16 -q --frames 1-5:2 -o "$TMP/pat/s.vdb" || fail "--frames 1-5:2 failed"
files=$(cd "$TMP/pat" && ls -A | tr '\n' ' ')
[ "$files" = "b_08.vdb b_09.vdb b_10.vdb s_0001.vdb s_0003.vdb s_0005.vdb " ] || fail "names: $files"

# --- render: the live fields and the grids of each frame
mkdir -p "$TMP/img"
R=(--res 32x32 -q)
"$BIN/render" "$SCENE" "${R[@]}" --frames 1-3 --jobs 2 -o "$TMP/img/live.png" || fail "render --frames failed"
"$BIN/render" "$SCENE" "${R[@]}" --frames 1-3 --jobs 2 --volume "$TMP/par/ball_####.vdb" \
  -o "$TMP/img/grid.png" 2>"$TMP/stderr" || { fail "render --frames --volume failed"; cat "$TMP/stderr"; }
# A warning every frame would give is given once, naming the --volume pattern.
"$BIN/render" "$SCENE" "${R[@]}" --frames 1-3 --volume "$TMP/par/ball_####.vdb" --set radius=0.28 \
  -o "$TMP/img/warned.png" 2>"$TMP/stderr" || fail "render --frames --volume --set failed"
n=$(grep -c "warning: --set with --volume" "$TMP/stderr")
[ "$n" = 1 ] || { fail "render --frames: the --set warning came $n times, not once"; cat "$TMP/stderr"; }
grep -q "ball_####.vdb" "$TMP/stderr" || fail "render --frames: the warning does not name the pattern"
for f in 1 2 3; do
  "$BIN/render" "$SCENE" "${R[@]}" --set frame=$f -o "$TMP/live1.png" || fail "render frame $f failed"
  cmp -s "$TMP/live1.png" "$TMP/img/live_000$f.png" || fail "render --frames: frame $f differs from --set frame=$f"
  "$BIN/render" "$SCENE" "${R[@]}" --set frame=$f --volume "$TMP/par/ball_000$f.vdb" -o "$TMP/grid1.png" 2>/dev/null ||
    fail "render --volume frame $f failed"
  cmp -s "$TMP/grid1.png" "$TMP/img/grid_000$f.png" || fail "render --frames --volume: frame $f differs"
done
cmp -s "$TMP/img/live_0001.png" "$TMP/img/live_0003.png" && fail "frames 1 and 3 render the same image"
# --field ball=ball_####.vdb: each frame reads its own stored field, as --set frame=f with
# that frame's file does.
"$BIN/voxelize" "$SCENE" "${V[@]}" --frames 1-3 --store-fields ball -o "$TMP/par/sf_####.vdb" ||
  fail "voxelize --frames --store-fields failed"
"$BIN/render" "$SCENE" "${R[@]}" --frames 1-3 --field ball="$TMP/par/sf_####.vdb" -o "$TMP/img/post.png" \
  2>"$TMP/stderr" || { fail "render --frames --field failed"; cat "$TMP/stderr"; }
for f in 1 3; do
  "$BIN/render" "$SCENE" "${R[@]}" --set frame=$f --field ball="$TMP/par/sf_000$f.vdb" -o "$TMP/post1.png" ||
    fail "render --field frame $f failed"
  cmp -s "$TMP/post1.png" "$TMP/img/post_000$f.png" || fail "render --frames --field: frame $f differs"
done
cmp -s "$TMP/img/post_0001.png" "$TMP/img/post_0003.png" && fail "--field: frames 1 and 3 render the same image"
# ... and voxelize --frames reads them the same way.
"$BIN/voxelize" "$SCENE" "${V[@]}" --frames 1-3 --field ball="$TMP/par/sf_####.vdb" -o "$TMP/par/vf_####.vdb" ||
  fail "voxelize --frames --field failed"
"$BIN/voxelize" "$SCENE" "${V[@]}" --set frame=3 --field ball="$TMP/par/sf_0003.vdb" -o "$TMP/vf3.vdb" ||
  fail "voxelize --field frame 3 failed"
same_file "$TMP/par/vf_0003.vdb" "$TMP/vf3.vdb"
"$BIN/vdbtools" diff "$TMP/par/vf_0001.vdb" "$TMP/par/vf_0003.vdb" --tolerance 0 >/dev/null 2>&1 &&
  fail "voxelize --frames --field: frames 1 and 3 are the same"

# --- a frame that fails: sampling_distance 0 at frame 3 (and only there: frame 4 would
# be written if the run went on)
cat >"$TMP/fails.cvg" <<'CVG'
param frame = 1
object ball { opacity = length(p - vec3(0.1 * frame, 0, 0)) < 0.4 ? 0.5 : 0 }
scene = ball
render { sampling_distance = frame == 3 ? 0 : 0.01  bounds = (-1, -1, -1, 1, 1, 1) }
CVG
mkdir -p "$TMP/fail"
expect_error "failing frame" voxelize "frame 3 failed" "$TMP/fails.cvg" --res 16 --frames 1-4 --jobs 1 -o "$TMP/fail/f.vdb"
grep -q "sampling_distance" "$TMP/stderr" || fail "failing frame: the frame's own error is not shown"
grep -q "2 finished frame(s) kept" "$TMP/stderr" || { fail "failing frame: finished frames not reported"; cat "$TMP/stderr"; }
files=$(cd "$TMP/fail" && ls -A | tr '\n' ' ')
[ "$files" = "f_0001.vdb f_0002.vdb " ] || fail "failing frame: files left: $files"
rm -rf "$TMP/fail"; mkdir -p "$TMP/fail"
expect_error "failing frame, auto" voxelize "frame 3 failed" "$TMP/fails.cvg" --res 16 --frames 1-4 -o "$TMP/fail/f.vdb"
ls -A "$TMP/fail" | grep -q -e "f_0003" -e "\.tmp" && fail "failing frame (auto): a file of frame 3 or a temporary file is left"
expect_error "failing render frame" render "frame 3 failed" "$TMP/fails.cvg" --res 8x8 --frames 1-4 --jobs 1 -o "$TMP/fail/f.png"
[ -e "$TMP/fail/f_0003.png" ] && fail "failing render frame: frame 3 written"

# --- bad input
expect_error "reversed range" voxelize "'5-2': the last frame (2) is before the first (5)" "$SCENE" --frames 5-2 -o "$TMP/x.vdb"
expect_error "not a range" voxelize "'x': expected A-B" "$SCENE" --frames x -o "$TMP/x.vdb"
expect_error "negative" voxelize "expected A-B" "$SCENE" --frames -3-2 -o "$TMP/x.vdb"
expect_error "step 0" voxelize "the step must be" "$SCENE" --frames 1-5:0 -o "$TMP/x.vdb"
expect_error "huge range" voxelize "more than the 100000" "$SCENE" --frames 0-999999999 -o "$TMP/x.vdb"
expect_error "render huge range" render "more than the 100000" "$SCENE" --frames 1-100001 -o "$TMP/x.png"
expect_error "no frame param" voxelize "the scene '$SRC/data/scenes/fig1a.cvg' has no param 'frame'" \
  "$SRC/data/scenes/fig1a.cvg" --frames 1-3 -o "$TMP/x.vdb"
expect_error "render, no frame param" render "has no param 'frame'" "$SRC/data/scenes/fig1a.cvg" --frames 1-3 -o "$TMP/x.png"
expect_error "--set frame" voxelize "drop --set frame" "$SCENE" --frames 1-3 --set frame=2 -o "$TMP/x.vdb"
expect_error "--jobs alone" voxelize "--jobs needs --frames" "$SCENE" --jobs 2 -o "$TMP/x.vdb"
expect_error "render --jobs alone" render "--jobs needs --frames" "$SCENE" --jobs 2 -o "$TMP/x.png"
expect_error "--jobs 99" voxelize "--jobs must be" "$SCENE" --frames 1-2 --jobs 99 -o "$TMP/x.vdb"
expect_error "render a .vdb with --frames" render "--frames needs a scene" "$TMP/set2.vdb" --frames 1-2 -o "$TMP/x.png"
ls "$TMP" | grep -q -e '^x' -e '\.tmp' && fail "bad input left files: $(ls "$TMP")"

# --help says what happens to finished frames
"$BIN/voxelize" --help | tr -s ' \n' ' ' | grep -q "frames finished (or running) by then keep theirs" ||
  fail "voxelize --help does not say what a failing frame leaves"

if [ $fails -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "frame sequence checks passed"
