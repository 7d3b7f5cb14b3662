#!/usr/bin/env bash
# Corrupt .vdb files never crash, hang or blow up a reader (issue 15): a bit-flip,
# byte-overwrite and truncation sweep over files voxelize writes here (float and vec3
# grids, full and half floats) and over the third-party files in ../shared/data/vdb when
# they are beside the project. Every variant goes to `vdbtools info`, some to `render`,
# `vdbtools convert` and a scene's volume("..."); each must exit 0 or 1 (never a signal
# or a timeout) within 2 s (10 s for a sanitizer build), name the file when it fails,
# leave no output and no temp file,
# and leave nothing in $TMPDIR (OpenVDB's delayed-load copies).
#   bash corrupt_vdb.sh BIN_DIR SOURCE_DIR     (VARIANTS=N to change the count, 240)
set -u
BIN="$1"
SRC="$2"
DATA="$SRC/../shared/data/vdb"
command -v python3 >/dev/null || { echo "SKIP: python3 is not installed"; exit 77; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$TMP/tmpdir"
export TMPDIR="$TMP/tmpdir"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
# 2 s per run; 10 s for a sanitizer build (ASan's start-up and checks cost several times;
# gcc links libasan, clang links ASan into the executable)
LIMIT_MS=2000
if ldd "$BIN/vdbtools" 2>/dev/null | grep -q libasan || grep -q -a __asan_init "$BIN/vdbtools"; then
  LIMIT_MS=10000
fi

"$BIN/voxelize" -q "$SRC/data/scenes/fig1a.cvg" -o "$TMP/fig1a.vdb" --res 24 || fail "voxelize fig1a"
"$BIN/voxelize" -q "$SRC/data/scenes/smoke.cvg" -o "$TMP/smoke_half.vdb" --res 20 --half || fail "voxelize smoke --half"
sources=("$TMP/fig1a.vdb" "$TMP/smoke_half.vdb")
if [ -d "$DATA" ]; then
  for f in "$DATA"/*.vdb; do sources+=("$f"); done
else
  echo "note: ../shared/data/vdb not found; the sweep covers this build's own files only"
fi

python3 - "$TMP" "${VARIANTS:-240}" "${sources[@]}" <<'PY' || fail "variant generator"
import random, sys
tmp, n, srcs = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
rnd = random.Random(15)
for k in range(n):
    data = bytearray(open(srcs[k % len(srcs)], 'rb').read())
    kind = rnd.choice(['flip', 'flip', 'flip', 'bytes', 'trunc'])
    if kind == 'flip':
        for _ in range(rnd.choice([1, 1, 2, 4])):
            i = rnd.randrange(len(data)); data[i] ^= 1 << rnd.randrange(8)
    elif kind == 'bytes':
        i = rnd.randrange(len(data))
        for j in range(i, min(len(data), i + rnd.choice([1, 4, 8]))): data[j] = rnd.randrange(256)
    else:
        data = data[:rnd.randrange(len(data))]
    open('%s/v%03d.vdb' % (tmp, k), 'wb').write(bytes(data))
PY

# run NAME OUT CMD...: exit 0 or 1 within 2 s; on 1, the message names the file and OUT is absent
crashes=0 slow=0 refused=0 total=0
run() {
  local name="$1" out="$2"; shift 2
  local t0 t1 rc
  t0=$(date +%s%N)
  timeout 20 "$@" >/dev/null 2>"$TMP/stderr"
  rc=$?
  t1=$(date +%s%N)
  total=$((total + 1))
  if [ "$rc" -gt 1 ]; then
    crashes=$((crashes + 1)); fail "$name: exit status $rc"; head -c 300 "$TMP/stderr"; echo
  elif [ "$rc" -eq 1 ]; then
    refused=$((refused + 1))
    grep -q "v[0-9][0-9][0-9].vdb" "$TMP/stderr" || { fail "$name: the message does not name the file"; head -c 300 "$TMP/stderr"; echo; }
    if [ -n "$out" ] && [ -e "$out" ]; then fail "$name: output left behind"; fi
  fi
  if [ $(((t1 - t0) / 1000000)) -gt "$LIMIT_MS" ]; then slow=$((slow + 1)); fail "$name: took $(((t1 - t0) / 1000000)) ms"; fi
  [ -n "$out" ] && rm -f "$out"
  return 0
}

for v in "$TMP"/v*.vdb; do
  k=$(basename "$v" .vdb); k=$((10#${k#v}))
  run "info $(basename "$v")" "" "$BIN/vdbtools" info "$v"
  case $((k % 4)) in
    0) run "render $(basename "$v")" "$TMP/out.png" "$BIN/render" "$v" -o "$TMP/out.png" --res 16x16 -q ;;
    1) run "convert $(basename "$v")" "$TMP/out.vdb" "$BIN/vdbtools" convert "$v" "$TMP/out.vdb" ;;
    2) printf 'field d = volume("%s")\nobject o { opacity = clamp(d, 0, 1) }\nrender { bounds = (-1,-1,-1,1,1,1) }\n' "$v" > "$TMP/scene.cvg"
       run "volume() $(basename "$v")" "$TMP/out.vdb" "$BIN/voxelize" -q "$TMP/scene.cvg" -o "$TMP/out.vdb" --res 8 ;;
  esac
done
# A grid's type name changed from float to vec3s (same length): OpenVDB alone reads the
# float tree as vec3s and loops for minutes.
python3 -c "import sys; d = open(sys.argv[1], 'rb').read(); open(sys.argv[2], 'wb').write(d.replace(b'Tree_float_5_4_3', b'Tree_vec3s_5_4_3', 1))" "$TMP/fig1a.vdb" "$TMP/v900.vdb"
run "float renamed vec3s" "" "$BIN/vdbtools" info "$TMP/v900.vdb"
grep -q "v900.vdb': not a valid OpenVDB file (grid 'density': its root node declares" "$TMP/stderr" || { fail "float renamed vec3s: message"; cat "$TMP/stderr"; }

ls -a "$TMP" | grep -q '\.tmp' && fail "a temp file was left in the output directory"
[ -z "$(ls -A "$TMP/tmpdir")" ] || { fail "files left in \$TMPDIR: $(ls "$TMP/tmpdir" | head -3)"; }
echo "corrupt .vdb sweep: $total runs over $(ls "$TMP"/v*.vdb | wc -l) variants of ${#sources[@]} files: $refused refused, $crashes crashes, $slow over $LIMIT_MS ms"

if [ "$fails" -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "all corrupt .vdb checks passed"
