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
#  3. Every brick's time, memory and bytes interpolated from the samples by its estimated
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
python3 - "$OUT/plan.csv" "$OUT/runs.txt" <<'PY'
import bisect, csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
costs = [int(r["cost"]) for r in rows]
runs = [l.split() for l in open(sys.argv[2])]
empty = [r for r in runs if r[0].startswith("empty")][0]
t0, m0, b0 = float(empty[1]), float(empty[3]) / 1024, int(empty[4])
cpu = lambda r: sum(float(x) for x in r.split("+"))
t0, m0, b0 = cpu(empty[2]), float(empty[3]) / 1024, int(empty[4])
w0 = float(empty[1])
samples = sorted((int(r[0].split(":")[2]), cpu(r[2]) - t0, float(r[1]) - w0, float(r[3]) / 1024 - m0,
                  int(r[4]) - b0) for r in runs if r[0].startswith("brick"))
print(f"bricks: {len(costs)}; estimated cost {min(costs)} .. {max(costs)}, total {sum(costs)}")
print(f"empty part (the fixed cost of every rank): {t0:.2f} s CPU ({w0:.2f} s wall), {m0:.0f} MiB peak, {b0} bytes")
print("\n| sampled brick: estimated cost | CPU s | wall s | peak MiB | bytes sent |")
print("|---|---|---|---|---|")
for c, t, w, m, b in samples:
    print(f"| {c} | {t:.2f} | {w:.2f} | {m:.0f} | {b} |")
print("(each minus the empty part's)")
# One point per sampled cost (the mean of its samples) for the interpolation.
byCost = {}
for smp in samples: byCost.setdefault(smp[0], []).append(smp)
points = [tuple([c] + [sum(x[j] for x in v) / len(v) for j in range(1, 5)]) for c, v in sorted(byCost.items())]
xs = [p[0] for p in points]
def interp(c, j):
    samples_ = points
    if c <= xs[0]: return max(0.0, samples_[0][j] * c / xs[0]) if xs[0] else samples_[0][j]
    if c >= xs[-1]: return samples_[-1][j] * c / xs[-1]
    i = bisect.bisect_right(xs, c) - 1
    a, b = samples_[i], samples_[i + 1]
    f = (c - a[0]) / (b[0] - a[0]) if b[0] != a[0] else 0
    return max(0.0, a[j] + f * (b[j] - a[j]))
import random
rng = random.Random(18)
def near(c):  # a sample nearest in estimated cost: among all on a tie, else the 3 nearest
    d = min(abs(x[0] - c) for x in samples)
    tied = [x for x in samples if abs(x[0] - c) == d]
    if len(tied) > 1: return rng.choice(tied)
    return rng.choice(sorted(samples, key=lambda x: abs(x[0] - c))[:3])
interp_ = [(interp(c, 1), interp(c, 3), interp(c, 4)) for c in costs]
drawn = [(x[1], x[3], x[4]) for x in (near(c) for c in costs)]
for label, per in (("interpolated by estimated cost", interp_), ("drawn from the nearest samples", drawn)):
    T = sum(x[0] for x in per); M = sum(x[1] for x in per); BY = sum(x[2] for x in per)
    print(f"\nbricks {label}: {T:.0f} s of one core in all, {M/1024:.1f} GiB of grids while built, {BY/2**30:.1f} GiB of part bytes")
    print("\n| ranks | makespan (slowest rank) | mean rank | balance (mean/slowest) | peak memory, largest rank | bytes sent, largest rank | rank 0 receives |")
    print("|---|---|---|---|---|---|---|")
    total = sum(costs)
    for P in (8, 64, 512):
        t = [t0] * P; m = [m0] * P; b = [float(b0)] * P
        before = 0
        for c, (ti, mi, bi) in zip(costs, per):
            p = min(P - 1, (2 * before + c) * P // (2 * total))
            before += c
            t[p] += ti; m[p] += mi; b[p] += bi
        mean = sum(t) / P
        print(f"| {P} | {max(t):.1f} s | {mean:.1f} s | {mean / max(t):.2f} | {max(m):.0f} MiB | {max(b)/2**20:.0f} MiB | {sum(b)/2**30:.1f} GiB |")
PY
echo "(measurements in $OUT)"
