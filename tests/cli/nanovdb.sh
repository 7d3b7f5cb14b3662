#!/usr/bin/env bash
# NanoVDB output: bash nanovdb.sh BIN_DIR SOURCE_DIR
# `voxelize -o X.nvdb` and `vdbtools convert IN.vdb OUT.nvdb` (also with --grid and
# with --frames), checked with NanoVDB's own nanovdb_print: every grid of the .vdb with
# its name, type, class, active voxel count and index bounding box as `vdbtools info
# --json` gives them for the .vdb; then the misuses (half floats, .vdb compression
# options, a .nvdb input to render and vdbtools info). Skips (77) with a notice when
# fieldvol is built without NanoVDB (then a .nvdb output must say so) or nanovdb_print
# (libnanovdb-tools) is missing.
set -u
BIN="$1"
SRC="$2"
SCENE="$SRC/tests/data/moving_ball.cvg"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
source "$SRC/tests/support/cli_checks.sh"  # fail, expect_error

if ! "$BIN/voxelize" "$SCENE" --res 16 -q -o "$TMP/probe.nvdb" 2>"$TMP/stderr"; then
  if grep -q "built without NanoVDB support" "$TMP/stderr" && [ ! -e "$TMP/probe.nvdb" ]; then
    echo "fieldvol built without NanoVDB (libnanovdb-dev): .nvdb refused as it should be; skipped"
    exit 77
  fi
  echo "FAIL: voxelize -o .nvdb failed:"; cat "$TMP/stderr"; exit 1
fi
if ! command -v nanovdb_print >/dev/null 2>&1; then
  echo "nanovdb_print not installed: skipped (scripts/install-deps.sh --test installs libnanovdb-tools)"
  exit 77
fi

# same_grids VDB NVDB [GRID...]: nanovdb_print -l of NVDB lists the grids of VDB (or only
# GRID...) in file order with the same name, type, class, voxel count and index bounds.
same_grids() {
  local vdb="$1" nvdb="$2"; shift 2
  "$BIN/vdbtools" info "$vdb" --json >"$TMP/info.json" || { fail "vdbtools info $vdb"; return; }
  nanovdb_print -l "$nvdb" >"$TMP/print.txt" 2>&1 || { fail "nanovdb_print cannot read $nvdb"; cat "$TMP/print.txt"; return; }
  python3 - "$TMP/info.json" "$TMP/print.txt" "$@" <<'PY' || fail "$nvdb does not match $vdb"
import json, re, sys
info = json.load(open(sys.argv[1]))
lines = open(sys.argv[2]).read().splitlines()
want_names = sys.argv[3:]
head = next(i for i, l in enumerate(lines) if l.startswith("#  Name"))
cols = re.split(r"\s{2,}", lines[head].strip())
rows = [dict(zip(cols, re.split(r"\s{2,}", l.strip()))) for l in lines[head + 1:] if l.strip()]
grids = {g["name"]: g for g in info["grids"]}
names = want_names or [g for g in grids]
types = {"float": "float", "vec3s": "Vec3f"}
classes = {"fog volume": "FOG", "unknown": "?"}
ok = sorted(r["Name"] for r in rows) == sorted(names)
if not ok:
    print("grids:", [r["Name"] for r in rows], "expected", names)
for r in rows:
    g = grids.get(r["Name"])
    if g is None:
        ok = False
        continue
    lo, hi = g["index_bbox"]
    bbox = "(%d,%d,%d) -> (%d,%d,%d)" % tuple(lo + hi)
    for what, got, want in [("type", r["Type"], types.get(g["type"], g["type"])),
                            ("class", r["Class"], classes.get(g["class"], g["class"])),
                            ("voxels", r["# Voxels"], str(g["active_voxels"])),
                            ("index bbox", r["Index Bounding Box"], bbox)]:
        if got != want:
            print("%s: %s %s, expected %s" % (r["Name"], what, got, want))
            ok = False
    print("ok   %s: %s %s, %s voxels, %s" % (r["Name"], r["Type"], r["Class"], r["# Voxels"], bbox))
sys.exit(0 if ok else 1)
PY
}

"$BIN/voxelize" "$SCENE" --res 40 -q --set frame=2 -o "$TMP/ball.vdb" || fail "voxelize .vdb failed"
"$BIN/voxelize" "$SCENE" --res 40 -q --set frame=2 -o "$TMP/ball.nvdb" || fail "voxelize .nvdb failed"
same_grids "$TMP/ball.vdb" "$TMP/ball.nvdb" density color temperature
"$BIN/vdbtools" convert "$TMP/ball.vdb" "$TMP/conv.nvdb" -q || fail "vdbtools convert to .nvdb failed"
same_grids "$TMP/ball.vdb" "$TMP/conv.nvdb" density color temperature
"$BIN/vdbtools" convert "$TMP/ball.vdb" -o "$TMP/one.nvdb" --grid color -q || fail "convert --grid color failed"
same_grids "$TMP/ball.vdb" "$TMP/one.nvdb" color
# A sequence of .nvdb files.
mkdir -p "$TMP/seq"
"$BIN/voxelize" "$SCENE" --res 24 -q --frames 1-2 -o "$TMP/seq/b.nvdb" || fail "--frames with .nvdb failed"
[ "$(cd "$TMP/seq" && ls -A | tr '\n' ' ')" = "b_0001.nvdb b_0002.nvdb " ] || fail "--frames .nvdb: $(ls -A "$TMP/seq")"
nanovdb_print "$TMP/seq/b_0002.nvdb" >/dev/null 2>&1 || fail "nanovdb_print cannot read a sequence file"

# Misuses, refused before any output.
expect_error "voxelize --half" voxelize "NanoVDB (.nvdb) output stores 32-bit floats" "$SCENE" --half -o "$TMP/x.nvdb"
expect_error "convert --half" vdbtools "stores 32-bit floats" convert "$TMP/ball.vdb" "$TMP/x.nvdb" --half
expect_error "convert --compression" vdbtools "apply to .vdb output" convert "$TMP/ball.vdb" "$TMP/x.nvdb" --compression zip
expect_error "render a .nvdb" render "not NanoVDB (.nvdb)" "$TMP/ball.nvdb" -o "$TMP/x.png"
expect_error "render --volume a .nvdb" render "not NanoVDB (.nvdb)" "$SCENE" --volume "$TMP/ball.nvdb" -o "$TMP/x.png"
expect_error "vdbtools info a .nvdb" vdbtools "it is a NanoVDB file" info "$TMP/ball.nvdb"
ls "$TMP" | grep -q -e '^x' -e '\.tmp' && fail "misuses left files: $(ls -A "$TMP")"

if [ $fails -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "NanoVDB checks passed"
