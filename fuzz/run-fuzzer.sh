#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time (CTest's fuzz.scene / fuzz.vdb).
#   run-fuzzer.sh TARGET BIN_DIR SOURCE_DIR WORK_DIR SECONDS
# TARGET is scene or vdb. Seeds, made here so that a plain clone has them:
#   scene  data/scenes/**/*.cvg but those loading datasets, deep and long generated scenes (nesting up to past the
#          bound, long sums, long argument lists), fuzz/regressions/scene/
#   vdb    every bundled scene voxelised at 12^3 (plain, --half), ../shared/data/vdb/*.vdb
#          where present, fuzz/regressions/vdb/
# Fails on any crash, sanitizer report, leak or timeout (libFuzzer's exit status); the
# input that did it is WORK_DIR/crash-* (or timeout-*, leak-*) and is printed in hex.
# The mutations follow FUZZ_SEED (default 1), so a CI failure replays here; a long run
# by hand wants FUZZ_SEED=0 (libFuzzer picks one).
set -uo pipefail
target=$1 bin=$2 src=$3 work=$4 seconds=$5
# Absolute paths: the fuzzer runs in WORK_DIR.
bin=$(realpath -m "$bin") src=$(realpath -m "$src") work=$(realpath -m "$work")
exe="$bin/fuzz_$target"
[ -x "$exe" ] || { echo "run-fuzzer: $exe not built"; exit 1; }
rm -rf "$work" && mkdir -p "$work/seeds" "$work/corpus" || exit 1

case $target in
scene)
  # Not the scenes that load datasets (the head CT, the tank grids): reading them costs
  # seconds per run under the sanitizers, and fuzz_vdb covers .vdb reading.
  for f in $(find "$src/data/scenes" -name '*.cvg'); do
    grep -q -E 'volume\(|images?\(|ct_head|glass_head|tank_model' "$f" || cp "$f" "$work/seeds/"
  done
  python3 - "$work/seeds" <<'PY'
import sys, os
d = sys.argv[1]
def w(name, text): open(os.path.join(d, name), "w").write(text)
tail = "render { sampling_distance = 0.05  bounds = (-1, -1, -1, 1, 1, 1) }\n"
for n in (100, 2600, 10001):
    w(f"parens{n}.cvg", "object a { opacity = " + "(" * n + "x" + ")" * n + " }\n" + tail)
    w(f"calls{n}.cvg", "object a { opacity = " + "abs(" * n + "x" + ")" * n + " }\n" + tail)
    w(f"lists{n}.cvg", "param q = " + "[" * n + "1" + "]" * n + "\nobject a { opacity = x }\n" + tail)
blob = lambda i: f"wyvill(length(p - vec3({i % 7 * 0.1:.1f}, {i % 5 * 0.1:.1f}, 0)) / 0.2)"
w("sum.cvg", "object a { opacity = " + " + ".join(blob(i) for i in range(300)) + " }\n" + tail)
w("union.cvg", "".join(f"object o{i} {{ opacity = {blob(i)}  red = {i % 3 * 0.5} }}\n"
                       for i in range(200)) + tail)
w("chain.cvg", "field f0 = x\n" + "".join(f"field f{i} = f{i - 1} * 0.99 + 0.01\n"
                                         for i in range(1, 500)) + "object a { opacity = f499 }\n" + tail)
w("fns.cvg", "fn g0(a) = a\n" + "".join(f"fn g{i}(a) = g{i - 1}(a) + 1\n" for i in range(1, 300))
  + "object a { opacity = g299(x) }\n" + tail)
PY
  args=(-dict="$src/fuzz/scene.dict" -max_len=65536)
  ;;
vdb)
  for s in "$src"/data/scenes/*.cvg; do
    n=$(basename "$s" .cvg)
    timeout 60 "$bin/voxelize" "$s" -o "$work/seeds/$n.vdb" --res 12 --quiet >/dev/null 2>&1
    timeout 60 "$bin/voxelize" "$s" -o "$work/seeds/$n-half.vdb" --res 12 --half --quiet >/dev/null 2>&1
  done
  if [ -d "$src/../shared/data/vdb" ]; then
    cp "$src"/../shared/data/vdb/*.vdb "$work/seeds/" 2>/dev/null
  else
    echo "run-fuzzer: notice: no ../shared/data/vdb beside the checkout; seeds are the bundled scenes' grids only"
  fi
  args=(-max_len=400000)
  ;;
*) echo "run-fuzzer: unknown target '$target'"; exit 1 ;;
esac
[ -d "$src/fuzz/regressions/$target" ] && cp "$src/fuzz/regressions/$target"/* "$work/seeds/" 2>/dev/null
echo "run-fuzzer: $(ls "$work/seeds" | wc -l) seeds; running $exe for $seconds s"

cd "$work" || exit 1
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
  "$exe" "${args[@]}" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=6144 \
  -print_final_stats=1 -artifact_prefix="$work/" corpus seeds 2>&1 |
  grep -v -E '^#[0-9]+\s+(NEW|REDUCE|pulse)' | tail -80
rc=${PIPESTATUS[0]}
for f in "$work"/crash-* "$work"/timeout-* "$work"/leak-* "$work"/oom-*; do
  [ -e "$f" ] || continue
  echo "run-fuzzer: finding $f ($(stat -c %s "$f") bytes), first 512 bytes:"
  head -c 512 "$f" | od -A d -c | head -40
done
exit $rc
