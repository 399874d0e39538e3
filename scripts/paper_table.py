#!/usr/bin/python3
"""Our figures beside the paper's scalability table (n = 2, 4, 6, 8 robots per
group), with the paper's per-n gains and no safety filter, and what explains
the gaps in r_dev and L_avg.

For each n it runs doors_n<n> over the seeds (grf_paper for n = 2 and 4 — the
paper: "the setup for n = 2 is the same as for n = 4" —, grf_heuristic_n6/_n8
with safety_filter.enabled=false, i.e. the paper's n = 6/8 gains), and prints:
r_dev as the paper's formula (each robot to the reference point, averaged over
robots, steps and groups), the centroid's distance to the reference, the
formation radius (each robot's distance to its group's centroid, averaged the
same way: the floor of the per-robot r_dev for a flock that tracks perfectly),
L_avg, the reference's length, u_avg, the minima and the events.

  scripts/paper_table.py [--cli build/bin/gibbsflock] [--seeds 1-10] [--out results/paper_table]
"""
import csv
import json
import math
import os
import subprocess
import sys
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor

from table_common import cell, parser

PAPER = {  # the paper's Table "Control performance for different numbers of robots"
    2: dict(r_static_min=0.2297, r_dynamic_min=0.3778, r_dev=0.2198, u_avg=0.0616, L_avg=18.0702),
    4: dict(r_static_min=0.1600, r_dynamic_min=0.2793, r_dev=0.2359, u_avg=0.0697, L_avg=18.1798),
    6: dict(r_static_min=0.1550, r_dynamic_min=0.2809, r_dev=0.2187, u_avg=0.0758, L_avg=18.6360),
    8: dict(r_static_min=0.1918, r_dynamic_min=0.2574, r_dev=0.2321, u_avg=0.0698, L_avg=18.7603),
}
RUNS = {2: ("grf_paper", []), 4: ("grf_paper", []),
        6: ("grf_heuristic_n6", ["groups.*.controller.safety_filter.enabled=false"]),
        8: ("grf_heuristic_n8", ["groups.*.controller.safety_filter.enabled=false"])}


def seeds_of(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def run(cli, n, seed, out):
    preset, sets = RUNS[n]
    cmd = [cli, "run", "scenarios/doors_n%d.yaml" % n, "--controller", preset, "--seed", str(seed),
           "--threads", "1", "--out", out, "--force", "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    if subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode != 0:
        sys.exit("error: %s failed" % " ".join(cmd))
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)
    m["geometry"] = geometry(out, list(m["groups"]))
    return m


def points(row, prefix):
    return tuple(float(row[prefix + a]) for a in "xyz")


def geometry(folder, groups):
    """Formation radius, centroid deviation and the reference's length, from the recorded files."""
    refs, length = {}, 0.0
    for g in groups:
        with open(os.path.join(folder, "reference_%s.csv" % g)) as f:
            rows = list(csv.DictReader(f))
        refs[g] = {round(float(r["t"]), 6): points(r, "p") for r in rows}
        length = sum(math.dist(points(a, "p"), points(b, "p")) for a, b in zip(rows, rows[1:]))
    by = defaultdict(list)
    with open(os.path.join(folder, "trajectory.csv")) as f:
        for r in csv.DictReader(f):
            by[(round(float(r["t"]), 6), r["group"])].append(points(r, "p"))
    radius, centroid = [], []
    for (t, g), ps in by.items():
        c = tuple(sum(p[a] for p in ps) / len(ps) for a in range(3))
        radius.append(sum(math.dist(p, c) for p in ps) / len(ps))
        if t in refs[g]:
            centroid.append(math.dist(c, refs[g][t]))
    return dict(radius=sum(radius) / len(radius), centroid=sum(centroid) / len(centroid), ref_length=length)


def main():
    ap = parser(__doc__, "results/paper_table")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    seeds = seeds_of(args.seeds)
    print("Seeds %s; ours = mean over the seeds (minima: the smallest), paper = its table.\n" % args.seeds)
    print("| n | events | success | r_static_min ours / paper | r_dynamic_min ours / paper | r_dev ours / paper "
          "| centroid r_dev | formation radius | L_avg ours / paper | reference length | u_avg ours / paper |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for n in (2, 4, 6, 8):
        with ThreadPoolExecutor(args.jobs) as pool:
            ms = list(pool.map(lambda s: run(args.cli, n, s, os.path.join(args.out, "n%d" % n, "seed%d" % s)), seeds))
        mean = lambda f: sum(f(m) for m in ms) / len(ms)
        least = lambda k: min((m["overall"][k] for m in ms if m["overall"][k] is not None), default=None)
        p = PAPER[n]
        print("| %d | %d | %d / %d | %s / %.3f | %s / %.3f | %.3f / %.3f | %.3f | %.3f | %.2f / %.2f | %.2f | %.3f / %.3f |" % (
            n, sum(m["collision_events"] for m in ms), sum(1 for m in ms if m["success"]), len(ms),
            cell(least("r_static_min")), p["r_static_min"], cell(least("r_dynamic_min")), p["r_dynamic_min"],
            mean(lambda m: m["overall"]["r_dev"]), p["r_dev"], mean(lambda m: m["geometry"]["centroid"]),
            mean(lambda m: m["geometry"]["radius"]), mean(lambda m: m["overall"]["L_avg"]), p["L_avg"],
            mean(lambda m: m["geometry"]["ref_length"]), mean(lambda m: m["overall"]["u_avg"]), p["u_avg"]))


if __name__ == "__main__":
    main()
