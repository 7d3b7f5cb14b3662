#!/usr/bin/env bash
# End-to-end checks of `vdbtools import` (NRRD, raw, MetaImage, VTK ImageData, DICOM) and
# of scenes reading the same files: bash import.sh BIN_DIR SOURCE_DIR
set -u
TOOLS="$1/vdbtools"
RENDER="$1/render"
VOXELIZE="$1/voxelize"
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
expect_error "a .nvdb output" "import writes OpenVDB" "$TMP/tooth.nvdb" "$SRC/data/volumes/tooth.nrrd" -o "$TMP/tooth.nvdb"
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

# Every volume format: the marker volume (tests/support/marker_volume.h) in NRRD (LPS,
# RAS), MetaImage (.mha, compressed .mha, .mhd + .raw), VTK ImageData (ascii, base64,
# zlib, appended raw / base64) and DICOM (a GDCM-written series), each axis-aligned,
# flipped and rotated. Every one imports; the imports have the grid (vdbtools diff
# resamples where the index order differs: DICOM sorts its slices along the normal) of
# the NRRD of their geometry and the analytic world bounds; a scene's volume("...") of each
# reader voxelises alike.
WRITER="$1/fieldvol_write_volumes"
"$WRITER" "$TMP/fmt" > "$TMP/fmt.list" || fail "fieldvol_write_volumes"
grep -q "rotated/vti-zlib" "$TMP/fmt.list" || fail "fieldvol_write_volumes: no rotated/vti-zlib"
grep -q "/dicom " "$TMP/fmt.list" || echo "notice: built without GDCM: no DICOM series checked"
"$TOOLS" import --help > "$TMP/help.txt"
for word in MetaImage .mha .mhd "VTK ImageData" .vti DICOM; do
  grep -q -- "$word" "$TMP/help.txt" || fail "import --help does not list $word"
done
n=0
while read -r label path; do
  geo=${label%%/*}; fmt=${label#*/}
  "$TOOLS" import "$path" "$TMP/fmt/$geo-$fmt.vdb" --background -5000 -q 2> "$TMP/stderr" ||
    { fail "import $label"; cat "$TMP/stderr"; continue; }
  n=$((n + 1))
done < "$TMP/fmt.list"
[ "$n" -ge 30 ] || fail "only $n formats imported"
while read -r label path; do
  geo=${label%%/*}; fmt=${label#*/}
  [ "$fmt" = nrrd ] || [ ! -s "$TMP/fmt/$geo-$fmt.vdb" ] && continue
  # every reader on the rotated geometry, and the index-reversing ones flipped (the
  # gtests check every variant sample by sample; a diff costs a trial read per file)
  case "$label" in rotated/*|flipped/dicom|flipped/mhd|flipped/nrrd-ras) ;; *) continue ;; esac
  "$TOOLS" diff "$TMP/fmt/$geo-nrrd.vdb" "$TMP/fmt/$geo-$fmt.vdb" --tolerance 0.01 > "$TMP/diff.txt" 2>&1 ||
    { fail "$label: its grid differs from the NRRD's"; cat "$TMP/diff.txt"; }
done < "$TMP/fmt.list"
# World bounds of the rotated and flipped imports (info --json): those computed from the
# headers written (fieldvol_write_volumes' bounds.txt).
for f in rotated-nrrd rotated-mha-zlib rotated-vti-appended-base64 rotated-dicom flipped-nrrd flipped-mhd flipped-vti-zlib flipped-dicom; do
  [ -s "$TMP/fmt/$f.vdb" ] && { "$TOOLS" info "$TMP/fmt/$f.vdb" --json > "$TMP/fmt/$f.json" || fail "info $f"; }
done
python3 - "$TMP/fmt" <<'PY2' || fail "world bounds differ from the analytic ones"
import json, os, sys
d = sys.argv[1]
def box(name):
    return json.load(open(os.path.join(d, name + ".json")))["grids"][0]["world_bbox"]
bad = 0
analytic = {l.split()[0]: [list(map(float, l.split()[1:4])), list(map(float, l.split()[4:7]))]
            for l in open(os.path.join(d, "bounds.txt"))}
for geo, fmts in (("rotated", ("nrrd", "mha-zlib", "vti-appended-base64", "dicom")), ("flipped", ("nrrd", "mhd", "vti-zlib", "dicom"))):
    ref = analytic[geo]
    for f in fmts:
        if not os.path.exists(os.path.join(d, geo + "-" + f + ".json")):
            continue
        b = box(geo + "-" + f)
        if any(abs(x - y) > 1e-4 for pa, pb in zip(ref, b) for x, y in zip(pa, pb)):
            print(geo, f, "world bbox", b, "expected (from the header written)", ref)
            bad += 1
sys.exit(1 if bad else 0)
PY2
# A scene's volume("...") of each reader voxelises like the NRRD's (trilinear: nearest
# would depend on rounding where a lattice point is half-way between samples).
for fmt in nrrd mha-zlib mhd vti-appended-base64 dicom; do
  path=$(grep "^rotated/$fmt " "$TMP/fmt.list" | cut -d' ' -f2)
  [ -n "$path" ] || continue
  printf 'field v = volume("%s", interp = "trilinear")\nobject o { opacity = ramp(v, -1100, 3100) }\n' "$path" > "$TMP/fmt/s-$fmt.cvg"
  "$VOXELIZE" "$TMP/fmt/s-$fmt.cvg" -o "$TMP/fmt/s-$fmt.vdb" --res 24 --bounds=-5,-30,20,20,5,45 --quiet 2> "$TMP/stderr" ||
    { fail "voxelize a scene of rotated/$fmt"; cat "$TMP/stderr"; continue; }
  [ "$fmt" = nrrd ] && continue
  "$TOOLS" diff "$TMP/fmt/s-nrrd.vdb" "$TMP/fmt/s-$fmt.vdb" --tolerance 0.001 > "$TMP/diff.txt" 2>&1 ||
    { fail "rotated/$fmt: volume(\"...\") voxelises unlike the NRRD's"; cat "$TMP/diff.txt"; }
done
# The rotated geometry is rotated in the file: an affine transform, not a scaled one.
python3 - "$TMP/fmt/rotated-mha-zlib.json" <<'PY2' || fail "rotated: the transform lost its rotation"
import json, sys
t = json.load(open(sys.argv[1]))["grids"][0]["transform"]
m = t["index_to_world"]
if t["map"] != "AffineMap":
    sys.exit(1)
flat = [abs(v) for row in m[:3] for v in row[:3]]
sys.exit(0 if sum(1 for v in flat if v > 1e-6) > 3 else 1)
PY2
"$TOOLS" info "$TMP/fmt/plain-mha.vdb" | grep -q "source_orientation.*RAI" || fail "mha: AnatomicalOrientation not recorded"

# Bad input in the new formats: a clear message naming the file, exit 1, no output.
printf 'NDims = 3\nDimSize = 7 5 4\nElementType = MET_SHORT\nElementDataFile = LOCAL\nxx' > "$TMP/short.mha"
expect_error "truncated mha" "short.mha: 2 bytes of data, expected 280" "$TMP/bad.vdb" "$TMP/short.mha" "$TMP/bad.vdb"
printf 'NDims = 3\nDimSize = 7 5 4\nElementType = MET_SHORT\nCompressedData = True\nElementDataFile = LOCAL\nnot zlib at all' > "$TMP/z.mha"
expect_error "corrupt zlib" "z.mha: corrupt compressed data" "$TMP/bad.vdb" "$TMP/z.mha" "$TMP/bad.vdb"
printf 'NDims = 3\nDimSize = 1048576 1048576 1048576\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nx' > "$TMP/huge.mha"
expect_error "huge DimSize" "huge.mha: .*more than the 4294967296" "$TMP/bad.vdb" "$TMP/huge.mha" "$TMP/bad.vdb"
printf 'NDims = 3\nDimSize = 1 1 1\nElementSpacing = nan 1 1\nElementType = MET_UCHAR\nElementDataFile = LOCAL\nx' > "$TMP/nan.mha"
expect_error "NaN spacing" "nan.mha: 'ElementSpacing': expected 3 finite numbers" "$TMP/bad.vdb" "$TMP/nan.mha" "$TMP/bad.vdb"
printf 'NDims = 3\nDimSize = 1 1 1\nElementType = MET_STRING\nElementDataFile = LOCAL\nx' > "$TMP/type.mha"
expect_error "element type" "type.mha: unsupported ElementType 'MET_STRING'" "$TMP/bad.vdb" "$TMP/type.mha" "$TMP/bad.vdb"
head -c 600 "$(grep '^plain/vti-zlib ' "$TMP/fmt.list" | cut -d' ' -f2)" > "$TMP/cut.vti"
expect_error "truncated vti" "cut.vti: " "$TMP/bad.vdb" "$TMP/cut.vti" "$TMP/bad.vdb"
dicom=$(grep '^rotated/dicom ' "$TMP/fmt.list" | cut -d' ' -f2)
if [ -n "$dicom" ]; then
  cp -r "$dicom" "$TMP/gap" && rm "$TMP/gap/IM0001.dcm"
  expect_error "missing slice" "gap: slices are not evenly spaced: .* \(a missing slice\?\)" "$TMP/bad.vdb" "$TMP/gap" "$TMP/bad.vdb"
  cp -r "$dicom" "$TMP/dup" && cp "$TMP/dup/IM0001.dcm" "$TMP/dup/IM0009.dcm"
  expect_error "duplicated slice" "dup: duplicated slice" "$TMP/bad.vdb" "$TMP/dup" "$TMP/bad.vdb"
fi

# The real head CT (data/fetch-ct-head.sh) as NRRD, MetaImage (.mhd naming the same raw
# file) and VTK ImageData (its bytes appended): the same grid.
HEAD=$(cd "$SRC/data" && pwd)/ct
if [ -f "$HEAD/head.raw" ] && [ -f "$HEAD/head.nhdr" ]; then
  printf 'ObjectType = Image\nNDims = 3\nDimSize = 256 256 108\nElementSpacing = 0.9570312 0.9570312 1.5\nOffset = 0 0 0\nElementType = MET_SHORT\nBinaryDataByteOrderMSB = False\nElementDataFile = %s\n' "$HEAD/head.raw" > "$TMP/head.mhd"
  python3 - "$HEAD/head.raw" "$TMP/head.vti" <<'PY2'
import struct, sys
raw = open(sys.argv[1], "rb").read()
x = ('<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt64">\n'
     '<ImageData WholeExtent="0 255 0 255 0 107" Origin="0 0 0" Spacing="0.9570312 0.9570312 1.5">\n'
     '<Piece Extent="0 255 0 255 0 107"><PointData Scalars="hu"><DataArray type="Int16" Name="hu" format="appended" offset="0"/>'
     '</PointData></Piece></ImageData>\n<AppendedData encoding="raw">_').encode()
open(sys.argv[2], "wb").write(x + struct.pack("<Q", len(raw)) + raw + b"\n</AppendedData>\n</VTKFile>\n")
PY2
  for f in head.nhdr:"$HEAD/head.nhdr" head.mhd:"$TMP/head.mhd" head.vti:"$TMP/head.vti"; do
    "$TOOLS" import "${f#*:}" "$TMP/${f%%:*}.vdb" --background -1024 --tolerance 200 -q || fail "import the head CT as ${f%%:*}"
  done
  "$TOOLS" diff "$TMP/head.nhdr.vdb" "$TMP/head.mhd.vdb" --tolerance 0 > /dev/null || fail "head CT: .mhd differs from .nhdr"
  "$TOOLS" diff "$TMP/head.nhdr.vdb" "$TMP/head.vti.vdb" --tolerance 0 > /dev/null || fail "head CT: .vti differs from .nhdr"
else
  echo "notice: data/ct/head.raw not present (data/fetch-ct-head.sh): the head CT format checks did not run"
fi
# Real DICOM (data/fetch-dicom-samples.sh): pydicom's CT series imports with its geometry.
if [ -d "$SRC/data/dicom/CT5N" ] && grep -q "/dicom " "$TMP/fmt.list"; then
  "$TOOLS" import "$SRC/data/dicom/CT5N" "$TMP/ct5n.vdb" --background -5000 -q || fail "import the CT5N series"
  "$TOOLS" info "$TMP/ct5n.vdb" --json | python3 -c '
import json, sys
g = json.load(sys.stdin)["grids"][0]
lo, hi = g["world_bbox"]
# 16 x 16 x 5 voxels, 0.488281 mm in plane, 2.5 mm apart, the lowest slice at z = -1.2375
ok = abs(lo[2] - (-1.2375 - 1.25)) < 1e-3 and abs(hi[2] - (8.7625 + 1.25)) < 1e-3 and abs(lo[0] - (-72.2 - 0.244)) < 1e-2
sys.exit(0 if ok else 1)' || fail "CT5N: world bounds"
  expect_error "uneven real series" "CT2: slices are not evenly spaced" "$TMP/bad.vdb" "$SRC/data/dicom/CT2" "$TMP/bad.vdb"
else
  echo "notice: data/dicom not present (data/fetch-dicom-samples.sh) or no GDCM: the real DICOM checks did not run"
fi

[ $fails -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "vdbtools import: all checks passed"
