#!/usr/bin/env python3
# The model of bench/brick_scaling.sh: python3 bench/brick_scaling.py PLAN.csv RUNS.txt
# (the deal of `voxelize --brick-plan` and the timed runs of the empty part and of the
# sampled one-brick parts); prints the tables of docs/distributed.md.
import bisect, csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
costs = [int(r["cost"]) for r in rows]
runs = [l.split() for l in open(sys.argv[2])]
empty = [r for r in runs if r[0].startswith("empty")][0]
t0, m0, b0 = float(empty[1]), float(empty[3]) / 1024, int(empty[4])
cpu = lambda r: sum(float(x) for x in r.split("+"))
t0, m0, b0 = cpu(empty[2]), float(empty[3]) / 1024, int(empty[4])
w0 = float(empty[1])
# A difference below what /usr/bin/time resolves (10 ms of CPU; a few MiB of peak RSS
# from run to run) is taken as 0: else every empty brick next to the matter (cost 1,
# half the bricks) would be charged the noise.
CPU_RES, MEM_RES = 0.03, 4.0
res = lambda v, r: v if v >= r else 0.0
samples = sorted((int(r[0].split(":")[2]), res(cpu(r[2]) - t0, CPU_RES), float(r[1]) - w0,
                  res(float(r[3]) / 1024 - m0, MEM_RES), int(r[4]) - b0)
                 for r in runs if r[0].startswith("brick"))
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
