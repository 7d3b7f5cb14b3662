#!/usr/bin/env bash
# Scaling of a voxelisation in parts, on paper from measurements (docs/distributed.md):
#   bash bench/brick_scaling.sh BIN_DIR [SCENE] [RES] [SAMPLES] [OUT_DIR]
# (defaults: data/scenes/smoke.cvg, 4096, 16, a temporary directory).
#  1. `voxelize SCENE --res RES --brick 0/B --brick-plan plan.csv`: the deal of every
#     brick with the cost the interval pass estimates for it (B = 1000000 parts: most of
#     them empty).
#  2. An empty part (its run is the fixed cost every rank pays: start, scene, the serial
#     top of the recursion and the cost of every brick) and SAMPLES parts that hold one
#     brick each, chosen at evenly spaced quantiles of the estimated cost, each run alone
#     (`--threads 1`: one core, as one rank of a job with a core each), timed with
#     /usr/bin/time: wall and CPU seconds, peak RSS, bytes of the part file (what the rank
#     sends to rank 0). The model takes CPU seconds (user + system): on a shared machine
#     the wall clock also counts the waits for a core.
#  3. (bench/brick_scaling.py, which can be rerun on a directory's plan.csv and
#     runs.txt) Every brick's time, memory and bytes interpolated from the samples by its estimated
#     cost (piecewise linear over the sampled costs), then the deal of run.cpp's rule
#     (contiguous runs of equal estimated cost in Morton order) for 8, 64 and 512 ranks:
#     per rank the fixed cost plus its bricks' times (the makespan is the slowest rank),
#     its memory (the empty part's peak plus its bricks'), the bytes it sends. The cost
#     estimate is rough (the samples show its scatter), so the deal is simulated twice:
#     every brick with the time interpolated by its estimated cost (samples of one cost
#     averaged), and every brick with the measured time of a sample drawn at random
#     (seeded) among those nearest in estimated cost (all of them on a tie, else the 3
#     nearest): the imbalance the estimate's errors would cause.
set -eu
BIN="$1"
SRC="$(cd "$(dirname "$0")/.." && pwd)"
SCENE="${2:-$SRC/data/scenes/smoke.cvg}"
RES="${3:-4096}"
SAMPLES="${4:-16}"
OUT="${5:-$(mktemp -d)}"
mkdir -p "$OUT"
B=1000000
run() {  # run NAME ARGS...: one timed voxelize, a line "NAME wall user rss_kib bytes" in runs.txt
  local name="$1"; shift
  /usr/bin/time -f "%e %U+%S %M" -o "$OUT/time.txt" "$BIN/voxelize" "$SCENE" --res "$RES" --threads 1 -q "$@"
  local bytes=0
  [ -e "$OUT/part.vdb" ] && bytes=$(stat -c %s "$OUT/part.vdb")
  echo "$name $(cat "$OUT/time.txt") $bytes" >>"$OUT/runs.txt"
  rm -f "$OUT/part.vdb"
}
: >"$OUT/runs.txt"
echo "plan: $BIN/voxelize $SCENE --res $RES --threads 1 -q --brick 0/$B --brick-plan $OUT/plan.csv -o $OUT/part.vdb"
run plan --brick "0/$B" --brick-plan "$OUT/plan.csv" -o "$OUT/part.vdb"
python3 - "$OUT/plan.csv" "$SAMPLES" "$B" >"$OUT/samples.txt" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
k, B = int(sys.argv[2]), int(sys.argv[3])
owners = {}
for r in rows: owners.setdefault(int(r["part"]), []).append(int(r["cost"]))
empty = next(p for p in range(B) if p not in owners)
single = sorted((c[0], p) for p, c in owners.items() if len(c) == 1)
print("empty", empty, 0)
for i in range(k):
    c, p = single[round(i * (len(single) - 1) / max(1, k - 1))]
    print("brick", p, c)
PY
while read -r kind part cost; do
  echo "$kind part $part/$B (cost $cost)"
  run "$kind:$part:$cost" --brick "$part/$B" -o "$OUT/part.vdb"
done <"$OUT/samples.txt"
python3 "$SRC/bench/brick_scaling.py" "$OUT/plan.csv" "$OUT/runs.txt"
echo "(measurements in $OUT)"
