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
for c in info compare diff bench; do
  run "$c --help" 0 "$c" --help
  grep -q -- "--" "$TMP/stdout" || fail "$c --help prints no options"
done
grep -q -- "--tolerance" <("$BIN" diff --help) || fail "diff --help lacks --tolerance"
grep -q -- "--out" <("$BIN" bench --help) || fail "bench --help lacks --out"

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
  echo "note: $DATA not found; third-party file checks skipped"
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
  grep -q "no grid named 'nope'" "$TMP/stderr" || fail "diff --grid nope: unclear message"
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
[ "$(grep -c '^indirect,' "$OUT/report.csv")" -eq 4 ] || fail "bench: expected 4 indirect rows"
[ "$(grep -c '^direct,' "$OUT/report.csv")" -eq 2 ] || fail "bench: expected 2 direct rows"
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

if [ "$fails" -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "all vdbtools CLI checks passed"
