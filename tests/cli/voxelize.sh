#!/usr/bin/env bash
# End-to-end checks of the voxelize CLI: bash voxelize.sh BIN_DIR SOURCE_DIR
set -u
BIN="$1/voxelize"
SRC="$2"
SCENE="$SRC/data/scenes/fig1a.cvg"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_error NAME OUTFILE ARGS...: non-zero exit, "voxelize: error:" or a diagnostic, no file
expect_error() {
  local name="$1" out="$2"; shift 2
  if "$BIN" "$@" >"$TMP/stdout" 2>"$TMP/stderr"; then
    fail "$name: exit status 0"
  fi
  if ! grep -q "error" "$TMP/stderr"; then fail "$name: no error message"; cat "$TMP/stderr"; fi
  if [ -e "$out" ]; then fail "$name: output file left behind"; rm -f "$out"; fi
  if ls -a "$(dirname "$out")" 2>/dev/null | grep -q '\.tmp\.'; then fail "$name: temp file left"; fi
}

# peak_kb CMD...: runs CMD, its peak resident memory (KB) in $PEAK
peak_kb() { /usr/bin/time -f "%M" -o "$TMP/time" "$@"; local rc=$?; PEAK=$(tail -1 "$TMP/time"); return $rc; }

# --help
"$BIN" --help >"$TMP/help" 2>&1 || fail "--help exits non-zero"
grep -q -- "--res" "$TMP/help" || fail "--help does not mention --res"

# a successful run
OUT="$TMP/fig1a.vdb"
if ! "$BIN" "$SCENE" -o "$OUT" --res 48 2>"$TMP/stderr"; then
  fail "successful run failed"; cat "$TMP/stderr"
fi
[ -s "$OUT" ] || fail "no output written"
grep -q "active voxels" "$TMP/stderr" || fail "no summary on stderr"
grep -q "evaluations" "$TMP/stderr" || fail "summary lacks evaluations"
if command -v vdb_print >/dev/null; then
  vdb_print -l "$OUT" >"$TMP/print" 2>&1 || fail "vdb_print cannot read the output"
  grep -q "density" "$TMP/print" || fail "no density grid"
  grep -q "color" "$TMP/print" || fail "no color grid"
  grep -q "creator: fieldvol voxelize" "$TMP/print" || fail "no creator metadata"
fi
if command -v vdb_render >/dev/null; then
  # OpenVDB's reference renderer renders the density grid (it has cubic voxels).
  vdb_render "$OUT" "$TMP/vr.exr" -name density -res 32x32 -translate 0,-0.55,4 >"$TMP/vr.log" 2>&1 \
    || { fail "vdb_render cannot render the density"; cat "$TMP/vr.log"; }
  [ -s "$TMP/vr.exr" ] || fail "vdb_render wrote no image"
fi
# The file's axes (issue 16): the scene's +y up onto the file's +z (Blender's up), in the
# transform and the metadata; --scene-axes keeps the scene's. Our readers undo it: the
# two files diff to zero and give the same image, bit for bit.
grep -q "axes: file +x = scene +x, file +y = scene -z, file +z = scene +y" "$TMP/stderr" ||
  fail "the summary does not give the file's axes"
"$BIN" -q "$SCENE" -o "$TMP/kept.vdb" --res 48 --scene-axes || fail "--scene-axes run failed"
VT="$1/vdbtools"
"$VT" info "$OUT" >"$TMP/info_turned" 2>&1 || fail "vdbtools info of the output"
"$VT" info "$TMP/kept.vdb" >"$TMP/info_kept" 2>&1 || fail "vdbtools info of the --scene-axes output"
grep -q "A = \[0.0458333 0 0; 0 0 -0.0458333; 0 0.0458333 0\]" "$TMP/info_turned" ||
  { fail "the transform is not the scale then y -> z"; grep transform "$TMP/info_turned" | head -1; }
grep -q "fieldvol_scene_up = \[0, 1, 0\]" "$TMP/info_turned" || fail "no fieldvol_scene_up"
grep -q "fieldvol_axes = file +x = scene +x, file +y = scene +y" "$TMP/info_kept" ||
  fail "--scene-axes does not record the identity"
grep -q "UniformScaleMap" "$TMP/info_kept" || fail "--scene-axes: the transform is not the plain scale"
"$VT" diff "$OUT" "$TMP/kept.vdb" --tolerance 0 >"$TMP/diff" 2>&1 ||
  { fail "the turned and kept files differ in the scene's axes"; cat "$TMP/diff"; }
R="$1/render"
"$R" -q "$SCENE" --volume "$OUT" --res 40x40 -o "$TMP/turned.exr" &&
  "$R" -q "$SCENE" --volume "$TMP/kept.vdb" --res 40x40 -o "$TMP/kept.exr" &&
  "$VT" compare "$TMP/turned.exr" "$TMP/kept.exr" --tolerance 0 >/dev/null ||
  fail "render --volume: the turned and kept files give different images"
# The scene's camera and lights in the file's axes, for the Blender add-on.
"$VT" info "$OUT" --json | python3 -c '
import json, sys
v = json.loads(json.load(sys.stdin)["metadata"]["fieldvol_view"])
assert v["camera"]["eye"] == [0, -4.2, -0.55], v["camera"]
assert v["camera"]["up"] == [0, 0, 1] and v["camera"]["fov"] == 40, v["camera"]
assert v["lights"] == [{"kind": "directional", "direction": [-1, 1, -1], "color": [1, 1, 1], "intensity": 1}], v["lights"]
' || fail "fieldvol_view does not hold the scene's camera and light in the file's axes"
# The file on its own is framed with the scene's up.
"$R" "$OUT" --res 24x24 -o "$TMP/own.png" 2>"$TMP/own.log" || fail "render of the file alone"
grep -q "with up +y: the scene's up axis, recorded by voxelize" "$TMP/own.log" ||
  { fail "render of the file alone is not framed with the scene's up"; cat "$TMP/own.log"; }
# the output has ordinary permissions (not mkstemp's 0600)
perm=$(stat -c %a "$OUT")
[ "$perm" = "$(printf '%o' $(( 0666 & ~0$(umask) )))" ] || fail "output mode $perm, expected 0666 & ~umask"
# quiet, --set, --fields, --half, --threads
"$BIN" "$SCENE" -o "$TMP/q.vdb" --res 32 --quiet --set a=0.3 --fields density,color --half \
  --threads 1 2>"$TMP/stderr" || fail "quiet run failed"
[ -s "$TMP/stderr" ] && fail "--quiet printed something"
[ -s "$TMP/q.vdb" ] || fail "quiet run wrote nothing"

# bad inputs
expect_error "--res 0" "$TMP/bad1.vdb" "$SCENE" -o "$TMP/bad1.vdb" --res 0
expect_error "unknown field" "$TMP/bad2.vdb" "$SCENE" -o "$TMP/bad2.vdb" --res 16 --fields density,nosuch
grep -q "nosuch" "$TMP/stderr" || fail "unknown field not named"
expect_error "unwritable output" "$TMP/nodir/x.vdb" "$SCENE" -o "$TMP/nodir/x.vdb" --res 16
# An input scene that is a FIFO is refused, not read (reading it would block): under a
# timeout, so that a regression fails instead of hanging the suite.
mkfifo "$TMP/fifo.cvg"
if timeout 20 "$BIN" "$TMP/fifo.cvg" -o "$TMP/fifo.vdb" --res 16 >"$TMP/stdout" 2>"$TMP/stderr"; then
  fail "FIFO input: exit status 0"
fi
grep -q "it is a FIFO" "$TMP/stderr" || { fail "FIFO input: no message naming the FIFO"; cat "$TMP/stderr"; }
[ -e "$TMP/fifo.vdb" ] && fail "FIFO input: output written"
rm -f "$TMP/fifo.cvg" "$TMP/fifo.vdb"
expect_error "inverted bounds" "$TMP/bad3.vdb" "$SCENE" -o "$TMP/bad3.vdb" --bounds 1,1,1,0,0,0
expect_error "non-finite bounds" "$TMP/bad4.vdb" "$SCENE" -o "$TMP/bad4.vdb" --bounds 0,0,0,inf,1,1
expect_error "malformed bounds" "$TMP/bad5.vdb" "$SCENE" -o "$TMP/bad5.vdb" --bounds 0,0,0,1
expect_error "memory limit" "$TMP/bad6.vdb" "$SCENE" -o "$TMP/bad6.vdb" --res 4096 --max-memory 16M
grep -q "fits" "$TMP/stderr" || fail "memory refusal gives no resolution that fits"
# An absurd resolution is refused from coarse passes, in seconds, with a verified fit
# (issue 15: --res 100000 used to run for 15 s and 1 GB before its memory check). The
# peak memory is the sharp check; the time allows a sanitizer build on a loaded machine
# (11 s once under clang's ASan beside the fuzzers; 0.3 s in a plain Release build).
SECONDS=0
if peak_kb timeout 60 "$BIN" "$SCENE" -o "$TMP/huge.vdb" --res 100000 --max-memory 2G >"$TMP/stdout" 2>"$TMP/stderr"; then fail "--res 100000: exit 0"; fi
grep -q "needs at least .* (extrapolated from passes at --res 128 and 256), over the memory limit of 2.0 GiB (--max-memory); a resolution that fits: --res [0-9]" "$TMP/stderr" || { fail "--res 100000: message"; cat "$TMP/stderr"; }
[ "$SECONDS" -le 30 ] || fail "--res 100000: refused after $SECONDS s"
[ "${PEAK:-0}" -lt 1000000 ] || fail "--res 100000: peak memory ${PEAK} KB"
[ -e "$TMP/huge.vdb" ] && fail "--res 100000: output written"
expect_error "unknown --set" "$TMP/bad7.vdb" "$SCENE" -o "$TMP/bad7.vdb" --set nosuch=1
printf 'field F = 1 +\nobject o { opacity = F }\nscene = o\n' >"$TMP/broken.cvg"
expect_error "malformed scene" "$TMP/bad8.vdb" "$TMP/broken.cvg" -o "$TMP/bad8.vdb"
grep -q "broken.cvg:" "$TMP/stderr" || fail "scene error has no file:line:column"
expect_error "missing scene" "$TMP/bad9.vdb" "$TMP/does-not-exist.cvg" -o "$TMP/bad9.vdb"
# A write that fails half-way (file size limit of 16 KiB, output about 100 KiB): an
# error, not a death by SIGXFSZ, no partial or temporary file, an existing output kept.
( ulimit -f 16; expect_error "file size limit" "$TMP/bad10.vdb" "$SCENE" -o "$TMP/bad10.vdb" --res 32; exit $fails ) \
  || fails=$((fails + 1))
grep -q "cannot write" "$TMP/stderr" || { fail "file size limit: unclear message"; cat "$TMP/stderr"; }
cp "$OUT" "$TMP/keep.vdb"
( ulimit -f 16; "$BIN" "$SCENE" -o "$TMP/keep.vdb" --res 32 --quiet ) 2>/dev/null && fail "file size limit: exit status 0"
cmp -s "$OUT" "$TMP/keep.vdb" || fail "file size limit: the existing output was modified"

# Outputs that are not a previous result are refused, untouched: the scene itself, a
# FIFO (a regular file would replace it), a device node.
cp "$SCENE" "$TMP/self.cvg"
if "$BIN" "$TMP/self.cvg" -o "$TMP/self.cvg" --res 16 -q 2>"$TMP/stderr"; then fail "-o onto the scene: exit 0"; fi
grep -q "is the input" "$TMP/stderr" || { fail "-o onto the scene: no message"; cat "$TMP/stderr"; }
cmp -s "$SCENE" "$TMP/self.cvg" || fail "-o onto the scene: the scene was changed"
# ... nor a file it includes, nor a data file it reads (here a lut table named .vdb).
mkdir -p "$TMP/inc"
printf 'field f = 1 - length(p)\n' > "$TMP/inc/part.vdb"
printf '0 0\n1 0.5\n' > "$TMP/inc/table.vdb"
printf 'include "part.vdb"\nobject o { opacity = lut(f, "table.vdb") }\nrender { bounds = (-1,-1,-1,1,1,1) }\n' > "$TMP/inc/s.cvg"
"$BIN" "$TMP/inc/s.cvg" -o "$TMP/inc/ok.vdb" --res 8 -q || fail "the include/lut scene does not voxelise"
for f in part table; do
  cp "$TMP/inc/$f.vdb" "$TMP/inc/$f.keep"
  if "$BIN" "$TMP/inc/s.cvg" -o "$TMP/inc/$f.vdb" --res 8 -q 2>"$TMP/stderr"; then fail "-o onto the scene's $f: exit 0"; fi
  grep -q "is the input '.*$f.vdb'" "$TMP/stderr" || { fail "-o onto the scene's $f: no message"; cat "$TMP/stderr"; }
  cmp -s "$TMP/inc/$f.vdb" "$TMP/inc/$f.keep" || fail "-o onto the scene's $f: the file was changed"
done
mkfifo "$TMP/fifo.vdb"
if timeout 20 "$BIN" "$SCENE" -o "$TMP/fifo.vdb" --res 16 -q 2>"$TMP/stderr"; then fail "-o onto a FIFO: exit 0"; fi
grep -q "is a FIFO; refusing to replace it" "$TMP/stderr" || { fail "-o onto a FIFO: no message"; cat "$TMP/stderr"; }
[ -p "$TMP/fifo.vdb" ] || fail "-o onto a FIFO: the FIFO was replaced"
# A device node of its own (as root): a broken check must not replace the real /dev/null.
if [ "$(id -u)" -eq 0 ] && mknod "$TMP/null" c 1 3 2>/dev/null; then
  if "$BIN" "$SCENE" -o "$TMP/null" --res 16 -q 2>"$TMP/stderr"; then fail "-o onto a device: exit 0"; fi
  grep -q "character device" "$TMP/stderr" || { fail "-o onto a device: no message"; cat "$TMP/stderr"; }
  [ -c "$TMP/null" ] || fail "-o onto a device: the device node was replaced"
fi

# Voxels smaller than an OpenVDB transform takes (its determinant must exceed 3e-15):
# our message, not OpenVDB's "ArithmeticError: Non-zero scale values required".
if "$BIN" "$SCENE" -o "$TMP/tiny.vdb" --bounds 0,0,0,1e-4,1e-4,1e-4 --res 8 -q 2>"$TMP/stderr"; then
  fail "tiny voxels: exit 0"
fi
grep -q "is below 1.5e-05, the smallest an OpenVDB transform takes" "$TMP/stderr" ||
  { fail "tiny voxels: message"; cat "$TMP/stderr"; }
grep -q "ArithmeticError" "$TMP/stderr" && fail "tiny voxels: OpenVDB's error leaks"
[ -e "$TMP/tiny.vdb" ] && fail "tiny voxels: output written"
"$BIN" "$SCENE" -o "$TMP/small.vdb" --bounds 0,0,0,2e-4,2e-4,2e-4 --res 8 -q 2>"$TMP/stderr" ||
  { fail "voxel size 2.5e-5: refused"; cat "$TMP/stderr"; }

# Far from the world origin the fields are evaluated in a local frame (reported); the
# grid matches the same object at the origin (tests/stability/test_far_from_origin.cpp
# checks the values).
printf 'object b { opacity = length(p - vec3(100000, 0, 0)) <= 0.01 ? 0.3 : 0 }\nscene = b\nrender { sampling_distance = 0.001 bounds = (99999.985, -0.015, -0.015, 100000.015, 0.015, 0.015) }\n' >"$TMP/far.cvg"
if "$BIN" "$TMP/far.cvg" -o "$TMP/far.vdb" --voxel-size 0.0005 2>"$TMP/stderr"; then
  grep -q "local frame" "$TMP/stderr" || fail "far object: local frame not reported"
else
  fail "far object: voxelize failed"; cat "$TMP/stderr"
fi
"$BIN" "$SCENE" -o "$TMP/near.vdb" --res 16 2>"$TMP/stderr" || fail "near run failed"
grep -q "local frame" "$TMP/stderr" && fail "object at the origin: a local frame reported"

# --tolerance: the voxel size chosen for an RMS reconstruction error.
printf 'object b {\n  opacity = 0.6 * exp(-3 * (x*x + y*y + z*z))\n  red = 0.5 + 0.5 * sin(4 * x)\n}\nscene = b\nrender { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }\n' >"$TMP/blob.cvg"
if "$BIN" "$TMP/blob.cvg" -o "$TMP/tol.vdb" --tolerance 0.0005 2>"$TMP/stderr"; then
  grep -q "tolerance: 0.0005 .* met at resolution" "$TMP/stderr" || { fail "--tolerance: no summary"; cat "$TMP/stderr"; }
  grep -q "^  opacity rms .*, p99 .*, max " "$TMP/stderr" || fail "--tolerance: no achieved error"
  grep -q "^tolerance: resolution 64 " "$TMP/stderr" || fail "--tolerance: no progress lines"
  [ -s "$TMP/tol.vdb" ] || fail "--tolerance: no output"
  if command -v vdb_print >/dev/null; then
    vdb_print -m "$TMP/tol.vdb" >"$TMP/print" 2>&1
    grep -q "fieldvol_tolerance: 0.0005" "$TMP/print" || { fail "--tolerance: not in the metadata"; cat "$TMP/print"; }
    grep -q "fieldvol_achieved_error:" "$TMP/print" || fail "--tolerance: achieved error not in the metadata"
  fi
else
  fail "--tolerance run failed"; cat "$TMP/stderr"
fi
"$BIN" "$TMP/blob.cvg" -o "$TMP/tolq.vdb" --tolerance 0.001 -q 2>"$TMP/stderr" || fail "--tolerance -q failed"
[ -s "$TMP/stderr" ] && { fail "--tolerance -q printed something"; cat "$TMP/stderr"; }
# A jump in opacity converges slowly: stopped by --max-res, the finest grid is written
# with a warning (even with -q), exit 0.
printf 'object b { opacity = x*x + y*y + z*z <= 0.5 ? 0.5 : 0 }\nscene = b\nrender { sampling_distance = 0.01  bounds = (-1, -1, -1, 1, 1, 1) }\n' >"$TMP/ball.cvg"
"$BIN" "$TMP/ball.cvg" -o "$TMP/cap.vdb" --tolerance 0.05 --max-res 48 -q 2>"$TMP/stderr" || fail "--tolerance cap: exit non-zero"
grep -q "warning: --tolerance 0.05 not met: --max-res 48 reached" "$TMP/stderr" || { fail "--tolerance cap: no warning"; cat "$TMP/stderr"; }
[ -s "$TMP/cap.vdb" ] || fail "--tolerance cap: no output"
# Bad tolerances: named, non-zero exit, no file.
for t in 0 -0.01 nan inf -inf; do
  expect_error "--tolerance $t" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --tolerance "$t"
  grep -q -- "--tolerance must be a finite number > 0" "$TMP/stderr" || { fail "--tolerance $t: message"; cat "$TMP/stderr"; }
done
expect_error "--tolerance 1e-9" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --tolerance 1e-9
grep -q -- "--tolerance 1e-09 is below 1e-06" "$TMP/stderr" || { fail "--tolerance 1e-9: message"; cat "$TMP/stderr"; }
expect_error "--tolerance abc" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --tolerance abc
grep -q "'abc' is not a number" "$TMP/stderr" || fail "--tolerance abc: message"
# Out of reach for the scene: the estimate named, refused before writing.
expect_error "--tolerance out of reach" "$TMP/badt.vdb" "$TMP/ball.cvg" -o "$TMP/badt.vdb" --tolerance 0.0001 --max-res 64
grep -q "out of reach.*would need a resolution of about" "$TMP/stderr" || { fail "--tolerance out of reach: message"; cat "$TMP/stderr"; }
expect_error "--tolerance with --res" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --tolerance 0.01 --res 32
grep -q "cannot be combined with --res" "$TMP/stderr" || fail "--tolerance --res: message"
expect_error "--tolerance with --voxel-size" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --tolerance 0.01 --voxel-size 0.1
grep -q "cannot be combined with --voxel-size" "$TMP/stderr" || fail "--tolerance --voxel-size: message"
expect_error "--max-res without --tolerance" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --max-res 64
expect_error "--tolerance --max-res 0" "$TMP/badt.vdb" "$TMP/blob.cvg" -o "$TMP/badt.vdb" --tolerance 0.01 --max-res 0
grep -q -- "--max-res must be a positive" "$TMP/stderr" || fail "--max-res 0: message"
expect_error "--tolerance unwritable" "$TMP/nodir/t.vdb" "$TMP/blob.cvg" -o "$TMP/nodir/t.vdb" --tolerance 0.01

# Scenes a generator writes (issue 15): under a timeout, with peak memory measured. Deep
# nesting is refused at its place with exit 1 and no output (the bound is smaller in a
# sanitizer build, so its number and column are not fixed here); a long sum of blobs and a
# union of many objects voxelise (5000 each: 20000 take 30 s here, issue 18).
{ printf 'object a { opacity = '; printf '(%.0s' $(seq 20000); printf 'x'; printf ')%.0s' $(seq 20000); printf ' }\n'; } > "$TMP/deep.cvg"
if peak_kb timeout 60 "$BIN" "$TMP/deep.cvg" -o "$TMP/deep.vdb" --res 16 >"$TMP/stdout" 2>"$TMP/stderr"; then fail "20000 nested parentheses: exit 0"; fi
grep -q "deep.cvg:1:[0-9]*: error: expression nested deeper than [0-9]* levels" "$TMP/stderr" || { fail "deep nesting: message"; head -c 400 "$TMP/stderr"; }
[ -e "$TMP/deep.vdb" ] && fail "deep nesting: output written"
[ "$(wc -c < "$TMP/stderr")" -lt 1000 ] || fail "deep nesting: the message quotes the whole line"
[ "${PEAK:-0}" -lt 400000 ] || fail "deep nesting: peak memory ${PEAK} KB"
printf 'include "/dev/zero"\nobject a { opacity = 1 }\n' > "$TMP/zero.cvg"
if peak_kb timeout 20 "$BIN" "$TMP/zero.cvg" -o "$TMP/zero.vdb" --res 16 >"$TMP/stdout" 2>"$TMP/stderr"; then fail "include /dev/zero: exit 0"; fi
grep -q "zero.cvg:1:9: error: cannot read included file '/dev/zero': it is not a regular file" "$TMP/stderr" || { fail "include /dev/zero: message"; cat "$TMP/stderr"; }
[ "${PEAK:-0}" -lt 200000 ] || fail "include /dev/zero: peak memory ${PEAK} KB"
{
  echo 'fn C(r) = r < 1 ? (-4*r^6 + 17*r^4 - 22*r^2 + 9) / 9 : 0'
  printf 'object blobs { opacity = clamp(0'
  for i in $(seq 0 4999); do printf ' + C(length(p - vec3(%d.5e-4, %d.1e-4, 0.%d)) / 0.05)' $((i % 1000)) $((i % 777)) $((i % 9)); done
  echo ' - 0.3, 0, 1) }'
  for i in $(seq 0 4999); do echo "object o$i { opacity = length(p - vec3(0.$((i % 97)), -0.$((i % 89)), 0.$((i % 83)))) < 0.02 ? 1 : 0 }"; done
} > "$TMP/many.cvg"
if ! peak_kb timeout 240 "$BIN" "$TMP/many.cvg" -o "$TMP/many.vdb" --res 16 -q 2>"$TMP/stderr"; then
  fail "5000 summed blobs and 5000 unioned objects: voxelize failed"; head -c 400 "$TMP/stderr"
fi
[ -s "$TMP/many.vdb" ] || fail "many objects: no output"

# Killed while writing (issue 15): SIGINT, TERM, HUP and QUIT remove the temporary grid
# file and the process dies of the signal. A field with no two equal voxels at 320^3
# (130 MB of leaves, zip-compressed as written) keeps the temporary file long enough to
# be seen. Job control on, so that the background job does not start with SIGINT and
# SIGQUIT ignored.
printf 'object o { opacity = 0.5 + 0.4 * sin(37 * x) * sin(41 * y) * sin(43 * z) }\nrender { sampling_distance = 0.05 bounds = (-1,-1,-1,1,1,1) }\n' > "$TMP/busy.cvg"
mkdir -p "$TMP/sig"
for sig in INT TERM HUP QUIT; do
  (
    set -m
    "$BIN" "$TMP/busy.cvg" -o "$TMP/sig/busy.vdb" --res 320 --quiet 2>/dev/null &
    pid=$!
    seen=0
    for _ in $(seq 12000); do  # up to two minutes (a sanitizer build voxelises slowly)
      if ls -a "$TMP/sig" | grep -q '\.tmp'; then seen=1; break; fi
      if ! kill -0 "$pid" 2>/dev/null; then break; fi
      sleep 0.01
    done
    kill -s "$sig" "$pid" 2>/dev/null
    wait "$pid"
    rc=$?
    [ "$seen" = 1 ] || echo "FAIL: SIG$sig: the temporary grid file never appeared"
    [ "$rc" -eq $((128 + $(kill -l "$sig"))) ] || echo "FAIL: SIG$sig: exit status $rc"
  ) >"$TMP/sigout" 2>&1
  if grep -q FAIL "$TMP/sigout"; then fail "$(grep FAIL "$TMP/sigout")"; fi
  if ls -a "$TMP/sig" | grep -q '\.tmp'; then fail "SIG$sig: the temporary grid file was left"; fi
  [ -e "$TMP/sig/busy.vdb" ] && fail "SIG$sig: an output file was written"
  rm -f "$TMP/sig/"* "$TMP/sig/".*.tmp* 2>/dev/null
done

# --store-fields: the field's own values as a grid of its name, marked; errors for a field
# the scene does not declare and a name another grid has (parts: bricks.sh).
"$BIN" "$SCENE" -o "$TMP/sf.vdb" --res 32 --store-fields F -q || fail "--store-fields failed"
"$1/vdbtools" info "$TMP/sf.vdb" >"$TMP/info" 2>&1 || fail "--store-fields: vdbtools info failed"
grep -qE "^  F +float" "$TMP/info" || { fail "--store-fields: no grid F"; cat "$TMP/info"; }
grep -q "fieldvol_stored_field" "$TMP/info" || fail "--store-fields: no fieldvol_stored_field metadata"
expect_error "--store-fields unknown" "$TMP/sfu.vdb" "$SCENE" -o "$TMP/sfu.vdb" --store-fields Q2
grep -q "unknown field 'Q2' in --store-fields.*its fields: B, F, F1" "$TMP/stderr" || { fail "--store-fields unknown: message"; cat "$TMP/stderr"; }
expect_error "--store-fields clash" "$TMP/sfc.vdb" "$SCENE" -o "$TMP/sfc.vdb" --store-fields F,F
grep -q "a grid of that name is written already" "$TMP/stderr" || { fail "--store-fields clash: message"; cat "$TMP/stderr"; }

# A slow parse is named before the progress bar (100 000 blobs: 4 s of silence otherwise).
# The delay set to 0 makes every step slow; at the default (1 s) fig1a's parse prints
# nothing; -q silences it.
FIELDVOL_SLOW_STEP_AFTER=0 "$BIN" "$SCENE" -o "$TMP/slow.vdb" --res 16 2>"$TMP/stderr" || fail "slow-step notice: voxelize failed"
grep -qE "^voxelize: parsing .*fig1a.cvg \.\.\. [0-9]+\.[0-9] s$" "$TMP/stderr" || { fail "slow-step notice: no parsing line"; cat "$TMP/stderr"; }
"$BIN" "$SCENE" -o "$TMP/slow.vdb" --res 16 2>"$TMP/stderr" || fail "quick parse: voxelize failed"
grep -q "parsing" "$TMP/stderr" && fail "a quick parse printed a slow-step line"
FIELDVOL_SLOW_STEP_AFTER=0 "$BIN" "$SCENE" -o "$TMP/slow.vdb" --res 16 -q 2>"$TMP/stderr" || fail "slow-step -q: voxelize failed"
[ -s "$TMP/stderr" ] && { fail "slow-step notice printed under -q"; cat "$TMP/stderr"; }

if [ "$fails" -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "all voxelize CLI checks passed"
