#!/usr/bin/env bash
# End-to-end checks of the vdbtools CLI: bash vdbtools.sh BIN_DIR SOURCE_DIR
# (exit 77: skipped; the vdbtools binary is missing).
set -u
BIN="$1/vdbtools"
RENDER="$1/render"
VOXELIZE="$1/voxelize"
SRC="$2"
SCENE="$SRC/data/scenes/fig1a.cvg"
DATA="$SRC/../shared/data/vdb"
[ -x "$BIN" ] || { echo "SKIP: $BIN not built"; exit 77; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# run NAME EXPECTED_STATUS ARGS...: the exit status (nz: any failure status, as for
# CLI11's parse errors), and "vdbtools: error:" on failures
run() {
  local name="$1" want="$2"; shift 2
  "$BIN" "$@" >"$TMP/stdout" 2>"$TMP/stderr"
  local got=$?
  if [ "$want" = nz ]; then
    if [ "$got" -eq 0 ]; then fail "$name: exit status 0"; fi
  elif [ "$got" -ne "$want" ]; then
    fail "$name: exit status $got, expected $want"; cat "$TMP/stderr"
  fi
  if [ "$got" -ge 128 ]; then fail "$name: crashed (status $got)"; fi
  if [ "$want" != 0 ] && [ "$want" != 3 ] && ! grep -q "^vdbtools: error: " "$TMP/stderr"; then
    fail "$name: no 'vdbtools: error:' message"; cat "$TMP/stderr"
  fi
}

# --help, for the tool and each implemented command
run "--help" 0 --help
grep -q "info" "$TMP/stdout" || fail "--help does not list info"
for c in info compare diff bench convert; do
  run "$c --help" 0 "$c" --help
  grep -q -- "--" "$TMP/stdout" || fail "$c --help prints no options"
done
grep -q -- "--tolerance" <("$BIN" diff --help) || fail "diff --help lacks --tolerance"
grep -q -- "--out" <("$BIN" bench --help) || fail "bench --help lacks --out"
for o in --half --float --compression --no-active-mask --grid; do
  grep -q -- "$o" <("$BIN" convert --help) || fail "convert --help lacks $o"
done

# info on the shared third-party files
if [ -d "$DATA" ]; then
  for f in "$DATA"/*.vdb; do
    run "info $(basename "$f")" 0 info "$f"
    grep -q "grid(s)" "$TMP/stdout" || fail "info $(basename "$f"): no grid count"
    run "info --json $(basename "$f")" 0 info --json "$f"
    if command -v python3 >/dev/null; then
      python3 -m json.tool "$TMP/stdout" >/dev/null || fail "info --json $(basename "$f"): invalid JSON"
    fi
  done
  if [ -f "$DATA/arnoldusd_pointgrid.vdb" ]; then
    run "info points" 0 info "$DATA/arnoldusd_pointgrid.vdb"
    grep -q "points grid" "$TMP/stdout" || fail "info does not flag the points grid"
    # Points only: nothing diff can compare.
    run "diff points-only" 1 diff "$DATA/arnoldusd_pointgrid.vdb" "$DATA/arnoldusd_pointgrid.vdb"
    grep -q "no float or vec3s grids" "$TMP/stderr" || fail "diff points-only: unclear message"
  fi
  if [ -f "$DATA/openusd_smoke_000001.vdb" ] && [ -f "$DATA/openusd_smoke_000002.vdb" ]; then
    run "diff smoke frames" 0 diff "$DATA/openusd_smoke_000001.vdb" "$DATA/openusd_smoke_000002.vdb"
    grep -q "^density " "$TMP/stdout" || fail "diff smoke: no density row"
    grep -q "only in A" "$TMP/stdout" || fail "diff smoke: grids only in A not reported"
    run "diff smoke frames, tolerance" 3 diff "$DATA/openusd_smoke_000001.vdb" "$DATA/openusd_smoke_000002.vdb" --grid density --tolerance 1e-3
  fi
else
  echo "skipped: ../shared/data not present (third-party file checks)"
fi

# diff of our own grids: identical, different resolution (resampled), tolerance
A="$TMP/a.vdb"; B="$TMP/b.vdb"
if "$VOXELIZE" "$SCENE" -o "$A" --res 40 --quiet && "$VOXELIZE" "$SCENE" -o "$B" --res 56 --quiet; then
  run "diff identical" 0 diff "$A" "$A" --tolerance 0
  grep -q "^density " "$TMP/stdout" || fail "diff: no density row"
  grep -q "^color " "$TMP/stdout" || fail "diff: no color (vec3s) row"
  run "diff resampled, no tolerance" 0 diff "$A" "$B"
  grep -q "resampled" "$TMP/stdout" || fail "diff: resampling not reported"
  run "diff resampled, tight tolerance" 3 diff "$A" "$B" --tolerance 1e-6
  grep -q "exceed the tolerance" "$TMP/stderr" || fail "diff: no tolerance message"
  run "diff resampled, loose tolerance" 0 diff "$A" "$B" --tolerance 1e9
  run "diff --grid density" 0 diff "$A" "$B" --grid density
  [ "$(grep -c "resampled" "$TMP/stdout")" -eq 1 ] || fail "diff --grid: not one row"
  run "diff --grid missing" 1 diff "$A" "$B" --grid nope
  grep -q "no grid 'nope' in" "$TMP/stderr" || fail "diff --grid nope: unclear message"
  # bad input
  run "diff missing file" 1 diff "$A" "$TMP/missing.vdb"
  grep -q "missing.vdb" "$TMP/stderr" || fail "diff missing: file not named"
  head -c 2000 "$A" >"$TMP/trunc.vdb"
  run "diff truncated" 1 diff "$TMP/trunc.vdb" "$A"
  grep -q "truncated\|not a valid" "$TMP/stderr" || fail "diff truncated: unclear message"
  run "info truncated" 1 info "$TMP/trunc.vdb"
  run "info missing" 1 info "$TMP/missing.vdb"
  echo "not a vdb" >"$TMP/junk.vdb"
  run "info junk" 1 info "$TMP/junk.vdb"
  run "diff bad tolerance" nz diff "$A" "$A" --tolerance abc
  grep -q "^vdbtools: error: " "$TMP/stderr" || fail "bad option: no vdbtools: error: message"
  run "diff no arguments" nz diff
else
  fail "voxelize failed; diff checks not run"
fi

# convert: precision, compression, grid selection, metadata, atomic output, bad input
# (no temporary files may be left in $TMP/conv by any of these)
C="$TMP/conv"; mkdir -p "$C"
if [ -s "$A" ]; then
  H="$C/half.vdb"; F="$C/float.vdb"
  run "convert --half" 0 convert "$A" "$H" --half
  grep -q "(half)" "$TMP/stderr" || fail "convert --half: summary does not say half"
  run "convert --float" 0 convert "$H" "$F" --float --quiet
  [ -s "$TMP/stderr" ] && fail "convert --quiet printed something"
  # The round trip float -> half -> float is within half precision: per grid, the max
  # |error| is at most 2^-11 of the largest |value| (vector length for color) plus the
  # absolute spacing of half subnormals (2^-24). Bound from `info`, errors from `diff`.
  "$BIN" info "$A" >"$TMP/info_a" 2>&1
  awk '/^  [^ ]/ {g = $1} /value range/ {gsub(/[\[\],]/, " "); hi = ($3 < 0 ? -$3 : $3); lo = ($4 < 0 ? -$4 : $4); m = (hi > lo ? hi : lo); print g, m * 2^-11 + 2^-24}' \
    "$TMP/info_a" >"$TMP/bounds"
  [ "$(wc -l <"$TMP/bounds")" -eq 3 ] || { fail "convert: expected 3 grids with value ranges"; cat "$TMP/info_a"; }
  tol=$(awk 'BEGIN {m = 0} {if ($2 > m) m = $2} END {printf "%.9g", m}' "$TMP/bounds")
  run "convert round trip within half precision (diff --tolerance)" 0 diff "$A" "$F" --tolerance "$tol"
  grep -q "resampled" "$TMP/stdout" && fail "convert: the transform changed (diff resampled)"
  awk 'NR == FNR {b[$1] = $2; next} ($1 in b) {n++; if ($4 > b[$1] * 1.000001) {print "FAIL: convert round trip: grid " $1 " max error " $4 " over the half-precision bound " b[$1]; bad++}}
       END {if (n != 3) {print "FAIL: convert round trip: " n " grids compared, expected 3"; bad++} exit bad > 0}' \
    "$TMP/bounds" "$TMP/stdout" || fails=$((fails + 1))
  # ... and half really rounded something (density values are in the hundreds).
  "$BIN" diff "$A" "$H" >"$TMP/diff_ah" 2>&1
  awk '$1 == "density" && $4 > 0 {ok = 1} END {exit !ok}' "$TMP/diff_ah" || fail "convert --half: density not rounded"
  # Converting the float file again changes nothing.
  run "convert float -> float is lossless" 0 convert "$F" "$C/again.vdb" --quiet
  run "convert float -> float, diff" 0 diff "$F" "$C/again.vdb" --tolerance 0
  awk '/^(color|density|geometry) / && $4 != 0 {bad = 1} END {exit bad}' "$TMP/stdout" || fail "convert without --half/--float is not lossless"
  # Size: --half shrinks the file; with no compression at all, to about half (measured
  # 0.52: the values dominate; with compression the topology, which half does not
  # touch, is most of these small files: measured 0.96).
  [ "$(stat -c %s "$H")" -lt "$(stat -c %s "$A")" ] || fail "convert --half: file did not shrink ($(stat -c %s "$A") -> $(stat -c %s "$H"))"
  run "convert raw" 0 convert "$A" "$C/raw.vdb" --compression none --no-active-mask --float --quiet
  run "convert raw half" 0 convert "$A" "$C/rawh.vdb" --compression none --no-active-mask --half --quiet
  raw=$(stat -c %s "$C/raw.vdb"); rawh=$(stat -c %s "$C/rawh.vdb")
  [ $((rawh * 10)) -lt $((raw * 6)) ] || fail "convert --half, uncompressed: $raw -> $rawh bytes, expected under 60%"
  # Compression: each codec round-trips exactly; zip is smaller than none.
  for codec in none zip blosc; do
    run "convert --compression $codec" 0 convert "$A" "$C/$codec.vdb" --compression "$codec" --quiet
    run "convert --compression $codec, diff" 0 diff "$A" "$C/$codec.vdb" --tolerance 0
    awk '/^(color|density|geometry) / && $4 != 0 {bad = 1} END {exit bad}' "$TMP/stdout" || fail "convert --compression $codec changed values"
  done
  [ "$(stat -c %s "$C/zip.vdb")" -lt "$(stat -c %s "$C/none.vdb")" ] || fail "convert: zip not smaller than none"
  run "convert --compression lz4" nz convert "$A" "$C/lz4.vdb" --compression lz4
  [ -e "$C/lz4.vdb" ] && fail "convert bad codec: output written"
  run "convert --half --float" nz convert "$A" "$C/hf.vdb" --half --float
  [ -e "$C/hf.vdb" ] && fail "convert --half --float: output written"
  # Metadata (file and grid), classes, voxel sizes, topology kept (info --json), apart
  # from OpenVDB's own bookkeeping (file_* statistics, is_saved_as_half_float).
  if command -v python3 >/dev/null; then
    for f in "$H" "$F"; do
      "$BIN" info --json "$A" >"$TMP/ja.json"; "$BIN" info --json "$f" >"$TMP/jb.json"
      python3 - "$TMP/ja.json" "$TMP/jb.json" <<'PY' || fail "convert $(basename "$f"): metadata or grids not kept"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
def strip(m):
    return {k: v for k, v in m.items() if not k.startswith("file_") and k != "is_saved_as_half_float"}
ok = a["metadata"] == b["metadata"] and len(a["metadata"]) > 0
if not ok: print("file metadata differs:", a["metadata"], b["metadata"])
if [g["name"] for g in a["grids"]] != [g["name"] for g in b["grids"]]:
    print("grids differ"); ok = False
for ga, gb in zip(a["grids"], b["grids"]):
    for k in ("type", "class", "voxel_size", "active_voxels", "active_tiles", "index_bbox"):
        if ga.get(k) != gb.get(k): print(ga["name"], k, ga.get(k), gb.get(k)); ok = False
    if strip(ga["metadata"]) != strip(gb["metadata"]) or len(strip(ga["metadata"])) < 10:
        print(ga["name"], "metadata", strip(ga["metadata"]), strip(gb["metadata"])); ok = False
sys.exit(0 if ok else 1)
PY
    done
    grep -q '"is_saved_as_half_float": "true"' <("$BIN" info --json "$H") || fail "convert --half: grids not flagged half"
    grep -q '"is_saved_as_half_float": "true"' <("$BIN" info --json "$F") && fail "convert --float: a grid still flagged half"
  else
    echo "note: python3 not installed; convert metadata check skipped"
  fi
  # Grid selection: one --grid, repeated --grid, several names, comma-separated.
  grids_of() { "$BIN" info --json "$1" | grep -o '{"name": "[^"]*"' | sed 's/{"name": //; s/"//g' | tr '\n' ' '; }
  run "convert --grid density" 0 convert "$A" "$C/g1.vdb" --grid density --quiet
  [ "$(grids_of "$C/g1.vdb")" = "density " ] || fail "convert --grid density: grids $(grids_of "$C/g1.vdb")"
  run "convert --grid x --grid y" 0 convert "$A" "$C/g2.vdb" --grid geometry --grid density --quiet
  [ "$(grids_of "$C/g2.vdb")" = "density geometry " ] || fail "convert --grid x --grid y: grids $(grids_of "$C/g2.vdb")"
  run "convert --grid x y" 0 convert "$A" "$C/g3.vdb" --grid color density --quiet
  [ "$(grids_of "$C/g3.vdb")" = "color density " ] || fail "convert --grid x y: grids $(grids_of "$C/g3.vdb")"
  run "convert --grid x,y" 0 convert "$A" "$C/g4.vdb" --grid color,geometry --quiet
  [ "$(grids_of "$C/g4.vdb")" = "color geometry " ] || fail "convert --grid x,y: grids $(grids_of "$C/g4.vdb")"
  run "convert --grid, diff" 0 diff "$A" "$C/g1.vdb" --grid density --tolerance 0
  run "convert missing grid" 1 convert "$A" "$C/gm.vdb" --grid density --grid nosuch
  grep -q "no grid named 'nosuch'" "$TMP/stderr" || fail "convert missing grid: the name is not given"
  for g in color density geometry; do
    grep -q "'$g'" "$TMP/stderr" || fail "convert missing grid: '$g' not in the list of grids"
  done
  [ -e "$C/gm.vdb" ] && fail "convert missing grid: output written"
  # The output as -o OUT (as every tool takes it), as OUT, or both when they agree;
  # both different, or none, is an error that writes nothing.
  run "convert -o" 0 convert "$A" -o "$C/o.vdb" --quiet
  run "convert -o, diff" 0 diff "$A" "$C/o.vdb" --tolerance 0
  run "convert --output" 0 convert --half "$A" --output "$C/o-half.vdb" --quiet
  run "convert --output, diff against OUT" 0 diff "$H" "$C/o-half.vdb" --tolerance 0
  run "convert OUT and the same -o" 0 convert "$A" "$C/o2.vdb" -o "$C/o2.vdb" --quiet
  [ -s "$C/o2.vdb" ] || fail "convert OUT and the same -o: no output"
  run "convert OUT and a different -o" nz convert "$A" "$C/o3.vdb" -o "$C/o4.vdb"
  grep -q "differ" "$TMP/stderr" || { fail "convert OUT and -o differ: unclear message"; cat "$TMP/stderr"; }
  [ -e "$C/o3.vdb" ] || [ -e "$C/o4.vdb" ] && fail "convert OUT and a different -o: output written"
  run "convert without an output" nz convert "$A"
  grep -q -- "-o" "$TMP/stderr" || { fail "convert without an output: -o not suggested"; cat "$TMP/stderr"; }
  grep -q -- "-o,--output" <("$BIN" convert --help) || fail "convert --help lacks -o,--output"
  # In place (IN = OUT).
  cp "$A" "$C/inplace.vdb"
  run "convert in place" 0 convert "$C/inplace.vdb" "$C/inplace.vdb" --half --quiet
  run "convert in place, diff" 0 diff "$A" "$C/inplace.vdb" --tolerance "$tol"
  # Unwritable output: missing directory, a directory; nothing left behind.
  run "convert into a missing directory" 1 convert "$A" "$C/nodir/x.vdb"
  grep -q "nodir/x.vdb" "$TMP/stderr" || fail "convert unwritable: output not named"
  [ -e "$C/nodir" ] && fail "convert unwritable: created something"
  mkdir -p "$C/adir"
  run "convert onto a directory" 1 convert "$A" "$C/adir"
  grep -q "directory" "$TMP/stderr" || fail "convert onto a directory: unclear message"
  # A write that fails half-way (file size limit below the output's size, above the
  # input's, which OpenVDB may copy while reading): error, no partial file, and an
  # existing output is left exactly as it was.
  cp "$H" "$C/existing.vdb"
  ( ulimit -f 2048; "$BIN" convert "$A" "$C/big.vdb" --compression none --no-active-mask ) >"$TMP/stdout" 2>"$TMP/stderr"
  st=$?
  [ "$st" -eq 1 ] || { fail "convert over the file size limit: exit status $st, expected 1"; cat "$TMP/stderr"; }
  grep -q "^vdbtools: error: cannot write '$C/big.vdb'" "$TMP/stderr" || { fail "convert over the size limit: unclear message"; cat "$TMP/stderr"; }
  [ -e "$C/big.vdb" ] && fail "convert over the size limit: partial output left"
  ( ulimit -f 2048; "$BIN" convert "$A" "$C/existing.vdb" --compression none --no-active-mask ) >/dev/null 2>&1 \
    && fail "convert over the size limit onto an existing file: exit status 0"
  cmp -s "$H" "$C/existing.vdb" || fail "convert failure modified the existing output"
  # Corrupt or missing input: error naming the file, no output.
  head -c 2000 "$A" >"$C/trunc.vdb"
  head -c $(( $(stat -c %s "$A") - 1 )) "$A" >"$C/short.vdb"
  echo "not a vdb" >"$C/junk.vdb"
  : >"$C/empty.vdb"
  for bad in trunc short junk empty missing; do
    run "convert $bad input" 1 convert "$C/$bad.vdb" "$C/out-$bad.vdb"
    grep -q "$bad.vdb" "$TMP/stderr" || fail "convert $bad input: file not named"
    [ -e "$C/out-$bad.vdb" ] && fail "convert $bad input: output written"
  done
  grep -q "truncated" < <("$BIN" convert "$C/short.vdb" "$C/o.vdb" 2>&1) || fail "convert short input: not called truncated"
  if ls -a "$C" | grep -q '\.tmp\.'; then fail "convert: temporary files left"; ls -a "$C"; fi
  # Third-party files (points, int32 grids): convert keeps every grid.
  if [ -d "$DATA" ]; then
    for f in "$DATA"/*.vdb; do
      run "convert --half $(basename "$f")" 0 convert "$f" "$C/tp.vdb" --half --quiet
      n1=$("$BIN" info "$f" | head -1 | grep -o '[0-9]* grid(s)')
      n2=$("$BIN" info "$C/tp.vdb" | head -1 | grep -o '[0-9]* grid(s)')
      [ -n "$n1" ] && [ "$n1" = "$n2" ] || fail "convert $(basename "$f"): grid count $n1 -> $n2"
    done
  else
    echo "skipped: ../shared/data not present (convert of third-party files)"
  fi
else
  fail "voxelize failed; convert checks not run"
fi

# compare: images from the render tool
IA="$TMP/a.png"; IB="$TMP/b.png"
if "$RENDER" "$SCENE" -o "$IA" --res 32x32 --quiet && "$RENDER" "$SCENE" -o "$IB" --res 32x32 --step 0.04 --quiet; then
  run "compare identical" 0 compare "$IA" "$IA" --tolerance 0
  grep -q "rmse 0 " "$TMP/stdout" || fail "compare identical: rmse not 0"
  run "compare different" 0 compare "$IA" "$IB"
  run "compare over tolerance" 3 compare "$IA" "$IB" --tolerance 1e-9
  run "compare within tolerance" 0 compare "$IA" "$IB" --tolerance 10 --diff "$TMP/d.png"
  [ -s "$TMP/d.png" ] || fail "compare --diff: no image"
  run "compare missing" 1 compare "$IA" "$TMP/missing.png"
  cp "$IB" "$TMP/b.keep"
  run "compare --diff onto an input" 1 compare "$IA" "$IB" --diff "$IB"
  grep -q "is the input" "$TMP/stderr" || fail "compare --diff onto an input: no message"
  cmp -s "$IB" "$TMP/b.keep" || fail "compare --diff onto an input: the image was changed"
  head -c 100 "$IA" >"$TMP/trunc.png"
  run "compare truncated" 1 compare "$IA" "$TMP/trunc.png"
  [ -f "$A" ] && run "compare a vdb" 1 compare "$IA" "$A"
  "$RENDER" "$SCENE" -o "$TMP/c.png" --res 16x16 --quiet && run "compare sizes differ" 1 compare "$IA" "$TMP/c.png"
else
  fail "render failed; compare checks not run"
fi

# bench on fig1a with small settings
OUT="$TMP/bench"
run "bench" 0 bench "$SCENE" --out "$OUT" --res 24x24 --spp 1 --reference-spp 2 --resolutions 16,24 --steps 1,2
for f in report.csv report.md; do [ -s "$OUT/$f" ] || fail "bench: no $f"; done
grep -q "^path,resolution,step_factor" "$OUT/report.csv" || fail "bench: csv header"
# per path: an adaptive row (step factor 0) and one per --steps value
[ "$(grep -c '^indirect,' "$OUT/report.csv")" -eq 6 ] || fail "bench: expected 6 indirect rows"
[ "$(grep -c '^direct,' "$OUT/report.csv")" -eq 3 ] || fail "bench: expected 3 direct rows"
[ "$(grep -c '^direct,,0,' "$OUT/report.csv")" -eq 1 ] || fail "bench: expected one adaptive direct row"
grep -q "| direct | - | adaptive |" "$OUT/report.md" || fail "bench: no adaptive row in report.md"
grep -q "| path | resolution | step | voxelise s | render s | RMSE | PSNR | memory |" "$OUT/report.md" || fail "bench: md table header"
if command -v gnuplot >/dev/null; then
  [ -s "$OUT/error-vs-time.png" ] || fail "bench: no error-vs-time.png although gnuplot is installed"
  head -c 8 "$OUT/error-vs-time.png" | grep -q "PNG" || fail "bench: error-vs-time.png is not a PNG"
else
  grep -q "gnuplot is not installed" "$TMP/stderr" || fail "bench: does not say gnuplot is missing"
  echo "note: gnuplot not installed; png check skipped"
fi
if ls -a "$OUT" | grep -q '\.tmp\.\|\.bench-'; then fail "bench: temporary files left"; ls -a "$OUT"; fi
run "bench missing scene" 1 bench "$TMP/missing.cvg" --out "$TMP/b2"
[ -e "$TMP/b2" ] && fail "bench missing scene: created the output directory"
run "bench bad --set" 1 bench "$SCENE" --out "$TMP/b3" --set nosuch=1
run "bench bad --res" 1 bench "$SCENE" --out "$TMP/b4" --res 0x5
run "bench out is a file" 1 bench "$SCENE" --out "$IA" --res 8x8 --resolutions 8 --steps 1

# Repeated grid names (vdb_tool and Houdini write them): labels NAME#K in info, diff and
# messages; selectors NAME#K and #K in --grid (fileio/grid_select.h).
if command -v vdb_tool >/dev/null; then
  D="$TMP/dup" && mkdir -p "$D"
  vdb_tool -sphere r=1 dim=32 name=density -sphere r=1.5 dim=32 name=density -write "$D/dup.vdb" \
    >/dev/null 2>&1 || fail "vdb_tool could not write the two-density file"
  run "info dup" 0 info "$D/dup.vdb"
  grep -q "^  density  float" "$TMP/stdout" || fail "info dup: the first grid is not 'density'"
  grep -q "^  density#1  float" "$TMP/stdout" || fail "info dup: the second grid is not labelled density#1"
  grep -q "file format 224, written by OpenVDB 10" "$TMP/stdout" || fail "info: no file format / library version"
  grep -q "transform UniformScaleMap: world = A index + t, A = \[0.0769231 0 0; 0 0.0769231 0; 0 0 0.0769231\], t = (0, 0, 0)" "$TMP/stdout" ||
    fail "info dup: the second grid's transform is not shown"
  grep -q "world bounds \[-1.19231, -1.19231, -1.19231\] - \[1.19231, 1.19231, 1.19231\]" "$TMP/stdout" ||
    fail "info dup: the second grid's world bounds (31 voxels of 1.5/19.5 around 0)"
  run "info --json dup" 0 info --json "$D/dup.vdb"
  python3 - "$TMP/stdout" <<'PY' || fail "info --json dup: selectors, versions or transform"
import json, sys
j = json.load(open(sys.argv[1]))
assert j["file_version"] == 224 and j["library_version"].startswith("10."), j
g = j["grids"]
assert [x["selector"] for x in g] == ["density", "density#1"] and g[1]["name"] == "density", g
m = g[1]["transform"]["index_to_world"]
assert abs(m[0][0] - 1.5 / 19.5) < 1e-6 and m[3][:3] == [0, 0, 0] and m[3][3] == 1, m
assert abs(g[1]["world_bbox"][1][0] - 15.5 * 1.5 / 19.5) < 1e-5, g[1]["world_bbox"]
PY
  run "convert --grid density#1" 0 convert "$D/dup.vdb" "$D/second.vdb" --grid 'density#1' --quiet
  grep -q "^$D/second.vdb: 1 grid(s)" < <("$BIN" info "$D/second.vdb") || fail "convert --grid density#1: not one grid"
  grep -q "voxel size 0.0769231" < <("$BIN" info "$D/second.vdb") || fail "convert --grid density#1: kept the wrong grid"
  run "convert --grid #0" 0 convert "$D/dup.vdb" "$D/first.vdb" --grid '#0' --quiet
  grep -q "voxel size 0.115385" < <("$BIN" info "$D/first.vdb") || fail "convert --grid #0: kept the wrong grid"
  run "convert --grid density (all of them)" 0 convert "$D/dup.vdb" "$D/both.vdb" --grid density --quiet
  grep -q "2 grid(s)" < <("$BIN" info "$D/both.vdb") || fail "convert --grid density: did not keep both"
  run "convert --grid density#2" 1 convert "$D/dup.vdb" "$D/x.vdb" --grid 'density#2'
  grep -q "no grid named 'density#2'.*'density#1' (float)" "$TMP/stderr" || fail "convert --grid density#2: unclear message"
  run "diff dup" 0 diff "$D/dup.vdb" "$D/both.vdb"
  grep -q "^density#1 " "$TMP/stdout" || fail "diff dup: density#1 not compared"
  run "diff --grid density#1" 0 diff "$D/dup.vdb" "$D/second.vdb" --grid 'density#1'
  grep -q "only in A" "$TMP/stdout" || fail "diff --grid density#1 against a one-grid file: not 'only in A'"
  run "diff --grid #1" 0 diff "$D/dup.vdb" "$D/both.vdb" --grid '#1' --tolerance 0
  grep -q "^#1 .* 12932 " "$TMP/stdout" || fail "diff --grid #1: not the second grid (12932 voxels)"
  run "bad selector" 1 diff "$D/dup.vdb" "$D/dup.vdb" --grid 'density#x'
  grep -q "grid selector 'density#x': expected NAME, NAME#K or #K" "$TMP/stderr" || fail "bad selector: unclear message"
else
  echo "skipped: vdb_tool not installed (repeated grid names)"
fi

# A FIFO as input is refused at once (reading it would block), by every command.
mkfifo "$TMP/fifo.vdb" "$TMP/fifo.png" "$TMP/fifo.nrrd"
for c in "info $TMP/fifo.vdb" "diff $TMP/fifo.vdb $TMP/fifo.vdb" "convert $TMP/fifo.vdb $TMP/fo.vdb" \
         "compare $TMP/fifo.png $TMP/fifo.png" "import $TMP/fifo.nrrd $TMP/fo.vdb"; do
  # shellcheck disable=SC2086
  timeout 20 "$BIN" $c >"$TMP/stdout" 2>"$TMP/stderr"
  rc=$?
  [ "$rc" -eq 1 ] || fail "${c%% *} of a FIFO: exit status $rc (124: it blocked)"
  grep -q "FIFO" "$TMP/stderr" || { fail "${c%% *} of a FIFO: no message naming it"; cat "$TMP/stderr"; }
done
[ -e "$TMP/fo.vdb" ] && fail "a FIFO input left an output"

# Memory as OpenVDB reports it for the loaded tree: vdb_print's "(Total)" figure (MB of
# 2^20 bytes), within rounding, on the third-party files (half floats, old versions).
if [ -d "$DATA" ] && command -v vdb_print >/dev/null; then
  for f in "$DATA"/*.vdb; do
    ours=$("$BIN" info --json "$f" | python3 -c 'import json,sys; print(sum(g["memory_bytes"] for g in json.load(sys.stdin)["grids"]))')
    theirs=$(vdb_print "$f" 2>/dev/null | grep -o '[0-9.]*[KMG]B (Total)' | python3 -c '
import sys
tot = 0
for line in sys.stdin:
    v, unit = line.split()[0][:-2], line.split()[0][-2]
    tot += float(v) * {"K": 2**10, "M": 2**20, "G": 2**30}[unit]
print(int(tot))')
    python3 -c "import sys; o, t = $ours, $theirs; sys.exit(0 if t == 0 or abs(o - t) <= 0.02 * t + 2048 else 1)" ||
      fail "info $(basename "$f"): memory $ours bytes, vdb_print says $theirs"
  done
fi

if [ "$fails" -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "all vdbtools CLI checks passed"
