#!/usr/bin/env bash
# End-to-end checks of the render CLI: bash render.sh BIN_DIR SOURCE_DIR
set -u
BIN="$1/render"
TOOLS="$1/vdbtools"
VOX="$1/voxelize"
SRC="$2"
DATA="$SRC/../shared/data/vdb"  # third-party files, when the project has them beside it
SCENE="$SRC/data/scenes/fig1a.cvg"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_error NAME PATTERN OUTFILE ARGS...: non-zero exit, PATTERN on stderr, no file
expect_error() {
  local name="$1" pattern="$2" out="$3"; shift 3
  if timeout 60 "$BIN" "$@" >"$TMP/stdout" 2>"$TMP/stderr"; then fail "$name: exit status 0"; fi
  if ! grep -qE -- "$pattern" "$TMP/stderr"; then
    fail "$name: message does not match '$pattern'"; cat "$TMP/stderr"
  fi
  if [ -e "$out" ]; then fail "$name: output file left behind"; rm -f "$out"; fi
  if ls -a "$(dirname "$out")" 2>/dev/null | grep -q '\.tmp'; then fail "$name: temp file left"; fi
}

# --grid among repeated names: density (the first), density#1 (the second), #1 (the
# file's second grid); a label that does not exist lists the labels.
if command -v vdb_tool >/dev/null; then
  vdb_tool -sphere r=1 dim=32 name=density -sphere r=1.5 dim=32 name=density -write "$TMP/dup.vdb" \
    >/dev/null 2>&1 || fail "vdb_tool could not write the two-density file"
  for sel in density 'density#0' 'density#1' '#1'; do
    # A fixed camera: framing would make the two spheres (the same in index space) alike.
    "$BIN" "$TMP/dup.vdb" --grid "$sel" -o "$TMP/dup-$sel.png" --res 24x24 -q --eye 0,0,6 --look-at 0,0,0 ||
      fail "--grid $sel failed"
  done
  cmp -s "$TMP/dup-density.png" "$TMP/dup-density#0.png" || fail "--grid density#0 is not density"
  cmp -s "$TMP/dup-density#1.png" "$TMP/dup-#1.png" || fail "--grid #1 is not density#1"
  cmp -s "$TMP/dup-density.png" "$TMP/dup-density#1.png" && fail "--grid density#1 rendered the first grid"
  expect_error "--grid density#2" "no grid 'density#2'; the file has 'density' \(float\), 'density#1' \(float\)" \
    "$TMP/d2.png" "$TMP/dup.vdb" --grid 'density#2' -o "$TMP/d2.png"
else
  echo "skipped: vdb_tool not installed (--grid among repeated names)"
fi

"$BIN" --help >"$TMP/help" 2>&1 || fail "--help exits non-zero"
for opt in --volume --grid --res --spp --step --eye --light --mode --absorb --scatter --threads --set; do
  grep -q -- "$opt" "$TMP/help" || fail "--help does not mention $opt"
done

# direct, indirect and a third-party file
"$BIN" "$SCENE" -o "$TMP/direct.png" --res 64x64 -q || fail "direct render failed"
[ -s "$TMP/direct.png" ] || fail "no direct image"
"$VOX" -q "$SCENE" -o "$TMP/fig1a.vdb" --res 64 || fail "voxelize failed"
"$BIN" "$SCENE" --volume "$TMP/fig1a.vdb" -o "$TMP/indirect.exr" --res 64x64 --depth -q 2>"$TMP/stderr" || fail "indirect render failed"
grep -q "warning" "$TMP/stderr" && { fail "indirect render of its own scene: a warning"; cat "$TMP/stderr"; }
# No silent ignores (issue 15): --set with --volume, other params, another scene
"$BIN" "$SCENE" --volume "$TMP/fig1a.vdb" -o "$TMP/w.png" --res 8x8 -q --set a=0.3 2>"$TMP/stderr" || fail "--set with --volume failed"
grep -q "warning: --volume '.*fig1a.vdb' was voxelised with other param values (a = 0.25 there, 0.3 here)" "$TMP/stderr" || { fail "--set with --volume: no param warning"; cat "$TMP/stderr"; }
grep -q "warning: --set with --volume '.*' applies to the live parts only" "$TMP/stderr" || { fail "--set with --volume: no --set warning"; cat "$TMP/stderr"; }
"$BIN" "$SRC/data/scenes/fig1b.cvg" --volume "$TMP/fig1a.vdb" -o "$TMP/w.png" --res 8x8 -q 2>"$TMP/stderr" || fail "--volume of another scene failed"
grep -q "was voxelised from scene '.*fig1a.cvg', not '.*fig1b.cvg'" "$TMP/stderr" || { fail "--volume of another scene: no warning"; cat "$TMP/stderr"; }
"$TOOLS" compare "$TMP/direct.png" "$TMP/direct.png" --tolerance 0 >/dev/null || fail "an image differs from itself"
for mode in mip iso=0.3,0.45; do
  "$BIN" "$SCENE" -o "$TMP/mode.png" --res 32x32 --mode "$mode" -q || fail "--mode $mode failed"
done
# An output FIFO is refused, not replaced by a regular file; so is an output that is
# the input scene.
mkfifo "$TMP/fifo.png"
if timeout 20 "$BIN" "$SCENE" -o "$TMP/fifo.png" --res 8x8 -q 2>"$TMP/stderr"; then fail "-o onto a FIFO: exit 0"; fi
grep -q "is a FIFO; refusing to replace it" "$TMP/stderr" || { fail "-o onto a FIFO: no message"; cat "$TMP/stderr"; }
[ -p "$TMP/fifo.png" ] || fail "-o onto a FIFO: the FIFO was replaced"
cp "$SCENE" "$TMP/scene.png"
if "$BIN" "$TMP/scene.png" -o "$TMP/scene.png" --res 8x8 -q 2>"$TMP/stderr"; then fail "-o onto the input: exit 0"; fi
grep -q "is the input" "$TMP/stderr" || { fail "-o onto the input: no message"; cat "$TMP/stderr"; }
cmp -s "$SCENE" "$TMP/scene.png" || fail "-o onto the input: the scene was changed"
# ... nor an image the scene reads as a field.
cp "$SRC/data/images/board.png" "$TMP/board.png"
printf 'object o { opacity = image("board.png", channel = "r") * 0.5 }\nrender { bounds = (-0.5,-0.5,-0.02,0.5,0.5,0.02) }\n' > "$TMP/img.cvg"
if "$BIN" "$TMP/img.cvg" -o "$TMP/board.png" --res 8x8 -q 2>"$TMP/stderr"; then fail "-o onto the scene's image: exit 0"; fi
grep -q "is the input '.*board.png'" "$TMP/stderr" || { fail "-o onto the scene's image: no message"; cat "$TMP/stderr"; }
cmp -s "$SRC/data/images/board.png" "$TMP/board.png" || fail "-o onto the scene's image: the image was changed"

if [ -d "$DATA" ]; then
  "$BIN" "$DATA/openusd_smoke_000002.vdb" -o "$TMP/smoke.png" --res 64x64 -q || fail "non-cubic smoke failed"
  "$BIN" "$DATA/arnoldusd_torus01.vdb" -o "$TMP/torus.png" --res 32x32 -q || fail "grid not named density failed"
  # Framing with the file's up axis: the Blender smoke (no creator, tallest along z) is
  # Z-up, Houdini's grids Y-up; --up overrides and says nothing.
  "$BIN" "$DATA/openusd_smoke_000002.vdb" -o "$TMP/smoke_up.png" --res 16x16 2>"$TMP/up.log" &&
    grep -q "with up +z: no known creator, and the volume is tallest along z" "$TMP/up.log" ||
    { fail "the Blender smoke is not framed Z-up"; cat "$TMP/up.log"; }
  "$BIN" "$DATA/openusd_densityAndHeat.vdb" -o "$TMP/heat_up.png" --res 16x16 2>"$TMP/up.log" &&
    grep -q "with up +z" "$TMP/up.log" || { fail "densityAndHeat is not framed Z-up"; cat "$TMP/up.log"; }
  "$BIN" "$DATA/arnoldusd_grids.vdb" -o "$TMP/grids_up.png" --res 16x16 2>"$TMP/up.log" &&
    grep -q "with up +y: written by 'Houdini" "$TMP/up.log" || { fail "Houdini's file is not framed Y-up"; cat "$TMP/up.log"; }
  "$BIN" "$DATA/openusd_smoke_000002.vdb" -o "$TMP/smoke_up.png" --res 16x16 --up 0,1,0 2>"$TMP/up.log" &&
    ! grep -q "framing" "$TMP/up.log" || fail "--up does not override the file's up axis"
  "$BIN" "$DATA/openusd_smoke_000001.vdb" -o "$TMP/empty.png" --res 16x16 2>"$TMP/stderr" || fail "empty grid failed"
  grep -q "no active voxels" "$TMP/stderr" || fail "empty grid: no warning"
  expect_error "points grid" "points grid" "$TMP/p.png" "$DATA/arnoldusd_pointgrid.vdb" -o "$TMP/p.png"
  expect_error "int grid as density" "int32 values" "$TMP/i.png" "$DATA/openusd_smoke_000001.vdb" --grid obstacles -o "$TMP/i.png"
  expect_error "vec3 grid as density" "vec3s values" "$TMP/v.png" "$DATA/openusd_smoke_000001.vdb" --grid velocity -o "$TMP/v.png"
  expect_error "missing grid name" "no grid 'nope'; the file has.*'density'" "$TMP/m.png" "$DATA/openusd_densityAndHeat.vdb" --grid nope -o "$TMP/m.png"
  # Truncated anywhere: a clear error at once (OpenVDB alone would allocate gigabytes).
  for n in 100 1000 5000 20000 100000 306891; do
    head -c $n "$DATA/openusd_smoke_000002.vdb" > "$TMP/truncated.vdb"
    expect_error "truncated file ($n bytes)" "truncated" "$TMP/t.png" "$TMP/truncated.vdb" -o "$TMP/t.png"
  done
else
  echo "skipped: ../shared/data not present (third-party .vdb checks)"
fi
# A foreign file made here (vdb_tool, libopenvdb-tools): a fog sphere framed
# automatically, and refused as --volume (not written by voxelize).
if command -v vdb_tool >/dev/null; then
  (cd "$TMP" && vdb_tool -sphere dim=32 -ls2fog -write "$TMP/fog.vdb" >/dev/null 2>&1) || fail "vdb_tool failed"
  "$BIN" "$TMP/fog.vdb" -o "$TMP/fog.png" --res 32x32 -q || fail "a foreign fog file failed"
  expect_error "--volume with a foreign file" "not written by voxelize" "$TMP/f.png" "$SCENE" --volume "$TMP/fog.vdb" -o "$TMP/f.png"
else
  echo "skipped: vdb_tool not installed (foreign-file checks)"
fi
echo "garbage" > "$TMP/corrupt.vdb"
expect_error "corrupt file" "not a valid OpenVDB file" "$TMP/c.png" "$TMP/corrupt.vdb" -o "$TMP/c.png"
expect_error "missing file" "cannot read" "$TMP/x.png" "$TMP/none.vdb" -o "$TMP/x.png"
expect_error "unwritable output" "not writable" "/nonexistent-dir/x.png" "$SCENE" -o /nonexistent-dir/x.png
expect_error "bad extension" "use a .exr or .png" "$TMP/x.jpg" "$SCENE" -o "$TMP/x.jpg"
expect_error "bad --res" "--res" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --res 0x10
expect_error "bad --mode" "--mode" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --mode foo
expect_error "bad --light" "--light" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --light color=1,1,1
expect_error "bad --light intensity" "not a number" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --light dir=1,1,1,intensity=zz
expect_error "bad iso level" "not a number" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --mode iso=a,0.3
printf 'object a { opacity = 1 +* 2 }\n' > "$TMP/bad.cvg"
expect_error "malformed scene" "bad.cvg:1:[0-9]+: error" "$TMP/b.png" "$TMP/bad.cvg" -o "$TMP/b.png"

# An input that is not a regular file is refused, not read (a FIFO would block)
mkfifo "$TMP/in.cvg"
expect_error "FIFO input" "input '.*in.cvg': it is a FIFO" "$TMP/r.png" "$TMP/in.cvg" -o "$TMP/r.png"
expect_error "directory input" "it is a directory" "$TMP/r.png" "$TMP" -o "$TMP/r.png"
expect_error "FIFO volume" "it is a FIFO" "$TMP/r.png" "$SCENE" --volume "$TMP/in.cvg" -o "$TMP/r.png"
rm -f "$TMP/in.cvg"
# Option values a render cannot mean (issue 15)
for v in "--step nan" "--step inf" "--step -1" "--step-voxels nan" "--shadow-step 0"; do
  # shellcheck disable=SC2086
  expect_error "$v" "must be a positive" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" $v
done
for v in -10 0 180 nan; do
  expect_error "--fov $v" "--fov must be between 0 and 180" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --fov "$v"
done
for v in "--absorb -1" "--scatter nan"; do
  # shellcheck disable=SC2086
  expect_error "$v" "--absorb and --scatter must be finite" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" $v
done
expect_error "--threads -4" "--threads must be 0" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --threads -4
"$BIN" "$SCENE" -o "$TMP/t.png" --res 8x8 -q --threads 99999 2>"$TMP/stderr" || fail "--threads 99999: failed"
grep -q "warning: --threads 99999 clamped to 4096" "$TMP/stderr" || fail "--threads 99999: no clamp warning"
# Absurd work refused at once with the estimate and what fits (issue 15).
expect_error "--step 1e-6" "about 7.7e\+11 samples along its primary rays.*a step of at least 7.69e-06 world units fits" \
  "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --step 1e-6
expect_error "--spp 1000000" "at most --spp 1300 fits" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --spp 1000000
expect_error "--max-samples 0" "--max-samples must be positive" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --max-samples 0
expect_error "--max-samples 1000" "about 1.9e\+04 samples.*over the limit of 1e\+03" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --res 8x8 --max-samples 1000
"$BIN" "$SCENE" -o "$TMP/t.png" --res 8x8 -q --max-samples 2e4 || fail "--max-samples 2e4: refused 1.9e4 samples"
# The adaptive stepping's and the anti-aliasing's options (issue 14)
for tol in 0 -1 nan inf; do
  expect_error "--tolerance $tol" "--tolerance must be a positive number" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --tolerance "$tol"
done
expect_error "--tolerance 1e-9" "below 1e-6" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --tolerance 1e-9
expect_error "--tolerance with --step" "give one or the other" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --tolerance 0.01 --step 0.01
expect_error "--tolerance with --fixed-steps" "give one or the other" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --tolerance 0.01 --fixed-steps
expect_error "--max-spp 2" "--max-spp must be in" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --anti-alias --max-spp 2
expect_error "--max-spp without --anti-alias" "give --anti-alias too" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --max-spp 16
expect_error "--spp 0" "--spp must be at least 1" "$TMP/r.png" "$SCENE" -o "$TMP/r.png" --spp 0
# The summary names the stepping; --anti-alias reports its refinement; two runs are
# bit-identical, with any thread count.
"$BIN" "$SCENE" -o "$TMP/aa1.exr" --res 48x48 --anti-alias --threads 1 2>"$TMP/aa.log" || fail "--anti-alias failed"
grep -q "interval bisection" "$TMP/aa.log" || fail "the summary does not name the interval bisection"
grep -q "pixels refined" "$TMP/aa.log" || fail "--anti-alias: no refinement summary"
"$BIN" "$SCENE" -o "$TMP/aa2.exr" --res 48x48 --anti-alias --threads 2 -q || fail "--anti-alias (2 threads) failed"
cmp -s "$TMP/aa1.exr" "$TMP/aa2.exr" || fail "--anti-alias: 1 and 2 threads differ"
# Killed while writing (issue 15): SIGINT, TERM, HUP and QUIT remove the temporary image
# and the process dies of the signal; over `ulimit -f` the write fails with a message.
# The scene's matter is a speck, so the 4000x4000 EXR takes about a second to write and
# the temporary file is seen. Job control on: a background job of a script would
# otherwise start with SIGINT and SIGQUIT ignored (and ignored signals stay ignored).
printf 'object o { opacity = length(p) < 0.01 ? 0.3 : 0 }\ncamera { eye = (0,0,3) look_at = (0,0,0) fov = 40 }\nrender { sampling_distance = 0.05 bounds = (-0.01,-0.01,-0.01,0.01,0.01,0.01) }\n' > "$TMP/speck.cvg"
mkdir -p "$TMP/sig"
for sig in INT TERM HUP QUIT; do
  (
    set -m
    "$BIN" "$TMP/speck.cvg" -o "$TMP/sig/big.exr" --res 4000x4000 -q 2>/dev/null &
    pid=$!
    seen=0
    for _ in $(seq 6000); do  # up to a minute (a sanitizer build renders slowly)
      if ls -a "$TMP/sig" | grep -q '\.tmp'; then seen=1; break; fi
      sleep 0.01
    done
    kill -s "$sig" "$pid" 2>/dev/null
    wait "$pid"
    rc=$?
    [ "$seen" = 1 ] || echo "FAIL: SIG$sig: the temporary image never appeared"
    [ "$rc" -eq $((128 + $(kill -l "$sig"))) ] || echo "FAIL: SIG$sig: exit status $rc"
  ) >"$TMP/sigout" 2>&1
  if grep -q FAIL "$TMP/sigout"; then fail "$(grep FAIL "$TMP/sigout")"; fi
  if ls -a "$TMP/sig" | grep -q '\.tmp'; then fail "SIG$sig: the temporary image was left"; fi
  [ -e "$TMP/sig/big.exr" ] && fail "SIG$sig: an output image was written"
  rm -f "$TMP/sig/"* "$TMP/sig/".*.tmp* 2>/dev/null
done
if (ulimit -f 100; "$BIN" "$TMP/speck.cvg" -o "$TMP/sig/big.exr" --res 2000x2000 -q 2>"$TMP/stderr"); then fail "ulimit -f: exit 0"; fi
grep -q "cannot write '.*big.exr'.*File too large" "$TMP/stderr" || { fail "ulimit -f: message"; cat "$TMP/stderr"; }
if ls -a "$TMP/sig" | grep -q '\.tmp'; then fail "ulimit -f: the temporary image was left"; fi

# A slow step says what it is doing (cli/slow_step_notice.h): a scene of 100 000 blobs
# spends seconds parsing and compiling before the progress bar. The delay set to 0 makes
# every step slow; at the default (1 s) fig1a's steps are quick and print nothing; -q
# silences them.
FIELDVOL_SLOW_STEP_AFTER=0 "$BIN" "$SCENE" -o "$TMP/slow.png" --res 16x16 2>"$TMP/stderr" || fail "slow-step notice: render failed"
grep -qE "^render: parsing .*fig1a.cvg \.\.\. [0-9]+\.[0-9] s$" "$TMP/stderr" || { fail "slow-step notice: no parsing line"; cat "$TMP/stderr"; }
grep -qE "^render: compiling the scene's fields \(region programs\) \.\.\. [0-9]+\.[0-9] s$" "$TMP/stderr" ||
  { fail "slow-step notice: no compiling line"; cat "$TMP/stderr"; }
"$BIN" "$SCENE" -o "$TMP/slow.png" --res 16x16 2>"$TMP/stderr" || fail "quick steps: render failed"
grep -q "parsing\|compiling the scene" "$TMP/stderr" && fail "quick steps printed a slow-step line"
FIELDVOL_SLOW_STEP_AFTER=0 "$BIN" "$SCENE" -o "$TMP/slow.png" --res 16x16 -q 2>"$TMP/stderr" || fail "slow-step -q: render failed"
[ -s "$TMP/stderr" ] && { fail "slow-step notice printed under -q"; cat "$TMP/stderr"; }

# --field: fig1a's F from a grid voxelize stored (post-classification) renders close to
# the live image; a field the scene does not declare, a grid the file does not hold and a
# missing file are errors naming the option, with no image.
"$VOX" "$SCENE" -o "$TMP/F.vdb" --res 64 --store-fields F -q || fail "voxelize --store-fields failed"
"$BIN" "$SCENE" -o "$TMP/live.png" --res 32x32 -q || fail "--field: live render failed"
"$BIN" "$SCENE" --field F="$TMP/F.vdb" -o "$TMP/post.png" --res 32x32 -q || fail "--field render failed"
"$1/vdbtools" compare "$TMP/live.png" "$TMP/post.png" --tolerance 0.02 >/dev/null ||
  fail "--field: the image with F from its grid is not close to the live one"
cmp -s "$TMP/live.png" "$TMP/post.png" && fail "--field: the image did not change (was the grid read?)"
expect_error "--field no such field" "--field a=.*the scene has no field 'a' \(fields: F1, F2, F," "$TMP/nf.png" \
  "$SCENE" --field a="$TMP/F.vdb" -o "$TMP/nf.png"
expect_error "--field no such grid" "--field O=.*no grid 'O' \(grids: 'F' \(float\)" "$TMP/ng.png" \
  "$SCENE" --field O="$TMP/F.vdb" -o "$TMP/ng.png"
expect_error "--field no file" "--field F=.*cannot read" "$TMP/nofile.png" \
  "$SCENE" --field F="$TMP/none.vdb" -o "$TMP/nofile.png"
expect_error "--field syntax" "--field expects NAME=FILE.vdb" "$TMP/syn.png" "$SCENE" --field F -o "$TMP/syn.png"
expect_error "--field with a .vdb input" "--field needs a scene \(.cvg\) input" "$TMP/vin.png" \
  "$TMP/F.vdb" --field F="$TMP/F.vdb" -o "$TMP/vin.png"

if [ $fails -ne 0 ]; then echo "$fails check(s) failed"; exit 1; fi
echo "all render CLI checks passed"
