#!/usr/bin/env bash
# End-to-end checks of `vdbtools import`: bash import.sh BIN_DIR SOURCE_DIR
set -u
TOOLS="$1/vdbtools"
RENDER="$1/render"
SRC="$2"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect_error NAME PATTERN OUTFILE ARGS...: non-zero exit, PATTERN on stderr, no file
expect_error() {
  local name="$1" pattern="$2" out="$3"; shift 3
  if timeout 60 "$TOOLS" import "$@" >"$TMP/stdout" 2>"$TMP/stderr"; then fail "$name: exit status 0"; fi
  grep -qE -- "$pattern" "$TMP/stderr" || { fail "$name: message does not match '$pattern'"; cat "$TMP/stderr"; }
  [ -e "$out" ] && fail "$name: left $out behind"
  ls -a "$(dirname "$out")" 2>/dev/null | grep -q '\.tmp\.' && fail "$name: left a temporary file"
  return 0
}

# The tooth NRRD: grid, geometry, sparse, renders with automatic framing.
"$TOOLS" import "$SRC/data/volumes/tooth.nrrd" "$TMP/tooth.vdb" --tolerance 100 --fog -q || fail "import tooth"
"$TOOLS" info "$TMP/tooth.vdb" --json > "$TMP/info.json" || fail "info tooth"
grep -q '"name": *"density"' "$TMP/info.json" || fail "tooth: no density grid"
grep -q '"fog volume"\|FOG\|fog' "$TMP/info.json" || fail "tooth: not a fog volume"
grep -q 'tooth.nrrd' "$TMP/info.json" || fail "tooth: no source_file metadata"
"$RENDER" -q "$TMP/tooth.vdb" -o "$TMP/tooth.png" --res 32x32 || fail "render the imported tooth"

# The output as -o OUT (as every tool takes it), or OUT and the same -o; OUT and a
# different -o, or no output at all, are errors that write nothing.
"$TOOLS" import "$SRC/data/volumes/tooth.nrrd" -o "$TMP/tooth-o.vdb" --tolerance 100 --fog -q || fail "import -o"
"$TOOLS" diff "$TMP/tooth.vdb" "$TMP/tooth-o.vdb" --tolerance 0 >/dev/null || fail "import -o: not the grid of import IN OUT"
"$TOOLS" import "$SRC/data/volumes/tooth.nrrd" "$TMP/tooth-b.vdb" --output "$TMP/tooth-b.vdb" -q || fail "import OUT and the same --output"
[ -s "$TMP/tooth-b.vdb" ] || fail "import OUT and the same --output: no output"
expect_error "OUT and a different -o" "differ" "$TMP/tooth-c.vdb" "$SRC/data/volumes/tooth.nrrd" "$TMP/tooth-c.vdb" -o "$TMP/tooth-d.vdb"
[ -e "$TMP/tooth-d.vdb" ] && fail "OUT and a different -o: left tooth-d.vdb behind"
expect_error "no output" "-o" "$TMP/none.vdb" "$SRC/data/volumes/tooth.nrrd"
"$TOOLS" import --help | grep -q -- "-o,--output" || fail "import --help lacks -o,--output"

# A raw file described on the command line (big-endian uint16, spacing, origin).
python3 - "$TMP/v.raw" <<'PY'
import struct, sys
open(sys.argv[1], "wb").write(b"".join(struct.pack(">H", i * 100) for i in range(4 * 3 * 2)))
PY
"$TOOLS" import "$TMP/v.raw" "$TMP/v.vdb" --dims 4 3 2 --type uint16 --endian big \
  --spacing 0.5 0.5 2 --origin 1 2 3 2> "$TMP/imp.log" || fail "import raw"
grep -q "4x3x2 uint16 samples, 23 active voxels, values 0..2300, voxel size 0.5 x 0.5 x 2" "$TMP/imp.log" ||
  { fail "raw import summary"; cat "$TMP/imp.log"; }
"$TOOLS" info "$TMP/v.vdb" | grep -q "non-cubic" || fail "raw: non-cubic voxels not reported"

# Bad input: clear errors, non-zero exit, no output.
expect_error "size mismatch" "v.raw: 48 bytes, expected 72 \(4x3x3 uint16\)" "$TMP/bad.vdb" \
  "$TMP/v.raw" "$TMP/bad.vdb" --dims 4 3 3 --type uint16
expect_error "raw without dims" "describe a raw file with --dims" "$TMP/bad.vdb" "$TMP/v.raw" "$TMP/bad.vdb"
expect_error "unknown type" "unsupported sample type 'int12'" "$TMP/bad.vdb" \
  "$TMP/v.raw" "$TMP/bad.vdb" --dims 4 3 2 --type int12
expect_error "missing file" "nope.nrrd: no such file" "$TMP/bad.vdb" "$TMP/nope.nrrd" "$TMP/bad.vdb"
printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n\nxxxx' > "$TMP/b.nrrd"
expect_error "bzip2" "unsupported encoding 'bzip2'" "$TMP/bad.vdb" "$TMP/b.nrrd" "$TMP/bad.vdb"
expect_error "unwritable output" "nonexistent" "/nonexistent-dir/x.vdb" "$SRC/data/volumes/tooth.nrrd" /nonexistent-dir/x.vdb
# The input as its own output: refused, the volume untouched.
cp "$SRC/data/volumes/tooth.nrrd" "$TMP/self.nrrd"
if "$TOOLS" import "$TMP/self.nrrd" -o "$TMP/self.nrrd" -q 2>"$TMP/stderr"; then fail "import onto its input: exit 0"; fi
grep -q "is the input" "$TMP/stderr" || { fail "import onto its input: no message"; cat "$TMP/stderr"; }
cmp -s "$SRC/data/volumes/tooth.nrrd" "$TMP/self.nrrd" || fail "import onto its input: the volume was changed"

[ $fails -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "vdbtools import: all checks passed"
