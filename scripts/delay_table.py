#!/usr/bin/python3
"""Delayed, noisy, lossy sensing: what extrapolating the heard states and the
safety filter's age margin do, on the door scene and on the four-way crossing.

Every run hears the others with 2 cm / 2 cm/s noise, 100 ms delay and 10 %
packet loss (sensing.*), with grf_heuristic (the scenes' own presets), seeds
1-10 by default. Prints a markdown table per scene: per variant, collision
events summed over the seeds (inter-robot / static / dynamic / arena),
successes, the worst robot-robot and dynamic distances, and mean r_dev, L_avg.

  scripts/delay_table.py [--cli build/bin/gibbsflock] [--scenes scenarios/doors.yaml,scenarios/crossing.yaml]
      [--seeds 1-10] [--out results/delay]
"""
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

from table_common import cell, parser

SENSING = ["sensing.position_noise=0.02", "sensing.velocity_noise=0.02", "sensing.delay=0.1",
           "sensing.packet_loss=0.1"]
# (label, --set overrides on top of SENSING)
VARIANTS = [
    ("as heard (extrapolate off, no age margin)", ["sensing.extrapolate=false",
                                                    "groups.*.controller.safety_filter.age_margin=false"]),
    ("extrapolated, no age margin", ["groups.*.controller.safety_filter.age_margin=false"]),
    ("extrapolated + age margin (default)", []),
]
RULES = ["inter_robot", "static", "dynamic", "arena"]


def seeds_of(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def run(cli, scene, seed, sets, out):
    cmd = [cli, "run", scene, "--seed", str(seed), "--threads", "1", "--out", out, "--force", "--quiet"]
    for s in SENSING + sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL)
    if r.returncode != 0:
        sys.exit("error: %s exited with %d" % (" ".join(cmd), r.returncode))
    with open(os.path.join(out, "metrics.json")) as f:
        return json.load(f)


def row(label, ms):
    events = [sum(m["collisions"][r]["events"] for m in ms) for r in RULES]
    worst = lambda key: min((m["overall"][key] for m in ms if m["overall"][key] is not None), default=None)
    mean = lambda key: sum(m["overall"][key] for m in ms) / len(ms)
    return "| %s | %s | %d / %d | %s | %s | %s | %s |" % (
        label, " / ".join(map(str, events)), sum(1 for m in ms if m["success"]), len(ms),
        cell(worst("r_inter_min")), cell(worst("r_dynamic_min")), cell(mean("r_dev")), cell(mean("L_avg"), "%.2f"))


def main():
    ap = parser(__doc__, "results/delay")
    ap.add_argument("--scenes", default="scenarios/doors.yaml,scenarios/crossing.yaml")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    seeds = seeds_of(args.seeds)
    for scene in args.scenes.split(","):
        name = os.path.splitext(os.path.basename(scene))[0]
        print("### %s (seeds %s)\n" % (name, args.seeds))
        print("| variant | events (inter-robot / static / dynamic / arena) | success | worst r_inter_min [m] "
              "| worst r_dynamic_min [m] | r_dev [m] | L_avg [m] |")
        print("|---|---|---|---|---|---|---|")
        for k, (label, sets) in enumerate(VARIANTS):
            with ThreadPoolExecutor(args.jobs) as pool:
                ms = list(pool.map(lambda s: run(args.cli, scene, s, sets,
                                                 os.path.join(args.out, name, "v%d" % k, "seed%d" % s)), seeds))
            print(row(label, ms))
        print()


if __name__ == "__main__":
    main()
